//! GUI tests of the right panel (egui_kittest, wgpu): the Optics tab follows
//! its sliders; the Experiment tab opens a recording written by the core's
//! test renderer, shows frame 0 with overlays, scrubs, analyses it with
//! progress and plots the trace with its features; corrupt input shows the
//! core's message without a panic and the rest stays usable.

mod common;

use common::recording::{self, FPS, FRAMES, PEAK_S, temp_dir, write_recording};
use common::{app_harness, step_until, wait_for_optics};
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use overshoot::app::LabTab;
use overshoot::command::Command;
use overshoot::{AppOptions, OvershootApp};
use std::path::Path;

type Harness = egui_kittest::Harness<'static, OvershootApp>;

/// The text of the first label containing `part`.
fn label_text(harness: &Harness, part: &str) -> String {
    let node = harness.get_by_label_contains(part);
    let text = node.accesskit_node().label().or_else(|| node.value());
    text.filter(|t| !t.is_empty())
        .unwrap_or_else(|| format!("{node:?}"))
}

fn open_recording(harness: &mut Harness, path: &Path) {
    harness
        .state_mut()
        .submit(Command::OpenRecording(path.to_path_buf()));
    harness.run_steps(1);
    assert_eq!(harness.state().lab_tab(), LabTab::Experiment);
}

/// Step until the player shows frame `index` (read or refused).
fn wait_for_frame(harness: &mut Harness, index: usize) {
    step_until(harness, &format!("frame {index} on screen"), |a| {
        let v = a.experiment_view();
        v.shown_frame().is_some_and(|(i, _)| i == index) && !v.is_loading_frame()
    });
    harness.run_steps(2);
}

#[test]
fn moving_the_tilt_slider_changes_the_dx_shown() {
    let mut harness = app_harness(AppOptions::model_workspace());
    assert_eq!(harness.state().lab_tab(), LabTab::Optics);
    wait_for_optics(&mut harness);
    let before = harness.state().optics_view().frame().unwrap();
    let dx_before = before.truth.dx_mm.expect("Δx of the centred eye");
    assert!(
        dx_before.abs() < 1e-6,
        "the centred eye has P4 on P1: {dx_before}"
    );
    // The summary, ray diagram and image are on screen.
    let shown_before = label_text(&harness, "Δx P4−P1 =");
    harness.get_by_label_contains("spots traced");
    harness.get_by_label("Ray diagram (horizontal section, top view)");
    harness.get_by_label("Purkinje image (rendered camera frame)");

    harness
        .get_by_role_and_label(Role::Slider, "Lens tilt")
        .set_value_accesskit(2.0);
    harness.run_steps(1);
    assert!((harness.state().optics_view().tilt_deg - 2.0).abs() < 1e-9);
    step_until(&mut harness, "the tilted pose rendered", |a| {
        a.optics_view()
            .frame()
            .is_some_and(|f| (f.pose.lens.tilt_rad - 2f64.to_radians()).abs() < 1e-12)
    });
    harness.run_steps(2);
    let after = harness.state().optics_view().frame().unwrap();
    let dx_after = after.truth.dx_mm.expect("Δx of the tilted lens");
    assert!(
        (dx_after - dx_before).abs() > 0.01,
        "a 2° tilt must move P4 against P1: {dx_before} → {dx_after} mm"
    );
    let shown_after = label_text(&harness, "Δx P4−P1 =");
    assert_ne!(shown_before, shown_after);
    assert!(
        shown_after.contains(&format!("{dx_after:+.4} mm")),
        "{shown_after} vs {dx_after}"
    );
}

#[test]
fn dragging_through_many_poses_shows_the_last_one() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_optics(&mut harness);
    // Many poses in a row, one per frame, faster than they can be traced.
    for k in 1..=20 {
        harness
            .get_by_role_and_label(Role::Slider, "Decentration")
            .set_value_accesskit(0.02 * k as f64);
        harness.step();
    }
    step_until(&mut harness, "the last pose rendered", |a| {
        !a.optics_view().is_rendering()
    });
    let f = harness.state().optics_view().frame().unwrap();
    assert!(
        (f.pose.lens.decentration_m - 0.4e-3).abs() < 1e-12,
        "{:?}",
        f.pose
    );
}

