//! A CSV file with a header row: columns found by name, values read as
//! finite numbers, every error naming the file, the 1-based line and the
//! column. Blank lines and `#` comment lines are skipped; fields are split
//! at commas and trimmed (no quoting: the project's CSVs hold numbers).
//!
//! Read by the fit and diagnosis targets (`analyze-video`'s `trace.csv`),
//! the pose histories of `purkinje-trace` and `bench fsi`, and the motion
//! given to `synth`. [`HeaderCsv::parse`] reads text, so a fuzzer and the
//! path reader [`HeaderCsv::read`] share one parser.

use std::path::Path;
use thiserror::Error;

/// Why a header CSV could not be read or a column not taken from it.
#[derive(Debug, Error, PartialEq)]
pub enum CsvError {
    /// The file could not be read (missing, not UTF-8, ...).
    #[error("cannot read {source_name}: {message}")]
    Read {
        source_name: String,
        message: String,
    },
    /// No header row.
    #[error("{source_name}: empty file, expected a header row")]
    Empty { source_name: String },
    /// The header does not name the column.
    #[error("{source_name}: no column `{name}` (header: {header})")]
    NoColumn {
        source_name: String,
        name: String,
        header: String,
    },
    /// A field that should be a finite number is not.
    #[error("{source_name}:{line}: column `{name}` holds `{value}`, expected a finite number")]
    NotANumber {
        source_name: String,
        line: usize,
        name: String,
        value: String,
    },
    /// A column has no value at all where one is needed.
    #[error("{source_name}: column `{name}` is empty ({hint})")]
    EmptyColumn {
        source_name: String,
        name: String,
        hint: &'static str,
    },
}

/// A CSV with a header row: columns by name, values as numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct HeaderCsv {
    source_name: String,
    header: Vec<String>,
    /// (1-based line, fields) of every data row.
    rows: Vec<(usize, Vec<String>)>,
}

impl HeaderCsv {
    /// Read the CSV file at `path`.
    pub fn read(path: &Path) -> Result<HeaderCsv, CsvError> {
        let text = std::fs::read_to_string(path).map_err(|e| CsvError::Read {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        HeaderCsv::parse(&text, &path.display().to_string())
    }

    /// Parse CSV text; `source_name` (usually the path) names it in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<HeaderCsv, CsvError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((_, head)) = lines.next() else {
            return Err(CsvError::Empty {
                source_name: source_name.to_string(),
            });
        };
        let header = head.split(',').map(|s| s.trim().to_string()).collect();
        let rows = lines
            .map(|(i, l)| (i + 1, l.split(',').map(|s| s.trim().to_string()).collect()))
            .collect();
        Ok(HeaderCsv {
            source_name: source_name.to_string(),
            header,
            rows,
        })
    }

    /// The name used in messages (the path).
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// The column names, in file order.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// All values of column `name`; an error names the file, line and column.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, CsvError> {
        self.parse_column(name, false)
    }

    /// Column `name` with empty fields read as NaN (missing samples, e.g.
    /// the rejected frames of `analyze-video`'s trace.csv).
    pub fn column_or_nan(&self, name: &str) -> Result<Vec<f64>, CsvError> {
        self.parse_column(name, true)
    }

    fn parse_column(&self, name: &str, empty_is_nan: bool) -> Result<Vec<f64>, CsvError> {
        let Some(k) = self.header.iter().position(|h| h == name) else {
            return Err(CsvError::NoColumn {
                source_name: self.source_name.clone(),
                name: name.to_string(),
                header: self.header.join(","),
            });
        };
        self.rows
            .iter()
            .map(|(line, fields)| {
                let v = fields.get(k).map(String::as_str).unwrap_or("");
                if empty_is_nan && v.is_empty() {
                    return Ok(f64::NAN);
                }
                match v.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(CsvError::NotANumber {
                        source_name: self.source_name.clone(),
                        line: *line,
                        name: name.to_string(),
                        value: v.to_string(),
                    }),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_by_name_with_line_numbers_in_errors() {
        let csv = HeaderCsv::parse("# c\nt_s, x\n\n0, 1\n1,\n2, z\n", "a.csv").unwrap();
        assert_eq!(csv.len(), 3);
        assert_eq!(csv.column("t_s").unwrap(), vec![0.0, 1.0, 2.0]);
        let x = csv.column_or_nan("x");
        assert_eq!(
            x.unwrap_err().to_string(),
            "a.csv:6: column `x` holds `z`, expected a finite number"
        );
        let e = csv.column("y").unwrap_err().to_string();
        assert!(e.contains("no column `y`") && e.contains("t_s,x"), "{e}");
        assert!(matches!(
            HeaderCsv::parse("\n# only\n", "b.csv"),
            Err(CsvError::Empty { .. })
        ));
    }
}
