//! GUI tests of the lab workspace (egui_kittest, wgpu), driven as a person
//! would: the app opens on the bundled synthetic recording in the lab,
//! analyses it, builds a (tiny, for speed) fast model, shows the recorded
//! and the simulated frame side by side and both traces; moving the
//! zonular modulus changes the simulated trace; a refused value shows the
//! core's message; builds, fits and diagnoses cancel; a fit and a
//! diagnosis on the tiny model show their results.
//!
//! The tiny model (`common::lab::tiny_settings`: 0.12 s span, Δt 0.8 ms,
//! 4 Krylov states, 2 moduli) is far from the verified accuracy: these
//! tests check the app's wiring, not the physics. The accuracy check — Fit
//! recovers the bundled recording's zonular modulus within 5 % on the
//! default model — is `fit_recovers_the_bundled_modulus` (ignored, minutes).

mod common;

use common::{app_harness, step_until};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use overshoot::app::Workspace;
use overshoot::lab::LabPanel;
use overshoot::lab::fit_panel::FitTarget;
use overshoot::{AppOptions, OvershootApp};

type Harness = egui_kittest::Harness<'static, OvershootApp>;

fn lab_app(settings: overshoot::lab::fast_model::FastModelSettings) -> Harness {
    app_harness(AppOptions {
        hide_timings: true,
        lab: Some(settings),
        ..AppOptions::default()
    })
}

/// Open the lab, wait for the recording's analysis, build the fast model
/// with the button, and wait for the first simulated trace.
fn ready_lab() -> Harness {
    let mut harness = lab_app(common::lab::tiny_settings());
    harness.run_steps(2);
    assert_eq!(harness.state().workspace(), Workspace::Lab);
    step_until(&mut harness, "the recording's analysis", |a| {
        a.lab().recorded().is_some()
    });
    harness
        .get_by_label("Build the fast model")
        .click_accesskit();
    harness.run_steps(1);
    assert!(harness.state().lab().is_building());
    step_until(&mut harness, "the fast model's build", |a| {
        !a.lab().is_building()
    });
    assert!(
        harness.state().lab().fast_model().is_some(),
        "{:?}",
        harness.state().lab().fast_model_error()
    );
    step_until(&mut harness, "the first simulated trace", |a| {
        a.lab().simulated().is_some() && !a.lab().is_previewing()
    });
    harness
}

fn dx_of(harness: &Harness) -> Vec<f64> {
    harness
        .state()
        .lab()
        .simulated()
        .unwrap()
        .dx
        .value_mm
        .clone()
}

#[test]
fn the_lab_shows_the_recording_and_the_model_side_by_side() {
    let mut harness = ready_lab();
    step_until(&mut harness, "both frames on screen", |a| {
        a.lab().sim_frame().shown().is_some()
            && a.experiment_view()
                .shown_frame()
                .is_some_and(|(_, d)| d.is_ok())
    });
    harness.run_steps(2);
    harness.get_by_label("Recorded frame");
    harness.get_by_label("Simulated frame");
    harness.get_by_label("Deformed mesh");
    harness.get_by_label_contains("shown: fast parametric model");
    harness.get_by_label_contains("simulated Δx P4−P1 =");
    // The recorded frame is the one at the cursor; moving the cursor moves it.
    let lab = harness.state().lab();
    let rec = lab.recorded().unwrap();
    assert_eq!(rec.len(), 166);
    let sim = lab.simulated().unwrap();
    assert_eq!(sim.dx.t_s.len(), rec.len());
    assert!(sim.dx.value_mm.iter().filter(|v| v.is_finite()).count() > 100);
    let (a, b) = rec.span_s().unwrap();
    harness.state_mut().lab_mut().cursor_s = 0.5 * (a + b);
    step_until(&mut harness, "the recorded frame at the cursor", |a| {
        let lab = a.lab();
        let rec = lab.recorded().unwrap();
        let k = rec.nearest_sample(lab.cursor_s).unwrap();
        a.experiment_view()
            .shown_frame()
            .is_some_and(|(i, _)| i == rec.frame_index[k])
    });
    // Play advances the cursor; the time axis is the stop axis.
    let before = harness.state().lab().cursor_s;
    harness.get_by_label("Play").click_accesskit();
    for _ in 0..5 {
        harness.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(harness.state().lab().cursor_s > before);
    harness.get_by_label("Pause").click_accesskit();
    harness.run_steps(1);
}

#[test]
fn moving_the_zonular_modulus_changes_the_simulated_trace() {
    let mut harness = ready_lab();
    let before = dx_of(&harness);
    harness
        .get_by_role_and_label(Role::Slider, "Zonular modulus E")
        .set_value_accesskit(300.0);
    harness.run_steps(1);
    let e = harness.state().scene().zonules.youngs_modulus.si();
    assert!(
        (e - 300e3).abs() < 1.0,
        "the scene holds the new modulus: {e}"
    );
    step_until(&mut harness, "the preview of the new modulus", |a| {
        a.lab()
            .simulated()
            .is_some_and(|s| (s.scene.zonules.youngs_modulus.si() - 300e3).abs() < 1.0)
    });
    let after = dx_of(&harness);
    let moved = before
        .iter()
        .zip(&after)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-4, "a 3× stiffer suspension moves Δx: {moved} mm");
    let latency = harness.state().lab().last_latency_ms().unwrap();
    println!("edit → redraw on the tiny model in the test harness: {latency:.0} ms");
    // The edit is undoable.
    assert!(harness.state().undo_depth() >= 1);
    harness.get_by_label("Undo").click_accesskit();
    harness.run_steps(2);
    assert!((harness.state().scene().zonules.youngs_modulus.si() - 300e3).abs() > 1.0);
}

