//! Video import: every format round-trips frames, reads its metadata, and
//! refuses truncated or corrupt data with the frame index (and byte offset)
//! while earlier frames stay readable.

use overshoot_core::imaging::folder::Sidecar;
use overshoot_core::imaging::mraw::{HeaderKind, MrawSource, MrawWriter};
use overshoot_core::imaging::testrender::{RenderSpec, render};
use overshoot_core::imaging::tiff_stack::{TiffStackSource, write_tiff_stack};
use overshoot_core::imaging::{
    AnalyzeOptions, Frame, FrameSource, ImagingError, MetadataOverrides, Pixels, Rejection,
    analyze_source, open_video,
};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("overshoot-import-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ramp_frame(i: usize, w: u32, h: u32, max: u32) -> Frame {
    let data: Vec<u16> = (0..w * h)
        .map(|k| ((k as usize * 37 + i * 1001) % (max as usize + 1)) as u16)
        .collect();
    if max <= 255 {
        Frame::from_u8(i, w, h, data.iter().map(|&v| v as u8).collect()).unwrap()
    } else {
        let bits = 32 - max.leading_zeros();
        Frame::from_u16(i, w, h, bits as u8, data).unwrap()
    }
}

fn values(f: &Frame) -> Vec<u32> {
    match &f.pixels {
        Pixels::U8(d) => d.iter().map(|&v| v as u32).collect(),
        Pixels::U16(d) => d.iter().map(|&v| v as u32).collect(),
    }
}

#[test]
fn mraw_round_trip_8_12_16_bit_cih_and_cihx() {
    let dir = tmp("mraw-rt");
    for (bits, max) in [(8u8, 255u32), (12, 4095), (16, 65535)] {
        for kind in [HeaderKind::Cih, HeaderKind::Cihx] {
            let stem = dir.join(format!("rec{bits}-{kind:?}"));
            let mut w = MrawWriter::create(&stem, 6, 4, bits, 640.0, kind)
                .unwrap()
                .with_start_frame(-64);
            let frames: Vec<Frame> = (0..5).map(|i| ramp_frame(i, 6, 4, max)).collect();
            for f in &frames {
                w.write_frame(f).unwrap();
            }
            let (mraw, header) = w.finish().unwrap();
            assert_eq!(
                std::fs::metadata(&mraw).unwrap().len(),
                5 * 24 * bits as u64 / 8
            );
            // Open by header and by the .mraw path.
            for p in [&header, &mraw] {
                let mut src = open_video(p, &MetadataOverrides::default()).unwrap();
                let m = src.metadata().clone();
                assert_eq!((m.width_px, m.height_px, m.frame_count), (6, 4, 5));
                assert_eq!(m.fps, Some(640.0));
                assert_eq!(m.start_time_s, Some(-0.1));
                for (i, f) in frames.iter().enumerate() {
                    let g = src.read_frame(i).unwrap();
                    assert_eq!(values(&g), values(f), "{bits}-bit {kind:?} frame {i}");
                }
            }
        }
    }
}

#[test]
fn truncated_mraw_names_frame_and_offset_and_keeps_earlier_frames() {
    let dir = tmp("mraw-trunc");
    let stem = dir.join("cut");
    let mut w = MrawWriter::create(&stem, 8, 8, 12, 640.0, HeaderKind::Cih).unwrap();
    for i in 0..5 {
        w.write_frame(&ramp_frame(i, 8, 8, 4095)).unwrap();
    }
    let (mraw, cih) = w.finish().unwrap();
    // 96 bytes per frame; keep 3.5 frames.
    let bytes = std::fs::read(&mraw).unwrap();
    std::fs::write(&mraw, &bytes[..336]).unwrap();
    let mut src = MrawSource::open(&cih).unwrap();
    assert_eq!(src.frame_count(), 5);
    assert_eq!(src.complete_frames(), 3);
    for i in 0..3 {
        assert_eq!(
            values(&src.read_frame(i).unwrap()),
            values(&ramp_frame(i, 8, 8, 4095))
        );
    }
    match src.read_frame(3) {
        Err(ImagingError::TruncatedFrame {
            frame,
            offset,
            end,
            file_len,
            ..
        }) => {
            assert_eq!((frame, offset, end, file_len), (3, 288, 384, 336));
        }
        other => panic!("expected a truncation error, got {other:?}"),
    }
    let msg = src.read_frame(4).unwrap_err().to_string();
    assert!(msg.contains("frame 4") && msg.contains("384"), "{msg}");
    // Frames before the cut are still readable after the error.
    assert!(src.read_frame(1).is_ok());
}

