//! GUI tests of the simulation in the app (egui_kittest, wgpu renderer):
//! a short run on the coarse mesh completes and stores frames; the mesh view
//! draws them deformed and coloured by |u|, |v|, pressure and von Mises
//! stress; scrubbing changes the drawn frame; a run can be cancelled and
//! keeps its partial frames; an edit makes the result stale.
//!
//! The runs are short ("end at" a few ms of the default porcine scene on the
//! coarse preset) so each test takes seconds.

mod common;

use common::{app_harness, type_into_field, wait_for_mesh};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use overshoot::command::ColorMode;
use overshoot::simulation::run::RunEnd;
use overshoot::{AppOptions, OvershootApp};
use std::time::{Duration, Instant};

/// Step frames until the simulation worker is idle again; panics after 5 min.
fn wait_for_run(harness: &mut Harness<'_, OvershootApp>) {
    let timeout = Duration::from_secs(300);
    let start = Instant::now();
    harness.step();
    while harness.state().simulation().is_running() {
        assert!(
            start.elapsed() < timeout,
            "no simulation result after {timeout:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
        harness.step();
    }
    harness.run_steps(3);
}

/// The app with its mesh, "end at" set to `end_s`, Run clicked.
fn start_run(end_s: &str) -> Harness<'static, OvershootApp> {
    start_run_with(end_s, false)
}

/// As [`start_run`], with the "reduced preview" box ticked first when
/// `reduced_preview`.
fn start_run_with(end_s: &str, reduced_preview: bool) -> Harness<'static, OvershootApp> {
    let mut harness = app_harness(AppOptions {
        hide_timings: true,
        ..AppOptions::model_workspace()
    });
    wait_for_mesh(&mut harness, 0);
    harness
        .state_mut()
        .simulation_mut()
        .panel
        .set_end_text(end_s);
    harness.run_steps(1);
    if reduced_preview {
        harness.get_by_label("reduced preview").click();
        harness.run_steps(1);
        assert!(harness.state().simulation().panel.reduced_preview);
    }
    harness.get_by_label("Run simulation").click();
    harness.run_steps(2);
    let sim = harness.state().simulation();
    assert!(sim.is_running() || sim.run().is_some(), "Run did not start");
    harness
}

/// The rendered window as RGBA bytes.
fn rendered(harness: &mut Harness<'_, OvershootApp>) -> Vec<u8> {
    harness.run_steps(2);
    harness
        .render()
        .expect("the app renders with wgpu")
        .into_raw()
}

fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    assert_eq!(a.len(), b.len());
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p != q)
        .count()
}

#[test]
fn a_short_run_completes_and_its_frames_are_drawn_scrubbed_and_recoloured() {
    let mut harness = start_run("0.0048");
    // The timeline shows progress while the worker runs.
    harness.get_by_label("Cancel run");
    wait_for_run(&mut harness);

    let sim = harness.state().simulation();
    let run = sim.run().expect("a run was delivered");
    assert_eq!(run.end, RunEnd::Complete, "{:?}", harness.state().message());
    // 24 steps of the scene's 0.2 ms, an output every 0.4 ms: t = 0, 0.4, …, 4.8 ms.
    assert_eq!(run.outputs, 13);
    assert_eq!(run.frames.len(), 13, "everything fits the budget");
    assert!((run.frames.last().unwrap().t_s - 0.0048).abs() < 1e-9);
    assert_eq!(run.lens_pose.len(), 13);
    let peak_dec_mm = run
        .lens_pose
        .iter()
        .map(|p| p.dec_mm.abs())
        .fold(0.0, f64::max);
    assert!(
        peak_dec_mm > 0.0,
        "the lens did not move while accelerating"
    );
    assert!(run.ranges.displacement_max_m > 0.0);
    assert_eq!(sim.cursor(), 12, "the cursor starts on the last frame");
    harness.get_by_label_contains("13 frames stored (every output of 13");
    let pose = harness
        .state()
        .current_simulated_pose()
        .expect("a pose at the cursor");
    // 4.8 ms into the study's ramp (60 000 °/s²): θ = ½αt² = 0.6912°, globe = θ − 90°.
    assert!(
        (pose.globe_rad.to_degrees() + 89.3088).abs() < 1e-3,
        "{pose:?}"
    );

    // Colour by |u|: a colour bar with its unit, the mesh drawn deformed.
    harness.get_by_label("|u|").click();
    let last = rendered(&mut harness);
    assert_eq!(
        harness.state_mut().mesh_view_mut().settings.color_mode,
        ColorMode::Displacement
    );
    let bar = harness
        .state_mut()
        .mesh_view_mut()
        .color_bar()
        .cloned()
        .expect("a colour bar for |u|");
    assert!(bar.title.contains("|u|"), "{bar:?}");
    assert!(["µm", "mm", "m"].contains(&bar.unit), "{bar:?}");
    assert!(bar.max > 0.0);
    // The automatic exaggeration draws the largest solid |u| as 0.5 mm (1–1000×).
    let max_u_m = harness
        .state()
        .simulation()
        .run()
        .unwrap()
        .ranges
        .displacement_max_m;
    let view = harness.state_mut().mesh_view_mut();
    assert!(view.settings.auto_exaggeration);
    assert_eq!(
        view.drawn_exaggeration(),
        Some(overshoot::mesh_view::auto_exaggeration(max_u_m))
    );
    // A manual factor is drawn as set, and changes the picture.
    view.settings.auto_exaggeration = false;
    view.settings.exaggeration = 1000.0;
    let manual = rendered(&mut harness);
    assert_eq!(
        harness.state_mut().mesh_view_mut().drawn_exaggeration(),
        Some(1000.0)
    );
    assert!(differing_pixels(&manual, &last) > 0);
    let last = manual;

    // Scrubbing to the first frame (u = 0) draws another picture.
    let builds = harness.state_mut().mesh_view_mut().geometry_builds;
    harness.key_press(egui::Key::Home);
    let first = rendered(&mut harness);
    assert_eq!(harness.state().simulation().cursor(), 0);
    assert!(harness.state_mut().mesh_view_mut().geometry_builds > builds);
    let changed = differing_pixels(&first, &last);
    assert!(
        changed > 1000,
        "only {changed} pixels changed between frames"
    );
    // Stepping forward with → moves one frame.
    harness.key_press(egui::Key::ArrowRight);
    harness.run_steps(1);
    assert_eq!(harness.state().simulation().cursor(), 1);
    harness.key_press(egui::Key::End);
    harness.run_steps(1);

    // The other field colourings: their own colour bars.
    for (label, mode, title, note) in [
        ("|v|", ColorMode::Velocity, "|v|", "whole run"),
        ("p", ColorMode::Pressure, "pressure", "whole run"),
        ("von Mises", ColorMode::VonMises, "von Mises", "this frame"),
    ] {
        harness.get_by_label(label).click();
        harness.run_steps(3);
        let view = harness.state_mut().mesh_view_mut();
        assert_eq!(view.settings.color_mode, mode);
        let bar = view
            .color_bar()
            .cloned()
            .unwrap_or_else(|| panic!("no colour bar for {label}: {:?}", view.field_error()));
        assert!(bar.title.contains(title), "{bar:?}");
        assert_eq!(bar.range_note, note);
        assert!(bar.max > 0.0, "{bar:?}");
        assert_eq!(bar.diverging, mode == ColorMode::Pressure);
    }
}

