//! Files written by `overshoot-cli simulate` into `--out DIR`:
//!
//! * `lens_pose.csv` — `t_s, dec_mm, tilt_deg, axial_mm, dx_p4_p1_eq4_mm,
//!   dec_x_mm` (eq. 4 of the study: `−0.000112 + 0.01977·tilt − 1.097·dec`
//!   on the solver's `dec_mm`; `dec_x_mm = −dec_mm` along the eye's +x, the
//!   optics' sign, see [`lens_pose_csv`]); header only when the case has no lens.
//! * `probes.csv` — `t_s, probe, u_x_m, u_y_m, v_x_m_s, v_y_m_s`.
//! * `forces.csv` — `t_s, boundary, drag_n_per_m, lift_n_per_m`, per force
//!   group (case files) or per boundary (scenes); only when forces are requested.
//! * `energy.csv` — the per-step energy budget (transient runs).
//! * `fields.pvd` + `fields_NNNNN.vtu` — ParaView series (displacement,
//!   velocity, pressure at the vertices; Cauchy stress tensor and von Mises
//!   stress per triangle, see `fsi::stress`).
//! * `summary.json` — see [`summarise`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use overshoot_core::fsi::output::{ForceHistory, LensPose};
use overshoot_core::fsi::stress::element_stresses;
use overshoot_core::fsi::{FieldFrame, FsiOutput, FsiParams, vtk};
use overshoot_core::mesh::{RegionKind, TriMesh};
use overshoot_core::study::porcine::eq4_dx_p4_p1_mm;
use serde_json::{Map, Value, json};

pub fn write(path: PathBuf, text: &str) -> Result<()> {
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

/// Streams field frames to `.vtu` files and tracks peak field values.
pub struct VtuSeries<'a> {
    dir: &'a Path,
    mesh: &'a TriMesh,
    /// Materials and damping for the stresses written with each frame.
    params: &'a FsiParams,
    every: usize,
    frame_no: usize,
    entries: Vec<(f64, String)>,
    error: Option<anyhow::Error>,
    pub peak_speed_m_s: f64,
    /// Largest |u| at vertices of solid triangles (in fluid regions the
    /// displacement field is the integrated velocity, not a material one).
    pub peak_displacement_m: f64,
    solid_vertex: Vec<bool>,
}

impl<'a> VtuSeries<'a> {
    /// Writes every `every`-th frame (0 = none).
    pub fn new(dir: &'a Path, mesh: &'a TriMesh, params: &'a FsiParams, every: usize) -> Self {
        let mut solid_vertex = vec![false; mesh.nodes.len()];
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let solid = mesh
                .regions
                .get(mesh.triangle_region[t])
                .is_some_and(|r| r.kind == RegionKind::Solid);
            if solid {
                for &v in tri {
                    solid_vertex[v] = true;
                }
            }
        }
        Self {
            solid_vertex,
            dir,
            mesh,
            params,
            every,
            frame_no: 0,
            entries: Vec::new(),
            error: None,
            peak_speed_m_s: 0.0,
            peak_displacement_m: 0.0,
        }
    }

    pub fn push(&mut self, f: &FieldFrame) {
        let norm = |v: &[f64; 2]| v[0].hypot(v[1]);
        self.peak_speed_m_s = f
            .velocity_m_s
            .iter()
            .map(norm)
            .fold(self.peak_speed_m_s, f64::max);
        self.peak_displacement_m = f
            .displacement_m
            .iter()
            .zip(&self.solid_vertex)
            .filter(|(_, s)| **s)
            .map(|(u, _)| norm(u))
            .fold(self.peak_displacement_m, f64::max);
        if self.every > 0 && self.frame_no.is_multiple_of(self.every) && self.error.is_none() {
            let name = format!("fields_{:05}.vtu", self.frame_no);
            let written = element_stresses(self.mesh, self.params, f)
                .with_context(|| format!("stresses of the frame at t = {} s", f.t_s))
                .and_then(|st| {
                    write(
                        self.dir.join(&name),
                        &vtk::vtu_string(self.mesh, f, Some(&st)),
                    )
                });
            if let Err(e) = written {
                self.error = Some(e);
            }
            self.entries.push((f.t_s, name));
        }
        self.frame_no += 1;
    }

    /// Writes `fields.pvd`; returns the number of `.vtu` files.
    pub fn finish(self) -> Result<usize> {
        if let Some(e) = self.error {
            return Err(e);
        }
        write(self.dir.join("fields.pvd"), &vtk::pvd_string(&self.entries))?;
        Ok(self.entries.len())
    }
}