#[test]
fn corrupt_header_is_refused_with_key_and_line() {
    let dir = tmp("cih-bad");
    let stem = dir.join("bad");
    let mut w = MrawWriter::create(&stem, 4, 4, 8, 640.0, HeaderKind::Cih).unwrap();
    w.write_frame(&ramp_frame(0, 4, 4, 255)).unwrap();
    let (_, cih) = w.finish().unwrap();
    let text = std::fs::read_to_string(&cih)
        .unwrap()
        .replace("Color Bit : 8", "Color Bit : 10");
    std::fs::write(&cih, text).unwrap();
    let msg = MrawSource::open(&cih).err().unwrap().to_string();
    assert!(msg.contains("Color Bit") && msg.contains("line"), "{msg}");
}

#[test]
fn folder_of_png_with_sidecar_in_natural_order_and_corrupt_frame() {
    let dir = tmp("folder");
    for (name, i) in [("f1.png", 1usize), ("f2.png", 2), ("f10.png", 10)] {
        let f = ramp_frame(i, 5, 3, 65535);
        let Pixels::U16(d) = &f.pixels else {
            unreachable!()
        };
        image::ImageBuffer::<image::Luma<u16>, _>::from_raw(5, 3, d.clone())
            .unwrap()
            .save(dir.join(name))
            .unwrap();
    }
    std::fs::write(dir.join("f3.png"), b"not a png at all").unwrap();
    Sidecar {
        fps: Some(640.0),
        pixel_pitch_um: Some(10.0),
        magnification: Some(0.5),
        synthetic: true,
        ..Sidecar::default()
    }
    .write_json(&dir)
    .unwrap();
    let mut src = open_video(
        &dir,
        &MetadataOverrides {
            fps: Some(500.0),
            ..Default::default()
        },
    )
    .unwrap();
    let m = src.metadata().clone();
    assert_eq!(m.frame_count, 4);
    assert_eq!(m.fps, Some(500.0), "override wins");
    assert_eq!(m.pixel_pitch_um, Some(10.0));
    assert!(m.synthetic);
    assert_eq!(
        values(&src.read_frame(0).unwrap()),
        values(&ramp_frame(1, 5, 3, 65535))
    );
    assert_eq!(
        values(&src.read_frame(1).unwrap()),
        values(&ramp_frame(2, 5, 3, 65535))
    );
    match src.read_frame(2) {
        Err(ImagingError::CorruptFrame { frame, path, .. }) => {
            assert_eq!(frame, 2);
            assert!(path.ends_with("f3.png"));
        }
        other => panic!("expected a corrupt-frame error, got {other:?}"),
    }
    assert_eq!(
        values(&src.read_frame(3).unwrap()),
        values(&ramp_frame(10, 5, 3, 65535))
    );
}

#[test]
fn bad_sidecar_key_is_refused() {
    let dir = tmp("sidecar-bad");
    image::GrayImage::new(4, 4).save(dir.join("a.png")).unwrap();
    std::fs::write(dir.join("overshoot-video.json"), "{\"fsp\": 640}").unwrap();
    let msg = open_video(&dir, &MetadataOverrides::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        msg.contains("overshoot-video.json") && msg.contains("fsp"),
        "{msg}"
    );
}