#[test]
fn a_cancelled_run_keeps_its_partial_frames_and_says_so() {
    // 0.2 s would take minutes: cancel once some steps are done.
    let mut harness = start_run("0.2");
    let start = Instant::now();
    loop {
        harness.step();
        let t_s = harness
            .state()
            .simulation()
            .progress()
            .map_or(0.0, |p| p.t_s);
        if t_s >= 0.002 {
            break;
        }
        assert!(
            harness.state().simulation().is_running(),
            "the run ended early"
        );
        assert!(start.elapsed().as_secs() < 300, "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.get_by_label("Cancel run").click();
    harness.step();
    assert!(harness.state().simulation().is_cancelling());
    wait_for_run(&mut harness);

    let run = harness
        .state()
        .simulation()
        .run()
        .expect("partial frames are kept");
    let RunEnd::Cancelled { t_s } = run.end else {
        panic!("expected a cancelled run, got {:?}", run.end);
    };
    assert!((0.002..0.2).contains(&t_s), "{t_s}");
    assert!(run.frames.len() >= 2, "{}", run.frames.len());
    assert!(run.frames.last().unwrap().t_s <= t_s + 1e-12);
    let message = harness.state().message().expect("a status message");
    assert!(message.text.contains("cancelled"), "{}", message.text);
    harness.get_by_label(&format!("cancelled at {t_s:.4} s"));
}

#[test]
fn an_edit_makes_the_result_stale_and_it_is_no_longer_drawn() {
    let mut harness = start_run("0.001");
    wait_for_run(&mut harness);
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Displacement;
    harness.run_steps(2);
    assert!(harness.state_mut().mesh_view_mut().color_bar().is_some());
    assert!(harness.state().current_simulated_pose().is_some());

    let generation = harness.state().mesh_generation();
    type_into_field(&mut harness, "Lens thickness", "7.1");
    wait_for_mesh(&mut harness, generation);
    harness.run_steps(2);
    assert!(harness.state().current_simulated_pose().is_none());
    assert!(harness.state_mut().mesh_view_mut().color_bar().is_none());
    harness.get_by_label_contains("stale");
    // The plots stay (labelled stale); Run is offered again.
    harness.get_by_label("Run simulation");
}

/// The "reduced preview" checkbox runs the reduced-order model: the run
/// completes, says it is a preview with its dimension, and its lens pose
/// follows the full run's over the same short span.
#[test]
fn the_reduced_preview_runs_and_says_what_it_is() {
    let mut full = start_run("0.02");
    wait_for_run(&mut full);
    let full_pose = full
        .state()
        .simulation()
        .run()
        .expect("full run")
        .lens_pose
        .clone();

    let mut harness = start_run_with("0.02", true);
    wait_for_run(&mut harness);
    let run = harness.state().simulation().run().expect("a reduced run");
    assert_eq!(run.end, RunEnd::Complete, "{:?}", run.end);
    let dim = run.reduced_dimension.expect("marked as reduced");
    assert!(dim > 10, "{dim}");
    assert!(run.frames.len() >= 2);
    assert_eq!(run.lens_pose.len(), full_pose.len());
    let peak = full_pose.iter().fold(0.0f64, |m, p| m.max(p.dec_mm.abs()));
    let worst = run
        .lens_pose
        .iter()
        .zip(&full_pose)
        .fold(0.0f64, |m, (a, b)| m.max((a.dec_mm - b.dec_mm).abs()));
    assert!(
        peak > 0.0 && worst < 0.05 * peak,
        "worst {worst} of peak {peak}"
    );
    harness.get_by_label(&format!(
        "reduced-order preview: {dim} dimensions (fluid pressure not reconstructed)"
    ));
}
