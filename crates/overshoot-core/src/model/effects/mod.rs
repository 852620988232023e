//! # Effect terms: the registry the diagnosis draws its candidates from
//!
//! Each term is a named physical or setup effect the study's model leaves
//! out, expressed as **scene values** (so the full model, the fast model,
//! `synth` and the fitter all run the same code: a term is on when its
//! scene values differ from neutral). A term states its physics, its
//! neutral values, the range a diagnosis searches, and whether the fast
//! parametric model represents it ([`crate::model::fast_supports`] of its
//! keys). The names are the ones reports use.
//!
//! | name | scene values | neutral | fast |
//! |---|---|---|---|
//! | `stage_overshoot_deg` | `effects.stage_overshoot`, `_frequency`, `_damping_ratio` | 0° | yes |
//! | `globe_compliance` | `effects.globe_natural_frequency`, `globe_damping_ratio` | 0 Hz (rigid) | yes |
//! | `zonule_pretension_kpa` | `zonules.pretension` | 0 kPa | yes |
//! | `rotation_centre_offset_mm` | `geometry.rotation_center_offset_x`, `_y` | 0 mm | no |
//! | `vitreous_viscosity_scale` | `fluids.vitreous.viscosity` (× the base) | × 1 | no |
//! | `vitreous_gel` | `fluids.vitreous.shear_modulus` | 0 Pa (a liquid) | no |
//! | `lens_thickness_scale` | `geometry.lens_thickness` (× the base) | × 1 | no |
//! | `iop_mmhg` | `pressure.iop` | the scene's | no |
//! | `geometric_nonlinearity` | `simulation.geometric_nonlinearity = true` | off | no |
//!
//! Physics and sources:
//!
//! * `stage_overshoot_deg`, `globe_compliance` — [`rotation`] (the module
//!   doc has the equations). A servo stage stopping 1700 °/s in 28 ms
//!   rings; an ex vivo globe held in a cup or on pins is not rigid.
//! * `zonule_pretension_kpa` — resting tension of the bands, a fibre
//!   pre-stress `s (t·∇w)(t·∇u)` (`fsi::prestress`; docs/porcine-gap.md).
//! * `rotation_centre_offset_mm` — the eye's centre off the stage axis:
//!   the Euler and centrifugal loads are taken about the stage axis
//!   (`FsiParams::rotation_centre_m`), which adds a uniform tangential and
//!   centripetal acceleration of the whole eye.
//! * `vitreous_viscosity_scale` — the vitreous of a fresh eye is a gel
//!   far more viscous than the liquefied one the study assumed.
//! * `vitreous_gel` — the vitreous as a Kelvin–Voigt gel: an elastic
//!   shear stiffness `2G ε(u)` beside its viscosity (`fsi::terms::gel`;
//!   fresh vitreous G′ ≈ 1–10 Pa, Nickerson et al. 2008). Its own modes
//!   lie at a few hertz, so on the recording it shows as a slow return
//!   of the lens after the stop. A Maxwell relaxation is not modelled.
//! * `lens_thickness_scale` — mass, mode and optics change together
//!   (the eye is rebuilt from the geometry).
//! * `iop_mmhg` — the initial pressure of the humors.
//! * `geometric_nonlinearity` — St. Venant–Kirchhoff kinematics
//!   (`fsi::nonlinear`).
//!

pub mod rotation;

pub use rotation::effective_rotation;

use crate::scene::Scene;
use crate::scene::keys::get_si;

/// How a term's parameter range is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TermRange {
    /// Absolute bounds, SI.
    Absolute { lo_si: f64, hi_si: f64 },
    /// Bounds as factors of the base scene's value.
    Relative { lo: f64, hi: f64 },
    /// The base scene's value plus these offsets (SI).
    Offset { lo_si: f64, hi_si: f64 },
}

/// One parameter of a term: a scene key and the range a diagnosis searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TermParam {
    pub key: &'static str,
    pub range: TermRange,
    /// Search on a log scale.
    pub log: bool,
    /// The unit the reports give it in (a unit `scene::keys::si_unit` knows,
    /// or "" for a number).
    pub report_unit: &'static str,
}

/// One effect term (see the module doc).
#[derive(Clone, Copy, Debug)]
pub struct EffectTerm {
    pub name: &'static str,
    pub summary: &'static str,
    pub params: &'static [TermParam],
    /// A switch the term turns on (no parameter of its own).
    pub switch: Option<fn(&mut Scene)>,
    /// Whether the fast parametric model represents it.
    pub fast: bool,
}

fn geometric_nonlinearity_on(scene: &mut Scene) {
    scene.simulation.geometric_nonlinearity = true;
}

