//! `overshoot-cli fit SCENE --target RECORDING|trace.csv --param KEY=LO..HI
//! [--param …] [--window-s A..B] --out DIR [--json]`: calibrate scene
//! values against a recorded Δx_P4−P1 trace (`overshoot_core::fit`).
//!
//! The target is a recording (frame folder, multi-page TIFF, MRAW: analysed
//! as `analyze-video` does, aligned by its P1 track) or the `trace.csv` of
//! `analyze-video` (columns `t_from_stop_s`, `dx_mm`, `sigma_dx_mm`). The
//! nuisance parameters `stop_offset_s` and `dx_baseline` are added unless
//! given (`--param stop_offset_s=-3ms..3ms`). `DIR` receives `fit.json`,
//! `residuals.csv`, `fitted_scene.toml` and `fit.png` (data, fit and
//! residuals); nothing is written when the inputs are refused.
//!
//! A `features.json` target (`overshoot_core::fit::feature_target`, e.g.
//! `assets/study_table2_features.json`) fits overshoot features instead
//! (`fit::feature_fit`): no nuisances, no window; `fit.json` gets the
//! feature table, `residuals.csv` one row per feature, and no plot.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use overshoot_core::atomic_io::write_named_set_atomic;
use overshoot_core::fit::feature_fit::{FeatureFitRequest, fit_features};
use overshoot_core::fit::feature_target::FeatureTarget;
use overshoot_core::fit::outputs::{feature_fit_files, fit_files};
use overshoot_core::fit::scene_fit::{RecordedTarget, SceneFitRequest, fit_scene};
use overshoot_core::fit::scene_model::{BASELINE_KEY, STOP_OFFSET_KEY};
use overshoot_core::fit::{FitOptions, ParamSpec};
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};

use super::purkinje_trace::HeaderCsv;

#[derive(Args)]
pub struct FitArgs {
    /// The scene whose values are fitted.
    pub scene: PathBuf,
    /// A recording (folder, TIFF, .cih/.cihx), analyze-video's trace.csv, or a features.json.
    #[arg(long)]
    pub target: PathBuf,
    /// A fitted value: KEY=LO..HI with units, e.g. zonules.youngs_modulus=10kPa..2MPa.
    #[arg(long = "param", required = true)]
    pub params: Vec<String>,
    /// Keep samples in this window of the stop axis, e.g. -0.005..0.15 (s).
    #[arg(long)]
    pub window_s: Option<String>,
    /// Mesh preset of the model runs.
    #[arg(long, default_value = "coarse")]
    pub preset: String,
    /// Use the full FE model for every evaluation (slow).
    #[arg(long)]
    pub full_model: bool,
    /// Skip the closing full FE run at the optimum.
    #[arg(long)]
    pub no_full_check: bool,
    /// After the closing check, keep the fast model's optimum instead of
    /// correcting the fast model by the full model's motion and refitting
    /// (output space mapping: one or two more full runs).
    #[arg(long)]
    pub no_space_mapping: bool,
    /// Output directory (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Print fit.json on stdout.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn parse_window(text: &str) -> Result<(f64, f64)> {
    let (a, b) = text.split_once("..").with_context(|| {
        format!("--window-s {text}: expected A..B in seconds, e.g. -0.005..0.15")
    })?;
    let (a, b): (f64, f64) = (
        a.trim()
            .parse()
            .with_context(|| format!("--window-s: `{a}` is not a number"))?,
        b.trim()
            .parse()
            .with_context(|| format!("--window-s: `{b}` is not a number"))?,
    );
    if a.is_nan() || b.is_nan() || a >= b {
        bail!("--window-s {text}: the start must be before the end");
    }
    Ok((a, b))
}

/// The recorded trace on the stop axis.
pub(crate) fn load_target(path: &Path, exposure_s: f64) -> Result<RecordedTarget> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        return Ok(RecordedTarget::from_trace_csv(
            &HeaderCsv::read(path)?,
            exposure_s,
        )?);
    }
    let read = RecordedTarget::from_recording(path, exposure_s)?;
    if let Some(note) = read.truncation_note {
        eprintln!("warning: {note}");
    }
    Ok(read.target)
}

