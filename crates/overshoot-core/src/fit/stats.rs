//! Statistics at the optimum: goodness of fit, covariance, correlation and
//! PEST-style identifiability, all from the weighted Jacobian.
//!
//! With `N` samples, `n` parameters, `ν = N − n`, `χ² = Σ r_i²`:
//!
//! ```text
//! χ²_red = χ²/ν
//! R²     = 1 − χ² / Σ((y_i − ȳ_w)/σ_i)²       (ȳ_w the 1/σ²-weighted mean)
//! AIC    = N ln(χ²/N) + 2n                    (lmfit's definitions)
//! BIC    = N ln(χ²/N) + n ln N
//! ```
//!
//! Covariance. With the SVD of the weighted Jacobian in the unit box,
//! `J_z = U S Vᵀ`, singular values `s_k < rel·s_max` are dropped (default
//! `rel = 1e-3`) and
//!
//! ```text
//! C_z = s² · V_r S_r⁻² V_rᵀ        (= s² (J_zᵀ J_z)⁻¹ when nothing is dropped)
//! C_x = D C_z D,   D = diag(dx_j/dz_j)          (SI, delta method)
//! ```
//!
//! where `s² = χ²_red` when the covariance is scaled (lmfit's default
//! `scale_covar=True`: σ taken as known only up to a common factor) and
//! `s² = 1` otherwise. Standard errors are `√C_x,jj`, correlations
//! `C_ij/√(C_ii C_jj)`. When a singular value is dropped the errors describe
//! the identifiable directions only and the report warns.
//!
//! Identifiability of parameter `j` (Doherty's PEST): the direction cosine
//! between its axis `e_j` and the solution space spanned by the kept right
//! singular vectors, `ι_j = √(Σ_{k kept} V_jk²)` ∈ [0, 1]; 1 = fixed by the data,
//! 0 = not seen at all. Computed in the unit box, i.e. each parameter scaled by
//! its box (log box for log parameters).

use nalgebra::DMatrix;

/// Covariance-related results in the unit box.
pub(crate) struct JacobianStats {
    /// `C_z` (n × n), scaled by `s²`.
    pub covariance_z: DMatrix<f64>,
    /// `ι_j` per parameter.
    pub identifiability: Vec<f64>,
    /// Singular values of `J_z`, descending.
    pub singular_values: Vec<f64>,
    /// Number kept.
    pub rank: usize,
}

/// SVD-based covariance and identifiability of the weighted Jacobian `jac_z` (N × n).
pub(crate) fn jacobian_stats(
    jac_z: &DMatrix<f64>,
    s2: f64,
    relative_threshold: f64,
) -> JacobianStats {
    let n = jac_z.ncols();
    let svd = jac_z.clone().svd(false, true);
    let v_t = svd.v_t.expect("v_t requested");
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let singular_values: Vec<f64> = order.iter().map(|&k| svd.singular_values[k]).collect();
    let s_max = singular_values.first().copied().unwrap_or(0.0);
    let kept: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&k| s_max > 0.0 && svd.singular_values[k] >= relative_threshold * s_max)
        .collect();
    let mut covariance_z = DMatrix::zeros(n, n);
    let mut identifiability = vec![0.0; n];
    for &k in &kept {
        let s = svd.singular_values[k];
        let v = v_t.row(k).transpose();
        covariance_z += (&v * v.transpose()) * (s2 / (s * s));
        identifiability
            .iter_mut()
            .zip(v.iter())
            .for_each(|(i, vi)| *i += vi * vi);
    }
    identifiability
        .iter_mut()
        .for_each(|v| *v = v.sqrt().min(1.0));
    JacobianStats {
        covariance_z,
        identifiability,
        singular_values,
        rank: kept.len(),
    }
}

/// Correlation matrix of a covariance (NaN where a variance is zero).
pub(crate) fn correlation(cov: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let n = cov.nrows();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
                    if d > 0.0 {
                        (cov[(i, j)] / d).clamp(-1.0, 1.0)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect()
}

/// `(AIC, BIC)` with lmfit's definitions (see the module doc).
pub(crate) fn information_criteria(chi2: f64, n_data: usize, n_params: usize) -> (f64, f64) {
    let (nd, np) = (n_data as f64, n_params as f64);
    let base = nd * (chi2.max(f64::MIN_POSITIVE) / nd).ln();
    (base + 2.0 * np, base + np * nd.ln())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_rank_covariance_is_the_inverse_normal_matrix() {
        let j = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        let st = jacobian_stats(&j, 2.0, 1e-3);
        let expect = (j.transpose() * &j).try_inverse().unwrap() * 2.0;
        assert!((st.covariance_z - expect).abs().max() < 1e-13);
        assert_eq!(st.rank, 2);
        assert!(st.identifiability.iter().all(|&v| (v - 1.0).abs() < 1e-12));
    }

    #[test]
    fn a_null_direction_is_dropped_and_seen_in_identifiability() {
        // Columns 0 and 1 identical; column 2 independent.
        let j = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 2.0, 2.0, 1.0, 3.0, 3.0, 0.0]);
        let st = jacobian_stats(&j, 1.0, 1e-3);
        assert_eq!(st.rank, 2);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (st.identifiability[0] - h).abs() < 1e-12 && (st.identifiability[1] - h).abs() < 1e-12
        );
        assert!((st.identifiability[2] - 1.0).abs() < 1e-12);
        let c = correlation(&st.covariance_z);
        assert!((c[0][1] - 1.0).abs() < 1e-9);
        let (aic, bic) = information_criteria(10.0, 10, 2);
        assert!((aic - 4.0).abs() < 1e-12 && (bic - 2.0 * 10f64.ln()).abs() < 1e-12);
    }
}
