//! Verification of the gel term (`fsi::terms::gel`): an incompressible
//! Kelvin–Voigt gel filling a square held by its walls.
//!
//! With `∇·u = 0`, `∇·(2G ε(u)) = G Δu`, so the gel's modes are the Stokes
//! eigenmodes of the square: `−Δu + ∇p = λ u`, `u = 0` on the walls, with
//! the first eigenvalue `λ₁ a² = 52.344691168` for side `a` (a standard
//! benchmark, e.g. Gedicke & Khan 2018, Comput. Methods Appl. Math.
//! 18:1; Lovadina, Lyly & Stenberg 2009). The fluid's viscosity acts on
//! the same operator, so each mode is a damped oscillator
//!
//! ```text
//! ü + (μλ/ρ) u̇ + (Gλ/ρ) u = 0:   ω₁ = √(λ₁ G / ρ),   ζ₁ = λ₁ μ / (2 ρ ω₁).
//! ```
//!
//! The square starts in the vortex `ψ = sin²(πx/a) sin²(πy/a)` (the
//! classic approximation of the first mode; the higher modes it also
//! excites are damped faster, `ζ_k ∝ √λ_k`), and the period and the
//! logarithmic decrement are read from the displacement at a probe.

use crate::fem::test_meshes::{rectangle, region};
use crate::fsi::params::{
    BoundaryCondition, FsiParams, Material, Probe, RegionGel, RegionParams, TimeParams,
};
use crate::fsi::{FsiSolver, RotationProfile};
use crate::mesh::RegionKind;

const SIDE_M: f64 = 10e-3;
const DENSITY_KG_M3: f64 = 1000.0;
/// The first Stokes eigenvalue of the unit square.
const LAMBDA_1: f64 = 52.344_691_168;

struct Ringing {
    /// Mean period between the probe's up-crossings (s).
    period_s: f64,
    /// Damping ratio from the logarithmic decrement of its peaks.
    zeta: f64,
    up_crossings: usize,
    max_u_m: f64,
    last_u_m: f64,
}

/// Runs the square for `periods` of the expected first mode and reads the
/// probe's horizontal displacement.
fn ring(shear_pa: f64, viscosity_pa_s: f64, expected_period_s: f64, periods: f64) -> Ringing {
    let mesh = rectangle(
        16,
        16,
        SIDE_M,
        SIDE_M,
        vec![region("gel", RegionKind::Fluid)],
        |_| 0,
    );
    let dt = expected_period_s / 160.0;
    let params = FsiParams {
        regions: vec![RegionParams {
            region: "gel".into(),
            material: Material::Fluid {
                density_kg_m3: DENSITY_KG_M3,
                viscosity_pa_s,
            },
        }],
        rotation: RotationProfile::None,
        time: TimeParams {
            dt_s: dt,
            end_s: periods * expected_period_s,
            output_interval_s: dt,
            theta: 0.5,
        },
        iop_pa: 0.0,
        boundary_conditions: ["left", "right", "bottom", "top"]
            .map(|b| BoundaryCondition::NoSlip { boundary: b.into() })
            .to_vec(),
        probes: vec![Probe {
            name: "quarter".into(),
            position_m: [0.5 * SIDE_M, 0.25 * SIDE_M],
        }],
        gel: vec![RegionGel {
            region: "gel".into(),
            shear_modulus_pa: shear_pa,
        }],
        // the initial velocity is set after construction
        energy_growth_limit: 1e300,
        ..Default::default()
    };
    let mut s = FsiSolver::new(&mesh, params).unwrap();
    // the vortex ψ = sin²(πx/a) sin²(πy/a): v = (∂ψ/∂y, −∂ψ/∂x)
    let n_v = s.ops.n_v;
    let k = std::f64::consts::PI / SIDE_M;
    for (d, x) in s.ops.vspace.dof_coords.clone().iter().enumerate() {
        let (sx, sy) = ((k * x[0]).sin(), (k * x[1]).sin());
        s.state.v[d] = 1e-4 * sx * sx * (2.0 * k * x[1]).sin();
        s.state.v[n_v + d] = -1e-4 * (2.0 * k * x[0]).sin() * sy * sy;
    }
    s.state.v_prev = s.state.v.clone();
    let steps = (periods * expected_period_s / dt).round() as usize;
    for _ in 0..steps {
        s.step().unwrap();
        s.record();
    }
    let samples = &s.output.probes[0].samples;
    let u: Vec<(f64, f64)> = samples.iter().map(|p| (p.t_s, p.u_m[0])).collect();
    let mut crossings = Vec::new();
    let mut peaks = Vec::new();
    for w in u.windows(3) {
        let ((t0, a), (t1, b), (_, c)) = (w[0], w[1], w[2]);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t0 + (t1 - t0) * (-a) / (b - a));
        }
        if b > a && b >= c && b > 0.0 {
            peaks.push(b);
        }
    }
    let period_s = if crossings.len() >= 2 {
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
    } else {
        f64::NAN
    };
    // the decrement over the peaks after the first (the first carries the
    // faster modes' start)
    let zeta = if peaks.len() >= 3 {
        let n = (peaks.len() - 2) as f64;
        let delta = (peaks[1] / peaks[peaks.len() - 1]).ln() / n;
        delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt()
    } else {
        f64::NAN
    };
    Ringing {
        period_s,
        zeta,
        up_crossings: crossings.len(),
        max_u_m: u.iter().map(|p| p.1).fold(f64::MIN, f64::max),
        last_u_m: u.last().map_or(f64::NAN, |p| p.1),
    }
}

