//! The scene fit verified on recordings with known answers, made by the
//! whole chain the fit does not use (issue 14 item 4): the full FE model
//! (coarse preset) at drawn truths, exact optics, the optics renderer
//! with sensor noise, a jittered camera clock, dropped frames and gain,
//! written as PNG frames and read back through the detector
//! (`RecordedTarget::from_recording`). The fit runs on the fast parametric
//! model built once for its box — never the model that made the data.
//!
//! Truths: the zonular modulus stratified over 0.03–0.5 × the printed
//! 950 kPa on a log scale (one draw per stratum), the damping minimum
//! C_min log-uniform over 2–20 Pa·s, the pretension at the scene's value
//! (known to the fit). Each truth is recorded once (see `TRUTHS`: the
//! recordings of one truth share the detector's error and are not
//! independent cases). Asserted: every fit recovers the modulus within
//! 5 %, and the 95 % profile intervals of the modulus and of C_min cover
//! the truth in ≥ 90 % of the cases.
//!
//! `cargo test --release -p overshoot-core --test fit_full_chain -- --ignored --nocapture`
//!
//! Status (2026-12-21, session 18): **fails its coverage assertions**, so
//! it is kept out of CI (`scripts/check.sh`).
//! - Rerun with the mapping's convergence counted in profile-based scales
//!   (`space_mapping::shift_scales`): every mapping converged in 2 full
//!   runs, coverage unchanged (E 15/20, C_min 17/20; the fast fits 16/20,
//!   18/20).
//! - `the_detectors_error_against_white_noise_of_its_size` (below) fits
//!   the same recordings with the unbiased Δx plus white noise of the
//!   detector's RMS error (E 18/20, C_min 20/20) or plus the detector's
//!   own errors shuffled in time (19/20, 20/20) against the detector's Δx
//!   (17/20, 18/20): the error model carries the detector's understated σ
//!   correctly; the order of its errors along the trajectory is what is
//!   left (E's errors 1.28 standard errors RMS against 0.98 shuffled).
//! - 20 independent truths: the modulus within 0.50 % everywhere, E
//!   covered 15/20, C_min 17/20 (before the space mapping 16/20, 18/20).
//!   The E misses are at the high moduli (200–405 kPa: errors 0.20–0.50 %
//!   against intervals of ±0.2–0.4 %), where the fast model's closing
//!   deviation is largest (0.85–1.58 % at 241–459 kPa, 0.22–0.34 % up to
//!   103 kPa) and where the space mapping's first
//!   step moved the fit by 23–154 standard errors in three cases (two did
//!   not converge in 3 full runs).
//! - The earlier 5 truths × 4 seeds: E 18/20 and C_min 16/20 with the
//!   exact damping of the fast model (17/20 before it; the cases that
//!   changed sat at their interval's edge, within 0.02 Pa·s).
//! - The fast model's trace is now smooth in C_min
//!   (`the_fast_models_trace_in_c_min_scanned_finely` passes): the band's
//!   steps were not what made the intervals miss.
//! - Session 16's second test below fits one recording's frames with the
//!   Δx an unbiased detector would give (from the truth): it recovers E
//!   and C_min to 0.00 standard errors, so the C_min misses come from the
//!   recorded Δx (detector errors of 0.76–0.87 µm RMS against its σ of
//!   0.62–0.70 µm), not from the model or the fit.
//!
//! The full model of the closing check is the one that made the data (the
//! same coarse preset and Δt): the test checks the fit and its
//! intervals, not the discretisation.

use std::path::PathBuf;
use std::time::Instant;

use overshoot_core::fit::scene_fit::{
    EngineChoice, RecordedTarget, SceneFitRequest, SceneFitResult, choose_engine, fit_scene_with,
};
use overshoot_core::fit::scene_model::{BASELINE_KEY, Engine, STOP_OFFSET_KEY};
use overshoot_core::fit::{FitOptions, FitReport, ParamSpec};
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::rng::Rng;
use overshoot_core::scene::keys::set_si_all;
use overshoot_core::scene::{MeshPreset, Scene};
use overshoot_core::synth::{
    Effects, MotionSettings, RecordingSettings, solve_motion, write_experiment,
};
use rayon::prelude::*;

