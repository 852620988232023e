//! Regenerates `screenshots/*.png` from the real app (headless, wgpu):
//!
//! ```sh
//! OVERSHOOT_WRITE_SCREENSHOTS=1 cargo test -p overshoot --test screenshots
//! ```
//!
//! Without the variable the test only checks that every screenshot renders.

mod common;

use common::recording::{FRAMES, temp_dir, write_recording};
use common::{app_harness, step_until, type_into_field, wait_for_mesh};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use overshoot::app::LabTab;
use overshoot::command::ColorMode;
use overshoot::mesh_view::Camera;
use overshoot::{AppOptions, OvershootApp};
use std::path::{Path, PathBuf};

fn output_dir() -> Option<PathBuf> {
    std::env::var_os("OVERSHOOT_WRITE_SCREENSHOTS")
        .filter(|v| v != "0")
        .map(|_| Path::new(env!("CARGO_MANIFEST_DIR")).join("screenshots"))
}

fn shoot(harness: &mut Harness<'_, OvershootApp>, name: &str) {
    harness.run_steps(3);
    let image = harness.render().expect("the app renders with wgpu");
    assert!(image.width() > 0 && image.height() > 0);
    if let Some(dir) = output_dir() {
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.png"));
        image.save(&path).unwrap();
        eprintln!("wrote {}", path.display());
    }
}

