//! `overshoot-cli diagnose SCENE RECORDING|trace.csv [--held-out REC …]
//! [--param KEY=LO..HI …] [--candidates a,b] [--window-s A..B] --out DIR
//! [--json]`: where the model and the recording part, which effect term
//! explains it, how much of the gap it closes (`overshoot_core::diagnosis`).
//!
//! `DIR` receives `diagnosis.json` (keys `where`, `ranking`, `verdict`,
//! `held_out`, `untested`, `baseline`, `noise_scale`, …), `report.md`,
//! `where.png` (the residual's standardised excess per phase, red =
//! significant) and `traces.png` (data, the baseline fit in grey-blue and
//! the verdict's or best candidate's fit in orange, their residuals
//! below). Nothing is written when the inputs are refused.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::atomic_io::write_all_atomic;
use overshoot_core::diagnosis::{Diagnosis, DiagnosisRequest, diagnose};
use overshoot_core::fit::ParamSpec;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};

use super::fit::{load_target, parse_window};
use super::fit_plot::{bars_png, traces_png};

#[derive(Args)]
pub struct DiagnoseArgs {
    /// The scene (the baseline model).
    pub scene: PathBuf,
    /// The recording (folder, TIFF, .cih/.cihx) or analyze-video's trace.csv.
    pub target: PathBuf,
    /// Recordings of the same eye held out of the fit (the "how much" check).
    #[arg(long = "held-out")]
    pub held_out: Vec<PathBuf>,
    /// The baseline's free values (default: the zonular modulus and C_min).
    #[arg(long = "param")]
    pub params: Vec<String>,
    /// Registry terms to test, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub candidates: Vec<String>,
    /// Keep samples in this window of the stop axis (s), default -0.005..
    #[arg(long)]
    pub window_s: Option<String>,
    /// Mesh preset of the model runs.
    #[arg(long, default_value = "coarse")]
    pub preset: String,
    /// Output directory (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Fit Δx only, not the recording's P1 track (the globe channel).
    #[arg(long)]
    pub no_p1: bool,
    /// The detector's systematic P1 error (µm at the eye), added in
    /// quadrature to the P1 track's measured white noise.
    #[arg(long, default_value_t = overshoot_core::diagnosis::hypothesis::P1_SYSTEMATIC_FLOOR_UM)]
    pub p1_floor_um: f64,
    /// The detector's systematic Δx error (µm at the eye): a residual whose
    /// systematic part is within it counts as consistent with the
    /// measurement.
    #[arg(long, default_value_t = overshoot_core::diagnosis::run::DX_SYSTEMATIC_FLOOR_UM)]
    pub dx_floor_um: f64,
    /// Do not screen the terms the fast model cannot represent on the full
    /// FE model (they are then listed as untested).
    #[arg(long)]
    pub no_full_screening: bool,
    /// At most this many full FE runs for the screening (and a screened
    /// verdict's held-out check).
    #[arg(long, default_value_t = 20)]
    pub max_full_runs: usize,
    /// Print diagnosis.json on stdout.
    #[arg(long)]
    pub json: bool,
}

