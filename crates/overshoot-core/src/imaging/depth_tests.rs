//! Issue 17: 12-bit data in 16-bit frames (values 0…4095 in 16-bit PNG
//! words) analyse like the same scene in 8 bits; MSB-aligned data and a
//! sidecar-stated depth too; bad `significant_bits` give clear errors.

use super::depth::{DepthOrigin, recording_depth};
use super::folder::FolderSource;
use super::frame::{Frame, Pixels};
use super::levels::SampleLayout;
use super::testrender::{RenderSpec, render};
use super::{AnalyzeOptions, open_video};
use super::{
    DetectParams, FrameSource, MetadataOverrides, Rejection, analyze_source, detect_frame,
};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("overshoot-depth-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A study-like 420×420 scene at `bits`, with a dim P4 (20 DN peak at 8
/// bits, as on the traced frames) and a saturated P1 (2× full scale).
fn scene(bits: u8, k: usize) -> RenderSpec {
    let mut s = RenderSpec::nominal();
    s.width_px = 420;
    s.height_px = 420;
    s.strays.clear();
    s.p1.amplitude_dn = 500.0;
    s.p4.amplitude_dn = 20.0;
    s.seed = 40 + k as u64;
    s.place(
        205.3 + 0.7 * k as f64,
        210.8 - 0.4 * k as f64,
        11.7 + 0.3 * k as f64,
        2.1,
    );
    s.at_bit_depth(bits)
}

/// The frame's samples re-labelled as a 16-bit container (as a 16-bit PNG
/// decoder hands them over), shifted up by `shift` bits.
fn in_sixteen_bit_words(f: &Frame, shift: u32) -> Frame {
    let data: Vec<u16> = match &f.pixels {
        Pixels::U8(d) => d.iter().map(|&v| (v as u16) << shift).collect(),
        Pixels::U16(d) => d.iter().map(|&v| v << shift).collect(),
    };
    Frame::from_u16(f.index, f.width_px, f.height_px, 16, data).unwrap()
}

fn save_png16(dir: &Path, k: usize, f: &Frame) {
    let Pixels::U16(d) = &f.pixels else {
        panic!("16-bit frame")
    };
    image::ImageBuffer::<image::Luma<u16>, _>::from_raw(f.width_px, f.height_px, d.clone())
        .unwrap()
        .save(dir.join(format!("f{k:03}.png")))
        .unwrap();
}

#[test]
fn issue17_twelve_bit_data_in_sixteen_bit_frames_detect_like_eight_bit() {
    let p = DetectParams::default();
    // The container's full scale (what the detector used before): P4 lost.
    let container = DetectParams {
        spots: super::spots::SpotParams {
            sample_layout: Some(SampleLayout::stated(16)),
            ..Default::default()
        },
        ..DetectParams::default()
    };
    let (mut err8, mut err12, mut err_msb) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..6 {
        let (f8, truth) = render(&scene(8, k), k);
        let (f12, truth12) = render(&scene(12, k), k);
        assert_eq!(truth, truth12);
        let lsb = in_sixteen_bit_words(&f12, 0);
        let msb = in_sixteen_bit_words(&f12, 4);
        let old = detect_frame(&lsb, &container, false);
        assert_eq!(old.rejection, Some(Rejection::NoP4), "{old:?}");
        for (f, errs) in [(&f8, &mut err8), (&lsb, &mut err12), (&msb, &mut err_msb)] {
            let d = detect_frame(f, &p, false);
            let dx = d
                .dx_px
                .unwrap_or_else(|| panic!("frame {k}: {:?}", d.rejection));
            errs.push(dx - truth.dx_px);
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
    let (r8, r12, rm) = (rms(&err8), rms(&err12), rms(&err_msb));
    eprintln!("Δx RMS: 8-bit {r8:.4} px, 12-in-16 LSB {r12:.4} px, MSB {rm:.4} px");
    // The dim P4 (20 DN) makes this noise-limited (measured 0.115 px at 8
    // bits, 0.088 px at 12); the same scene at finer quantisation must not
    // be worse than the 8-bit one beyond its sampling spread.
    assert!(r8 < 0.2, "8-bit {r8}");
    assert!(r12 < 1.3 * r8 && rm < 1.3 * r8, "{r8} / {r12} / {rm}");
}

#[test]
fn issue17_png_folder_of_twelve_bit_data_is_inferred_and_analysed() {
    let (lsb, msb, stated) = (tmp("lsb"), tmp("msb"), tmp("stated"));
    let mut truth = Vec::new();
    for k in 0..6 {
        let (f, t) = render(&scene(12, k), k);
        truth.push(t.dx_px);
        save_png16(&lsb, k, &in_sixteen_bit_words(&f, 0));
        save_png16(&msb, k, &in_sixteen_bit_words(&f, 4));
        save_png16(&stated, k, &in_sixteen_bit_words(&f, 4));
    }
    std::fs::write(
        stated.join("overshoot-video.json"),
        r#"{ "fps": 640, "significant_bits": 12 }"#,
    )
    .unwrap();
    for (dir, origin, shift) in [
        (&lsb, DepthOrigin::Inferred, 0),
        (&msb, DepthOrigin::Inferred, 4),
        (&stated, DepthOrigin::Stated, 0),
    ] {
        let mut src = open_video(dir, &MetadataOverrides::default()).unwrap();
        let rep = recording_depth(src.as_mut());
        assert_eq!(
            (
                rep.origin,
                rep.layout.significant_bits,
                rep.layout.shift_bits
            ),
            (origin, 12, shift),
            "{}: {}",
            dir.display(),
            rep.describe()
        );
        let dets = analyze_source(
            src.as_mut(),
            &AnalyzeOptions::default(),
            &mut |_, _| {},
            None,
        );
        for (d, t) in dets.iter().zip(&truth) {
            let dx = d
                .dx_px
                .unwrap_or_else(|| panic!("{}: {:?}", dir.display(), d.rejection));
            // 4σ of the noise-limited error of this dim P4 (≈ 0.1 px).
            assert!((dx - t).abs() < 0.4, "{}: Δx {dx} vs {t}", dir.display());
        }
    }
    // The stated folder's frames come out 12-bit, shifted down.
    let mut s = FolderSource::open(&stated).unwrap();
    assert_eq!(s.metadata().bit_depth, 12);
    assert!(s.read_frame(0).unwrap().get(0, 0) < 4096);
}

#[test]
fn sidecar_significant_bits_out_of_range_or_contradicted_is_refused() {
    let dir = tmp("bad-bits");
    let (f, _) = render(&scene(12, 0), 0);
    save_png16(&dir, 0, &in_sixteen_bit_words(&f, 0));
    std::fs::write(
        dir.join("overshoot-video.json"),
        r#"{ "significant_bits": 20 }"#,
    )
    .unwrap();
    let e = FolderSource::open(&dir).err().expect("refused").to_string();
    assert!(
        e.contains("significant_bits") && e.contains("8..=16"),
        "{e}"
    );
    // 10 stated, but the data reach 4095 and are not shifted 10-bit data.
    std::fs::write(
        dir.join("overshoot-video.json"),
        r#"{ "significant_bits": 10 }"#,
    )
    .unwrap();
    let e = FolderSource::open(&dir).err().expect("refused").to_string();
    assert!(
        e.contains("exceeds the 1023") && e.contains("frame 0"),
        "{e}"
    );
    // 8 stated on 8-bit data in 16-bit words: 8-bit frames.
    let dir8 = tmp("eight");
    let (f8, _) = render(&scene(8, 0), 0);
    save_png16(&dir8, 0, &in_sixteen_bit_words(&f8, 0));
    std::fs::write(dir8.join("overshoot-video.toml"), "significant_bits = 8\n").unwrap();
    let mut s = FolderSource::open(&dir8).unwrap();
    assert_eq!(s.read_frame(0).unwrap(), f8);
}