#[test]
fn screenshots() {
    // 1. The default scene as it opens, coloured by region.
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    shoot(&mut harness, "01_default_scene_regions");

    // 2. The same mesh coloured by element quality.
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Quality;
    shoot(&mut harness, "02_element_quality");

    // 3. Zoomed on the anterior segment with the probe points A–E.
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Region;
    let probes: Vec<[f64; 2]> = harness
        .state()
        .mesh()
        .unwrap()
        .probes
        .iter()
        .map(|p| [p.position_m[0] * 1e3, p.position_m[1] * 1e3])
        .collect();
    if !probes.is_empty() {
        let n = probes.len() as f64;
        let centre = [
            probes.iter().map(|p| p[0]).sum::<f64>() / n,
            probes.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        harness.state_mut().mesh_view_mut().set_camera(Camera {
            center_mm: centre,
            points_per_mm: 55.0,
        });
        shoot(&mut harness, "03_anterior_segment_probes");
    }

    // 4. The right zonules at the lens equator, coloured by quality: at least
    //    two elements across each 50 µm band.
    let g = &harness.state().scene().geometry;
    let equator_x_mm = 0.5 * g.lens_equatorial_diameter.si() * 1e3 + 0.5 * g.zonule_span.si() * 1e3;
    let equator_y_mm = probes.get(2).map_or(0.0, |c| c[1]);
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Quality;
    harness.state_mut().mesh_view_mut().set_camera(Camera {
        center_mm: [equator_x_mm, equator_y_mm],
        points_per_mm: 420.0,
    });
    shoot(&mut harness, "04_zonules_quality_zoom");

    // 5. Remeshing with the paper preset (~48k elements): the progress bar
    //    and Cancel in the status bar, the last mesh still shown.
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Region;
    harness.state_mut().mesh_view_mut().fit();
    harness.get_by_label("paper").scroll_to_me();
    harness.run_steps(2);
    harness.get_by_label("paper").click_accesskit();
    // Let the worker report some progress, then take the picture mid-way.
    for _ in 0..15 {
        harness.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    if harness.state().is_remeshing() {
        let image = harness.render().expect("renders");
        if let Some(dir) = output_dir() {
            image.save(dir.join("05_remeshing_progress.png")).unwrap();
        }
    }
    let generation = harness.state().mesh_generation();
    wait_for_mesh(&mut harness, generation);

    // 6. A refused value: the message sits next to the field, the scene is kept.
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Region;
    harness.state_mut().mesh_view_mut().fit();
    type_into_field(&mut harness, "Lens thickness", "7 MPa");
    shoot(&mut harness, "06_refused_value");
}

/// Simulated time of the screenshot run: the rotation (81 ms) and the first
/// overshoot when writing the pictures, a few steps when only checking.
fn screenshot_run_end_s() -> String {
    std::env::var("OVERSHOOT_SCREENSHOT_END_S").unwrap_or_else(|_| {
        if output_dir().is_some() {
            "0.2"
        } else {
            "0.002"
        }
        .to_string()
    })
}

#[test]
fn simulation_screenshots() {
    use overshoot::command::Command;
    use overshoot::simulation::SimCommand;
    let mut harness = app_harness(AppOptions {
        hide_timings: true,
        ..AppOptions::model_workspace()
    });
    wait_for_mesh(&mut harness, 0);
    let end_s = screenshot_run_end_s();
    harness
        .state_mut()
        .simulation_mut()
        .panel
        .set_end_text(&end_s);
    harness.run_steps(1);
    harness.get_by_label("Run simulation").click();
    let start = std::time::Instant::now();
    harness.step();
    while harness.state().simulation().is_running() {
        assert!(
            start.elapsed().as_secs() < 1800,
            "the screenshot run took too long"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
        harness.step();
    }
    harness.run_steps(2);
    let run = harness.state().simulation().run().expect("a run");
    assert!(!run.frames.is_empty(), "{:?}", harness.state().message());
    // The frame of the largest decentration after the stop (or overall).
    let peak = run
        .lens_pose
        .iter()
        .max_by(|a, b| a.dec_mm.abs().total_cmp(&b.dec_mm.abs()))
        .map_or(0.0, |p| p.t_s);
    let lens_centre_mm = harness
        .state()
        .mesh()
        .unwrap()
        .probes
        .iter()
        .find(|p| p.name == "C")
        .map(|p| [p.position_m[0] * 1e3, p.position_m[1] * 1e3]);
    harness
        .state_mut()
        .submit(Command::Simulation(SimCommand::SeekTime(peak)));
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Displacement;

    // 7. The deformed lens and zonules (100× exaggerated) coloured by |u|.
    if let Some(centre) = lens_centre_mm {
        harness.state_mut().mesh_view_mut().set_camera(Camera {
            center_mm: centre,
            points_per_mm: 60.0,
        });
    }
    shoot(&mut harness, "07_simulation_deformed_u");

    // 8. The whole window: the lens-pose plots with the cursor at that frame.
    harness.state_mut().mesh_view_mut().fit();
    shoot(&mut harness, "08_simulation_lens_pose_plots");
}

#[test]
fn lab_screenshots() {
    // 9. The Optics tab for a tilted, decentred lens: the ray diagram and the
    //    rendered Purkinje image with its traced spots and fitted circles.
    let mut harness = app_harness(AppOptions {
        hide_timings: true,
        ..AppOptions::model_workspace()
    });
    wait_for_mesh(&mut harness, 0);
    let view = harness.state_mut().optics_view_mut();
    (view.tilt_deg, view.dec_mm) = (1.5, 0.2);
    harness.step();
    step_until(&mut harness, "the optics render", |a| {
        a.optics_view()
            .frame()
            .is_some_and(|f| f.pose.lens.tilt_rad > 0.0)
            && !a.optics_view().is_rendering()
    });
    shoot(&mut harness, "09_optics_tab");

    // 10. The Experiment tab: a small synthetic recording (the core's test
    //    renderer) analysed, the player at the peak, the trace with its
    //    features and the confidence strip.
    let dir = temp_dir("screenshot");
    write_recording(&dir, FRAMES, true);
    harness
        .state_mut()
        .submit(overshoot::command::Command::OpenRecording(dir.clone()));
    harness.step();
    assert_eq!(harness.state().lab_tab(), LabTab::Experiment);
    let ctx = harness.ctx.clone();
    harness
        .state_mut()
        .experiment_view_mut()
        .start_analysis(&ctx);
    step_until(&mut harness, "the analysis", |a| {
        !a.experiment_view().is_analyzing()
    });
    let peak = (common::recording::PEAK_S * common::recording::FPS).round() as usize;
    harness.state_mut().experiment_view_mut().go_to_frame(peak);
    step_until(&mut harness, "the peak frame", |a| {
        let v = a.experiment_view();
        v.shown_frame().is_some_and(|(i, _)| i == peak) && !v.is_loading_frame()
    });
    shoot(&mut harness, "10_experiment_tab");
    std::fs::remove_dir_all(&dir).ok();
}

/// The lab workspace on the bundled recording, with the tiny fast model of
/// the tests (`common::lab::tiny_settings`, labelled in the pictures by the
/// model line): 11 the lab after the first preview, 12 after a fit of the
/// zonular modulus, 13 after a diagnosis.
#[test]
fn lab_view_screenshots() {
    use overshoot::lab::LabPanel;
    let mut harness = app_harness(AppOptions {
        hide_timings: true,
        lab: Some(common::lab::tiny_settings()),
        ..AppOptions::default()
    });
    harness.run_steps(2);
    step_until(&mut harness, "the analysis", |a| {
        a.lab().recorded().is_some()
    });
    harness
        .get_by_label("Build the fast model")
        .click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the build", |a| !a.lab().is_building());
    step_until(&mut harness, "the preview and both frames", |a| {
        a.lab().simulated().is_some()
            && !a.lab().is_previewing()
            && a.lab().sim_frame().shown().is_some()
            && a.experiment_view().shown_frame().is_some()
    });
    harness.state_mut().lab_mut().cursor_s = 0.009;
    step_until(&mut harness, "the frames at the cursor", |a| {
        !a.lab().sim_frame().is_rendering() && !a.experiment_view().is_loading_frame()
    });
    shoot(&mut harness, "11_lab_view");

    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    harness.run_steps(2);
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the fit", |a| !a.lab().fit.is_running());
    shoot(&mut harness, "12_lab_fit");

    {
        let lab = harness.state_mut().lab_mut();
        lab.panel = LabPanel::Diagnose;
        lab.diagnose.baseline = vec!["zonules.youngs_modulus=50kPa..2MPa".into()];
        lab.diagnose.candidates = vec!["stage_overshoot_deg".into()];
    }
    harness.run_steps(2);
    harness.get_by_label("Run diagnosis").click_accesskit();
    harness.run_steps(1);
    common::step_until_long(&mut harness, "the diagnosis", 900, |a| {
        !a.lab().diagnose.is_running()
    });
    shoot(&mut harness, "13_lab_diagnose");
}