#[test]
fn a_gel_square_rings_at_the_first_stokes_eigenvalue_and_decays_by_its_viscosity() {
    let shear_pa = 10.0;
    let a2 = SIDE_M * SIDE_M;
    let omega = (LAMBDA_1 * shear_pa / (DENSITY_KG_M3 * a2)).sqrt();
    // viscosity for ζ₁ = 0.05
    let zeta_expected = 0.05;
    let mu = zeta_expected * 2.0 * DENSITY_KG_M3 * a2 * omega / LAMBDA_1;
    let omega_d = omega * (1.0 - zeta_expected * zeta_expected).sqrt();
    let period_expected = 2.0 * std::f64::consts::PI / omega_d;
    let r = ring(shear_pa, mu, period_expected, 5.2);
    println!(
        "gel square: period {:.6} s (expected {:.6} s, {:+.3} %), ζ {:.4} (expected {zeta_expected})",
        r.period_s,
        period_expected,
        100.0 * (r.period_s - period_expected) / period_expected,
        r.zeta
    );
    assert!(r.up_crossings >= 4, "{} up-crossings", r.up_crossings);
    let rel = (r.period_s - period_expected) / period_expected;
    assert!(
        rel.abs() < 0.002,
        "period {:.5} s against {:.5} s (λ₁ = {LAMBDA_1}): {:+.2} %",
        r.period_s,
        period_expected,
        100.0 * rel
    );
    assert!(
        (r.zeta - zeta_expected).abs() < 0.03 * zeta_expected,
        "damping ratio {:.4} against {zeta_expected}",
        r.zeta
    );
}

#[test]
fn without_the_gel_the_same_fluid_does_not_ring() {
    // G = 0: the vortex only decays; the displacement rises and stays
    let shear_pa = 10.0;
    let omega = (LAMBDA_1 * shear_pa / (DENSITY_KG_M3 * SIDE_M * SIDE_M)).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let mu = 0.05 * 2.0 * DENSITY_KG_M3 * SIDE_M * SIDE_M * omega / LAMBDA_1;
    let r = ring(0.0, mu, period, 3.0);
    assert_eq!(r.up_crossings, 0, "a liquid without the gel rang");
    assert!(
        r.max_u_m > 0.0 && r.last_u_m > 0.9 * r.max_u_m,
        "{} {}",
        r.max_u_m,
        r.last_u_m
    );
}

#[test]
fn a_gel_must_fill_a_fluid_region_with_a_modulus_of_at_least_zero() {
    let mesh = rectangle(
        2,
        2,
        SIDE_M,
        SIDE_M,
        vec![region("gel", RegionKind::Fluid)],
        |_| 0,
    );
    let base = FsiParams {
        regions: vec![RegionParams {
            region: "gel".into(),
            material: Material::Fluid {
                density_kg_m3: DENSITY_KG_M3,
                viscosity_pa_s: 1e-3,
            },
        }],
        rotation: RotationProfile::None,
        ..Default::default()
    };
    for (name, g) in [("gel", -1.0), ("gel", f64::NAN), ("nowhere", 5.0)] {
        let mut p = base.clone();
        p.gel = vec![RegionGel {
            region: name.into(),
            shear_modulus_pa: g,
        }];
        let e = FsiSolver::new(&mesh, p).err().expect("refused").to_string();
        assert!(e.contains("gel"), "{e}");
    }
}
