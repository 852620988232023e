//! `overshoot-cli bench diagnose [--scene S] --datasets N --seed S --out DIR`:
//! the blind benchmark of the diagnosis (`overshoot_core::diagnosis::bench`
//! has the classes, the generator-only effects and the scorer).
//!
//! For dataset `k` (`DIR/NNN/`): the truth is drawn (`truth.json`, read
//! only by the scorer), the recording is made by the **full chain** —
//! the full FE model with the withheld scene values (or the base motion
//! with a generator-only change), exact optics, the renderer with sensor
//! noise and a 1 ms stop jitter, written as PNG frames — into `fit/` and,
//! with other noise and jitter seeds, `held_out/`. The diagnosis then
//! reads both recordings through the detector, on a fast model built once
//! for the base scene (its build time is reported apart), and its verdict
//! goes to `result.json`. Datasets already generated or diagnosed are
//! reused, so an interrupted run continues: every file is written
//! atomically and each recording folder is written into `SUB.partial` and
//! renamed when whole (`overshoot_core::atomic_io`), so what is there is
//! complete. `DIR/score.json` and the
//! printed table hold the figures.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::atomic_io::{StagedDir, write_atomic};
use overshoot_core::diagnosis::bench::{
    DatasetClass, DatasetResult, DatasetTruth, draw_dataset, score,
};
use overshoot_core::diagnosis::{DiagnosisRequest, diagnose_with, diagnosis_fast_model};
use overshoot_core::fit::scene_model::{Engine, SceneTraceModel};
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::keys::set_si_all;
use overshoot_core::scene::{MeshPreset, Scene};
use overshoot_core::synth::{
    Effects, Motion, MotionSettings, RecordingSettings, solve_motion, write_experiment,
};

use crate::commands::fit::load_target;

#[derive(Args)]
pub struct BenchDiagnoseArgs {
    /// The calibrated base scene (default: the bundled porcine scene with
    /// the zonular modulus at 95 kPa, the bundled recording's fit).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Number of datasets.
    #[arg(long, default_value_t = 8)]
    pub datasets: usize,
    /// Seed of the draws (and of the datasets' noise seeds).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (datasets are cached in it).
    #[arg(long)]
    pub out: PathBuf,
    /// Generate the datasets only.
    #[arg(long)]
    pub generate_only: bool,
    /// Registry terms to test, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub candidates: Vec<String>,
    /// Screen the full-model terms too (as `diagnose` does by default;
    /// off here by default: ≈ 11 full FE runs per dataset, and the drawn
    /// terms are fast-model ones — the figures then cover the fast terms'
    /// competition only).
    #[arg(long)]
    pub full_screening: bool,
    /// Fit the candidates on the uncorrected fast model (no full FE run
    /// at each baseline; see `diagnose --no-space-mapping`).
    #[arg(long)]
    pub no_space_mapping: bool,
}

/// The recordings' camera window and length (as the tests' synth runs).
const CROP_PX: (u32, u32) = (256, 192);

