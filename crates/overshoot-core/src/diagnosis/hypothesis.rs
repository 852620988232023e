//! One hypothesis of a diagnosis: the baseline model, or the baseline with
//! one or two effect terms freed, fitted to a recorded trace on the fast
//! model; and the same model's gap on a held-out recording (its physical
//! values fixed, only the nuisances refitted).

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Serialize;

use crate::fit::param::lookup_unit;
use crate::fit::scene_fit::RecordedTarget;
use crate::fit::scene_model::{
    BASELINE_KEY, Engine, EvaluationTimes, P1_BASELINE_KEY, STOP_OFFSET_KEY, SceneTraceModel,
    full_motion,
};
use crate::fit::space_mapping::MotionDefect;
use crate::fit::{FitOptions, FitReport, ParamSpec, Target, fit};
use crate::model::effects::EffectTerm;
use crate::model::{FastModel, ForwardOverrides};
use crate::progress::Progress;
use crate::scene::Scene;
use crate::scene::keys::si_unit;

use super::DiagnosisError;

/// The nuisance parameters every hypothesis fits: the stop offset, the
/// Δx baseline and, with the P1 channel, the P1 track's offset.
pub fn nuisances(channels: &Channels) -> Vec<ParamSpec> {
    let mut v = vec![
        ParamSpec::parse(&format!("{STOP_OFFSET_KEY}=-3ms..3ms"))
            .expect("a valid spec")
            .nuisance(),
        ParamSpec::parse(&format!("{BASELINE_KEY}=-0.5mm..0.5mm"))
            .expect("a valid spec")
            .nuisance(),
    ];
    if channels.n_p1() > 0 {
        v.push(
            ParamSpec::parse(&format!("{P1_BASELINE_KEY}=-3mm..3mm"))
                .expect("a valid spec")
                .nuisance(),
        );
    }
    v
}

/// The fitted data of a recording: the Δx samples, then (when the
/// recording has a P1 track) the P1 samples, as one target.
pub struct Channels {
    pub target: Target,
    /// Stop-axis times of the kept Δx samples, then of the P1 samples.
    pub dx_times_s: Vec<f64>,
    pub p1_times_s: Vec<f64>,
}

impl Channels {
    pub fn n_dx(&self) -> usize {
        self.dx_times_s.len()
    }

    pub fn n_p1(&self) -> usize {
        self.p1_times_s.len()
    }

    /// The channel of sample `i` of the target.
    pub fn channel(&self, i: usize) -> &'static str {
        if i < self.n_dx() {
            DX_CHANNEL
        } else {
            P1_CHANNEL
        }
    }
}

/// Channel names of the reports.
pub const DX_CHANNEL: &str = "dx_p4_p1";
pub const P1_CHANNEL: &str = "p1";

/// The detector's systematic P1 error (µm at the eye), added in
/// quadrature to the P1 track's white noise: the RMS P1 centre error of the
/// clean, read-noise-free cell of `overshoot-cli bench video-accuracy
/// --matrix` (0.17 µm at 20 µm per pixel, i.e. ≈ 0.0085 px; frames of the
/// independent test renderer, BENCHMARKS.md "Condition matrix"). The
/// second-difference estimate sees only the frame-to-frame scatter; the
/// centre's sub-pixel bias varies smoothly with the spot's position and is
/// invisible to it, yet it is part of what the model cannot fit. Without
/// it the P1 channel of a clean recording fails the χ² test (a null
/// dataset of `bench diagnose`: P1 σ 0.05 µm, overshoot-phase residual
/// 0.086 µm RMS, p = 3·10⁻⁴).
pub const P1_SYSTEMATIC_FLOOR_UM: f64 = 0.17;

/// The channels of `recorded` in `window_s`: Δx with the detector's σ;
/// the P1 track (if any, and with ≥ 8 samples) with its σ read from its
/// own second differences, `p1_floor_mm` (the detector's systematic P1
/// error, see [`P1_SYSTEMATIC_FLOOR_UM`]) added in quadrature.
pub fn recording_channels(
    recorded: &RecordedTarget,
    window_s: Option<(f64, f64)>,
    use_p1: bool,
    p1_floor_mm: f64,
) -> Result<Channels, DiagnosisError> {
    let dx = trace_target(recorded, window_s)?;
    let dx_times_s = dx.times_s().expect("a trace").to_vec();
    let (mut times, mut values, mut sigma) = (
        dx_times_s.clone(),
        dx.values().to_vec(),
        dx.sigma().to_vec(),
    );
    let mut p1_times_s = Vec::new();
    if use_p1 && recorded.p1_mm.len() == recorded.times_from_stop_s.len() {
        let inside = |t: f64| window_s.is_none_or(|(a, b)| t >= a && t <= b);
        let keep: Vec<usize> = (0..recorded.p1_mm.len())
            .filter(|&i| recorded.p1_mm[i].is_finite() && inside(recorded.times_from_stop_s[i]))
            .collect();
        let p1: Vec<f64> = keep.iter().map(|&i| recorded.p1_mm[i]).collect();
        // the track's own per-frame noise, `1.4826 MAD(Δ²y)/√6`: the same
        // robust second-difference estimate as the Δx noise scale
        if let Some(white) = super::noise::noise_scale(&p1).filter(|n| *n > 0.0) {
            let noise = white.hypot(p1_floor_mm.max(0.0));
            for (&i, v) in keep.iter().zip(&p1) {
                times.push(recorded.times_from_stop_s[i]);
                values.push(*v);
                sigma.push(noise);
                p1_times_s.push(recorded.times_from_stop_s[i]);
            }
        }
    }
    Ok(Channels {
        target: Target::trace(&times, &values, &sigma)?,
        dx_times_s,
        p1_times_s,
    })
}

