//! Fit parameters: a dotted scene key, a box `[lo, hi]` in SI units, and the
//! scale on which the optimiser moves it.
//!
//! Text form (what `overshoot-cli fit --param` takes):
//!
//! ```text
//! KEY=LO..HI[ UNIT][,OPTION...]
//! zonules.youngs_modulus=10kPa..2MPa
//! damping.points[2].value=1..500 Pa*s      (a unit on one side applies to both)
//! stop_offset_s=-5ms..5ms,nuisance
//! lens.tilt=-4..4 deg,start=0.5 deg
//! ```
//!
//! Options: `nuisance` (fitted like any other, reported apart), `linear` /
//! `log` (force the scale), `start=VALUE[ UNIT]` (first guess; default the
//! geometric mean of the box on a log scale, the midpoint on a linear one).
//!
//! Units (factor to SI; tables shared with the scene files' `Quantity`):
//! pressure Pa, kPa, MPa, GPa, mmHg → Pa; time s, ms, us, µs → s; viscosity
//! `Pa*s`, `Pa s`, `Pa·s`, `Pa.s`, `mPa*s`, cP → Pa·s; angle rad, deg, ° → rad;
//! length m, cm, mm, um, µm, nm → m; frequency Hz, kHz → Hz; a bare number
//! is dimensionless.
//!
//! Scale: a box with `lo > 0` is searched on `u = ln x` unless `linear` is
//! given, any other box on `u = x`. The optimiser itself works on the unit
//! box `z = (u − u_lo)/(u_hi − u_lo) ∈ [0, 1]` ([`ParamSpec::to_unit`],
//! [`ParamSpec::from_unit`]): every parameter is then O(1), finite-difference
//! steps and tolerances are fractions of the box, and bounds are a simple
//! projection (no sin/tanh transform to distort the covariance near a bound).
//!
//! The key is not checked against any scene: the caller does that and, if it
//! knows the key's dimension, calls [`ParamSpec::check_dimension`].

use crate::scene::quantity::{Angle, Dimension, Frequency, Length, Pressure, Time, Viscosity};
use serde::Serialize;
use std::fmt;

/// The physical dimension of a parameter, read from the unit of its spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitDimension {
    Pressure,
    Time,
    Viscosity,
    Angle,
    Length,
    Frequency,
    Dimensionless,
}

impl UnitDimension {
    /// The SI unit in which values of this dimension are held and reported.
    pub fn si_unit(self) -> &'static str {
        match self {
            UnitDimension::Pressure => "Pa",
            UnitDimension::Time => "s",
            UnitDimension::Viscosity => "Pa*s",
            UnitDimension::Angle => "rad",
            UnitDimension::Length => "m",
            UnitDimension::Frequency => "Hz",
            UnitDimension::Dimensionless => "1",
        }
    }

    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            UnitDimension::Pressure => Pressure::UNITS,
            UnitDimension::Time => Time::UNITS,
            UnitDimension::Viscosity => Viscosity::UNITS,
            UnitDimension::Angle => Angle::UNITS,
            UnitDimension::Length => Length::UNITS,
            UnitDimension::Frequency => Frequency::UNITS,
            UnitDimension::Dimensionless => &[],
        }
    }

    const ALL: [UnitDimension; 6] = [
        UnitDimension::Pressure,
        UnitDimension::Time,
        UnitDimension::Viscosity,
        UnitDimension::Angle,
        UnitDimension::Length,
        UnitDimension::Frequency,
    ];
}

impl fmt::Display for UnitDimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            UnitDimension::Pressure => Pressure::NAME,
            UnitDimension::Time => Time::NAME,
            UnitDimension::Viscosity => Viscosity::NAME,
            UnitDimension::Angle => Angle::NAME,
            UnitDimension::Length => Length::NAME,
            UnitDimension::Frequency => Frequency::NAME,
            UnitDimension::Dimensionless => "dimensionless",
        };
        f.write_str(name)
    }
}

/// A unit spelling: its dimension and factor to SI. `·` is read as `*`.
pub fn lookup_unit(unit: &str) -> Option<(UnitDimension, f64)> {
    let unit = unit.trim().replace('·', "*");
    UnitDimension::ALL.iter().find_map(|&d| {
        d.units()
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|&(_, factor)| (d, factor))
    })
}

