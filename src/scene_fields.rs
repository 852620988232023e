//! The editable scene fields shown in the left panel, and how a typed value
//! becomes a new scene.
//!
//! Each [`FieldSpec`] names a dotted scene key (the same key `Scene::validate`
//! reports), a label, and how to read and write the value. Writing never
//! touches the current scene: [`apply_edit`] builds a candidate scene, parses
//! the text in the field's dimension, runs the core's validation (ranges and
//! consistency) and only then hands the candidate back. A refused edit returns
//! the message to show next to the field, and the last valid scene is kept.
//!
//! Quantity fields show the number in the unit the scene uses and the unit
//! beside it; typing a bare number keeps that unit, typing `"12000 kPa"`
//! switches unit.

use overshoot_core::fsi::terms::gravity::ENTRY as GRAVITY;
use overshoot_core::scene::quantity::{
    Acceleration, Angle, Density, Dimension, Length, Pressure, Quantity, Time, Viscosity,
};
use overshoot_core::scene::{MeshPreset, Scene, SceneError};

/// How a field is read and written.
#[derive(Clone, Copy)]
pub enum FieldKind {
    /// A dimensioned value: number plus unit.
    Quantity {
        get: fn(&Scene) -> (f64, &'static str),
        set: fn(&mut Scene, &str) -> Result<(), String>,
        accepted_units: fn() -> String,
    },
    /// A dimensionless number.
    Number {
        get: fn(&Scene) -> f64,
        set: fn(&mut Scene, f64) -> Result<(), String>,
    },
    /// One of a few named options.
    Choice {
        options: &'static [&'static str],
        get: fn(&Scene) -> &'static str,
        set: fn(&mut Scene, &str) -> Result<(), String>,
    },
    /// An on/off switch.
    Flag {
        get: fn(&Scene) -> bool,
        set: fn(&mut Scene, bool),
    },
}

/// One editable value of the scene.
#[derive(Clone, Copy)]
pub struct FieldSpec {
    /// Dotted scene key, as `Scene::validate` names it.
    pub key: &'static str,
    /// Label shown in the panel (and used by tests to find the field).
    pub label: &'static str,
    /// Hover text.
    pub help: &'static str,
    pub kind: FieldKind,
}

/// A titled group of fields (one collapsing section of the panel).
pub struct FieldGroup {
    pub title: &'static str,
    pub fields: Vec<FieldSpec>,
}

impl FieldSpec {
    /// The value as the text box shows it (number only; the unit is shown beside it).
    pub fn display_text(&self, scene: &Scene) -> String {
        match self.kind {
            FieldKind::Quantity { get, .. } => format_number(get(scene).0),
            FieldKind::Number { get, .. } => format_number(get(scene)),
            FieldKind::Flag { get, .. } => get(scene).to_string(),
            FieldKind::Choice { get, .. } => get(scene).to_string(),
        }
    }

    /// The unit shown beside the text box ("" for dimensionless values).
    pub fn unit(&self, scene: &Scene) -> &'static str {
        match self.kind {
            FieldKind::Quantity { get, .. } => get(scene).1,
            _ => "",
        }
    }
}

/// Shortest text that reads back to the same number.
pub fn format_number(value: f64) -> String {
    format!("{value}")
}

/// Parse `text` as a quantity of dimension `D`; a bare number keeps `current`'s unit.
fn parse_quantity<D: Dimension>(text: &str, current: &Quantity<D>) -> Result<Quantity<D>, String> {
    let text = text.trim();
    if let Ok(value) = text.parse::<f64>() {
        if !value.is_finite() {
            return Err(format!("'{text}' is not a finite number"));
        }
        return Quantity::new(value, current.unit())
            .ok_or_else(|| format!("unit '{}' is not a unit of {}", current.unit(), D::NAME));
    }
    Quantity::parse(text)
}

fn parse_number(text: &str) -> Result<f64, String> {
    let text = text.trim();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{text}' is not a finite number")),
        Err(_) => Err(format!(
            "'{text}' is not a number (this value is dimensionless: no unit)"
        )),
    }
}

