//! `overshoot-cli bench fsi` (dispatched from `bench.rs`): speed figures of the FSI solver — assembly,
//! symbolic+numeric factorisation, numeric refactorisation and per-step
//! times (medians of `--repeats`), unknowns, at three mesh sizes of the toy
//! eye (disc eye with a solid lens, the paper's rotation) to show cost growth.
//! Printed as a table, or as JSON with `--json`. No thresholds: figures only.
//! With `--porcine coarse|paper`: full runs of the porcine scene instead
//! (see `bench_fsi_porcine`).

use std::time::Instant;

use std::path::PathBuf;

use super::fsi_porcine::{PorcinePreset, PorcineSweep};
use super::median;
use anyhow::Result;
use clap::Args;
use overshoot_core::fem::{LinearSolverKind, SparseLdlt, SparseLu};
use overshoot_core::fsi::{FsiSolver, RotationProfile};
use overshoot_core::verification::eye_checks;

#[derive(Args)]
pub struct BenchFsiArgs {
    /// Repeats per measurement (median reported).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Steps timed per size.
    #[arg(long, default_value_t = 50)]
    pub steps: usize,
    /// Ring counts of the toy-eye meshes.
    #[arg(long, value_delimiter = ',', default_values_t = vec![12, 24, 48])]
    pub rings: Vec<usize>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead of the toy eye: full porcine runs of `--scene` on this preset.
    #[arg(long, value_enum)]
    pub porcine: Option<PorcinePreset>,
    /// Scene of the porcine mode.
    #[arg(long, default_value = "scenes/porcine_ex_vivo_2024.toml")]
    pub scene: PathBuf,
    /// Porcine mode: zonule Young's moduli to sweep (kPa); default the scene's.
    #[arg(long, value_delimiter = ',')]
    pub zonule_e_kpa: Vec<f64>,
    /// Porcine mode: time steps to sweep (ms); default the scene's.
    #[arg(long, value_delimiter = ',')]
    pub dt_ms: Vec<f64>,
    /// Porcine mode: damping factorisation modes to sweep (`true` = one
    /// factorisation at C_max, `false` = refactorise in the tolerance band);
    /// default the scene's.
    #[arg(long, value_delimiter = ',')]
    pub single_factorisation: Vec<bool>,
    /// Porcine mode: end time (s); default end of rotation + settling.
    #[arg(long)]
    pub end_s: Option<f64>,
    /// Porcine mode: explicit convection on/off; default the scene's.
    #[arg(long)]
    pub convection: Option<bool>,
    /// Porcine mode: write each row's lens_pose.csv under this directory.
    #[arg(long)]
    pub write_pose: Option<PathBuf>,
    /// Porcine mode: sparse factorisations to sweep (`ldlt`, `lu`), run side
    /// by side; default the scene's.
    #[arg(long, value_delimiter = ',', value_enum)]
    pub linear_solver: Vec<LinearSolverArg>,
    /// Porcine mode: a reference `lens_pose.csv` (e.g. written by a small-step
    /// run with `--write-pose`); each row reports its history deviation from it.
    #[arg(long)]
    pub reference_pose: Option<PathBuf>,
    /// Porcine mode: models to sweep — `0` the full finite-element run,
    /// `N > 0` the reduced-order model with N Krylov states per sequence
    /// (`overshoot_core::fsi::reduced`); default `0`.
    #[arg(long, value_delimiter = ',')]
    pub reduced_states: Vec<usize>,
    /// Porcine mode, reduced model: Krylov shifts as multiples of the time
    /// step (`s₀ = 1/(θ·K·Δt)`; 1 = the run's own factorisation), one block
    /// of sequences per shift.
    #[arg(long, value_delimiter = ',', default_values_t = vec![12.0])]
    pub reduced_shift_steps: Vec<f64>,
    /// Porcine mode, reduced model: adapt the shift to the lens ringing read
    /// from a pilot run (`ReducedOptions::adapt_shift`): `true|false`.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub reduced_adapt_shift: bool,
    /// Porcine mode, reduced model: worker threads of the basis build to
    /// sweep (`ReducedOptions::threads`; 0 = automatic) [default: 0].
    #[arg(long, value_delimiter = ',')]
    pub reduced_threads: Vec<usize>,
    /// Porcine mode, reduced model: the damping levels (Pa·s) of the
    /// Krylov sequences (`ReducedOptions::damping_levels_pa_s`); default
    /// C_min … C_max, one level per factor 10.
    #[arg(long, value_delimiter = ',')]
    pub reduced_damping_levels: Vec<f64>,
}