#[test]
fn a_refused_value_shows_the_core_message() {
    let mut harness = ready_lab();
    // Invalid for the scene: the core's validation refuses it, the scene stays.
    let e_before = harness.state().scene().zonules.youngs_modulus.si();
    harness
        .get_by_role_and_label(Role::Slider, "Zonular modulus E")
        .set_value_accesskit(-5.0);
    harness.run_steps(2);
    assert_eq!(
        harness.state().scene().zonules.youngs_modulus.si(),
        e_before
    );
    let message = harness
        .state()
        .lab()
        .param_error("zonules.youngs_modulus")
        .expect("a refusal")
        .to_string();
    assert!(message.contains("zonules.youngs_modulus"), "{message}");
    harness.get_by_label(&message);
    // Valid for the scene, outside the fast model's box: its own message.
    harness
        .get_by_role_and_label(Role::Slider, "Zonular modulus E")
        .set_value_accesskit(5000.0);
    harness.run_steps(1);
    step_until(&mut harness, "the fast model's refusal", |a| {
        a.lab().preview_error().is_some() && !a.lab().is_previewing()
    });
    let message = harness.state().lab().preview_error().unwrap().to_string();
    assert!(
        message.contains("outside the fast model's box"),
        "{message}"
    );
    harness.run_steps(1);
    harness.get_by_label_contains("outside the fast model's box");
}

#[test]
fn a_build_can_be_cancelled() {
    // The default model: its build takes minutes, so Cancel meets it running.
    let mut harness = lab_app(overshoot::lab::fast_model::FastModelSettings::default());
    harness.run_steps(2);
    harness
        .get_by_label("Build the fast model")
        .click_accesskit();
    harness.run_steps(2);
    assert!(harness.state().lab().is_building());
    harness.get_by_label("Cancel build").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the cancelled build", |a| {
        !a.lab().is_building()
    });
    assert!(harness.state().lab().fast_model().is_none());
    let e = harness.state().lab().fast_model_error().unwrap();
    assert!(e.contains("cancel"), "{e}");
}

