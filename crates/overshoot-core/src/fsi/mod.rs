//! # Monolithic fluid–structure solver in the rotating eye frame
//!
//! ## Unknowns and frame
//!
//! All equations are written in coordinates fixed to the rigid sclera,
//! which rotates with angular velocity `Ω(t) = ω(t) e_z` and acceleration
//! `α(t) = ω'(t)` about the point `x_c` (`rotation_centre_m`). One
//! continuous velocity field `v` — the velocity **relative to the rotating
//! frame** — lives on the whole conforming mesh (fluid and solid regions);
//! rigid regions move with the frame (`v = 0` there, exactly). A solid's
//! displacement relative to the frame is `u = ∫ v dt`. Rotation enters only
//! through the known inertial body force per unit mass
//!
//! ```text
//! f = −α e_z × r − 2 Ω × v − Ω × (Ω × r),   r = x − x_c
//!   = (α r_y + 2ω v_y + ω² r_x,  −α r_x − 2ω v_x + ω² r_y).
//! ```
//!
//! ## Strong form
//!
//! ```text
//! fluid:  ρ (∂v/∂t + (v·∇)v) = ∇·σ + ρ f,  σ = 2μ ε(v) − p I,  ∇·v = 0
//! solid:  ρ ∂v/∂t = ∇·σ + ρ f,  σ = 2G ε(u) + 2η(t) ε(v) − p I,  p = −λ ∇·u
//! ```
//!
//! (plane strain, `G = E/(2(1+ν))`, `λ = Eν/((1+ν)(1−2ν))`, `η(t)` the
//! Kelvin–Voigt damping C(t) in the damped regions — by default the zonules
//! — and 0 elsewhere; damping may also be placed in fluid regions, where it
//! adds to μ). The solid pressure is an independent unknown, so
//! `ν → 0.5` (λ → ∞) gives the incompressible limit without locking.
//! Velocity continuity across fluid–solid interfaces is built into the
//! single field; traction balance `σ_f n = σ_s n` is the natural interface
//! condition of the weak form. Pressure is discontinuous across region
//! groups (one P1 field for all fluid regions, one per solid region).
//!
//! ## Weak form (per test pair `(w, q)`)
//!
//! ```text
//! ∫ ρ ∂v/∂t·w + ∫ 2μ ε(v):ε(w) + ∫ 2G ε(u):ε(w) + ∫ 2η ε(v):ε(w) − ∫ p ∇·w
//!    = ∫ ρ f·w − ∫_fluid ρ (v·∇)v·w
//! −∫_fluid q ∇·v = 0,      −∫_solid q ∇·u − ∫_solid q p/λ = 0
//! ```
//!
//! Discretisation: Taylor–Hood P2/P1 (inf–sup stable for the Stokes and the
//! mixed-elasticity blocks), isoparametric P2 geometry where boundaries are
//! curved, 7-point degree-5 quadrature.
//!
//! ## Time scheme (θ-method, θ ∈ [½, 1], default ½)
//!
//! With `v^θ = θ v^{n+1} + (1−θ) v^n`, `u^{n+1} = u^n + Δt v^θ` and elastic
//! forces at `u^{n+θ} = u^n + θ Δt v^θ`:
//!
//! ```text
//! [ M/Δt + θ(A + η_k D) + θ²Δt K   −Bᵀ            ] [v^{n+1}]   [ M v^n/Δt − (1−θ)(A + η_k D) v^n − K w + F* ]
//! [ −B                              −P_s/(θ²Δt)   ] [p      ] = [ B_s w / (θ²Δt)                              ]
//! w = u^n + θ(1−θ)Δt v^n
//! ```
//!
//! `M` ρ-mass, `A` fluid viscosity, `D` unit Kelvin–Voigt operator, `K`
//! solid shear stiffness, `B` divergence, `P_s` solid pressure mass with
//! weight 1/λ. `F*` holds the explicit terms at `t^{n+θ}`: Euler and
//! centrifugal forces (exact functions of time), Coriolis and convection
//! with the extrapolated `v* = v^n + θ(v^n − v^{n−1})`, and the remainder
//! `(η(t) − η_k) D v*` of the damping. The matrix depends only on
//! `(Δt, θ, η_k)`: it is factorised once (faer sparse LU, symbolic part
//! kept) and numerically refactorised only when C(t) leaves the band
//! `|C − η_k| ≤ tol·η_k` (`DampingParams::level_tolerance`). For θ = ½ the
//! scheme conserves the discrete energy, and the budget
//! ([`output::EnergyStep`]) closes to round-off.
//!
//! ## IOP
//!
//! With linear kinematics on a fixed mesh, the static state under the IOP
//! (fluid pressure IOP, solids in equilibrium with it) superposes exactly:
//! it adds a constant pressure and a static displacement that do not change
//! the dynamics. The solver therefore starts at rest in that equilibrium
//! and computes perturbations; reported fluid pressure is a perturbation,
//! the total is `iop_pa + p`. (With geometric nonlinearity, not implemented
//! yet, the pre-stress would stiffen the solids and must be computed.)
//!
//! ## Units
//!
//! SI throughout: m, s, kg, Pa; the 2D model carries energies in J/m and
//! forces in N/m (per metre of depth).

// Numeric kernels index several arrays by the same dof index on purpose.
#![allow(clippy::needless_range_loop)]

pub mod benchmarks;
pub mod error;
pub mod interp;
pub mod locate;
pub mod operators;
pub mod output;
pub mod params;
pub mod rotation;
pub mod solver;
pub mod steady;

pub use error::FsiError;
pub use output::{FieldFrame, FsiOutput, NoControl, RunControl};
pub use params::{BoundaryCondition, DampingParams, FsiParams, Material, RegionParams, TimeParams};
pub use rotation::RotationProfile;
pub use solver::FsiSolver;
