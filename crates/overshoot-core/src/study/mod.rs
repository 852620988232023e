//! # The study analysis: the porcine experiment's measures of a run
//!
//! What the 2024 study (and this project's gap analysis) reads off a lens
//! pose history, above the solver and the signal layer:
//!
//! * [`porcine`] — the study's eq. 4 proxy of Δx_P4−P1 and its Table 2
//!   features of a pose history (`signal::compute_features`), with the
//!   study's published values;
//! * [`history_deviation`] — how far one pose history lies from a
//!   reference, raw and as the 640 fps camera sees it (the measure of the
//!   time-step studies and of the reduced and fast models);
//! * [`suspension`] — the lens suspension: zonule bands, fluid cavities,
//!   static lens stiffness and the step-load ringing of the lens mode.

pub mod history_deviation;
pub mod porcine;
pub mod suspension;
