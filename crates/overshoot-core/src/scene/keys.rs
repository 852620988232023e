//! Scene values by dotted key: `zonules.youngs_modulus`,
//! `damping.points[2].value`, `rotation.peak_velocity` — the names a fit,
//! a sweep or a script uses for "this number of the scene".
//!
//! A key is a path through the scene's TOML tables (`a.b.c`), with `[i]`
//! indexing an array of tables (zero-based). [`get_si`] reads the value in
//! SI (a quantity string `"950 kPa"` is converted by its unit; a bare
//! number is returned as it is); [`set_si`] writes a value given in SI
//! back in the unit the scene uses at that key, and re-validates the
//! scene (`Scene::validate`), so a value outside the physical range is
//! refused with the field and the range. Every error names the key.

use super::Scene;
use super::quantity::{
    Acceleration, Angle, AngularAcceleration, AngularVelocity, Density, Dimension, Frequency,
    Length, Pressure, Time, Viscosity,
};

/// Why a key could not be read or written.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KeyError {
    #[error("scene key `{key}`: {reason}")]
    Unknown { key: String, reason: String },
    #[error("scene key `{key}` is not a number (it holds {found})")]
    NotNumeric { key: String, found: String },
    #[error("scene key `{key}` = {value} (SI): {reason}")]
    Refused {
        key: String,
        value: f64,
        reason: String,
    },
}

/// One step of a key: a table field, or an index into an array.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Field(String),
    Index(usize),
}

fn parse_key(key: &str) -> Result<Vec<Step>, KeyError> {
    let bad = |reason: &str| KeyError::Unknown {
        key: key.to_string(),
        reason: reason.to_string(),
    };
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(bad(
                "expected dotted names such as `zonules.youngs_modulus`",
            ));
        }
        steps.push(Step::Field(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| bad("unclosed `[`"))?;
            let index = rest[1..close]
                .parse::<usize>()
                .map_err(|_| bad("an index must be a number, e.g. `points[2]`"))?;
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
            if !(rest.is_empty() || rest.starts_with('[')) {
                return Err(bad("unexpected text after `]`"));
            }
        }
    }
    Ok(steps)
}

fn navigate<'a>(
    root: &'a mut toml::Value,
    steps: &[Step],
    key: &str,
) -> Result<&'a mut toml::Value, KeyError> {
    let mut at = root;
    let mut path = String::new();
    for step in steps {
        let here = path.clone();
        at = match step {
            Step::Field(name) => {
                path = if path.is_empty() {
                    name.clone()
                } else {
                    format!("{path}.{name}")
                };
                let table = at.as_table_mut().ok_or_else(|| KeyError::Unknown {
                    key: key.to_string(),
                    reason: format!("`{here}` is not a table"),
                })?;
                let known = table.keys().cloned().collect::<Vec<_>>().join(", ");
                table.get_mut(name).ok_or_else(|| KeyError::Unknown {
                    key: key.to_string(),
                    reason: format!(
                        "no `{name}` in {}; it has: {known}",
                        if here.is_empty() { "the scene" } else { &here }
                    ),
                })?
            }
            Step::Index(i) => {
                path = format!("{path}[{i}]");
                let array = at.as_array_mut().ok_or_else(|| KeyError::Unknown {
                    key: key.to_string(),
                    reason: format!("`{here}` is not an array"),
                })?;
                let n = array.len();
                array.get_mut(*i).ok_or_else(|| KeyError::Unknown {
                    key: key.to_string(),
                    reason: format!("`{here}` has {n} entries (indices 0…{})", n.max(1) - 1),
                })?
            }
        };
    }
    Ok(at)
}

/// The SI factor and SI unit of a unit spelling, from the scene's tables.
fn unit_factor(unit: &str) -> Option<(f64, &'static str)> {
    fn find<D: Dimension>(unit: &str) -> Option<(f64, &'static str)> {
        D::UNITS
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|(_, f)| (*f, D::UNITS[0].0))
    }
    find::<Length>(unit)
        .or_else(|| find::<Pressure>(unit))
        .or_else(|| find::<Viscosity>(unit))
        .or_else(|| find::<Density>(unit))
        .or_else(|| find::<Time>(unit))
        .or_else(|| find::<Angle>(unit))
        .or_else(|| find::<AngularVelocity>(unit))
        .or_else(|| find::<AngularAcceleration>(unit))
        .or_else(|| find::<Frequency>(unit))
        .or_else(|| find::<Acceleration>(unit))
}

