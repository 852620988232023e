//! `overshoot-cli bench fsi --porcine coarse|paper`: full porcine runs of a
//! scene (default the study's) from t = 0 to the end of the rotation plus
//! the settling time — the real solver path with no field output. One row
//! per combination of the swept values (zonule modulus, time step, damping
//! factorisation mode): median wall time over `--repeats`, assembly,
//! factorisation (count and total), per-step time, unknowns, energy
//! closure, peak RSS of the process so far (VmHWM), the peak lens pose and
//! the eq. 4 overshoot features beside the study's Table 2
//! (`study::porcine`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::median;
use anyhow::{Context, Result};
use clap::ValueEnum;
use overshoot_core::fem::LinearSolverKind;
use overshoot_core::fsi::reduced::{ReducedOptions, ReducedSolver};
use overshoot_core::fsi::{FsiParams, FsiSolver, Material, NoControl};
use overshoot_core::mesh::TriMesh;
use overshoot_core::scene::{MeshPreset, Scene};
use overshoot_core::study::history_deviation::{CameraSampling, pose_deviation};
use overshoot_core::study::porcine::{PAPER_TABLE2_EXPERIMENT, PAPER_TABLE2_SIMULATION, summarise};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PorcinePreset {
    Coarse,
    Paper,
}

/// The swept settings of the porcine mode.
pub struct PorcineSweep {
    pub preset: PorcinePreset,
    pub scene: PathBuf,
    pub repeats: usize,
    pub zonule_e_kpa: Vec<f64>,
    pub dt_ms: Vec<f64>,
    /// `None` = the scene's setting; otherwise both or one of the modes.
    pub single_factorisation: Vec<bool>,
    pub end_s: Option<f64>,
    pub convection: Option<bool>,
    /// Write `<dir>/<row label>/lens_pose.csv` (the columns of `simulate`).
    pub write_pose: Option<PathBuf>,
    /// Sparse factorisations to compare; empty = the scene's.
    pub linear_solver: Vec<LinearSolverKind>,
    /// A reference `lens_pose.csv` (e.g. a small-step run written by
    /// `--write-pose`): each row reports its history deviation from it.
    pub reference_pose: Option<PathBuf>,
    /// Models: 0 = full run, N = reduced with N states per sequence.
    pub reduced_states: Vec<usize>,
    pub reduced_shift_steps: Vec<f64>,
    pub reduced_adapt_shift: bool,
    /// Worker threads of the reduced basis build to sweep (0 = automatic).
    pub reduced_threads: Vec<usize>,
    /// Damping levels of the reduced basis (empty = automatic).
    pub reduced_damping_levels: Vec<f64>,
    pub json: bool,
}

/// Reads the `t_s, dec_mm, tilt_deg` columns of a `lens_pose.csv`.
fn read_pose_csv(path: &Path) -> Result<Vec<overshoot_core::fsi::output::LensPose>> {
    let csv = crate::commands::purkinje_trace::HeaderCsv::read(path)?;
    let (t, dec, tilt) = (
        csv.column("t_s")?,
        csv.column("dec_mm")?,
        csv.column("tilt_deg")?,
    );
    if t.len() < 2
        || t.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        anyhow::bail!(
            "{}: needs at least two rows with increasing t_s",
            path.display()
        );
    }
    Ok(t.into_iter()
        .zip(dec.into_iter().zip(tilt))
        .map(
            |(t_s, (dec_mm, tilt_deg))| overshoot_core::fsi::output::LensPose {
                t_s,
                dec_mm,
                axial_mm: 0.0,
                tilt_deg,
            },
        )
        .collect())
}