fn accepted_units() -> String {
    let mut all: Vec<&str> = UnitDimension::ALL
        .iter()
        .flat_map(|d| d.units().iter().map(|(u, _)| *u))
        .collect();
    all.push("Pa·s");
    all.join(", ")
}

/// What is wrong with a parameter spec.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamSpecProblem {
    #[error("malformed: {reason} (expected KEY=LO..HI[ UNIT][,nuisance|linear|log|start=V])")]
    Malformed { reason: String },
    #[error("unknown unit `{unit}` (accepted: {accepted})")]
    UnknownUnit { unit: String, accepted: String },
    #[error(
        "`{lo_unit}` ({lo_dimension}) and `{hi_unit}` ({hi_dimension}) are different dimensions"
    )]
    MixedDimensions {
        lo_unit: String,
        lo_dimension: UnitDimension,
        hi_unit: String,
        hi_dimension: UnitDimension,
    },
    #[error("the key needs a {expected} but the range is a {found}")]
    WrongDimension {
        expected: UnitDimension,
        found: UnitDimension,
    },
    #[error("lower bound {lo_si} must be below upper bound {hi_si} (SI)")]
    EmptyRange { lo_si: f64, hi_si: f64 },
    #[error("bounds must be finite, got {lo_si}..{hi_si} (SI)")]
    NonFinite { lo_si: f64, hi_si: f64 },
    #[error("a log scale needs a positive box, got lower bound {lo_si} (SI)")]
    LogNeedsPositive { lo_si: f64 },
    #[error("start {start_si} lies outside {lo_si}..{hi_si} (SI)")]
    StartOutsideBox {
        start_si: f64,
        lo_si: f64,
        hi_si: f64,
    },
    #[error("unknown option `{option}` (accepted: nuisance, linear, log, start=VALUE)")]
    UnknownOption { option: String },
}

/// A parameter spec that could not be read, with the text as written.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter `{spec}`: {problem}")]
pub struct ParamSpecError {
    pub spec: String,
    pub problem: ParamSpecProblem,
}

/// Scale on which the optimiser moves a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `u = x`.
    Linear,
    /// `u = ln x` (box must be positive).
    Log,
}

/// One fit parameter. Values are SI; `unit_written` only serves display.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    /// Dotted scene key, kept as written (not validated here).
    pub key: String,
    pub lo_si: f64,
    pub hi_si: f64,
    /// First guess in SI.
    pub start_si: f64,
    pub scale: Scale,
    pub dimension: UnitDimension,
    /// Unit of the upper bound as written ("kPa"), `""` if none.
    pub unit_written: String,
    /// Nuisance parameter (clock offset, baseline): fitted, reported apart.
    pub nuisance: bool,
    /// The text this spec was parsed from (or a canonical form).
    pub text: String,
}

/// Split `"10kPa"`, `"-5 ms"`, `"500 Pa*s"` into the number and the unit.
fn split_number(side: &str) -> Option<(f64, &str)> {
    let side = side.trim();
    let end = side
        .char_indices()
        .find(|&(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | 'e' | 'E')))
        .map_or(side.len(), |(i, _)| i);
    let value = side[..end].parse::<f64>().ok()?;
    Some((value, side[end..].trim()))
}

impl ParamSpec {
    /// A spec from SI bounds (log scale when `lo_si > 0`), start at the box's
    /// geometric mean (log) or midpoint (linear).
    pub fn new(
        key: &str,
        lo_si: f64,
        hi_si: f64,
        dimension: UnitDimension,
    ) -> Result<Self, ParamSpecError> {
        let text = format!("{key}={lo_si}..{hi_si} {}", dimension.si_unit());
        let err = |problem| ParamSpecError {
            spec: text.clone(),
            problem,
        };
        if key.trim().is_empty() {
            return Err(err(ParamSpecProblem::Malformed {
                reason: "empty key".into(),
            }));
        }
        check_box(lo_si, hi_si).map_err(err)?;
        let scale = if lo_si > 0.0 {
            Scale::Log
        } else {
            Scale::Linear
        };
        let mut spec = ParamSpec {
            key: key.trim().to_string(),
            lo_si,
            hi_si,
            start_si: 0.0,
            scale,
            dimension,
            unit_written: dimension.si_unit().to_string(),
            nuisance: false,
            text: text.clone(),
        };
        spec.start_si = spec.from_unit(0.5);
        Ok(spec)
    }

