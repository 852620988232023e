//! A folder of single-frame images (PNG, 8/16-bit TIFF, BMP), read one file
//! per frame, in natural order of their names (`f2.png` before `f10.png`).
//!
//! The frame rate and calibration come from an optional sidecar in the same
//! folder, `overshoot-video.json` or `overshoot-video.toml`:
//!
//! ```json
//! { "fps": 640, "pixel_pitch_um": 10, "magnification": 0.5,
//!   "start_time_s": 0.0, "synthetic": false, "description": "text" }
//! ```
//!
//! Every key is optional; unknown keys are refused so that typos are caught.
//! `"significant_bits": 12` states the depth of data in 16-bit frames
//! (8…16): LSB-aligned values must stay within 0…2^b − 1, MSB-aligned ones
//! (multiples of 2^(16−b)) are shifted down; 8 turns 16-bit frames into
//! 8-bit ones. Without it the depth is inferred from the data
//! ([`super::depth`]).

use super::error::{ImagingError, Result};
use super::frame::Frame;
use super::metadata::VideoMetadata;
use super::source::FrameSource;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Sidecar file names looked for, in this order.
pub const SIDECAR_NAMES: [&str; 2] = ["overshoot-video.json", "overshoot-video.toml"];

/// Contents of the sidecar file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// Frame rate [frames/s].
    pub fps: Option<f64>,
    /// Sensor pixel pitch [µm].
    pub pixel_pitch_um: Option<f64>,
    /// Camera magnification.
    pub magnification: Option<f64>,
    /// Time of the first frame [s].
    pub start_time_s: Option<f64>,
    /// True for rendered (synthetic) recordings.
    #[serde(default)]
    pub synthetic: bool,
    /// Free text: provenance, the command that made it.
    pub description: Option<String>,
}

/// Key of the sidecar that states the significant bits of 16-bit frames
/// (read beside [`Sidecar`], which keeps its fields).
pub const SIGNIFICANT_BITS_KEY: &str = "significant_bits";

impl Sidecar {
    /// Read the sidecar of `dir`, if there is one.
    pub fn find(dir: &Path) -> Result<Option<Sidecar>> {
        Ok(Sidecar::find_with_depth(dir)?.map(|(s, _)| s))
    }

    /// Read the sidecar of `dir` and its `significant_bits` (8…16), if any.
    pub fn find_with_depth(dir: &Path) -> Result<Option<(Sidecar, Option<u8>)>> {
        for name in SIDECAR_NAMES {
            let p = dir.join(name);
            if !p.exists() {
                continue;
            }
            let text = std::fs::read_to_string(&p).map_err(|e| ImagingError::io(&p, e))?;
            return Sidecar::parse(&text, &p).map(Some);
        }
        Ok(None)
    }

    /// Parse sidecar text and its `significant_bits` (8…16); `path` names
    /// it in messages, and its extension picks the syntax (`.json`, else
    /// TOML).
    pub fn parse(text: &str, path: &Path) -> Result<(Sidecar, Option<u8>)> {
        let header = |message: String| ImagingError::Header {
            path: path.into(),
            line: None,
            message,
        };
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let (bits, parsed) = if is_json {
            let mut v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
                let line = e.line();
                header(format!("line {line}: {e}"))
            })?;
            let bits = v
                .as_object_mut()
                .and_then(|o| o.remove(SIGNIFICANT_BITS_KEY))
                .map(|b| b.as_u64());
            (bits, serde_json::from_value(v).map_err(|e| e.to_string()))
        } else {
            let mut v: toml::Table = toml::from_str(text).map_err(|e| header(e.to_string()))?;
            let bits = v
                .remove(SIGNIFICANT_BITS_KEY)
                .map(|b| b.as_integer().and_then(|i| u64::try_from(i).ok()));
            (
                bits,
                v.try_into().map_err(|e: toml::de::Error| e.to_string()),
            )
        };
        let sidecar: Sidecar = parsed.map_err(header)?;
        let bits = match bits {
            None => None,
            Some(Some(b @ 8..=16)) => Some(b as u8),
            Some(_) => {
                return Err(header(format!(
                    "`{SIGNIFICANT_BITS_KEY}` must be an integer in 8..=16"
                )));
            }
        };
        Ok((sidecar, bits))
    }

    /// Write as `overshoot-video.json` into `dir`.
    pub fn write_json(&self, dir: &Path) -> Result<PathBuf> {
        let p = dir.join(SIDECAR_NAMES[0]);
        let text = serde_json::to_string_pretty(self).expect("sidecar serialises");
        std::fs::write(&p, text).map_err(|e| ImagingError::io(&p, e))?;
        Ok(p)
    }
}

