//! Generic finite-element layer on [`TriMesh`](crate::mesh::TriMesh).
//!
//! What this module owns (one file per concept):
//!
//! * [`quadrature`]: triangle rules on the reference triangle
//!   `T̂ = {(ξ, η): ξ ≥ 0, η ≥ 0, ξ + η ≤ 1}` (weights sum to |T̂| = 1/2) and
//!   Gauss–Legendre rules on `[0, 1]` for edges.
//! * [`element`]: the P1 and P2 Lagrange bases on `T̂` and the isoparametric
//!   P2 geometry map `x(ξ) = Σ_k x_k φ_k(ξ)`; per quadrature point it yields
//!   the physical point, `|det J| w_q`, the basis values and the physical
//!   gradients `∇φ = J⁻ᵀ ∇̂φ`.
//! * [`space`]: degree-of-freedom maps: continuous P2 (vertices, then edge
//!   midpoints) for velocity/displacement, and P1 pressure spaces that are
//!   continuous inside a *group* of regions and discontinuous between groups
//!   (fluid pressure and solid pressure are different fields).
//! * [`sparse`]: triplet (COO) assembly and a small CSR matrix with
//!   mat-vec, converted to faer's CSC for factorisation.
//! * [`solve`]: faer 0.24 sparse LU with the symbolic factorisation kept
//!   and reused when only the values change.
//! * [`svk`]: the St. Venant–Kirchhoff stress remainder `P − σ_lin` on top
//!   of mixed linear elasticity (geometric nonlinearity of the FSI solver).
//! * [`svk_tangent`]: its consistent tangent on one element (geometric
//!   plus material stiffness, pressure coupling) for Newton iterations.
//! * [`test_meshes`]: structured meshes for tests and benchmarks (unit
//!   square, disc, annulus, channel).
//!
//! P2 node order in an element with CCW vertices `(a, b, c)`:
//! `[a, b, c, m(ab), m(bc), m(ca)]`; with barycentric `L0 = 1 − ξ − η`,
//! `L1 = ξ`, `L2 = η`: `φ_i = L_i (2 L_i − 1)` (i < 3),
//! `φ_3 = 4 L0 L1`, `φ_4 = 4 L1 L2`, `φ_5 = 4 L2 L0`.
//!
//! Units: whatever the mesh uses (metres in Overshoot); the FEM layer itself
//! is unit-agnostic.

// Numeric kernels index several arrays by the same basis index on purpose.
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod element;
pub mod ldlt;
pub mod ldlt_sweep;
pub mod local;
pub mod quadrature;
pub mod solve;
pub mod space;
pub mod sparse;
pub mod svk;
pub mod svk_tangent;
pub mod test_meshes;

pub use element::{ElementGeometry, QuadPoint};
pub use ldlt::SparseLdlt;
pub use quadrature::TriQuadrature;
pub use solve::{LinearSolverKind, SolveError, SparseLu};
pub use space::{P1GroupSpace, P2Space};
pub use sparse::{CsrMatrix, Triplets};
