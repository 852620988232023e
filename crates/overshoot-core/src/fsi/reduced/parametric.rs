//! # The fast parametric model: one build for a box, milliseconds per point
//!
//! A fit evaluates the model hundreds of times at new values of the
//! zonular modulus `E_z`, the zonular pretension `s`, the damping function
//! C(t) and the rotation profile. In the discrete model (convection and
//! geometric nonlinearity off) these enter in a way a reduced model can
//! carry exactly:
//!
//! * the zonules' shear stiffness `2G ε:ε` and their condensed volumetric
//!   stiffness `B_sᵀ P_s⁻¹ B_s` (each solid region has its own pressure
//!   group, and `P_s ∝ 1/λ`) are both linear in `E_z` at fixed ν, and the
//!   fibre pre-stress stiffness `s (t·∇w)(t·∇u)` is linear in `s`, so
//!   `K(E_z, s) = K_ref + (E_z − E_ref) K_E + (s − s_ref) K_s` exactly;
//! * the damping enters as `C(t) D` and the rotation only through the time
//!   coefficients α(t), ω²(t), ω(t) of fixed load vectors and the Coriolis
//!   operator — the same as in [`super::ReducedSolver`].
//!
//! **Build** ([`ParametricModel::build`]):
//!
//! 1. a pilot reduced model at the box's reference modulus (geometric mean
//!    of its bounds) reads the lens ringing frequency and adapts the Krylov
//!    shift as `ReducedSolver` does (one build at the default shift: only
//!    the shift it asks for is kept, not a model rebuilt at it); the lens
//!    mode scales as `√E_z`, so
//!    the shift at each modulus `E_k` of the build is `K_ref·√(E_ref/E_k)`;
//! 2. rational Krylov sequences (both loads, every damping level of the
//!    box, the Coriolis coupling) at `moduli` log-spaced values of `E_z`
//!    across the box (and the box's largest pretension), their union made
//!    divergence-free and M-orthonormal: the first-stage basis `V`
//!    (dimension r₁);
//! 3. the operators projected once at the reference, and the two slopes
//!    `Vᵀ K_E V`, `Vᵀ K_s V` from the stiffness assembled at a second
//!    modulus and a second pretension;
//! 4. a second stage (proper orthogonal decomposition): the r₁-dimensional
//!    model is run at the caller's training points, the snapshots of its
//!    displacement and velocity coordinates (each set scaled to unit
//!    Frobenius norm) are decomposed, and the leading directions `W`
//!    compress every operator again (`WᵀAW`, …, `W` orthonormal so
//!    `M = I` is kept). How many: the fewest whose lens-pose histories stay
//!    within `output_tolerance` of the first stage's at every training
//!    point and at validation points between them that the decomposition
//!    never saw ([`super::truncation`]), at most the count the energy
//!    tolerance `pod_tolerance` keeps.
//!
//! **Evaluation** ([`ParametricModel::evaluate`]): the affine stiffness at
//! the point, the point's C(t) and rotation, and the θ-scheme of
//! [`super::ReducedSolver`] (same loads) on the r₂-dimensional system, run
//! lean (`super::lean`: the same scheme without the per-step energy
//! record); the result is the lens-pose history of an `FsiOutput`. The
//! damping is implicit at `C(t^{n+θ})` in every step
//! ([`super::modal_damping`], one eigen-decomposition per point) instead of
//! the full solver's tolerance band, whose refactorisation steps jump when
//! a control point moves: the trace is then smooth in the damping, as a
//! fit's derivatives and profiles need; the two schemes differ by the
//! band's splitting error (0.06 % RMS of the porcine camera trace). No field frames: the fast model is for
//! fits; the GUI and the closing check of a fit use the full model.
//!
//! **Scope.** What the reduced model refuses (convection, geometric
//! nonlinearity, gravity, ...) the build refuses too; a point outside the
//! box is refused by name ([`PointError`]). Accuracy against the full model
//! is measured across the box, not assumed (the tests; BENCHMARKS.md).

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use crate::fem::space::P2Space;
use crate::mesh::TriMesh;

