//! Figures of the lab view (ignored: they print, they do not assert a
//! time). Run in release:
//!
//! ```sh
//! cargo test --release -p overshoot --test lab_bench -- --ignored --nocapture
//! ```
//!
//! - `fast_model_edit_latency`: the one-time build of the lab's fast model
//!   on the coarse preset (the lab's defaults), then the edit → trace
//!   latency of the preview's work (fast model evaluation + exact optics of
//!   the bundled recording's frames) for zonular moduli across the box.
//! - `worst_frame_time_while_building`: the whole app in a kittest harness
//!   while the fast model builds and a full FE run runs: the worst and
//!   median frame time of the UI thread.

mod common;

use overshoot::lab::fast_model::{self, FastModelSettings};
use overshoot::lab::simulated::{self, SimSource};
use overshoot::worker::JobContext;
use overshoot_core::scene::Scene;
use overshoot_core::scene::keys::set_si;
use std::sync::Arc;
use std::time::Instant;

fn settings() -> FastModelSettings {
    match std::env::var("OVERSHOOT_LAB_BENCH_TINY") {
        Ok(_) => common::lab::tiny_settings(),
        Err(_) => FastModelSettings::default(),
    }
}

#[test]
#[ignore = "a benchmark: minutes (the fast model's build); prints figures"]
fn fast_model_edit_latency() {
    let base = Scene::porcine_default();
    let clock = Instant::now();
    let built =
        fast_model::build(base.clone(), settings(), &JobContext::detached()).expect("build");
    println!(
        "fast model build: {:.1} s, dimension {}",
        clock.elapsed().as_secs_f64(),
        built.model.parametric().dimension()
    );
    let sampling = common::lab::bundled_sampling(&base);
    for (k, e_kpa) in [80.0, 95.0, 120.0, 300.0, 950.0].into_iter().enumerate() {
        let scene = set_si(&base, "zonules.youngs_modulus", e_kpa * 1e3).unwrap();
        let t = Instant::now();
        let (motion, motion_ms) = simulated::fast_motion(&built.model, &scene).expect("motion");
        let traces = simulated::sample(
            &scene,
            Arc::new(motion),
            SimSource::Fast { dimension: 0 },
            sampling,
            motion_ms,
        )
        .expect("traces");
        println!(
            "edit {k}: E = {e_kpa} kPa → trace in {:.1} ms (fast model {:.1} ms, optics {:.1} ms, {} frames)",
            t.elapsed().as_secs_f64() * 1e3,
            traces.motion_ms,
            traces.optics_ms,
            traces.dx.t_s.len()
        );
    }
}
