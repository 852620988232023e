//! Streaming MRAW reader: one `seek` + `read_exact` per frame into a reused
//! byte buffer, then unpacking into the frame's pixels.

use super::super::error::{ImagingError, Result};
use super::super::frame::Frame;
use super::super::metadata::VideoMetadata;
use super::super::source::FrameSource;
use super::cih::{BitSide, CihHeader, parse_cih_text, parse_cihx_bytes};
use super::packing::unpack12;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// A Photron MRAW recording with its CIH/CIHX header.
pub struct MrawSource {
    mraw_path: PathBuf,
    header_path: PathBuf,
    header: CihHeader,
    file: File,
    file_len: u64,
    frame_bytes: u64,
    buf: Vec<u8>,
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
        let frame_bytes = pixels * header.color_bit as u64 / 8;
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
            file,
            file_len,
            frame_bytes,
            buf: Vec::new(),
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

impl FrameSource for MrawSource {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }

    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        if i >= self.header.total_frames {
            return Err(ImagingError::FrameOutOfRange {
                frame: i,
                count: self.header.total_frames,
            });
        }
        let offset = i as u64 * self.frame_bytes;
        let end = offset + self.frame_bytes;
        if end > self.file_len {
            return Err(ImagingError::TruncatedFrame {
                path: self.mraw_path.clone(),
                frame: i,
                offset,
                end,
                file_len: self.file_len,
            });
        }
        self.buf.resize(self.frame_bytes as usize, 0);
        let io_err = |e| ImagingError::io(&self.mraw_path, e);
        self.file.seek(SeekFrom::Start(offset)).map_err(io_err)?;
        if let Err(e) = self.file.read_exact(&mut self.buf) {
            return Err(if e.kind() == std::io::ErrorKind::UnexpectedEof {
                ImagingError::TruncatedFrame {
                    path: self.mraw_path.clone(),
                    frame: i,
                    offset,
                    end,
                    file_len: self.file_len,
                }
            } else {
                ImagingError::io(&self.mraw_path, e)
            });
        }
        let (w, h) = (self.header.width_px, self.header.height_px);
        let n = w as usize * h as usize;
        let depth = self.header.effective_bit_depth;
        match self.header.color_bit {
            8 => Frame::from_u8(i, w, h, self.buf.clone()),
            12 => {
                let mut px = vec![0u16; n];
                unpack12(&self.buf, &mut px);
                Frame::from_u16(i, w, h, 12, px)
            }
            _ => {
                let shift = match self.header.effective_bit_side {
                    BitSide::Lower => 0,
                    BitSide::Higher => 16 - depth as u32,
                };
                let mask = ((1u32 << depth) - 1) as u16;
                let px: Vec<u16> = self
                    .buf
                    .chunks_exact(2)
                    .map(|b| (u16::from_le_bytes([b[0], b[1]]) >> shift) & mask)
                    .collect();
                Frame::from_u16(i, w, h, depth.max(9), px)
            }
        }
    }
}
