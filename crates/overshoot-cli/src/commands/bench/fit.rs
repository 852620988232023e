//! `overshoot-cli bench fit`: a fit of the bundled synthetic recording end
//! to end (target analysis, the fast model's build, the fit), with the
//! closing full FE run reported apart, and the same fit's cost on the full
//! model side by side (measured with `--full-fit`, else estimated from one
//! full evaluation and labelled so).
//!
//! Default fit: the zonular modulus and the minimum of the damping
//! function C(t) (`damping.points[1].value`) of the porcine scene, plus the
//! nuisances stop offset and Δx baseline (four parameters, two physical),
//! against `assets/synthetic_porcine/recording` (truth: E = 95 kPa, the
//! scene's damping). Figures: the build and its stages, evaluations, the
//! time per evaluation split into motion and optics, the recovered values,
//! peak RSS.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::fit::scene_fit::{SceneFitRequest, choose_engine, fit_scene_with};
use overshoot_core::fit::scene_model::{BASELINE_KEY, STOP_OFFSET_KEY};
use overshoot_core::fit::{FitOptions, ParamSpec};
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};
use serde_json::json;

use super::fsi_porcine::peak_rss_mib;
use crate::commands::fit::load_target;

#[derive(Args)]
pub struct BenchFitArgs {
    /// The scene fitted.
    #[arg(long, default_value = "scenes/porcine_ex_vivo_2024.toml")]
    pub scene: PathBuf,
    /// The recording (or trace.csv) fitted.
    #[arg(long, default_value = "assets/synthetic_porcine/recording")]
    pub target: PathBuf,
    /// Fitted values (KEY=LO..HI); default: the modulus and C_min.
    #[arg(long = "param")]
    pub params: Vec<String>,
    /// Relative snapshot energy the fast model's second stage may leave out.
    #[arg(long)]
    pub pod_tolerance: Option<f64>,
    /// Largest output deviation the second stage may add (0 = keep the
    /// energy tolerance's dimension).
    #[arg(long)]
    pub output_tolerance: Option<f64>,
    /// Krylov states per sequence of the fast model.
    #[arg(long)]
    pub states: Option<usize>,
    /// Moduli of the fast model's first stage (0 = automatic).
    #[arg(long)]
    pub moduli: Option<usize>,
    /// Also run the same fit on the full FE model (slow: minutes per evaluation batch).
    #[arg(long)]
    pub full_fit: bool,
    /// Skip the closing full FE run.
    #[arg(long)]
    pub no_full_check: bool,
    /// Keep the fast optimum after the closing check (no output space mapping).
    #[arg(long)]
    pub no_space_mapping: bool,
    /// Only build the fast model and time this many evaluations (lean and
    /// recorded stepper alternated, optics apart) at points across the box;
    /// no fit.
    #[arg(long)]
    pub evaluations_only: Option<usize>,
    /// With --evaluations-only: compare this many of the points with full FE runs.
    #[arg(long, default_value_t = 0)]
    pub check_points: usize,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

pub fn run(args: BenchFitArgs) -> Result<()> {
    let load_before = load_average();
    let clock = Instant::now();
    let scene = Scene::load(&args.scene)?;
    let texts = if args.params.is_empty() {
        vec![
            "zonules.youngs_modulus=10kPa..2MPa".to_string(),
            "damping.points[1].value=1Pa*s..50Pa*s".to_string(),
        ]
    } else {
        args.params.clone()
    };
    let mut params = Vec::new();
    for t in &texts {
        params.push(ParamSpec::parse(t).with_context(|| format!("--param {t}"))?);
    }
    params.push(ParamSpec::parse(&format!("{STOP_OFFSET_KEY}=-3ms..3ms"))?.nuisance());
    params.push(ParamSpec::parse(&format!("{BASELINE_KEY}=-0.5mm..0.5mm"))?.nuisance());
    let t_target = Instant::now();
    let target = load_target(&args.target, scene.camera.exposure.si())?;
    let target_s = t_target.elapsed().as_secs_f64();
    let defaults = ParametricOptions::default();
    let fast_options = ParametricOptions {
        pod_tolerance: args.pod_tolerance.unwrap_or(defaults.pod_tolerance),
        output_tolerance: args.output_tolerance.unwrap_or(defaults.output_tolerance),
        states_per_sequence: args.states.unwrap_or(defaults.states_per_sequence),
        moduli: args.moduli.unwrap_or(defaults.moduli),
        ..defaults
    };
    let mut request = SceneFitRequest {
        scene_dir: args.scene.parent().map(|p| p.to_path_buf()),
        scene,
        params,
        target,
        window_s: Some((-0.005, f64::INFINITY)),
        overrides: ForwardOverrides {
            preset: Some(MeshPreset::Coarse),
            ..Default::default()
        },
        allow_fast: true,
        refine_above: f64::INFINITY,
        full_check: !args.no_full_check,
        space_mapping: !args.no_space_mapping,
        options: FitOptions::for_recording(),
        fast_options,
    };
    let quiet = |_: f64, _: &str| {};
    let progress = Progress::new(&quiet, None);
    let t_build = Instant::now();
    let choice = choose_engine(&request, &progress)?;
    let build_s = t_build.elapsed().as_secs_f64();
    let build = choice.fast_build.clone();
    if let Some(n) = args.evaluations_only {
        return evaluations_only(
            &request,
            choice,
            n,
            args.check_points,
            build_s,
            &load_before,
        );
    }
    let result = fit_scene_with(&request, choice, &progress)?;
    let check_s = result.full_model_check.as_ref().map_or(0.0, |c| c.wall_s);
    let fast_total_s = clock.elapsed().as_secs_f64() - check_s;
    // the fast fit's own figures; the closing check's fits are in check_s
    let fast_fit = result.fast_report.as_ref().unwrap_or(&result.report);
    let times = result.first_evaluation_times;
    let per_eval_ms = |s: f64| 1e3 * s / times.evaluations.max(1) as f64;
    let mut full = serde_json::Value::Null;
    if args.full_fit {
        request.allow_fast = false;
        request.full_check = false;
        let t = Instant::now();
        let choice = choose_engine(&request, &progress)?;
        let r = fit_scene_with(&request, choice, &progress)?;
        full = json!({
            "measured": true,
            "wall_s": t.elapsed().as_secs_f64(),
            "evaluations": r.evaluation_times.evaluations,
            "motion_ms_per_evaluation": 1e3 * r.evaluation_times.motion_s / r.evaluation_times.evaluations.max(1) as f64,
            "values": r.report.x_si,
        });
    } else if let Some(c) = &result.full_model_check {
        full = json!({
            "measured": false,
            "note": "estimated: the closing full run's time × the fast fit's evaluations",
            "estimated_wall_s": c.full_run_s * times.evaluations as f64,
        });
    }
    let params: serde_json::Map<String, serde_json::Value> = result
        .report
        .params
        .iter()
        .chain(&result.report.nuisance)
        .map(|(k, p)| {
            (
                k.clone(),
                json!({"value": p.value, "ci95": p.ci95, "unit": p.unit}),
            )
        })
        .collect();
    let figures = json!({
        "load_before": load_before,
        "load_after": load_average(),
        "target_analysis_s": target_s,
        "fast_build_s": build_s,
        "fast_build": build,
        "evaluations": times.evaluations,
        "motion_ms_per_evaluation": per_eval_ms(times.motion_s),
        "optics_ms_per_evaluation": per_eval_ms(times.optics_s),
        "fit_s": fast_fit.wall_s,
        "end_to_end_s": fast_total_s,
        "closing_full_run_s": check_s,
        "full_model_check": result.full_model_check,
        "chi2_red": result.report.chi2_red,
        "params": params,
        "full_model_fit": full,
        "peak_rss_mib": peak_rss_mib(),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&figures)?);
    } else {
        println!(
            "bench fit: {} → {}",
            args.scene.display(),
            args.target.display()
        );
        println!(
            "  load average before {load_before}, after {}",
            load_average()
        );
        println!("  target analysis       {target_s:8.2} s");
        if let Some(b) = &build {
            println!(
                "  fast model build      {build_s:8.2} s (pilot {:.1}, Krylov {:.1}, basis {:.1}, training {:.1}; {} moduli, {} → {} dimensions)",
                b.pilot_s,
                b.krylov_s,
                b.basis_s,
                b.training_s,
                b.moduli_pa.len(),
                b.first_stage_dimension,
                b.dimension
            );
        }
        println!(
            "  fit                   {:8.2} s, {} evaluations: motion {:.2} ms + optics {:.2} ms each",
            fast_fit.wall_s,
            times.evaluations,
            per_eval_ms(times.motion_s),
            per_eval_ms(times.optics_s)
        );
        println!("  end to end (no check) {fast_total_s:8.2} s");
        if let Some(c) = &result.full_model_check {
            println!(
                "  closing check         {:8.2} s (the full FE run {:.2} s), deviation {:.3} %",
                c.wall_s,
                c.full_run_s,
                100.0 * c.history_deviation
            );
            if let Some(m) = &c.space_mapping {
                println!(
                    "  space mapping: {} full runs, {}, steps (largest shift in s.e.): {}",
                    m.full_runs,
                    if m.converged {
                        "converged"
                    } else {
                        "NOT converged"
                    },
                    m.steps
                        .iter()
                        .map(|s| format!("{:.2}", s.max_shift_stderr))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        if result.fast_report.is_some() {
            println!("  the fast model's fit:");
            for (k, p) in fast_fit.params.iter().chain(&fast_fit.nuisance) {
                println!(
                    "    {k} = {:.6e} [{:.6e}, {:.6e}] {}",
                    p.value, p.ci95[0], p.ci95[1], p.unit
                );
            }
            println!("  after the closing check ({}):", result.model);
        }
        for (k, p) in result.report.params.iter().chain(&result.report.nuisance) {
            println!(
                "  {k} = {:.6e} [{:.6e}, {:.6e}] {}",
                p.value, p.ci95[0], p.ci95[1], p.unit
            );
        }
        println!(
            "  χ²_red {:.3}; peak RSS {:.0} MiB",
            result.report.chi2_red,
            peak_rss_mib().unwrap_or(f64::NAN)
        );
        println!("  full-model fit: {full}");
    }
    Ok(())
}

/// `--evaluations-only`: the fast model's evaluation time, the lean and
/// the recorded stepper alternated point by point, and the optics of a
/// camera trace apart; optionally the deviation from full FE runs.
fn evaluations_only(
    request: &SceneFitRequest,
    choice: overshoot_core::fit::scene_fit::EngineChoice,
    n: usize,
    check_points: usize,
    build_s: f64,
    load_before: &str,
) -> Result<()> {
    use overshoot_core::fit::scene_model::{Engine, SceneTraceModel, full_motion};
    use overshoot_core::model::fast::halton;
    use overshoot_core::scene::keys::set_si;
    use overshoot_core::study::history_deviation::{CameraSampling, pose_deviation};
    let Engine::Fast(fast) = &choice.engine else {
        anyhow::bail!(
            "the fast model was not chosen: {:?}",
            choice.full_model_reason
        );
    };
    let physical: Vec<&ParamSpec> = request.params.iter().filter(|p| !p.nuisance).collect();
    let keys: Vec<String> = request.params.iter().map(|p| p.key.clone()).collect();
    let times = request.target.times_from_stop_s.clone();
    let model = SceneTraceModel::new(
        request.scene.clone(),
        None,
        keys,
        Engine::Fast(fast.clone()),
        times,
        request.target.exposure_s,
    )?;
    let (mut lean, mut recorded, mut optics, mut worst) =
        (Vec::new(), Vec::new(), Vec::new(), 0.0f64);
    for k in 0..n {
        let u = halton(31 + k, physical.len());
        let mut scene = request.scene.clone();
        for (p, &z) in physical.iter().zip(&u) {
            scene = set_si(&scene, &p.key, p.from_unit(z))?;
        }
        let point = fast.point(&scene)?;
        let c = Instant::now();
        fast.parametric().evaluate_recorded(&point)?;
        recorded.push(c.elapsed().as_secs_f64());
        let c = Instant::now();
        let motion = fast.motion(&scene)?;
        lean.push(c.elapsed().as_secs_f64());
        let c = Instant::now();
        let _ = model.trace_of(&motion, 0.0, 0.0);
        optics.push(c.elapsed().as_secs_f64());
        if k < check_points {
            let full = full_motion(&scene, request.scene_dir.clone(), &request.overrides)?;
            let d = pose_deviation(
                &motion.lens_poses(),
                &full.lens_poses(),
                CameraSampling::default(),
            );
            let w = d.as_ref().map_or(f64::NAN, |d| {
                d.dec_camera.max(d.tilt_camera).max(d.eq4_camera)
            });
            println!(
                "  point {k}: worst camera deviation {:.3} % ({d:?})",
                100.0 * w
            );
            worst = worst.max(w);
        }
    }
    let med = |v: Vec<f64>| 1e3 * super::median(v);
    let b = choice.fast_build.as_ref();
    println!(
        "fast model: build {build_s:.1} s ({} → {} dimensions, {} by energy); load before {load_before}, after {}",
        b.map_or(0, |b| b.first_stage_dimension),
        b.map_or(0, |b| b.dimension),
        b.map_or(0, |b| b.energy_dimension),
        load_average()
    );
    if let Some(b) = b {
        println!(
            "  build stages: pilot {:.1} s, Krylov {:.1} s, basis {:.1} s, training {:.1} s (truncation {:.1} s; {} training + {} validation points)",
            b.pilot_s,
            b.krylov_s,
            b.basis_s,
            b.training_s,
            b.truncation_s,
            b.training_points,
            b.validation_points
        );
        println!(
            "  basis: {} Krylov vectors at {} moduli; divergence {:.1} s, orthonormal {:.1} s, projection {:.1} s, slopes {:.1} s",
            b.raw_vectors,
            b.moduli_pa.len(),
            b.basis_divergence_s,
            b.basis_orthonormal_s,
            b.basis_project_s,
            b.basis_slopes_s
        );
        for t in &b.truncation {
            println!(
                "  truncation: dimension {:4}  worst output deviation {:.4} %",
                t.dimension,
                100.0 * t.worst_deviation
            );
        }
    }
    let (l, r) = (med(lean.clone()), med(recorded.clone()));
    println!(
        "evaluation (median of {n}): lean {l:.1} ms, recorded {r:.1} ms (ratio {:.2}); optics of {} samples {:.1} ms",
        l / r,
        request.target.times_from_stop_s.len(),
        med(optics)
    );
    if check_points > 0 {
        println!(
            "worst camera deviation over {check_points} points: {:.3} %",
            100.0 * worst
        );
    }
    Ok(())
}
