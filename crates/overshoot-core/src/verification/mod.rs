//! Catalogue of verification problems with known answers, shared by
//! tests, the `bench fsi` command and scene files:
//!
//! * [`spin_up`]: impulsive spin-up of a fluid disc in a rotating cylinder
//!   against the exact Bessel series.
//! * [`mms`]: manufactured solutions (Stokes, near-incompressible
//!   elasticity) with observed convergence orders.
//! * [`mms_coupled`]: a coupled fluid–solid manufactured solution (exact
//!   interface traction balance, body forces from [`jet`]).
//! * [`turek_hron`]: channel with cylinder and flag (CFD1, CFD2, FSI1).
//! * [`turek_hron_csm`]: the flag alone under gravity (CSM1, St.
//!   Venant–Kirchhoff at large deflection).
//! * [`eye_checks`]: rigid-body sanity checks (no rotation, glued lens).

// Numeric kernels index several arrays by the same dof index on purpose;
// `!(x > 0.0)` also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod bessel;
pub mod channel_mesh;
pub mod eye_checks;
pub mod jet;
pub mod mms;
pub mod mms_coupled;
pub mod spin_up;
pub mod turek_hron;
pub mod turek_hron_csm;