/// `"950 kPa"` → (950, "kPa").
fn split_quantity(text: &str) -> Option<(f64, &str)> {
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .map_or(text.len(), |(i, _)| i);
    let (number, unit) = text.split_at(split);
    Some((number.trim().parse().ok()?, unit.trim()))
}

/// A numeric value at a key: its SI value, and how to write a new one.
enum Slot {
    Quantity { si: f64, factor: f64, unit: String },
    Number(f64),
}

fn slot(value: &toml::Value, key: &str) -> Result<Slot, KeyError> {
    let not_numeric = || KeyError::NotNumeric {
        key: key.to_string(),
        found: value.to_string(),
    };
    match value {
        toml::Value::Float(x) => Ok(Slot::Number(*x)),
        toml::Value::Integer(i) => Ok(Slot::Number(*i as f64)),
        toml::Value::String(s) => {
            let (number, unit) = split_quantity(s).ok_or_else(not_numeric)?;
            let (factor, _) = unit_factor(unit).ok_or_else(not_numeric)?;
            Ok(Slot::Quantity {
                si: number * factor,
                factor,
                unit: unit.to_string(),
            })
        }
        _ => Err(not_numeric()),
    }
}

/// The scene as a TOML value, with every optional section present (a
/// section left out of files at its defaults, like `[effects]`, still has
/// keys).
fn scene_value(scene: &Scene) -> toml::Value {
    let mut v = toml::Value::try_from(scene).expect("a scene always serialises");
    if let Some(t) = v.as_table_mut()
        && !t.contains_key("effects")
    {
        t.insert(
            "effects".into(),
            toml::Value::try_from(&scene.effects).expect("the effects serialise"),
        );
    }
    v
}

/// The value at `key` in SI units.
pub fn get_si(scene: &Scene, key: &str) -> Result<f64, KeyError> {
    let steps = parse_key(key)?;
    let mut root = scene_value(scene);
    let value = navigate(&mut root, &steps, key)?;
    Ok(match slot(value, key)? {
        Slot::Quantity { si, .. } => si,
        Slot::Number(x) => x,
    })
}

/// The SI unit of the value at `key` ("" for a bare number).
pub fn si_unit(scene: &Scene, key: &str) -> Result<&'static str, KeyError> {
    let steps = parse_key(key)?;
    let mut root = scene_value(scene);
    let value = navigate(&mut root, &steps, key)?;
    Ok(match slot(value, key)? {
        Slot::Quantity { unit, .. } => unit_factor(&unit).map_or("", |(_, u)| u),
        Slot::Number(_) => "",
    })
}

/// A copy of `scene` with the value at `key` set to `value_si` (written in
/// the unit the scene uses there), validated.
pub fn set_si(scene: &Scene, key: &str, value_si: f64) -> Result<Scene, KeyError> {
    set_si_all(scene, &[(key, value_si)])
}

/// `scene` with every `(key, value)` of `values` set, as [`set_si`] does
/// one by one, but validated once (the fits' evaluations set several keys
/// per point, and a scene's validation builds its geometry). The error
/// names the first key refused; a scene refused as a whole (values that do
/// not build an eye together) is reported against the last key.
pub fn set_si_all(scene: &Scene, values: &[(&str, f64)]) -> Result<Scene, KeyError> {
    let Some(&(last_key, last_value)) = values.last() else {
        return Ok(scene.clone());
    };
    let mut root = scene_value(scene);
    for &(key, value_si) in values {
        if !value_si.is_finite() {
            return Err(KeyError::Refused {
                key: key.to_string(),
                value: value_si,
                reason: "not a finite number".into(),
            });
        }
        write_value(&mut root, key, value_si)?;
    }
    let refused = |reason: String| KeyError::Refused {
        key: last_key.to_string(),
        value: last_value,
        reason,
    };
    let text = toml::to_string(&root).map_err(|e| refused(e.to_string()))?;
    let label = if values.len() == 1 {
        format!("<scene with {last_key} set>")
    } else {
        let keys: Vec<&str> = values.iter().map(|(k, _)| *k).collect();
        format!("<scene with {} set>", keys.join(", "))
    };
    Scene::from_toml_str(&text, std::path::Path::new(&label)).map_err(|e| refused(e.to_string()))
}

