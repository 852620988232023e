//! Geometric nonlinearity on the untensioned default scene (issue 3,
//! docs/porcine-gap.md §4): the lagged scheme diverged there at ≈ 6 ms;
//! modified Newton must run through, and the zonule bands that float under
//! linear kinematics must stiffen as they rotate.

use super::porcine_gap_tests::default_scene_setup;
use crate::fsi::{FieldFrame, FsiSolver, NoControl};
use crate::mesh::{RegionKind, TriMesh};
use crate::scene::MeshPreset;

/// Largest |u| (m) at vertices of solid triangles over the frames of a run
/// of `end_s`, and the run's statistics.
fn peak_solid_displacement(
    mesh: &TriMesh,
    mut params: crate::fsi::FsiParams,
    end_s: f64,
) -> (f64, crate::fsi::output::RunStats) {
    params.time.end_s = end_s;
    let solid: Vec<bool> = {
        let mut s = vec![false; mesh.nodes.len()];
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if mesh.regions[mesh.triangle_region[t]].kind == RegionKind::Solid {
                for &v in tri {
                    s[v] = true;
                }
            }
        }
        s
    };
    let mut solver = FsiSolver::new(mesh, params).expect("solver");
    let mut peak = 0.0f64;
    let out = solver
        .run(&NoControl, &mut |f: &FieldFrame| {
            for (u, &is_solid) in f.displacement_m.iter().zip(&solid) {
                if is_solid {
                    peak = peak.max(u[0].hypot(u[1]));
                }
            }
        })
        .expect("run through");
    (peak, out.stats)
}

/// The first 12 ms of the porcine coarse run, linear and St. Venant–Kirchhoff:
/// the SVK run converges every step (≤ 6 Newton corrections per step on
/// average), and its bands deflect less than half as far as the linear
/// ones (measured 0.16 mm at 30 ms against the linear 0.44 mm at 10 ms).
#[test]
#[ignore = "slow: two porcine coarse runs of 12 ms (≈ 5 s in release); CI: cargo test --release -- --ignored"]
fn geometric_nonlinearity_runs_the_untensioned_default_scene() {
    let (_, mesh, params) = default_scene_setup(MeshPreset::Coarse);
    assert!(!params.geometric_nonlinearity && params.prestress.is_empty());
    let (linear, _) = peak_solid_displacement(&mesh, params.clone(), 0.012);
    let mut svk_params = params;
    svk_params.geometric_nonlinearity = true;
    let (svk, stats) = peak_solid_displacement(&mesh, svk_params, 0.012);
    eprintln!(
        "peak solid |u|: linear {linear:.3e} m, SVK {svk:.3e} m; {} steps, {} Newton corrections, {} tangent factorisations",
        stats.steps, stats.newton_corrections, stats.tangent_factorisations
    );
    assert!(stats.steps >= 59, "{stats:?}");
    assert!(stats.newton_corrections >= stats.steps, "{stats:?}");
    assert!(stats.newton_corrections <= 6 * stats.steps, "{stats:?}");
    assert!(linear > 2e-4, "linear bands should float: {linear:e}");
    assert!(svk < 0.5 * linear, "SVK {svk:e} vs linear {linear:e}");
}