/// Build the scene that results from typing `text` into `field`, or say why not.
///
/// The candidate must parse and pass `Scene::validate` (every range and
/// consistency rule of the core, including that the values build an eye).
/// On refusal the message is meant to sit next to the field.
pub fn apply_edit(scene: &Scene, field: &FieldSpec, text: &str) -> Result<Scene, String> {
    let mut candidate = scene.clone();
    match field.kind {
        FieldKind::Quantity { set, .. } => set(&mut candidate, text)?,
        FieldKind::Number { set, .. } => set(&mut candidate, parse_number(text)?)?,
        FieldKind::Choice { set, .. } => set(&mut candidate, text.trim())?,
        FieldKind::Flag { set, .. } => {
            let value = match text.trim() {
                "true" => true,
                "false" => false,
                other => return Err(format!("'{other}' is not true or false")),
            };
            set(&mut candidate, value);
        }
    }
    if let Err(error) = candidate.validate() {
        return Err(describe_scene_error(&error, field.key));
    }
    Ok(candidate)
}

/// A validation error phrased for the field `key` it is shown next to.
pub fn describe_scene_error(error: &SceneError, key: &str) -> String {
    let mut lines = Vec::new();
    collect_messages(error, key, &mut lines);
    lines.join("\n")
}

fn collect_messages(error: &SceneError, key: &str, out: &mut Vec<String>) {
    match error {
        SceneError::Many(errors) => {
            for e in errors {
                collect_messages(e, key, out);
            }
        }
        SceneError::OutOfRange {
            location,
            value,
            allowed,
        } => {
            if location.field == key {
                out.push(format!("{value} is out of range: allowed {allowed}"));
            } else {
                out.push(format!(
                    "{} = {value} is out of range: allowed {allowed}",
                    location.field
                ));
            }
        }
        SceneError::Inconsistent { location, reason } => {
            if location.field == key {
                out.push(format!("inconsistent geometry: {reason}"));
            } else {
                out.push(format!(
                    "inconsistent geometry ({}): {reason}",
                    location.field
                ));
            }
        }
        other => out.push(other.to_string()),
    }
}

macro_rules! quantity_field {
    ($key:expr, $label:expr, $help:expr, $dim:ty, |$s:ident| $place:expr) => {
        FieldSpec {
            key: $key,
            label: $label,
            help: $help,
            kind: FieldKind::Quantity {
                get: |$s: &Scene| {
                    let q = &$place;
                    (q.value(), q.unit())
                },
                set: |$s: &mut Scene, text: &str| {
                    let new = parse_quantity::<$dim>(text, &$place)?;
                    $place = new;
                    Ok(())
                },
                accepted_units: Quantity::<$dim>::accepted_units,
            },
        }
    };
}

macro_rules! number_field {
    ($key:expr, $label:expr, $help:expr, |$s:ident| $place:expr) => {
        FieldSpec {
            key: $key,
            label: $label,
            help: $help,
            kind: FieldKind::Number {
                get: |$s: &Scene| $place,
                set: |$s: &mut Scene, v: f64| {
                    $place = v;
                    Ok(())
                },
            },
        }
    };
}

macro_rules! flag_field {
    ($key:expr, $label:expr, $help:expr, |$s:ident| $place:expr) => {
        FieldSpec {
            key: $key,
            label: $label,
            help: $help,
            kind: FieldKind::Flag {
                get: |$s: &Scene| $place,
                set: |$s: &mut Scene, v: bool| $place = v,
            },
        }
    };
}

macro_rules! solid_fields {
    ($name:ident, $key:literal, $title:literal) => {
        vec![
            quantity_field!(
                concat!("materials.", $key, ".youngs_modulus"),
                concat!($title, " Young's modulus"),
                "Young's modulus E (linear elastic, isotropic)",
                Pressure,
                |s| s.materials.$name.youngs_modulus
            ),
            number_field!(
                concat!("materials.", $key, ".poisson_ratio"),
                concat!($title, " Poisson ratio"),
                "Poisson ratio ν (dimensionless, below 0.5)",
                |s| s.materials.$name.poisson_ratio
            ),
            quantity_field!(
                concat!("materials.", $key, ".density"),
                concat!($title, " density"),
                "mass density ρ",
                Density,
                |s| s.materials.$name.density
            ),
        ]
    };
}

