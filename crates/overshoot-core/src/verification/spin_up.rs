//! Spin-up of a fluid disc in a cylinder that starts rotating impulsively
//! at `ω₀` (Greenspan, *The Theory of Rotating Fluids*, §2; the planar
//! problem is pure diffusion of azimuthal momentum).
//!
//! In the rotating frame the relative velocity is azimuthal, `u_θ(r, t)`,
//! with `∂u_θ/∂t = ν (∂²u_θ/∂r² + ∂u_θ/(r∂r) − u_θ/r²)`, `u_θ(R) = 0`,
//! `u_θ(r, 0) = −ω₀ r` (Coriolis and centrifugal forces are radial and
//! balanced by the pressure). Expanding in `J₁(j_k r/R)`, `J₁(j_k) = 0`:
//!
//! ```text
//! u_θ(r, t) = Σ_k  2 ω₀ R / (j_k J₀(j_k)) · J₁(j_k r/R) · exp(−ν j_k² t / R²)
//! ```

use super::bessel::{bessel_j, bessel_j1_zero};
use crate::fem::test_meshes;
use crate::fsi::params::{BoundaryCondition, FsiParams, Material, Probe, RegionParams, TimeParams};
use crate::fsi::rotation::RotationProfile;
use crate::mesh::{RegionKind, TriMesh};

/// Exact relative azimuthal velocity (m/s) at radius `r_m`, time `t_s`.
pub fn exact_u_theta(r_m: f64, t_s: f64, radius_m: f64, nu_m2_s: f64, omega_rad_s: f64) -> f64 {
    let mut s = 0.0;
    for k in 1..=400 {
        let j = bessel_j1_zero(k);
        let decay = (-nu_m2_s * j * j * t_s / (radius_m * radius_m)).exp();
        if decay < 1e-18 {
            break;
        }
        s += 2.0 * omega_rad_s * radius_m / (j * bessel_j(0, j))
            * bessel_j(1, j * r_m / radius_m)
            * decay;
    }
    s
}

/// Probe radii (fractions of R) used by the test and the bench.
pub const PROBE_RADII: [f64; 3] = [0.3, 0.6, 0.9];

/// The spin-up case: unit-free numbers (R = 1 m, ρ = 1, μ = 1 → ν = 1, ω₀ = 1 rad/s).
pub fn case(n_rings: usize, dt_s: f64, end_s: f64) -> (TriMesh, FsiParams) {
    let mesh = test_meshes::disc(1.0, n_rings, 0.6, RegionKind::Fluid);
    let params = FsiParams {
        regions: vec![RegionParams {
            region: "disc".into(),
            material: Material::Fluid {
                density_kg_m3: 1.0,
                viscosity_pa_s: 1.0,
            },
        }],
        rotation: RotationProfile::Constant { omega_rad_s: 1.0 },
        time: TimeParams {
            dt_s,
            end_s,
            output_interval_s: 0.01,
            theta: 0.5,
        },
        iop_pa: 0.0,
        boundary_conditions: vec![BoundaryCondition::NoSlip {
            boundary: "wall".into(),
        }],
        probes: PROBE_RADII
            .iter()
            .map(|&r| Probe {
                name: format!("r{r}"),
                position_m: [r * 0.3f64.cos(), r * 0.3f64.sin()],
            })
            .collect(),
        energy_growth_limit: 10.0,
        ..Default::default()
    };
    (mesh, params)
}

/// Azimuthal component of a probe velocity sample.
pub fn u_theta(position_m: [f64; 2], v: [f64; 2]) -> f64 {
    let phi = position_m[1].atan2(position_m[0]);
    -phi.sin() * v[0] + phi.cos() * v[1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fsi::{FsiSolver, NoControl};

    #[test]
    fn series_reproduces_the_initial_rigid_rotation() {
        // at small t the series must approach −ω₀ r away from the wall
        let u = exact_u_theta(0.5, 1e-5, 1.0, 1.0, 1.0);
        assert!((u + 0.5).abs() < 1e-3, "{u}");
    }

    /// Issue 3: spin-up velocity error under 1 % at r = 0.3, 0.6, 0.9 R and
    /// t = 0.02 … 0.1 R²/ν.
    #[test]
    fn spin_up_matches_bessel_series() {
        let (mesh, params) = case(16, 5e-4, 0.1);
        let mut s = FsiSolver::new(&mesh, params).unwrap();
        let out = s.run(&NoControl, &mut |_| {}).unwrap();
        let mut worst: f64 = 0.0;
        for pr in &out.probes {
            let r = (pr.position_m[0].powi(2) + pr.position_m[1].powi(2)).sqrt();
            for smp in pr.samples.iter().filter(|s| s.t_s > 0.019) {
                let got = u_theta(pr.position_m, smp.v_m_s);
                let exact = exact_u_theta(r, smp.t_s, 1.0, 1.0, 1.0);
                let rel = (got - exact).abs() / exact.abs();
                worst = worst.max(rel);
                eprintln!(
                    "r {r:.2} t {:.3}: {got:.6} vs {exact:.6} ({:.3} %)",
                    smp.t_s,
                    100.0 * rel
                );
            }
        }
        assert!(worst < 0.01, "worst relative error {worst}");
    }
}