    /// Mark as a nuisance parameter.
    pub fn nuisance(mut self) -> Self {
        self.nuisance = true;
        self
    }

    /// Set the first guess (SI); refused outside the box.
    pub fn with_start(mut self, start_si: f64) -> Result<Self, ParamSpecError> {
        if start_si.is_nan() || start_si < self.lo_si || start_si > self.hi_si {
            return Err(ParamSpecError {
                spec: self.text.clone(),
                problem: ParamSpecProblem::StartOutsideBox {
                    start_si,
                    lo_si: self.lo_si,
                    hi_si: self.hi_si,
                },
            });
        }
        self.start_si = start_si;
        Ok(self)
    }

    /// Parse `KEY=LO..HI[ UNIT][,OPTION...]` (see the module doc).
    pub fn parse(text: &str) -> Result<Self, ParamSpecError> {
        let err = |problem| ParamSpecError {
            spec: text.to_string(),
            problem,
        };
        let malformed = |reason: &str| {
            err(ParamSpecProblem::Malformed {
                reason: reason.to_string(),
            })
        };
        let (key, rest) = text.split_once('=').ok_or_else(|| malformed("no `=`"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(malformed("empty key"));
        }
        if !key
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '_' | '.' | '[' | ']' | '-'))
        {
            return Err(malformed(
                "the key may hold letters, digits and `_.[]-` only",
            ));
        }
        let mut parts = rest.split(',');
        let range = parts.next().unwrap_or("");
        let (lo_text, hi_text) = range
            .split_once("..")
            .ok_or_else(|| malformed("no `..` between the bounds"))?;
        let (lo, lo_unit) = split_number(lo_text)
            .ok_or_else(|| malformed(&format!("`{}` is not a number", lo_text.trim())))?;
        let (hi, hi_unit) = split_number(hi_text)
            .ok_or_else(|| malformed(&format!("`{}` is not a number", hi_text.trim())))?;
        let unit_of = |u: &str| -> Result<(UnitDimension, f64), ParamSpecError> {
            if u.is_empty() {
                return Ok((UnitDimension::Dimensionless, 1.0));
            }
            lookup_unit(u).ok_or_else(|| {
                err(ParamSpecProblem::UnknownUnit {
                    unit: u.to_string(),
                    accepted: accepted_units(),
                })
            })
        };
        // A unit written on one side only applies to both.
        let lo_unit = if lo_unit.is_empty() { hi_unit } else { lo_unit };
        let hi_unit = if hi_unit.is_empty() { lo_unit } else { hi_unit };
        let (lo_dim, lo_factor) = unit_of(lo_unit)?;
        let (hi_dim, hi_factor) = unit_of(hi_unit)?;
        if lo_dim != hi_dim {
            return Err(err(ParamSpecProblem::MixedDimensions {
                lo_unit: lo_unit.to_string(),
                lo_dimension: lo_dim,
                hi_unit: hi_unit.to_string(),
                hi_dimension: hi_dim,
            }));
        }
        let (lo_si, hi_si) = (lo * lo_factor, hi * hi_factor);
        check_box(lo_si, hi_si).map_err(err)?;
        let mut spec = ParamSpec {
            key: key.to_string(),
            lo_si,
            hi_si,
            start_si: 0.0,
            scale: if lo_si > 0.0 {
                Scale::Log
            } else {
                Scale::Linear
            },
            dimension: hi_dim,
            unit_written: hi_unit.to_string(),
            nuisance: false,
            text: text.to_string(),
        };
        let mut start = None;
        for option in parts.map(str::trim) {
            match option {
                "nuisance" => spec.nuisance = true,
                "linear" => spec.scale = Scale::Linear,
                "log" if lo_si > 0.0 => spec.scale = Scale::Log,
                "log" => return Err(err(ParamSpecProblem::LogNeedsPositive { lo_si })),
                _ => match option.strip_prefix("start=") {
                    Some(value) => {
                        let (v, u) = split_number(value).ok_or_else(|| {
                            malformed(&format!("start `{}` is not a number", value.trim()))
                        })?;
                        let (dim, factor) = unit_of(if u.is_empty() { hi_unit } else { u })?;
                        if dim != spec.dimension {
                            return Err(err(ParamSpecProblem::WrongDimension {
                                expected: spec.dimension,
                                found: dim,
                            }));
                        }
                        start = Some(v * factor);
                    }
                    None => {
                        return Err(err(ParamSpecProblem::UnknownOption {
                            option: option.to_string(),
                        }));
                    }
                },
            }
        }
        spec.start_si = spec.from_unit(0.5);
        match start {
            Some(s) => spec.with_start(s),
            None => Ok(spec),
        }
    }

    /// Refuse a spec whose unit is not of the key's dimension (the caller knows it).
    pub fn check_dimension(&self, expected: UnitDimension) -> Result<(), ParamSpecError> {
        if self.dimension == expected {
            Ok(())
        } else {
            Err(ParamSpecError {
                spec: self.text.clone(),
                problem: ParamSpecProblem::WrongDimension {
                    expected,
                    found: self.dimension,
                },
            })
        }
    }

    /// SI unit of the value (`"Pa"`, `"s"`, `"Pa*s"`, `"rad"`, `"m"`, `"1"`).
    pub fn si_unit(&self) -> &'static str {
        self.dimension.si_unit()
    }

    fn u_of(&self, x_si: f64) -> f64 {
        match self.scale {
            Scale::Linear => x_si,
            Scale::Log => x_si.ln(),
        }
    }

    /// `z = (u(x) − u(lo))/(u(hi) − u(lo))`, 0 at `lo`, 1 at `hi`.
    pub fn to_unit(&self, x_si: f64) -> f64 {
        let (ulo, uhi) = (self.u_of(self.lo_si), self.u_of(self.hi_si));
        (self.u_of(x_si) - ulo) / (uhi - ulo)
    }

    /// Inverse of [`Self::to_unit`]; `z` is clamped to `[0, 1]`.
    pub fn from_unit(&self, z: f64) -> f64 {
        let z = z.clamp(0.0, 1.0);
        let (ulo, uhi) = (self.u_of(self.lo_si), self.u_of(self.hi_si));
        let u = ulo + z * (uhi - ulo);
        let x = match self.scale {
            Scale::Linear => u,
            Scale::Log => u.exp(),
        };
        x.clamp(self.lo_si, self.hi_si)
    }

    /// `dx/dz` at `x_si` (chain rule from the unit box to SI).
    pub fn dx_dz(&self, x_si: f64) -> f64 {
        let (ulo, uhi) = (self.u_of(self.lo_si), self.u_of(self.hi_si));
        match self.scale {
            Scale::Linear => uhi - ulo,
            Scale::Log => x_si * (uhi - ulo),
        }
    }
}

