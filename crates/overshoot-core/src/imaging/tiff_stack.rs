//! Multi-page TIFF (one frame per page, 8- or 16-bit grey), streamed: the
//! page directory chain is walked once at open (tags only, no pixel data),
//! then each read seeks to its page and decodes that page alone.
//!
//! A chain that breaks (truncated or corrupt directory) keeps the pages before
//! the break; [`TiffStackSource::chain_error`] says where it broke.

use super::error::{ImagingError, Result};
use super::frame::Frame;
use super::metadata::VideoMetadata;
use super::source::FrameSource;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use tiff::decoder::{Decoder, DecodingResult};

/// Streams the pages of a multi-page TIFF.
pub struct TiffStackSource {
    path: PathBuf,
    decoder: Decoder<BufReader<File>>,
    meta: VideoMetadata,
    chain_error: Option<String>,
}

impl TiffStackSource {
    /// Open and count the pages.
    pub fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| ImagingError::io(path, e))?;
        let header_err = |message: String| ImagingError::Header {
            path: path.into(),
            line: None,
            message,
        };
        let mut decoder = Decoder::new(BufReader::new(file))
            .map_err(|e| header_err(format!("not a readable TIFF: {e}")))?;
        let (w, h) = decoder
            .dimensions()
            .map_err(|e| header_err(format!("page 0: {e}")))?;
        let bits = page_bits(&mut decoder).map_err(|m| header_err(format!("page 0: {m}")))?;
        let mut count = 1usize;
        let mut chain_error = None;
        while decoder.more_images() {
            match decoder.next_image() {
                Ok(()) => count += 1,
                Err(e) => {
                    chain_error = Some(format!("page directory {count}: {e}"));
                    break;
                }
            }
        }
        let meta = VideoMetadata {
            format: "tiff-stack".into(),
            width_px: w,
            height_px: h,
            bit_depth: bits,
            frame_count: count,
            fps: None,
            pixel_pitch_um: None,
            magnification: None,
            start_time_s: None,
            camera: None,
            synthetic: false,
        };
        Ok(TiffStackSource {
            path: path.into(),
            decoder,
            meta,
            chain_error,
        })
    }

    /// Why the page chain ended early, if it did.
    pub fn chain_error(&self) -> Option<&str> {
        self.chain_error.as_deref()
    }
}

fn page_bits(d: &mut Decoder<BufReader<File>>) -> std::result::Result<u8, String> {
    match d.colortype().map_err(|e| e.to_string())? {
        tiff::ColorType::Gray(8) => Ok(8),
        tiff::ColorType::Gray(16) => Ok(16),
        other => Err(format!(
            "colour type {other:?} (only 8/16-bit grey pages are read)"
        )),
    }
}

impl FrameSource for TiffStackSource {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }

    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        if i >= self.meta.frame_count {
            return Err(ImagingError::FrameOutOfRange {
                frame: i,
                count: self.meta.frame_count,
            });
        }
        let path = self.path.clone();
        let corrupt = |offset: Option<u64>, message: String| ImagingError::CorruptFrame {
            path: path.clone(),
            frame: i,
            offset,
            message,
        };
        self.decoder
            .seek_to_image(i)
            .map_err(|e| corrupt(None, format!("page directory: {e}")))?;
        let offset = self.decoder.ifd_pointer().map(|p| p.0);
        let (w, h) = self
            .decoder
            .dimensions()
            .map_err(|e| corrupt(offset, e.to_string()))?;
        let bits = page_bits(&mut self.decoder).map_err(|m| corrupt(offset, m))?;
        if (w, h, bits) != (self.meta.width_px, self.meta.height_px, self.meta.bit_depth) {
            return Err(ImagingError::FrameMismatch {
                path: self.path.clone(),
                frame: i,
                got_width_px: w,
                got_height_px: h,
                got_bits: bits,
                want_width_px: self.meta.width_px,
                want_height_px: self.meta.height_px,
                want_bits: self.meta.bit_depth,
            });
        }
        let data = self
            .decoder
            .read_image()
            .map_err(|e| corrupt(offset, e.to_string()))?;
        match data {
            DecodingResult::U8(v) => Frame::from_u8(i, w, h, v),
            DecodingResult::U16(v) => Frame::from_u16(i, w, h, 16, v),
            _ => Err(corrupt(offset, "unexpected sample type".into())),
        }
        .map_err(|e| corrupt(offset, e.to_string()))
    }

    /// A second decoder on its own handle of the file (the page count and
    /// chain error found at open are kept; pages are sought as they are read).
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        let file = File::open(&self.path).ok()?;
        let decoder = Decoder::new(BufReader::new(file)).ok()?;
        Some(Box::new(TiffStackSource {
            path: self.path.clone(),
            decoder,
            meta: self.meta.clone(),
            chain_error: self.chain_error.clone(),
        }))
    }
}

/// Write frames as a multi-page TIFF (uncompressed), for tests and exports.
pub fn write_tiff_stack(path: &Path, frames: &[Frame]) -> Result<()> {
    use tiff::encoder::{TiffEncoder, colortype};
    let file = File::create(path).map_err(|e| ImagingError::io(path, e))?;
    let mut enc = TiffEncoder::new(std::io::BufWriter::new(file))
        .map_err(|e| ImagingError::io(path, std::io::Error::other(e.to_string())))?;
    for f in frames {
        let r = match &f.pixels {
            super::frame::Pixels::U8(d) => {
                enc.write_image::<colortype::Gray8>(f.width_px, f.height_px, d)
            }
            super::frame::Pixels::U16(d) => {
                enc.write_image::<colortype::Gray16>(f.width_px, f.height_px, d)
            }
        };
        r.map_err(|e| ImagingError::io(path, std::io::Error::other(e.to_string())))?;
    }
    Ok(())
}
