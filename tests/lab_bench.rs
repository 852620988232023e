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

use egui_kittest::kittest::Queryable;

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

/// Frame times of the UI thread (`Harness::step`: the app's frame, layout
/// and tessellation; GPU rendering apart) while a job runs, until `done`.
fn frame_times(
    harness: &mut egui_kittest::Harness<'static, overshoot::OvershootApp>,
    what: &str,
    limit_s: u64,
    done: impl Fn(&overshoot::OvershootApp) -> bool,
) {
    let start = Instant::now();
    let mut times = Vec::new();
    while !done(harness.state()) && start.elapsed().as_secs() < limit_s {
        let t = Instant::now();
        harness.step();
        times.push(t.elapsed().as_secs_f64() * 1e3);
        std::thread::sleep(std::time::Duration::from_millis(15));
    }
    if times.is_empty() {
        println!("{what}: already done, no frame measured");
        return;
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q) as usize];
    println!(
        "{what}: {} frames over {:.1} s — worst {:.1} ms, p99 {:.1} ms, median {:.1} ms",
        times.len(),
        start.elapsed().as_secs_f64(),
        at(1.0),
        at(0.99),
        at(0.5)
    );
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").unwrap_or_default()
}

#[test]
#[ignore = "a benchmark: minutes (a fast-model build, a full FE run, a fit); prints figures"]
fn worst_frame_time_while_building() {
    use overshoot::command::Command;
    use overshoot::lab::LabPanel;
    use overshoot::simulation::SimCommand;
    println!("load average at start: {}", load_average());
    let mut harness = common::app_harness(overshoot::AppOptions {
        hide_timings: true,
        lab: Some(settings()),
        ..overshoot::AppOptions::default()
    });
    common::wait_for_mesh(&mut harness, 0);
    frame_times(&mut harness, "idle / analysing the recording", 120, |a| {
        a.lab().recorded().is_some()
    });
    harness
        .get_by_label("Build the fast model")
        .click_accesskit();
    harness.run_steps(1);
    frame_times(&mut harness, "fast-model build", 3600, |a| {
        !a.lab().is_building()
    });
    frame_times(&mut harness, "first preview", 120, |a| {
        a.lab().simulated().is_some() && !a.lab().is_previewing()
    });
    harness
        .state_mut()
        .submit(Command::Simulation(SimCommand::Run));
    harness.run_steps(1);
    frame_times(&mut harness, "full FE run", 3600, |a| {
        !a.simulation().is_running()
    });
    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    harness.run_steps(2);
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(1);
    frame_times(
        &mut harness,
        "fit (LM from the scene's value, profiles on)",
        900,
        |a| !a.lab().fit.is_running(),
    );
    if harness.state().lab().fit.is_running() {
        println!("the fit was still running after 900 s: cancelled");
        harness.state_mut().lab_mut().fit.cancel();
        frame_times(&mut harness, "cancelling the fit", 300, |a| {
            !a.lab().fit.is_running()
        });
    }
    if let Some(r) = harness.state().lab().fit.result() {
        println!(
            "fit: E = {:.4e} Pa, {} evaluations, {:.1} s",
            r.report.params["zonules.youngs_modulus"].value, r.report.evaluations, r.wall_s
        );
    }
    println!("load average at the end: {}", load_average());
}
