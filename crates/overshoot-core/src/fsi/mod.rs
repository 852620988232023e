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
//! weight 1/λ. `F*` holds the explicit terms: Euler and centrifugal forces
//! with the means of α and ω² over the step (exact impulses, also across
//! the kinks of a trapezoidal profile), and at `t^{n+θ}` Coriolis and convection
//! with the extrapolated `v* = v^n + θ(v^n − v^{n−1})`, and the remainder
//! `(η(t) − η_k) D v^n ≤ 0` of the damping (η_k ≥ η(t) keeps the split
//! stable). The matrix depends only on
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
//! the total is `iop_pa + p`. With geometric nonlinearity on, the
//! pre-stress is handled as described in [`nonlinear`] (hydrostatic in the
//! immersed lens and zonules, where it has no net effect; the corneal
//! membrane pre-stress is neglected).
//!
//! ## Geometric nonlinearity (switch `geometric_nonlinearity`)
//!
//! St. Venant–Kirchhoff solids, `P = (I + ∇u) S(E)`, enter as
//! remainders (momentum `N = P − σ_lin`, constraint `½|∇u|²` with the mixed
//! pressure `−λ tr E`) on the right-hand side at the extrapolated θ-point,
//! then modified Newton corrections at the new θ-point: the factorised
//! matrix carries the consistent tangent of the remainders at a recent
//! state and is refactorised (values only, same pattern) when the
//! corrections slow down (`svk_newton`, [`nonlinear`],
//! [`crate::fem::svk`], [`crate::fem::svk_tangent`]). Verified on
//! Turek–Hron CSM1. The porcine default scene, where the earlier lagged
//! (Picard) scheme diverged at ≈ 6 ms, now runs through; its effect is
//! measured in docs/porcine-gap.md, section 4. The LDLᵀ back end needs a
//! positive velocity block, which the mass term gives at the eye's steps;
//! quasi-static steps (CSM1) use the LU back end. **Limitation:** the
//! Kelvin–Voigt damping acts on `sym ∇v`, which is not objective (a rigid
//! rotation rate about a rotated state is damped), see
//! [`crate::verification::turek_hron_csm`].
//!
//! ## Model terms ([`terms`])
//!
//! Physics beyond the core operators is one module per term in [`terms`]
//! (its parameters, scene keys, assembly or load contribution, energy flow
//! and reduced-model support), iterated generically by the assembly, the
//! step, the energy budget and the reduced model's guard. Today: gravity,
//! pretension and a gel humor (a fluid region's Kelvin–Voigt shear
//! stiffness, `2G ε(u)` added to `K` there: the solver integrates `u` on
//! the fluid dofs as well).
//!
//! ## Pre-stressed regions (term `pretension`, scene `[zonules] pretension`)
//!
//! A solid region may carry a resting fibre tension `σ₀ = s t⊗t` (`t` along
//! each connected band, [`terms::pretension`]); linearised about that state it adds
//! the initial-stress stiffness `∫ s (t·∇w)·(t·∇u)` to `K` (no load: the
//! pre-stress is taken as balanced by what the model leaves out). Verified
//! on a taut strip against Fletcher's clamped stiff-string frequency.
//!
//! ## Damping factorisation modes
//!
//! By default the matrix level η_k follows C(t) in a tolerance band (above):
//! the explicit remainder is then at most `tol·C`.
//! With `DampingParams::fixed_level_pa_s = Some(η ≥ max C)` (scene:
//! `[damping] single_factorisation = true`) the matrix is factorised once
//! and `(C(t) − η)·D·vⁿ` stays explicit: still stable (the explicit part is
//! non-positive), but its splitting error `(η − C)(Δt/2) D ∂v/∂t` is large
//! where C ≪ η: D has the structure of the zonules' stiffness, so it acts
//! like an extra `(η − C)Δt/(2G)` in every zonule mode's `1/ω²` — for
//! Δt 0.4 ms, η = 400 Pa·s and G ≈ 320 kPa that is half the `1/ω²` of a
//! 230 Hz mode. Measured on the porcine scene (coarse, against Δt 0.05 ms in
//! the band, as the camera sees the histories): 30 % of the peak
//! decentration at Δt 0.4 ms and still 15 % at 0.1 ms, while the band mode
//! converges at second order (9.7 / 2.5 / 0.5 % at Δt 0.4 / 0.2 / 0.1 ms)
//! and its tolerance hardly matters (0.5 vs 0.02: 10.1 vs 9.7 % at 0.4 ms).
//! So the scene default is the band (tolerance 0.5). A level change
//! refactorises numerically from the affine pencil `S₀ + η S₁`
//! (`step_solver`), ≈ 0.11 s at 40k unknowns. An extrapolated remainder
//! `(C − η)·D·v*` (second order) was tried and diverges on the porcine
//! scene within 16 ms.
//!
//! ## Reduced-order model ([`reduced`])
//!
//! With convection and geometric nonlinearity off the model is linear, and
//! [`reduced::ReducedSolver`] runs the same θ-scheme on a Galerkin
//! projection onto rational Krylov sequences of the step matrix (module
//! doc there). Measured against the full run at the same Δt (camera
//! view, default 24 states per sequence): toy eye 1.5 / 0.8 / 2.1 %
//! (dec / tilt / eq. 4, 113 dimensions); porcine coarse 0.45 / 0.20 /
//! 0.75 % (116 dimensions) in 1.9 s on two cores against 23–25 s for the
//! full run; paper 1.0 / 0.3 / 1.7 % in 13–14 s and 1.5 GiB against
//! 186 s. The basis (Krylov solves and dense projections), not the
//! 0.05 ms reduced steps, is the cost (BENCHMARKS.md, "Reduced-order
//! model").
//!
//! ## Verification figures (measured on the shared 2-core box, branch `fsi`)
//!
//! | check | result | command |
//! |---|---|---|
//! | Stokes MMS, P2/P1, h = 1/8…1/32 | velocity L2 order 2.92, 2.97; pressure 3.07, 3.27 (superconvergent on the structured mesh) | `cargo test -p overshoot-core --lib stokes_taylor_hood_orders -- --nocapture` |
//! | elasticity MMS, λ/G = 10⁴ (ν ≈ 0.49995) | displacement order 2.92, 2.97; pressure 2.96, 2.60 — no locking | `… near_incompressible_elasticity_does_not_lock` |
//! | spin-up vs Bessel series, r = 0.3/0.6/0.9 R, t = 0.02…0.1 R²/ν | worst 0.48 % (at 0.9 R, polygonal wall) | `… spin_up_matches_bessel_series` |
//! | energy budget, toy eye, θ = ½, damping C(t) with 12 refactorisations | closure 1.9·10⁻¹² | `… energy_budget_closes_and_lens_lags` |
//! | Turek–Hron CFD1 (49k unknowns) | drag 14.2964 (+0.04 %), lift 1.1192 (+0.02 %) | `… turek_hron_cfd1 -- --ignored` |
//! | Turek–Hron CFD2 (49k unknowns) | drag 136.830 (+0.10 %), lift 10.570 (+0.38 %) | `… turek_hron_cfd2 -- --ignored` |
//! | Turek–Hron FSI1, transient on the fixed mesh (56k unknowns, Δt 5 ms, θ 0.6, 12 s) | drag 14.283 (−0.08 %), lift 1.1187, tip u_x 0.02374 mm (+4.6 %), tip u_y 1.579 mm (+92 %: the fluid sees the undeformed flag) | `… turek_hron_fsi1 -- --ignored` |
//! | Turek–Hron FSI1, steady FSI ([`steady_fsi`]: NS on the deformed mesh, 54 826 unknowns, 8 Aitken iterations, 23 Newton steps) | drag 14.2975 (+0.02 %), lift 0.7596 (−0.56 %), tip u_y 0.8327 mm (+1.44 %), tip u_x 0.02375 mm (+4.6 %: linear kinematics omits the bending shortening ≈ 0.57 u_y²/L ≈ 0.0011 mm for a uniformly loaded cantilever; without it u_x would be 0.0226 mm, −0.4 %) | `cargo test --release -p overshoot-core --lib turek_hron_fsi1_steady -- --ignored`, or `overshoot-cli simulate scenes/benchmarks/turek_hron_fsi1.toml --out DIR` |
//! | lid-driven cavity Re 100, Gmsh mesh (case file, 23 454 unknowns) vs Ghia et al. 1982 | 8 u values within 2.2 %, 6 v values within 4.7 % | `… lid_driven_cavity_matches_ghia`, or `overshoot-cli simulate scenes/benchmarks/lid_driven_cavity.toml --out DIR --check` |
//! | DFG 2D-1 cylinder (Schäfer & Turek 1996), Gmsh mesh (case file, 24 089 unknowns) | c_D 5.57936 (−0.003 %), c_L 0.010663 (+0.42 %) | `… dfg_2d1_cylinder_matches_schafer_turek`, or `overshoot-cli simulate scenes/benchmarks/dfg_2d1_cylinder.toml --out DIR --check` |
//! | no rotation | \|u\| < 10⁻¹² m | `… no_rotation_nothing_moves` |
//! | rigid (glued) lens | zero relative motion exactly | `… glued_lens_follows_the_globe` |
//! | porcine scene, coarse (8816 triangles, 40 285 unknowns), Stokes (convection off), full run 0–0.331 s, default Δt 0.2 ms, damping level in the band (35 factorisations) | peak dec +0.0181 mm, tilt −0.905°; eq. 4 Y_peak −0.0059 mm, t½ 7.5 ms (study −0.2477 mm, 18 ms: ≈ 42× too small); energy closure 3·10⁻¹⁰; history within 2.7 % (dec) / 4.3 % (eq. 4) of Δt 0.05 ms as the 640 fps camera sees it, second-order convergence; 29.8 s wall (paper preset 183.8 s, 886 MiB; coarse vs paper 2.3–2.5 %). The old default (Δt 0.4 ms, one factorisation at C_max) is 30 % / 48 % off | `overshoot-cli bench fsi --porcine coarse --dt-ms 0.1,0.2,0.4 --single-factorisation true,false --reference-pose REF.csv` (BENCHMARKS.md, "Time-step convergence of the whole history"; plot `screenshots/fsi_porcine_coarse_lens_pose.png`) |
//! | lens suspension, coarse | static k′_x 2.8·10⁴ N/m² (0.23 × the straight-band estimate), lens mode 59.9 Hz (matrix pencil of a step load), m_eff 3.1 × lens | `… porcine_gap -- --ignored --nocapture` |
//! | St. Venant–Kirchhoff remainder | σ_lin + N = SVK Piola for a general large ∇u; rigid 25–30° rotations stress-free (assembled: 10⁻⁹ of the spurious linear force) | `… svk`, `… nonlinear` |
//! | St. Venant–Kirchhoff tangent and Newton | element and assembled tangent = central differences of the remainders (10⁻⁶); Turek–Hron CSM1 tip u_x −7.161 / u_y −65.97 mm on 40×4 (published −7.187 / −66.10), −7.181 / −66.07 on 80×8; linear: u_x 0, u_y −67.87 | `… svk_tangent`, `… nonlinear`, `--release … turek_hron_csm1` |
//!
//! ## Units
//!
//! SI throughout: m, s, kg, Pa; the 2D model carries energies in J/m and
//! forces in N/m (per metre of depth).

// Numeric kernels index several arrays by the same dof index on purpose.
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod damping_band;
pub mod error;
pub mod from_scene;
pub mod locate;
pub mod nonlinear;
pub mod operators;
pub mod output;
pub mod params;
mod products;
pub mod reduced;
pub mod rotation;
pub mod run_loop;
pub mod solver;
pub mod steady;
pub mod steady_fsi;
mod step_solver;
pub mod stress;
mod svk_newton;
pub mod terms;
pub mod vtk;

#[cfg(test)]
mod gel_tests;
#[cfg(test)]
mod gravity_tests;
#[cfg(test)]
mod porcine_gap_tests;
#[cfg(test)]
mod prestress_tests;
#[cfg(test)]
mod svk_porcine_tests;

pub use error::FsiError;
pub use output::{FieldFrame, FsiOutput, NoControl, RunControl};
pub use params::{
    BoundaryCondition, DampingParams, FsiParams, Material, RegionParams, RegionPrestress,
    TimeParams,
};
pub use rotation::RotationProfile;
pub use solver::FsiSolver;