use super::super::damping_band::DampingBand;
use super::super::error::FsiError;
use super::super::operators::Operators;
use super::super::output::{FsiOutput, NoControl, RunControl, RunStats};
use super::super::params::{FsiParams, Material, RegionPrestress};
use super::super::rotation::RotationProfile;
use super::super::solver::FsiSolver;
use super::dense;
use super::error::ReducedError;
use super::parallel::map_indexed;
use super::project::{ReducedOperators, project_stiffness};
use super::truncation::{
    OutputChannels, TruncationStep, leading_columns, output_deviation, smallest_dimension,
};
use super::{ReducedOptions, ReducedSolver, ReducedState, krylov_vectors, levels_between};

/// The box of parameters one build serves.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterBox {
    /// Zonular Young's modulus, Pa (lo, hi), lo > 0.
    pub zonule_modulus_pa: (f64, f64),
    /// Zonular pretension, Pa (lo, hi), lo ≥ 0.
    pub zonule_pretension_pa: (f64, f64),
    /// The values C(t) may take anywhere in the box, Pa·s (lo, hi).
    pub damping_pa_s: (f64, f64),
}

/// How the fast model is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ParametricOptions {
    /// Krylov states per sequence at each modulus.
    pub states_per_sequence: usize,
    /// Moduli of the first stage (log-spaced over the box, ends included);
    /// 0 = one per factor 3 of the box's range, at least 2.
    pub moduli: usize,
    /// Relative energy of the snapshots the second stage may leave out:
    /// the most dimensions it keeps.
    pub pod_tolerance: f64,
    /// Largest relative deviation of the lens-pose outputs from the
    /// first-stage model the second stage may add, at every training and
    /// validation point (`super::truncation`); it keeps the fewest
    /// dimensions that meet it. 0 = keep the energy tolerance's count.
    pub output_tolerance: f64,
    /// Points between the training points (midpoints of consecutive
    /// pairs) at which the output tolerance is checked too, unseen by the
    /// decomposition.
    pub validation_points: usize,
    /// The channels the output tolerance compares (decentration, tilt and
    /// a combination, e.g. the camera's Δx plane, set by the caller).
    pub output_channels: OutputChannels,
    /// Worker threads of the build (0 = the machine's).
    pub threads: usize,
}

impl Default for ParametricOptions {
    fn default() -> Self {
        Self {
            states_per_sequence: 16,
            moduli: 0,
            // measured on the porcine coarse boxes (BENCHMARKS.md, fits):
            // 1e-10 keeps 217 of 416 dimensions (≤ 0.29 % off the full
            // model, 0.5–0.9 s per evaluation); 1e-6 keeps 30–34 (18 ms
            // under load 5) but is 2.1 % off at one point of the porcine
            // test's box (over its 2 % bound), so the verified value stays
            // the default; callers may trade accuracy for speed
            pod_tolerance: 1e-10,
            // the first stage is ≤ 0.29 % off the full model on the
            // porcine boxes; 0.5 % more keeps the sum under 1 % there
            output_tolerance: 5e-3,
            validation_points: 4,
            output_channels: OutputChannels { combination: None },
            threads: 0,
        }
    }
}

/// One point of the box.
#[derive(Clone, Debug, PartialEq)]
pub struct ParametricPoint {
    pub zonule_modulus_pa: f64,
    pub zonule_pretension_pa: f64,
    /// Control points `(t_s, C_pa_s)` of C(t) (the build's damped regions).
    pub damping_points: Vec<(f64, f64)>,
    pub rotation: RotationProfile,
}

/// A point the fast model cannot represent.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PointError {
    #[error(
        "{name} = {value} is outside the fast model's box {lo}…{hi}: rebuild it for a wider box or use the full model"
    )]
    OutsideBox {
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error(
        "the damping function needs at least one control point with times increasing and C ≥ 0"
    )]
    BadDamping,
}

