//! Recording metadata and the camera-to-eye calibration.
//!
//! The scale at the eye is `mm_per_px = pixel_pitch_um / 1000 / magnification`
//! (telecentric lens: constant over the field). The study: 10 µm pixels,
//! 0.5× → 0.020 mm per pixel; 640 fps.

use serde::{Deserialize, Serialize};

/// What a recording says about itself (fields it does not state are `None`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VideoMetadata {
    /// "mraw", "tiff-stack" or "folder".
    pub format: String,
    pub width_px: u32,
    pub height_px: u32,
    /// Significant bits per pixel.
    pub bit_depth: u8,
    pub frame_count: usize,
    /// Frame rate [frames/s].
    pub fps: Option<f64>,
    /// Sensor pixel pitch [µm].
    pub pixel_pitch_um: Option<f64>,
    /// Optical magnification (image size / object size).
    pub magnification: Option<f64>,
    /// Time of frame 0 relative to the camera trigger [s].
    pub start_time_s: Option<f64>,
    /// Camera model, if the header names it.
    pub camera: Option<String>,
    /// True when the recording says it was rendered, not filmed.
    pub synthetic: bool,
}

/// User-supplied values that replace or fill in the file's metadata.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MetadataOverrides {
    pub fps: Option<f64>,
    pub pixel_pitch_um: Option<f64>,
    pub magnification: Option<f64>,
    pub start_time_s: Option<f64>,
}

impl VideoMetadata {
    /// Apply overrides: each `Some` replaces the file's value.
    pub fn apply(&mut self, o: &MetadataOverrides) {
        if o.fps.is_some() {
            self.fps = o.fps;
        }
        if o.pixel_pitch_um.is_some() {
            self.pixel_pitch_um = o.pixel_pitch_um;
        }
        if o.magnification.is_some() {
            self.magnification = o.magnification;
        }
        if o.start_time_s.is_some() {
            self.start_time_s = o.start_time_s;
        }
    }
}

/// Scale from image pixels to millimetres at the eye, and time base.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Frame rate [frames/s].
    pub fps: f64,
    /// Sensor pixel pitch [µm].
    pub pixel_pitch_um: f64,
    /// Magnification of the camera lens.
    pub magnification: f64,
    /// Time of frame 0 [s].
    pub start_time_s: f64,
}

impl Calibration {
    /// The study's camera: 640 fps, 10 µm pixels, 0.5× telecentric lens.
    pub fn study_default() -> Self {
        Calibration {
            fps: 640.0,
            pixel_pitch_um: 10.0,
            magnification: 0.5,
            start_time_s: 0.0,
        }
    }

    /// Millimetres at the eye per image pixel.
    pub fn mm_per_px(&self) -> f64 {
        self.pixel_pitch_um * 1e-3 / self.magnification
    }

    /// Time of frame `i` [s].
    pub fn frame_time_s(&self, i: usize) -> f64 {
        self.start_time_s + i as f64 / self.fps
    }

    /// Calibration from metadata, filling gaps from the study defaults.
    /// Returns the calibration and the names of the fields that were defaulted.
    pub fn from_metadata(m: &VideoMetadata) -> (Self, Vec<&'static str>) {
        let d = Calibration::study_default();
        let mut defaulted = Vec::new();
        let mut pick = |v: Option<f64>, dv: f64, name: &'static str| match v {
            Some(x) => x,
            None => {
                defaulted.push(name);
                dv
            }
        };
        let c = Calibration {
            fps: pick(m.fps, d.fps, "fps"),
            pixel_pitch_um: pick(m.pixel_pitch_um, d.pixel_pitch_um, "pixel_pitch_um"),
            magnification: pick(m.magnification, d.magnification, "magnification"),
            start_time_s: pick(m.start_time_s, d.start_time_s, "start_time_s"),
        };
        (c, defaulted)
    }

    /// Check that every value is finite and positive where it must be.
    pub fn validate(&self) -> super::Result<()> {
        let bad = |field: &'static str, v: f64| super::ImagingError::InvalidParameter {
            field,
            message: format!("{v} must be finite and > 0"),
        };
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(bad("fps", self.fps));
        }
        if !(self.pixel_pitch_um.is_finite() && self.pixel_pitch_um > 0.0) {
            return Err(bad("pixel_pitch_um", self.pixel_pitch_um));
        }
        if !(self.magnification.is_finite() && self.magnification > 0.0) {
            return Err(bad("magnification", self.magnification));
        }
        if !self.start_time_s.is_finite() {
            return Err(super::ImagingError::InvalidParameter {
                field: "start_time_s",
                message: "must be finite".into(),
            });
        }
        Ok(())
    }
}
