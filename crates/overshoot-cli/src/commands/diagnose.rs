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
use overshoot_core::atomic_io::write_named_set_atomic;
use overshoot_core::diagnosis::report_md::diagnosis_files;
use overshoot_core::diagnosis::{DiagnosisRequest, diagnose};
use overshoot_core::fit::ParamSpec;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};

use super::fit::{load_target, parse_window};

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
    /// Fit the candidates on the fast model as it is, without its
    /// correction by one full FE run at the baseline (space mapping).
    #[arg(long)]
    pub no_space_mapping: bool,
    /// Worker threads for the candidates' fits (default: all cores; the
    /// result does not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print diagnosis.json on stdout.
    #[arg(long)]
    pub json: bool,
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
    request.space_mapping = !args.no_space_mapping;
    if let Some(t) = args.threads {
        anyhow::ensure!(t >= 1, "--threads must be at least 1");
        request.threads = t;
    }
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
    // One set: an interruption leaves every earlier output as it was.
    let files = diagnosis_files(
        &d,
        &args.target.display().to_string(),
        &args.scene.display().to_string(),
    )?;
    let text = String::from_utf8_lossy(&files.last().expect("diagnosis.json").1).into_owned();
    write_named_set_atomic(&args.out, files)?;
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
