//! Streaming MRAW reader: one positional read per frame (`pread`, no seek,
//! so parallel readers share the file handle and its read-ahead). 8-bit
//! frames are read straight into the caller's reused pixel buffer; 12- and
//! 16-bit frames into a reused byte buffer, then unpacked into the pixels.

use super::super::error::{ImagingError, Result};
use super::super::frame::Frame;
use super::super::metadata::VideoMetadata;
use super::super::source::FrameSource;
use super::cih::{BitSide, CihHeader, parse_cih_text, parse_cihx_bytes};
use super::packing::{unpack12, unpack16_le};
use crate::imaging::frame::Pixels;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A Photron MRAW recording with its CIH/CIHX header.
pub struct MrawSource {
    mraw_path: PathBuf,
    header_path: PathBuf,
    header: CihHeader,
    /// Shared by parallel readers (positional reads only).
    file: Arc<File>,
    file_len: u64,
    frame_bytes: u64,
    /// Packed bytes of 12/16-bit frames, reused.
    scratch: Vec<u8>,
    meta: VideoMetadata,
}

impl MrawSource {
    /// Open from the `.mraw` file or its `.cih`/`.cihx` header (the other one
    /// is found by stem; `.cihx` is preferred when both exist).
    pub fn open(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        let (header_path, mraw_path) = if ext == "mraw" {
            let hx = path.with_extension("cihx");
            let h = path.with_extension("cih");
            let header = if hx.exists() {
                hx
            } else if h.exists() {
                h
            } else {
                return Err(ImagingError::Header {
                    path: path.into(),
                    line: None,
                    message: "no `.cih` or `.cihx` header beside the MRAW file".into(),
                });
            };
            (header, path.to_path_buf())
        } else {
            (path.to_path_buf(), path.with_extension("mraw"))
        };
        let header = read_header(&header_path)?;
        if header
            .file_format
            .as_deref()
            .is_some_and(|f| !f.eq_ignore_ascii_case("mraw"))
        {
            return Err(ImagingError::Unsupported {
                path: header_path,
                what: format!(
                    "`File Format` = `{}` (only MRaw is read here)",
                    header.file_format.unwrap_or_default()
                ),
            });
        }
        let pixels = header.width_px as u64 * header.height_px as u64;
        if header.color_bit == 12 && pixels % 2 == 1 {
            return Err(ImagingError::Unsupported {
                path: header_path,
                what: "12-bit frames with an odd pixel count".into(),
            });
        }
        // Frame `i` starts at `i · frame_bytes`: the end of the last frame
        // must be a 64-bit byte offset (a header with 2^32 × 2^32 px frames
        // is refused, not wrapped).
        let frame_bytes = pixels
            .checked_mul(header.color_bit as u64)
            .map(|bits| bits / 8)
            .filter(|&b| b.checked_mul(header.total_frames as u64).is_some())
            .ok_or_else(|| ImagingError::Header {
                path: header_path.clone(),
                line: None,
                message: format!(
                    "{} frames of {}×{} px at {} bits do not fit in a 64-bit byte offset",
                    header.total_frames, header.width_px, header.height_px, header.color_bit
                ),
            })?;
        let file = File::open(&mraw_path).map_err(|e| ImagingError::io(&mraw_path, e))?;
        let file_len = file
            .metadata()
            .map_err(|e| ImagingError::io(&mraw_path, e))?
            .len();
        let meta = VideoMetadata {
            format: "mraw".into(),
            width_px: header.width_px,
            height_px: header.height_px,
            bit_depth: header.effective_bit_depth,
            frame_count: header.total_frames,
            fps: header.fps,
            pixel_pitch_um: None,
            magnification: None,
            start_time_s: header.fps.map(|f| header.start_frame as f64 / f),
            camera: header.camera.clone(),
            synthetic: false,
        };
        Ok(MrawSource {
            mraw_path,
            header_path,
            header,
            file: Arc::new(file),
            file_len,
            frame_bytes,
            scratch: Vec::new(),
            meta,
        })
    }

    /// The parsed header.
    pub fn header(&self) -> &CihHeader {
        &self.header
    }

    /// Path of the header file read.
    pub fn header_path(&self) -> &Path {
        &self.header_path
    }

    /// Bytes of one frame in the file (frame `i` starts at `i ·` this).
    pub fn frame_bytes(&self) -> u64 {
        self.frame_bytes
    }

    /// Frames wholly present in the file (≤ the header's count).
    pub fn complete_frames(&self) -> usize {
        ((self.file_len / self.frame_bytes) as usize).min(self.header.total_frames)
    }
}

