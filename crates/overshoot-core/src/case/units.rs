//! Dimensions that case files need beyond the scene's: velocity (inflow
//! and moving walls), acceleration (gravity) and area (mesher cell caps). They plug into the
//! scene's [`Quantity`](crate::scene::quantity::Quantity) parser, so they
//! are written `"0.2 m/s"`, `"2e-4 m^2"` and refuse a wrong unit with the
//! list of accepted ones.

use crate::scene::quantity::Dimension;

/// Speed; SI unit m/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity;
impl Dimension for Velocity {
    const NAME: &'static str = "velocity";
    const UNITS: &'static [(&'static str, f64)] =
        &[("m/s", 1.0), ("cm/s", 1e-2), ("mm/s", 1e-3), ("um/s", 1e-6)];
}

/// Acceleration; SI unit m/s².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Acceleration;
impl Dimension for Acceleration {
    const NAME: &'static str = "acceleration";
    const UNITS: &'static [(&'static str, f64)] = &[
        ("m/s^2", 1.0),
        ("m/s2", 1.0),
        ("cm/s^2", 1e-2),
        ("mm/s^2", 1e-3),
    ];
}

/// Area; SI unit m².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Area;
impl Dimension for Area {
    const NAME: &'static str = "area";
    const UNITS: &'static [(&'static str, f64)] = &[
        ("m^2", 1.0),
        ("m2", 1.0),
        ("cm^2", 1e-4),
        ("mm^2", 1e-6),
        ("mm2", 1e-6),
    ];
}