/// The fit parameters of `term` for `base` (registry bounds).
pub fn term_specs(term: &EffectTerm, base: &Scene) -> Result<Vec<ParamSpec>, DiagnosisError> {
    term.params
        .iter()
        .map(|p| {
            let (lo, hi) = p.bounds_si(base).map_err(|reason| DiagnosisError::Term {
                name: term.name.into(),
                reason,
            })?;
            let scale = if p.log && lo > 0.0 { "log" } else { "linear" };
            // the SI unit of the scene's quantity, so reports carry it
            let unit = si_unit(base, p.key).unwrap_or("");
            let unit = match lookup_unit(unit) {
                Some(_) if !unit.is_empty() => format!(" {unit}"),
                _ => String::new(),
            };
            ParamSpec::parse(&format!("{}={lo:e}..{hi:e}{unit},{scale}", p.key)).map_err(|e| {
                DiagnosisError::Term {
                    name: term.name.into(),
                    reason: e.to_string(),
                }
            })
        })
        .collect()
}

/// A fitted hypothesis.
pub struct Fitted {
    pub report: FitReport,
    /// The scene at the optimum (nuisances apart).
    pub scene: Scene,
    /// The optimum's nuisances (stop offset s, baseline m).
    pub stop_offset_s: f64,
    pub baseline_m: f64,
    /// Model Δx at the target's Δx samples, then P1 at its P1 samples (mm).
    pub prediction_mm: Vec<f64>,
    /// The fit's evaluations and where their time went.
    pub times: EvaluationTimes,
}

/// Fits `params` (scene keys and nuisances) of `base` to `target` on the
/// fast model, corrected by `correction` (the full model's motion defect
/// at the baseline, `fit::space_mapping`) when given.
#[allow(clippy::too_many_arguments)]
pub fn fit_hypothesis(
    base: &Scene,
    fast: &Arc<FastModel>,
    params: &[ParamSpec],
    channels: &Channels,
    exposure_s: f64,
    options: &FitOptions,
    correction: Option<&MotionDefect>,
    progress: &Progress,
) -> Result<Fitted, DiagnosisError> {
    fit_hypothesis_on(
        base,
        Engine::Fast(fast.clone()),
        params,
        channels,
        exposure_s,
        options,
        correction,
        progress,
    )
}

/// The full model's motion minus the fast model's at `scene` (one full FE
/// run): the output space mapping's defect the diagnosis corrects its fast
/// model by, so that what a candidate term gains is not the fast model's
/// own error near the baseline.
pub fn motion_defect_at(
    scene: &Scene,
    fast: &FastModel,
    overrides: &ForwardOverrides,
) -> Result<MotionDefect, DiagnosisError> {
    let fast_motion = fast.motion(scene)?;
    let full = full_motion(scene, None, overrides)?;
    Ok(MotionDefect::between(&full, &fast_motion))
}

/// As [`fit_hypothesis`] on `engine` (the full model for a held-out check
/// of a term the fast model cannot represent: with only nuisances free,
/// the fit reuses its one motion).
#[allow(clippy::too_many_arguments)]
pub fn fit_hypothesis_on(
    base: &Scene,
    engine: Engine,
    params: &[ParamSpec],
    channels: &Channels,
    exposure_s: f64,
    options: &FitOptions,
    correction: Option<&MotionDefect>,
    progress: &Progress,
) -> Result<Fitted, DiagnosisError> {
    let keys: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
    let mut model = SceneTraceModel::new(
        base.clone(),
        None,
        keys,
        engine,
        channels.dx_times_s.clone(),
        exposure_s,
    )?
    .with_p1(channels.p1_times_s.clone());
    if let Some(defect) = correction {
        model = model.with_motion_correction(defect.clone());
    }
    let report = fit(&model, &channels.target, params, options, progress)?;
    let scene = model.scene_at(&report.x_si)?;
    let (prediction_mm, _) = model.predict(&report.x_si)?;
    let times = model.times();
    let value = |key: &str| report.param(key).map_or(0.0, |p| p.value);
    Ok(Fitted {
        stop_offset_s: value(STOP_OFFSET_KEY),
        baseline_m: value(BASELINE_KEY),
        scene,
        prediction_mm,
        report,
        times,
    })
}