fn base_scene(args: &BenchDiagnoseArgs) -> Result<Scene> {
    match &args.scene {
        Some(p) => Ok(Scene::load(p)?),
        None => Ok(set_si_all(
            &Scene::porcine_default(),
            &[("zonules.youngs_modulus", 95e3)],
        )?),
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Option<T> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// The motion a dataset's recordings show.
fn dataset_motion(
    truth: &DatasetTruth,
    scene: &Scene,
    base_motion: &Motion,
    effects: &Effects,
    progress: &Progress,
) -> Result<Motion> {
    let mut motion = match truth.class {
        DatasetClass::Null | DatasetClass::Outside => base_motion.clone(),
        _ => solve_motion(scene, None, effects, &MotionSettings::default(), progress)?,
    };
    if let Some(o) = &truth.outside {
        for (t, d) in motion.times_s.iter().zip(motion.dec_mm.iter_mut()) {
            *d += o.dec_mm(t - motion.t_stop_s);
        }
        motion.source = format!("{} + generator-only {}", motion.source, o.name());
    }
    Ok(motion)
}

/// What generation measured of a dataset (`generated.json`).
#[derive(serde::Serialize, serde::Deserialize)]
struct Generated {
    /// RMS of the clean Δx with the effect minus without, over the
    /// camera frames from 5 ms before the stop to the end (mm).
    effect_rms_mm: f64,
    generation_s: f64,
}

/// Generates dataset `truth` into `dir` unless it is there.
fn generate(
    truth: &DatasetTruth,
    base: &Scene,
    base_motion: &Motion,
    dir: &Path,
    progress: &Progress,
) -> Result<Generated> {
    let done = ["fit", "held_out"].iter().all(|sub| {
        dir.join(sub)
            .join("recording")
            .join("overshoot-video.json")
            .exists()
    });
    if done
        && dir.join("truth.json").exists()
        && let Some(g) = read_json::<Generated>(&dir.join("generated.json"))
    {
        return Ok(g);
    }
    let clock = Instant::now();
    let values: Vec<(&str, f64)> = truth
        .values_si
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .collect();
    let scene = set_si_all(base, &values)?;
    let mut effects = Effects::default();
    effects.set_from_str("stop_jitter_ms=1")?;
    if let Some(a) = truth.synth_stage_overshoot_deg {
        effects.set_from_str(&format!("stage_overshoot_deg={a}"))?;
    }
    let motion = dataset_motion(truth, &scene, base_motion, &effects, progress)?;
    for (sub, seed) in [("fit", truth.seed), ("held_out", truth.held_out_seed)] {
        if dir
            .join(sub)
            .join("recording")
            .join("overshoot-video.json")
            .exists()
        {
            continue;
        }
        let settings = RecordingSettings {
            seed,
            lead_s: 0.01,
            crop_px: Some(CROP_PX),
            max_frames: None,
            command: Some(format!(
                "overshoot-cli bench diagnose, dataset {}",
                truth.index
            )),
        };
        // Written into `SUB.partial` and renamed when complete, so a
        // recording that is there is whole.
        let staged = StagedDir::begin(
            &dir.join(sub),
            "overshoot-cli bench diagnose",
            &["recording", "truth"],
        )?;
        write_experiment(
            &scene,
            &motion,
            &effects,
            &settings,
            staged.path(),
            progress,
        )?;
        staged.publish()?;
    }
    write_atomic(
        &dir.join("truth.json"),
        serde_json::to_string_pretty(truth)?.as_bytes(),
    )?;
    let g = Generated {
        effect_rms_mm: effect_rms_mm(base, &motion, base_motion)?,
        generation_s: clock.elapsed().as_secs_f64(),
    };
    write_atomic(
        &dir.join("generated.json"),
        serde_json::to_string_pretty(&g)?.as_bytes(),
    )?;
    Ok(g)
}

/// RMS of the clean Δx of `with` minus `without` at 640 fps frames from
/// 5 ms before the stop to the end of the shorter motion (mm).
fn effect_rms_mm(scene: &Scene, with: &Motion, without: &Motion) -> Result<f64> {
    let end = with
        .times_s
        .last()
        .copied()
        .unwrap_or(0.0)
        .min(without.times_s.last().copied().unwrap_or(0.0));
    let fps = scene.camera.frame_rate.si();
    let n = ((end - 0.002 - (with.t_stop_s - 0.005)) * fps)
        .floor()
        .max(0.0) as usize;
    let tau: Vec<f64> = (0..n).map(|k| -0.005 + k as f64 / fps).collect();
    let model = SceneTraceModel::new(
        scene.clone(),
        None,
        Vec::new(),
        Engine::Full(ForwardOverrides::default()),
        tau,
        scene.camera.exposure.si(),
    )?;
    let a = model.trace_of(with, 0.0, 0.0);
    let b = model.trace_of(without, 0.0, 0.0);
    let (mut s2, mut k) = (0.0, 0usize);
    for (x, y) in a.iter().zip(&b) {
        if x.is_finite() && y.is_finite() {
            s2 += (x - y) * (x - y);
            k += 1;
        }
    }
    Ok(if k == 0 {
        f64::NAN
    } else {
        (s2 / k as f64).sqrt()
    })
}

pub fn run(args: BenchDiagnoseArgs) -> Result<()> {
    let base = base_scene(&args)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let report = |f: f64, stage: &str| {
        if !stage.is_empty() {
            eprint!("\r{:5.1} %  {stage:<60}", 100.0 * f);
        }
    };
    let progress = Progress::new(&report, None);
    let clock = Instant::now();
    eprintln!("base motion (full FE, coarse preset)");
    let base_motion = solve_motion(
        &base,
        None,
        &Effects::default(),
        &MotionSettings::default(),
        &progress,
    )?;
    eprintln!("\nbase motion: {:.1} s", clock.elapsed().as_secs_f64());
    let truths: Vec<DatasetTruth> = (0..args.datasets)
        .map(|k| draw_dataset(k, args.seed))
        .collect();
    let mut generated = Vec::new();
    for t in &truths {
        let dir = args.out.join(format!("{:03}", t.index));
        let g = generate(t, &base, &base_motion, &dir, &progress)
            .with_context(|| format!("generating dataset {}", t.index))?;
        eprintln!(
            "\ndataset {:03} ({:?} {}): effect RMS {:.2} µm, generated in {:.1} s",
            t.index,
            t.class,
            t.expected(),
            1e3 * g.effect_rms_mm,
            g.generation_s
        );
        generated.push(g);
    }
    if args.generate_only {
        return Ok(());
    }
    let exposure = base.camera.exposure.si();
    let first = load_target(&args.out.join("000/fit/recording"), exposure)?;
    let mut request = DiagnosisRequest::new(base.clone(), first);
    request.candidates = args.candidates.clone();
    request.full_screening = args.full_screening;
    request.space_mapping = !args.no_space_mapping;
    request.overrides = ForwardOverrides {
        preset: Some(MeshPreset::Coarse),
        ..Default::default()
    };
    let c = Instant::now();
    let fast = diagnosis_fast_model(&request, &progress)?;
    let build_s = c.elapsed().as_secs_f64();
    eprintln!(
        "\nfast model: {build_s:.1} s, dimension {}",
        fast.parametric().dimension()
    );
    let mut results = Vec::new();
    for (t, g) in truths.iter().zip(&generated) {
        let dir = args.out.join(format!("{:03}", t.index));
        if let Some(r) = read_json::<DatasetResult>(&dir.join("result.json")) {
            results.push(r);
            continue;
        }
        let c = Instant::now();
        let outcome = (|| -> Result<DatasetResult> {
            request.target = load_target(&dir.join("fit/recording"), exposure)?;
            request.held_out = vec![load_target(&dir.join("held_out/recording"), exposure)?];
            let d = diagnose_with(&request, &fast, &progress)?;
            write_atomic(
                &dir.join("diagnosis.json"),
                serde_json::to_string_pretty(&d)?.as_bytes(),
            )?;
            let sigma = overshoot_core::diagnosis::noise::median(&d.traces.sigma_mm);
            Ok(DatasetResult {
                index: t.index,
                verdict: d.verdict.effect.clone(),
                ranking: d.ranking.iter().map(|c| c.effect.clone()).collect(),
                values_si: d
                    .verdict
                    .params
                    .iter()
                    .map(|(k, p)| (k.clone(), p.value))
                    .collect(),
                held_out_um: d
                    .held_out
                    .as_ref()
                    .map(|h| [h.gap_before_um, h.gap_after_um]),
                snr: g.effect_rms_mm / sigma,
                wall_s: d.wall_s,
                error: None,
            })
        })();
        let r = outcome.unwrap_or_else(|e| DatasetResult {
            index: t.index,
            verdict: String::new(),
            ranking: Vec::new(),
            values_si: Default::default(),
            held_out_um: None,
            snr: f64::NAN,
            wall_s: c.elapsed().as_secs_f64(),
            error: Some(format!("{e:#}")),
        });
        eprintln!(
            "\ndataset {:03}: expected {}, verdict {} ({:.0} s){}",
            t.index,
            t.expected(),
            r.verdict,
            r.wall_s,
            r.error
                .as_ref()
                .map_or(String::new(), |e| format!(" — error: {e}"))
        );
        write_atomic(
            &dir.join("result.json"),
            serde_json::to_string_pretty(&r)?.as_bytes(),
        )?;
        results.push(r);
    }
    let s = score(&truths, &results);
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "score": s,
        "fast_model_build_s": build_s,
        "fast_model_dimension": fast.parametric().dimension(),
        "seed": args.seed,
    }))?;
    write_atomic(&args.out.join("score.json"), text.as_bytes())?;
    println!("| # | class | expected | verdict | ok | SNR | held-out reduction | s |");
    println!("|---:|---|---|---|---|---:|---:|---:|");
    for r in &s.rows {
        println!(
            "| {} | {:?} | {} | {} | {} | {:.1} | {} | {:.0} |",
            r.index,
            r.class,
            r.expected,
            r.verdict,
            if r.correct { "yes" } else { "no" },
            r.snr,
            r.held_out_reduction_pct
                .map_or("—".into(), |p| format!("{p:.0} %")),
            r.wall_s
        );
    }
    println!(
        "\n{} datasets ({} failed): top-1 at SNR ≥ 3 {:.2} (n {}), top-1 all terms {:.2}, top-2 pairs {:.2}, null false alarms {:.2}, outside → unexplained {:.2}, median held-out gap reduction {:.0} %, median parameter error {:.1} %, median {:.0} s per diagnosis (fast model build {build_s:.0} s once)",
        s.datasets,
        s.failed,
        s.top1_snr_ge_3,
        s.n_snr_ge_3,
        s.top1_all_terms,
        s.top2_pairs,
        s.null_false_alarm,
        s.outside_unexplained,
        s.median_held_out_reduction_pct,
        100.0 * s.median_param_rel_error,
        s.median_wall_s
    );
    Ok(())
}