/// The registry (one line per term).
pub const REGISTRY: &[EffectTerm] = &[
    EffectTerm {
        name: "stage_overshoot_deg",
        summary: "the stage runs past its target and rings back",
        params: &[
            TermParam {
                key: "effects.stage_overshoot",
                range: TermRange::Absolute {
                    lo_si: 0.0,
                    hi_si: 0.087_266_462_599_716_48, // 5°
                },
                log: false,
                report_unit: "deg",
            },
            TermParam {
                key: "effects.stage_overshoot_frequency",
                range: TermRange::Absolute {
                    lo_si: 5.0,
                    hi_si: 200.0,
                },
                log: true,
                report_unit: "Hz",
            },
            TermParam {
                key: "effects.stage_overshoot_damping_ratio",
                range: TermRange::Absolute {
                    lo_si: 0.05,
                    hi_si: 0.9,
                },
                log: true,
                report_unit: "",
            },
        ],
        switch: None,
        fast: true,
    },
    EffectTerm {
        name: "globe_compliance",
        summary: "the globe follows the stage through a torsional spring–damper",
        params: &[
            TermParam {
                key: "effects.globe_natural_frequency",
                range: TermRange::Absolute {
                    lo_si: 5.0,
                    hi_si: 500.0,
                },
                log: true,
                report_unit: "Hz",
            },
            TermParam {
                key: "effects.globe_damping_ratio",
                range: TermRange::Absolute {
                    lo_si: 0.05,
                    hi_si: 2.0,
                },
                log: true,
                report_unit: "",
            },
        ],
        switch: None,
        fast: true,
    },
    EffectTerm {
        name: "zonule_pretension_kpa",
        summary: "resting tension of the zonular bands",
        params: &[TermParam {
            key: "zonules.pretension",
            range: TermRange::Absolute {
                lo_si: 0.0,
                hi_si: 20e3,
            },
            log: false,
            report_unit: "kPa",
        }],
        switch: None,
        fast: true,
    },
    EffectTerm {
        name: "rotation_centre_offset_mm",
        summary: "the eye's centre off the stage axis",
        params: &[
            TermParam {
                key: "geometry.rotation_center_offset_x",
                range: TermRange::Offset {
                    lo_si: -3e-3,
                    hi_si: 3e-3,
                },
                log: false,
                report_unit: "mm",
            },
            TermParam {
                key: "geometry.rotation_center_offset_y",
                range: TermRange::Offset {
                    lo_si: -3e-3,
                    hi_si: 3e-3,
                },
                log: false,
                report_unit: "mm",
            },
        ],
        switch: None,
        fast: false,
    },
    EffectTerm {
        name: "vitreous_viscosity_scale",
        summary: "a vitreous more (or less) viscous than the liquefied one assumed",
        params: &[TermParam {
            key: "fluids.vitreous.viscosity",
            range: TermRange::Relative {
                lo: 0.3,
                hi: 1000.0,
            },
            log: true,
            report_unit: "Pa*s",
        }],
        switch: None,
        fast: false,
    },
    EffectTerm {
        name: "vitreous_gel",
        summary: "the vitreous as a Kelvin–Voigt gel with a shear modulus, not a Newtonian liquid",
        params: &[TermParam {
            key: "fluids.vitreous.shear_modulus",
            // fresh porcine/bovine vitreous: G′ ≈ 1–10 Pa; 0 (neutral) in the box
            range: TermRange::Absolute {
                lo_si: 0.0,
                hi_si: 50.0,
            },
            log: false,
            report_unit: "Pa",
        }],
        switch: None,
        fast: false,
    },
    EffectTerm {
        name: "lens_thickness_scale",
        summary: "a thicker or thinner lens (mass, mode and optics together)",
        params: &[TermParam {
            key: "geometry.lens_thickness",
            // the posterior conic must still reach the equator: +1.9 % at the
            // default geometry (scaling the whole lens is left for later)
            range: TermRange::Relative { lo: 0.9, hi: 1.015 },
            log: false,
            report_unit: "mm",
        }],
        switch: None,
        fast: false,
    },
    EffectTerm {
        name: "iop_mmhg",
        summary: "the intraocular pressure",
        params: &[TermParam {
            key: "pressure.iop",
            range: TermRange::Absolute {
                lo_si: 666.6,  // 5 mmHg
                hi_si: 5332.9, // 40 mmHg
            },
            log: false,
            report_unit: "mmHg",
        }],
        switch: None,
        fast: false,
    },
    EffectTerm {
        name: "geometric_nonlinearity",
        summary: "St. Venant–Kirchhoff kinematics instead of small strains",
        params: &[],
        switch: Some(geometric_nonlinearity_on),
        fast: false,
    },
];

/// The term called `name`.
pub fn term(name: &str) -> Option<&'static EffectTerm> {
    REGISTRY.iter().find(|t| t.name == name)
}

impl TermParam {
    /// Bounds (SI) for a diagnosis of `base`; errors name the key.
    pub fn bounds_si(&self, base: &Scene) -> Result<(f64, f64), String> {
        match self.range {
            TermRange::Absolute { lo_si, hi_si } => Ok((lo_si, hi_si)),
            TermRange::Relative { lo, hi } => {
                let v = get_si(base, self.key).map_err(|e| e.to_string())?;
                if v.is_nan() || v <= 0.0 {
                    return Err(format!(
                        "{}: a relative range needs a positive base value (got {v})",
                        self.key
                    ));
                }
                Ok((lo * v, hi * v))
            }
            TermRange::Offset { lo_si, hi_si } => {
                let v = get_si(base, self.key).map_err(|e| e.to_string())?;
                Ok((v + lo_si, v + hi_si))
            }
        }
    }
}

#[cfg(test)]
mod tests;