/// Where the build spent its time, and what it made.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ParametricBuild {
    pub moduli_pa: Vec<f64>,
    pub shift_steps: Vec<f64>,
    pub first_stage_dimension: usize,
    /// The dimension the energy tolerance alone keeps (the cap).
    pub energy_dimension: usize,
    pub dimension: usize,
    pub training_points: usize,
    pub validation_points: usize,
    /// Each dimension tried by the output-verified truncation.
    pub truncation: Vec<TruncationStep>,
    /// Time of the truncation's search (s; within `training_s`).
    pub truncation_s: f64,
    pub pilot_s: f64,
    pub krylov_s: f64,
    pub basis_s: f64,
    /// Within `basis_s`: the divergence projection of the Krylov vectors,
    /// their M-orthonormalisation, the projection of the operators, and
    /// the two stiffness slopes (assembly and projection), s.
    pub basis_divergence_s: f64,
    pub basis_orthonormal_s: f64,
    pub basis_project_s: f64,
    pub basis_slopes_s: f64,
    /// Krylov vectors before the orthonormalisation dropped the dependent ones.
    pub raw_vectors: usize,
    pub training_s: f64,
    pub total_s: f64,
}

/// The fast parametric model (see the module doc).
pub struct ParametricModel {
    /// The compressed model at the reference point (its state at t = 0).
    rom: ReducedSolver,
    e_ref_pa: f64,
    s_ref_pa: f64,
    /// `WᵀVᵀ K_E V W` per Pa of modulus and per Pa of pretension.
    k_per_modulus: DMatrix<f64>,
    k_per_pretension: DMatrix<f64>,
    bounds: ParameterBox,
    pub build: ParametricBuild,
}

/// `params` with the zonule regions' modulus and pretension set.
pub(super) fn with_zonules(
    params: &FsiParams,
    zonules: &[String],
    e_pa: f64,
    s_pa: f64,
) -> FsiParams {
    let mut p = params.clone();
    for r in &mut p.regions {
        if zonules.contains(&r.region)
            && let Material::Solid { young_pa, .. } = &mut r.material
        {
            *young_pa = e_pa;
        }
    }
    p.prestress = if s_pa > 0.0 {
        zonules
            .iter()
            .map(|z| RegionPrestress {
                region: z.clone(),
                stress_pa: s_pa,
            })
            .collect()
    } else {
        Vec::new()
    };
    p
}

fn check_box(b: &ParameterBox) -> Result<(), FsiError> {
    let (e0, e1) = b.zonule_modulus_pa;
    let (s0, s1) = b.zonule_pretension_pa;
    let (c0, c1) = b.damping_pa_s;
    let ok = |lo: f64, hi: f64, positive: bool| {
        (if positive { lo > 0.0 } else { lo >= 0.0 }) && hi >= lo && hi.is_finite()
    };
    if !(ok(e0, e1, true) && ok(s0, s1, false) && ok(c0, c1, false)) {
        return Err(ReducedError::BadBox {
            detail: format!("{b:?}"),
        }
        .into());
    }
    Ok(())
}