/// A scene's gap on a held-out recording: its physical values fixed, the
/// nuisances refitted (that recording's own clock and Δx offset), on
/// `engine`.
pub fn held_out_fit(
    scene: &Scene,
    engine: Engine,
    channels: &Channels,
    exposure_s: f64,
    correction: Option<&MotionDefect>,
    progress: &Progress,
) -> Result<Fitted, DiagnosisError> {
    let options = FitOptions {
        profile: false,
        ..FitOptions::default()
    };
    fit_hypothesis_on(
        scene,
        engine,
        &nuisances(channels),
        channels,
        exposure_s,
        &options,
        correction,
        progress,
    )
}

/// The windowed trace target of a recording.
pub fn trace_target(
    recorded: &RecordedTarget,
    window_s: Option<(f64, f64)>,
) -> Result<Target, DiagnosisError> {
    let mut t = Target::trace(
        &recorded.times_from_stop_s,
        &recorded.dx_mm,
        &recorded.sigma_mm,
    )?;
    if let Some((a, b)) = window_s {
        t = t.window(a, b)?;
    }
    Ok(t)
}

/// A parameter's value and 95 % interval in SI.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamValue {
    pub value: f64,
    pub ci95: [f64; 2],
    pub unit: &'static str,
}

/// The physical parameters of a report (nuisances apart).
pub fn param_values(report: &FitReport, keys: &[String]) -> BTreeMap<String, ParamValue> {
    keys.iter()
        .filter_map(|k| {
            report.params.get(k).map(|p| {
                let ci = if p.ci95.iter().all(|v| v.is_finite()) {
                    p.ci95
                } else {
                    p.ci95_wald
                };
                (
                    k.clone(),
                    ParamValue {
                        value: p.value,
                        ci95: ci,
                        unit: p.unit,
                    },
                )
            })
        })
        .collect()
}

/// `base` with `term`'s switch applied (a term without parameters).
pub fn with_switch(base: &Scene, term: &EffectTerm) -> Scene {
    let mut s = base.clone();
    if let Some(on) = term.switch {
        on(&mut s);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recorded(n: usize, p1: bool) -> RecordedTarget {
        let mut rng = crate::rng::Rng::new(5);
        let tau: Vec<f64> = (0..n).map(|k| -0.01 + k as f64 / 640.0).collect();
        RecordedTarget {
            dx_mm: tau.iter().map(|t| 0.1 * t + 1e-3 * rng.normal()).collect(),
            sigma_mm: vec![1e-3; n],
            // a slowly curving track with 2 µm noise, one lost frame
            p1_mm: if p1 {
                tau.iter()
                    .enumerate()
                    .map(|(k, t)| {
                        if k == 7 {
                            f64::NAN
                        } else {
                            0.3 + 4.0 * t * t + 2e-3 * rng.normal()
                        }
                    })
                    .collect()
            } else {
                Vec::new()
            },
            times_from_stop_s: tau,
            exposure_s: 1e-3,
            source: "test".into(),
        }
    }

    #[test]
    fn the_p1_channel_follows_the_dx_samples_with_its_own_measured_noise() {
        let r = recorded(400, true);
        let c = recording_channels(&r, Some((-0.005, f64::INFINITY)), true, 0.0).unwrap();
        let inside = r.times_from_stop_s.iter().filter(|t| **t >= -0.005).count();
        assert_eq!(c.n_dx(), inside);
        // frame 7 (τ = 0.9 ms) lost P1 only: it stays on the Δx channel
        assert_eq!(c.n_p1(), inside - 1);
        assert_eq!(c.target.len(), c.n_dx() + c.n_p1());
        assert_eq!(
            (c.channel(0), c.channel(c.n_dx())),
            (DX_CHANNEL, P1_CHANNEL)
        );
        let s = c.target.sigma()[c.n_dx()];
        assert!((s - 2e-3).abs() < 0.3e-3, "P1 noise {s}");
        assert_eq!(nuisances(&c).len(), 3);
        let plain = recording_channels(&r, None, false, 0.0).unwrap();
        assert_eq!((plain.n_p1(), nuisances(&plain).len()), (0, 2));
        let without = recording_channels(&recorded(50, false), None, true, 0.0).unwrap();
        assert_eq!(without.n_p1(), 0);
        // a systematic floor of 1.5 µm adds in quadrature: √(2² + 1.5²) = 2.5
        let floored = recording_channels(&r, None, true, 1.5e-3).unwrap();
        let s = floored.target.sigma()[floored.n_dx()];
        assert!((s - 2.5e-3).abs() < 0.3e-3, "floored P1 noise {s}");
    }
}