#[test]
fn multipage_tiff_round_trip_8_and_16_bit() {
    let dir = tmp("tiff");
    for max in [255u32, 65535] {
        let p = dir.join(format!("stack{max}.tif"));
        let frames: Vec<Frame> = (0..4).map(|i| ramp_frame(i, 7, 5, max)).collect();
        write_tiff_stack(&p, &frames).unwrap();
        let mut src = open_video(&p, &MetadataOverrides::default()).unwrap();
        assert_eq!(src.frame_count(), 4);
        // Random access, out of order.
        for i in [3, 0, 2, 1] {
            assert_eq!(
                values(&src.read_frame(i).unwrap()),
                values(&frames[i]),
                "page {i}"
            );
        }
        assert!(matches!(
            src.read_frame(4),
            Err(ImagingError::FrameOutOfRange { frame: 4, count: 4 })
        ));
    }
}

#[test]
fn truncated_tiff_keeps_what_it_can_and_never_panics() {
    let dir = tmp("tiff-cut");
    let p = dir.join("stack.tif");
    let frames: Vec<Frame> = (0..4).map(|i| ramp_frame(i, 64, 64, 255)).collect();
    write_tiff_stack(&p, &frames).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() * 5 / 8]).unwrap();
    let mut src = TiffStackSource::open(&p).unwrap();
    let n = src.frame_count();
    assert!(
        (1..4).contains(&n) || src.chain_error().is_some(),
        "n = {n}"
    );
    assert_eq!(values(&src.read_frame(0).unwrap()), values(&frames[0]));
    // Some page at or after the cut fails with its index; none panics.
    let mut failed = false;
    for (i, want) in frames.iter().enumerate() {
        match src.read_frame(i) {
            Ok(f) => assert_eq!(values(&f), values(want)),
            Err(e) => {
                failed = true;
                assert!(
                    e.to_string().contains(&format!("frame {i}"))
                        || matches!(e, ImagingError::FrameOutOfRange { .. }),
                    "{e}"
                );
            }
        }
    }
    assert!(failed);
}

#[test]
fn unknown_extension_and_missing_file_are_typed_errors() {
    let dir = tmp("ext");
    let p = dir.join("movie.avi");
    std::fs::write(&p, b"x").unwrap();
    assert!(matches!(
        open_video(&p, &MetadataOverrides::default()),
        Err(ImagingError::Unsupported { .. })
    ));
    assert!(matches!(
        open_video(&dir.join("none.cih"), &MetadataOverrides::default()),
        Err(ImagingError::Io { .. })
    ));
}

#[test]
fn analysis_of_a_truncated_mraw_keeps_early_frames_and_stops_at_the_cut() {
    let dir = tmp("mraw-analyze");
    let stem = dir.join("rec");
    let mut spec = RenderSpec::nominal();
    spec.width_px = 420;
    spec.height_px = 420;
    spec.strays.clear();
    spec.place(205.3, 210.8, 11.7, 2.1);
    let mut w = MrawWriter::create(&stem, 420, 420, 8, 640.0, HeaderKind::Cihx).unwrap();
    for i in 0..6 {
        w.write_frame(&render(&spec, i).0).unwrap();
    }
    let (mraw, hdr) = w.finish().unwrap();
    let bytes = std::fs::read(&mraw).unwrap();
    std::fs::write(&mraw, &bytes[..420 * 420 * 4 + 100]).unwrap();
    let mut src = MrawSource::open(&hdr).unwrap();
    let dets = analyze_source(
        &mut src,
        &AnalyzeOptions {
            batch_frames: 4,
            ..Default::default()
        },
        &mut |_, _| {},
        None,
    );
    // The four complete frames, then the truncated one (none after it).
    assert_eq!(dets.len(), 5);
    for d in &dets[..4] {
        assert!((d.dx_px.unwrap() - 11.7).abs() < 0.1, "{d:?}");
    }
    for d in &dets[4..] {
        match &d.rejection {
            Some(Rejection::ReadError(m)) => {
                assert!(m.contains(&format!("frame {}", d.index)), "{m}")
            }
            other => panic!("{other:?}"),
        }
    }
}