/// Streams the frames of a folder.
pub struct FolderSource {
    dir: PathBuf,
    files: Vec<PathBuf>,
    meta: VideoMetadata,
    /// The sidecar's `significant_bits`, applied to every 16-bit frame.
    significant_bits: Option<u8>,
}

impl FolderSource {
    /// List the frames of `dir` and read the first one for size and depth.
    pub fn open(dir: &Path) -> Result<Self> {
        let rd = std::fs::read_dir(dir).map_err(|e| ImagingError::io(dir, e))?;
        let mut files = Vec::new();
        for entry in rd {
            let entry = entry.map_err(|e| ImagingError::io(dir, e))?;
            let p = entry.path();
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(|e| e.to_ascii_lowercase());
            if matches!(ext.as_deref(), Some("png" | "tif" | "tiff" | "bmp")) && p.is_file() {
                files.push(p);
            }
        }
        files.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
        if files.is_empty() {
            return Err(ImagingError::Empty { path: dir.into() });
        }
        let (sidecar, significant_bits) = Sidecar::find_with_depth(dir)?.unwrap_or_default();
        let first = apply_depth(decode_file(&files[0], 0)?, significant_bits, &files[0])?;
        let meta = VideoMetadata {
            format: "folder".into(),
            width_px: first.width_px,
            height_px: first.height_px,
            bit_depth: first.bit_depth,
            frame_count: files.len(),
            fps: sidecar.fps,
            pixel_pitch_um: sidecar.pixel_pitch_um,
            magnification: sidecar.magnification,
            start_time_s: sidecar.start_time_s,
            camera: None,
            synthetic: sidecar.synthetic,
        };
        Ok(FolderSource {
            dir: dir.into(),
            files,
            meta,
            significant_bits,
        })
    }

    /// The folder read.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of frame `i`.
    pub fn frame_path(&self, i: usize) -> Option<&Path> {
        self.files.get(i).map(|p| p.as_path())
    }
}

impl FrameSource for FolderSource {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }

    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        let path = self.files.get(i).ok_or(ImagingError::FrameOutOfRange {
            frame: i,
            count: self.files.len(),
        })?;
        let f = apply_depth(decode_file(path, i)?, self.significant_bits, path)?;
        if f.width_px != self.meta.width_px
            || f.height_px != self.meta.height_px
            || f.bit_depth != self.meta.bit_depth
        {
            return Err(ImagingError::FrameMismatch {
                path: path.clone(),
                frame: i,
                got_width_px: f.width_px,
                got_height_px: f.height_px,
                got_bits: f.bit_depth,
                want_width_px: self.meta.width_px,
                want_height_px: self.meta.height_px,
                want_bits: self.meta.bit_depth,
            });
        }
        Ok(f)
    }

    /// Frames are independent files: a second reader decodes in parallel.
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        Some(Box::new(FolderSource {
            dir: self.dir.clone(),
            files: self.files.clone(),
            meta: self.meta.clone(),
            significant_bits: self.significant_bits,
        }))
    }

    fn depth_stated(&self) -> bool {
        self.significant_bits.is_some()
    }
}

