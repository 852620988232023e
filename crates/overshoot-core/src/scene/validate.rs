//! Range checks for scene values and the line lookup that lets every error
//! name the line of the offending key.

use super::error::{Location, SceneError};
use super::quantity::{Dimension, Quantity};
use std::path::Path;

/// One range check made by the [`Validator`]: the field, the value and
/// the closed interval it must lie in, all in SI (what
/// [`Scene::field_ranges`](super::Scene::field_ranges) lists for property
/// tests and editors).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldRange {
    pub field: String,
    pub value_si: f64,
    pub min_si: f64,
    pub max_si: f64,
}

/// Collects every range violation of a scene (not only the first).
pub struct Validator<'a> {
    file: &'a Path,
    source: Option<&'a str>,
    errors: Vec<SceneError>,
    ranges: Vec<FieldRange>,
}

impl<'a> Validator<'a> {
    pub fn new(file: &'a Path, source: Option<&'a str>) -> Self {
        Self {
            file,
            source,
            errors: Vec::new(),
            ranges: Vec::new(),
        }
    }

    /// Every range checked so far.
    pub fn ranges(&self) -> &[FieldRange] {
        &self.ranges
    }

    /// The location of the dotted `field`, with its line when the source is known.
    pub fn locate(&self, field: &str) -> Location {
        Location {
            file: self.file.to_path_buf(),
            line: self.source.and_then(|s| find_line(s, field)),
            field: field.to_string(),
        }
    }

    /// Check `q` lies in `[min, max]`, both given in `unit` (a unit of `D`).
    pub fn quantity<D: Dimension>(
        &mut self,
        field: &str,
        q: &Quantity<D>,
        min: f64,
        max: f64,
        unit: &str,
    ) {
        let factor = D::UNITS
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|(_, f)| *f)
            .unwrap_or(1.0);
        let si = q.si();
        self.ranges.push(FieldRange {
            field: field.to_string(),
            value_si: si,
            min_si: min * factor,
            max_si: max * factor,
        });
        if !(si >= min * factor && si <= max * factor) {
            self.errors.push(SceneError::OutOfRange {
                location: self.locate(field),
                value: q.to_string(),
                allowed: format!("{min} {unit} … {max} {unit}"),
            });
        }
    }

    /// Check a dimensionless number lies in `[min, max]`.
    pub fn number(&mut self, field: &str, value: f64, min: f64, max: f64) {
        self.ranges.push(FieldRange {
            field: field.to_string(),
            value_si: value,
            min_si: min,
            max_si: max,
        });
        if !(value >= min && value <= max) {
            self.errors.push(SceneError::OutOfRange {
                location: self.locate(field),
                value: format!("{value}"),
                allowed: format!("{min} … {max}"),
            });
        }
    }

    /// Check a strict inequality between two values of one scene, e.g. `a < b`.
    pub fn require(&mut self, field: &str, ok: bool, reason: impl Into<String>) {
        if !ok {
            self.errors.push(SceneError::Inconsistent {
                location: self.locate(field),
                reason: reason.into(),
            });
        }
    }

    pub fn push(&mut self, error: SceneError) {
        self.errors.push(error);
    }

    pub fn finish(mut self) -> Result<(), SceneError> {
        match self.errors.len() {
            0 => Ok(()),
            1 => Err(self.errors.remove(0)),
            _ => Err(SceneError::Many(self.errors)),
        }
    }
}

/// 1-based line of the dotted key `field` (e.g. `materials.lens.poisson_ratio`,
/// `damping.points[2].time`) in TOML `source`, found by scanning table headers
/// and keys. Returns the header line when the key itself is absent.
pub fn find_line(source: &str, field: &str) -> Option<usize> {
    // Split "a.b[2].c" into table path "a.b", array index 2, key "c".
    let (table_part, key) = match field.rsplit_once('.') {
        Some((t, k)) => (t.to_string(), k.to_string()),
        None => (String::new(), field.to_string()),
    };
    let key = key.split('[').next().unwrap_or("").to_string();
    let (table, index) = match table_part.split_once('[') {
        Some((t, rest)) => (
            t.to_string(),
            rest.trim_end_matches(']').parse::<usize>().ok(),
        ),
        None => (table_part.clone(), None),
    };
    let mut current = String::new();
    let mut array_count: usize = 0;
    let mut header_line = None;
    for (i, raw) in source.lines().enumerate() {
        let line = raw.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            current = name.trim().to_string();
            if current == table {
                if Some(array_count) == index {
                    header_line = Some(i + 1);
                }
                array_count += 1;
            }
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            current = name.trim().to_string();
            if current == table && index.is_none() {
                header_line = Some(i + 1);
            }
            continue;
        }
        let in_table =
            current == table && (index.is_none() || Some(array_count.wrapping_sub(1)) == index);
        if in_table
            && let Some((k, _)) = line.split_once('=')
            && k.trim() == key
        {
            return Some(i + 1);
        }
    }
    header_line
}

#[cfg(test)]
mod tests {
    use super::find_line;

    #[test]
    fn finds_keys_in_tables_and_arrays() {
        let src = "format = 1\n[a]\nx = 1\n[a.b]\nx = 2\n[[p]]\nt = 0\n[[p]]\nt = 1\n";
        assert_eq!(find_line(src, "format"), Some(1));
        assert_eq!(find_line(src, "a.x"), Some(3));
        assert_eq!(find_line(src, "a.b.x"), Some(5));
        assert_eq!(find_line(src, "p[0].t"), Some(7));
        assert_eq!(find_line(src, "p[1].t"), Some(9));
        assert_eq!(find_line(src, "a.missing"), Some(2));
    }
}
