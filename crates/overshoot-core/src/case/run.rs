//! Runs a [`Case`]: θ-scheme time stepping through [`FsiSolver`], the
//! steady Newton solver of [`crate::fsi::steady`] for fluid-only cases, or
//! the steady FSI fixed point of [`crate::fsi::steady_fsi`].
//! Both give the same plain outputs: probe and force histories (forces
//! summed per group; a steady run has one sample at `t_s = 0`), field
//! frames passed to a sink, counters, and the flat result keys of
//! [`super::reference`].

use std::collections::BTreeMap;
use std::time::Instant;

use super::build::{Case, SolveMode};
use super::error::CaseError;
use super::reference::{ReferenceCheck, compare};
use crate::fsi::locate::{interpolate, locate};
use crate::fsi::operators::Operators;
use crate::fsi::output::{
    FieldFrame, ForceHistory, ForceSample, FsiOutput, ProbeHistory, ProbeSample, RunControl,
};
use crate::fsi::steady::{SteadyFlow, solve_steady, steady_force};
use crate::fsi::steady_fsi::{SteadyFsiControls, solve_steady_fsi};
use crate::fsi::{FsiError, FsiSolver};

/// Newton (and fixed-point) statistics of a steady run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SteadyStats {
    /// Newton iterations (summed over the fluid solves of a steady FSI run).
    pub iterations: usize,
    /// Max-norm of the residual at the last Newton step.
    pub residual: f64,
    /// Fixed-point iterations of a steady FSI run.
    pub fsi_iterations: Option<usize>,
    /// Relative change of the solid displacement per fixed-point iteration.
    pub fsi_history: Vec<f64>,
}

/// Everything a case run produces except field frames.
#[derive(Clone, Debug)]
pub struct CaseRun {
    /// Energy, probes, lens pose and counters (forces per boundary, as the solver gives them).
    pub output: FsiOutput,
    /// Forces summed per [`super::ForceGroup`], named by the group.
    pub group_forces: Vec<ForceHistory>,
    pub steady: Option<SteadyStats>,
    /// Flat result keys (see [`super::reference`]).
    pub values: BTreeMap<String, f64>,
    pub references: Vec<ReferenceCheck>,
}

fn solve_err(case: &Case, error: FsiError) -> CaseError {
    CaseError::Solve {
        file: case.file.clone(),
        error,
    }
}

/// Runs `case`, passing field frames to `sink`.
pub fn run_case(
    case: &Case,
    control: &dyn RunControl,
    sink: &mut dyn FnMut(&FieldFrame),
) -> Result<CaseRun, CaseError> {
    let (output, group_forces, steady) = match case.mode {
        SolveMode::Transient => {
            let mut solver =
                FsiSolver::with_space(&case.mesh, case.params.clone(), case.space.clone())
                    .map_err(|e| solve_err(case, e))?;
            let out = solver.run(control, sink).map_err(|e| solve_err(case, e))?;
            let groups = sum_groups(case, &out.forces);
            (out, groups, None)
        }
        SolveMode::Steady {
            max_iterations,
            tolerance,
        } => run_steady(case, max_iterations, tolerance, control, sink)
            .map_err(|e| solve_err(case, e))?,
        SolveMode::SteadyFsi(controls) => {
            run_steady_fsi(case, controls, control, sink).map_err(|e| solve_err(case, e))?
        }
    };
    let values = result_values(&output, &group_forces);
    let references = compare(&values, &case.references);
    Ok(CaseRun {
        output,
        group_forces,
        steady,
        values,
        references,
    })
}

/// Per-group sums of per-boundary histories (all sampled at the same times).
fn sum_groups(case: &Case, per_boundary: &[ForceHistory]) -> Vec<ForceHistory> {
    case.force_groups
        .iter()
        .map(|g| {
            let parts: Vec<&ForceHistory> = per_boundary
                .iter()
                .filter(|h| g.boundaries.contains(&h.boundary))
                .collect();
            let n = parts.iter().map(|h| h.samples.len()).min().unwrap_or(0);
            let samples = (0..n)
                .map(|k| ForceSample {
                    t_s: parts[0].samples[k].t_s,
                    drag_n_per_m: parts.iter().map(|h| h.samples[k].drag_n_per_m).sum(),
                    lift_n_per_m: parts.iter().map(|h| h.samples[k].lift_n_per_m).sum(),
                })
                .collect();
            ForceHistory {
                boundary: g.name.clone(),
                samples,
            }
        })
        .collect()
}

type SteadyParts = (FsiOutput, Vec<ForceHistory>, Option<SteadyStats>);

fn run_steady(
    case: &Case,
    max_iterations: usize,
    tolerance: f64,
    control: &dyn RunControl,
    sink: &mut dyn FnMut(&FieldFrame),
) -> Result<SteadyParts, FsiError> {
    let clock = Instant::now();
    let p = &case.params;
    let ops = Operators::assemble(&case.mesh, p, case.space.clone())?;
    let assemble_s = clock.elapsed().as_secs_f64();
    let flow = solve_steady(&ops, p.convection, max_iterations, tolerance)?;
    control.progress(1.0, 0.0);
    let stats = SteadyStats {
        iterations: flow.iterations,
        residual: flow.residual,
        fsi_iterations: None,
        fsi_history: Vec::new(),
    };
    let mut parts = steady_output(case, &ops, &flow, None, sink)?;
    parts.0.stats.factorisations = flow.iterations;
    parts.0.stats.assemble_s = assemble_s;
    parts.0.stats.total_s = clock.elapsed().as_secs_f64();
    parts.2 = Some(stats);
    Ok(parts)
}

