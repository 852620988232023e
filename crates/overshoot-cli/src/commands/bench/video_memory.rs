//! `overshoot-cli bench video-memory`: the bounded-memory check of issue 18
//! (`overshoot_core::imaging::memory_check`) at real size — by default a
//! 10,000-frame 1280×1024 12-bit MRAW (19.7 GB) written into a temporary
//! folder, analysed streamed against the in-memory run of its first frames,
//! then cut at random bytes — with the time and the peak resident memory
//! of each phase.
//!
//! Peak RSS is the kernel's high-water mark `VmHWM` of this process
//! (`/proc/self/status`, Linux), reset at the start of each phase by
//! writing `5` to `/proc/self/clear_refs`; where the reset is refused the
//! figures are cumulative and say so. The page cache that holds the file is
//! not resident memory of the process and is not counted. Exits with an
//! error when a check fails or the streamed analysis peaks at 1 GiB or more.

use super::load_averages;
use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::imaging::AnalysisEnd;
use overshoot_core::imaging::memory_check::{MemoryCheckSpec, Phase, run_memory_check};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// The limit of issue 18 on the streamed analysis [bytes].
const LIMIT_BYTES: u64 = 1 << 30;

#[derive(Args)]
pub struct BenchVideoMemoryArgs {
    /// Frames of the recording.
    #[arg(long, default_value_t = 10_000)]
    pub frames: usize,
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 1024)]
    pub height: u32,
    /// MRAW bits per pixel (8, 12, 16).
    #[arg(long, default_value_t = 12)]
    pub bits: u8,
    /// Distinct rendered frames, cycled; also the in-memory run's length.
    #[arg(long, default_value_t = 32)]
    pub distinct: usize,
    /// Truncated copies checked.
    #[arg(long, default_value_t = 3)]
    pub cuts: usize,
    /// Seed of the cut positions.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frames analysed before each cut (0 = every frame from the first).
    #[arg(long, default_value_t = 64)]
    pub frames_before_cut: usize,
    /// Analysis workers (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub workers: usize,
    /// Folder for the recording (default: the system temporary folder); a
    /// fresh subfolder is made in it and removed at the end.
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Keep the (cut) recording instead of removing it.
    #[arg(long)]
    pub keep: bool,
    #[arg(long)]
    pub json: bool,
}