impl ParametricModel {
    /// Builds the fast model of `params` on `mesh` for `bounds`; `zonules`
    /// are the regions whose modulus and pretension vary; `training` the
    /// points of the second stage (the box's corners and a spread of
    /// interior points; at least one). `control` gets progress and cancel.
    pub fn build(
        mesh: &TriMesh,
        params: &FsiParams,
        zonules: &[String],
        bounds: &ParameterBox,
        training: &[ParametricPoint],
        opts: &ParametricOptions,
        control: &dyn RunControl,
    ) -> Result<Self, FsiError> {
        check_box(bounds)?;
        if zonules.is_empty() || training.is_empty() {
            return Err(ReducedError::MissingInputs.into());
        }
        let clock = Instant::now();
        let mut build = ParametricBuild::default();
        let (e_lo, e_hi) = bounds.zonule_modulus_pa;
        let e_ref = (e_lo * e_hi).sqrt();
        let s_ref = bounds.zonule_pretension_pa.0;
        let s_hi = bounds.zonule_pretension_pa.1;
        let c_box = bounds.damping_pa_s;
        let damping_levels_pa_s = levels_between(c_box.0, c_box.1);
        let base_opts = ReducedOptions {
            states_per_sequence: opts.states_per_sequence,
            damping_levels_pa_s: damping_levels_pa_s.clone(),
            threads: opts.threads,
            ..Default::default()
        };
        // 1. pilot: the adapted shift at the reference modulus
        control.stage("fast model: pilot");
        let reference = with_zonules(params, zonules, e_ref, s_ref);
        // (the shift `ReducedSolver::new` would rebuild at, without its
        // second build: only the shift is kept)
        let (k_ref, _, _) = ReducedSolver::adapted_shift_steps(mesh, &reference, &base_opts)?;
        build.pilot_s = clock.elapsed().as_secs_f64();
        if control.cancelled() {
            return Err(FsiError::Cancelled { t_s: 0.0, step: 0 });
        }
        // 2. Krylov sequences at log-spaced moduli, the reference last
        let n_moduli = if opts.moduli > 0 {
            opts.moduli.max(1)
        } else {
            ((e_hi / e_lo).ln() / 3f64.ln()).ceil().max(1.0) as usize + 1
        };
        let mut moduli: Vec<f64> = (0..n_moduli)
            .map(|k| {
                if n_moduli == 1 {
                    e_ref
                } else {
                    e_lo * (e_hi / e_lo).powf(k as f64 / (n_moduli - 1) as f64)
                }
            })
            .filter(|e| (e / e_ref - 1.0).abs() > 1e-9)
            .collect();
        moduli.push(e_ref);
        let mut vectors = Vec::new();
        let mut factor_s = 0.0;
        let mut factorisations = 0;
        let mut threads_used = 1;
        let mut last_full = None;
        for (k, &e) in moduli.iter().enumerate() {
            control.stage(&format!(
                "fast model: Krylov sequences at E = {:.3} kPa ({}/{})",
                e * 1e-3,
                k + 1,
                moduli.len()
            ));
            let shift = (k_ref * (e_ref / e).sqrt()).clamp(1.0, 1000.0).round();
            build.shift_steps.push(shift);
            let s_build = if e == e_ref { s_ref } else { s_hi };
            let run = with_zonules(params, zonules, e, s_build);
            let mut shifted = run.clone();
            shifted.time.dt_s = shift * run.time.dt_s;
            shifted.time.output_interval_s = shifted.time.output_interval_s.max(shifted.time.dt_s);
            shifted.time.end_s = shifted.time.end_s.max(shifted.time.dt_s);
            let mut full = FsiSolver::new_at_level(mesh, shifted, damping_levels_pa_s[0])?;
            super::check_scope(&full)?;
            let opts_k = ReducedOptions {
                shift_steps: vec![shift],
                ..base_opts.clone()
            };
            let kv = krylov_vectors(&mut full, &run, &opts_k, &damping_levels_pa_s)?;
            vectors.extend(kv.vectors);
            factor_s += kv.factor_s;
            factorisations += kv.factorisations;
            threads_used = threads_used.max(kv.threads_used);
            last_full = Some(full);
            control.progress((k + 1) as f64 / (moduli.len() + 2) as f64, 0.0);
            if control.cancelled() {
                return Err(FsiError::Cancelled { t_s: 0.0, step: 0 });
            }
        }
        build.moduli_pa = moduli.clone();
        build.krylov_s = clock.elapsed().as_secs_f64() - build.pilot_s;
        // 3. the first-stage basis, the operators at the reference, the slopes
        control.stage("fast model: basis and projection");
        let full = last_full.expect("at least the reference modulus");
        let krylov = super::KrylovVectors {
            vectors,
            factor_s,
            factorisations,
            threads_used,
        };
        let (mut first, v) =
            ReducedSolver::from_vectors(full, reference.clone(), &base_opts, krylov, clock)?;
        // the fast model makes no field frames: its vertex rows and solid
        // pressures go before the slopes' assemblies (the build's peak memory)
        let times = first.build_times();
        build.basis_divergence_s = times.divergence_s;
        build.basis_orthonormal_s = times.orthonormal_s;
        build.basis_project_s = times.project_s;
        build.raw_vectors = times.raw_vectors;
        let t_slopes = Instant::now();
        let r1 = first.dimension();
        first.vertex_rows = DMatrix::zeros(0, r1);
        first.vertex_pressure = DMatrix::zeros(0, r1);
        first.ops.solid_pressure = DMatrix::zeros(0, r1);
        let vt = v.transpose();
        drop(v);
        let e_other = if (e_hi / e_ref - 1.0).abs() > 1e-9 {
            e_hi
        } else {
            2.0 * e_ref
        };
        let s_other = if s_hi > s_ref { s_hi } else { s_ref + 1e3 };
        // the slopes from the zonule regions' stiffness alone (the rest of
        // K does not move with E_z or s): three small assemblies, one
        // after the other (a full assembly's triplet lists of every
        // operator were ≈ 340 MiB on the porcine coarse mesh)
        let zonule_regions: Vec<usize> = zonules
            .iter()
            .filter_map(|name| mesh.region_index(name))
            .collect();
        let zonule_stiffness_at = |e: f64, s: f64| -> Result<DMatrix<f64>, FsiError> {
            let p = with_zonules(params, zonules, e, s);
            let ops = Operators::assemble_region_stiffness(
                mesh,
                &p,
                P2Space::new(mesh),
                &zonule_regions,
            )?;
            Ok(project_stiffness(&ops, &vt)?.k)
        };
        let at_ref = zonule_stiffness_at(e_ref, s_ref)?;
        let k_e = (zonule_stiffness_at(e_other, s_ref)? - &at_ref) / (e_other - e_ref);
        let k_s = (zonule_stiffness_at(e_ref, s_other)? - &at_ref) / (s_other - s_ref);
        drop(vt);
        build.basis_slopes_s = t_slopes.elapsed().as_secs_f64();
        build.first_stage_dimension = first.dimension();
        build.basis_s = clock.elapsed().as_secs_f64() - build.pilot_s - build.krylov_s;
        control.progress(moduli.len() as f64 / (moduli.len() + 2) as f64, 0.0);
        let mut model = Self {
            rom: first,
            e_ref_pa: e_ref,
            s_ref_pa: s_ref,
            k_per_modulus: k_e,
            k_per_pretension: k_s,
            bounds: bounds.clone(),
            build,
        };
        // 4. second stage: snapshots at the training points, POD, and the
        // fewest directions that keep the outputs (training and validation)
        control.stage("fast model: training runs");
        let t_train = Instant::now();
        let validation = validation_points(training, opts.validation_points);
        let checked: Vec<&ParametricPoint> = training.iter().chain(&validation).collect();
        // the runs on the build's threads, results in point order (the
        // same build for any thread count)
        let threads = super::sequences::thread_count(opts.threads);
        let n_train = training.len();
        let shared = &model;
        let runs = map_indexed(
            checked.len(),
            threads,
            &|k| {
                let trains = k < n_train;
                let mut rom = shared.at(checked[k]).map_err(ReducedError::from)?;
                let (mut a, mut b) = (Vec::new(), Vec::new());
                let out = rom.run_lean_observed(&NoControl, &mut |step, x, y| {
                    if trains && step % 2 == 0 {
                        a.push(x.clone());
                        b.push(y.clone());
                    }
                })?;
                Ok((a, b, out.lens_pose))
            },
            &mut |k| {
                control.progress(
                    (moduli.len() as f64 + (k + 1) as f64 / (checked.len() + 1) as f64)
                        / (moduli.len() + 2) as f64,
                    0.0,
                );
                control.cancelled()
            },
        )?;
        let mut snaps_a: Vec<DVector<f64>> = Vec::new();
        let mut snaps_b: Vec<DVector<f64>> = Vec::new();
        let mut references = Vec::with_capacity(checked.len());
        for (a, b, poses) in runs {
            snaps_a.extend(a);
            snaps_b.extend(b);
            references.push(poses);
        }
        let (directions, energy_kept) = pod_directions(&snaps_a, &snaps_b, opts.pod_tolerance)?;
        drop((snaps_a, snaps_b));
        model.build.energy_dimension = energy_kept;
        let kept = if opts.output_tolerance > 0.0 && model.rom.lens.is_some() {
            control.stage("fast model: output-verified truncation");
            let t_trunc = Instant::now();
            let start = energy_kept.min(8);
            let (r, steps) =
                smallest_dimension(start, energy_kept, opts.output_tolerance, &mut |r| {
                    model
                        .worst_deviation(
                            &leading_columns(&directions, r),
                            threads,
                            &checked,
                            &references,
                            opts.output_channels,
                        )
                        .unwrap_or(f64::INFINITY)
                });
            model.build.truncation = steps;
            model.build.truncation_s = t_trunc.elapsed().as_secs_f64();
            r
        } else {
            energy_kept
        };
        model.compress(&leading_columns(&directions, kept));
        model.build.dimension = kept;
        model.build.training_points = training.len();
        model.build.validation_points = validation.len();
        model.build.training_s = t_train.elapsed().as_secs_f64();
        model.build.total_s = clock.elapsed().as_secs_f64();
        control.progress(1.0, 0.0);
        Ok(model)
    }

