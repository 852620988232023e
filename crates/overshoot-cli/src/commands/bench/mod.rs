//! `overshoot-cli bench <what>`: one entry point for every benchmark. Each
//! prints medians over repeated runs of the real code path (release build).

pub mod diagnose;
pub mod fit;
pub mod fsi;
pub mod fsi_porcine;
pub mod mesh;
pub mod optics;
pub mod video;
pub mod video_memory;

use anyhow::Result;
use clap::{Args, Subcommand};

#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Subcommand)]
pub enum BenchWhat {
    /// Ray tracer per pose, plane sweep and one rendered frame.
    Optics(optics::BenchOpticsArgs),
    /// Detection throughput (frames/s) on 1280×1024 8-bit frames.
    Video(video::BenchVideoArgs),
    /// Peak memory of a streamed 10,000-frame 1280×1024 12-bit MRAW analysis, truncated copies refused.
    VideoMemory(video_memory::BenchVideoMemoryArgs),
    /// Δx accuracy versus noise, spot loss, blur, shape and clutter.
    VideoAccuracy(video::BenchAccuracyArgs),
    /// Eye mesh generation, both presets: median time, elements, quality.
    Mesh(mesh::BenchMeshArgs),
    /// FSI solver: assembly, factorisation, refactorisation and step times at three mesh sizes.
    Fsi(Box<fsi::BenchFsiArgs>),
    /// A fit of the bundled synthetic recording end to end: build, evaluations, time per evaluation.
    Fit(fit::BenchFitArgs),
    /// The blind benchmark of the diagnosis: full-chain recordings with withheld effects, scored.
    Diagnose(diagnose::BenchDiagnoseArgs),
}

pub fn run(args: BenchArgs) -> Result<()> {
    match args.what {
        BenchWhat::Optics(a) => optics::run(a),
        BenchWhat::Video(a) => video::video(a),
        BenchWhat::VideoMemory(a) => video_memory::run(a),
        BenchWhat::VideoAccuracy(a) => video::accuracy(a),
        BenchWhat::Mesh(a) => mesh::run(a),
        BenchWhat::Fsi(a) => fsi::run(*a),
        BenchWhat::Fit(a) => fit::run(a),
        BenchWhat::Diagnose(a) => diagnose::run(a),
    }
}

/// Median of `samples` (mean of the two middle values for an even count;
/// NaN when empty), the figure every benchmark reports.
pub fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    let n = samples.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => samples[n / 2],
        _ => 0.5 * (samples[n / 2 - 1] + samples[n / 2]),
    }
}

/// The 1-, 5- and 15-minute load averages (Linux `/proc/loadavg`, what
/// `uptime` prints), to judge wall-clock figures on a shared machine.
pub fn load_averages() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut f = text.split_whitespace().map(|w| w.parse::<f64>().ok());
    Some([f.next()??, f.next()??, f.next()??])
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(vec![]).is_nan());
    }
}