/// Every field of the left panel, grouped as the panel shows them.
pub fn field_groups() -> Vec<FieldGroup> {
    vec![
        FieldGroup {
            title: "Globe and cornea",
            fields: vec![
                quantity_field!(
                    "geometry.sclera_outer_radius",
                    "Sclera outer radius",
                    "outer radius of the scleral circle (globe)",
                    Length,
                    |s| s.geometry.sclera_outer_radius
                ),
                quantity_field!(
                    "geometry.sclera_thickness",
                    "Sclera thickness",
                    "radial thickness of the sclera",
                    Length,
                    |s| s.geometry.sclera_thickness
                ),
                quantity_field!(
                    "geometry.cornea_diameter",
                    "Cornea diameter",
                    "chord of the limbus on the outer scleral circle",
                    Length,
                    |s| s.geometry.cornea_diameter
                ),
                quantity_field!(
                    "geometry.cornea_anterior_radius",
                    "Cornea anterior radius",
                    "apical radius of the anterior corneal surface",
                    Length,
                    |s| s.geometry.cornea_anterior_radius
                ),
                number_field!(
                    "geometry.cornea_anterior_conic",
                    "Cornea anterior conic",
                    "conic constant Q of the anterior corneal surface (0 sphere, < 0 prolate)",
                    |s| s.geometry.cornea_anterior_conic
                ),
                quantity_field!(
                    "geometry.cornea_posterior_radius",
                    "Cornea posterior radius",
                    "apical radius of the posterior corneal surface",
                    Length,
                    |s| s.geometry.cornea_posterior_radius
                ),
                number_field!(
                    "geometry.cornea_posterior_conic",
                    "Cornea posterior conic",
                    "conic constant of the posterior corneal surface",
                    |s| s.geometry.cornea_posterior_conic
                ),
                quantity_field!(
                    "geometry.cornea_central_thickness",
                    "Cornea central thickness",
                    "axial corneal thickness",
                    Length,
                    |s| s.geometry.cornea_central_thickness
                ),
                quantity_field!(
                    "geometry.anterior_chamber_depth",
                    "Anterior chamber depth",
                    "posterior corneal vertex to the anterior lens vertex D",
                    Length,
                    |s| s.geometry.anterior_chamber_depth
                ),
            ],
        },
        FieldGroup {
            title: "Lens, zonules and ciliary body",
            fields: vec![
                quantity_field!(
                    "geometry.lens_thickness",
                    "Lens thickness",
                    "axial lens thickness, anterior vertex D to posterior vertex E",
                    Length,
                    |s| s.geometry.lens_thickness
                ),
                quantity_field!(
                    "geometry.lens_equatorial_diameter",
                    "Lens equatorial diameter",
                    "lens diameter at its equator",
                    Length,
                    |s| s.geometry.lens_equatorial_diameter
                ),
                quantity_field!(
                    "geometry.lens_anterior_depth",
                    "Lens anterior depth",
                    "axial distance from D to the equatorial plane of the lens",
                    Length,
                    |s| s.geometry.lens_anterior_depth
                ),
                quantity_field!(
                    "geometry.lens_anterior_radius",
                    "Lens anterior radius",
                    "apical radius of the anterior lens surface",
                    Length,
                    |s| s.geometry.lens_anterior_radius
                ),
                quantity_field!(
                    "geometry.lens_posterior_radius",
                    "Lens posterior radius",
                    "apical radius of the posterior lens surface (magnitude)",
                    Length,
                    |s| s.geometry.lens_posterior_radius
                ),
                quantity_field!(
                    "geometry.zonule_span",
                    "Zonule span",
                    "radial gap from the lens equator to the ciliary body",
                    Length,
                    |s| s.geometry.zonule_span
                ),
                quantity_field!(
                    "geometry.ciliary_body_length",
                    "Ciliary body length",
                    "axial extent of the ciliary body along the inner scleral wall",
                    Length,
                    |s| s.geometry.ciliary_body_length
                ),
                quantity_field!(
                    "zonules.thickness",
                    "Zonule thickness",
                    "thickness of each zonule band in the section",
                    Length,
                    |s| s.zonules.thickness
                ),
                quantity_field!(
                    "zonules.anterior_attachment",
                    "Anterior zonule attachment",
                    "distance along the lens surface from the equator to the anterior attachment",
                    Length,
                    |s| s.zonules.anterior_attachment
                ),
                quantity_field!(
                    "zonules.posterior_attachment",
                    "Posterior zonule attachment",
                    "distance along the lens surface from the equator to the posterior attachment",
                    Length,
                    |s| s.zonules.posterior_attachment
                ),
                quantity_field!(
                    "zonules.ciliary_attachment_spacing",
                    "Ciliary attachment spacing",
                    "axial spacing of the three zonule roots on the ciliary body",
                    Length,
                    |s| s.zonules.ciliary_attachment_spacing
                ),
                quantity_field!(
                    "geometry.rotation_center_offset_x",
                    "Rotation centre offset x",
                    "rotation centre relative to the scleral centre, x",
                    Length,
                    |s| s.geometry.rotation_center_offset_x
                ),
                quantity_field!(
                    "geometry.rotation_center_offset_y",
                    "Rotation centre offset y",
                    "rotation centre relative to the scleral centre, y",
                    Length,
                    |s| s.geometry.rotation_center_offset_y
                ),
            ],
        },
        FieldGroup {
            title: "Solid materials",
            fields: [
                solid_fields!(cornea, "cornea", "Cornea"),
                solid_fields!(sclera, "sclera", "Sclera"),
                vec![flag_field!(
                    "materials.sclera.rigid",
                    "Sclera rigid",
                    "the sclera moves rigidly with the prescribed rotation (as in the study)",
                    |s| s.materials.sclera.rigid
                )],
                solid_fields!(ciliary_body, "ciliary_body", "Ciliary body"),
                solid_fields!(lens, "lens", "Lens"),
            ]
            .concat(),
        },
        FieldGroup {
            title: "Zonule material",
            fields: vec![
                quantity_field!(
                    "zonules.youngs_modulus",
                    "Zonule Young's modulus",
                    "Young's modulus of the zonules (fitted in the study)",
                    Pressure,
                    |s| s.zonules.youngs_modulus
                ),
                number_field!(
                    "zonules.poisson_ratio",
                    "Zonule Poisson ratio",
                    "0.49 \"incompressible\", 0.45 \"compressible\"",
                    |s| s.zonules.poisson_ratio
                ),
                quantity_field!(
                    "zonules.density",
                    "Zonule density",
                    "mass density of the zonules",
                    Density,
                    |s| s.zonules.density
                ),
                quantity_field!(
                    "zonules.pretension",
                    "Zonule pretension",
                    "resting fibre tension of the bands (this tool; 0 = untensioned, as in the study)",
                    Pressure,
                    |s| s.zonules.pretension
                ),
            ],
        },
        FieldGroup {
            title: "Humors and pressure",
            fields: vec![
                quantity_field!(
                    "fluids.aqueous.density",
                    "Aqueous density",
                    "density of the aqueous humor",
                    Density,
                    |s| s.fluids.aqueous.density
                ),
                quantity_field!(
                    "fluids.aqueous.viscosity",
                    "Aqueous viscosity",
                    "dynamic viscosity of the aqueous humor (Newtonian)",
                    Viscosity,
                    |s| s.fluids.aqueous.viscosity
                ),
                quantity_field!(
                    "fluids.vitreous.density",
                    "Vitreous density",
                    "density of the vitreous humor",
                    Density,
                    |s| s.fluids.vitreous.density
                ),
                quantity_field!(
                    "fluids.vitreous.viscosity",
                    "Vitreous viscosity",
                    "dynamic viscosity of the vitreous humor (Newtonian)",
                    Viscosity,
                    |s| s.fluids.vitreous.viscosity
                ),
                quantity_field!(
                    "pressure.iop",
                    "Intraocular pressure",
                    "initial pressure of the humors (IOP)",
                    Pressure,
                    |s| s.pressure.iop
                ),
            ],
        },
        FieldGroup {
            title: "Mesh",
            fields: vec![
                FieldSpec {
                    key: "mesh.preset",
                    label: "Mesh preset",
                    help: "coarse: a few thousand elements for live preview; paper: about 48,000 like the study",
                    kind: FieldKind::Choice {
                        options: &["coarse", "paper"],
                        get: |s: &Scene| match s.mesh.preset {
                            MeshPreset::Coarse => "coarse",
                            MeshPreset::Paper => "paper",
                        },
                        set: |s: &mut Scene, v: &str| {
                            s.mesh.preset = v.parse::<MeshPreset>()?;
                            Ok(())
                        },
                    },
                },
                number_field!(
                    "mesh.size_scale",
                    "Mesh size scale",
                    "multiplies every target element size of the preset (1 = as designed)",
                    |s| s.mesh.size_scale
                ),
                FieldSpec {
                    key: "mesh.elements_across_zonule",
                    label: "Elements across zonule",
                    help: "minimum number of elements across each zonule band (a whole number)",
                    kind: FieldKind::Number {
                        get: |s: &Scene| f64::from(s.mesh.elements_across_zonule),
                        set: |s: &mut Scene, v: f64| {
                            if v.fract() != 0.0 || !(0.0..=1000.0).contains(&v) {
                                return Err(format!("{v} is not a whole number of elements"));
                            }
                            s.mesh.elements_across_zonule = v as u32;
                            Ok(())
                        },
                    },
                },
                quantity_field!(
                    "mesh.max_element_size",
                    "Max element size",
                    "largest element edge anywhere",
                    Length,
                    |s| s.mesh.max_element_size
                ),
            ],
        },
        FieldGroup {
            title: "Solver",
            fields: vec![
                quantity_field!(
                    "simulation.time_step",
                    "Time step",
                    "Crank–Nicolson step; 0.2 ms keeps the history within ≈ 3 % of 0.05 ms, 0.4 ms ≈ 10 % (BENCHMARKS.md)",
                    Time,
                    |s| s.simulation.time_step
                ),
                flag_field!(
                    "damping.single_factorisation",
                    "Single factorisation",
                    "factorise once at C_max with the damping remainder explicit: faster, but ≈ 30 % off in history",
                    |s| s.damping.single_factorisation
                ),
                number_field!(
                    "damping.level_tolerance",
                    "Damping band tolerance",
                    "refactorise when C(t) leaves [C_k/(1 + tol), C_k] (0.5 is within 0.4 % of 0.02)",
                    |s| s.damping.level_tolerance
                ),
                flag_field!(
                    "simulation.geometric_nonlinearity",
                    "Geometric nonlinearity",
                    "St. Venant–Kirchhoff solids (F = I + grad u), modified Newton per step: ≈ 3× the run time; on the untensioned default scene it changes the lens-pose history completely (docs/porcine-gap.md §4)",
                    |s| s.simulation.geometric_nonlinearity
                ),
                flag_field!(
                    "simulation.convection",
                    "Convection",
                    "Navier–Stokes convection (explicit); off = unsteady Stokes, the default",
                    |s| s.simulation.convection
                ),
            ],
        },
        // the solver's model terms with scene values of their own; the help
        // is the term's own (`fsi::terms`, also `overshoot-cli terms`)
        FieldGroup {
            title: "Model terms",
            fields: vec![
                quantity_field!(
                    "effects.gravity",
                    "In-plane gravity",
                    GRAVITY.scene_keys[0].help,
                    Acceleration,
                    |s| s.effects.gravity
                ),
                quantity_field!(
                    "effects.gravity_direction",
                    "Gravity direction",
                    GRAVITY.scene_keys[1].help,
                    Angle,
                    |s| s.effects.gravity_direction
                ),
            ],
        },
    ]
}