fn report_md(d: &Diagnosis, args: &DiagnoseArgs) -> String {
    let mut s = format!(
        "# Diagnosis of {} against {}\n\n**Verdict: `{}`** (confidence {:.2}) — {}\n\n",
        args.target.display(),
        args.scene.display(),
        d.verdict.effect,
        d.verdict.confidence,
        d.verdict.reason
    );
    for (k, p) in &d.verdict.params {
        s += &format!(
            "- `{k}` = {:.6e} {} (95 % [{:.4e}, {:.4e}])\n",
            p.value, p.unit, p.ci95[0], p.ci95[1]
        );
    }
    s += &format!(
        "\n{} samples ({} of them on the P1 channel); measured Δx noise = {:.2} × the detector's σ; baseline χ² {:.1} (in noise units), Δx gap {:.2} µm.\n\n",
        d.n_data, d.n_p1, d.noise_scale, d.baseline.chi2, d.baseline.gap_after_um
    );
    s += "## Where (baseline residual by phase)\n\n![where](where.png)\n\n| phase | channel | from (ms) | to (ms) | n | RMS (µm) | z | p | significant |\n|---|---|---:|---:|---:|---:|---:|---:|---|\n";
    for w in &d.where_ {
        s += &format!(
            "| {} | {} | {:.1} | {:.1} | {} | {:.2} | {:.1} | {:.2e} | {} |\n",
            w.phase.name(),
            w.channel,
            1e3 * w.from_s,
            1e3 * w.to_s,
            w.n,
            w.rms_um,
            w.z,
            w.p_value,
            if w.significant { "**yes**" } else { "no" }
        );
    }
    s += &features_md(d);
    s += "\n## Which (candidates ranked by ΔBIC)\n\n![traces](traces.png)\n\n| effect | model | ΔBIC | χ² | gap before → after (µm) | shrink | phases improved | Ljung–Box p | consistent with noise |\n|---|---|---:|---:|---|---:|---|---:|---|\n";
    for c in &d.ranking {
        s += &format!(
            "| `{}` | {} | {:.1} | {:.1} | {:.2} → {:.2} | {:.0} % | {} | {} | {} |\n",
            c.effect,
            c.engine,
            c.delta_bic,
            c.chi2,
            c.gap_before_um,
            c.gap_after_um,
            c.shrink_pct,
            c.phases_improved.join(", "),
            c.whiteness
                .map_or("—".into(), |w| format!("{:.2e}", w.p_value)),
            if c.consistent_with_noise { "yes" } else { "no" }
        );
    }
    if !d.untested.is_empty() {
        s += "\nNot tested:\n\n";
        for u in &d.untested {
            s += &format!("- `{}`: {}\n", u.effect, u.reason);
        }
    }
    s += "\n## How much\n\n";
    match &d.held_out {
        Some(h) => {
            s += &format!(
                "Held-out recordings: {} — median gap {:.2} µm before, {:.2} µm after.\n",
                h.recordings, h.gap_before_um, h.gap_after_um
            )
        }
        None => s += "No held-out recordings were given (`--held-out`).\n",
    }
    s += &format!(
        "\n{} model evaluations, {:.1} s (fast model build {:.1} s, dimension {}).\n",
        d.evaluations, d.wall_s, d.fast_build.total_s, d.fast_build.dimension
    );
    if let Some(f) = &d.full_screening {
        s += &format!(
            "Full-model screening ({}): {} full FE runs, {:.1} s of the total.\n",
            f.terms.join(", "),
            f.runs,
            f.wall_s
        );
    }
    s
}

/// The feature table of the report: the baseline's misfit by feature and
/// each feature's error after the verdict's (or the best) hypothesis.
fn features_md(d: &Diagnosis) -> String {
    if d.where_features.is_empty() {
        return "\n(No feature table: the features could not be computed on the recording or the model.)\n".into();
    }
    let after = d
        .ranking
        .iter()
        .find(|c| c.effect == d.verdict.effect)
        .or(d.ranking.first());
    let show = |v: Option<f64>, unit: &str| match (v, unit) {
        (None, _) => "—".to_string(),
        (Some(v), "mm") => format!("{:.2} µm", 1e3 * v),
        (Some(v), "s") => format!("{:.2} ms", 1e3 * v),
        (Some(v), "Hz") => format!("{v:.1} Hz"),
        (Some(v), _) => format!("{v:.3}"),
    };
    let mut s = format!(
        "\n## Where, by feature (baseline; σ from a bootstrap of the model trace)\n\n| feature | recorded | baseline | σ | z | significant | z after `{}` |\n|---|---:|---:|---:|---:|---|---:|\n",
        after.map_or("—", |c| c.effect.as_str())
    );
    for f in &d.where_features {
        let z_after = after
            .and_then(|c| c.features.iter().find(|g| g.feature == f.feature))
            .and_then(|g| g.z)
            .map_or("—".into(), |z| format!("{z:.1}"));
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            f.feature,
            show(f.recorded, f.unit),
            show(f.model, f.unit),
            show(f.sigma, f.unit),
            f.z.map_or("—".into(), |z| format!("{z:.1}")),
            if f.significant { "**yes**" } else { "no" },
            z_after
        );
    }
    s
}