const MODULUS_KEY: &str = "zonules.youngs_modulus";
const C_MIN_KEY: &str = "damping.points[1].value";
const PRINTED_MODULUS_PA: f64 = 950e3;
/// Drawn truths (one per stratum of the modulus) and noise seeds of each.
/// One seed per truth: the detector's error is a function of the pose
/// (where the spots fall on the pixel grid), so recordings of one truth
/// share it and are not independent cases for a coverage count (measured
/// 2026-12-21: with 5 truths × 4 seeds, all four fits of one truth put
/// C_min above it). 20 truths give 20 independent cases.
const TRUTHS: usize = 20;
const SEEDS_PER_TRUTH: usize = 1;
/// The five truths of the earlier 5 × 4 design, which the by-hand
/// measurements below use (truth 1 of these: E 70.53 kPa, C_min 6.257).
const FIVE_TRUTHS: usize = 5;
/// Motion and model end: 0.15 s of settling after the stop at 0.0813 s
/// (the damping has risen to 150 Pa·s by 0.125 s; later frames are flat).
const END_S: f64 = 0.23;

struct Truth {
    modulus_pa: f64,
    c_min_pa_s: f64,
}

fn draw_truths(seed: u64, n: usize) -> Vec<Truth> {
    let mut rng = Rng::new(seed);
    let (lo, hi) = (0.03f64.ln(), 0.5f64.ln());
    (0..n)
        .map(|k| {
            let u = (k as f64 + rng.uniform()) / n as f64;
            Truth {
                modulus_pa: PRINTED_MODULUS_PA * (lo + u * (hi - lo)).exp(),
                c_min_pa_s: rng.range(2f64.ln(), 20f64.ln()).exp(),
            }
        })
        .collect()
}

fn specs() -> Vec<ParamSpec> {
    vec![
        ParamSpec::parse(&format!("{MODULUS_KEY}=20kPa..600kPa")).unwrap(),
        ParamSpec::parse(&format!("{C_MIN_KEY}=1Pa*s..50Pa*s")).unwrap(),
        ParamSpec::parse(&format!("{STOP_OFFSET_KEY}=-3ms..3ms"))
            .unwrap()
            .nuisance(),
        ParamSpec::parse(&format!("{BASELINE_KEY}=-0.5mm..0.5mm"))
            .unwrap()
            .nuisance(),
    ]
}

fn overrides() -> ForwardOverrides {
    ForwardOverrides {
        preset: Some(MeshPreset::Coarse),
        end_s: Some(END_S),
        ..Default::default()
    }
}

fn request(scene: &Scene, target: RecordedTarget) -> SceneFitRequest {
    SceneFitRequest {
        scene: scene.clone(),
        scene_dir: None,
        params: specs(),
        target,
        window_s: Some((-0.005, f64::INFINITY)),
        overrides: overrides(),
        allow_fast: true,
        refine_above: f64::INFINITY,
        // the closing full run at the optimum and the output space mapping
        // (fit::space_mapping) that corrects the fast model by it
        full_check: true,
        space_mapping: true,
        options: FitOptions::for_recording(),
        fast_options: ParametricOptions::default(),
    }
}

/// Writes the recordings of `truth` (full FE motion, then one rendered
/// recording per seed) and reads each back through the detector.
fn recordings_of(
    base: &Scene,
    truth: &Truth,
    index: usize,
    root: &std::path::Path,
) -> Vec<RecordedTarget> {
    let scene = set_si_all(
        base,
        &[
            (MODULUS_KEY, truth.modulus_pa),
            (C_MIN_KEY, truth.c_min_pa_s),
        ],
    )
    .unwrap();
    let settings = MotionSettings {
        preset: MeshPreset::Coarse,
        end_s: Some(END_S),
        dt_s: None,
    };
    let motion = solve_motion(
        &scene,
        None,
        &Effects::default(),
        &settings,
        &Progress::none(),
    )
    .unwrap_or_else(|e| panic!("truth {index}: {e}"));
    let mut noise = Rng::new(900 + index as u64);
    (0..SEEDS_PER_TRUTH)
        .map(|s| {
            let seed = 100 * index as u64 + s as u64;
            let mut effects = Effects::default();
            effects.set("stop_jitter_ms", 1.0).unwrap();
            effects.set("dropped_frames", 2.0).unwrap();
            effects.set("gain", noise.range(0.8, 1.3)).unwrap();
            let out = root.join(format!("truth{index}_seed{s}"));
            let rec = RecordingSettings {
                seed,
                crop_px: Some((256, 192)),
                ..RecordingSettings::default()
            };
            write_experiment(&scene, &motion, &effects, &rec, &out, &Progress::none())
                .unwrap_or_else(|e| panic!("truth {index} seed {s}: {e}"));
            RecordedTarget::from_recording(&out.join("recording"), scene.camera.exposure.si())
                .unwrap_or_else(|e| panic!("truth {index} seed {s}: {e}"))
                .target
        })
        .collect()
}