pub fn run(args: FitArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    let preset: MeshPreset = args
        .preset
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--preset: {e}"))?;
    let mut params = Vec::new();
    for text in &args.params {
        params.push(ParamSpec::parse(text).with_context(|| format!("--param {text}"))?);
    }
    let is_features = args
        .target
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_features {
        return run_features(&args, scene, preset, params);
    }
    if !params.iter().any(|p| p.key == STOP_OFFSET_KEY) {
        params.push(ParamSpec::parse(&format!("{STOP_OFFSET_KEY}=-3ms..3ms"))?.nuisance());
    }
    if !params.iter().any(|p| p.key == BASELINE_KEY) {
        params.push(ParamSpec::parse(&format!("{BASELINE_KEY}=-0.5mm..0.5mm"))?.nuisance());
    }
    let window_s = match &args.window_s {
        Some(w) => Some(parse_window(w)?),
        None => Some((-0.005, f64::INFINITY)),
    };
    let target = load_target(&args.target, scene.camera.exposure.si())?;
    let request = SceneFitRequest {
        scene_dir: args.scene.parent().map(Path::to_path_buf),
        scene: scene.clone(),
        params,
        target,
        window_s,
        overrides: ForwardOverrides {
            preset: Some(preset),
            ..Default::default()
        },
        allow_fast: !args.full_model,
        refine_above: 0.02,
        full_check: !args.no_full_check,
        space_mapping: !args.no_space_mapping,
        options: FitOptions::for_recording(),
        fast_options: ParametricOptions::default(),
    };
    let progress = Progress::new(&progress_line, None);
    let result = fit_scene(&request, &progress)?;
    eprintln!();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    // One set: an interruption leaves every earlier output as it was.
    let files = fit_files(&result)?;
    let text = String::from_utf8_lossy(&files.last().expect("fit.json").1).into_owned();
    write_named_set_atomic(&args.out, files)?;
    if args.json {
        println!("{text}");
    } else {
        let r = &result.report;
        print_params(r);
        println!(
            "χ²_red {:.3}  R² {:.4}  AIC {:.1}  BIC {:.1}  {} evaluations, {:.1} s",
            r.chi2_red, r.r2, r.aic, r.bic, r.evaluations, result.wall_s
        );
        for w in r.warning_messages() {
            println!("warning: {w}");
        }
        println!("model: {}; wrote {}", result.model, args.out.display());
    }
    Ok(())
}

/// The fitted parameters, one line each: value ± standard error, the 95 %
/// interval and the identifiability.
fn print_params(r: &overshoot_core::fit::FitReport) {
    for key in &r.order {
        if let Some(p) = r.param(key) {
            println!(
                "{key:<32} {:>12.6e} ± {:.3e} {}  95 % [{:.4e}, {:.4e}]  identifiability {:.2}",
                p.value, p.stderr, p.unit, p.ci95[0], p.ci95[1], p.identifiability
            );
        }
    }
}

/// The progress line of a fit on standard error.
fn progress_line(f: f64, stage: &str) {
    if !stage.is_empty() {
        eprint!("\r{:5.1} %  {stage:<60}", 100.0 * f);
    }
}

/// A fit to a `features.json` target (see the module doc).
fn run_features(
    args: &FitArgs,
    scene: Scene,
    preset: MeshPreset,
    params: Vec<ParamSpec>,
) -> Result<()> {
    if args.window_s.is_some() {
        bail!("--window-s: a features target has no time window");
    }
    let text = std::fs::read_to_string(&args.target)
        .with_context(|| format!("reading {}", args.target.display()))?;
    let target = FeatureTarget::parse(&text)
        .with_context(|| format!("features target {}", args.target.display()))?;
    let request = FeatureFitRequest {
        scene_dir: args.scene.parent().map(Path::to_path_buf),
        scene,
        params,
        target,
        overrides: ForwardOverrides {
            preset: Some(preset),
            ..Default::default()
        },
        allow_fast: !args.full_model,
        refine_above: 0.02,
        full_check: !args.no_full_check,
        options: FitOptions::default(),
        fast_options: ParametricOptions::default(),
    };
    let progress = Progress::new(&progress_line, None);
    let result = fit_features(&request, &progress)?;
    eprintln!();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let files = feature_fit_files(&result)?;
    let text = String::from_utf8_lossy(&files.last().expect("fit.json").1).into_owned();
    write_named_set_atomic(&args.out, files)?;
    if args.json {
        println!("{text}");
        return Ok(());
    }
    let r = &result.report;
    print_params(r);
    println!(
        "{:<10} {:>5} {:>11} {:>11} {:>11} {:>9} {:>11}",
        "feature", "unit", "target", "before", "fitted", "error %", "full model"
    );
    for f in &result.features {
        println!(
            "{:<10} {:>5} {:>11.5} {:>11.5} {:>11.5} {:>9.2} {:>11}",
            f.name,
            f.unit,
            f.target,
            f.before,
            f.fitted,
            f.error_pct,
            f.full_model.map_or("—".into(), |v| format!("{v:.5}"))
        );
    }
    println!(
        "χ²_red {:.3}  largest |tilt| {:.2}°  {} evaluations, {:.1} s",
        r.chi2_red, result.max_tilt_deg, r.evaluations, result.wall_s
    );
    for w in r.warning_messages() {
        println!("warning: {w}");
    }
    println!("model: {}; wrote {}", result.model, args.out.display());
    Ok(())
}