/// The text of `lens_pose.csv`: `t_s, dec_mm, tilt_deg, axial_mm,
/// dx_p4_p1_eq4_mm, dec_x_mm` — `dec_mm` in the solver's sign (axis turned
/// by +90°, −x of the eye), the eq. 4 proxy applied to it as the study's
/// coefficients are printed, and `dec_x_mm` the same decentration along the
/// eye's +x (the optics' convention, what `purkinje-trace` reads).
pub fn lens_pose_csv(pose: &[LensPose]) -> String {
    let mut s = String::from("t_s,dec_mm,tilt_deg,axial_mm,dx_p4_p1_eq4_mm,dec_x_mm\n");
    for l in pose {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            l.t_s,
            l.dec_mm,
            l.tilt_deg,
            l.axial_mm,
            eq4_dx_p4_p1_mm(l.tilt_deg, l.dec_mm),
            l.dec_plus_x_mm()
        );
    }
    s
}

/// Writes the CSV files of a run.
pub fn write_csvs(dir: &Path, out: &FsiOutput, forces: &[ForceHistory]) -> Result<()> {
    write(dir.join("lens_pose.csv"), &lens_pose_csv(&out.lens_pose))?;
    let mut s = String::from("t_s,probe,u_x_m,u_y_m,v_x_m_s,v_y_m_s\n");
    for p in &out.probes {
        for x in &p.samples {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                x.t_s, p.name, x.u_m[0], x.u_m[1], x.v_m_s[0], x.v_m_s[1]
            );
        }
    }
    write(dir.join("probes.csv"), &s)?;
    if !forces.is_empty() {
        let mut s = String::from("t_s,boundary,drag_n_per_m,lift_n_per_m\n");
        for f in forces {
            for x in &f.samples {
                let _ = writeln!(
                    s,
                    "{},{},{},{}",
                    x.t_s, f.boundary, x.drag_n_per_m, x.lift_n_per_m
                );
            }
        }
        write(dir.join("forces.csv"), &s)?;
    }
    if let Some(first) = out.energy.first() {
        // one column per flow of the run (the core flows, then the terms')
        let mut s = String::from("t_s,kinetic_j,elastic_j");
        for f in &first.flows {
            let _ = write!(s, ",{}", f.name);
        }
        s.push_str(",residual_j\n");
        for e in &out.energy {
            let _ = write!(s, "{},{},{}", e.t_s, e.kinetic_j, e.elastic_j);
            for f in &e.flows {
                let _ = write!(s, ",{}", f.work_j);
            }
            let _ = writeln!(s, ",{}", e.residual_j);
        }
        write(dir.join("energy.csv"), &s)?;
    }
    Ok(())
}