#[test]
fn fit_runs_shows_its_table_and_cancels() {
    let mut harness = ready_lab();
    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    harness.run_steps(2);
    // Cancel at once: the fit stops at its next evaluation.
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(1);
    assert!(harness.state().lab().fit.is_running());
    harness.run_steps(1); // the frame that draws the running fit
    harness.get_by_label("Cancel fit").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the cancelled fit", |a| {
        !a.lab().fit.is_running()
    });
    let e = harness
        .state()
        .lab()
        .fit
        .error()
        .unwrap_or_default()
        .to_string();
    assert!(e.contains("cancel"), "{e}");
    // Run it through: the zonular modulus, LM from the scene's value.
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the fit", |a| !a.lab().fit.is_running());
    let lab = harness.state().lab();
    let r = lab
        .fit
        .result()
        .unwrap_or_else(|| panic!("{:?}", lab.fit.error()));
    let e = r.report.params["zonules.youngs_modulus"].value;
    assert!(
        (common::lab::TINY_E_LO_PA..=common::lab::TINY_E_HI_PA).contains(&e),
        "{e}"
    );
    harness.run_steps(2);
    assert!(harness.query_all_by_label_contains("χ²_red").count() >= 1);
    assert!(harness.query_all_by_label("zonules.youngs_modulus").count() >= 1);
    // Export writes the CLI's files; Apply writes the value into the scene.
    let dir = common::recording::temp_dir("fit-export");
    harness.state().lab().fit.export(&dir).expect("export");
    // the plot too, as the CLI writes it (one set of files, fit::outputs)
    let png = std::fs::read(dir.join("fit.png")).expect("fit.png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "fit.png is a PNG");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
    assert!(
        json["params"]["zonules.youngs_modulus"]["value"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    harness.get_by_label("Apply to scene").click_accesskit();
    harness.run_steps(2);
    let applied = harness.state().scene().zonules.youngs_modulus.si();
    assert!((applied - e).abs() <= 1e-6 * e, "{applied} vs {e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[ignore = "minutes: the default fast model's build and a fit (cargo test -p overshoot --test lab_view -- --ignored fit_recovers)"]
fn fit_recovers_the_bundled_modulus() {
    let mut harness = lab_app(overshoot::lab::fast_model::FastModelSettings::default());
    harness.run_steps(2);
    step_until(&mut harness, "the analysis", |a| {
        a.lab().recorded().is_some()
    });
    harness
        .get_by_label("Build the fast model")
        .click_accesskit();
    harness.run_steps(1);
    common::step_until_long(&mut harness, "the build", 1800, |a| !a.lab().is_building());
    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    // the panel's defaults: multi-start (LM from 950 kPa alone ends at a
    // local minimum, 1.17 MPa), Wald intervals (profiles ran > 15 min)
    assert!(harness.state().lab().fit.multi_start);
    assert!(!harness.state().lab().fit.profiles);
    harness.run_steps(2);
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(1);
    common::step_until_long(&mut harness, "the fit", 1800, |a| !a.lab().fit.is_running());
    let lab = harness.state().lab();
    let r = lab
        .fit
        .result()
        .unwrap_or_else(|| panic!("{:?}", lab.fit.error()));
    let e = r.report.params["zonules.youngs_modulus"].value;
    // truth: 0.1 × the scene's 950 kPa (assets/synthetic_porcine/truth)
    assert!((e - 95e3).abs() < 0.05 * 95e3, "E = {e} Pa");
}

#[test]
fn diagnose_shows_a_verdict_and_cancels() {
    let mut harness = ready_lab();
    {
        let lab = harness.state_mut().lab_mut();
        lab.panel = LabPanel::Diagnose;
        // what the tiny model's box holds: the modulus free, one fast term
        lab.diagnose.baseline = vec!["zonules.youngs_modulus=50kPa..2MPa".into()];
        lab.diagnose.candidates = vec!["stage_overshoot_deg".into()];
    }
    harness.run_steps(2);
    harness.get_by_label("Run diagnosis").click_accesskit();
    harness.run_steps(1);
    assert!(harness.state().lab().diagnose.is_running());
    harness.run_steps(1); // the frame that draws the running diagnosis
    harness.get_by_label("Cancel diagnosis").click_accesskit();
    harness.run_steps(1);
    step_until(&mut harness, "the cancelled diagnosis", |a| {
        !a.lab().diagnose.is_running()
    });
    let e = harness
        .state()
        .lab()
        .diagnose
        .error()
        .unwrap_or_default()
        .to_string();
    assert!(e.contains("cancel"), "{e}");
    harness.get_by_label("Run diagnosis").click_accesskit();
    harness.run_steps(1);
    common::step_until_long(&mut harness, "the diagnosis", 600, |a| {
        !a.lab().diagnose.is_running()
    });
    let lab = harness.state().lab();
    let d = lab
        .diagnose
        .result()
        .unwrap_or_else(|| panic!("{:?}", lab.diagnose.error()));
    assert!(!d.verdict.effect.is_empty());
    assert!(!d.where_.is_empty());
    // Export writes the CLI's report set (diagnosis::report_md)
    let dir = common::recording::temp_dir("diagnose-export");
    let report = lab.diagnose.export(&dir).expect("export");
    let text = std::fs::read_to_string(&report).expect("report.md");
    assert!(text.contains("**Verdict: `"), "{text}");
    for plot in ["traces.png", "where.png"] {
        let png = std::fs::read(dir.join(plot)).expect(plot);
        assert_eq!(&png[..4], b"\x89PNG", "{plot}");
    }
    assert!(dir.join("diagnosis.json").exists());
    std::fs::remove_dir_all(&dir).ok();
    harness.run_steps(2);
    harness.get_by_label_contains("Verdict:");
}

#[test]
fn the_plots_save_as_png_and_svg() {
    let mut harness = lab_app(common::lab::tiny_settings());
    harness.run_steps(2);
    step_until(&mut harness, "the recording's analysis", |a| {
        a.lab().recorded().is_some()
    });
    let dir = common::recording::temp_dir("plot-png");
    let path = dir.join("plots.png");
    harness.state_mut().lab_mut().png_path = path.display().to_string();
    harness.run_steps(1);
    harness.get_by_label("Save plots as PNG").click_accesskit();
    harness.run_steps(2);
    step_until(&mut harness, "the PNG", |a| a.lab().png_message().is_some());
    let message = harness.state().lab().png_message().unwrap();
    assert!(message.is_ok(), "{message:?}");
    let png = image::open(&path).expect("a PNG");
    // the plots span the window's width under the frames
    assert!(
        png.width() > 600 && png.height() > 100,
        "{}×{}",
        png.width(),
        png.height()
    );
    // and as SVG: the time axis's panels with the recorded trace and band
    let svg_path = dir.join("plots.svg");
    harness.state_mut().lab_mut().svg_path = svg_path.display().to_string();
    harness.run_steps(1);
    harness.get_by_label("Save plots as SVG").click_accesskit();
    harness.run_steps(2);
    let message = harness.state().lab().svg_message().cloned();
    assert!(matches!(message, Some(Ok(_))), "{message:?}");
    let svg = std::fs::read_to_string(&svg_path).expect("an SVG");
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains("recorded Δx") && svg.contains("<polyline"),
        "the recorded trace"
    );
    assert!(svg.contains("<polygon"), "its ±σ band");
    assert!(!svg.contains("NaN"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_full_run_replaces_the_preview_and_says_so() {
    let mut harness = ready_lab();
    common::wait_for_mesh(&mut harness, 0);
    // a short full FE run: to just after the stop (81 ms)
    harness
        .state_mut()
        .simulation_mut()
        .panel
        .set_end_text("0.085");
    harness.run_steps(1);
    harness.get_by_label("Run full FE model").click_accesskit();
    harness.run_steps(2);
    assert!(harness.state().simulation().is_running());
    harness.get_by_label("Cancel run"); // progress and cancel on screen
    common::step_until_long(&mut harness, "the full run", 600, |a| {
        !a.simulation().is_running()
    });
    step_until(&mut harness, "the full run's traces", |a| {
        a.lab()
            .simulated()
            .is_some_and(|s| matches!(s.source, overshoot::lab::simulated::SimSource::Full { .. }))
    });
    harness.run_steps(2);
    harness.get_by_label_contains("shown: full FE run");
    // The cursor moves the simulation's frame (the mesh's) with it.
    harness.state_mut().lab_mut().cursor_s = 0.0;
    harness.run_steps(3);
    let t = harness.state().simulation().cursor_frame().unwrap().t_s;
    let t_stop = harness.state().lab().simulated().unwrap().motion.t_stop_s;
    assert!(
        (t - t_stop).abs() < 2e-3,
        "mesh frame at {t} s, stop {t_stop} s"
    );
}

#[test]
fn the_features_target_shows_table2_and_a_refused_file_the_core_message() {
    // no fast model needed: a features fit builds its own for the box
    let mut harness = lab_app(common::lab::tiny_settings());
    harness.run_steps(2);
    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    // the target choice "features file…" opens the file dialog, which a
    // headless test cannot answer: choose the kind, then the bundled file
    harness.state_mut().lab_mut().fit.target = FitTarget::Features;
    harness.run_steps(2);
    harness.get_by_label("no features file loaded");
    harness.get_by_label("Study Table 2").click_accesskit();
    harness.run_steps(2);
    harness.get_by_label("study_table2_features.json");
    for (name, target) in [
        ("Y_peak", "-0.2621 mm"),
        ("t_half", "15.80 ms"),
        ("t_quarter", "25.20 ms"),
    ] {
        harness.get_by_label(name);
        harness.get_by_label(target);
    }
    harness.get_by_label("0.0026 mm"); // Y_peak's σ, unsigned
    let fit = &harness.state().lab().fit;
    assert_eq!(fit.features.target().map(|t| t.features.len()), Some(3));
    // a refused file (the dialog's answer goes through the same command)
    let dir = common::recording::temp_dir("features-refused");
    let bad = dir.join("features.json");
    std::fs::write(
        &bad,
        r#"{ "sign_convention": "study", "features": [
            { "name": "t_half", "value": 15.8, "sigma": 0.45, "unit": "ms" } ] }"#,
    )
    .unwrap();
    harness
        .state_mut()
        .submit(overshoot::command::Command::OpenFeatures(bad.clone()));
    harness.run_steps(2);
    let e = harness
        .state()
        .lab()
        .fit
        .features
        .error()
        .expect("refused")
        .to_string();
    assert!(e.contains("unit 'ms'"), "{e}");
    harness.get_by_label(&e);
    assert!(harness.state().lab().fit.features.target().is_none());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[ignore = "kept out of the normal suite: builds its own fast model for the box and fits it (6–13 s on the tiny settings at load 7–8, with a cancel first; cargo test -p overshoot --test lab_view -- --ignored a_features_fit)"]
fn a_features_fit_cancels_runs_shows_its_table_and_exports() {
    let mut harness = lab_app(common::lab::tiny_settings());
    harness.run_steps(2);
    {
        let fit = &mut harness.state_mut().lab_mut().fit;
        fit.target = FitTarget::Features;
        fit.multi_start = false;
    }
    harness.state_mut().lab_mut().panel = LabPanel::Fit;
    harness.run_steps(2);
    harness.get_by_label("Study Table 2").click_accesskit();
    harness.run_steps(2);
    // Cancel: it takes effect once the fit's own fast-model build is done
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(2);
    assert!(harness.state().lab().fit.is_running());
    harness.get_by_label("Cancel fit").click_accesskit();
    harness.run_steps(1);
    common::step_until_long(&mut harness, "the cancelled features fit", 600, |a| {
        !a.lab().fit.is_running()
    });
    let e = harness
        .state()
        .lab()
        .fit
        .error()
        .unwrap_or_default()
        .to_string();
    assert!(e.contains("cancel"), "{e}");
    assert!(harness.state().lab().fit.feature_result().is_none());
    harness.run_steps(1);
    harness.get_by_label("Run fit").click_accesskit();
    harness.run_steps(2);
    assert!(harness.state().lab().fit.is_running());
    harness.get_by_label("Cancel fit"); // progress and cancel on screen
    common::step_until_long(&mut harness, "the features fit", 1800, |a| {
        !a.lab().fit.is_running()
    });
    let lab = harness.state().lab();
    let r = lab
        .fit
        .feature_result()
        .unwrap_or_else(|| panic!("{:?}", lab.fit.error()));
    assert_eq!(r.features.len(), 3);
    println!(
        "features fit on the tiny settings: {} evaluations, {:.1} s; {:?}",
        r.report.evaluations,
        r.wall_s,
        r.features
            .iter()
            .map(|f| (f.name, f.target, f.fitted, f.error_pct))
            .collect::<Vec<_>>()
    );
    harness.run_steps(2);
    harness.get_by_label("fitted");
    harness.get_by_label("error");
    assert!(harness.query_all_by_label("zonules.youngs_modulus").count() >= 1);
    let dir = common::recording::temp_dir("features-export");
    harness.state().lab().fit.export(&dir).expect("export");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
    assert_eq!(json["target"], "features");
    assert_eq!(json["features"].as_array().map(Vec::len), Some(3));
    std::fs::remove_dir_all(&dir).ok();
}