    /// The box the model was built for.
    pub fn bounds(&self) -> &ParameterBox {
        &self.bounds
    }

    /// Dimension of the compressed model.
    pub fn dimension(&self) -> usize {
        self.rom.dimension()
    }

    /// The solver parameters of the reference point (time span, damping
    /// regions, probes) the evaluations share.
    pub fn reference_params(&self) -> &FsiParams {
        &self.rom.params
    }

    fn check_point(&self, p: &ParametricPoint) -> Result<(), PointError> {
        let inside = |name: &'static str, value: f64, (lo, hi): (f64, f64)| {
            let tol = 1e-9 * hi.abs().max(1.0);
            if value >= lo - tol && value <= hi + tol {
                Ok(())
            } else {
                Err(PointError::OutsideBox {
                    name,
                    value,
                    lo,
                    hi,
                })
            }
        };
        inside(
            "zonules.youngs_modulus (Pa)",
            p.zonule_modulus_pa,
            self.bounds.zonule_modulus_pa,
        )?;
        inside(
            "zonules.pretension (Pa)",
            p.zonule_pretension_pa,
            self.bounds.zonule_pretension_pa,
        )?;
        if p.damping_points.is_empty() || p.damping_points.windows(2).any(|w| !(w[1].0 > w[0].0)) {
            return Err(PointError::BadDamping);
        }
        for &(_, c) in &p.damping_points {
            inside("damping C (Pa·s)", c, self.bounds.damping_pa_s)?;
        }
        Ok(())
    }

    /// A fresh reduced solver at `point` (state at t = 0).
    fn at(&self, point: &ParametricPoint) -> Result<ReducedSolver, PointError> {
        self.check_point(point)?;
        let base = &self.rom;
        let mut ops = base.ops.clone();
        ops.k = &base.ops.k
            + (point.zonule_modulus_pa - self.e_ref_pa) * &self.k_per_modulus
            + (point.zonule_pretension_pa - self.s_ref_pa) * &self.k_per_pretension;
        let mut params = base.params.clone();
        if let Some(d) = params.damping.as_mut() {
            d.control_points = point.damping_points.clone();
        }
        params.rotation = point.rotation.clone();
        let band = DampingBand::initial(&params);
        let (dt, th) = (params.time.dt_s, params.time.theta);
        let step_factor = super::stepper::step_matrix(&ops, dt, th, band.level_pa_s)
            .map_err(|_| PointError::BadDamping)?;
        let r = base.dimension();
        let mut output = FsiOutput {
            probes: base.output.probes.clone(),
            stats: RunStats {
                steps: 0,
                step_s: 0.0,
                total_s: 0.0,
                ..base.output.stats.clone()
            },
            ..Default::default()
        };
        for p in &mut output.probes {
            p.samples.clear();
        }
        ReducedSolver {
            params,
            step_factor0: step_factor.clone(),
            step_factor,
            band,
            band0: band,
            modal: None,
            state: ReducedState::at_rest(r),
            lens: base.lens.clone(),
            probes: base.probes.clone(),
            vertex_rows: DMatrix::zeros(0, r),
            vertex_pressure: DMatrix::zeros(0, r),
            output,
            energy0_j: 0.0,
            energy_in_j: 0.0,
            build_times: base.build_times.clone(),
            factorisations0: base.factorisations0,
            factor_s0: base.factor_s0,
            ops,
        }
        .with_exact_damping()
        .map_err(|_| PointError::BadDamping)
    }

    /// Runs the model at `point`: the lens-pose and probe histories of the
    /// reference's time span (the lean run: no energy records, no field
    /// frames).
    pub fn evaluate(
        &self,
        point: &ParametricPoint,
        control: &dyn RunControl,
    ) -> Result<FsiOutput, FsiError> {
        let mut rom = self.at(point).map_err(ReducedError::from)?;
        rom.run_lean(control)
    }

    /// As [`evaluate`](Self::evaluate) on the recorded stepper (with the
    /// per-step energy budget): the reference the lean run is measured
    /// against (`overshoot-cli bench fit --evaluations-only`).
    pub fn evaluate_recorded(&self, point: &ParametricPoint) -> Result<FsiOutput, FsiError> {
        let mut rom = self.at(point).map_err(ReducedError::from)?;
        rom.run(&NoControl, None)
    }

    /// As [`evaluate`](Self::evaluate) without progress or cancel.
    pub fn evaluate_quiet(&self, point: &ParametricPoint) -> Result<FsiOutput, FsiError> {
        self.evaluate(point, &NoControl)
    }

    /// The worst output deviation of the model compressed onto `w` from
    /// `references` (this model's lens poses at `points`); `None` when a
    /// candidate run fails or its histories do not line up.
    fn worst_deviation(
        &self,
        w: &DMatrix<f64>,
        threads: usize,
        points: &[&ParametricPoint],
        references: &[Vec<super::super::output::LensPose>],
        channels: OutputChannels,
    ) -> Option<f64> {
        let candidate = self.compressed(w);
        let deviations = map_indexed(
            points.len(),
            threads,
            &|k| {
                Ok(candidate
                    .evaluate_quiet(points[k])
                    .ok()
                    .and_then(|out| output_deviation(&out.lens_pose, &references[k], channels)))
            },
            &mut |_| false,
        )
        .ok()?;
        deviations
            .into_iter()
            .try_fold(0.0f64, |worst, d| Some(worst.max(d?)))
    }

    /// A copy compressed onto the columns of `w`.
    fn compressed(&self, w: &DMatrix<f64>) -> Self {
        let mut copy = Self {
            rom: self.rom.clone(),
            e_ref_pa: self.e_ref_pa,
            s_ref_pa: self.s_ref_pa,
            k_per_modulus: self.k_per_modulus.clone(),
            k_per_pretension: self.k_per_pretension.clone(),
            bounds: self.bounds.clone(),
            build: self.build.clone(),
        };
        copy.compress(w);
        copy
    }

    /// Second stage: every operator onto the columns of `w` (r₁ × r₂).
    fn compress(&mut self, w: &DMatrix<f64>) {
        let wt = w.transpose();
        let sandwich = |m: &DMatrix<f64>| {
            let p = &wt * m * w;
            0.5 * (&p + p.transpose())
        };
        let rom = &mut self.rom;
        let ops = &rom.ops;
        rom.ops = ReducedOperators {
            a: sandwich(&ops.a),
            d: sandwich(&ops.d),
            k: sandwich(&ops.k),
            g: &wt * &ops.g * w,
            f_alpha: &wt * &ops.f_alpha,
            f_centrifugal: &wt * &ops.f_centrifugal,
            fluid_divergence_rel: ops.fluid_divergence_rel,
            solid_pressure: &ops.solid_pressure * w,
        };
        self.k_per_modulus = sandwich(&self.k_per_modulus);
        self.k_per_pretension = sandwich(&self.k_per_pretension);
        if let Some(l) = rom.lens.as_mut() {
            l.moments = &l.moments * w;
        }
        for (_, rows) in &mut rom.probes {
            *rows = &*rows * w;
        }
        rom.vertex_rows = DMatrix::zeros(0, w.ncols());
        rom.vertex_pressure = DMatrix::zeros(0, w.ncols());
        let r = w.ncols();
        rom.state = ReducedState::at_rest(r);
    }
}

