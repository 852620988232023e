//! `[render]`: how rendered camera frames of the Purkinje pattern are made
//! (see `optics::render`). Every field states its default, unit and effect.

use super::quantity::{Length, Quantity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderParams {
    /// Depth of the camera's object (focus) plane behind the corneal apex along
    /// the camera axis. Default 4 mm (near P1's virtual image); spots of images
    /// far from it are blurred by defocus.
    pub focus_depth: Quantity<Length>,
    /// Object-side numerical aperture of the telecentric lens. Default 0.02.
    /// Sets the defocus blur and the diffraction blur (σ ≈ 0.21 λ/NA).
    pub numerical_aperture: f64,
    /// Diameter of each LED's emitting area (a uniform disc). Default 1 mm.
    pub led_diameter: Quantity<Length>,
    /// Peak level of a P1 spot of the centred eye, as a fraction of full scale
    /// (plays the LED current). Default 6: P1 saturates, as in real recordings,
    /// so that P4 (≈ 60× dimmer at its peak) stands ≈ 5% of full scale above the background.
    pub p1_peak: f64,
    /// Uniform background level, fraction of full scale. Default 0.03.
    pub background: f64,
    /// Electrons at full scale (shot noise). Default 10000 e⁻.
    pub full_well_electrons: f64,
    /// Read noise, electrons RMS. Default 12 e⁻.
    pub read_noise_electrons: f64,
    /// Poses sampled across the exposure for motion blur. Default 8.
    pub exposure_samples: u32,
    /// Bits per pixel of the written PNGs, 8 or 16. Default 8.
    pub png_bit_depth: u32,
    /// Seed of the sensor-noise generator (frames are reproducible). Default 1.
    pub noise_seed: u64,
}

impl Default for RenderParams {
    /// The same values as the `[render]` section of the default scene file.
    fn default() -> Self {
        Self {
            focus_depth: Quantity::new(4.0, "mm").expect("mm is a length unit"),
            numerical_aperture: 0.02,
            led_diameter: Quantity::new(1.0, "mm").expect("mm is a length unit"),
            p1_peak: 6.0,
            background: 0.03,
            full_well_electrons: 10000.0,
            read_noise_electrons: 12.0,
            exposure_samples: 8,
            png_bit_depth: 8,
            noise_seed: 1,
        }
    }
}

impl RenderParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        let r = "render";
        v.quantity(
            &format!("{r}.focus_depth"),
            &self.focus_depth,
            -10.0,
            30.0,
            "mm",
        );
        v.number(
            &format!("{r}.numerical_aperture"),
            self.numerical_aperture,
            0.001,
            0.5,
        );
        v.quantity(
            &format!("{r}.led_diameter"),
            &self.led_diameter,
            0.0,
            20.0,
            "mm",
        );
        v.number(&format!("{r}.p1_peak"), self.p1_peak, 0.0, 100.0);
        v.number(&format!("{r}.background"), self.background, 0.0, 1.0);
        v.number(
            &format!("{r}.full_well_electrons"),
            self.full_well_electrons,
            10.0,
            1e7,
        );
        v.number(
            &format!("{r}.read_noise_electrons"),
            self.read_noise_electrons,
            0.0,
            1e4,
        );
        v.number(
            &format!("{r}.exposure_samples"),
            self.exposure_samples as f64,
            1.0,
            256.0,
        );
        v.require(
            &format!("{r}.png_bit_depth"),
            matches!(self.png_bit_depth, 8 | 16),
            format!("png_bit_depth must be 8 or 16, not {}", self.png_bit_depth),
        );
        v.number(
            &format!("{r}.noise_seed"),
            self.noise_seed as f64,
            0.0,
            i64::MAX as f64,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use std::path::Path;

    #[test]
    fn default_scene_render_section_equals_the_defaults() {
        assert_eq!(Scene::porcine_default().render, RenderParams::default());
    }

    #[test]
    fn scene_without_render_section_gets_the_defaults() {
        let text = crate::scene::PORCINE_EX_VIVO_2024_TOML;
        let cut = &text[..text.find("[render]").unwrap()];
        let scene = Scene::from_toml_str(cut, Path::new("t.toml")).unwrap();
        assert_eq!(scene.render, RenderParams::default());
    }

    #[test]
    fn bad_render_values_name_the_field_and_range() {
        let text = crate::scene::PORCINE_EX_VIVO_2024_TOML
            .replace("png_bit_depth = 8", "png_bit_depth = 12")
            .replace("numerical_aperture = 0.02", "numerical_aperture = 0.9");
        let err = Scene::from_toml_str(&text, Path::new("t.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("render.png_bit_depth"), "{err}");
        assert!(err.contains("render.numerical_aperture"), "{err}");
        assert!(err.contains("0.5"), "{err}");
        let unknown =
            crate::scene::PORCINE_EX_VIVO_2024_TOML.replace("noise_seed = 1", "noise_sed = 1");
        assert!(Scene::from_toml_str(&unknown, Path::new("t.toml")).is_err());
    }
}
