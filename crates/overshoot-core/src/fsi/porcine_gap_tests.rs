//! Evidence for the porcine gap (issue 3, docs/porcine-gap.md): the default
//! scene's lens suspension measured on the coarse mesh — the static
//! stiffness of the lens on its zonule bands against the analytic band
//! estimate, and the lens mode's frequency from a transient step-load run
//! against `√(k'/m')` from that stiffness.

use crate::fsi::from_scene::params_from_scene;
use crate::fsi::params::{FsiParams, Material};
use crate::geometry::EyeGeometry;
use crate::mesh::{TriMesh, generate_eye_mesh};
use crate::progress::Progress;
use crate::scene::{MeshPreset, Scene};
use crate::study::suspension::*;

pub(crate) fn default_scene_setup(preset: MeshPreset) -> (Scene, TriMesh, FsiParams) {
    let scene = Scene::porcine_default();
    let mesh = generate_eye_mesh(&scene, preset, &Progress::none()).expect("default mesh");
    let geometry = EyeGeometry::from_scene(&scene).expect("default geometry");
    let params = params_from_scene(&scene, &mesh, &geometry, None).expect("default params");
    (scene, mesh, params)
}

/// The Euler load of the default rotation on the lens: α·r with α = 60000
/// °/s² and r ≈ 6.5 mm (lens centroid to the globe centre) ≈ 6.8 m/s².
const EULER_ACCEL_M_S2: f64 = 6.8;

fn stiffened(params: &FsiParams, factor: f64, names: &[&str]) -> FsiParams {
    let mut p = params.clone();
    for r in &mut p.regions {
        if names.iter().any(|n| r.region.contains(n))
            && let Material::Solid { young_pa, .. } = &mut r.material
        {
            *young_pa *= factor;
        }
    }
    p
}

/// (a) Static stiffness of the lens on its suspension (coarse mesh) against
/// the straight-band estimate `Σ E t cos²β / ((1 − ν²) L)`.
///
/// Along x (decentration) the estimate comes from a kinematically
/// admissible field (rigid lens translating without tilt, uniformly
/// stretched bands, rigid ciliary body), so by minimum potential energy it
/// bounds the FE stiffness from above, up to the area constraint of the
/// closed Petit-canal cavities that the field ignores. Measured: FE/estimate
/// = 0.23 (tolerance asserted: between 0.1 and 1). Not explained yet: with
/// the lens and ciliary body 30× stiffer (printed only: that static system
/// is badly conditioned) the ratio is 0.234, so their compliance is not the
/// cause, and the lens tilt (0.25° per 15 µm) accounts for ~30 % at most.
/// Along y (optical axis) the closed aqueous and vitreous cavities add the
/// fluid's volume constraint: FE/estimate = 1.9 (asserted > 1).
#[test]
#[ignore = "slow: four static solves of the porcine coarse mesh (≈ 1 min in release on a loaded box)"]
fn static_suspension_stiffness_against_band_estimate() {
    let (scene, mesh, params) = default_scene_setup(MeshPreset::Coarse);
    let t = scene.zonules.thickness.si();
    let bands = zonule_bands(&mesh, t);
    assert_eq!(bands.len(), 6, "three zonule bands on each side");
    for b in &bands {
        println!("{b:?}");
    }
    for c in fluid_cavities(&mesh) {
        println!("cavity {:?} {:.3} mm²", c.0, c.1 * 1e6);
    }
    let e = scene.zonules.youngs_modulus.si();
    let nu = scene.zonules.poisson_ratio;
    // 1000× makes the long-step static system too ill-conditioned; 30× is
    // enough to see which way the stiffness moves
    let rigidish = stiffened(&params, 30.0, &["lens", "ciliary"]);
    let mut ratio = [0.0; 2];
    for (k, dir) in [[1.0, 0.0], [0.0, 1.0]].into_iter().enumerate() {
        let a = [EULER_ACCEL_M_S2 * dir[0], EULER_ACCEL_M_S2 * dir[1]];
        let ka = band_stiffness_n_per_m2(&bands, e, nu, t, dir);
        let s = static_lens_response(&mesh, &params, "lens", a).unwrap();
        ratio[k] = s.stiffness_n_per_m2 / ka;
        println!(
            "dir {dir:?}: estimate {ka:.4e} N/m², FE {:.4e} N/m² (ratio {:.3})\n  {s:?}",
            s.stiffness_n_per_m2, ratio[k],
        );
        match static_lens_response(&mesh, &rigidish, "lens", a) {
            Ok(r) => {
                println!(
                    "  lens and ciliary body ×30: FE {:.4e} N/m² (ratio {:.3})\n  {r:?}",
                    r.stiffness_n_per_m2,
                    r.stiffness_n_per_m2 / ka
                );
                // printed only: at 30× the long-step static system is
                // badly conditioned (1000× tripped the energy guard)
            }
            Err(e) => println!("  lens and ciliary body ×30: static solve failed: {e}"),
        }
    }
    assert!(
        ratio[0] > 0.1 && ratio[0] < 1.0,
        "x: FE/estimate {}",
        ratio[0]
    );
    assert!(ratio[1] > 1.0, "y: FE/estimate {}", ratio[1]);
}

