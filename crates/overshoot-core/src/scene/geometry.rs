//! `[geometry]`: the parametric 2D horizontal section of the eye.
//!
//! Frame (the *eye frame*): origin at the centre of the scleral circle,
//! +y along the optical axis towards the cornea (and the camera at the end of
//! the rotation), +x to the right when looking at the eye from the front
//! (the camera's +x), z out of the section (up). Angles are counter-clockwise
//! about +z. Lengths are measured as named below; every value is editable.

use super::quantity::{Length, Quantity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryParams {
    /// Outer radius of the scleral circle (globe).
    pub sclera_outer_radius: Quantity<Length>,
    /// Radial thickness of the sclera.
    pub sclera_thickness: Quantity<Length>,
    /// Chord of the limbus on the outer scleral circle (corneal diameter).
    pub cornea_diameter: Quantity<Length>,
    /// Apical radius of the anterior corneal surface.
    pub cornea_anterior_radius: Quantity<Length>,
    /// Conic constant Q of the anterior corneal surface (0 sphere, <0 prolate).
    pub cornea_anterior_conic: f64,
    /// Apical radius of the posterior corneal surface.
    pub cornea_posterior_radius: Quantity<Length>,
    /// Conic constant of the posterior corneal surface.
    pub cornea_posterior_conic: f64,
    /// Central (axial) corneal thickness.
    pub cornea_central_thickness: Quantity<Length>,
    /// Posterior corneal vertex to anterior lens vertex (point D).
    pub anterior_chamber_depth: Quantity<Length>,
    /// Axial lens thickness, anterior vertex D to posterior vertex E.
    pub lens_thickness: Quantity<Length>,
    /// Lens diameter at its equator.
    pub lens_equatorial_diameter: Quantity<Length>,
    /// Axial distance from D to the equatorial plane of the lens.
    pub lens_anterior_depth: Quantity<Length>,
    /// Apical radius of the anterior lens surface (magnitude).
    pub lens_anterior_radius: Quantity<Length>,
    /// Apical radius of the posterior lens surface (magnitude; it curves backwards).
    pub lens_posterior_radius: Quantity<Length>,
    /// Radial gap between the lens equator and the inner face of the ciliary body,
    /// bridged by the zonules.
    pub zonule_span: Quantity<Length>,
    /// Axial extent of the ciliary body along the inner scleral wall, from the inner limbus backwards.
    pub ciliary_body_length: Quantity<Length>,
    /// Rotation centre relative to the scleral centre, x then y.
    pub rotation_center_offset_x: Quantity<Length>,
    pub rotation_center_offset_y: Quantity<Length>,
}

impl GeometryParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        let g = "geometry";
        v.quantity(
            &format!("{g}.sclera_outer_radius"),
            &self.sclera_outer_radius,
            5.0,
            25.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.sclera_thickness"),
            &self.sclera_thickness,
            0.1,
            3.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.cornea_diameter"),
            &self.cornea_diameter,
            5.0,
            25.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.cornea_anterior_radius"),
            &self.cornea_anterior_radius,
            4.0,
            20.0,
            "mm",
        );
        v.number(
            &format!("{g}.cornea_anterior_conic"),
            self.cornea_anterior_conic,
            -3.0,
            3.0,
        );
        v.quantity(
            &format!("{g}.cornea_posterior_radius"),
            &self.cornea_posterior_radius,
            3.0,
            20.0,
            "mm",
        );
        v.number(
            &format!("{g}.cornea_posterior_conic"),
            self.cornea_posterior_conic,
            -3.0,
            3.0,
        );
        v.quantity(
            &format!("{g}.cornea_central_thickness"),
            &self.cornea_central_thickness,
            0.2,
            3.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.anterior_chamber_depth"),
            &self.anterior_chamber_depth,
            0.5,
            6.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.lens_thickness"),
            &self.lens_thickness,
            1.0,
            12.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.lens_equatorial_diameter"),
            &self.lens_equatorial_diameter,
            3.0,
            16.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.lens_anterior_depth"),
            &self.lens_anterior_depth,
            0.3,
            10.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.lens_anterior_radius"),
            &self.lens_anterior_radius,
            2.0,
            30.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.lens_posterior_radius"),
            &self.lens_posterior_radius,
            2.0,
            30.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.zonule_span"),
            &self.zonule_span,
            0.2,
            5.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.ciliary_body_length"),
            &self.ciliary_body_length,
            0.5,
            10.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.rotation_center_offset_x"),
            &self.rotation_center_offset_x,
            -5.0,
            5.0,
            "mm",
        );
        v.quantity(
            &format!("{g}.rotation_center_offset_y"),
            &self.rotation_center_offset_y,
            -5.0,
            5.0,
            "mm",
        );
        v.require(
            &format!("{g}.sclera_thickness"),
            self.sclera_thickness.si() < 0.5 * self.sclera_outer_radius.si(),
            "the sclera must be thinner than half the globe radius",
        );
        v.require(
            &format!("{g}.cornea_diameter"),
            self.cornea_diameter.si() < 2.0 * self.sclera_outer_radius.si(),
            "the corneal diameter must be smaller than the globe diameter",
        );
        v.require(
            &format!("{g}.lens_anterior_depth"),
            self.lens_anterior_depth.si() < self.lens_thickness.si(),
            "the equatorial plane must lie inside the lens (anterior depth < thickness)",
        );
    }
}
