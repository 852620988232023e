//! `[materials.*]`, `[zonules]`, `[fluids.*]` and `[pressure]`: constitutive data.

use super::quantity::{Density, Length, Pressure, Quantity, Viscosity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

/// An isotropic linear-elastic solid (St. Venant–Kirchhoff when geometric
/// nonlinearity is on), or a rigid body when `rigid = true`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidMaterial {
    pub youngs_modulus: Quantity<Pressure>,
    pub poisson_ratio: f64,
    pub density: Quantity<Density>,
    /// Move rigidly with the prescribed rotation instead of deforming.
    #[serde(default)]
    pub rigid: bool,
}

impl SolidMaterial {
    pub(crate) fn validate(&self, v: &mut Validator, field: &str) {
        v.quantity(
            &format!("{field}.youngs_modulus"),
            &self.youngs_modulus,
            1.0,
            1e12,
            "Pa",
        );
        v.number(
            &format!("{field}.poisson_ratio"),
            self.poisson_ratio,
            0.0,
            0.4999,
        );
        v.quantity(
            &format!("{field}.density"),
            &self.density,
            100.0,
            20000.0,
            "kg/m^3",
        );
    }
}

/// The solid parts of the eye.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Materials {
    pub cornea: SolidMaterial,
    pub sclera: SolidMaterial,
    pub ciliary_body: SolidMaterial,
    pub lens: SolidMaterial,
}

/// The three zonule pairs (anterior, equatorial, posterior): material and attachment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zonules {
    pub youngs_modulus: Quantity<Pressure>,
    pub poisson_ratio: f64,
    pub density: Quantity<Density>,
    /// Thickness of each zonule band in the section.
    pub thickness: Quantity<Length>,
    /// Distance along the lens surface from the equator to the anterior attachment.
    pub anterior_attachment: Quantity<Length>,
    /// Distance along the lens surface from the equator to the posterior attachment.
    pub posterior_attachment: Quantity<Length>,
    /// Axial spacing of the three attachments on the ciliary body face.
    pub ciliary_attachment_spacing: Quantity<Length>,
    /// Resting tension of the bands (this tool; the study gives none): an
    /// isotropic in-plane pre-stress whose initial-stress stiffness resists
    /// the bands' transverse deflection. 0 (default) = untensioned.
    #[serde(default = "no_tension")]
    pub pretension: Quantity<Pressure>,
}

fn no_tension() -> Quantity<Pressure> {
    Quantity::from_si(0.0)
}

impl Zonules {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.quantity(
            "zonules.youngs_modulus",
            &self.youngs_modulus,
            1.0,
            1e10,
            "Pa",
        );
        v.number("zonules.poisson_ratio", self.poisson_ratio, 0.0, 0.4999);
        v.quantity("zonules.density", &self.density, 100.0, 20000.0, "kg/m^3");
        v.quantity("zonules.thickness", &self.thickness, 5.0, 500.0, "um");
        v.quantity(
            "zonules.anterior_attachment",
            &self.anterior_attachment,
            0.1,
            5.0,
            "mm",
        );
        v.quantity(
            "zonules.posterior_attachment",
            &self.posterior_attachment,
            0.1,
            5.0,
            "mm",
        );
        v.quantity(
            "zonules.ciliary_attachment_spacing",
            &self.ciliary_attachment_spacing,
            0.1,
            3.0,
            "mm",
        );
        v.quantity("zonules.pretension", &self.pretension, 0.0, 1e7, "Pa");
    }
}

/// A Newtonian incompressible fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidMaterial {
    pub density: Quantity<Density>,
    pub viscosity: Quantity<Viscosity>,
    /// Shear modulus of the humor as a Kelvin–Voigt gel (this tool; the
    /// study's humors are Newtonian). 0 (default) = a Newtonian liquid;
    /// term `gel` (`fsi::terms::gel`), effect `vitreous_gel`.
    #[serde(default = "no_gel")]
    pub shear_modulus: Quantity<Pressure>,
}

fn no_gel() -> Quantity<Pressure> {
    Quantity::from_si(0.0)
}

impl FluidMaterial {
    pub(crate) fn validate(&self, v: &mut Validator, field: &str) {
        v.quantity(
            &format!("{field}.density"),
            &self.density,
            100.0,
            20000.0,
            "kg/m^3",
        );
        v.quantity(
            &format!("{field}.viscosity"),
            &self.viscosity,
            1e-6,
            1e4,
            "Pa*s",
        );
        v.quantity(
            &format!("{field}.shear_modulus"),
            &self.shear_modulus,
            0.0,
            1e4,
            "Pa",
        );
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluids {
    pub aqueous: FluidMaterial,
    pub vitreous: FluidMaterial,
}

/// `[pressure]`: the intraocular pressure, the initial pressure of the humors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureParams {
    pub iop: Quantity<Pressure>,
}

impl PressureParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.quantity("pressure.iop", &self.iop, 0.0, 100.0, "mmHg");
    }
}