/// The run's part of `summary.json`: mesh and dof counts, steps and
/// factorisations, `timings_s`, `energy` (budget closure and the summed
/// terms; transient runs only), `peak` values (|v| and the solids' |u| over
/// the stored frames; lens pose),
/// `forces.<name>.drag_n_per_m` / `lift_n_per_m` **at the end** of the run
/// (or of the steady solution) plus `…_mean_n_per_m` over the second half
/// of the samples, and `probes.<name>` end values.
pub fn summarise(
    summary: &mut Map<String, Value>,
    mesh: &TriMesh,
    out: &FsiOutput,
    forces: &[ForceHistory],
    series: &VtuSeries,
) {
    let st = &out.stats;
    summary.insert("mesh_triangles".into(), mesh.triangles.len().into());
    summary.insert("mesh_vertices".into(), mesh.nodes.len().into());
    summary.insert("unknowns".into(), st.n_unknowns.into());
    summary.insert("velocity_dofs".into(), st.n_velocity_dofs.into());
    summary.insert("pressure_dofs".into(), st.n_pressure_dofs.into());
    summary.insert("steps".into(), st.steps.into());
    summary.insert("factorisations".into(), st.factorisations.into());
    if st.newton_corrections > 0 {
        summary.insert(
            "geometric_nonlinearity".into(),
            json!({
                "newton_corrections": st.newton_corrections,
                "tangent_factorisations": st.tangent_factorisations,
                "corrections_per_step": st.newton_corrections as f64 / st.steps.max(1) as f64,
            }),
        );
    }
    summary.insert(
        "timings_s".into(),
        json!({ "assemble": st.assemble_s, "factor": st.factor_s, "steps": st.step_s, "solver_total": st.total_s }),
    );
    if let Some(last) = out.energy.last() {
        let mut energy = Map::new();
        energy.insert("closure_rel".into(), out.energy_closure().into());
        energy.insert("final_kinetic_j".into(), last.kinetic_j.into());
        energy.insert("final_elastic_j".into(), last.elastic_j.into());
        // summed flows; the two dissipations keep their earlier names
        for f in &last.flows {
            let total: f64 = out.energy.iter().map(|e| e.flow_j(&f.name)).sum();
            let key = match f.name.as_ref() {
                "viscous_j" => "dissipated_viscous_j".to_string(),
                "damping_j" => "dissipated_damping_j".to_string(),
                other => other.to_string(),
            };
            energy.insert(key, total.into());
        }
        summary.insert("energy".into(), Value::Object(energy));
    }
    let mut peak = Map::new();
    peak.insert("speed_m_s".into(), series.peak_speed_m_s.into());
    peak.insert(
        "solid_displacement_m".into(),
        series.peak_displacement_m.into(),
    );
    if let Some(p) = out
        .lens_pose
        .iter()
        .max_by(|a, b| a.dec_mm.abs().total_cmp(&b.dec_mm.abs()))
    {
        peak.insert(
            "lens_dec".into(),
            json!({ "t_s": p.t_s, "dec_mm": p.dec_mm, "tilt_deg": p.tilt_deg }),
        );
    }
    if let Some(p) = out
        .lens_pose
        .iter()
        .max_by(|a, b| a.tilt_deg.abs().total_cmp(&b.tilt_deg.abs()))
    {
        peak.insert(
            "lens_tilt".into(),
            json!({ "t_s": p.t_s, "dec_mm": p.dec_mm, "tilt_deg": p.tilt_deg }),
        );
    }
    if let Some(m) = out.lens_pose.iter().min_by(|a, b| {
        eq4_dx_p4_p1_mm(a.tilt_deg, a.dec_mm).total_cmp(&eq4_dx_p4_p1_mm(b.tilt_deg, b.dec_mm))
    }) {
        peak.insert(
            "eq4_min_dx_p4_p1".into(),
            json!({ "t_s": m.t_s, "dx_mm": eq4_dx_p4_p1_mm(m.tilt_deg, m.dec_mm), "dec_mm": m.dec_mm, "tilt_deg": m.tilt_deg }),
        );
    }
    summary.insert("peak".into(), peak.into());
    if !forces.is_empty() {
        let mut fm = Map::new();
        for f in forces {
            let Some(l) = f.samples.last() else { continue };
            let half = &f.samples[f.samples.len() / 2..];
            let mean = |g: fn(&overshoot_core::fsi::output::ForceSample) -> f64| {
                half.iter().map(g).sum::<f64>() / half.len() as f64
            };
            fm.insert(
                f.boundary.clone(),
                json!({
                    "drag_n_per_m": l.drag_n_per_m,
                    "lift_n_per_m": l.lift_n_per_m,
                    "drag_mean_n_per_m": mean(|s| s.drag_n_per_m),
                    "lift_mean_n_per_m": mean(|s| s.lift_n_per_m),
                    "t_s": l.t_s,
                }),
            );
        }
        summary.insert(
            "forces_note".into(),
            "drag/lift_n_per_m at the end of the run (steady: the solution); *_mean_* over the second half of the samples".into(),
        );
        summary.insert("forces".into(), fm.into());
    }
    let mut pm = Map::new();
    for p in &out.probes {
        if let Some(s) = p.samples.last() {
            pm.insert(
                p.name.clone(),
                json!({ "t_s": s.t_s, "u_x_m": s.u_m[0], "u_y_m": s.u_m[1], "v_x_m_s": s.v_m_s[0], "v_y_m_s": s.v_m_s[1] }),
            );
        }
    }
    if !pm.is_empty() {
        summary.insert("probes".into(), pm.into());
    }
}
