//! Screening of the terms the fast model cannot represent (rotation-centre
//! offset, vitreous viscosity, lens thickness, IOP, geometric
//! nonlinearity), on the **full FE model**, in a handful of runs.
//!
//! A full fit of each such term would cost hundreds of full runs. The
//! screening linearises instead, around the baseline's optimum `x̂`
//! (physical values θ̂ and nuisances), and then checks the linear answer
//! with one more full run:
//!
//! ```text
//! p_full0   = full model at θ̂, the term at its neutral value q₀   (1 run)
//! J_term,k  = (full(θ̂, q₀ + δ_k e_k) − p_full0) / δ_k          (1 run per parameter)
//! d_switch  = full(θ̂, switch on) − p_full0                     (a switch term: 1 run)
//! J_base    = the fast model's Jacobian at x̂ over the baseline's
//!             physical parameters and nuisances                (fast evaluations)
//! Δ         = argmin ‖W (y − p̂ − d_switch − [J_base J_term] Δ)‖²  (SVD; W = 1/σ)
//! check     = full(θ̂ + Δ_θ, q₀ + Δ_q) + (p̂ − p_full0)           (1 run)
//! ```
//!
//! `p̂` is the baseline's fast-model prediction; the term's columns are
//! differences of full runs, so the fast model's own error cancels in
//! them, and the check adds back the fast model's known error at `x̂`
//! (`p̂ − p_full0`) so that it is compared on the same footing as the
//! baseline. The check's χ² (after re-solving the additive offsets) is
//! the one the term is ranked by; the linear prediction is reported beside
//! it. δ_k is a tenth of the term's box (unit coordinates, towards its
//! interior). Intervals are the linearised ones (Wald, from `(AᵀA)⁻¹`).
//!
//! What it is not: a fit. A strongly nonlinear term (a response that is
//! not near-linear over the step from q₀ to the estimate) is only
//! approximated; the check run shows how good the approximation is, and a
//! term that the check finds no better than the baseline is reported as
//! such.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use crate::fit::ParamSpec;
use crate::fit::scene_model::{
    BASELINE_KEY, Engine, P1_BASELINE_KEY, STOP_OFFSET_KEY, SceneTraceModel, full_motion,
    is_nuisance_key,
};
use crate::model::effects::EffectTerm;
use crate::model::{FastModel, ForwardOverrides};
use crate::progress::Progress;
use crate::scene::Scene;
use crate::scene::keys::{get_si, set_si_all};

use super::DiagnosisError;
use super::hypothesis::{Channels, Fitted, ParamValue, with_switch};

/// What the screening needs of the diagnosis.
pub struct ScreenInput<'a> {
    pub base: &'a Scene,
    pub fast: &'a Arc<FastModel>,
    /// The baseline's parameters (physical, then nuisances) in the order
    /// of its fit's `x_si`.
    pub specs: &'a [ParamSpec],
    pub baseline: &'a Fitted,
    pub channels: &'a Channels,
    /// Data and effective σ of every sample (Δx, then P1).
    pub data: &'a [f64],
    pub sigma: &'a [f64],
    pub exposure_s: f64,
    /// Preset, Δt, end time of the full runs.
    pub overrides: &'a ForwardOverrides,
}

/// One screened term.
pub struct Screened {
    pub effect: String,
    /// The check run's scene (the baseline's and the term's values).
    pub scene: Scene,
    /// The check run's prediction (Δx samples, then P1), mm.
    pub prediction_mm: Vec<f64>,
    /// Parameters of the hypothesis (the baseline's and the term's,
    /// nuisances included), as a fit would count them.
    pub n_params: usize,
    /// Physical values (baseline's and term's) with linearised intervals.
    pub params: BTreeMap<String, ParamValue>,
    /// χ² the linear model predicted (the check's is computed by the
    /// caller from `prediction_mm`).
    pub chi2_linear: f64,
    /// Full FE runs of this term (its columns and its check).
    pub full_runs: usize,
    pub wall_s: f64,
}

/// The screening's shared reference: the full model at the baseline.
pub struct Reference {
    model: SceneTraceModel,
    nuisances: [f64; 3],
    p_full0: Vec<f64>,
    /// The fast model's Jacobian over the baseline's parameters (SI).
    j_base: DMatrix<f64>,
    pub full_runs: usize,
    pub wall_s: f64,
}

fn value_of(specs: &[ParamSpec], x: &[f64], key: &str) -> f64 {
    specs
        .iter()
        .position(|p| p.key == key)
        .map_or(0.0, |i| x[i])
}