/// Give a 16-bit frame the sidecar's significant bits: LSB-aligned values
/// are kept (and must fit), MSB-aligned ones (every value a multiple of
/// 2^(16−b)) shifted down; 8 bits become 8-bit storage. 8-bit frames and
/// frames without a stated depth pass unchanged.
fn apply_depth(frame: Frame, bits: Option<u8>, path: &Path) -> Result<Frame> {
    let (Some(b), super::frame::Pixels::U16(d)) = (bits, &frame.pixels) else {
        return Ok(frame);
    };
    if b >= 16 {
        return Ok(frame);
    }
    let (max, or) = d.iter().fold((0u16, 0u16), |(m, o), &v| (m.max(v), o | v));
    let limit = ((1u32 << b) - 1) as u16;
    let shift = if max <= limit {
        0
    } else if or.trailing_zeros() >= 16 - b as u32 {
        16 - b as u32
    } else {
        return Err(ImagingError::CorruptFrame {
            path: path.into(),
            frame: frame.index,
            offset: None,
            message: format!(
                "value {max} exceeds the {limit} that `{SIGNIFICANT_BITS_KEY}` = {b} allows \
                 (and the values are not {b}-bit data shifted up); fix or remove the key"
            ),
        });
    };
    let (index, w, h) = (frame.index, frame.width_px, frame.height_px);
    let mut frame = frame;
    let mut data = frame.take_u16_buffer();
    if shift > 0 {
        data.iter_mut().for_each(|v| *v >>= shift);
    }
    if b == 8 {
        Frame::from_u8(index, w, h, data.into_iter().map(|v| v as u8).collect())
    } else {
        Frame::from_u16(index, w, h, b, data)
    }
}

/// Decode one image file into a mono frame (colour images are converted to
/// luma; 16-bit channels stay 16-bit).
pub fn decode_file(path: &Path, index: usize) -> Result<Frame> {
    let corrupt = |message: String| ImagingError::CorruptFrame {
        path: path.into(),
        frame: index,
        offset: None,
        message,
    };
    let reader = image::ImageReader::open(path).map_err(|e| ImagingError::io(path, e))?;
    let reader = reader
        .with_guessed_format()
        .map_err(|e| ImagingError::io(path, e))?;
    let img = reader.decode().map_err(|e| corrupt(e.to_string()))?;
    let (w, h) = (img.width(), img.height());
    let sixteen = matches!(
        img.color(),
        image::ColorType::L16
            | image::ColorType::La16
            | image::ColorType::Rgb16
            | image::ColorType::Rgba16
    );
    if sixteen {
        Frame::from_u16(index, w, h, 16, img.into_luma16().into_raw())
    } else {
        Frame::from_u8(index, w, h, img.into_luma8().into_raw())
    }
}

/// Compare names so that runs of digits compare by value.
pub fn natural_cmp(a: &str, b: &str) -> std::cmp::Ordering {
    let (mut ia, mut ib) = (a.chars().peekable(), b.chars().peekable());
    loop {
        match (ia.peek().copied(), ib.peek().copied()) {
            (None, None) => return std::cmp::Ordering::Equal,
            (None, Some(_)) => return std::cmp::Ordering::Less,
            (Some(_), None) => return std::cmp::Ordering::Greater,
            (Some(ca), Some(cb)) if ca.is_ascii_digit() && cb.is_ascii_digit() => {
                let take = |it: &mut std::iter::Peekable<std::str::Chars>| {
                    let mut s = String::new();
                    while let Some(c) = it.peek().copied().filter(|c| c.is_ascii_digit()) {
                        s.push(c);
                        it.next();
                    }
                    s
                };
                let (na, nb) = (take(&mut ia), take(&mut ib));
                let (ta, tb) = (na.trim_start_matches('0'), nb.trim_start_matches('0'));
                let ord = ta.len().cmp(&tb.len()).then_with(|| ta.cmp(tb));
                if ord != std::cmp::Ordering::Equal {
                    return ord;
                }
            }
            (Some(ca), Some(cb)) => {
                if ca != cb {
                    return ca.cmp(&cb);
                }
                ia.next();
                ib.next();
            }
        }
    }
}