/// Orthonormal directions of the snapshot sets (each scaled to unit
/// Frobenius norm), every one in order of decreasing energy, and how many
/// of them leave out less relative energy than `tolerance`.
fn pod_directions(
    a: &[DVector<f64>],
    b: &[DVector<f64>],
    tolerance: f64,
) -> Result<(DMatrix<f64>, usize), FsiError> {
    let Some(first) = a.first() else {
        return Err(ReducedError::NoSnapshots.into());
    };
    let r = first.len();
    let mut gram = DMatrix::<f64>::zeros(r, r);
    for set in [a, b] {
        let norm2: f64 = set.iter().map(|x| x.norm_squared()).sum();
        if !(norm2 > 0.0) {
            continue;
        }
        // each set scaled to unit Frobenius norm
        let scale = norm2.sqrt().recip();
        let mut x = DMatrix::<f64>::zeros(r, set.len());
        for (j, s) in set.iter().enumerate() {
            x.column_mut(j).copy_from(&(s * scale));
        }
        dense::add_mul_tr(&mut gram, &x, &x);
    }
    let gram = 0.5 * (&gram + gram.transpose());
    let (eigenvalues, eigenvectors) =
        dense::symmetric_eigen(&gram).ok_or(ReducedError::EigenNotConverged {
            what: "snapshots' correlation matrix",
        })?;
    let mut order: Vec<usize> = (0..r).collect();
    order.sort_by(|&i, &j| eigenvalues[j].total_cmp(&eigenvalues[i]));
    let total: f64 = eigenvalues.iter().map(|l| l.max(0.0)).sum();
    if !(total > 0.0) {
        return Err(ReducedError::StillSnapshots.into());
    }
    let mut kept = 0;
    let mut left = total;
    for &i in &order {
        if left / total <= tolerance {
            break;
        }
        left -= eigenvalues[i].max(0.0);
        kept += 1;
    }
    // the directions with energy (a zero-energy direction carries nothing)
    let useful = order
        .iter()
        .take_while(|&&i| eigenvalues[i] > total * 1e-300)
        .count()
        .max(kept);
    let mut w = DMatrix::<f64>::zeros(r, useful);
    for (c, &i) in order.iter().take(useful).enumerate() {
        w.column_mut(c).copy_from(&eigenvectors.column(i));
    }
    Ok((w, kept))
}

