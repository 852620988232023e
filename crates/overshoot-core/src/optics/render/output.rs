//! Writing a rendered sequence: `frame_00000.png`, … plus `metadata.json`
//! (fps, pixel pitch, magnification, exposure, bit depth and per-frame truth).

use super::raster::Frame;
use super::{FrameTruth, PoseHistory, Renderer};
use crate::optics::error::OpticsError;
use crate::progress::Progress;
use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Serialize)]
pub struct SequenceMetadata<'a> {
    pub frame_rate_hz: f64,
    pub exposure_s: f64,
    pub width_px: usize,
    pub height_px: usize,
    pub pixel_pitch_um: f64,
    pub magnification: f64,
    pub pixel_at_eye_um: f64,
    pub png_bit_depth: u32,
    pub pixel_convention: &'a str,
    pub frames: &'a [FrameTruth],
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> OpticsError {
    OpticsError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Encode one quantised frame as a grayscale PNG.
pub fn write_png(
    path: &Path,
    width: usize,
    height: usize,
    bits: u32,
    pixels: &[u16],
) -> Result<(), OpticsError> {
    let file = std::fs::File::create(path).map_err(|e| write_err(path, e))?;
    let encoder = PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        CompressionType::Fast,
        FilterType::Sub,
    );
    let result = if bits == 8 {
        let bytes: Vec<u8> = pixels.iter().map(|&v| v as u8).collect();
        encoder.write_image(
            &bytes,
            width as u32,
            height as u32,
            image::ExtendedColorType::L8,
        )
    } else {
        let bytes: Vec<u8> = pixels.iter().flat_map(|v| v.to_ne_bytes()).collect();
        encoder.write_image(
            &bytes,
            width as u32,
            height as u32,
            image::ExtendedColorType::L16,
        )
    };
    result.map_err(|e| write_err(path, e))
}

/// Render `frames` frames of `history` (from `t0_s`) into `dir`. Returns the truth.
pub fn write_sequence(
    renderer: &Renderer,
    history: &PoseHistory,
    t0_s: f64,
    frames: usize,
    dir: &Path,
    progress: &Progress,
) -> Result<Vec<FrameTruth>, OpticsError> {
    std::fs::create_dir_all(dir).map_err(|e| write_err(dir, e))?;
    let bits = renderer.params.png_bit_depth;
    let (width, height) = (renderer.width, renderer.height);
    let mut frame = Frame::new(width, height);
    let mut truth = Vec::with_capacity(frames);
    // PNG encoding runs on a second thread, one frame behind the renderer.
    let (to_writer, from_renderer) = std::sync::mpsc::sync_channel::<(PathBuf, Vec<u16>)>(2);
    let (recycle, reuse) = std::sync::mpsc::channel::<Vec<u16>>();
    std::thread::scope(|scope| -> Result<(), OpticsError> {
        let writer = scope.spawn(move || -> Result<(), OpticsError> {
            for (path, pixels) in from_renderer {
                write_png(&path, width, height, bits, &pixels)?;
                recycle.send(pixels).ok();
            }
            Ok(())
        });
        let mut result = Ok(());
        for k in 0..frames {
            if let Err(e) = progress.check() {
                result = Err(write_err(dir, e));
                break;
            }
            truth.push(renderer.render_frame(history, k, t0_s, &mut frame));
            let mut pixels = reuse.try_recv().unwrap_or_default();
            Renderer::quantize(&frame, bits, &mut pixels);
            if to_writer
                .send((dir.join(format!("frame_{k:05}.png")), pixels))
                .is_err()
            {
                break; // the writer stopped on an error, reported below
            }
            progress.report((k + 1) as f64 / frames as f64, "rendering frames");
        }
        drop(to_writer);
        let written = writer.join().unwrap_or_else(|_| {
            Err(OpticsError::Write {
                path: dir.display().to_string(),
                message: "the PNG writer thread panicked".into(),
            })
        });
        result.and(written)
    })?;
    let meta = SequenceMetadata {
        frame_rate_hz: renderer.frame_rate_hz,
        exposure_s: renderer.exposure_s,
        width_px: renderer.width,
        height_px: renderer.height,
        pixel_pitch_um: renderer.rx.pixel_pitch_m * 1e6,
        magnification: renderer.rx.magnification,
        pixel_at_eye_um: renderer.pixel_m * 1e6,
        png_bit_depth: bits,
        pixel_convention: "pixel centres at integer (x_px, y_px); x_px grows with world +x, y_px grows downwards (world -z); the camera axis hits the sensor centre ((W-1)/2, (H-1)/2); mm are world (x, z) at the eye",
        frames: &truth,
    };
    let path = dir.join("metadata.json");
    let text = serde_json::to_string_pretty(&meta).map_err(|e| write_err(&path, e))?;
    std::fs::write(&path, text).map_err(|e| write_err(&path, e))?;
    Ok(truth)
}
