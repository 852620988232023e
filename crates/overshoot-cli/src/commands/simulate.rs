//! `overshoot-cli simulate <scene-or-case.toml> [--preset coarse|paper] --out DIR`:
//! run the FSI solver and write the files of [`super::simulate_output`]
//! (`lens_pose.csv`, `probes.csv`, `forces.csv`, `energy.csv`,
//! `summary.json`, `fields.pvd` + `fields_NNNNN.vtu`).
//!
//! The argument is either an eye **scene** (meshed with `--preset` by the
//! built-in eye mesher and mapped by `fsi::from_scene`) or a **case file**
//! (`case`, e.g. `scenes/benchmarks/*.toml`; the mesh is in the file,
//! `--preset` does not apply). Case files with `[[references]]` also print
//! each result beside its published value; `--check` makes a result outside
//! its tolerance an error (exit code 1).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use overshoot_core::case::{Case, SolveMode, is_case_file, run_case};
use overshoot_core::fsi::RunControl;
use serde_json::{Map, Value};

use super::simulate_output::{VtuSeries, summarise, write, write_csvs};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    Coarse,
    Paper,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// A scene file (eye) or an FSI case file (e.g. scenes/benchmarks/turek_hron_cfd1.toml).
    pub case: PathBuf,
    /// Mesh preset of a scene (case files carry their own mesh).
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Output directory (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Override the end time (s) of a transient run.
    #[arg(long)]
    pub end_s: Option<f64>,
    /// Override the time step (s) of a transient run.
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Override explicit convection ρ(v·∇)v: `--convection true|false`.
    #[arg(long)]
    pub convection: Option<bool>,
    /// Write only every N-th field frame to the ParaView series (0 = none).
    #[arg(long, default_value_t = 1)]
    pub vtu_every: usize,
    /// Scenes: run the reduced-order model (`overshoot_core::fsi::reduced`)
    /// with N Krylov states per sequence instead of the full solver — a
    /// fast preview of linear runs (convection and geometric nonlinearity
    /// off; the fluid pressure in its frames reads 0). 24 states kept the
    /// porcine lens-pose history within 1–2 % of the full run (BENCHMARKS.md).
    #[arg(long)]
    pub reduced_states: Option<usize>,
    /// Fail (exit 1) when a result is outside its reference tolerance.
    #[arg(long)]
    pub check: bool,
    /// Print only the summary JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Text progress bar on stderr.
struct Bar {
    last: std::cell::Cell<f64>,
}

impl Bar {
    fn new() -> Self {
        Self {
            last: std::cell::Cell::new(-1.0),
        }
    }
}

impl Bar {
    /// Ends a half-drawn bar so an error message starts on its own line.
    fn end_line(&self) {
        let last = self.last.get();
        if (0.0..1.0).contains(&last) {
            eprintln!();
        }
    }
}

impl RunControl for Bar {
    fn progress(&self, fraction: f64, t_s: f64) {
        if fraction - self.last.get() >= 0.01 || (fraction >= 1.0 && self.last.get() < 1.0) {
            self.last.set(fraction);
            let n = (fraction.clamp(0.0, 1.0) * 40.0).round() as usize;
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

pub fn run(args: SimulateArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let clock = Instant::now();
    let mut summary = Map::new();
    summary.insert("input".into(), args.case.display().to_string().into());
    let bar = Bar::new();
    let result = if is_case_file(&text) {
        if args.reduced_states.is_some() {
            bail!(
                "--reduced-states applies to eye scenes only; {} is an FSI case file",
                args.case.display()
            );
        }
        run_case_file(&args, &bar, &mut summary)
    } else {
        run_scene(&args, &bar, &mut summary).map(|()| 0)
    };
    let failed = result.inspect_err(|_| bar.end_line())?;
    summary.insert("wall_s".into(), clock.elapsed().as_secs_f64().into());
    let text = serde_json::to_string_pretty(&Value::Object(summary))?;
    write(args.out.join("summary.json"), &text)?;
    if args.json {
        println!("{text}");
    } else {
        println!("wrote {}", args.out.display());
    }
    if args.check && failed > 0 {
        bail!("{failed} result(s) outside their reference tolerance");
    }
    Ok(())
}

/// Runs a case file; returns the number of references not met.
fn run_case_file(
    args: &SimulateArgs,
    bar: &Bar,
    summary: &mut Map<String, Value>,
) -> Result<usize> {
    if args.preset.is_some() {
        eprintln!("note: --preset applies to scenes; a case file carries its own mesh");
    }
    let mut case = Case::load(&args.case)?;
    let transient = case.mode == SolveMode::Transient;
    let overrides = [args.end_s, args.dt_s].iter().any(Option::is_some);
    if overrides && !transient {
        bail!(
            "{}: --end-s/--dt-s apply to transient cases; this case is steady ([time] mode)",
            args.case.display()
        );
    }
    if let Some(e) = args.end_s {
        case.params.time.end_s = e;
    }
    if let Some(d) = args.dt_s {
        case.params.time.dt_s = d;
    }
    if let Some(c) = args.convection {
        case.params.convection = c;
    }
    case.params
        .validate_for_mesh(&case.mesh)
        .with_context(|| format!("{}: after the command-line overrides", args.case.display()))?;
    summary.insert("kind".into(), "case".into());
    summary.insert("name".into(), case.name.clone().into());
    summary.insert(
        "mode".into(),
        match case.mode {
            SolveMode::Transient => "transient",
            SolveMode::Steady { .. } => "steady",
            SolveMode::SteadyFsi(_) => "steady_fsi",
        }
        .into(),
    );
    let mut series = VtuSeries::new(&args.out, &case.mesh, &case.params, args.vtu_every);
    let run = run_case(&case, bar, &mut |f| series.push(f))?;
    write_csvs(&args.out, &run.output, &run.group_forces)?;
    summarise(summary, &case.mesh, &run.output, &run.group_forces, &series);
    summary.insert("vtu_files".into(), series.finish()?.into());
    if let Some(s) = &run.steady {
        summary.insert("steady".into(), serde_json::to_value(s)?);
    }
    summary.insert("references".into(), serde_json::to_value(&run.references)?);
    let mut failed = 0;
    for c in &run.references {
        if !args.json {
            println!("{c}");
        }
        failed += usize::from(!c.within_tolerance);
    }
    Ok(failed)
}

/// Runs an eye scene meshed with `--preset` through the forward model.
fn run_scene(args: &SimulateArgs, bar: &Bar, summary: &mut Map<String, Value>) -> Result<()> {
    use overshoot_core::model::{ForwardOverrides, ForwardRequest, ModelKind, run_forward};
    use overshoot_core::scene::{MeshPreset, Scene};
    let path: &Path = &args.case;
    let preset = args.preset.unwrap_or(Preset::Coarse);
    let scene = Scene::load(path)?;
    let request = ForwardRequest {
        scene,
        scene_dir: path.parent().map(Path::to_path_buf),
        mesh: None,
        overrides: ForwardOverrides {
            preset: Some(match preset {
                Preset::Coarse => MeshPreset::Coarse,
                Preset::Paper => MeshPreset::Paper,
            }),
            end_s: args.end_s,
            dt_s: args.dt_s,
            convection: args.convection,
            rotation: None,
        },
        model: match args.reduced_states {
            None => ModelKind::Full,
            Some(states_per_sequence) => ModelKind::Reduced {
                states_per_sequence,
            },
        },
    };
    // the mesh and parameters first, so the ParaView series can start
    let mesh = overshoot_core::model::run::mesh_for(
        &request,
        &overshoot_core::progress::Progress::none(),
    )?;
    let (params, _, _) = overshoot_core::model::run::params_for(&request, &mesh)?;
    let request = ForwardRequest {
        mesh: Some(mesh.clone()),
        ..request
    };
    summary.insert("kind".into(), "scene".into());
    summary.insert("preset".into(), format!("{preset:?}").to_lowercase().into());
    let mut series = VtuSeries::new(&args.out, &mesh, &params, args.vtu_every);
    let run = run_forward(&request, bar, &mut |f| series.push(f))?;
    run.completed()?;
    let out = run.output;
    if let Some(states) = args.reduced_states {
        summary.insert(
            "reduced_model".into(),
            serde_json::json!({
                "states_per_sequence": states,
                "dimension": out.stats.reduced_dimension,
                "basis_s": out.stats.basis_s,
                "fluid_pressure": "not reconstructed: 0 in the field frames",
            }),
        );
    }
    write_csvs(&args.out, &out, &out.forces)?;
    summarise(summary, &mesh, &out, &out.forces, &series);
    summary.insert("vtu_files".into(), series.finish()?.into());
    Ok(())
}