/// (b) The lens mode (coarse mesh, decentration direction): a step load
/// rings at `f` (matrix pencil) with amplitude ≈ the static displacement;
/// `m_eff = k'/(2πf)²` is the lens plus the fluid's added mass. Measured:
/// f = 60 Hz, ζ 0.046 (fluid viscosity only), m_eff = 3.1× the lens,
/// pencil amplitude 0.83× static, step peak 1.70× static (1.87× for one
/// mode with that ζ). Asserted: m_eff between 1.5× and 5× the lens, the
/// amplitude within 30 % of the static value, the peak between 1.5× and 2×,
/// and f above 45 Hz — above the 20–40 Hz that the study's t½ ≈ 16–18 ms
/// implies.
#[test]
#[ignore = "slow: a static solve and 300 steps of the porcine coarse mesh (≈ 1 min in release)"]
fn lens_mode_frequency_against_static_stiffness() {
    let (_, mesh, params) = default_scene_setup(MeshPreset::Coarse);
    let a = [EULER_ACCEL_M_S2, 0.0];
    let s = static_lens_response(&mesh, &params, "lens", a).unwrap();
    let r = lens_step_ringing(&mesh, &params, "lens", a, 1e-4, 300).unwrap();
    let ring = r.ringing.expect("the step load rings");
    let tau = std::f64::consts::TAU;
    let f_lens_only = (s.stiffness_n_per_m2 / s.lens_mass_kg_per_m).sqrt() / tau;
    let m_eff = s.stiffness_n_per_m2 / (tau * ring.natural_freq_hz).powi(2);
    let x_static = s.centroid_disp_m[0];
    let peak = r.disp_m.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "static {s:?}\nringing {ring:?}\nf(lens mass only) {f_lens_only:.1} Hz, m_eff {m_eff:.4} kg/m = {:.2}× lens\nstep peak {:.3} µm = {:.2}× static {:.3} µm",
        m_eff / s.lens_mass_kg_per_m,
        peak * 1e6,
        peak / x_static,
        x_static * 1e6
    );
    let m_ratio = m_eff / s.lens_mass_kg_per_m;
    assert!(m_ratio > 1.5 && m_ratio < 5.0, "m_eff/m_lens {m_ratio}");
    assert!(
        (ring.amplitude / x_static - 1.0).abs() < 0.3,
        "{ring:?} vs {x_static}"
    );
    assert!(
        peak / x_static > 1.5 && peak / x_static < 2.0,
        "{peak} vs {x_static}"
    );
    assert!(ring.natural_freq_hz > 45.0, "{ring:?}");
}
