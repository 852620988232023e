//! The condition matrix of issue 17 ([`super::conditions`]) on short runs:
//! every cell of every group is rendered by the imaging test renderer,
//! written to its container, read back and analysed, and must meet its
//! target (the bias limit widened by its sampling error, 3·RMS/√n). The
//! full-length figures are `overshoot-cli bench video-accuracy --matrix`.

use super::conditions::{MatrixRow, run_matrix, standard_conditions};

/// Frames per cell in these tests.
const FRAMES: usize = 20;

/// Cells that miss the accuracy target over these 20 frames (seed
/// 17), held here to ≥ 80 % of the frames used and a finite RMS only; the
/// bench prints misses as MISS. None at present: the ring, middle-LED-off
/// and 5 px motion-blur cells (1.56 / 1.51 / 1.56 µm RMS here before) are
/// held to their targets since members weakly merged with P2 are
/// re-centred by [`super::deblend`] (0.96 / 1.18 / 1.43 µm); the
/// P1-saturation, clutter and combined cells since strongly merged and
/// foreign members are left out ([`super::merged`]).
const KNOWN_MISSES: &[&str] = &[];

fn check_group(group: &str) -> Vec<MatrixRow> {
    let conds: Vec<_> = standard_conditions()
        .into_iter()
        .filter(|c| c.group == group)
        .collect();
    assert!(!conds.is_empty(), "no cells in group {group}");
    let dir = std::env::temp_dir().join(format!(
        "overshoot-matrix-{}-{}",
        std::process::id(),
        group.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
    ));
    let rows = run_matrix(&conds, FRAMES, 17, 0.02, &dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    for r in &rows {
        eprintln!(
            "{:<70} used {:>2}/{} Δx RMS {:.3} µm bias {:+.3} µm CRB {} P1 RMS {:.3} µm {:?}",
            r.label,
            r.used,
            r.frames,
            r.rms_dx_um,
            r.bias_dx_um,
            r.crb_dx_um.map_or("—".into(), |c| format!("{c:.3}")),
            r.rms_p1_um,
            r.rejections
        );
    }
    for r in &rows {
        if KNOWN_MISSES.contains(&r.label.as_str()) {
            assert!(
                r.share_used() >= 0.8 && r.rms_dx_um.is_finite(),
                "{}: {r:?}",
                r.label
            );
            continue;
        }
        assert!(
            r.meets_target(r.bias_sampling_slack_um()),
            "{}: misses its {:?} target: {r:?}",
            r.label,
            r.target
        );
    }
    rows
}

#[test]
fn matrix_bit_depth_times_container() {
    let rows = check_group("bit depth × container");
    // The same scenes at every depth and container: the RMS stays within a
    // factor of the 8-bit PNG's (quantisation is finer, never coarser).
    let r8 = rows[0].rms_dx_um;
    for r in &rows {
        assert!(
            r.rms_dx_um < 1.5 * r8 + 0.1,
            "{}: {} vs 8-bit {r8}",
            r.label,
            r.rms_dx_um
        );
    }
}

#[test]
fn matrix_noise() {
    check_group("noise");
}

#[test]
fn matrix_spot_shape() {
    check_group("spot shape");
}

#[test]
fn matrix_p1_saturation() {
    check_group("P1 saturation");
}

#[test]
fn matrix_clutter() {
    check_group("clutter");
}

#[test]
fn matrix_intermittent_led() {
    check_group("intermittent LED");
}

#[test]
fn matrix_motion_blur() {
    check_group("motion blur");
}

#[test]
fn matrix_vignetting() {
    check_group("vignetting");
}

#[test]
fn matrix_combined() {
    check_group("combined");
}

#[test]
fn matrix_dim_p4_is_used_and_reported() {
    check_group("dim P4");
}
