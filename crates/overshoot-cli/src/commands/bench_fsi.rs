//! `overshoot-cli bench fsi` (dispatched from `bench.rs`): speed figures of the FSI solver — assembly,
//! symbolic+numeric factorisation, numeric refactorisation and per-step
//! times (medians of `--repeats`), unknowns, at three mesh sizes of the toy
//! eye (disc eye with a solid lens, the paper's rotation) to show cost growth.
//! Printed as a table, or as JSON with `--json`. No thresholds: figures only.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use overshoot_core::fem::SparseLu;
use overshoot_core::fsi::benchmarks::eye_checks;
use overshoot_core::fsi::{FsiSolver, RotationProfile};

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
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

pub fn run(args: BenchFsiArgs) -> Result<()> {
    let BenchFsiArgs {
        repeats,
        steps,
        rings,
        json,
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
        let mut fac = Vec::new();
        let mut refac = Vec::new();
        for _ in 0..repeats.max(1) {
            let c = Instant::now();
            let mut lu = SparseLu::factor(&a)?;
            fac.push(c.elapsed().as_secs_f64());
            let c = Instant::now();
            lu.refactor(&a)?;
            refac.push(c.elapsed().as_secs_f64());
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
            "step_median_s": median(st),
        });
        if !json {
            println!(
                "rings {:3}  triangles {:7}  unknowns {:8}  setup {:8.4} s  factor {:8.4} s  refactor {:8.4} s  step {:8.5} s",
                n,
                mesh.triangles.len(),
                solver.ops.n(),
                setup_s,
                row["factor_median_s"].as_f64().unwrap_or(0.0),
                row["refactor_median_s"].as_f64().unwrap_or(0.0),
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
