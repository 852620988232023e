//! Dimensioned quantities as they appear in scene files: `"950 kPa"`,
//! `"1700 deg/s"`, `"50 um"`.
//!
//! A [`Quantity<D>`] remembers the number and unit the user wrote, so a scene
//! saved back keeps the user's units and loads to exactly the same value
//! (the number is printed with Rust's shortest round-trip formatting).
//! [`Quantity::si`] converts to SI (m, Pa, Pa·s, kg/m³, s, rad, rad/s, rad/s², m/s², Hz).
//! A unit of the wrong dimension is refused at parse time with the list of
//! accepted units, so the TOML reader reports the line and column.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::marker::PhantomData;

/// A physical dimension with its accepted units and their factor to SI.
pub trait Dimension: Copy + Default + fmt::Debug + PartialEq + 'static {
    /// Name used in messages, e.g. "length".
    const NAME: &'static str;
    /// Accepted unit spellings and their factor to the SI unit.
    const UNITS: &'static [(&'static str, f64)];
}

macro_rules! dimension {
    ($(#[$doc:meta])* $ty:ident, $name:literal, [$(($unit:literal, $factor:expr)),+ $(,)?]) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct $ty;
        impl Dimension for $ty {
            const NAME: &'static str = $name;
            const UNITS: &'static [(&'static str, f64)] = &[$(($unit, $factor)),+];
        }
    };
}

const DEG: f64 = std::f64::consts::PI / 180.0;
/// One millimetre of mercury in pascal (conventional, 133.322387415 Pa).
pub const PA_PER_MMHG: f64 = 133.322_387_415;

dimension!(
    /// Length; SI unit metre.
    Length, "length", [("m", 1.0), ("cm", 1e-2), ("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("nm", 1e-9)]
);
dimension!(
    /// Stress, pressure and elastic moduli; SI unit pascal.
    Pressure, "pressure", [("Pa", 1.0), ("kPa", 1e3), ("MPa", 1e6), ("GPa", 1e9), ("mmHg", PA_PER_MMHG)]
);
dimension!(
    /// Dynamic viscosity and damping coefficients; SI unit Pa·s.
    Viscosity, "dynamic viscosity", [("Pa*s", 1.0), ("Pa.s", 1.0), ("Pa s", 1.0), ("mPa*s", 1e-3), ("mPa.s", 1e-3), ("cP", 1e-3)]
);
dimension!(
    /// Mass density; SI unit kg/m³.
    Density, "density", [("kg/m^3", 1.0), ("kg/m3", 1.0), ("g/cm^3", 1e3), ("g/cm3", 1e3)]
);
dimension!(
    /// Time; SI unit second.
    Time, "time", [("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("µs", 1e-6)]
);
dimension!(
    /// Plane angle; SI unit radian.
    Angle, "angle", [("rad", 1.0), ("deg", DEG), ("°", DEG)]
);
dimension!(
    /// Angular velocity; SI unit rad/s.
    AngularVelocity, "angular velocity", [("rad/s", 1.0), ("deg/s", DEG), ("°/s", DEG)]
);
dimension!(
    /// Angular acceleration; SI unit rad/s².
    AngularAcceleration, "angular acceleration", [("rad/s^2", 1.0), ("deg/s^2", DEG), ("°/s^2", DEG), ("rad/s2", 1.0), ("deg/s2", DEG)]
);
dimension!(
    /// Linear acceleration; SI unit m/s² (`g` = standard gravity 9.80665 m/s²).
    Acceleration, "acceleration", [("m/s^2", 1.0), ("m/s2", 1.0), ("g", 9.806_65)]
);
dimension!(
    /// Frequency and frame rate; SI unit hertz.
    Frequency, "frequency", [("Hz", 1.0), ("kHz", 1e3), ("fps", 1.0)]
);

/// A number with a unit of dimension `D`, as written in a scene file.
#[derive(Clone, Copy, PartialEq)]
pub struct Quantity<D: Dimension> {
    value: f64,
    unit_index: usize,
    _dimension: PhantomData<D>,
}

impl<D: Dimension> Quantity<D> {
    /// A quantity of `value` in `unit`; `None` if `unit` is not a unit of `D`.
    pub fn new(value: f64, unit: &str) -> Option<Self> {
        let unit_index = D::UNITS.iter().position(|(u, _)| *u == unit)?;
        Some(Self {
            value,
            unit_index,
            _dimension: PhantomData,
        })
    }

    /// A quantity given in the SI unit of `D` (the first unit of its table).
    pub fn from_si(value_si: f64) -> Self {
        Self {
            value: value_si,
            unit_index: 0,
            _dimension: PhantomData,
        }
    }

    /// The value in SI units.
    pub fn si(&self) -> f64 {
        self.value * D::UNITS[self.unit_index].1
    }

    /// The number as written, in [`Self::unit`].
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The unit as written.
    pub fn unit(&self) -> &'static str {
        D::UNITS[self.unit_index].0
    }

    /// The same quantity with a new SI value, kept in the user's unit.
    pub fn with_si(&self, value_si: f64) -> Self {
        Self {
            value: value_si / D::UNITS[self.unit_index].1,
            ..*self
        }
    }

    /// Accepted units, comma separated, for messages.
    pub fn accepted_units() -> String {
        D::UNITS
            .iter()
            .map(|(u, _)| *u)
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Parse `"<number> <unit>"`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let text = text.trim();
        let split = text
            .char_indices()
            .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
            .map(|(i, _)| i)
            .unwrap_or(text.len());
        // A number may end in 'e' only as part of an exponent: back off if the
        // unit starts with a letter that the scan swallowed (never happens for
        // the units above except via 'e', which none starts with).
        let (number, unit) = text.split_at(split);
        let unit = unit.trim();
        let value: f64 = number.trim().parse().map_err(|_| {
            format!(
                "'{text}' is not a {} such as \"1.5 {}\"",
                D::NAME,
                D::UNITS[0].0
            )
        })?;
        if !value.is_finite() {
            return Err(format!("'{text}' is not a finite number"));
        }
        if unit.is_empty() {
            return Err(format!(
                "'{text}' has no unit: a {} needs one of {}",
                D::NAME,
                Self::accepted_units()
            ));
        }
        Self::new(value, unit).ok_or_else(|| {
            format!(
                "unit '{unit}' in '{text}' is not a unit of {}: use one of {}",
                D::NAME,
                Self::accepted_units()
            )
        })
    }
}

impl<D: Dimension> fmt::Debug for Quantity<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self}")
    }
}