pub fn run(args: DiagnoseArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    let preset: MeshPreset = args
        .preset
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--preset: {e}"))?;
    let target = load_target(&args.target, scene.camera.exposure.si())?;
    let mut request = DiagnosisRequest::new(scene.clone(), target);
    if !args.params.is_empty() {
        request.baseline = args
            .params
            .iter()
            .map(|t| ParamSpec::parse(t).with_context(|| format!("--param {t}")))
            .collect::<Result<_>>()?;
    }
    for h in &args.held_out {
        request.held_out.push(
            load_target(h, scene.camera.exposure.si())
                .with_context(|| format!("--held-out {}", h.display()))?,
        );
    }
    request.candidates = args.candidates.clone();
    request.use_p1 = !args.no_p1;
    if !(args.p1_floor_um >= 0.0 && args.p1_floor_um.is_finite()) {
        anyhow::bail!(
            "--p1-floor-um must be a finite value ≥ 0, got {}",
            args.p1_floor_um
        );
    }
    request.p1_floor_um = args.p1_floor_um;
    if !(args.dx_floor_um >= 0.0 && args.dx_floor_um.is_finite()) {
        anyhow::bail!(
            "--dx-floor-um must be a finite value ≥ 0, got {}",
            args.dx_floor_um
        );
    }
    request.dx_floor_um = args.dx_floor_um;
    request.full_screening = !args.no_full_screening;
    request.max_full_runs = args.max_full_runs;
    if let Some(w) = &args.window_s {
        request.window_s = Some(parse_window(w)?);
    }
    request.overrides = ForwardOverrides {
        preset: Some(preset),
        ..Default::default()
    };
    let report = |f: f64, stage: &str| {
        if !stage.is_empty() {
            eprint!("\r{:5.1} %  {stage:<60}", 100.0 * f);
        }
    };
    let progress = Progress::new(&report, None);
    let d = diagnose(&request, &progress)?;
    eprintln!();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let text = serde_json::to_string_pretty(&d)?;
    let tr = &d.traces;
    let traces = traces_png(
        &tr.tau_s,
        &tr.data_mm,
        &tr.sigma_mm,
        &[
            (&tr.baseline_mm, [90, 120, 200]),
            (&tr.best_mm, [230, 120, 20]),
        ],
    )?;
    let bars: Vec<(String, f64, bool)> = d
        .where_
        .iter()
        .map(|w| (w.phase.name().to_string(), w.z, w.significant))
        .collect();
    // One set: an interruption leaves every earlier output as it was.
    let out = |name: &str| args.out.join(name);
    write_all_atomic(&[
        (out("traces.png"), traces),
        (out("where.png"), bars_png(&bars)?),
        (out("report.md"), report_md(&d, &args).into_bytes()),
        (out("diagnosis.json"), text.clone().into_bytes()),
    ])?;
    if args.json {
        println!("{text}");
    } else {
        println!(
            "verdict: {} (confidence {:.2}) — {}",
            d.verdict.effect, d.verdict.confidence, d.verdict.reason
        );
        for c in &d.ranking {
            println!(
                "  {:<40} ΔBIC {:>8.1}  gap {:.2} → {:.2} µm  consistent {}",
                c.effect, c.delta_bic, c.gap_before_um, c.gap_after_um, c.consistent_with_noise
            );
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