#[test]
fn a_recording_opens_on_frame_0_with_overlays_and_scrubs() {
    let dir = temp_dir("scrub");
    write_recording(&dir, 12, true);
    let mut harness = app_harness(AppOptions::model_workspace());
    open_recording(&mut harness, &dir);
    wait_for_frame(&mut harness, 0);
    let view = harness.state().experiment_view();
    assert_eq!(view.metadata().unwrap().frame_count, 12);
    let (_, detection) = view.shown_frame().unwrap();
    let d = detection.expect("frame 0 reads");
    let p1 = d.p1.as_ref().expect("P1 ring found");
    let p4 = d.p4.as_ref().expect("P4 ring found");
    let truth = recording::true_dx_px(0);
    assert!(
        (d.dx_px.unwrap() - truth).abs() < 0.2,
        "{:?} vs {truth}",
        d.dx_px
    );
    assert!(p1.spots.len() >= 5 && p4.spots.len() >= 5);
    // On screen: the SYNTHETIC label, the frame summary with its confidence
    // and Δx, and the overlay legend.
    harness.get_by_label_contains("SYNTHETIC");
    let summary = label_text(&harness, "confidence");
    assert!(summary.starts_with("frame 0 ·"), "{summary}");
    assert!(summary.contains("Δx P4−P1 = +0.2"), "{summary}"); // 11 px × 0.02 mm
    harness.get_by_label("P1 circle");
    harness.get_by_label("P4 circle");

    // Next frame with the arrow key, then the slider, then the button back.
    harness.key_press(egui::Key::ArrowRight);
    harness.run_steps(1);
    assert_eq!(harness.state().experiment_view().frame_index(), 1);
    wait_for_frame(&mut harness, 1);
    assert!(label_text(&harness, "confidence").starts_with("frame 1 ·"));
    harness
        .get_by_role_and_label(Role::Slider, "frame")
        .set_value_accesskit(7.0);
    harness.run_steps(1);
    wait_for_frame(&mut harness, 7);
    harness.get_by_label("< Prev").click_accesskit();
    harness.run_steps(1);
    wait_for_frame(&mut harness, 6);
    // Past the end is clamped.
    for _ in 0..10 {
        harness.key_press(egui::Key::ArrowRight);
        harness.step();
    }
    assert_eq!(harness.state().experiment_view().frame_index(), 11);

    // Play from the end starts over at frame 0 and advances; Pause stops.
    harness.get_by_label("Play").click_accesskit();
    harness.step();
    step_until(&mut harness, "playing to frame 3", |a| {
        a.experiment_view().frame_index() >= 3
    });
    harness.get_by_label("Pause").click_accesskit();
    harness.run_steps(2);
    let paused_at = harness.state().experiment_view().frame_index();
    std::thread::sleep(std::time::Duration::from_millis(200));
    harness.run_steps(3);
    assert_eq!(harness.state().experiment_view().frame_index(), paused_at);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyze_completes_and_plots_the_trace_with_its_features() {
    let dir = temp_dir("analyze");
    write_recording(&dir, FRAMES, true);
    let mut harness = app_harness(AppOptions::model_workspace());
    open_recording(&mut harness, &dir);
    wait_for_frame(&mut harness, 0);
    harness.get_by_label("Analyze").click_accesskit();
    harness.run_steps(1);
    assert!(harness.state().experiment_view().is_analyzing());
    step_until(&mut harness, "the analysis", |a| {
        !a.experiment_view().is_analyzing()
    });
    harness.run_steps(2);
    let view = harness.state().experiment_view();
    assert!(
        view.analysis_error().is_none(),
        "{:?}",
        view.analysis_error()
    );
    let result = view.analysis().expect("a result");
    assert!(!result.cancelled);
    assert_eq!(result.detections.len(), FRAMES);
    assert_eq!(result.rejected_count(), 0);
    // The trace is the rendered one (0.02 mm/px).
    for (k, dx) in result.dx_mm.iter().enumerate() {
        let truth = recording::true_dx_px(k) * 0.02;
        assert!((dx - truth).abs() < 0.005, "frame {k}: {dx} vs {truth}");
    }
    let f = result.features.as_ref().expect("features of the bump");
    // No rotation in the test recording: times are from frame 0.
    assert!(result.t_stop_s.is_none());
    assert!(
        (f.y_peak_mm - recording::BUMP_PX * 0.02).abs() < 0.01,
        "{f:?}"
    );
    assert!((f.t_peak_s - PEAK_S).abs() < 1.5 / FPS, "{f:?}");
    // Full width at half maximum of a Gaussian: 2.355 σ.
    let fwhm = 2.0 * (2.0 * 2f64.ln()).sqrt() * recording::BUMP_SIGMA_S;
    let t_half = f.t_half_s.expect("t½");
    assert!((t_half - fwhm).abs() < 0.15 * fwhm, "t½ {t_half} vs {fwhm}");
    assert!(f.t_quarter_s.expect("t¼") > t_half);
    // On screen: the summary and the plot legend with the marked features.
    harness.get_by_label_contains(&format!("{FRAMES} frames analysed, 0 rejected"));
    harness.get_by_label_contains("Y_peak = +0.1");
    harness.get_by_label_contains("t½ = ");
    harness.get_by_label_contains("t¼ = ");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyze_can_be_cancelled_and_keeps_the_frames_done() {
    let dir = temp_dir("cancel");
    write_recording(&dir, FRAMES, false);
    let mut harness = app_harness(AppOptions::model_workspace());
    open_recording(&mut harness, &dir);
    wait_for_frame(&mut harness, 0);
    // Cancel at once (the button): the analysis stops after the batch it is
    // in (32 frames each).
    let ctx = harness.ctx.clone();
    harness
        .state_mut()
        .experiment_view_mut()
        .start_analysis(&ctx);
    harness.step();
    harness.get_by_label("Cancel analysis").click_accesskit();
    harness.step();
    step_until(&mut harness, "the cancelled analysis", |a| {
        !a.experiment_view().is_analyzing()
    });
    let view = harness.state().experiment_view();
    let result = view.analysis().expect("a partial result");
    assert!(result.cancelled);
    assert!(
        result.detections.len() < FRAMES,
        "{}",
        result.detections.len()
    );
    harness.run_steps(2);
    harness.get_by_label_contains("cancelled: partial");
    // Not synthetic: no label.
    assert!(harness.query_by_label_contains("SYNTHETIC").is_none());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_corrupt_frame_shows_its_error_and_the_other_frames_stay_usable() {
    let dir = temp_dir("corrupt");
    write_recording(&dir, 6, true);
    recording::corrupt_frame(&dir, 3);
    let mut harness = app_harness(AppOptions::model_workspace());
    open_recording(&mut harness, &dir);
    wait_for_frame(&mut harness, 0);
    harness
        .get_by_role_and_label(Role::Slider, "frame")
        .set_value_accesskit(3.0);
    harness.run_steps(1);
    wait_for_frame(&mut harness, 3);
    let (_, shown) = harness.state().experiment_view().shown_frame().unwrap();
    let message = shown.expect_err("frame 3 is corrupt").to_string();
    assert!(message.contains("frame_00003.png"), "{message}");
    harness.get_by_label_contains("frame 3 cannot be read");
    harness.get_by_label_contains("The other frames stay viewable");
    harness.key_press(egui::Key::ArrowRight);
    harness.run_steps(1);
    wait_for_frame(&mut harness, 4);
    let (_, shown) = harness.state().experiment_view().shown_frame().unwrap();
    assert!(shown.is_ok());

    // The analysis rejects that frame only.
    harness.get_by_label("Analyze").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the analysis", |a| {
        !a.experiment_view().is_analyzing()
    });
    let result = harness.state().experiment_view().analysis().unwrap();
    assert_eq!(result.rejected_count(), 1);
    assert!(result.detections[3].rejection.is_some());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unreadable_file_shows_the_core_message_and_keeps_the_open_recording() {
    let dir = temp_dir("unreadable");
    write_recording(&dir, 3, true);
    let broken = dir.join("broken.cih");
    std::fs::write(&broken, "this is not a Photron header\n").unwrap();
    let mut harness = app_harness(AppOptions::model_workspace());
    harness.run_steps(1);
    harness.state_mut().set_lab_tab(LabTab::Experiment);
    harness.run_steps(1);
    if harness.state().experiment_view().recording_path().is_none() {
        harness.get_by_label("No recording");
    }

    open_recording(&mut harness, &dir);
    wait_for_frame(&mut harness, 0);
    open_recording(&mut harness, &broken);
    harness.run_steps(2);
    let view = harness.state().experiment_view();
    let error = view.open_error().expect("an open error").to_string();
    assert!(error.contains("broken.cih"), "{error}");
    assert_eq!(view.recording_path(), Some(dir.as_path()));
    harness.get_by_label_contains("cannot open");

    // A missing path typed into the path field: same, through the UI.
    let missing = dir.join("no-such-recording.tif");
    let field = harness.get_by_role_and_label(Role::TextInput, "Recording");
    field.focus();
    harness.run_steps(1);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run_steps(1);
    harness
        .get_by_role_and_label(Role::TextInput, "Recording")
        .type_text(&missing.display().to_string());
    harness.run_steps(1);
    harness.get_by_label("Open").click_accesskit();
    harness.run_steps(2);
    let error = harness
        .state()
        .experiment_view()
        .open_error()
        .unwrap()
        .to_string();
    assert!(error.contains("no-such-recording.tif"), "{error}");
    // The open recording is still there and scrubs.
    harness.state_mut().experiment_view_mut().go_to_frame(2);
    wait_for_frame(&mut harness, 2);
    std::fs::remove_dir_all(&dir).ok();
}
