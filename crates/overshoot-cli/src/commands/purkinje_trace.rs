//! `overshoot-cli purkinje-trace <scene> --pose lens_pose.csv --out trace.csv`:
//! the P4 − P1 trace of a simulated run by the exact tracer, beside the
//! scene's eq. 4 plane, with the plane's error over the trace.
//!
//! Reads the `lens_pose.csv` that `simulate` writes; columns are found by
//! header name (`t_s`, `dec_x_mm`, `tilt_deg` by default; `dec_x_mm` is the
//! decentration along the eye's +x, the optics' sign — the file's `dec_mm`
//! is the solver's, along −x). The globe angle comes
//! from a column (`--globe-deg-column`), a constant (`--globe-deg`), or, by
//! default, the scene's trapezoidal rotation: `globe = θ(t) − Θ` (−Θ at the
//! start, 0 once the eye faces the camera).
//!
//! Output columns (`dec_mm` along the eye's +x): `t_s,dec_mm,tilt_deg,globe_deg,dx_exact_mm,dx_plane_mm,
//! p1_x_mm,p1_z_mm,p4_x_mm,p4_z_mm` (world mm at the eye; empty where P1 or
//! P4 has fewer than 3 spots, e.g. while the globe is still turned away).

use super::optics::{emit, load_prescription};
use anyhow::{Context, Result, bail};
use clap::Args;
use overshoot_core::fsi::RotationProfile;
use overshoot_core::optics::{EyePose, SolverParams, scene_plane, trace_run};
use overshoot_core::scene::{RotationParams, Scene};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct PurkinjeTraceArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Pose history CSV with a header (e.g. `simulate`'s lens_pose.csv).
    #[arg(long)]
    pub pose: PathBuf,
    /// Column of the time, s.
    #[arg(long, default_value = "t_s")]
    pub time_column: String,
    /// Column of the decentration along the eye's +x, mm (`simulate`'s
    /// `dec_x_mm`; its `dec_mm` has the solver's opposite sign).
    #[arg(long, default_value = "dec_x_mm")]
    pub dec_column: String,
    /// Column of the lens tilt about the pivot, degrees.
    #[arg(long, default_value = "tilt_deg")]
    pub tilt_column: String,
    /// Column of the globe angle relative to the camera, degrees.
    #[arg(long, conflicts_with = "globe_deg")]
    pub globe_deg_column: Option<String>,
    /// A constant globe angle, degrees (0 = facing the camera).
    #[arg(long, allow_hyphen_values = true)]
    pub globe_deg: Option<f64>,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Print a JSON summary (plane coefficients, plane error) on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The header CSV reader lives in the core (one parser for the CLI and the fuzzers).
pub use overshoot_core::signal::HeaderCsv;

/// Globe angle (deg) at `t_s` from the scene's trapezoidal rotation.
fn scene_globe_deg(scene: &Scene, times_s: &[f64]) -> Result<Vec<f64>> {
    let RotationParams::Trapezoidal {
        angle,
        peak_velocity,
        acceleration,
        deceleration,
        start_time,
    } = &scene.rotation
    else {
        bail!(
            "the scene's rotation is a measured CSV: give the globe angle with --globe-deg-column or --globe-deg"
        );
    };
    let profile = RotationProfile::Trapezoidal {
        angle_deg: angle.si().to_degrees(),
        peak_deg_s: peak_velocity.si().to_degrees(),
        accel_deg_s2: acceleration.si().to_degrees(),
        decel_deg_s2: deceleration.si().to_degrees(),
        start_s: start_time.si(),
    };
    let total = angle.si();
    Ok(times_s
        .iter()
        .map(|&t| (profile.angle_rad(t) - total).to_degrees())
        .collect())
}

pub fn run(args: PurkinjeTraceArgs) -> Result<()> {
    let (scene, rx) = load_prescription(&args.scene)?;
    let csv = HeaderCsv::read(&args.pose)?;
    let t = csv.column(&args.time_column)?;
    let dec = csv.column(&args.dec_column)?;
    let tilt = csv.column(&args.tilt_column)?;
    if t.is_empty() {
        bail!("{}: no data rows", args.pose.display());
    }
    let globe = match (&args.globe_deg_column, args.globe_deg) {
        (Some(c), _) => csv.column(c)?,
        (None, Some(g)) if g.is_finite() => vec![g; t.len()],
        (None, Some(g)) => bail!("--globe-deg must be finite, got {g}"),
        (None, None) => scene_globe_deg(&scene, &t)?,
    };
    let poses: Vec<EyePose> = (0..t.len())
        .map(|i| EyePose::from_deg_mm(tilt[i], dec[i], globe[i]))
        .collect();
    let params = SolverParams::default();
    let plane = scene_plane(&rx, &params).context("fitting the scene's eq. 4 plane")?;
    let run = trace_run(&rx, &t, &poses, &plane, &params)?;
    let mut out = String::from(
        "t_s,dec_mm,tilt_deg,globe_deg,dx_exact_mm,dx_plane_mm,p1_x_mm,p1_z_mm,p4_x_mm,p4_z_mm\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    for s in &run.samples {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            s.t_s,
            s.dec_mm,
            s.tilt_deg,
            s.globe_deg,
            opt(s.dx_exact_mm),
            s.dx_plane_mm,
            opt(s.p1_mm.map(|p| p[0])),
            opt(s.p1_mm.map(|p| p[1])),
            opt(s.p4_mm.map(|p| p[0])),
            opt(s.p4_mm.map(|p| p[1])),
        );
    }
    std::fs::write(&args.out, out).with_context(|| format!("writing {}", args.out.display()))?;
    let summary = serde_json::json!({
        "poses": run.samples.len(),
        "failed_poses": run.failed_poses,
        "plane": {
            "c0_mm": run.plane_c0_mm,
            "c_tilt_mm_per_deg": run.plane_c_tilt_mm_per_deg,
            "c_dec": run.plane_c_dec,
            "fit_worst_residual_mm": run.plane_fit_worst_residual_mm,
        },
        "plane_error_over_trace": {
            "max_abs_mm": run.plane_error.max_abs_mm,
            "rms_mm": run.plane_error.rms_mm,
            "poses_compared": run.plane_error.poses,
        },
        "out": args.out.display().to_string(),
    });
    if args.json {
        emit(&serde_json::to_string_pretty(&summary)?)
    } else {
        emit(&format!(
            "wrote {} poses to {} ({} without P1/P4)\nplane: dx = {:+.3e} {:+.5}*tilt {:+.4}*dec; error over the trace: max {:.2} um, RMS {:.2} um",
            run.samples.len(),
            args.out.display(),
            run.failed_poses,
            run.plane_c0_mm,
            run.plane_c_tilt_mm_per_deg,
            run.plane_c_dec,
            run.plane_error.max_abs_mm * 1e3,
            run.plane_error.rms_mm * 1e3
        ))
    }
}
