//! MRAW writer (8-, 12- or 16-bit), with a CIH or CIHX header; used by tests
//! and to export rendered recordings in the camera's own format.

use super::super::error::{ImagingError, Result};
use super::super::frame::{Frame, Pixels};
use super::packing::pack12;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Which header to write beside the MRAW file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaderKind {
    /// Text `Key : Value` header (`.cih`).
    Cih,
    /// XML header with a short binary preamble (`.cihx`).
    Cihx,
}

/// Writes frames one by one; the header is written by [`MrawWriter::finish`].
pub struct MrawWriter {
    stem: PathBuf,
    out: BufWriter<File>,
    width_px: u32,
    height_px: u32,
    color_bit: u8,
    fps: f64,
    start_frame: i64,
    frames: usize,
    kind: HeaderKind,
    scratch: Vec<u8>,
}

impl MrawWriter {
    /// Create `<stem>.mraw`; `color_bit` is 8, 12 or 16.
    pub fn create(
        stem: &Path,
        width_px: u32,
        height_px: u32,
        color_bit: u8,
        fps: f64,
        kind: HeaderKind,
    ) -> Result<Self> {
        if ![8, 12, 16].contains(&color_bit) {
            return Err(ImagingError::InvalidParameter {
                field: "color_bit",
                message: format!("{color_bit} (allowed: 8, 12, 16)"),
            });
        }
        if color_bit == 12 && (width_px as u64 * height_px as u64) % 2 == 1 {
            return Err(ImagingError::InvalidParameter {
                field: "color_bit",
                message: "12-bit packing needs an even pixel count".into(),
            });
        }
        let path = stem.with_extension("mraw");
        let file = File::create(&path).map_err(|e| ImagingError::io(&path, e))?;
        Ok(MrawWriter {
            stem: stem.into(),
            out: BufWriter::new(file),
            width_px,
            height_px,
            color_bit,
            fps,
            start_frame: 0,
            frames: 0,
            kind,
            scratch: Vec::new(),
        })
    }

    /// Set the header's `Start Frame` (frames relative to the trigger).
    pub fn with_start_frame(mut self, start_frame: i64) -> Self {
        self.start_frame = start_frame;
        self
    }

    /// Append a frame. 8-bit frames go to any depth (scaled by a shift); 16-bit
    /// frames are masked to the container depth.
    pub fn write_frame(&mut self, f: &Frame) -> Result<()> {
        if (f.width_px, f.height_px) != (self.width_px, self.height_px) {
            return Err(ImagingError::InvalidParameter {
                field: "frame",
                message: format!(
                    "frame {} is {}×{}, writer is {}×{}",
                    f.index, f.width_px, f.height_px, self.width_px, self.height_px
                ),
            });
        }
        let values: Vec<u16> = match &f.pixels {
            Pixels::U8(d) => d.iter().map(|&v| v as u16).collect(),
            Pixels::U16(d) => d.clone(),
        };
        self.scratch.clear();
        match self.color_bit {
            8 => self
                .scratch
                .extend(values.iter().map(|&v| v.min(255) as u8)),
            12 => pack12(&values, &mut self.scratch),
            _ => {
                for v in values {
                    self.scratch.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        let path = self.stem.with_extension("mraw");
        self.out
            .write_all(&self.scratch)
            .map_err(|e| ImagingError::io(&path, e))?;
        self.frames += 1;
        Ok(())
    }

    /// Flush the data and write the header; returns (mraw path, header path).
    pub fn finish(mut self) -> Result<(PathBuf, PathBuf)> {
        let mraw = self.stem.with_extension("mraw");
        self.out.flush().map_err(|e| ImagingError::io(&mraw, e))?;
        let eff = if self.color_bit == 16 {
            16
        } else {
            self.color_bit
        };
        let (hp, bytes) = match self.kind {
            HeaderKind::Cih => {
                let text = format!(
                    "#Camera Information Header\nCamera Type : Overshoot MrawWriter\n\
                     Record Rate(fps) : {}\nTotal Frame : {}\nOriginal Total Frame : {}\n\
                     Start Frame : {}\nImage Width : {}\nImage Height : {}\nColor Type : Mono\n\
                     Color Bit : {}\nFile Format : MRaw\nEffectiveBit Depth : {}\n\
                     EffectiveBit Side : Lower\n\nEND\n",
                    self.fps,
                    self.frames,
                    self.frames,
                    self.start_frame,
                    self.width_px,
                    self.height_px,
                    self.color_bit,
                    eff
                );
                (self.stem.with_extension("cih"), text.into_bytes())
            }
            HeaderKind::Cihx => {
                let xml = format!(
                    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<cih>\n\
                     <deviceInfo><deviceName>Overshoot MrawWriter</deviceName></deviceInfo>\n\
                     <recordInfo><recordRate>{}</recordRate></recordInfo>\n\
                     <frameInfo><totalFrame>{}</totalFrame><recordedFrame>{}</recordedFrame>\
                     <startFrame>{}</startFrame></frameInfo>\n\
                     <imageDataInfo><resolution><width>{}</width><height>{}</height></resolution>\
                     <colorInfo><type>Mono</type><bit>{}</bit></colorInfo>\
                     <effectiveBit><depth>{}</depth><side>Lower</side></effectiveBit></imageDataInfo>\n\
                     <imageFileInfo><fileFormat>MRaw</fileFormat></imageFileInfo>\n</cih>\n",
                    self.fps,
                    self.frames,
                    self.frames,
                    self.start_frame,
                    self.width_px,
                    self.height_px,
                    self.color_bit,
                    eff
                );
                // A binary preamble, as the camera software writes one.
                let mut b = vec![0x00, 0x01, 0x7F, 0xFE];
                b.extend_from_slice(xml.as_bytes());
                (self.stem.with_extension("cihx"), b)
            }
        };
        std::fs::write(&hp, bytes).map_err(|e| ImagingError::io(&hp, e))?;
        Ok((mraw, hp))
    }
}
