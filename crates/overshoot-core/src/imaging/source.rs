//! The frame-source abstraction: every import format streams one frame at a
//! time, so memory stays bounded by a frame (or a small batch) whatever the
//! recording length.
//!
//! Two optional methods serve the parallel analysis ([`super::pipeline`]):
//! [`FrameSource::read_frame_into`] decodes into a caller's reused frame
//! (no per-frame allocation where the format allows it), and
//! [`FrameSource::parallel_reader`] opens a second, independent reader of the
//! same recording so that two workers decode frames at the same time.

use super::error::{ImagingError, Result};
use super::frame::Frame;
use super::metadata::{MetadataOverrides, VideoMetadata};
use std::path::Path;
use std::sync::Arc;

/// A recording that can be read frame by frame, in any order.
pub trait FrameSource: Send {
    /// Metadata of the recording (after overrides, if wrapped).
    fn metadata(&self) -> &VideoMetadata;
    /// Number of frames the recording declares.
    fn frame_count(&self) -> usize {
        self.metadata().frame_count
    }
    /// Decode frame `i` (0-based). A bad frame gives an error naming it;
    /// other frames remain readable.
    fn read_frame(&mut self, i: usize) -> Result<Frame>;

    /// Decode frame `i` into `frame`, reusing its pixel buffer where the
    /// format allows (default: [`FrameSource::read_frame`], then a move).
    /// On error `frame` holds unspecified pixels but stays a valid frame.
    fn read_frame_into(&mut self, i: usize, frame: &mut Frame) -> Result<()> {
        *frame = self.read_frame(i)?;
        Ok(())
    }

    /// Another reader of the same recording with its own buffers (and file
    /// handle or shared positional reads), which decodes every frame exactly
    /// as this one does; `None` when the source cannot give one (readers then
    /// take turns on this one). Default `None`.
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        None
    }

    /// True when the recording states its significant bit depth (an MRAW
    /// header, a folder sidecar's `significant_bits`), so that 16-bit frames
    /// with `bit_depth` 16 are genuinely 16-bit and their levels are not
    /// inferred ([`super::depth`]). Default false.
    fn depth_stated(&self) -> bool {
        false
    }
}

/// Frames held in memory (tests, benches, rendered recordings); parallel
/// readers share the frames.
pub struct MemorySource {
    meta: VideoMetadata,
    frames: Arc<Vec<Frame>>,
}

impl MemorySource {
    /// Wrap frames; they must all share the first frame's size and depth.
    pub fn new(frames: Vec<Frame>, fps: Option<f64>) -> Result<Self> {
        let first = frames.first().ok_or_else(|| ImagingError::Empty {
            path: "<memory>".into(),
        })?;
        let meta = VideoMetadata {
            format: "memory".into(),
            width_px: first.width_px,
            height_px: first.height_px,
            bit_depth: first.bit_depth,
            frame_count: frames.len(),
            fps,
            pixel_pitch_um: None,
            magnification: None,
            start_time_s: None,
            camera: None,
            synthetic: true,
        };
        for (i, f) in frames.iter().enumerate() {
            if f.width_px != meta.width_px || f.height_px != meta.height_px {
                return Err(ImagingError::FrameMismatch {
                    path: "<memory>".into(),
                    frame: i,
                    got_width_px: f.width_px,
                    got_height_px: f.height_px,
                    got_bits: f.bit_depth,
                    want_width_px: meta.width_px,
                    want_height_px: meta.height_px,
                    want_bits: meta.bit_depth,
                });
            }
        }
        Ok(MemorySource {
            meta,
            frames: Arc::new(frames),
        })
    }

    /// Mutable metadata (to set calibration of rendered recordings).
    pub fn metadata_mut(&mut self) -> &mut VideoMetadata {
        &mut self.meta
    }
}

impl FrameSource for MemorySource {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }
    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        let mut f = self
            .frames
            .get(i)
            .cloned()
            .ok_or(ImagingError::FrameOutOfRange {
                frame: i,
                count: self.frames.len(),
            })?;
        f.index = i;
        Ok(f)
    }
    fn read_frame_into(&mut self, i: usize, frame: &mut Frame) -> Result<()> {
        let f = self.frames.get(i).ok_or(ImagingError::FrameOutOfRange {
            frame: i,
            count: self.frames.len(),
        })?;
        frame.copy_from(f);
        frame.index = i;
        Ok(())
    }
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        Some(Box::new(MemorySource {
            meta: self.meta.clone(),
            frames: Arc::clone(&self.frames),
        }))
    }
}

/// A source whose metadata has been overridden by the user.
pub struct Overridden {
    inner: Box<dyn FrameSource>,
    meta: VideoMetadata,
}

impl Overridden {
    pub fn new(inner: Box<dyn FrameSource>, overrides: &MetadataOverrides) -> Self {
        let mut meta = inner.metadata().clone();
        meta.apply(overrides);
        Overridden { inner, meta }
    }
}

impl FrameSource for Overridden {
    fn metadata(&self) -> &VideoMetadata {
        &self.meta
    }
    fn read_frame(&mut self, i: usize) -> Result<Frame> {
        self.inner.read_frame(i)
    }
    fn read_frame_into(&mut self, i: usize, frame: &mut Frame) -> Result<()> {
        self.inner.read_frame_into(i, frame)
    }
    fn depth_stated(&self) -> bool {
        self.inner.depth_stated()
    }
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        Some(Box::new(Overridden {
            inner: self.inner.parallel_reader()?,
            meta: self.meta.clone(),
        }))
    }
}

/// Open a recording by its path: a folder of frames, a `.cih`/`.cihx`/`.mraw`
/// Photron recording, or a (multi-page) `.tif`/`.tiff` file; then apply the
/// overrides.
pub fn open_video(path: &Path, overrides: &MetadataOverrides) -> Result<Box<dyn FrameSource>> {
    let inner: Box<dyn FrameSource> = if path.is_dir() {
        Box::new(super::folder::FolderSource::open(path)?)
    } else {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "cih" | "cihx" | "mraw" => Box::new(super::mraw::MrawSource::open(path)?),
            "tif" | "tiff" => Box::new(super::tiff_stack::TiffStackSource::open(path)?),
            _ => {
                if !path.exists() {
                    return Err(ImagingError::io(
                        path,
                        std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
                    ));
                }
                return Err(ImagingError::Unsupported {
                    path: path.into(),
                    what: format!(
                        "extension `.{ext}` (expected a folder of frames, .cih/.cihx/.mraw or .tif/.tiff)"
                    ),
                });
            }
        }
    };
    Ok(Box::new(Overridden::new(inner, overrides)))
}
