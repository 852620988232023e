//! # The forward model: scene → solver → lens pose → camera traces
//!
//! One path from a scene to what a camera would record, used by the GUI,
//! `overshoot-cli simulate`, `synth`, the benchmarks and (next) the fits:
//!
//! ```text
//! Scene + ForwardOverrides ─► mesh (built-in eye or given) ─► FsiParams
//!     ─► full FE solver | reduced-order model ─► FsiOutput + field frames
//!     ─► Motion (lens pose in the optics' frame, globe angle)
//!     ─► camera_traces: exact-optics Δx_P4−P1 and P1 at camera frame times
//! ```
//!
//! * [`request`] — what to run: the scene, overrides of the end time,
//!   time step, mesh preset, rotation profile and convection, and the
//!   model ([`ModelKind`]: full finite elements or the reduced-order
//!   model).
//! * [`run`] — [`run_forward`]: builds and steps the model with progress
//!   and cancel ([`crate::fsi::RunControl`]), streams field frames to a
//!   sink, and returns a [`ForwardRun`] also when the run was cancelled or
//!   diverged mid-way (the histories it got to, [`RunEnd`] says why).
//! * [`motion`] — [`Motion`]: the lens pose (decentration along the eye's
//!   **+x**, the optics' convention, tilt CCW about +z) and the globe angle
//!   relative to the camera, with the nominal stop time of the rotation.
//!   The one solver → optics conversion is here ([`Motion::from_output`]).
//! * [`camera`] — [`camera_traces`]: the motion as the camera sees it —
//!   each frame's pose averaged over the exposure, traced exactly
//!   (`optics::trace_pattern`, circles fitted through the LED spots), as
//!   `signal::Trace`s of Δx_P4−P1 and P1 (mm) at the camera's frame times.
//! * [`effects`] — the effect terms beyond the study's model (the registry
//!   of the diagnosis) and the one implementation of the rotation effects
//!   (stage overshoot, globe compliance) every model runs.
//!
//! ## Time axes (the one alignment rule)
//!
//! A simulated trace lives on the **motion clock** (t = 0 at the start of
//! the rotation); a recording on the **camera clock** (t = 0 at frame 0).
//! Both are compared on the **stop axis**, `t − t_stop`, where the
//! simulated `t_stop` is the end of the scene's nominal rotation profile
//! ([`Motion::t_stop_s`]) and the recorded one is found from the
//! recording (`signal::align`: stage log or the P1 deceleration ramp).
//! [`crate::signal::align::on_stop_axis`] applies it; a fit adds a
//! stop-time offset as a nuisance parameter for what that estimate misses.

pub mod camera;
pub mod effects;
pub mod error;
pub mod fast;
#[cfg(test)]
mod fast_tests;
pub mod motion;
pub mod request;
pub mod run;

pub use camera::{CameraClock, SimulatedTraces, camera_traces};
pub use error::ModelError;
pub use fast::{FastModel, fast_supports};
pub use motion::Motion;
pub use request::{ForwardOverrides, ForwardRequest, ModelKind};
pub use run::{ForwardRun, RunEnd, run_forward};