impl Reference {
    /// The full run at the baseline's optimum and the fast model's Jacobian.
    pub fn new(input: &ScreenInput, progress: &Progress) -> Result<Self, DiagnosisError> {
        let clock = Instant::now();
        let times = (
            input.channels.dx_times_s.clone(),
            input.channels.p1_times_s.clone(),
        );
        let model = SceneTraceModel::new(
            input.base.clone(),
            None,
            Vec::new(),
            Engine::Full(input.overrides.clone()),
            times.0.clone(),
            input.exposure_s,
        )?
        .with_p1(times.1.clone());
        let keys: Vec<String> = input.specs.iter().map(|p| p.key.clone()).collect();
        let fast_model = SceneTraceModel::new(
            input.base.clone(),
            None,
            keys,
            Engine::Fast(input.fast.clone()),
            times.0,
            input.exposure_s,
        )?
        .with_p1(times.1);
        let x = &input.baseline.report.x_si;
        let nuisances =
            [STOP_OFFSET_KEY, BASELINE_KEY, P1_BASELINE_KEY].map(|k| value_of(input.specs, x, k));
        progress.report(0.0, "screening: full model at the baseline");
        let motion = full_motion(&input.baseline.scene, None, input.overrides)?;
        let p_full0 = model.predictions_of(&motion, nuisances[0], nuisances[1], nuisances[2]);
        // forward differences of the fast model, a thousandth of each box
        let p0 = &input.baseline.prediction_mm;
        let mut j_base = DMatrix::zeros(p0.len(), input.specs.len());
        for (j, spec) in input.specs.iter().enumerate() {
            let z = spec.to_unit(x[j]);
            let zt = if z + 1e-3 <= 1.0 { z + 1e-3 } else { z - 1e-3 };
            let mut xt = x.clone();
            xt[j] = spec.from_unit(zt);
            let step = xt[j] - x[j];
            let (p, _) = fast_model.predict(&xt)?;
            for i in 0..p0.len() {
                j_base[(i, j)] = (p[i] - p0[i]) / step;
            }
        }
        Ok(Self {
            model,
            nuisances,
            p_full0,
            j_base,
            full_runs: 1,
            wall_s: clock.elapsed().as_secs_f64(),
        })
    }

    /// The full model's prediction of `scene` at the baseline's nuisances
    /// shifted by `d_nuisance` (stop s, Δx baseline m, P1 baseline m).
    fn full(
        &self,
        scene: &Scene,
        overrides: &ForwardOverrides,
        d_nuisance: [f64; 3],
    ) -> Result<Vec<f64>, DiagnosisError> {
        let motion = full_motion(scene, None, overrides)?;
        let n = self.nuisances;
        Ok(self.model.predictions_of(
            &motion,
            n[0] + d_nuisance[0],
            n[1] + d_nuisance[1],
            n[2] + d_nuisance[2],
        ))
    }

    /// Full runs one term needs: a column per parameter (one for a
    /// switch) and the check.
    pub fn runs_needed(term: &EffectTerm) -> usize {
        term.params.len().max(1) + 1
    }