fn read_header(path: &Path) -> Result<CihHeader> {
    let bytes = std::fs::read(path).map_err(|e| ImagingError::io(path, e))?;
    let is_xml = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("cihx"));
    if is_xml {
        parse_cihx_bytes(path, &bytes)
    } else {
        parse_cih_text(path, &String::from_utf8_lossy(&bytes))
    }
}

impl MrawSource {
    /// First byte of frame `i`, or why the frame cannot be read.
    fn frame_offset(&self, i: usize) -> Result<u64> {
        if i >= self.header.total_frames {
            return Err(ImagingError::FrameOutOfRange {
                frame: i,
                count: self.header.total_frames,
            });
        }
        let offset = i as u64 * self.frame_bytes;
        let end = offset + self.frame_bytes;
        if end > self.file_len {
            return Err(self.truncated(i, offset, end));
        }
        Ok(offset)
    }

    fn truncated(&self, frame: usize, offset: u64, end: u64) -> ImagingError {
        ImagingError::TruncatedFrame {
            path: self.mraw_path.clone(),
            frame,
            offset,
            end,
            file_len: self.file_len,
        }
    }

    /// Fill `buf` from the bytes of frame `i` starting at `offset`.
    fn read_bytes(&self, i: usize, offset: u64, buf: &mut [u8]) -> Result<()> {
        read_exact_at(&self.file, buf, offset).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                self.truncated(i, offset, offset + buf.len() as u64)
            } else {
                ImagingError::io(&self.mraw_path, e)
            }
        })
    }
}

/// Read exactly `buf.len()` bytes at `offset` without moving a shared cursor.
#[cfg(unix)]
fn read_exact_at(file: &File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

/// Read exactly `buf.len()` bytes at `offset` (Windows: `seek_read` loop).
#[cfg(windows)]
fn read_exact_at(file: &File, mut buf: &mut [u8], mut offset: u64) -> std::io::Result<()> {
    use std::os::windows::fs::FileExt;
    while !buf.is_empty() {
        match file.seek_read(buf, offset) {
            Ok(0) => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            Ok(n) => {
                buf = &mut buf[n..];
                offset += n as u64;
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

impl FrameSource for MrawSource {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }

    /// The header's effective bit depth states it.
    fn depth_stated(&self) -> bool {
        true
    }

    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        let mut f = Frame::empty();
        self.read_frame_into(i, &mut f)?;
        Ok(f)
    }

    fn read_frame_into(&mut self, i: usize, frame: &mut Frame) -> Result<()> {
        let offset = self.frame_offset(i)?;
        let (w, h) = (self.header.width_px, self.header.height_px);
        let n = w as usize * h as usize;
        let depth = self.header.effective_bit_depth;
        frame.index = i;
        frame.width_px = w;
        frame.height_px = h;
        // The buffer is put back before any error returns, so `frame` stays
        // a valid w×h frame and keeps its allocation.
        match self.header.color_bit {
            8 => {
                let mut px = frame.take_u8_buffer();
                px.resize(n, 0);
                let r = self.read_bytes(i, offset, &mut px);
                frame.bit_depth = 8;
                frame.pixels = Pixels::U8(px);
                r
            }
            bits => {
                let mut bytes = std::mem::take(&mut self.scratch);
                bytes.resize(self.frame_bytes as usize, 0);
                let r = self.read_bytes(i, offset, &mut bytes);
                let mut px = frame.take_u16_buffer();
                px.resize(n, 0);
                let shift = match self.header.effective_bit_side {
                    BitSide::Lower => 0,
                    BitSide::Higher => 16 - depth as u32,
                };
                match (r.is_ok(), bits) {
                    (false, _) => {}
                    (true, 12) => unpack12(&bytes, &mut px),
                    (true, _) => unpack16_le(&bytes, shift, ((1u32 << depth) - 1) as u16, &mut px),
                }
                frame.bit_depth = if bits == 12 { 12 } else { depth.max(9) };
                frame.pixels = Pixels::U16(px);
                self.scratch = bytes;
                r
            }
        }
    }

    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        Some(Box::new(MrawSource {
            mraw_path: self.mraw_path.clone(),
            header_path: self.header_path.clone(),
            header: self.header.clone(),
            file: Arc::clone(&self.file),
            file_len: self.file_len,
            frame_bytes: self.frame_bytes,
            scratch: Vec::new(),
            meta: self.meta.clone(),
        }))
    }
}
