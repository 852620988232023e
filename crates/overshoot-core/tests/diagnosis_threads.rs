//! The diagnosis gives the same result on one worker thread and on two
//! (issue 18 item 5; the candidates' fits run in parallel since session
//! 19): the bundled synthetic recording, two candidate terms, one fast
//! model shared by both runs. Everything but the wall times must be
//! bit-identical.
//!
//! `cargo test --release -p overshoot-core --test diagnosis_threads -- --ignored --nocapture`
//! (≈ 1–2 min: the fast model's build and two diagnoses; in CI's release
//! step).

use std::path::Path;

use overshoot_core::diagnosis::{DiagnosisRequest, diagnose_with, diagnosis_fast_model};
use overshoot_core::fit::scene_fit::RecordedTarget;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};

/// What must not depend on the thread count: the verdict, and per
/// hypothesis its name, χ², ΔBIC, evaluations and fitted values.
fn fingerprint(d: &overshoot_core::diagnosis::Diagnosis) -> Vec<String> {
    let mut out = vec![format!("verdict {}", d.verdict.effect)];
    for c in std::iter::once(&d.baseline).chain(&d.ranking) {
        let params: Vec<String> = c
            .params
            .iter()
            .map(|(k, p)| format!("{k}={:e}", p.value))
            .collect();
        out.push(format!(
            "{} chi2 {:e} dbic {:e} evals {} {}",
            c.effect,
            c.chi2,
            c.delta_bic,
            c.evaluations,
            params.join(" ")
        ));
    }
    out.push(format!(
        "untested {:?}",
        d.untested.iter().map(|u| &u.effect).collect::<Vec<_>>()
    ));
    out
}

#[test]
#[ignore = "release: a fast-model build and two diagnoses (≈ 1–2 min)"]
fn a_diagnosis_is_the_same_on_one_and_two_threads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = Scene::load(&root.join("scenes/porcine_ex_vivo_2024.toml")).expect("the scene");
    let recording = root.join("assets/synthetic_porcine/recording");
    let target = RecordedTarget::from_recording(&recording, scene.camera.exposure.si())
        .expect("the bundled recording")
        .target;
    let mut request = DiagnosisRequest::new(scene, target);
    request.candidates = vec!["zonule_pretension_kpa".into(), "stage_overshoot_deg".into()];
    request.full_screening = false;
    request.overrides = ForwardOverrides {
        preset: Some(MeshPreset::Coarse),
        ..Default::default()
    };
    let progress = Progress::none();
    let fast = diagnosis_fast_model(&request, &progress).expect("the fast model");
    request.threads = 1;
    let one = diagnose_with(&request, &fast, &progress).expect("one thread");
    request.threads = 2;
    let two = diagnose_with(&request, &fast, &progress).expect("two threads");
    println!(
        "one thread {:.1} s, two threads {:.1} s",
        one.wall_s, two.wall_s
    );
    let (a, b) = (fingerprint(&one), fingerprint(&two));
    for line in &a {
        println!("{line}");
    }
    assert_eq!(a, b, "the diagnosis depends on the thread count");
    assert_eq!(one.ranking.len(), 2, "both candidates fitted");
    // the bundled recording withholds nothing: no term may be named, and
    // what a term changes is within the detector's systematic floor
    assert_eq!(one.verdict.effect, "none", "{}", one.verdict.reason);
    for c in &one.ranking {
        println!(
            "{}: effect {:.2} µm on Δx, {:.2} µm on P1",
            c.effect, c.effect_rms_um, c.effect_p1_rms_um
        );
    }
    let mapping = one.baseline_mapping.as_ref().expect("mapped by default");
    println!(
        "space mapping: full run {:.1} s, peak defect {:.2} µm, χ² {:.1} → {:.1}",
        mapping.full_run_s, mapping.peak_defect_dec_um, mapping.chi2_fast, mapping.chi2_corrected
    );
    assert!(mapping.peak_defect_dec_um.is_finite() && mapping.peak_defect_dec_um < 5.0);
}
