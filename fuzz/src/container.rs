//! The layout of a fuzz input that carries two files (a CIH header and its
//! MRAW bytes; a sidecar and a frame image):
//!
//! ```text
//! byte 0        selector (which variant: CIH or CIHX, PNG/TIFF/BMP, ...)
//! bytes 1..3    L, the length of the first part, u16 little-endian
//! bytes 3..3+L  first part (shorter if the input ends first)
//! the rest      second part
//! ```
//!
//! Used by the fuzz targets, by the seed writer and by the regression test
//! (compiled into both by `#[path]`, so there is one definition).

/// A fuzz input split into its parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parts<'a> {
    pub selector: u8,
    pub first: &'a [u8],
    pub second: &'a [u8],
}

/// Split `data`; inputs shorter than the 3-byte prefix give `None`.
pub fn split(data: &[u8]) -> Option<Parts<'_>> {
    let (&selector, rest) = data.split_first()?;
    let len = u16::from_le_bytes([*rest.first()?, *rest.get(1)?]) as usize;
    let rest = &rest[2..];
    let (first, second) = rest.split_at(len.min(rest.len()));
    Some(Parts {
        selector,
        first,
        second,
    })
}

/// Join parts into one input (the inverse of [`split`]); a first part
/// longer than 65535 bytes is cut.
pub fn join(selector: u8, first: &[u8], second: &[u8]) -> Vec<u8> {
    let first = &first[..first.len().min(u16::MAX as usize)];
    let mut out = Vec::with_capacity(3 + first.len() + second.len());
    out.push(selector);
    out.extend_from_slice(&(first.len() as u16).to_le_bytes());
    out.extend_from_slice(first);
    out.extend_from_slice(second);
    out
}
