//! Tests of the fit engine on problems with known answers (see [`problems`]).

mod calibration;
mod errors;
mod global;
mod identifiability;
mod linear;
mod problems;
mod profile_ends;
mod robust_calibration;
