//! `[optics]`, `[optics.illuminator]` and `[camera]`: refractive indices, the
//! LED illuminator and the high-speed camera.

use super::quantity::{Angle, Frequency, Length, Quantity, Time};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsParams {
    pub wavelength: Quantity<Length>,
    pub index_air: f64,
    pub index_cornea: f64,
    pub index_aqueous: f64,
    pub index_lens: f64,
    pub index_vitreous: f64,
    /// Probe point about which lens tilt is measured and applied ("D" in the study).
    pub tilt_pivot: String,
    pub illuminator: Illuminator,
}

/// LEDs on an arc of a circle in a plane in front of the eye, facing it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Illuminator {
    pub led_count: u32,
    /// Distance from the corneal apex to the plane of the LEDs, along the camera axis.
    pub distance: Quantity<Length>,
    /// Radius of the arc the LEDs sit on, centred on the camera axis.
    pub ring_radius: Quantity<Length>,
    /// Angular extent of the arc (180° = the study's semicircle).
    pub arc: Quantity<Angle>,
    /// Angle of the first LED, counter-clockwise from the camera's +x axis.
    pub arc_start: Quantity<Angle>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraParams {
    pub frame_rate: Quantity<Frequency>,
    pub width_px: u32,
    pub height_px: u32,
    pub pixel_pitch: Quantity<Length>,
    /// Lateral magnification of the telecentric lens (sensor / eye).
    pub magnification: f64,
    pub bit_depth: u32,
    pub exposure: Quantity<Time>,
}

impl OpticsParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.quantity("optics.wavelength", &self.wavelength, 200.0, 2000.0, "nm");
        v.number("optics.index_air", self.index_air, 1.0, 1.1);
        for (name, n) in [
            ("index_cornea", self.index_cornea),
            ("index_aqueous", self.index_aqueous),
            ("index_lens", self.index_lens),
            ("index_vitreous", self.index_vitreous),
        ] {
            v.number(&format!("optics.{name}"), n, 1.0, 2.0);
        }
        v.require(
            "optics.tilt_pivot",
            matches!(self.tilt_pivot.as_str(), "A" | "B" | "C" | "D" | "E"),
            format!(
                "tilt_pivot must name a probe point A–E, not '{}'",
                self.tilt_pivot
            ),
        );
        let il = &self.illuminator;
        v.number(
            "optics.illuminator.led_count",
            il.led_count as f64,
            1.0,
            64.0,
        );
        v.quantity(
            "optics.illuminator.distance",
            &il.distance,
            10.0,
            2000.0,
            "mm",
        );
        v.quantity(
            "optics.illuminator.ring_radius",
            &il.ring_radius,
            0.0,
            500.0,
            "mm",
        );
        v.quantity("optics.illuminator.arc", &il.arc, 0.0, 360.0, "deg");
        v.quantity(
            "optics.illuminator.arc_start",
            &il.arc_start,
            -360.0,
            360.0,
            "deg",
        );
    }
}

impl CameraParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.quantity("camera.frame_rate", &self.frame_rate, 1.0, 1e7, "Hz");
        v.number("camera.width_px", self.width_px as f64, 16.0, 16384.0);
        v.number("camera.height_px", self.height_px as f64, 16.0, 16384.0);
        v.quantity("camera.pixel_pitch", &self.pixel_pitch, 0.5, 100.0, "um");
        v.number("camera.magnification", self.magnification, 0.01, 100.0);
        v.require(
            "camera.bit_depth",
            matches!(self.bit_depth, 8 | 10 | 12 | 16),
            format!("bit_depth must be 8, 10, 12 or 16, not {}", self.bit_depth),
        );
        v.quantity("camera.exposure", &self.exposure, 1e-3, 1e6, "us");
        v.require(
            "camera.exposure",
            self.exposure.si() <= 1.0 / self.frame_rate.si() * (1.0 + 1e-9),
            "the exposure cannot be longer than the frame time",
        );
    }

    /// Size of one pixel at the eye (m).
    pub fn pixel_at_eye_m(&self) -> f64 {
        self.pixel_pitch.si() / self.magnification
    }
}
