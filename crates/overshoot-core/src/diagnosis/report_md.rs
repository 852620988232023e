//! # The diagnosis's report files: `report.md` and its plots
//!
//! One set of files for the CLI's `diagnose --out DIR` and the app's
//! Export: `traces.png` (data, the baseline fit in grey-blue and the
//! verdict's or best candidate's fit in orange, their residuals below),
//! `where.png` (the residual's standardised excess per phase, red =
//! significant), `report.md` and `diagnosis.json`. The caller writes them
//! in one atomic set ([`crate::atomic_io::write_all_atomic`]).

use super::Diagnosis;
use crate::plot_png::{bars_png, traces_png};

/// A report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Plot(#[from] crate::plot_png::PlotError),
    #[error("diagnosis.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// The report's files, by name, in the order they are best written
/// (`diagnosis.json` last): the diagnosis `d` of the recording `target`
/// against the scene `scene` (as the user named them).
pub fn diagnosis_files(
    d: &Diagnosis,
    target: &str,
    scene: &str,
) -> Result<Vec<(&'static str, Vec<u8>)>, ReportError> {
    let tr = &d.traces;
    let traces = traces_png(
        &tr.tau_s,
        &tr.data_mm,
        &tr.sigma_mm,
        &[
            (&tr.baseline_mm, [90, 120, 200]),
            (&tr.best_mm, [230, 120, 20]),
        ],
    )?;
    let bars: Vec<(String, f64, bool)> = d
        .where_
        .iter()
        .map(|w| (w.phase.name().to_string(), w.z, w.significant))
        .collect();
    Ok(vec![
        ("traces.png", traces),
        ("where.png", bars_png(&bars)?),
        ("report.md", report_md(d, target, scene).into_bytes()),
        (
            "diagnosis.json",
            serde_json::to_string_pretty(d)?.into_bytes(),
        ),
    ])
}

