//! Bad parameters, clear errors (issue 18, deliverable 2): property tests
//! over the scene's validated ranges, read from the validator itself
//! ([`Scene::field_ranges`], so the ranges are never copied here).
//!
//! - Values drawn inside the ranges (a few fields at a time, the rest the
//!   bundled scene's): the scene is either refused by `validate` with the
//!   field and the reason, or it meshes and starts to solve (three steps of
//!   the full model on the coarse preset) — finishing with finite poses or
//!   stopping with the time, step and region. Never a panic or a NaN.
//! - Values drawn outside a range (below, above, NaN, ±∞): refused, the
//!   field named.
//!
//! Cost: the mesh fields are drawn only towards coarser meshes than the
//! bundled scene's (a finer mesh is not a different code path, only a
//! slower one), and 16 in-range cases are solved (~1–2 s each in the test
//! profile).

mod few_steps;

use few_steps::starts_to_solve;
use overshoot_core::scene::keys::{KeyError, set_si_unvalidated};
use overshoot_core::scene::{FieldRange, Scene, SceneError};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// The fields a property test draws, with the interval drawn from.
fn drawable() -> Vec<FieldRange> {
    let base = Scene::porcine_default();
    base.field_ranges()
        .into_iter()
        .map(|mut r| {
            // Towards coarser meshes only (see the module doc).
            match r.field.as_str() {
                "mesh.size_scale" | "mesh.max_element_size" => r.min_si = r.value_si,
                "mesh.elements_across_zonule" => r.max_si = r.value_si,
                _ => {}
            }
            r
        })
        .collect()
}

/// `u ∈ [0, 1]` mapped onto the range: log-uniform over wide positive
/// ranges, uniform otherwise.
fn inside(r: &FieldRange, u: f64) -> f64 {
    let (lo, hi) = (r.min_si, r.max_si);
    let x = if lo > 0.0 && hi / lo > 100.0 {
        (lo.ln() + u * (hi.ln() - lo.ln())).exp()
    } else {
        lo + u * (hi - lo)
    };
    x.clamp(lo, hi)
}

/// `scene` with `field` set to `value` (unvalidated); integer fields get
/// the value rounded.
fn with_value(scene: &Scene, field: &str, value: f64) -> Result<Scene, KeyError> {
    match set_si_unvalidated(scene, field, value) {
        Err(KeyError::Refused { reason, .. }) if reason.contains("whole number") => {
            set_si_unvalidated(scene, field, value.round())
        }
        other => other,
    }
}

/// The fields a scene error names (every one of a `Many`).
fn fields_named(e: &SceneError) -> Vec<String> {
    match e {
        SceneError::OutOfRange { location, .. } | SceneError::Inconsistent { location, .. } => {
            vec![location.field.clone()]
        }
        SceneError::Many(list) => list.iter().flat_map(fields_named).collect(),
        _ => Vec::new(),
    }
}

proptest! {
    #![proptest_config(Config { cases: 16, failure_persistence: None, ..Config::default() })]

    /// Inside the ranges: refused with a field and a reason, or it meshes
    /// and starts to solve.
    #[test]
    fn scenes_inside_the_ranges_solve_or_are_refused_by_field(
        picks in proptest::collection::vec((any::<prop::sample::Index>(), 0.0..=1.0f64), 1..=4)
    ) {
        let fields = drawable();
        let mut scene = Scene::porcine_default();
        let mut what = Vec::new();
        for (index, u) in &picks {
            let r = &fields[index.index(fields.len())];
            let value = inside(r, *u);
            what.push(format!("{} = {value:e}", r.field));
            scene = with_value(&scene, &r.field, value)
                .unwrap_or_else(|e| panic!("{}: cannot be written: {e}", r.field));
        }
        let what = what.join(", ");
        match scene.validate() {
            Err(e) => {
                eprintln!("{what}: refused: {e}");
                let named = fields_named(&e);
                prop_assert!(
                    !named.is_empty() && named.iter().all(|f| !f.is_empty()),
                    "{what}: refused without a field: {e}"
                );
            }
            Ok(()) => starts_to_solve(&scene, None, 3, &what),
        }
    }
}

/// How a value outside a range is drawn.
#[derive(Clone, Copy, Debug)]
enum Outside {
    Below(f64),
    Above(f64),
    NaN,
    PlusInfinity,
    MinusInfinity,
}

fn outside_strategy() -> impl Strategy<Value = Outside> {
    prop_oneof![
        4 => (1e-9..1e3f64).prop_map(Outside::Below),
        4 => (1e-9..1e3f64).prop_map(Outside::Above),
        1 => Just(Outside::NaN),
        1 => Just(Outside::PlusInfinity),
        1 => Just(Outside::MinusInfinity),
    ]
}

proptest! {
    #![proptest_config(Config { cases: 256, failure_persistence: None, ..Config::default() })]

    /// Outside a range: always refused, and the field is named.
    #[test]
    fn values_outside_a_range_are_refused_with_the_field(
        index in any::<prop::sample::Index>(),
        how in outside_strategy(),
    ) {
        let fields = Scene::porcine_default().field_ranges();
        let r = &fields[index.index(fields.len())];
        let span = (r.max_si - r.min_si).abs().max(r.min_si.abs()).max(r.max_si.abs()).max(1e-12);
        let value = match how {
            Outside::Below(f) => r.min_si - f * span,
            Outside::Above(f) => r.max_si + f * span,
            Outside::NaN => f64::NAN,
            Outside::PlusInfinity => f64::INFINITY,
            Outside::MinusInfinity => f64::NEG_INFINITY,
        };
        // Integer fields take no NaN or infinity, unsigned ones nothing below 0:
        // refusing to write it, naming the key, is a refusal too.
        let scene = match with_value(&Scene::porcine_default(), &r.field, value) {
            Ok(s) => s,
            Err(e) => {
                prop_assert!(e.to_string().contains(&r.field), "{e}");
                return Ok(());
            }
        };
        let e = match scene.validate() {
            Err(e) => e,
            Ok(()) => panic!("{} = {value:e} (allowed {}..{}) was accepted", r.field, r.min_si, r.max_si),
        };
        let named = fields_named(&e);
        prop_assert!(
            named.iter().any(|f| f == &r.field),
            "{} = {value:e}: refused, but the error names {named:?}: {e}",
            r.field
        );
    }
}