impl<D: Dimension> fmt::Display for Quantity<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?} {}", self.value, self.unit())
    }
}

impl<D: Dimension> Serialize for Quantity<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de, D: Dimension> Deserialize<'de> for Quantity<D> {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        struct Visitor<D>(PhantomData<D>);
        impl<D: Dimension> serde::de::Visitor<'_> for Visitor<D> {
            type Value = Quantity<D>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "a {} as a string with a unit, e.g. \"1.5 {}\"",
                    D::NAME,
                    D::UNITS[0].0
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Quantity::parse(v).map_err(E::custom)
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Err(E::custom(format!(
                    "{v} has no unit: write it as a string with one of {}, e.g. \"{v} {}\"",
                    Quantity::<D>::accepted_units(),
                    D::UNITS[0].0
                )))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                self.visit_f64(v as f64)
            }
        }
        d.deserialize_any(Visitor(PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_converts_to_si() {
        let e = Quantity::<Pressure>::parse("950 kPa").unwrap();
        assert_eq!(e.si(), 950e3);
        assert_eq!(e.unit(), "kPa");
        let iop = Quantity::<Pressure>::parse("15 mmHg").unwrap();
        assert!((iop.si() - 1999.8358).abs() < 1e-3);
        let w = Quantity::<AngularVelocity>::parse("1700 deg/s").unwrap();
        assert!((w.si() - 1700.0_f64.to_radians()).abs() < 1e-12);
        let t = Quantity::<Length>::parse("50 um").unwrap();
        assert!((t.si() - 50e-6).abs() < 1e-18);
        let x = Quantity::<Length>::parse("-1.5e-1 mm").unwrap();
        assert!((x.si() + 1.5e-4).abs() < 1e-18);
    }

    #[test]
    fn refuses_wrong_dimension_and_missing_unit() {
        let err = Quantity::<Length>::parse("950 kPa").unwrap_err();
        assert!(err.contains("not a unit of length"), "{err}");
        assert!(err.contains("mm"), "{err}");
        assert!(
            Quantity::<Length>::parse("950")
                .unwrap_err()
                .contains("no unit")
        );
        assert!(Quantity::<Length>::parse("abc mm").is_err());
        assert!(Quantity::<Length>::parse("inf mm").is_err());
    }

    #[test]
    fn display_round_trips_exactly() {
        for text in [
            "0.1 mm",
            "1e-7 m",
            "3.3333333333333335 um",
            "12 cm",
            "-0 mm",
        ] {
            let q = Quantity::<Length>::parse(text).unwrap();
            let back = Quantity::<Length>::parse(&q.to_string()).unwrap();
            assert_eq!(q.si().to_bits(), back.si().to_bits(), "{text}");
            assert_eq!(q.unit(), back.unit());
        }
    }
}
