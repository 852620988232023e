//! Photron MRAW recordings (FASTCAM cameras, e.g. the study's Mini UX50).
//!
//! An MRAW file is the frames back to back, no per-frame header; the frame
//! layout comes from a sibling header with the same stem:
//!
//! - `.cih`: text, one `Key : Value` per line (`Record Rate(fps)`,
//!   `Image Width`, `Image Height`, `Color Bit`, `EffectiveBit Depth`,
//!   `EffectiveBit Side`, `Total Frame`, `Start Frame`, `Camera Type`, ...);
//! - `.cihx`: a binary preamble then an XML document `<cih>...</cih>` with the
//!   same facts (`recordInfo/recordRate`, `imageDataInfo/resolution/width`,
//!   `imageDataInfo/colorInfo/bit`, `imageDataInfo/effectiveBit/depth`,
//!   `frameInfo/totalFrame`, `frameInfo/startFrame`, ...).
//!
//! Pixel packing by `Color Bit`: 8 → one byte per pixel; 16 → two bytes,
//! little-endian, `EffectiveBit Depth` significant bits on the `Lower` or
//! `Higher` side; 12 → two pixels in three bytes, big-endian nibble order
//! (`b0 = p0[11:4]`, `b1 = p0[3:0]·16 + p1[11:8]`, `b2 = p1[7:0]`).
//!
//! Frame `i` starts at byte `i · W · H · bits / 8`. A file shorter than the
//! header says is opened anyway: frames wholly inside it read normally, the
//! first incomplete one gives [`ImagingError::TruncatedFrame`] with its
//! index and byte range.
//!
//! [`ImagingError::TruncatedFrame`]: super::ImagingError::TruncatedFrame

mod cih;
mod packing;
mod reader;
mod writer;

pub use cih::{BitSide, CihHeader, parse_cih_text, parse_cihx_bytes};
pub use packing::{pack12, unpack12, unpack16_le};
pub use reader::MrawSource;
pub use writer::{HeaderKind, MrawWriter};
