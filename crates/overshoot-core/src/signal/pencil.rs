//! Matrix pencil estimation of damped modes y(k·Δt) ≈ Σᵢ cᵢ zᵢᵏ.
//!
//! Method (Hua & Sarkar): with N samples and pencil parameter L ≈ N/3, the
//! Hankel matrix Y[i, j] = y[i + j] ((N − L) × (L + 1)) is decomposed by SVD;
//! the M right singular vectors with σ > `sv_tol`·σ₀ (M ≤ `max_order`) span
//! the signal subspace V′. Its shift invariance V′₂ = V′₁ Ψ (V′₁, V′₂ = V′
//! without its last / first row) gives the poles zᵢ = eig(Ψ), Ψ = V′₁⁺V′₂.
//! Continuous poles sᵢ = ln zᵢ / Δt = −αᵢ ± jω_d; amplitudes cᵢ by complex
//! least squares on the Vandermonde system. For an oscillating pair:
//! damped frequency f_d = ω_d/2π, natural frequency f_n = √(α² + ω_d²)/2π,
//! damping ratio ζ = α / √(α² + ω_d²).

use super::error::{Result, SignalError};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Parameters of the pencil.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PencilParams {
    /// Largest model order. Default 4.
    pub max_order: usize,
    /// Singular values below `sv_tol`·σ₀ are noise. Default 0.05.
    pub sv_tol: f64,
}

impl Default for PencilParams {
    fn default() -> Self {
        PencilParams {
            max_order: 4,
            sv_tol: 0.05,
        }
    }
}

/// One damped mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Decay rate α [1/s] (> 0 for decaying).
    pub decay_per_s: f64,
    /// Damped angular frequency ω_d ≥ 0 [rad/s].
    pub omega_rad_s: f64,
    /// |cᵢ| (doubled for a conjugate pair) [units of y].
    pub amplitude: f64,
}

/// The dominant oscillating mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ringing {
    /// Damped frequency [Hz].
    pub freq_hz: f64,
    /// Undamped natural frequency [Hz].
    pub natural_freq_hz: f64,
    pub damping_ratio: f64,
    pub decay_per_s: f64,
    pub amplitude: f64,
}

/// Estimate the modes of uniformly sampled `y` (spacing `dt_s`).
pub fn matrix_pencil(y: &[f64], dt_s: f64, p: &PencilParams) -> Result<Vec<Mode>> {
    let n = y.len();
    if n < 8 || y.iter().any(|v| !v.is_finite()) {
        return Err(SignalError::TooFewSamples {
            what: "matrix pencil (finite, uniform samples)",
            have: y.iter().filter(|v| v.is_finite()).count().min(n),
            need: 8,
        });
    }
    let l = (n / 3).max(2);
    let rows = n - l;
    let hankel = DMatrix::from_fn(rows, l + 1, |i, j| y[i + j]);
    let svd = hankel.svd(false, true);
    let vt = svd
        .v_t
        .ok_or_else(|| SignalError::NotFound("SVD failed".into()))?;
    let s0 = svd.singular_values[0];
    if s0 <= 0.0 {
        return Ok(Vec::new());
    }
    let m = svd
        .singular_values
        .iter()
        .take_while(|&&s| s > p.sv_tol * s0)
        .count()
        .clamp(1, p.max_order.max(1).min(l));
    // V′ = first m right singular vectors, as columns ((L+1) × m).
    let v = vt.rows(0, m).transpose();
    let v1 = v.rows(0, l).into_owned();
    let v2 = v.rows(1, l).into_owned();
    let psi = v1
        .pseudo_inverse(1e-12)
        .map_err(|e| SignalError::NotFound(format!("pseudo-inverse: {e}")))?
        * v2;
    let z = psi.complex_eigenvalues();
    // Amplitudes: least squares on the Vandermonde system.
    let vand = DMatrix::from_fn(n, m, |k, i| z[i].powi(k as i32));
    let yc = DVector::from_iterator(n, y.iter().map(|&v| Complex::new(v, 0.0)));
    let c = vand
        .svd(true, true)
        .solve(&yc, 1e-12)
        .map_err(|e| SignalError::NotFound(format!("amplitudes: {e}")))?;
    let mut modes = Vec::new();
    for i in 0..m {
        let zi = z[i];
        if zi.norm() <= 0.0 {
            continue;
        }
        let s = zi.ln() / dt_s;
        if s.im < -1e-9 {
            continue; // keep one of each conjugate pair
        }
        let pair = if s.im > 1e-9 { 2.0 } else { 1.0 };
        modes.push(Mode {
            decay_per_s: -s.re,
            omega_rad_s: s.im,
            amplitude: pair * c[i].norm(),
        });
    }
    Ok(modes)
}

/// The oscillating mode of largest amplitude, if any.
pub fn dominant_ringing(modes: &[Mode]) -> Option<Ringing> {
    modes
        .iter()
        .filter(|m| m.omega_rad_s > 1e-6)
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .map(|m| {
            let wn = (m.decay_per_s.powi(2) + m.omega_rad_s.powi(2)).sqrt();
            Ringing {
                freq_hz: m.omega_rad_s / std::f64::consts::TAU,
                natural_freq_hz: wn / std::f64::consts::TAU,
                damping_ratio: m.decay_per_s / wn,
                decay_per_s: m.decay_per_s,
                amplitude: m.amplitude,
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damped_sinusoid_frequency_and_damping_are_recovered() {
        // 20 Hz natural, ζ = 0.27 (living human lens wobble), 640 fps.
        let (fnat, zeta, dt) = (20.0, 0.27, 1.0 / 640.0);
        let wn = std::f64::consts::TAU * fnat;
        let (alpha, wd) = (zeta * wn, wn * (1.0f64 - zeta * zeta).sqrt());
        let y: Vec<f64> = (0..200)
            .map(|k| {
                let t = k as f64 * dt;
                0.26 * (-alpha * t).exp() * (wd * t + 0.4).cos()
            })
            .collect();
        let modes = matrix_pencil(&y, dt, &PencilParams::default()).unwrap();
        let r = dominant_ringing(&modes).unwrap();
        assert!((r.natural_freq_hz - fnat).abs() < 1e-6, "{r:?}");
        assert!((r.damping_ratio - zeta).abs() < 1e-6, "{r:?}");
        assert!((r.amplitude - 0.26).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn pure_decay_has_no_ringing() {
        let y: Vec<f64> = (0..100).map(|k| (-(k as f64) * 0.05).exp()).collect();
        let modes = matrix_pencil(&y, 0.001, &PencilParams::default()).unwrap();
        assert!(dominant_ringing(&modes).is_none(), "{modes:?}");
        assert!((modes[0].decay_per_s - 50.0).abs() < 1e-6, "{modes:?}");
    }

    #[test]
    fn nan_input_is_refused() {
        let mut y = vec![1.0; 20];
        y[3] = f64::NAN;
        assert!(matrix_pencil(&y, 0.001, &PencilParams::default()).is_err());
    }
}
