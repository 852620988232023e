//! Cramér–Rao bound of Δx = x_P4 − x_P1 on test-renderer frames
//! ([`super::testrender`]): the smallest standard deviation any unbiased
//! estimator of the ring centres can reach from the pixels of one frame.
//!
//! Each ring is a model μᵢ(θ) = Vᵢ·(B + g·xᵢ + Sᵢ + sᵢ(θ)) with parameters
//! θ = (c_x, c_y, r, θ₀, A) (centre, radius, angle of the first LED,
//! amplitude; the other rings, clutter and background Sᵢ are known), and
//! pixel noise of variance σᵢ² = σ_r² + γ·Vᵢ·S_totᵢ + 1/12 (read, shot and
//! quantisation noise, the last as if it were Gaussian). The Fisher
//! information is F_ab = Σᵢ ∂_a μᵢ ∂_b μᵢ / σᵢ²; the bound of c_x is
//! [F⁻¹]₀₀, and Δx's is √(CRB(c_x,P1) + CRB(c_x,P4)) (the rings do not
//! overlap, so their parameters decouple).
//!
//! The derivatives are central differences of the noise-free render with
//! steps of 0.05 px (Gaussian spots) or 0.25 px (discs and rings, whose
//! 8×8 supersampled edges would otherwise step), 0.05°·(180/π)/r for θ₀,
//! exact for A. Not computable (`None`) when a ring's spots clip at full
//! scale: a clipped pixel's derivative is zero where the model says it is
//! not, and the bound would mean little.
//!
//! Units: pixels.

use super::testrender::{
    RenderSpec, RingSpec, SpotShape, expected_dn, noise_variance, ring_signal_dn, signal_dn,
    vignetting_at,
};

/// Which ring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ring {
    P1,
    P4,
}

/// Bound on the standard deviation of the ring's centre x [px], or `None`
/// when it clips or the information matrix is singular.
pub fn ring_centre_x_crb_px(spec: &RenderSpec, which: Ring) -> Option<f64> {
    let ring = match which {
        Ring::P1 => &spec.p1,
        Ring::P4 => &spec.p4,
    };
    let w = spec.width_px as usize;
    let full = ((1u32 << spec.bit_depth) - 1) as f64;
    let total = signal_dn(spec);
    let base = ring_signal_dn(spec, ring);
    let peak = base.iter().copied().fold(0.0, f64::max);
    if peak <= 0.0 {
        return None;
    }
    let h = match ring.shape {
        SpotShape::Gaussian { .. } => 0.05,
        _ => 0.25,
    };
    let h_deg = (h / ring.radius_px.max(1.0)).to_degrees();
    let derivative = |set: &dyn Fn(&mut RingSpec, f64), step: f64| -> Vec<f64> {
        let (mut a, mut b) = (ring.clone(), ring.clone());
        set(&mut a, step);
        set(&mut b, -step);
        let (sa, sb) = (ring_signal_dn(spec, &a), ring_signal_dn(spec, &b));
        sa.iter()
            .zip(&sb)
            .map(|(p, m)| (p - m) / (2.0 * step))
            .collect()
    };
    let grads = [
        derivative(&|r, d| r.center_x_px += d, h),
        derivative(&|r, d| r.center_y_px += d, h),
        derivative(&|r, d| r.radius_px += d, h),
        derivative(&|r, d| r.start_angle_deg += d, h_deg),
        base.iter().map(|s| s / ring.amplitude_dn).collect(),
    ];
    let mut fisher = [[0.0f64; 5]; 5];
    for (i, &s) in base.iter().enumerate() {
        if s < 1e-6 * peak && grads[0][i] == 0.0 {
            continue;
        }
        let mu = expected_dn(spec, i, total[i]);
        if s > 0.01 * peak && mu >= full {
            return None;
        }
        let v = vignetting_at(spec, i % w, i / w);
        let var = noise_variance(spec, v * total[i]) + 1.0 / 12.0;
        for a in 0..5 {
            for b in a..5 {
                fisher[a][b] += v * v * grads[a][i] * grads[b][i] / var;
            }
        }
    }
    symmetrise(&mut fisher);
    let inv = invert5(fisher)?;
    (inv[0][0] > 0.0).then(|| inv[0][0].sqrt())
}

/// Bound on the standard deviation of Δx [px].
pub fn dx_crb_px(spec: &RenderSpec) -> Option<f64> {
    let a = ring_centre_x_crb_px(spec, Ring::P1)?;
    let b = ring_centre_x_crb_px(spec, Ring::P4)?;
    Some(a.hypot(b))
}

/// Copy the upper triangle into the lower one.
#[allow(clippy::needless_range_loop)] // pairs (a, b) and (b, a) of one matrix
fn symmetrise(m: &mut [[f64; 5]; 5]) {
    for a in 1..5 {
        for b in 0..a {
            m[a][b] = m[b][a];
        }
    }
}

/// Gauss–Jordan inverse with partial pivoting; `None` if singular.
fn invert5(m: [[f64; 5]; 5]) -> Option<[[f64; 5]; 5]> {
    let mut a = m;
    let mut inv = [[0.0; 5]; 5];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let scale = (0..5).map(|i| m[i][i].abs()).fold(0.0, f64::max);
    for c in 0..5 {
        let p = (c..5).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if a[p][c].abs() <= 1e-14 * scale.max(1e-300) {
            return None;
        }
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for k in 0..5 {
            a[c][k] /= d;
            inv[c][k] /= d;
        }
        for r in 0..5 {
            if r != c {
                let f = a[r][c];
                for k in 0..5 {
                    a[r][k] -= f * a[c][k];
                    inv[r][k] -= f * inv[c][k];
                }
            }
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_follows_read_noise_and_refuses_clipped_rings() {
        // Under read noise only, the bound is proportional to σ_r (plus the
        // fixed 1/12 DN² quantisation term); a clipped P1 has none.
        let mut s = RenderSpec::nominal();
        s.width_px = 300;
        s.height_px = 300;
        s.place(150.3, 150.6, 8.0, 2.0);
        s.p2_factor = 0.0;
        s.p3_factor = 0.0;
        s.strays.clear();
        s.shot_gain = 0.0;
        s.read_noise_dn = 4.0;
        let a = dx_crb_px(&s).unwrap();
        s.read_noise_dn = 2.0;
        let b = dx_crb_px(&s).unwrap();
        // The 1/12 quantisation term makes it slightly more than half.
        assert!((b / a - 0.5).abs() < 0.03, "{a} {b}");
        s.p1.amplitude_dn = 600.0;
        assert!(dx_crb_px(&s).is_none(), "P1 clips: no bound");
    }
}