fn run_steady_fsi(
    case: &Case,
    controls: SteadyFsiControls,
    control: &dyn RunControl,
    sink: &mut dyn FnMut(&FieldFrame),
) -> Result<SteadyParts, FsiError> {
    let clock = Instant::now();
    let sol = solve_steady_fsi(&case.mesh, &case.params, &case.space, controls, control)?;
    control.progress(1.0, 0.0);
    let stats = SteadyStats {
        iterations: sol.newton_iterations,
        residual: sol.flow.residual,
        fsi_iterations: Some(sol.iterations),
        fsi_history: sol.history.clone(),
    };
    let mut parts = steady_output(
        case,
        &sol.fluid_ops,
        &sol.flow,
        Some(&sol.displacement_m),
        sink,
    )?;
    // one solid + one extension factorisation, one per Newton step
    parts.0.stats.factorisations = sol.newton_iterations + 2;
    parts.0.stats.total_s = clock.elapsed().as_secs_f64();
    parts.2 = Some(stats);
    Ok(parts)
}

/// Probes, forces, the one field frame and counters of a steady solution
/// `flow` on `ops` (with the P2 displacement `[d_x, d_y]` of a steady FSI
/// state; probes are located in the reference mesh and report the
/// displacement and velocity of that material point).
fn steady_output(
    case: &Case,
    ops: &Operators,
    flow: &SteadyFlow,
    displacement: Option<&[f64]>,
    sink: &mut dyn FnMut(&FieldFrame),
) -> Result<SteadyParts, FsiError> {
    let p = &case.params;
    let n_v = ops.n_v;
    let v = &flow.x[..2 * n_v];
    let zero = vec![0.0; 2 * n_v];
    let u = displacement.unwrap_or(&zero);
    let mut output = FsiOutput::default();
    for pr in &p.probes {
        let (t, r) = locate(&case.mesh, pr.position_m)
            .ok_or_else(|| FsiError::BadMesh(format!("probe `{}` is outside the mesh", pr.name)))?;
        output.probes.push(ProbeHistory {
            name: pr.name.clone(),
            position_m: pr.position_m,
            samples: vec![ProbeSample {
                t_s: 0.0,
                u_m: interpolate(&case.space, u, t, r),
                v_m_s: interpolate(&ops.vspace, v, t, r),
            }],
        });
    }
    let mut groups = Vec::new();
    for g in &case.force_groups {
        let names: Vec<&str> = g.boundaries.iter().map(String::as_str).collect();
        let f = steady_force(ops, &case.mesh, flow, &names, p.convection)?;
        groups.push(ForceHistory {
            boundary: g.name.clone(),
            samples: vec![ForceSample {
                t_s: 0.0,
                drag_n_per_m: f[0],
                lift_n_per_m: f[1],
            }],
        });
    }
    // vertex fields (vertex dofs come first in the P2 numbering)
    let nv = case.mesh.nodes.len();
    let mut pressure = vec![f64::NAN; nv];
    for (k, &(vtx, g)) in ops.pspace.dof_owner.iter().enumerate() {
        if g == 0 || pressure[vtx].is_nan() {
            pressure[vtx] = flow.x[2 * n_v + k];
        }
    }
    sink(&FieldFrame {
        t_s: 0.0,
        globe_angle_rad: 0.0,
        displacement_m: (0..nv).map(|i| [u[i], u[n_v + i]]).collect(),
        velocity_m_s: (0..nv).map(|i| [v[i], v[n_v + i]]).collect(),
        pressure_pa: pressure
            .into_iter()
            .map(|x| if x.is_nan() { 0.0 } else { x })
            .collect(),
    });
    output.forces = groups.clone();
    output.stats.n_unknowns = ops.n();
    output.stats.n_velocity_dofs = 2 * n_v;
    output.stats.n_pressure_dofs = ops.n_p;
    Ok((output, groups, None))
}

/// Flat result keys of a run.
fn result_values(out: &FsiOutput, groups: &[ForceHistory]) -> BTreeMap<String, f64> {
    let mut m = BTreeMap::new();
    for g in groups {
        if let Some(s) = g.samples.last() {
            m.insert(
                format!("forces.{}.drag_n_per_m", g.boundary),
                s.drag_n_per_m,
            );
            m.insert(
                format!("forces.{}.lift_n_per_m", g.boundary),
                s.lift_n_per_m,
            );
        }
    }
    for p in &out.probes {
        if let Some(s) = p.samples.last() {
            for (k, v) in [
                ("u_x_m", s.u_m[0]),
                ("u_y_m", s.u_m[1]),
                ("v_x_m_s", s.v_m_s[0]),
                ("v_y_m_s", s.v_m_s[1]),
            ] {
                m.insert(format!("probes.{}.{k}", p.name), v);
            }
        }
    }
    let peak = |f: fn(&crate::fsi::output::LensPose) -> f64| {
        out.lens_pose
            .iter()
            .map(f)
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a })
    };
    if !out.lens_pose.is_empty() {
        m.insert("lens.peak_dec_mm".into(), peak(|l| l.dec_mm));
        m.insert("lens.peak_tilt_deg".into(), peak(|l| l.tilt_deg));
    }
    m
}
