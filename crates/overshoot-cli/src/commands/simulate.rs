//! `overshoot-cli simulate <case> --out DIR`: run the FSI solver and write
//! `lens_pose.csv` (t_s, dec_mm, tilt_deg), `probes.csv`, `forces.csv`,
//! `energy.csv`, `summary.json` and a ParaView series (`fields.pvd` +
//! `fields_NNNNN.vtu`).
//!
//! Cases: the verification benchmarks `spin-up`, `turek-hron-cfd1`,
//! `turek-hron-cfd2` (steady Newton), `turek-hron-fsi1`, and `toy-eye`
//! (a disc eye with a solid lens, for smoke runs); any other argument is a
//! scene file, meshed with `--preset` by the built-in eye mesher and mapped
//! by `fsi::from_scene`. `lens_pose.csv` also carries the study's eq. 4
//! proxy `dx_p4_p1_eq4_mm = −0.000112 + 0.01977·tilt − 1.097·dec`.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use overshoot_core::fsi::benchmarks::{channel_mesh, eye_checks, spin_up, turek_hron};
use overshoot_core::fsi::{FsiOutput, FsiSolver, RunControl, vtk};
use overshoot_core::mesh::TriMesh;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    Coarse,
    Paper,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Benchmark name (spin-up, turek-hron-cfd1, turek-hron-cfd2,
    /// turek-hron-fsi1, toy-eye) or a scene file.
    pub case: String,
    /// Mesh preset.
    #[arg(long, value_enum, default_value = "coarse")]
    pub preset: Preset,
    /// Output directory (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Override the end time (s).
    #[arg(long)]
    pub end_s: Option<f64>,
    /// Override the time step (s).
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Override explicit convection ρ(v·∇)v: `--convection true|false`.
    #[arg(long)]
    pub convection: Option<bool>,
    /// Write only every N-th field frame to the ParaView series (0 = none).
    #[arg(long, default_value_t = 1)]
    pub vtu_every: usize,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

struct Bar {
    last: std::cell::Cell<f64>,
}

impl RunControl for Bar {
    fn progress(&self, fraction: f64, t_s: f64) {
        if fraction - self.last.get() >= 0.01 || fraction >= 1.0 {
            self.last.set(fraction);
            let n = (fraction * 40.0).round() as usize;
            eprint!(
                "\r[{}{}] {:5.1}%  t = {t_s:.5} s",
                "#".repeat(n),
                " ".repeat(40 - n),
                100.0 * fraction
            );
            if fraction >= 1.0 {
                eprintln!();
            }
            let _ = std::io::stderr().flush();
        }
    }
}

fn write(path: PathBuf, text: &str) -> Result<()> {
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

pub fn run(args: SimulateArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let fine = args.preset == Preset::Paper;
    let clock = Instant::now();
    let mut summary = serde_json::Map::new();
    summary.insert("case".into(), args.case.clone().into());
    summary.insert(
        "preset".into(),
        format!("{:?}", args.preset).to_lowercase().into(),
    );
    let (mesh, mut params, space) = match args.case.as_str() {
        "turek-hron-cfd1" | "turek-hron-cfd2" => {
            let mean = if args.case.ends_with('1') { 0.2 } else { 1.0 };
            let res = if fine {
                channel_mesh::ChannelResolution::cfd()
            } else {
                channel_mesh::ChannelResolution::level(0)
            };
            let (d, l, n) = turek_hron::steady_cfd_with(mean, res)?;
            summary.insert("unknowns".into(), n.into());
            summary.insert(
                "forces".into(),
                serde_json::json!({ "cylinder+bar": { "drag_n_per_m": d, "lift_n_per_m": l } }),
            );
            summary.insert("wall_s".into(), clock.elapsed().as_secs_f64().into());
            write(
                args.out.join("forces.csv"),
                &format!("t_s,boundary,drag_n_per_m,lift_n_per_m\ninf,cylinder+bar,{d},{l}\n"),
            )?;
            return finish(&args, summary);
        }
        "turek-hron-fsi1" => {
            let res = if fine {
                channel_mesh::ChannelResolution::cfd()
            } else {
                channel_mesh::ChannelResolution::level(0)
            };
            let mesh = channel_mesh::channel_mesh(res, true).map_err(anyhow::Error::msg)?;
            let mut p = turek_hron::channel_params(0.2, true);
            p.time.theta = 0.6;
            p.time.end_s = 12.0;
            p.time.output_interval_s = 0.1;
            p.probes = vec![overshoot_core::fsi::params::Probe {
                name: "A".into(),
                position_m: [0.6 - 1e-7, 0.2],
            }];
            let s = turek_hron::curved_space(&mesh);
            (mesh, p, Some(s))
        }
        "spin-up" => {
            let (m, p) = spin_up::case(if fine { 32 } else { 16 }, 5e-4, 0.1);
            (m, p, None)
        }
        "toy-eye" => {
            let m = eye_checks::toy_eye_mesh(if fine { 40 } else { 16 });
            let mut p = eye_checks::toy_eye_params(
                eye_checks::lens_material(),
                overshoot_core::fsi::RotationProfile::default(),
                0.33,
                0.5,
            );
            p.damping = Some(eye_checks::lens_damping());
            (m, p, None)
        }
        path => {
            let path = std::path::Path::new(path);
            if !path.exists() {
                bail!(
                    "unknown case `{}`: expected spin-up, turek-hron-cfd1, turek-hron-cfd2, turek-hron-fsi1, toy-eye or a scene file",
                    path.display()
                );
            }
            let scene = overshoot_core::scene::Scene::load(path)?;
            let preset = if fine {
                overshoot_core::scene::MeshPreset::Paper
            } else {
                overshoot_core::scene::MeshPreset::Coarse
            };
            let mesh = overshoot_core::mesh::generate_eye_mesh(
                &scene,
                preset,
                &overshoot_core::progress::Progress::none(),
            )?;
            let geometry = overshoot_core::geometry::EyeGeometry::from_scene(&scene)?;
            let p = overshoot_core::fsi::from_scene::params_from_scene(
                &scene,
                &mesh,
                &geometry,
                path.parent(),
            )?;
            (mesh, p, None)
        }
    };
    if let Some(e) = args.end_s {
        params.time.end_s = e;
    }
    if let Some(d) = args.dt_s {
        params.time.dt_s = d;
    }
    if let Some(c) = args.convection {
        params.convection = c;
    }
    let mut solver = match space {
        Some(s) => FsiSolver::with_space(&mesh, params, s)?,
        None => FsiSolver::new(&mesh, params)?,
    };
    let mut pvd = Vec::new();
    let mut frame_no = 0usize;
    let mut io_err: Option<anyhow::Error> = None;
    let out_dir = args.out.clone();
    let every = args.vtu_every;
    let out = {
        let mut sink = |f: &overshoot_core::fsi::FieldFrame| {
            if every > 0 && frame_no % every == 0 && io_err.is_none() {
                let name = format!("fields_{frame_no:05}.vtu");
                if let Err(e) = write(out_dir.join(&name), &vtk::vtu_string(&mesh, f)) {
                    io_err = Some(e);
                }
                pvd.push((f.t_s, name));
            }
            frame_no += 1;
        };
        solver.run(
            &Bar {
                last: std::cell::Cell::new(-1.0),
            },
            &mut sink,
        )?
    };
    if let Some(e) = io_err {
        return Err(e);
    }
    write(args.out.join("fields.pvd"), &vtk::pvd_string(&pvd))?;
    write_outputs(&args, &mesh, &out, &mut summary)?;
    summary.insert("wall_s".into(), clock.elapsed().as_secs_f64().into());
    finish(&args, summary)
}

fn write_outputs(
    args: &SimulateArgs,
    mesh: &TriMesh,
    out: &FsiOutput,
    summary: &mut serde_json::Map<String, serde_json::Value>,
) -> Result<()> {
    // eq. 4 of the study: first optical proxy of P4 − P1 (mm)
    let eq4 = |tilt_deg: f64, dec_mm: f64| -0.000112 + 0.01977 * tilt_deg - 1.097 * dec_mm;
    let mut s = String::from("t_s,dec_mm,tilt_deg,axial_mm,dx_p4_p1_eq4_mm\n");
    for l in &out.lens_pose {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            l.t_s,
            l.dec_mm,
            l.tilt_deg,
            l.axial_mm,
            eq4(l.tilt_deg, l.dec_mm)
        );
    }
    if let Some(m) = out
        .lens_pose
        .iter()
        .min_by(|a, b| eq4(a.tilt_deg, a.dec_mm).total_cmp(&eq4(b.tilt_deg, b.dec_mm)))
    {
        summary.insert(
            "eq4_min_dx_p4_p1".into(),
            serde_json::json!({ "t_s": m.t_s, "dx_mm": eq4(m.tilt_deg, m.dec_mm), "dec_mm": m.dec_mm, "tilt_deg": m.tilt_deg }),
        );
    }
    write(args.out.join("lens_pose.csv"), &s)?;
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
    write(args.out.join("probes.csv"), &s)?;
    let mut forces = serde_json::Map::new();
    if !out.forces.is_empty() {
        let mut s = String::from("t_s,boundary,drag_n_per_m,lift_n_per_m\n");
        for f in &out.forces {
            for x in &f.samples {
                let _ = writeln!(
                    s,
                    "{},{},{},{}",
                    x.t_s, f.boundary, x.drag_n_per_m, x.lift_n_per_m
                );
            }
            if let Some(l) = f.samples.last() {
                forces.insert(f.boundary.clone(), serde_json::json!({ "drag_n_per_m": l.drag_n_per_m, "lift_n_per_m": l.lift_n_per_m }));
            }
        }
        write(args.out.join("forces.csv"), &s)?;
    }
    let mut s = String::from(
        "t_s,kinetic_j,elastic_j,viscous_j,damping_j,body_work_j,wall_work_j,convection_j,residual_j\n",
    );
    for e in &out.energy {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            e.t_s,
            e.kinetic_j,
            e.elastic_j,
            e.viscous_j,
            e.damping_j,
            e.body_work_j,
            e.wall_work_j,
            e.convection_j,
            e.residual_j
        );
    }
    write(args.out.join("energy.csv"), &s)?;
    let peak = out
        .lens_pose
        .iter()
        .max_by(|a, b| a.dec_mm.abs().total_cmp(&b.dec_mm.abs()))
        .copied()
        .unwrap_or_default();
    let st = &out.stats;
    summary.insert("mesh_triangles".into(), mesh.triangles.len().into());
    summary.insert("unknowns".into(), st.n_unknowns.into());
    summary.insert("steps".into(), st.steps.into());
    summary.insert("factorisations".into(), st.factorisations.into());
    summary.insert(
        "timings_s".into(),
        serde_json::json!({ "assemble": st.assemble_s, "factor": st.factor_s, "steps": st.step_s }),
    );
    summary.insert(
        "energy".into(),
        serde_json::json!({
            "closure_rel": out.energy_closure(),
            "dissipated_viscous_j": out.energy.iter().map(|e| e.viscous_j).sum::<f64>(),
            "dissipated_damping_j": out.energy.iter().map(|e| e.damping_j).sum::<f64>(),
            "body_work_j": out.energy.iter().map(|e| e.body_work_j).sum::<f64>(),
        }),
    );
    summary.insert(
        "peak_lens".into(),
        serde_json::json!({ "t_s": peak.t_s, "dec_mm": peak.dec_mm, "tilt_deg": peak.tilt_deg }),
    );
    if !forces.is_empty() {
        summary.insert("forces".into(), forces.into());
    }
    if let Some(p) = out.probes.first().and_then(|p| p.samples.last()) {
        summary.insert("first_probe_final_u_m".into(), serde_json::json!(p.u_m));
    }
    Ok(())
}

fn finish(args: &SimulateArgs, summary: serde_json::Map<String, serde_json::Value>) -> Result<()> {
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(summary))?;
    write(args.out.join("summary.json"), &text)?;
    if args.json {
        println!("{text}");
    } else {
        println!("wrote {}", args.out.display());
        println!("{text}");
    }
    Ok(())
}