/// `report.md` of the diagnosis `d` of the recording `target` against the
/// scene `scene` (as the user named them).
pub fn report_md(d: &Diagnosis, target: &str, scene: &str) -> String {
    let mut s = format!(
        "# Diagnosis of {} against {}\n\n**Verdict: `{}`** (confidence {:.2}) — {}\n\n",
        target, scene, d.verdict.effect, d.verdict.confidence, d.verdict.reason
    );
    for (k, p) in &d.verdict.params {
        s += &format!(
            "- `{k}` = {:.6e} {} (95 % [{:.4e}, {:.4e}])\n",
            p.value, p.unit, p.ci95[0], p.ci95[1]
        );
    }
    s += &format!(
        "\n{} samples ({} of them on the P1 channel); measured Δx noise = {:.2} × the detector's σ; baseline χ² {:.1} (in noise units), Δx gap {:.2} µm.\n\n",
        d.n_data, d.n_p1, d.noise_scale, d.baseline.chi2, d.baseline.gap_after_um
    );
    s += "## Where (baseline residual by phase)\n\n![where](where.png)\n\n| phase | channel | from (ms) | to (ms) | n | RMS (µm) | z | p | significant |\n|---|---|---:|---:|---:|---:|---:|---:|---|\n";
    for w in &d.where_ {
        s += &format!(
            "| {} | {} | {:.1} | {:.1} | {} | {:.2} | {:.1} | {:.2e} | {} |\n",
            w.phase.name(),
            w.channel,
            1e3 * w.from_s,
            1e3 * w.to_s,
            w.n,
            w.rms_um,
            w.z,
            w.p_value,
            if w.significant { "**yes**" } else { "no" }
        );
    }
    s += &features_md(d);
    s += "\n## Which (candidates ranked by ΔBIC)\n\n![traces](traces.png)\n\n| effect | model | ΔBIC | χ² | gap before → after (µm) | shrink | phases improved | Ljung–Box p | consistent with noise |\n|---|---|---:|---:|---|---:|---|---:|---|\n";
    for c in &d.ranking {
        s += &format!(
            "| `{}` | {} | {:.1} | {:.1} | {:.2} → {:.2} | {:.0} % | {} | {} | {} |\n",
            c.effect,
            c.engine,
            c.delta_bic,
            c.chi2,
            c.gap_before_um,
            c.gap_after_um,
            c.shrink_pct,
            c.phases_improved.join(", "),
            c.whiteness
                .map_or("—".into(), |w| format!("{:.2e}", w.p_value)),
            if c.consistent_with_noise { "yes" } else { "no" }
        );
    }
    if !d.untested.is_empty() {
        s += "\nNot tested:\n\n";
        for u in &d.untested {
            s += &format!("- `{}`: {}\n", u.effect, u.reason);
        }
    }
    s += "\n## How much\n\n";
    match &d.held_out {
        Some(h) => {
            s += &format!(
                "Held-out recordings: {} — median gap {:.2} µm before, {:.2} µm after.\n",
                h.recordings, h.gap_before_um, h.gap_after_um
            )
        }
        None => s += "No held-out recordings were given (`--held-out`).\n",
    }
    s += &format!(
        "\n{} model evaluations, {:.1} s (fast model build {:.1} s, dimension {}).\n",
        d.evaluations, d.wall_s, d.fast_build.total_s, d.fast_build.dimension
    );
    match &d.baseline_mapping {
        Some(m) => {
            s += &format!(
                "Every fast-model hypothesis was fitted on the fast model corrected by one full FE run at the baseline ({:.1} s; peak full − fast difference {:.2} µm of decentration, {:.4}° of tilt; the baseline's χ² {:.1} on the fast model, {:.1} corrected).\n",
                m.full_run_s,
                m.peak_defect_dec_um,
                m.peak_defect_tilt_deg,
                m.chi2_fast,
                m.chi2_corrected
            )
        }
        None => s += "The fast model was not corrected by the full model (`--no-space-mapping`).\n",
    }
    if let Some(f) = &d.full_screening {
        s += &format!(
            "Full-model screening ({}): {} full FE runs, {:.1} s of the total.\n",
            f.terms.join(", "),
            f.runs,
            f.wall_s
        );
    }
    s
}

/// The feature table of the report: the baseline's misfit by feature and
/// each feature's error after the verdict's (or the best) hypothesis.
fn features_md(d: &Diagnosis) -> String {
    if d.where_features.is_empty() {
        return "\n(No feature table: the features could not be computed on the recording or the model.)\n".into();
    }
    let after = d
        .ranking
        .iter()
        .find(|c| c.effect == d.verdict.effect)
        .or(d.ranking.first());
    let show = |v: Option<f64>, unit: &str| match (v, unit) {
        (None, _) => "—".to_string(),
        (Some(v), "mm") => format!("{:.2} µm", 1e3 * v),
        (Some(v), "s") => format!("{:.2} ms", 1e3 * v),
        (Some(v), "Hz") => format!("{v:.1} Hz"),
        (Some(v), _) => format!("{v:.3}"),
    };
    let mut s = format!(
        "\n## Where, by feature (baseline; σ from a bootstrap of the model trace)\n\n| feature | recorded | baseline | σ | z | significant | z after `{}` |\n|---|---:|---:|---:|---:|---|---:|\n",
        after.map_or("—", |c| c.effect.as_str())
    );
    for f in &d.where_features {
        let z_after = after
            .and_then(|c| c.features.iter().find(|g| g.feature == f.feature))
            .and_then(|g| g.z)
            .map_or("—".into(), |z| format!("{z:.1}"));
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            f.feature,
            show(f.recorded, f.unit),
            show(f.model, f.unit),
            show(f.sigma, f.unit),
            f.z.map_or("—".into(), |z| format!("{z:.1}")),
            if f.significant { "**yes**" } else { "no" },
            z_after
        );
    }
    s
}