/// The field with dotted `key`, if the panel shows it.
pub fn find_field(key: &str) -> Option<FieldSpec> {
    field_groups()
        .into_iter()
        .flat_map(|g| g.fields)
        .find(|f| f.key == key)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(key: &str) -> FieldSpec {
        find_field(key).unwrap_or_else(|| panic!("no field {key}"))
    }

    #[test]
    fn every_field_reads_the_default_scene() {
        let scene = Scene::porcine_default();
        for group in field_groups() {
            for f in group.fields {
                assert!(!f.display_text(&scene).is_empty(), "{}", f.key);
            }
        }
    }

    #[test]
    fn bare_number_keeps_unit_and_unit_switches() {
        let scene = Scene::porcine_default();
        let f = field("geometry.lens_thickness");
        let s = apply_edit(&scene, &f, "7.0").unwrap();
        assert_eq!(s.geometry.lens_thickness.unit(), "mm");
        assert!((s.geometry.lens_thickness.si() - 7.0e-3).abs() < 1e-15);
        let s = apply_edit(&scene, &f, "0.71 cm").unwrap();
        assert_eq!(s.geometry.lens_thickness.unit(), "cm");
    }

    #[test]
    fn refuses_wrong_unit_range_and_inconsistency() {
        let scene = Scene::porcine_default();
        let e = apply_edit(&scene, &field("geometry.lens_thickness"), "7 MPa").unwrap_err();
        assert!(e.contains("not a unit of length"), "{e}");
        let e = apply_edit(&scene, &field("geometry.lens_thickness"), "40 mm").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = apply_edit(&scene, &field("geometry.lens_anterior_depth"), "9 mm").unwrap_err();
        assert!(e.contains("inconsistent"), "{e}");
        let e = apply_edit(&scene, &field("geometry.lens_thickness"), "10").unwrap_err();
        assert!(e.contains("no conic of apical radius"), "{e}");
        let e = apply_edit(&scene, &field("materials.lens.poisson_ratio"), "0.49 mm").unwrap_err();
        assert!(e.contains("not a number"), "{e}");
    }

    #[test]
    fn solver_settings_are_editable_and_checked() {
        let scene = Scene::porcine_default();
        let s = apply_edit(&scene, &field("simulation.time_step"), "0.1 ms").unwrap();
        assert!((s.simulation.time_step.si() - 1e-4).abs() < 1e-15);
        // a step longer than the output interval is refused by the scene
        assert!(apply_edit(&scene, &field("simulation.time_step"), "1 ms").is_err());
        let s = apply_edit(&scene, &field("damping.level_tolerance"), "0.1").unwrap();
        assert!((s.damping.level_tolerance - 0.1).abs() < 1e-15);
        assert!(apply_edit(&scene, &field("damping.level_tolerance"), "-1").is_err());
    }

    #[test]
    fn in_plane_gravity_is_editable_with_its_terms_help_and_range() {
        let scene = Scene::porcine_default();
        let f = field("effects.gravity");
        assert_eq!(f.help, GRAVITY.scene_keys[0].help);
        let s = apply_edit(&scene, &f, "9.81 m/s^2").unwrap();
        assert!((s.effects.gravity.si() - 9.81).abs() < 1e-12);
        let e = apply_edit(&scene, &f, "-1 m/s^2").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let d = apply_edit(&s, &field("effects.gravity_direction"), "0 deg").unwrap();
        assert_eq!(d.effects.gravity_m_s2(), Some([9.81, 0.0]));
    }

    #[test]
    fn zonule_pretension_is_editable_and_must_be_a_tension() {
        let scene = Scene::porcine_default();
        let f = field("zonules.pretension");
        let s = apply_edit(&scene, &f, "50 kPa").unwrap();
        assert!((s.zonules.pretension.si() - 5e4).abs() < 1e-9);
        let e = apply_edit(&scene, &f, "-1 kPa").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
    }
}
