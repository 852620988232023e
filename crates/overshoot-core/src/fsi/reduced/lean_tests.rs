//! The lean run against the recorded run of the same reduced model.

use super::tests::damped_toy_eye;
use super::{ReducedOptions, ReducedSolver};
use crate::fsi::NoControl;

/// The same scheme, fewer products: the lens pose agrees to round-off at
/// every output time, the energy record is left out, and a cancel is
/// honoured.
#[test]
fn the_lean_run_reproduces_the_recorded_run() {
    let (mesh, params) = damped_toy_eye();
    let opts = ReducedOptions::default();
    let mut recorded = ReducedSolver::new(&mesh, params.clone(), &opts).unwrap();
    let mut lean = ReducedSolver::new(&mesh, params, &opts).unwrap();
    let a = recorded.run(&NoControl, None).unwrap();
    let b = lean.run_lean(&NoControl).unwrap();
    assert_eq!(a.lens_pose.len(), b.lens_pose.len());
    assert!(b.energy.is_empty());
    let scale = a
        .lens_pose
        .iter()
        .map(|p| p.dec_mm.abs().max(p.tilt_deg.abs()))
        .fold(0.0, f64::max);
    assert!(scale > 0.0);
    for (p, q) in a.lens_pose.iter().zip(&b.lens_pose) {
        assert_eq!(p.t_s, q.t_s);
        assert!((p.dec_mm - q.dec_mm).abs() <= 1e-9 * scale, "{p:?} {q:?}");
        assert!(
            (p.tilt_deg - q.tilt_deg).abs() <= 1e-9 * scale,
            "{p:?} {q:?}"
        );
    }
    assert_eq!(a.stats.factorisations, b.stats.factorisations);
}

struct CancelAtOnce;
impl crate::fsi::RunControl for CancelAtOnce {
    fn cancelled(&self) -> bool {
        true
    }
}

#[test]
fn the_lean_run_stops_when_cancelled() {
    let (mesh, params) = damped_toy_eye();
    let mut rom = ReducedSolver::new(&mesh, params, &ReducedOptions::default()).unwrap();
    let e = rom.run_lean(&CancelAtOnce).unwrap_err();
    assert!(matches!(e, crate::fsi::FsiError::Cancelled { .. }), "{e}");
}