/// One kibibyte figure of `/proc/self/status` (`VmHWM`, `VmRSS`).
fn status_kib(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    line[key.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Reset the high-water mark to the current RSS; false where refused.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Peak RSS of each phase [bytes], as the phases go by.
struct Peaks {
    current: Option<Phase>,
    started: std::time::Instant,
    reset_ok: bool,
    rows: Vec<(Phase, Option<u64>, f64)>,
    quiet: bool,
}

impl Peaks {
    fn observe(&mut self, phase: Phase, done: usize, total: usize) {
        if self.current != Some(phase) {
            self.close();
            self.reset_ok &= reset_peak();
            self.current = Some(phase);
            self.started = std::time::Instant::now();
        }
        if !self.quiet {
            eprint!("\r{phase:<22} {done}/{total}        ");
            let _ = std::io::stderr().flush();
        }
    }

    fn close(&mut self) {
        if let Some(p) = self.current.take() {
            let hwm = status_kib("VmHWM").map(|k| k * 1024);
            self.rows
                .push((p, hwm, self.started.elapsed().as_secs_f64()));
        }
    }

    fn peak(&self, phase: Phase) -> Option<u64> {
        self.rows.iter().find(|r| r.0 == phase).and_then(|r| r.1)
    }
}

fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("?".into(), |b| format!("{:.0} MiB", b as f64 / 1048576.0))
}

pub fn run(a: BenchVideoMemoryArgs) -> Result<()> {
    let spec = MemoryCheckSpec {
        frames: a.frames,
        width_px: a.width,
        height_px: a.height,
        color_bit: a.bits,
        distinct_frames: a.distinct,
        cuts: a.cuts,
        seed: a.seed,
        workers: a.workers,
        frames_before_cut: (a.frames_before_cut > 0).then_some(a.frames_before_cut),
    };
    let parent = a.dir.clone().unwrap_or_else(std::env::temp_dir);
    let dir = parent.join(format!("overshoot-video-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let load_before = load_averages();
    let mut peaks = Peaks {
        current: None,
        started: std::time::Instant::now(),
        reset_ok: true,
        rows: Vec::new(),
        quiet: a.json,
    };
    let t0 = std::time::Instant::now();
    let result = run_memory_check(&spec, &dir, &mut |p, d, t| peaks.observe(p, d, t));
    peaks.close();
    let wall_s = t0.elapsed().as_secs_f64();
    if !a.json {
        eprintln!();
    }
    if !a.keep {
        std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
    }
    let r = result?;
    let stream_peak = peaks.peak(Phase::Stream);
    let process_peak = peaks.rows.iter().filter_map(|r| r.1).max();
    let within = stream_peak.is_some_and(|b| b < LIMIT_BYTES);
    let load_after = load_averages();
    let gb = r.file_bytes as f64 / 1e9;
    if a.json {
        let phases: Vec<_> = peaks
            .rows
            .iter()
            .map(|(p, b, s)| json!({"phase": p.to_string(), "peak_rss_bytes": b, "seconds": s}))
            .collect();
        let cuts: Vec<_> = r
            .cuts
            .iter()
            .map(|c| {
                json!({"file_len": c.file_len, "want_frame": c.want_frame, "from_frame": c.from_frame,
                    "kept_frames": c.kept_frames, "kept_equal": c.kept_equal, "passed": c.passed(),
                    "seconds": c.seconds, "end": format!("{:?}", c.end)})
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "frames": r.frames, "width_px": a.width, "height_px": a.height, "bits": a.bits,
                "file_bytes": r.file_bytes, "distinct_frames": r.distinct_frames,
                "streamed_frames": r.streamed_frames, "accepted_frames": r.accepted_frames,
                "mismatches": r.mismatches, "stream_s": r.stream_s, "write_s": r.write_s,
                "stream_peak_rss_bytes": stream_peak, "process_peak_rss_bytes": process_peak,
                "peak_reset_per_phase": peaks.reset_ok, "phases": phases, "cuts": cuts,
                "wall_s": wall_s, "load_average_before": load_before, "load_average_after": load_after,
                "passed": r.passed() && within,
            }))?
        );
    } else {
        println!(
            "bench video-memory: {} frames {}×{} {}-bit MRAW ({gb:.2} GB) in {}; load average before {} after {}",
            r.frames,
            a.width,
            a.height,
            a.bits,
            parent.display(),
            fmt_load(&load_before),
            fmt_load(&load_after),
        );
        for (p, b, s) in &peaks.rows {
            println!("  {:<22} {s:8.1} s   peak RSS {}", p.to_string(), mib(*b));
        }
        println!(
            "  streamed: {}/{} frames analysed ({:.0} frames/s), {} with a Δx; rows equal to the in-memory run of {} frames: {}",
            r.streamed_frames,
            r.frames,
            r.streamed_frames as f64 / r.stream_s.max(1e-9),
            r.accepted_frames,
            r.distinct_frames,
            if r.mismatches == 0 {
                "all".to_string()
            } else {
                format!("NO ({} differ, first {:?})", r.mismatches, r.first_mismatch)
            }
        );
        for c in &r.cuts {
            let said = match &c.end {
                AnalysisEnd::Truncated(t) => format!(
                    "refused at frame {}, bytes {}..{} of {}",
                    t.frame, t.offset, t.end, t.file_len
                ),
                other => format!("NOT refused ({other:?})"),
            };
            println!(
                "  cut at byte {} (frame {}): {said}; {} frames before it kept{}: {}",
                c.file_len,
                c.want_frame,
                c.kept_frames,
                if c.from_frame > 0 {
                    format!(" (from frame {})", c.from_frame)
                } else {
                    String::new()
                },
                if c.passed() { "ok" } else { "FAILED" }
            );
        }
        println!(
            "  peak RSS of the streamed analysis {} (limit 1 GiB: {}); of the process {}{}; wall {wall_s:.0} s",
            mib(stream_peak),
            if within { "met" } else { "NOT met" },
            mib(process_peak),
            if peaks.reset_ok {
                ""
            } else {
                " (peaks cumulative: the reset was refused)"
            }
        );
    }
    anyhow::ensure!(r.passed(), "the memory check failed (see above)");
    anyhow::ensure!(
        within,
        "the streamed analysis peaked at {} (limit 1 GiB)",
        mib(stream_peak)
    );
    Ok(())
}

fn fmt_load(l: &Option<[f64; 3]>) -> String {
    l.map_or("?".into(), |[a, b, c]| format!("{a:.2} {b:.2} {c:.2}"))
}
