//! # overshoot-core
//!
//! The headless core of Overshoot, a lab for the optomechanics of
//! crystalline-lens overshooting. Everything the GUI shows is computed here;
//! this crate never depends on a GUI toolkit (checked by
//! `scripts/check-headless-core.sh`).
//!
//! Data flows one way through plain-data values:
//!
//! ```text
//! scene ─► geometry ─► mesh ─► fsi ─► trajectory ─► optics ─► trace
//! video ─► imaging ─► trace ─► signal (features)
//! ```
//!
//! Units: SI inside the core unless a name says otherwise (`_mm`, `_deg`, ...).
//! Frames: see `ARCHITECTURE.md` ("Frames and signs").

pub mod atomic_io;
pub mod case;
pub mod diagnosis;
pub mod fem;
pub mod fit;
pub mod fsi;
pub mod geometry;
pub mod imaging;
pub mod interp;
pub mod mesh;
pub mod model;
pub mod optics;
pub mod parallel;
pub mod plot_png;
pub mod plot_svg;
pub mod progress;
pub mod rng;
pub mod scene;
pub mod signal;
pub mod study;
pub mod synth;
pub mod verification;