/// `--linear-solver` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LinearSolverArg {
    Ldlt,
    Lu,
}

impl From<LinearSolverArg> for LinearSolverKind {
    fn from(a: LinearSolverArg) -> Self {
        match a {
            LinearSolverArg::Ldlt => LinearSolverKind::Ldlt,
            LinearSolverArg::Lu => LinearSolverKind::Lu,
        }
    }
}

pub fn run(args: BenchFsiArgs) -> Result<()> {
    if let Some(preset) = args.porcine {
        return super::fsi_porcine::run(PorcineSweep {
            preset,
            scene: args.scene,
            repeats: args.repeats,
            zonule_e_kpa: args.zonule_e_kpa,
            dt_ms: args.dt_ms,
            single_factorisation: args.single_factorisation,
            end_s: args.end_s,
            convection: args.convection,
            write_pose: args.write_pose,
            linear_solver: args.linear_solver.into_iter().map(Into::into).collect(),
            reference_pose: args.reference_pose,
            reduced_states: args.reduced_states,
            reduced_shift_steps: args.reduced_shift_steps,
            reduced_adapt_shift: args.reduced_adapt_shift,
            reduced_threads: args.reduced_threads,
            reduced_damping_levels: args.reduced_damping_levels,
            json: args.json,
        });
    }
    let BenchFsiArgs {
        repeats,
        steps,
        rings,
        json,
        ..
    } = args;
    let mut rows = Vec::new();
    for n in rings {
        let mesh = eye_checks::toy_eye_mesh(n);
        let mut params = eye_checks::toy_eye_params(
            eye_checks::lens_material(),
            RotationProfile::default(),
            1.0,
            0.5,
        );
        params.time.dt_s = 1e-4;
        params.damping = Some(eye_checks::lens_damping());
        let c = Instant::now();
        let mut solver = FsiSolver::new(&mesh, params.clone())?;
        let setup_s = c.elapsed().as_secs_f64();
        let a = solver.ops.system_matrix(1e-4, 0.5, 100.0);
        let sym = solver.ops.symmetric_system(1e-4, 0.5, 100.0);
        let mut fac = Vec::new();
        let mut refac = Vec::new();
        let mut fac_ldlt = Vec::new();
        let mut refac_ldlt = Vec::new();
        let mut factor_entries = 0;
        for _ in 0..repeats.max(1) {
            let c = Instant::now();
            let mut lu = SparseLu::factor(&a)?;
            fac.push(c.elapsed().as_secs_f64());
            let c = Instant::now();
            lu.refactor(&a)?;
            refac.push(c.elapsed().as_secs_f64());
            let c = Instant::now();
            let mut ldlt = SparseLdlt::factor(&sym.matrix, sym.pivot_signs.clone())?;
            fac_ldlt.push(c.elapsed().as_secs_f64());
            let c = Instant::now();
            ldlt.refactor(&sym.matrix)?;
            refac_ldlt.push(c.elapsed().as_secs_f64());
            factor_entries = ldlt.factor_nnz();
        }
        let mut st = Vec::new();
        for _ in 0..steps.max(1) {
            let c = Instant::now();
            solver.step()?;
            st.push(c.elapsed().as_secs_f64());
        }
        let row = serde_json::json!({
            "rings": n,
            "triangles": mesh.triangles.len(),
            "unknowns": solver.ops.n(),
            "nnz": a.nnz(),
            "setup_s": setup_s,
            "factor_median_s": median(fac),
            "refactor_median_s": median(refac),
            "ldlt_factor_median_s": median(fac_ldlt),
            "ldlt_refactor_median_s": median(refac_ldlt),
            "ldlt_factor_entries": factor_entries,
            "step_median_s": median(st),
        });
        if !json {
            println!(
                "rings {:3}  triangles {:7}  unknowns {:8}  setup {:8.4} s  LU factor {:8.4} s  refactor {:8.4} s  LDLT factor {:8.4} s  refactor {:8.4} s ({:.2}M entries)  step ({:?}) {:8.5} s",
                n,
                mesh.triangles.len(),
                solver.ops.n(),
                setup_s,
                row["factor_median_s"].as_f64().unwrap_or(0.0),
                row["refactor_median_s"].as_f64().unwrap_or(0.0),
                row["ldlt_factor_median_s"].as_f64().unwrap_or(0.0),
                row["ldlt_refactor_median_s"].as_f64().unwrap_or(0.0),
                factor_entries as f64 * 1e-6,
                solver.params.linear_solver,
                row["step_median_s"].as_f64().unwrap_or(0.0),
            );
        }
        rows.push(row);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(())
}