    /// Screens `term` with its fit parameters `term_specs` (see the module
    /// doc).
    pub fn screen(
        &self,
        input: &ScreenInput,
        term: &EffectTerm,
        term_specs: &[ParamSpec],
        progress: &Progress,
    ) -> Result<Screened, DiagnosisError> {
        let clock = Instant::now();
        let base_scene = &input.baseline.scene;
        let mut runs = 0;
        // the neutral values: the base scene's, which must lie in the box
        let q0: Vec<f64> = term_specs
            .iter()
            .map(|p| {
                get_si(base_scene, &p.key)
                    .ok()
                    .filter(|v| *v >= p.lo_si && *v <= p.hi_si)
                    .ok_or_else(|| DiagnosisError::Term {
                        name: term.name.into(),
                        reason: format!(
                            "{}: the base value is outside the screening box [{:e}, {:e}]",
                            p.key, p.lo_si, p.hi_si
                        ),
                    })
            })
            .collect::<Result<_, _>>()?;
        let on = with_switch(base_scene, term);
        let n = input.data.len();
        // the switch's fixed change, and the term's columns
        let mut fixed = vec![0.0; n];
        if term.switch.is_some() {
            progress.report(0.0, &format!("screening {}: switched on", term.name));
            let p = self.full(&on, input.overrides, [0.0; 3])?;
            runs += 1;
            for i in 0..n {
                fixed[i] = p[i] - self.p_full0[i];
            }
        }
        let mut j_term = DMatrix::zeros(n, term_specs.len());
        for (k, spec) in term_specs.iter().enumerate() {
            progress.report(
                k as f64 / term_specs.len() as f64,
                &format!("screening {}: {}", term.name, spec.key),
            );
            let z0 = spec.to_unit(q0[k]);
            let z1 = if z0 + 0.1 <= 1.0 { z0 + 0.1 } else { z0 - 0.1 };
            let q1 = spec.from_unit(z1);
            let scene =
                set_si_all(&on, &[(spec.key.as_str(), q1)]).map_err(|e| DiagnosisError::Term {
                    name: term.name.into(),
                    reason: e.to_string(),
                })?;
            let p = self.full(&scene, input.overrides, [0.0; 3])?;
            runs += 1;
            for i in 0..n {
                j_term[(i, k)] = (p[i] - self.p_full0[i] - fixed[i]) / (q1 - q0[k]);
            }
        }
        // the linear least-squares step over [baseline's, term's]
        let nb = input.specs.len();
        let mut a = DMatrix::zeros(n, nb + term_specs.len());
        a.columns_mut(0, nb).copy_from(&self.j_base);
        a.columns_mut(nb, term_specs.len()).copy_from(&j_term);
        let p_hat = &input.baseline.prediction_mm;
        let rhs: Vec<f64> = (0..n)
            .map(|i| (input.data[i] - p_hat[i] - fixed[i]) / input.sigma[i])
            .collect();
        for i in 0..n {
            for j in 0..a.ncols() {
                a[(i, j)] /= input.sigma[i];
            }
        }
        let all_specs: Vec<&ParamSpec> = input.specs.iter().chain(term_specs).collect();
        let x0: Vec<f64> = input
            .baseline
            .report
            .x_si
            .iter()
            .copied()
            .chain(q0.iter().copied())
            .collect();
        let (delta, cov, chi2_linear) = bounded_step(&a, &rhs, &all_specs, &x0)?;
        let x1: Vec<f64> = x0.iter().zip(&delta).map(|(x, d)| x + d).collect();
        // the check run at the step's physical values
        let physical: Vec<(&str, f64)> = all_specs
            .iter()
            .zip(&x1)
            .filter(|(p, _)| !is_nuisance_key(&p.key))
            .map(|(p, &v)| (p.key.as_str(), v))
            .collect();
        let check_scene = set_si_all(&with_switch(input.base, term), &physical).map_err(|e| {
            DiagnosisError::Term {
                name: term.name.into(),
                reason: e.to_string(),
            }
        })?;
        progress.report(1.0, &format!("screening {}: check run", term.name));
        let d_nuisance = [STOP_OFFSET_KEY, BASELINE_KEY, P1_BASELINE_KEY]
            .map(|k| value_of(input.specs, &x1, k) - value_of(input.specs, &x0, k));
        let p = self.full(&check_scene, input.overrides, d_nuisance)?;
        runs += 1;
        let mut prediction: Vec<f64> = (0..n).map(|i| p[i] + p_hat[i] - self.p_full0[i]).collect();
        self.reproject_offsets(input, &mut prediction);
        let params = all_specs
            .iter()
            .enumerate()
            .filter(|(_, p)| !is_nuisance_key(&p.key))
            .map(|(j, p)| {
                let sd = cov.get(j).copied().unwrap_or(f64::NAN);
                (
                    p.key.clone(),
                    ParamValue {
                        value: x1[j],
                        ci95: [x1[j] - 1.96 * sd, x1[j] + 1.96 * sd],
                        unit: p.si_unit(),
                    },
                )
            })
            .collect();
        Ok(Screened {
            effect: term.name.into(),
            scene: check_scene,
            prediction_mm: prediction,
            n_params: all_specs.len(),
            params,
            chi2_linear,
            full_runs: runs,
            wall_s: clock.elapsed().as_secs_f64(),
        })
    }

    /// The additive offsets (Δx and P1 baselines) of `prediction` moved to
    /// their weighted least-squares values, channel by channel.
    fn reproject_offsets(&self, input: &ScreenInput, prediction: &mut [f64]) {
        let nd = input.channels.n_dx();
        for range in [0..nd, nd..prediction.len()] {
            let (mut num, mut den) = (0.0, 0.0);
            for i in range.clone() {
                let w = 1.0 / (input.sigma[i] * input.sigma[i]);
                num += w * (input.data[i] - prediction[i]);
                den += w;
            }
            if den > 0.0 {
                let shift = num / den;
                prediction[range].iter_mut().for_each(|p| *p += shift);
            }
        }
    }
}