/// A copy of `scene` with the value at `key` set to `value_si` (any
/// number, NaN and infinities too) and **not validated**: for tests of the
/// validator and for building a scene value by value before one
/// [`Scene::validate`].
pub fn set_si_unvalidated(scene: &Scene, key: &str, value_si: f64) -> Result<Scene, KeyError> {
    let mut root = scene_value(scene);
    write_value(&mut root, key, value_si)?;
    let refused = |reason: String| KeyError::Refused {
        key: key.to_string(),
        value: value_si,
        reason,
    };
    let text = toml::to_string(&root).map_err(|e| refused(e.to_string()))?;
    toml::from_str(&text).map_err(|e| refused(e.message().trim().to_string()))
}

/// Writes `value_si` at `key` of the scene's TOML tree, in the unit the
/// scene uses there.
fn write_value(root: &mut toml::Value, key: &str, value_si: f64) -> Result<(), KeyError> {
    let refused = |reason: String| KeyError::Refused {
        key: key.to_string(),
        value: value_si,
        reason,
    };
    let steps = parse_key(key)?;
    let value = navigate(root, &steps, key)?;
    *value = match (slot(value, key)?, &*value) {
        (Slot::Quantity { factor, unit, .. }, _) => {
            toml::Value::String(format!("{} {unit}", value_si / factor))
        }
        (Slot::Number(_), toml::Value::Integer(_)) => {
            if value_si.fract() != 0.0 {
                return Err(refused("this key takes a whole number".into()));
            }
            // `as` would saturate (2^63 → i64::MAX) and pass a range check.
            if !(value_si >= i64::MIN as f64 && value_si < i64::MAX as f64) {
                return Err(refused("beyond the 64-bit integer range".into()));
            }
            toml::Value::Integer(value_si as i64)
        }
        (Slot::Number(_), _) => toml::Value::Float(value_si),
    };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_and_writes_quantities_in_si_keeping_the_users_unit() {
        let s = Scene::porcine_default();
        assert!((get_si(&s, "zonules.youngs_modulus").unwrap() - 950e3).abs() < 1e-6);
        assert_eq!(si_unit(&s, "zonules.youngs_modulus").unwrap(), "Pa");
        let t = set_si(&s, "zonules.youngs_modulus", 45e3).unwrap();
        assert!((t.zonules.youngs_modulus.si() - 45e3).abs() < 1e-9);
        assert_eq!(t.zonules.youngs_modulus.unit(), "kPa");
        let c = get_si(&s, "damping.points[3].value").unwrap();
        assert!((c - 400.0).abs() < 1e-12);
        let u = set_si(&s, "damping.points[3].time", 0.19).unwrap();
        assert!((u.damping.points[3].time.si() - 0.19).abs() < 1e-12);
        assert!((get_si(&s, "zonules.poisson_ratio").unwrap() - 0.49).abs() < 1e-12);
        // everything else unchanged
        let mut back = t.clone();
        back.zonules.youngs_modulus = s.zonules.youngs_modulus;
        assert_eq!(back, s);
    }

    #[test]
    fn bad_keys_and_values_are_refused_naming_the_key() {
        let s = Scene::porcine_default();
        let e = get_si(&s, "zonules.youngs").unwrap_err().to_string();
        assert!(
            e.contains("zonules.youngs") && e.contains("youngs_modulus"),
            "{e}"
        );
        let e = get_si(&s, "damping.points[9].value")
            .unwrap_err()
            .to_string();
        assert!(e.contains("5 entries"), "{e}");
        assert!(matches!(
            get_si(&s, "name"),
            Err(KeyError::NotNumeric { .. })
        ));
        let e = set_si(&s, "zonules.poisson_ratio", 0.7)
            .unwrap_err()
            .to_string();
        assert!(e.contains("zonules.poisson_ratio"), "{e}");
        assert!(set_si(&s, "zonules.youngs_modulus", f64::NAN).is_err());
        assert!(parse_key("a..b").is_err() && parse_key("a[x]").is_err());
    }
}
