//! `overshoot-cli synth <scene> --out DIR --seed N [--effect NAME=VALUE ...]`:
//! a synthetic experiment. Runs the FSI solver on the scene (coarse mesh by
//! default) with the model effects, renders the recording with the optics
//! renderer and the noise effects into `DIR/recording/` (PNG frames +
//! `overshoot-video.json`, what `analyze-video` reads) and writes the truth
//! apart into `DIR/truth/` (see `overshoot_core::synth`). `--motion` skips
//! the solver and renders a given pose history instead (same columns as
//! `DIR/truth/motion.csv`).
//!
//! Interrupted or failed runs never leave a half-written `DIR`: everything
//! is written into `DIR.partial` beside it and renamed into place when
//! complete (`overshoot_core::atomic_io::StagedDir`; a rerun replaces an
//! earlier output, a leftover `DIR.partial` is removed by the next run).
//! `DIR` must be new, empty or an earlier synth output (marked by its
//! `.overshoot-output` file, or holding only `recording/` and `truth/`);
//! anything else is refused before the run starts.

use super::purkinje_trace::HeaderCsv;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use overshoot_core::atomic_io::{StagedDir, write_atomic};
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};
use overshoot_core::synth::{
    EFFECTS, Effects, Motion, MotionSettings, RecordingSettings, solve_motion, write_experiment,
};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SynthPreset {
    Coarse,
    Paper,
}

