//! The bounded-memory check of issue 18 at a small size (the 10,000-frame
//! 1280×1024 run is `overshoot-cli bench video-memory`): a cycled MRAW
//! recording streamed gives the rows of the in-memory run of its first
//! frames; truncated at random bytes, it is refused at the frame the cut
//! falls in, with its byte range, and every frame before is kept.

use overshoot_core::imaging::AnalysisEnd;
use overshoot_core::imaging::memory_check::{
    MemoryCheckReport, MemoryCheckSpec, Phase, cut_positions, run_memory_check,
};

fn run(spec: &MemoryCheckSpec, name: &str) -> (MemoryCheckReport, Vec<Phase>) {
    let dir =
        std::env::temp_dir().join(format!("overshoot-memcheck-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut phases = Vec::new();
    let report = run_memory_check(spec, &dir, &mut |p, _, _| {
        if phases.last() != Some(&p) {
            phases.push(p)
        }
    })
    .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (report, phases)
}

fn spec(color_bit: u8, frames_before_cut: Option<usize>) -> MemoryCheckSpec {
    MemoryCheckSpec {
        frames: 36,
        width_px: 320,
        height_px: 256,
        color_bit,
        distinct_frames: 8,
        cuts: 3,
        seed: 7,
        workers: 2,
        frames_before_cut,
    }
}

#[test]
fn streamed_12_bit_recording_equals_the_in_memory_run_and_cuts_keep_earlier_frames() {
    let (r, phases) = run(&spec(12, None), "12");
    assert_eq!(
        phases,
        [
            Phase::Write,
            Phase::Reference,
            Phase::Stream,
            Phase::Cut(0),
            Phase::Cut(1),
            Phase::Cut(2)
        ]
    );
    // 320 × 256 px at 12 bits.
    assert_eq!(r.frame_bytes, 320 * 256 * 3 / 2);
    assert_eq!(r.file_bytes, 36 * r.frame_bytes);
    assert_eq!(r.streamed_frames, 36);
    assert_eq!(r.stream_end, AnalysisEnd::Complete);
    // Every frame detected (so the comparison is of real measurements).
    assert_eq!(r.accepted_frames, 36);
    assert_eq!((r.mismatches, r.first_mismatch), (0, None));
    assert_eq!(r.cuts.len(), 3);
    for c in &r.cuts {
        let AnalysisEnd::Truncated(t) = &c.end else {
            panic!("cut at byte {}: {:?}", c.file_len, c.end)
        };
        assert_eq!(t.frame as u64, c.file_len / r.frame_bytes);
        assert_eq!(t.offset, t.frame as u64 * r.frame_bytes);
        assert_eq!(t.file_len, c.file_len);
        assert!(
            t.message()
                .contains(&format!("frame {} is truncated", t.frame))
        );
        assert_eq!((c.from_frame, c.kept_frames), (0, t.frame));
        assert!(c.kept_equal, "cut at byte {}", c.file_len);
    }
    assert!(r.passed());
}

#[test]
fn cuts_analysed_from_a_few_frames_before_them_on_8_bit() {
    let (r, _) = run(&spec(8, Some(3)), "8");
    assert!(r.passed(), "{r:?}");
    for c in &r.cuts {
        assert_eq!(c.from_frame, c.want_frame.saturating_sub(3));
        assert_eq!(c.kept_frames, c.want_frame - c.from_frame);
    }
}

#[test]
fn cut_positions_are_distinct_inside_the_file_and_longest_first() {
    let cuts = cut_positions(1000, 5, 3);
    assert_eq!(cuts.len(), 5);
    assert!(cuts.windows(2).all(|w| w[0] > w[1]), "{cuts:?}");
    assert!(cuts.iter().all(|&c| (1..1000).contains(&c)), "{cuts:?}");
    assert_eq!(cuts, cut_positions(1000, 5, 3));
    assert!(cut_positions(1, 3, 3).is_empty());
}

#[test]
fn a_spec_that_cannot_be_run_is_refused_with_its_field() {
    let dir = std::env::temp_dir();
    let mut s = spec(12, None);
    s.distinct_frames = 40;
    let e = run_memory_check(&s, &dir, &mut |_, _, _| {}).unwrap_err();
    assert!(e.to_string().contains("distinct_frames"), "{e}");
    let mut s = spec(12, None);
    s.width_px = 100;
    let e = run_memory_check(&s, &dir, &mut |_, _, _| {}).unwrap_err();
    assert!(e.to_string().contains("too small"), "{e}");
}