fn check_box(lo_si: f64, hi_si: f64) -> Result<(), ParamSpecProblem> {
    if !(lo_si.is_finite() && hi_si.is_finite()) {
        return Err(ParamSpecProblem::NonFinite { lo_si, hi_si });
    }
    if lo_si >= hi_si {
        return Err(ParamSpecProblem::EmptyRange { lo_si, hi_si });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[test]
    fn parses_the_issue_examples() {
        let s = ParamSpec::parse("zonules.youngs_modulus=10kPa..2MPa").unwrap();
        assert_eq!(s.key, "zonules.youngs_modulus");
        assert!(close(s.lo_si, 1e4) && close(s.hi_si, 2e6));
        assert_eq!(
            (s.dimension, s.scale, s.nuisance),
            (UnitDimension::Pressure, Scale::Log, false)
        );
        assert!(close(s.start_si, (1e4f64 * 2e6).sqrt()));

        for text in [
            "damping.points[2].value=1..500 Pa*s",
            "damping.points[2].value=1..500 Pa·s",
            "damping.points[2].value=1 Pa s..500 Pa s",
        ] {
            let s = ParamSpec::parse(text).unwrap();
            assert_eq!(s.key, "damping.points[2].value", "{text}");
            assert_eq!(s.dimension, UnitDimension::Viscosity, "{text}");
            assert!(close(s.lo_si, 1.0) && close(s.hi_si, 500.0), "{text}");
        }

        let s = ParamSpec::parse("stop_offset_s=-5ms..5ms,nuisance").unwrap();
        assert!(close(s.lo_si, -5e-3) && close(s.hi_si, 5e-3));
        assert_eq!((s.scale, s.nuisance), (Scale::Linear, true));
        assert_eq!(s.start_si, 0.0);

        let s = ParamSpec::parse("lens.tilt=-4..4 deg,start=0.5 deg").unwrap();
        assert!(close(s.start_si, 0.5f64.to_radians()));
        let s = ParamSpec::parse("offset=1..50um,linear").unwrap();
        assert_eq!(
            (s.dimension, s.scale),
            (UnitDimension::Length, Scale::Linear)
        );
        assert!(close(s.hi_si, 50e-6));
        assert!(close(ParamSpec::parse("x=1..2µm").unwrap().lo_si, 1e-6));
        let s = ParamSpec::parse("f=5..500 Hz").unwrap();
        assert_eq!((s.dimension, s.hi_si), (UnitDimension::Frequency, 500.0));
        assert_eq!(
            ParamSpec::parse("ratio=0.1..0.9").unwrap().dimension,
            UnitDimension::Dimensionless
        );
    }

    #[test]
    fn bad_specs_name_the_text_and_the_problem() {
        let problem = |t: &str| {
            let e = ParamSpec::parse(t).unwrap_err();
            assert_eq!(e.spec, t);
            assert!(e.to_string().contains(t), "{e}");
            e.problem
        };
        assert!(
            matches!(problem("zonules.youngs_modulus=10kPA..2MPa"), ParamSpecProblem::UnknownUnit { unit, .. } if unit == "kPA")
        );
        assert!(matches!(
            problem("e=2MPa..10kPa"),
            ParamSpecProblem::EmptyRange { .. }
        ));
        assert!(matches!(
            problem("e=1kPa..1kPa"),
            ParamSpecProblem::EmptyRange { .. }
        ));
        assert!(matches!(
            problem("e=1kPa..2ms"),
            ParamSpecProblem::MixedDimensions { .. }
        ));
        assert!(matches!(
            problem("e 1..2"),
            ParamSpecProblem::Malformed { .. }
        ));
        assert!(matches!(
            problem("=1..2"),
            ParamSpecProblem::Malformed { .. }
        ));
        assert!(matches!(
            problem("e=1-2"),
            ParamSpecProblem::Malformed { .. }
        ));
        assert!(matches!(
            problem("e=a..2"),
            ParamSpecProblem::Malformed { .. }
        ));
        assert!(matches!(
            problem("e=1..inf"),
            ParamSpecProblem::Malformed { .. } | ParamSpecProblem::UnknownUnit { .. }
        ));
        assert!(matches!(
            problem("e=1e308..1e309"),
            ParamSpecProblem::NonFinite { .. }
        ));
        assert!(matches!(
            problem("e=-1..2,log"),
            ParamSpecProblem::LogNeedsPositive { .. }
        ));
        assert!(matches!(
            problem("e=1..2,start=3"),
            ParamSpecProblem::StartOutsideBox { .. }
        ));
        assert!(matches!(
            problem("e=1..2 s,start=1 Pa"),
            ParamSpecProblem::WrongDimension { .. }
        ));
        assert!(matches!(
            problem("e=1..2,fixed"),
            ParamSpecProblem::UnknownOption { .. }
        ));
        let s = ParamSpec::parse("e=1..2 ms").unwrap();
        let e = s.check_dimension(UnitDimension::Pressure).unwrap_err();
        assert!(matches!(
            e.problem,
            ParamSpecProblem::WrongDimension {
                expected: UnitDimension::Pressure,
                found: UnitDimension::Time
            }
        ));
        assert!(s.check_dimension(UnitDimension::Time).is_ok());
    }

    #[test]
    fn unit_box_round_trips_on_both_scales() {
        for text in ["e=10kPa..2MPa", "t=-5ms..5ms", "e=10kPa..2MPa,linear"] {
            let s = ParamSpec::parse(text).unwrap();
            assert!(close(s.from_unit(0.0), s.lo_si) && close(s.from_unit(1.0), s.hi_si));
            for z in [0.1, 0.37, 0.9] {
                let x = s.from_unit(z);
                assert!((s.to_unit(x) - z).abs() < 1e-12, "{text} {z}");
                // dx/dz against a central difference.
                let h = 1e-6;
                let fd = (s.from_unit(z + h) - s.from_unit(z - h)) / (2.0 * h);
                assert!((s.dx_dz(x) - fd).abs() < 1e-6 * fd.abs(), "{text}");
            }
        }
        let s = ParamSpec::parse("e=10kPa..1MPa").unwrap();
        assert!(close(s.from_unit(0.5), 1e5)); // log scale: the middle is the geometric mean
    }
}