fn write_pose_csv(dir: &Path, pose: &[overshoot_core::fsi::output::LensPose]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join("lens_pose.csv");
    let text = crate::commands::simulate_output::lens_pose_csv(pose);
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

/// Peak resident set size of this process (MiB), from /proc (Linux only).
pub fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// CPU time (user + system) of this process so far (s), from /proc (Linux
/// only): on a shared machine it separates the solver's cost from waiting.
pub fn process_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The mesh and solver parameters of the forward model for `scene_path`.
fn load(scene_path: &Path, preset: PorcinePreset) -> Result<(TriMesh, FsiParams)> {
    use overshoot_core::model::{ForwardOverrides, ForwardRequest, run};
    let scene = Scene::load(scene_path)
        .with_context(|| format!("loading scene {}", scene_path.display()))?;
    let request = ForwardRequest {
        scene_dir: scene_path.parent().map(Path::to_path_buf),
        overrides: ForwardOverrides {
            preset: Some(match preset {
                PorcinePreset::Coarse => MeshPreset::Coarse,
                PorcinePreset::Paper => MeshPreset::Paper,
            }),
            ..Default::default()
        },
        ..ForwardRequest::new(scene)
    };
    let mesh = run::mesh_for(&request, &overshoot_core::progress::Progress::none())?;
    let (params, _, _) = run::params_for(&request, &mesh)?;
    let mesh = std::sync::Arc::try_unwrap(mesh).unwrap_or_else(|m| (*m).clone());
    Ok((mesh, params))
}

fn set_zonule_modulus(params: &mut FsiParams, young_pa: f64) {
    for r in &mut params.regions {
        if r.region.to_lowercase().contains("zonule")
            && let Material::Solid { young_pa: e, .. } = &mut r.material
        {
            *e = young_pa;
        }
    }
}

fn zonule_modulus_kpa(params: &FsiParams) -> f64 {
    params
        .regions
        .iter()
        .find_map(|r| match r.material {
            Material::Solid { young_pa, .. } if r.region.to_lowercase().contains("zonule") => {
                Some(young_pa / 1e3)
            }
            _ => None,
        })
        .unwrap_or(f64::NAN)
}

pub fn run(sweep: PorcineSweep) -> Result<()> {
    let reference = sweep
        .reference_pose
        .as_deref()
        .map(read_pose_csv)
        .transpose()?;
    let clock = Instant::now();
    let (mesh, base) = load(&sweep.scene, sweep.preset)?;
    let mesh_s = clock.elapsed().as_secs_f64();
    let e_list = if sweep.zonule_e_kpa.is_empty() {
        vec![zonule_modulus_kpa(&base)]
    } else {
        sweep.zonule_e_kpa.clone()
    };
    let dt_list = if sweep.dt_ms.is_empty() {
        vec![base.time.dt_s * 1e3]
    } else {
        sweep.dt_ms.clone()
    };
    let scene_single = base
        .damping
        .as_ref()
        .is_some_and(|d| d.fixed_level_pa_s.is_some());
    let single_list = if sweep.single_factorisation.is_empty() {
        vec![scene_single]
    } else {
        sweep.single_factorisation.clone()
    };
    let solver_list = if sweep.linear_solver.is_empty() {
        vec![base.linear_solver]
    } else {
        sweep.linear_solver.clone()
    };
    let model_list = if sweep.reduced_states.is_empty() {
        vec![0]
    } else {
        sweep.reduced_states.clone()
    };
    let c_max = base.damping.as_ref().map_or(0.0, |d| d.c_max_pa_s());
    let t_stop = base.rotation.end_s();
    if !sweep.json {
        println!(
            "porcine {:?}: {} triangles, mesh {:.3} s; paper Table 2 Y_peak {} mm (experiment {}), t½ {} s ({}), t¼ {} s ({})",
            sweep.preset,
            mesh.triangles.len(),
            mesh_s,
            PAPER_TABLE2_SIMULATION.0,
            PAPER_TABLE2_EXPERIMENT.0,
            PAPER_TABLE2_SIMULATION.1,
            PAPER_TABLE2_EXPERIMENT.1,
            PAPER_TABLE2_SIMULATION.2,
            PAPER_TABLE2_EXPERIMENT.2,
        );
    }
    let mut rows = Vec::new();
    for &e_kpa in &e_list {
        for &dt_ms in &dt_list {
            let thread_list: &[usize] = if sweep.reduced_threads.is_empty() {
                &[0]
            } else {
                &sweep.reduced_threads
            };
            let combos: Vec<(bool, LinearSolverKind, usize, usize)> = single_list
                .iter()
                .flat_map(|&s| solver_list.iter().map(move |&k| (s, k)))
                .flat_map(|(s, k)| model_list.iter().map(move |&m| (s, k, m)))
                .flat_map(|(s, k, m)| {
                    // the thread count matters to the reduced build only
                    let threads = if m == 0 { &[0][..] } else { thread_list };
                    threads.iter().map(move |&t| (s, k, m, t))
                })
                .collect();
            for (single, kind, reduced, threads) in combos {
                let mut p = base.clone();
                p.linear_solver = kind;
                set_zonule_modulus(&mut p, e_kpa * 1e3);
                p.time.dt_s = dt_ms * 1e-3;
                // keep the output on the study's 0.4 ms grid where the step allows
                p.time.output_interval_s = p.time.output_interval_s.max(p.time.dt_s);
                if let Some(end) = sweep.end_s {
                    p.time.end_s = end;
                }
                if let Some(c) = sweep.convection {
                    p.convection = c;
                }
                if let Some(d) = &mut p.damping {
                    d.fixed_level_pa_s = single.then_some(c_max);
                }
                let mut walls = Vec::new();
                let mut cpus = Vec::new();
                let mut solve_s = 0.0;
                let mut last = None;
                let mut first_factor_s = 0.0;
                let mut build = None;
                for _ in 0..sweep.repeats.max(1) {
                    let c = Instant::now();
                    let cpu0 = process_cpu_s().unwrap_or(f64::NAN);
                    let out = if reduced == 0 {
                        let mut solver = FsiSolver::new(&mesh, p.clone())?;
                        first_factor_s = solver.output.stats.factor_s;
                        let out = solver.run(&NoControl, &mut |_| {})?;
                        solve_s = solver.solve_time_s();
                        out
                    } else {
                        let opts = ReducedOptions {
                            states_per_sequence: reduced,
                            shift_steps: sweep.reduced_shift_steps.clone(),
                            adapt_shift: sweep.reduced_adapt_shift,
                            threads,
                            damping_levels_pa_s: sweep.reduced_damping_levels.clone(),
                            ..Default::default()
                        };
                        let mut rom = ReducedSolver::new(&mesh, p.clone(), &opts)?;
                        first_factor_s = rom.output_stats().factor_s;
                        build = Some(rom.build_times());
                        rom.run(&NoControl, None)?
                    };
                    walls.push(c.elapsed().as_secs_f64());
                    cpus.push(process_cpu_s().unwrap_or(f64::NAN) - cpu0);
                    last = Some(out);
                }
                let out = last.expect("at least one repeat");
                if let Some(dir) = &sweep.write_pose {
                    let label = format!(
                        "{}_e{e_kpa}kpa_dt{dt_ms}ms_{}{}",
                        format!("{:?}", sweep.preset).to_lowercase(),
                        if single { "single" } else { "adaptive" },
                        match (reduced, threads) {
                            (0, _) => String::new(),
                            (r, 0) => format!("_reduced{r}"),
                            (r, t) => format!("_reduced{r}_threads{t}"),
                        }
                    );
                    write_pose_csv(&dir.join(label), &out.lens_pose)?;
                }
                let s = summarise(&out.lens_pose, t_stop);
                let deviation = reference
                    .as_ref()
                    .and_then(|r| pose_deviation(&out.lens_pose, r, CameraSampling::default()));
                let st = &out.stats;
                let f = s.eq4_features.as_ref();
                let row = serde_json::json!({
                    "preset": format!("{:?}", sweep.preset).to_lowercase(),
                    "zonule_e_kpa": e_kpa,
                    "dt_ms": dt_ms,
                    "single_factorisation": single,
                    "linear_solver": kind,
                    "model": if reduced == 0 { "full".to_string() } else { format!("reduced({reduced} states per sequence)") },
                    "reduced_dimension": st.reduced_dimension,
                    "basis_s": st.basis_s,
                    "basis_build": build.as_ref().map(|b| serde_json::json!({
                        "factor_s": b.factor_s, "krylov_s": b.krylov_s,
                        "divergence_s": b.divergence_s, "orthonormal_s": b.orthonormal_s,
                        "project_s": b.project_s, "raw_vectors": b.raw_vectors,
                        "shift_steps": b.shift_steps, "pilot_s": b.pilot_s,
                        "pilot_ringing_hz": b.pilot_ringing_hz,
                        "threads": b.threads, "setup_s": b.setup_s,
                    })),
                    "factor_entries": st.factor_entries,
                    "refinement_steps": st.refinement_steps,
                    "convection": p.convection,
                    "end_s": p.time.end_s,
                    "unknowns": st.n_unknowns,
                    "steps": st.steps,
                    "wall_median_s": median(walls.clone()),
                    "wall_all_s": walls,
                    "cpu_median_s": median(cpus.clone()),
                    "solve_mean_ms": 1e3 * solve_s / st.steps.max(1) as f64,
                    "assemble_s": st.assemble_s,
                    "factorisations": st.factorisations,
                    "geometric_nonlinearity": p.geometric_nonlinearity,
                    "newton_corrections": st.newton_corrections,
                    "tangent_factorisations": st.tangent_factorisations,
                    "factor_total_s": st.factor_s,
                    "step_mean_ms": 1e3 * st.step_s / st.steps.max(1) as f64,
                    "first_factor_s": first_factor_s,
                    "step_mean_without_refactor_ms":
                        1e3 * (st.step_s - (st.factor_s - first_factor_s)) / st.steps.max(1) as f64,
                    "energy_closure_rel": out.energy_closure(),
                    "peak_rss_mib": peak_rss_mib(),
                    "summary": s,
                    "deviation_from_reference": deviation,
                });
                if !sweep.json {
                    println!(
                        "E {:7.2} kPa  dt {:5.3} ms  single {:5}  {:?} ({:.2}M entries, {} refinements)  unknowns {:6}  steps {:5}  wall {:7.2} s  cpu {:7.2} s  factor {:3}× {:6.2} s (first {:.3} s)  step {:6.2} ms (without refactorisations {:6.2} ms, solve {:6.2} ms)  closure {:.1e}  rss {:6.0} MiB | dec {:+.5} mm @ {:.4} s  tilt {:+.4}° @ {:.4} s  eq4 {:+.5} mm @ {:.4} s  Y_peak {} t½ {} t¼ {}",
                        e_kpa,
                        dt_ms,
                        single,
                        kind,
                        st.factor_entries as f64 * 1e-6,
                        st.refinement_steps,
                        st.n_unknowns,
                        st.steps,
                        row["wall_median_s"].as_f64().unwrap_or(f64::NAN),
                        row["cpu_median_s"].as_f64().unwrap_or(f64::NAN),
                        st.factorisations,
                        st.factor_s,
                        first_factor_s,
                        row["step_mean_ms"].as_f64().unwrap_or(f64::NAN),
                        row["step_mean_without_refactor_ms"]
                            .as_f64()
                            .unwrap_or(f64::NAN),
                        row["solve_mean_ms"].as_f64().unwrap_or(f64::NAN),
                        out.energy_closure(),
                        peak_rss_mib().unwrap_or(f64::NAN),
                        s.dec_mm.value,
                        s.dec_mm.t_s,
                        s.tilt_deg.value,
                        s.tilt_deg.t_s,
                        s.eq4_mm.value,
                        s.eq4_mm.t_s,
                        f.map_or("-".into(), |f| format!("{:+.5} mm", f.y_peak_mm)),
                        f.and_then(|f| f.t_half_s)
                            .map_or("-".into(), |t| format!("{t:.4} s")),
                        f.and_then(|f| f.t_quarter_s)
                            .map_or("-".into(), |t| format!("{t:.4} s")),
                    );
                    if reduced > 0 {
                        println!(
                            "    reduced-order model: {} states per sequence, dimension {}, basis {:.2} s (of the wall time above){}",
                            reduced,
                            st.reduced_dimension,
                            st.basis_s,
                            build.as_ref().map_or(String::new(), |b| format!(
                                ": assembly + first factorisation {:.2} s, shift {:?} Δt (ringing read {:.1} Hz, discarded pilot {:.2} s), {} Krylov vectors on {} thread(s) {:.2} s, extra factorisations {:.2} s, divergence projection {:.2} s, M-orthonormalisation {:.2} s, operator projection {:.2} s",
                                b.setup_s, b.shift_steps, b.pilot_ringing_hz, b.pilot_s, b.raw_vectors, b.threads, b.krylov_s, b.factor_s, b.divergence_s, b.orthonormal_s, b.project_s
                            ))
                        );
                    }
                    if let Some(d) = deviation {
                        println!(
                            "    history deviation from the reference (max |Δ| / max |ref|): dec {:.2} %  tilt {:.2} %  eq4 {:.2} % | as the camera sees it (640 fps, 1/640 s exposure): dec {:.2} %  tilt {:.2} %  eq4 {:.2} %",
                            100.0 * d.dec_raw,
                            100.0 * d.tilt_raw,
                            100.0 * d.eq4_raw,
                            100.0 * d.dec_camera,
                            100.0 * d.tilt_camera,
                            100.0 * d.eq4_camera,
                        );
                    }
                }
                rows.push(row);
            }
        }
    }
    if sweep.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(())
}