#[derive(Args)]
pub struct SynthArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Output directory (recording/ and truth/ are created in it).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the sensor noise, the stop jitter and the dropped frames.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Effect NAME=VALUE (repeatable); `--list-effects` prints the registry.
    #[arg(long = "effect")]
    pub effects: Vec<String>,
    /// Print the effect registry and exit.
    #[arg(long)]
    pub list_effects: bool,
    /// Mesh preset of the FSI run.
    #[arg(long, value_enum, default_value = "coarse")]
    pub preset: SynthPreset,
    /// Sensor window WxH in pixels around the camera axis (e.g. 256x192).
    #[arg(long)]
    pub crop: Option<String>,
    /// Replace the scene's end time of the FSI run, s.
    #[arg(long)]
    pub end_s: Option<f64>,
    /// Replace the scene's FSI time step, s.
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Start of the recording before the stop, s.
    #[arg(long, default_value_t = 0.01)]
    pub lead_s: f64,
    /// Render a given motion CSV (t_s,dec_mm,tilt_deg,globe_deg; t_stop_s from --t-stop-s) instead of solving.
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// Stop time of the stage for --motion, s.
    #[arg(long)]
    pub t_stop_s: Option<f64>,
    /// Most frames to write (default: to the end of the motion).
    #[arg(long)]
    pub max_frames: Option<usize>,
    /// Print the truth summary as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_crop(text: &str) -> Result<(u32, u32)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--crop `{text}`: expected WxH, e.g. 256x192"))?;
    let w: u32 = w
        .trim()
        .parse()
        .with_context(|| format!("--crop `{text}`: width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .with_context(|| format!("--crop `{text}`: height"))?;
    Ok((w, h))
}

fn read_motion(path: &Path, t_stop_s: Option<f64>) -> Result<Motion> {
    let csv = HeaderCsv::read(path)?;
    let Some(t_stop_s) = t_stop_s else {
        bail!("--motion needs --t-stop-s (the time the stage stops, on the motion's clock)");
    };
    let m = Motion {
        times_s: csv.column("t_s")?,
        dec_mm: csv.column("dec_mm")?,
        tilt_deg: csv.column("tilt_deg")?,
        globe_deg: csv.column("globe_deg")?,
        t_stop_s,
        source: format!("given: {}", path.display()),
    };
    m.validate()?;
    Ok(m)
}

fn write_motion(path: &Path, m: &Motion) -> Result<()> {
    let mut s = String::from("t_s,dec_mm,tilt_deg,globe_deg\n");
    for i in 0..m.times_s.len() {
        let _ = writeln!(
            s,
            "{},{},{},{}",
            m.times_s[i], m.dec_mm[i], m.tilt_deg[i], m.globe_deg[i]
        );
    }
    Ok(write_atomic(path, s.as_bytes())?)
}

/// This invocation as it would be typed (program name shortened), for the sidecar.
fn command_line() -> String {
    let mut words: Vec<String> = std::env::args().collect();
    if let Some(first) = words.first_mut() {
        *first = "overshoot-cli".into();
    }
    words.join(" ")
}

pub fn run(args: SynthArgs) -> Result<()> {
    if args.list_effects {
        for e in EFFECTS {
            println!(
                "{:<22} [{}] neutral {} (range {}…{}): {}",
                e.name, e.unit, e.neutral, e.min, e.max, e.doc
            );
        }
        return Ok(());
    }
    let mut effects = Effects::default();
    for e in &args.effects {
        effects.set_from_str(e)?;
    }
    let scene = Scene::load(&args.scene)?;
    // Refused here, before the run, if `--out` holds anything else.
    let staged = StagedDir::begin(&args.out, "overshoot-cli synth", &["recording", "truth"])?;
    let settings = RecordingSettings {
        seed: args.seed,
        lead_s: args.lead_s,
        crop_px: args.crop.as_deref().map(parse_crop).transpose()?,
        max_frames: args.max_frames,
        command: Some(command_line()),
    };
    let last = std::sync::Mutex::new((String::new(), -1.0f64));
    let report = |fraction: f64, stage: &str| {
        let mut l = last.lock().expect("progress lock");
        if l.0 != stage || fraction - l.1 >= 0.01 || fraction >= 1.0 {
            *l = (stage.to_string(), fraction);
            eprint!("\r{stage:<18} {:5.1}%", 100.0 * fraction);
            if fraction >= 1.0 {
                eprintln!();
            }
            let _ = std::io::stderr().flush();
        }
    };
    let progress = Progress::new(&report, None);
    let motion = match &args.motion {
        Some(p) => read_motion(p, args.t_stop_s)?,
        None => {
            let ms = MotionSettings {
                preset: match args.preset {
                    SynthPreset::Coarse => MeshPreset::Coarse,
                    SynthPreset::Paper => MeshPreset::Paper,
                },
                end_s: args.end_s,
                dt_s: args.dt_s,
            };
            solve_motion(&scene, args.scene.parent(), &effects, &ms, &progress)?
        }
    };
    let exp = write_experiment(
        &scene,
        &motion,
        &effects,
        &settings,
        staged.path(),
        &progress,
    )?;
    write_motion(&staged.path().join("truth").join("motion.csv"), &motion)?;
    staged.publish()?;
    let text = serde_json::to_string_pretty(&exp.truth)?;
    if args.json {
        println!("{text}");
    } else {
        let f = exp.truth.clean_features.as_ref();
        println!(
            "wrote {} frames ({}x{}, {}-bit) to {} and the truth to {}",
            exp.truth.frames,
            exp.truth.width_px,
            exp.truth.height_px,
            exp.truth.bit_depth,
            args.out.join("recording").display(),
            args.out.join("truth").display()
        );
        println!(
            "clean trace: Y_peak {} mm, t_half {} s, t_quarter {} s; plane error max {:.2} um, RMS {:.2} um",
            f.map_or("-".into(), |f| format!("{:+.4}", f.y_peak_mm)),
            f.and_then(|f| f.t_half_s)
                .map_or("-".into(), |t| format!("{t:.4}")),
            f.and_then(|f| f.t_quarter_s)
                .map_or("-".into(), |t| format!("{t:.4}")),
            exp.truth.plane_error_max_mm * 1e3,
            exp.truth.plane_error_rms_mm * 1e3
        );
    }
    Ok(())
}
