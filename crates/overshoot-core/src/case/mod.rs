//! # FSI case files: generic problems in TOML
//!
//! A case file (`format = 1`) describes one problem for the FSI solver
//! without code: the mesh (built-in Turek–Hron channel, ring disc,
//! structured rectangle, toy eye, or a Gmsh MSH 4.1 file whose physical
//! names are the tags), a material per region, a condition per boundary
//! (no-slip, prescribed velocity profile with a ramp, moving wall,
//! traction-free, interface), the frame rotation, time stepping or a
//! steady Newton solve, probes, force groups and optional published
//! reference values. Dimensioned values are strings with units, parsed by
//! the scene's [`Quantity`](crate::scene::quantity::Quantity); the field
//! reference is [`format`]. The verification cases live in
//! `scenes/benchmarks/`.
//!
//! Errors name `file:line: field` — unknown keys, wrong units, region or
//! boundary tags the mesh lacks (with the mesh's list), mesh boundaries
//! without a condition, values out of range.
//!
//! * [`format`] — serde image of the file; [`units`] — velocity and area.
//! * [`build`] — mesh, P2 space and [`FsiParams`](crate::fsi::FsiParams).
//! * [`run`] — transient or steady run, per-group forces, result keys.
//! * [`reference`] — result keys and the comparison with references.

// Numeric kernels index several arrays by the same dof index on purpose;
// `!(x > 0.0)` also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod build;
pub mod error;
pub mod format;
pub mod reference;
pub mod run;
pub mod units;

use std::path::Path;

pub use build::{Case, ForceGroup, Reference, SolveMode};
pub use error::CaseError;
pub use reference::ReferenceCheck;
pub use run::{CaseRun, SteadyStats, run_case};

/// The case format this version reads.
pub const CASE_FORMAT_VERSION: i64 = 1;

/// Whether `text` looks like a case file rather than a scene: it has a
/// `[mesh]` table with a `source`, or (when it is not valid TOML) no
/// `[geometry]` table — so the case loader reports its syntax error.
pub fn is_case_file(text: &str) -> bool {
    match toml::from_str::<toml::Table>(text) {
        Ok(t) => t
            .get("mesh")
            .and_then(|m| m.as_table())
            .is_some_and(|m| m.contains_key("source")),
        Err(_) => !text
            .lines()
            .any(|l| l.trim_start().starts_with("[geometry]")),
    }
}

impl Case {
    /// Reads and builds the case file at `path` (relative paths inside it
    /// are resolved against its directory).
    pub fn load(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Read {
            path: path.to_path_buf(),
            error,
        })?;
        Case::from_toml_str(&text, path)
    }

    /// Parses and builds case text; `file` names it in messages and anchors relative paths.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Case, CaseError> {
        let parse = |line: Option<usize>, message: String| CaseError::Parse {
            file: file.to_path_buf(),
            line,
            message,
        };
        #[derive(serde::Deserialize)]
        struct FormatOnly {
            format: Option<i64>,
        }
        match toml::from_str::<FormatOnly>(text) {
            Ok(FormatOnly { format: Some(f) }) if f != CASE_FORMAT_VERSION => {
                return Err(parse(
                    crate::scene::find_line(text, "format"),
                    format!(
                        "unsupported case format {f}; this version reads format = {CASE_FORMAT_VERSION}"
                    ),
                ));
            }
            Ok(FormatOnly { format: None }) => {
                return Err(parse(
                    None,
                    format!("missing `format = {CASE_FORMAT_VERSION}` at the top of the case file"),
                ));
            }
            _ => {}
        }
        let raw: format::CaseFile = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let (line, message) = pin_to_key(text, line, e.message().trim());
            parse(line, message)
        })?;
        let ctx = build::Ctx { file, source: text };
        build::build(&ctx, raw)
    }
}

/// Errors inside tagged tables (`[boundaries.inlet]`, `[mesh]`, ...) come
/// from serde with the table's span: name the table, and when the message
/// quotes the bad value (`... in '0.2 Pa' ...`) point at the key holding it.
fn pin_to_key(text: &str, line: Option<usize>, message: &str) -> (Option<usize>, String) {
    let lines: Vec<&str> = text.lines().collect();
    let Some(l) = line.filter(|&l| l >= 1 && l <= lines.len()) else {
        return (line, message.to_string());
    };
    let header = lines[l - 1].trim();
    let Some(table) = header
        .strip_prefix('[')
        .and_then(|h| h.split(']').next())
        .map(|t| t.trim_start_matches('[').trim())
    else {
        return (line, message.to_string());
    };
    let quoted = message
        .split_once(" in '")
        .and_then(|(_, rest)| rest.split_once('\''))
        .map(|(v, _)| format!("\"{v}\""));
    if let Some(q) = quoted {
        for (i, body) in lines.iter().enumerate().skip(l) {
            let body = body.trim();
            if body.starts_with('[') {
                break;
            }
            if body.contains(&q)
                && let Some((key, _)) = body.split_once('=')
            {
                return (Some(i + 1), format!("{table}.{}: {message}", key.trim()));
            }
        }
    }
    (line, format!("{table}: {message}"))
}

#[cfg(test)]
mod tests;