/// The fit's engine, built once, for another fit (no build record).
fn reuse(engine: &Engine) -> EngineChoice {
    EngineChoice {
        engine: engine.clone(),
        full_model_reason: None,
        fast_build: None,
    }
}

fn covers(report: &FitReport, key: &str, truth: f64) -> bool {
    let p = &report.params[key];
    p.ci95[0] <= truth && truth <= p.ci95[1]
}

/// The space mapping's line of a result: full runs, steps' shifts, and
/// the fast fit's values and coverage before it.
fn mapping_line(r: &SceneFitResult, truth: &Truth) -> String {
    let Some(check) = &r.full_model_check else {
        return "no closing check".into();
    };
    let Some(m) = &check.space_mapping else {
        return format!(
            "closing deviation {:.3} %, no mapping",
            100.0 * check.history_deviation
        );
    };
    let fast = r.fast_report.as_ref().expect("the fast fit is kept");
    let (e, c) = (&fast.params[MODULUS_KEY], &fast.params[C_MIN_KEY]);
    format!(
        "deviation {:.3} %; mapping {} full runs{}, shifts {:?} s.e.; fast fit E {:.2} [{:.2}, {:.2}]{} C_min {:.3} [{:.3}, {:.3}]{}",
        100.0 * check.history_deviation,
        m.full_runs,
        if m.converged { "" } else { " (not converged)" },
        m.steps
            .iter()
            .map(|s| (100.0 * s.max_shift_stderr).round() / 100.0)
            .collect::<Vec<_>>(),
        1e-3 * e.value,
        1e-3 * e.ci95[0],
        1e-3 * e.ci95[1],
        if covers(fast, MODULUS_KEY, truth.modulus_pa) {
            ""
        } else {
            " MISSED"
        },
        c.value,
        c.ci95[0],
        c.ci95[1],
        if covers(fast, C_MIN_KEY, truth.c_min_pa_s) {
            ""
        } else {
            " MISSED"
        },
    )
}

