//! A number the core could not compute is shown as "—", never "NaN", with
//! the reason on hover: the lab's fit report of a real fit without
//! degrees of freedom (one parameter, one datum: χ²_red is NaN), and a
//! features fit's table with a feature the full model's trace lacks.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use overshoot::lab::{features_fit, fit_report};
use overshoot_core::fit::feature_fit::{FeatureFitResult, FeatureRow};
use overshoot_core::fit::feature_target::SignConvention;
use overshoot_core::fit::{ClosureModel, FitOptions, FitReport, ParamSpec, Target, fit};
use overshoot_core::progress::Progress;
use overshoot_core::scene::Scene;

fn report_without_dof() -> FitReport {
    let model = ClosureModel::new(1, |x: &[f64], out: &mut [f64]| {
        out[0] = x[0];
        Ok(())
    });
    let target = Target::features(&["Y_peak"], &[0.3], &[0.01]).unwrap();
    let params = vec![ParamSpec::parse("x=0.1..1").unwrap()];
    let options = FitOptions {
        global: None,
        profile: false,
        ..FitOptions::default()
    };
    fit(&model, &target, &params, &options, &Progress::none()).unwrap()
}

#[test]
fn a_fit_report_with_a_nan_shows_a_dash() {
    let report = report_without_dof();
    assert!(report.chi2_red.is_nan(), "{}", report.chi2_red);
    let mut harness = Harness::new_ui(|ui| {
        fit_report::headline(ui, &report, 1.0, "toy");
        fit_report::table(ui, "toy_fit", &report);
    });
    harness.run();
    harness.get_by_label_contains("χ²_red — ·");
    assert_eq!(harness.query_all_by_label_contains("NaN").count(), 0);
    assert_eq!(harness.query_all_by_label_contains("inf").count(), 0);
}

#[test]
fn a_feature_the_trace_lacks_shows_a_dash() {
    let report = report_without_dof();
    let result = FeatureFitResult {
        report,
        model: "fast".into(),
        full_model_reason: None,
        fast_build: None,
        full_model_check: None,
        features: vec![FeatureRow {
            name: "t_quarter",
            unit: "s",
            target: 0.0252,
            sigma: 0.00045,
            before: 0.0301,
            fitted: 0.0249,
            error_pct: -1.19,
            full_model: Some(f64::NAN),
        }],
        max_tilt_deg: 1.5,
        source: "test".into(),
        sign_convention: SignConvention::Study,
        fitted_scene: Scene::porcine_default(),
        evaluation_times: Default::default(),
        wall_s: 2.0,
    };
    let mut harness = Harness::new_ui(|ui| features_fit::result_ui(ui, &result));
    harness.run();
    harness.get_by_label("25.20 ms"); // target
    harness.get_by_label("24.90 ms"); // fitted
    harness.get_by_label("-1.2 %");
    harness.get_by_label("full FE model");
    harness.get_by_label("—"); // the full model's t¼
    assert_eq!(harness.query_all_by_label_contains("NaN").count(), 0);
}