/// The least-squares step `Δ` of `a Δ ≈ rhs` with every parameter kept in
/// its box: parameters the free solution pushes outside are fixed at the
/// bound and the rest re-solved (up to one pass per parameter). Returns
/// Δ, the linearised standard deviations and the linear χ².
fn bounded_step(
    a: &DMatrix<f64>,
    rhs: &[f64],
    specs: &[&ParamSpec],
    x0: &[f64],
) -> Result<(Vec<f64>, Vec<f64>, f64), DiagnosisError> {
    let m = a.ncols();
    let b = DVector::from_column_slice(rhs);
    let mut fixed: Vec<Option<f64>> = vec![None; m];
    for _ in 0..=m {
        let free: Vec<usize> = (0..m).filter(|&j| fixed[j].is_none()).collect();
        let mut r = b.clone();
        for (j, d) in fixed.iter().enumerate() {
            if let Some(d) = d {
                r -= a.column(j) * *d;
            }
        }
        let mut af = DMatrix::zeros(a.nrows(), free.len());
        let mut scale = vec![1.0; free.len()];
        for (c, &j) in free.iter().enumerate() {
            let norm = a.column(j).norm();
            scale[c] = if norm > 0.0 { norm } else { 1.0 };
            af.set_column(c, &(a.column(j) / scale[c]));
        }
        let svd = af.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let sol = svd
            .solve(&r, 1e-10 * smax.max(f64::MIN_POSITIVE))
            .map_err(|e| DiagnosisError::Term {
                name: "screening".into(),
                reason: format!("the linearised step has no solution: {e}"),
            })?;
        let mut delta = vec![0.0; m];
        for (c, &j) in free.iter().enumerate() {
            delta[j] = sol[c] / scale[c];
        }
        for (j, d) in fixed.iter().enumerate() {
            if let Some(d) = d {
                delta[j] = *d;
            }
        }
        // the first parameter outside its box is fixed at the bound
        let outside = free.iter().copied().find(|&j| {
            let x = x0[j] + delta[j];
            x < specs[j].lo_si || x > specs[j].hi_si
        });
        match outside {
            Some(j) => {
                let x = (x0[j] + delta[j]).clamp(specs[j].lo_si, specs[j].hi_si);
                fixed[j] = Some(x - x0[j]);
            }
            None => {
                let fitted = &af * &sol;
                let chi2 = (r - fitted).norm_squared();
                // (AᵀA)⁻¹ of the free, scaled columns, unscaled
                let mut sd = vec![0.0; m];
                let ata = af.transpose() * &af;
                if let Ok(inv) = ata.pseudo_inverse(1e-12) {
                    for (c, &j) in free.iter().enumerate() {
                        sd[j] = inv[(c, c)].max(0.0).sqrt() / scale[c];
                    }
                }
                return Ok((delta, sd, chi2));
            }
        }
    }
    Err(DiagnosisError::Term {
        name: "screening".into(),
        reason: "the bounded linearised step did not settle".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bounded_step_solves_a_linear_problem_and_fixes_what_leaves_its_box() {
        // y = 0.5 + 3 t exactly: u the constant, v the slope
        let n = 20;
        let mut a = DMatrix::zeros(n, 2);
        let mut y = vec![0.0; n];
        for i in 0..n {
            let t = i as f64 / n as f64;
            a[(i, 0)] = 1.0;
            a[(i, 1)] = t;
            y[i] = 0.5 + 3.0 * t;
        }
        let u = ParamSpec::parse("u=-10..10").unwrap();
        let v = ParamSpec::parse("v=-10..10").unwrap();
        let (d, sd, chi2) = bounded_step(&a, &y, &[&u, &v], &[0.0, 0.0]).unwrap();
        assert!(
            (d[0] - 0.5).abs() < 1e-9 && (d[1] - 3.0).abs() < 1e-9,
            "{d:?}"
        );
        assert!(chi2 < 1e-12 && sd.iter().all(|s| *s > 0.0));
        // v limited to [-10, 2]: fixed at 2, u re-solved to the best with v = 2
        let v2 = ParamSpec::parse("v=-10..2").unwrap();
        let (d, _, chi2) = bounded_step(&a, &y, &[&u, &v2], &[0.0, 0.0]).unwrap();
        assert!((d[1] - 2.0).abs() < 1e-12, "{d:?}");
        let mean_t = (0..n).map(|i| i as f64 / n as f64).sum::<f64>() / n as f64;
        assert!((d[0] - (0.5 + mean_t)).abs() < 1e-9, "{d:?}");
        assert!(chi2 > 0.0);
    }
}