#[test]
#[ignore = "slow: 20 full FE porcine runs, 20 rendered recordings, one fast-model build and 20 fits (≈ 35 min in release); not in CI (scripts/check.sh skips it): run by hand"]
fn full_chain_fits_recover_the_modulus_and_their_intervals_cover_the_truth() {
    let base = Scene::porcine_default();
    let root: PathBuf =
        std::env::temp_dir().join(format!("overshoot-fit-chain-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let truths = draw_truths(2026, TRUTHS);
    let clock = Instant::now();
    // The truths' FE runs are sequential inside; two at a time.
    let targets: Vec<Vec<RecordedTarget>> = truths
        .par_iter()
        .enumerate()
        .map(|(k, t)| recordings_of(&base, t, k, &root))
        .collect();
    let data_s = clock.elapsed().as_secs_f64();
    let first = targets[0][0].clone();
    let c = Instant::now();
    let choice = choose_engine(&request(&base, first), &Progress::none()).unwrap();
    let build_s = c.elapsed().as_secs_f64();
    let build = choice.fast_build.clone().expect("the fast model is used");
    let engine = choice.engine;
    println!(
        "data {data_s:.1} s; fast model {build_s:.1} s, {} dimensions",
        build.dimension
    );
    let mut rows = Vec::new();
    let mut fast_rows = Vec::new();
    for (k, (truth, cases)) in truths.iter().zip(&targets).enumerate() {
        for (s, target) in cases.iter().enumerate() {
            let c = Instant::now();
            let choice = reuse(&engine);
            let r = fit_scene_with(&request(&base, target.clone()), choice, &Progress::none())
                .unwrap_or_else(|e| panic!("truth {k} seed {s}: {e}"));
            let e = &r.report.params[MODULUS_KEY];
            let cm = &r.report.params[C_MIN_KEY];
            let row = (
                (e.value / truth.modulus_pa - 1.0).abs(),
                covers(&r.report, MODULUS_KEY, truth.modulus_pa),
                covers(&r.report, C_MIN_KEY, truth.c_min_pa_s),
            );
            let fast = r.fast_report.as_ref().unwrap_or(&r.report);
            fast_rows.push((
                covers(fast, MODULUS_KEY, truth.modulus_pa),
                covers(fast, C_MIN_KEY, truth.c_min_pa_s),
            ));
            println!(
                "truth {k} seed {s}: E {:.2} kPa (truth {:.2}) [{:.2}, {:.2}] {:+.2} %{}; C_min {:.3} (truth {:.3}) [{:.3}, {:.3}]{}; χ²_red {:.2}; inflation {:.2}/{:.2}, Huber k {:.2}; {} evaluations, {:.1} s",
                1e-3 * e.value,
                1e-3 * truth.modulus_pa,
                1e-3 * e.ci95[0],
                1e-3 * e.ci95[1],
                100.0 * (e.value / truth.modulus_pa - 1.0),
                if row.1 { "" } else { " MISSED" },
                cm.value,
                truth.c_min_pa_s,
                cm.ci95[0],
                cm.ci95[1],
                if row.2 { "" } else { " MISSED" },
                r.report.chi2_red,
                e.interval_inflation,
                cm.interval_inflation,
                r.report.huber_threshold.unwrap_or(f64::NAN),
                r.report.evaluations,
                c.elapsed().as_secs_f64()
            );
            println!("    {}", mapping_line(&r, truth));
            rows.push(row);
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    let n = rows.len();
    let worst = rows.iter().map(|r| r.0).fold(0.0, f64::max);
    let covered_e = rows.iter().filter(|r| r.1).count();
    let covered_c = rows.iter().filter(|r| r.2).count();
    println!(
        "{n} cases in {:.1} s: worst modulus error {:.2} %; 95 % intervals cover E in {covered_e}/{n}, C_min in {covered_c}/{n}",
        clock.elapsed().as_secs_f64(),
        100.0 * worst
    );
    println!(
        "the fast model's fits before the space mapping: E covered in {}/{n}, C_min in {}/{n}",
        fast_rows.iter().filter(|r| r.0).count(),
        fast_rows.iter().filter(|r| r.1).count()
    );
    assert!(n >= 20);
    assert!(worst < 0.05, "worst modulus error {:.2} %", 100.0 * worst);
    assert!(10 * covered_e >= 9 * n, "E covered in {covered_e}/{n}");
    assert!(10 * covered_c >= 9 * n, "C_min covered in {covered_c}/{n}");
}

/// One column of the truth's `frames.csv` in frame order, with the camera
/// times (NaN for a dropped frame: the recording has it black).
fn truth_frames(truth_dir: &std::path::Path, column: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(truth_dir.join("frames.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (time, dropped, value) = (at("camera_time_s"), at("dropped"), at(column));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .map(|f| {
            let v = if f[dropped] == "false" {
                f[value].parse().unwrap_or(f64::NAN)
            } else {
                f64::NAN // written black
            };
            (f[time].parse().unwrap(), v)
        })
        .collect()
}

/// `target` with its Δx replaced by the truth's `column` at the same
/// frames (matched by frame number from the first frame; rejected frames
/// stay rejected).
fn with_truth_dx(
    target: &RecordedTarget,
    truth_dir: &std::path::Path,
    column: &str,
) -> RecordedTarget {
    let frames = truth_frames(truth_dir, column);
    let dt = 1.0 / 640.0;
    let (tau0, cam0) = (target.times_from_stop_s[0], frames[0].0);
    let mut out = target.clone();
    for (k, tau) in target.times_from_stop_s.iter().enumerate() {
        let n = ((tau - tau0) / dt).round();
        let j = frames
            .iter()
            .position(|(cam, _)| ((cam - cam0) / dt).round() == n)
            .unwrap_or_else(|| panic!("sample {k} (τ {tau} s) has no truth frame"));
        if out.dx_mm[k].is_finite() {
            out.dx_mm[k] = frames[j].1;
        }
    }
    out
}

#[test]
#[ignore = "slow: one full FE run, one recording, one fast-model build and three fits with the closing check (≈ 6 min in release): run by hand"]
fn the_fit_of_the_ideal_detectors_trace_covers_the_truth() {
    // Where the full chain's common bias comes from: the same recording's
    // frames fitted three ways — the detector's Δx, the Δx an unbiased
    // detector converges to (circles through the exposure-mean spot
    // centres, from the truth), and the Δx of the mid-exposure pose.
    let base = Scene::porcine_default();
    let root: PathBuf =
        std::env::temp_dir().join(format!("overshoot-fit-bias-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let truths = draw_truths(2026, FIVE_TRUTHS);
    // truth 1: the chain's fits of its four recordings all put C_min above it
    let (index, truth) = (1, &truths[1]);
    let recorded = recordings_of(&base, truth, index, &root).remove(0);
    let truth_dir = root.join(format!("truth{index}_seed0")).join("truth");
    let targets = [
        ("detector", recorded.clone()),
        ("detector, least squares", recorded.clone()),
        (
            "ideal detector (exposure-mean centres)",
            with_truth_dx(&recorded, &truth_dir, "dx_exposure_mm"),
        ),
        (
            "mid-exposure pose",
            with_truth_dx(&recorded, &truth_dir, "dx_mid_mm"),
        ),
    ];
    let choice = choose_engine(&request(&base, recorded.clone()), &Progress::none()).unwrap();
    let engine = choice.engine;
    let mut ideal_covers = (false, false);
    for (name, target) in targets {
        let choice = reuse(&engine);
        let mut req = request(&base, target);
        if name == "detector, least squares" {
            req.options.robust = false;
        } else if name != "detector" {
            // noise-free data: σ as known (no χ²_red scaling, no robust
            // scale from residuals that are not there), so the intervals
            // are those of a recording with the detector's σ and the
            // offset of the value is its bias in those standard errors
            req.options.scale_covariance = false;
            req.options.robust = false;
        }
        let r = fit_scene_with(&req, choice, &Progress::none()).unwrap();
        let (e, c) = (&r.report.params[MODULUS_KEY], &r.report.params[C_MIN_KEY]);
        println!(
            "{name}: E {:.3} kPa ({:+.2} s.e.), C_min {:.4} Pa·s ({:+.2} s.e.) [{:.4}, {:.4}] (Wald [{:.4}, {:.4}]); χ²_red {:.2}",
            1e-3 * e.value,
            (e.value - truth.modulus_pa) / e.stderr,
            c.value,
            (c.value - truth.c_min_pa_s) / c.stderr,
            c.ci95[0],
            c.ci95[1],
            c.ci95_wald[0],
            c.ci95_wald[1],
            r.report.chi2_red
        );
        println!("    {}", mapping_line(&r, truth));
        println!(
            "    singular values {:?} (rank {}), order {:?}; warnings {:?}",
            r.report
                .singular_values
                .iter()
                .map(|v| format!("{v:.3e}"))
                .collect::<Vec<_>>(),
            r.report.rank,
            r.report.order,
            r.report.warning_messages()
        );
        // the profile of C_min against the Wald quadratic
        println!(
            "    C_min profile [value, Δχ², Wald Δχ²]: {:?}",
            c.profile
                .iter()
                .map(|[v, d]| {
                    // Δχ² of the Wald quadratic on ln C: the threshold at its ends
                    let threshold = r.report.profile_delta_chi2 * c.interval_inflation;
                    let w = (c.ci95_wald[1] / c.value).ln();
                    let wald = threshold * ((v / c.value).ln() / w).powi(2);
                    [
                        (v * 1e4).round() / 1e4,
                        (d * 1e3).round() / 1e3,
                        (wald * 1e3).round() / 1e3,
                    ]
                })
                .collect::<Vec<_>>()
        );
        if name.starts_with("ideal") {
            ideal_covers = (
                covers(&r.report, MODULUS_KEY, truth.modulus_pa),
                covers(&r.report, C_MIN_KEY, truth.c_min_pa_s),
            );
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(ideal_covers.0 && ideal_covers.1, "{ideal_covers:?}");
}

#[test]
#[ignore = "slow (≈ 17 s in release; runs in CI's release step): is the fast model's camera trace smooth in C_min? Failed with the damping band (2026-12-21, session 16: second differences up to 0.63 of the first between 7.32 and 7.37 Pa·s); passes since the fast model's damping is exact in every step (fsi::reduced::modal_damping)"]
fn the_fast_models_trace_in_c_min_scanned_finely() {
    // The fit's model of the chain's box at truth 1's modulus, C_min
    // stepped by 0.2 % over 7.2–7.5 Pa·s, the nuisances at 0: a smooth
    // response has first differences that change slowly (second
    // differences ≪ first); a step shows as one first difference far
    // above its neighbours.
    use overshoot_core::fit::FitModel;
    let base = Scene::porcine_default();
    let times: Vec<f64> = (0..150).map(|k| -0.005 + k as f64 / 640.0).collect();
    let target = RecordedTarget {
        dx_mm: vec![0.0; times.len()],
        sigma_mm: vec![1e-3; times.len()],
        p1_mm: Vec::new(),
        times_from_stop_s: times.clone(),
        exposure_s: base.camera.exposure.si(),
        source: "scan".into(),
    };
    let choice = choose_engine(&request(&base, target), &Progress::none()).unwrap();
    let keys: Vec<String> = specs().iter().map(|p| p.key.clone()).collect();
    let model = overshoot_core::fit::scene_model::SceneTraceModel::new(
        base.clone(),
        None,
        keys,
        choice.engine,
        times.clone(),
        base.camera.exposure.si(),
    )
    .unwrap();
    let modulus = draw_truths(2026, FIVE_TRUTHS)[1].modulus_pa;
    let c_values: Vec<f64> = (0..=20).map(|k| 7.2 * 1.002f64.powi(k)).collect();
    let mut traces = Vec::new();
    for &c in &c_values {
        let mut out = vec![0.0; times.len()];
        model.evaluate(&[modulus, c, 0.0, 0.0], &mut out).unwrap();
        traces.push(out);
    }
    // RMS over the frames of each first difference (µm per step)
    let first: Vec<f64> = traces
        .windows(2)
        .map(|w| {
            let ss: f64 = w[1].iter().zip(&w[0]).map(|(a, b)| (a - b).powi(2)).sum();
            1e3 * (ss / times.len() as f64).sqrt()
        })
        .collect();
    let second: Vec<f64> = traces
        .windows(3)
        .map(|w| {
            let ss: f64 = (0..times.len())
                .map(|i| (w[2][i] - 2.0 * w[1][i] + w[0][i]).powi(2))
                .sum();
            1e3 * (ss / times.len() as f64).sqrt()
        })
        .collect();
    println!("C_min values {c_values:.4?}");
    println!("RMS first differences (µm per 0.2 % step): {first:.4?}");
    println!("RMS second differences (µm): {second:.4?}");
    let mean_first = first.iter().sum::<f64>() / first.len() as f64;
    let worst_second = second.iter().copied().fold(0.0, f64::max);
    println!(
        "mean first difference {mean_first:.4} µm, worst second difference {worst_second:.4} µm"
    );
    // smooth: the second differences are a small fraction of the first
    assert!(
        worst_second < 0.2 * mean_first,
        "the trace is not smooth in C_min: worst second difference {worst_second:.4} µm against a mean first difference of {mean_first:.4} µm"
    );
}

#[test]
#[ignore = "slow (≈ 20 min in release): reads the recordings a run of the calibration above left (OVERSHOOT_CHAIN_DIR=/tmp/overshoot-fit-chain-PID) and fits each three ways on the fast model; run by hand"]
fn the_detectors_error_against_white_noise_of_its_size() {
    // Is the calibration's shortfall the detector's error structure? Each
    // recording's frames are fitted (fast model, no closing check) with
    // (a) the detector's Δx; (b) the unbiased Δx (exposure-mean centres,
    // from the truth) plus white Gaussian noise of the detector's own RMS
    // error per σ; (c) the unbiased Δx plus the detector's own errors
    // shuffled in time (their distribution kept, their order against the
    // trajectory destroyed). If (b) and (c) cover and (a) does not, the
    // errors' order along the trajectory is what biases the fit.
    let Ok(dir) = std::env::var("OVERSHOOT_CHAIN_DIR") else {
        println!("OVERSHOOT_CHAIN_DIR not set: nothing to do");
        return;
    };
    let root = PathBuf::from(dir);
    let base = Scene::porcine_default();
    let truths = draw_truths(2026, TRUTHS);
    let exposure = base.camera.exposure.si();
    let recorded: Vec<RecordedTarget> = (0..TRUTHS)
        .map(|k| {
            RecordedTarget::from_recording(
                &root.join(format!("truth{k}_seed0")).join("recording"),
                exposure,
            )
            .unwrap()
            .target
        })
        .collect();
    let fast_request = |target: RecordedTarget| SceneFitRequest {
        full_check: false,
        space_mapping: false,
        ..request(&base, target)
    };
    let choice = choose_engine(&fast_request(recorded[0].clone()), &Progress::none()).unwrap();
    let engine = choice.engine;
    let variants = ["detector", "white noise", "shuffled errors"];
    let mut covered = [[0usize; 2]; 3];
    let mut z_e: [Vec<f64>; 3] = Default::default();
    for (k, truth) in truths.iter().enumerate() {
        let truth_dir = root.join(format!("truth{k}_seed0")).join("truth");
        let ideal = with_truth_dx(&recorded[k], &truth_dir, "dx_exposure_mm");
        // the detector's errors in units of its σ, where both exist
        let errors: Vec<(usize, f64)> = (0..ideal.dx_mm.len())
            .filter(|&i| recorded[k].dx_mm[i].is_finite() && ideal.dx_mm[i].is_finite())
            .map(|i| {
                (
                    i,
                    (recorded[k].dx_mm[i] - ideal.dx_mm[i]) / recorded[k].sigma_mm[i],
                )
            })
            .collect();
        let rms = (errors.iter().map(|e| e.1 * e.1).sum::<f64>() / errors.len() as f64).sqrt();
        let mut rng = Rng::new(7000 + k as u64);
        let mut white = ideal.clone();
        for &(i, _) in &errors {
            white.dx_mm[i] += rms * recorded[k].sigma_mm[i] * rng.normal();
        }
        let mut order: Vec<usize> = (0..errors.len()).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        let mut shuffled = ideal.clone();
        for (slot, &(i, _)) in errors.iter().enumerate() {
            shuffled.dx_mm[i] += errors[order[slot]].1 * recorded[k].sigma_mm[i];
        }
        let mut line = format!(
            "truth {k} (E {:.2} kPa, C_min {:.3}): detector error RMS {rms:.2} σ;",
            1e-3 * truth.modulus_pa,
            truth.c_min_pa_s
        );
        for (v, target) in [recorded[k].clone(), white, shuffled]
            .into_iter()
            .enumerate()
        {
            let choice = reuse(&engine);
            let r = fit_scene_with(&fast_request(target), choice, &Progress::none()).unwrap();
            let (e, c) = (&r.report.params[MODULUS_KEY], &r.report.params[C_MIN_KEY]);
            let ce = covers(&r.report, MODULUS_KEY, truth.modulus_pa);
            let cc = covers(&r.report, C_MIN_KEY, truth.c_min_pa_s);
            covered[v][0] += usize::from(ce);
            covered[v][1] += usize::from(cc);
            // the error in units of the profile interval's half-width / 1.96
            let half = 0.5 * (e.ci95[1] - e.ci95[0]) / 1.96;
            let z = (e.value - truth.modulus_pa) / half;
            z_e[v].push(z);
            line += &format!(
                " {}: E {z:+.2} s.e.{}, C_min {:+.2} s.e.{} (χ²_red {:.2});",
                variants[v],
                if ce { "" } else { " MISSED" },
                (c.value - truth.c_min_pa_s) / (0.5 * (c.ci95[1] - c.ci95[0]) / 1.96),
                if cc { "" } else { " MISSED" },
                r.report.chi2_red
            );
        }
        println!("{line}");
    }
    for v in 0..3 {
        let rms = (z_e[v].iter().map(|z| z * z).sum::<f64>() / z_e[v].len() as f64).sqrt();
        println!(
            "{}: E covered {}/{TRUTHS}, C_min {}/{TRUTHS}; RMS of E's error in standard errors {rms:.2}",
            variants[v], covered[v][0], covered[v][1]
        );
    }
}