/// `n` points between the training points: the midpoints of consecutive
/// pairs (modulus geometric, pretension and damping values arithmetic,
/// the first point's damping times and rotation), cycling through the
/// pairs; none with fewer than two training points.
fn validation_points(training: &[ParametricPoint], n: usize) -> Vec<ParametricPoint> {
    if training.len() < 2 {
        return Vec::new();
    }
    (0..n)
        .map(|k| {
            let i = k % (training.len() - 1);
            // pairs (0,1), (1,2), …, then (0,2), (1,3), … on a second pass
            let gap = 1 + k / (training.len() - 1);
            let (p, q) = (&training[i], &training[(i + gap).min(training.len() - 1)]);
            let damping_points = p
                .damping_points
                .iter()
                .enumerate()
                .map(|(j, &(t, c))| {
                    let c2 = q.damping_points.get(j).map_or(c, |d| d.1);
                    (t, 0.5 * (c + c2))
                })
                .collect();
            ParametricPoint {
                zonule_modulus_pa: (p.zonule_modulus_pa * q.zonule_modulus_pa).sqrt(),
                zonule_pretension_pa: 0.5 * (p.zonule_pretension_pa + q.zonule_pretension_pa),
                damping_points,
                rotation: p.rotation.clone(),
            }
        })
        .collect()
}
