//! The diagnosis driver: baseline fit → where → which → how much.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::fit::scene_fit::RecordedTarget;
use crate::fit::{FitOptions, ParamSpec, Scale};
use crate::fsi::from_scene::trapezoid_profile;
use crate::fsi::reduced::parametric::{ParametricBuild, ParametricOptions};
use crate::model::effects::{EffectTerm, REGISTRY, term};
use crate::model::fast::{KeyRange, training_scenes};
use crate::model::{FastModel, ForwardOverrides, ForwardRequest, ModelKind, fast_supports};
use crate::progress::Progress;
use crate::scene::Scene;

use super::DiagnosisError;
use super::features::{FeatureResidual, feature_table};
use super::hypothesis::{
    Channels, DX_CHANNEL, Fitted, P1_CHANNEL, ParamValue, fit_hypothesis, held_out_fit,
    motion_defect_at, nuisances, param_values, recording_channels, term_specs,
};
use super::noise::{Whiteness, ljung_box, median, noise_scale};

/// Bootstrap replicates of a feature table's σ.
const FEATURE_REPLICATES: usize = 64;
use super::phases::{PhaseResidual, phases, where_table};
use super::screen::{Reference, ScreenInput, Screened};
use crate::fit::scene_model::Engine;

/// The detector's systematic Δx error (µm at the eye): the RMS Δx error
/// of the clean, read-noise-free cell of `overshoot-cli bench
/// video-accuracy --matrix` (0.728 µm, Cramér–Rao bound 0.106 µm: the
/// error is the estimator's, not the noise's), on the independent test
/// renderer. In a recording it is smooth in time (neighbouring frames see
/// nearly the same spot positions), so it fails a whiteness test without
/// inflating the frame-to-frame noise the σ is scaled by: a null dataset
/// of `bench diagnose` had a Δx residual with no systematic part above its
/// noise (gap 0.0 µm) and a Ljung–Box p of 1e-10.
pub const DX_SYSTEMATIC_FLOOR_UM: f64 = 0.72;

/// What to diagnose.
pub struct DiagnosisRequest {
    pub scene: Scene,
    /// The baseline's free physical parameters (the nuisances are added).
    pub baseline: Vec<ParamSpec>,
    pub target: RecordedTarget,
    /// Recordings of the same eye not used to fit (the "how much" check).
    pub held_out: Vec<RecordedTarget>,
    /// Stop-axis window of the samples used (s).
    pub window_s: Option<(f64, f64)>,
    /// Preset, Δt, end time of the model runs.
    pub overrides: ForwardOverrides,
    /// Registry names to test; empty = every term.
    pub candidates: Vec<String>,
    pub fast_options: ParametricOptions,
    /// Interior training points of the fast model (beyond the two corners).
    pub training_interior: usize,
    /// ΔBIC a term must gain to be named (default 10: "very strong").
    pub delta_bic_threshold: f64,
    /// Fit the recording's P1 track beside Δx (the globe channel; default
    /// true, used when the recording has one).
    pub use_p1: bool,
    /// The detector's systematic P1 error (µm at the eye) added in
    /// quadrature to the P1 track's measured white noise (default
    /// [`P1_SYSTEMATIC_FLOOR_UM`](super::hypothesis::P1_SYSTEMATIC_FLOOR_UM)).
    pub p1_floor_um: f64,
    /// The detector's systematic Δx error (µm at the eye, default
    /// [`DX_SYSTEMATIC_FLOOR_UM`]): a hypothesis whose Δx residual has a
    /// systematic part within it (and a P1 one within `p1_floor_um`) is
    /// consistent with the measurement even when the residual is not
    /// white.
    pub dx_floor_um: f64,
    /// Screen the terms the fast model cannot represent on the full FE
    /// model (`screen`; default true).
    pub full_screening: bool,
    /// At most this many full FE runs per diagnosis (default 20): the
    /// screening's reference, its columns and check runs, and the held-out
    /// check of a screened verdict.
    pub max_full_runs: usize,
    /// Worker threads for the candidates' fits (default: the machine's
    /// available parallelism; the result is the same for any count).
    pub threads: usize,
    /// Correct the fast model by the full model at the baseline's optimum
    /// before the candidates are fitted (output space mapping, one full FE
    /// run; default true): without it, a term can gain ΔBIC by absorbing
    /// the fast model's own error near the baseline.
    pub space_mapping: bool,
}

impl DiagnosisRequest {
    /// The defaults of the study's fit: the zonular modulus and the
    /// damping minimum free, every registry term a candidate.
    pub fn new(scene: Scene, target: RecordedTarget) -> Self {
        Self {
            baseline: vec![
                ParamSpec::parse("zonules.youngs_modulus=10kPa..2MPa").expect("valid"),
                ParamSpec::parse("damping.points[1].value=0.5..50 Pa*s").expect("valid"),
            ],
            scene,
            target,
            held_out: Vec::new(),
            window_s: Some((-0.005, f64::INFINITY)),
            overrides: ForwardOverrides::default(),
            candidates: Vec::new(),
            // the fits' options: the output-verified truncation keeps the
            // dimension the lens pose needs (before it, 1e-8 energy
            // tolerance here, for speed and unmeasured)
            fast_options: ParametricOptions::default(),
            training_interior: 8,
            delta_bic_threshold: 10.0,
            use_p1: true,
            p1_floor_um: super::hypothesis::P1_SYSTEMATIC_FLOOR_UM,
            dx_floor_um: DX_SYSTEMATIC_FLOOR_UM,
            full_screening: true,
            max_full_runs: 20,
            threads: crate::parallel::default_threads(),
            space_mapping: true,
        }
    }
}

/// A fitted hypothesis in the report.
#[derive(Clone, Debug, Serialize)]
pub struct Candidate {
    /// Registry name (`a+b` for a pair).
    pub effect: String,
    pub params: BTreeMap<String, ParamValue>,
    /// χ² in units of the measured noise (σ scaled by `noise_scale`).
    pub chi2: f64,
    pub n_params: usize,
    /// BIC of the baseline minus this hypothesis' (positive = better).
    pub delta_bic: f64,
    pub gap_before_um: f64,
    pub gap_after_um: f64,
    pub shrink_pct: f64,
    /// Phases (and `p1 …` for the P1 channel) significant before and
    /// not, or at half the excess, after.
    pub phases_improved: Vec<String>,
    pub whiteness: Option<Whiteness>,
    /// Whether what is left is consistent with noise.
    pub consistent_with_noise: bool,
    /// Its parts: the χ² bounds and the whiteness test passed; the
    /// systematic part of the residual (`gap_after_um`, `gap_p1_um`)
    /// within the chain's floors (`DiagnosisRequest::dx_floor_um`,
    /// `p1_floor_um`). Either makes it consistent.
    pub statistically_consistent: bool,
    pub within_systematic_floor: bool,
    /// The P1 channel's systematic residual (µm; 0 without P1).
    pub gap_p1_um: f64,
    /// How much the hypothesis changes the prediction against the
    /// baseline's: the RMS of the difference about its mean (µm), on Δx
    /// and on P1 (0 for the baseline itself).
    pub effect_rms_um: f64,
    pub effect_p1_rms_um: f64,
    /// Whether that change exceeds the chain's systematic floor on either
    /// channel (`DiagnosisRequest::dx_floor_um`, `p1_floor_um`). A term
    /// whose whole effect is within the detector's own systematic error
    /// cannot be told from it, however much χ² it gains (χ² counts the
    /// residual as white noise, and the detector's error is not): it is
    /// not named.
    pub effect_above_floor: bool,
    /// The study's features of the recording against this hypothesis
    /// (`features`: the "where" by feature; the baseline's is
    /// `where_features`).
    pub features: Vec<FeatureResidual>,
    pub evaluations: usize,
    /// What fitted it: "fast" (a fit on the fast model) or "full screen"
    /// (the full FE model's linearised screening and its check run,
    /// `screen`).
    pub engine: &'static str,
    /// Where the evaluations' time went (motion: the fast model; optics:
    /// the exact traces of the samples), s.
    pub motion_s: f64,
    pub optics_s: f64,
    pub wall_s: f64,
}

/// The fast model's correction by the full model at the baseline
/// (`DiagnosisRequest::space_mapping`).
#[derive(Clone, Debug, Serialize)]
pub struct BaselineMapping {
    /// The full FE run's wall time (s).
    pub full_run_s: f64,
    /// The largest full − fast difference of the lens decentration (µm)
    /// and tilt (°) at the baseline's optimum.
    pub peak_defect_dec_um: f64,
    pub peak_defect_tilt_deg: f64,
    /// The baseline's χ² on the fast model and on the corrected one.
    pub chi2_fast: f64,
    pub chi2_corrected: f64,
}

/// A candidate the diagnosis could not test, and why.
#[derive(Clone, Debug, Serialize)]
pub struct Untested {
    pub effect: String,
    pub reason: String,
}

/// The full FE runs of a diagnosis.
#[derive(Clone, Debug, Serialize)]
pub struct FullScreening {
    /// Terms screened on the full model.
    pub terms: Vec<String>,
    pub runs: usize,
    pub wall_s: f64,
}

/// What the later stages need of a ranked hypothesis.
struct Outcome {
    scene: Scene,
    prediction_mm: Vec<f64>,
    /// Whether the fast model can run `scene` (false: a screened term).
    fast: bool,
}

/// The verdict.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    /// A registry name, `a+b`, "none" or "unexplained".
    pub effect: String,
    pub params: BTreeMap<String, ParamValue>,
    /// BIC weight of the verdict's hypothesis among those fitted (0…1).
    pub confidence: f64,
    pub reason: String,
}

/// The gap on the held-out recordings.
#[derive(Clone, Debug, Serialize)]
pub struct HeldOut {
    pub recordings: usize,
    /// Medians over the recordings (µm).
    pub gap_before_um: f64,
    pub gap_after_um: f64,
    pub per_recording: Vec<[f64; 2]>,
}

/// The traces behind the report's plots (stop axis).
#[derive(Clone, Debug, Serialize)]
pub struct DiagnosisTraces {
    pub tau_s: Vec<f64>,
    pub data_mm: Vec<f64>,
    pub sigma_mm: Vec<f64>,
    pub baseline_mm: Vec<f64>,
    /// The verdict's (or, when unexplained, the best candidate's) fit.
    pub best_mm: Vec<f64>,
    pub best_effect: String,
}

/// Everything a diagnosis found.
#[derive(Clone, Debug, Serialize)]
pub struct Diagnosis {
    /// Samples fitted: Δx and P1 together.
    pub n_data: usize,
    /// Of which on the P1 channel (0: the recording has no P1 track, or
    /// `use_p1` is off).
    pub n_p1: usize,
    /// σ_true / σ_detector read from the data (`noise::noise_scale`).
    pub noise_scale: f64,
    pub baseline: Candidate,
    #[serde(rename = "where")]
    pub where_: Vec<PhaseResidual>,
    /// The baseline's misfit by feature (`features`).
    pub where_features: Vec<FeatureResidual>,
    pub ranking: Vec<Candidate>,
    pub untested: Vec<Untested>,
    pub verdict: Verdict,
    pub held_out: Option<HeldOut>,
    pub fast_build: ParametricBuild,
    /// The full-model screening's runs and time (reported apart from the
    /// fast model's evaluations), when it ran.
    pub full_screening: Option<FullScreening>,
    /// The fast model's correction at the baseline, when it ran.
    pub baseline_mapping: Option<BaselineMapping>,
    pub evaluations: usize,
    pub wall_s: f64,
    pub traces: DiagnosisTraces,
}

fn key_range(p: &ParamSpec) -> KeyRange {
    KeyRange {
        key: p.key.clone(),
        lo_si: p.lo_si,
        hi_si: p.hi_si,
        log: p.scale == Scale::Log,
    }
}

/// RMS of `a − b` about its mean (µm; 0 for no samples).
fn rms_about_mean_um(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| x - y)
        .filter(|v| v.is_finite())
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    1e3 * (d.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / d.len() as f64).sqrt()
}

/// The systematic part of a residual: `√max(0, ⟨r²⟩ − ⟨σ²⟩)` (µm).
fn gap_um(data: &[f64], model: &[f64], sigma: &[f64]) -> f64 {
    let (mut r2, mut s2, mut n) = (0.0, 0.0, 0usize);
    for i in 0..data.len() {
        if data[i].is_finite() && model[i].is_finite() {
            r2 += (data[i] - model[i]).powi(2);
            s2 += sigma[i] * sigma[i];
            n += 1;
        }
    }
    if n == 0 {
        return f64::NAN;
    }
    1e3 * ((r2 - s2) / n as f64).max(0.0).sqrt()
}

/// What the summary of a hypothesis needs, from a fit or a screening.
struct Hypothesis<'a> {
    prediction_mm: &'a [f64],
    n_params: usize,
    params: BTreeMap<String, ParamValue>,
    evaluations: usize,
    times: crate::fit::scene_model::EvaluationTimes,
    engine: &'static str,
}

/// Shared context of the hypotheses of one diagnosis.
struct Context {
    fast: Arc<FastModel>,
    /// The fast model's correction by the full model at the baseline
    /// (every fast-model hypothesis is fitted with it), when mapped.
    correction: Option<crate::fit::space_mapping::MotionDefect>,
    channels: Channels,
    /// Stop-axis times, data and σ of every sample: the Δx samples
    /// (`..n_dx`, σ scaled by `s`), then the P1 samples.
    tau: Vec<f64>,
    data: Vec<f64>,
    sigma_eff: Vec<f64>,
    n_dx: usize,
    n: f64,
    /// The chain's systematic floors (µm): a residual whose systematic
    /// part is within them is consistent with the measurement.
    dx_floor_um: f64,
    p1_floor_um: f64,
}

/// The misfit table of `pred` against the context's data, channel by
/// channel.
fn channel_table(
    ctx: &Context,
    spans: &[super::phases::PhaseSpan],
    pred: &[f64],
) -> Vec<PhaseResidual> {
    let residual: Vec<f64> = (0..ctx.data.len()).map(|i| ctx.data[i] - pred[i]).collect();
    let k = ctx.n_dx;
    let mut table = where_table(
        spans,
        &ctx.tau[..k],
        &residual[..k],
        &ctx.sigma_eff[..k],
        DX_CHANNEL,
    );
    if ctx.data.len() > k {
        table.extend(where_table(
            spans,
            &ctx.tau[k..],
            &residual[k..],
            &ctx.sigma_eff[k..],
            P1_CHANNEL,
        ));
    }
    table
}

/// The name of a row of the misfit table in `phases_improved`.
fn row_name(p: &PhaseResidual) -> String {
    if p.channel == DX_CHANNEL {
        p.phase.name().to_string()
    } else {
        format!("{} {}", p.channel, p.phase.name())
    }
}

impl Context {
    fn summarise(
        &self,
        effect: &str,
        fitted: &Fitted,
        keys: &[String],
        baseline: Option<(&Fitted, &[PhaseResidual], f64, &[FeatureResidual])>,
        spans: &[super::phases::PhaseSpan],
        wall_s: f64,
    ) -> Candidate {
        let hypothesis = Hypothesis {
            prediction_mm: &fitted.prediction_mm,
            n_params: fitted.report.n_params,
            params: param_values(&fitted.report, keys),
            evaluations: fitted.report.evaluations,
            times: fitted.times,
            engine: "fast",
        };
        self.summarise_hypothesis(effect, hypothesis, baseline, spans, wall_s)
    }

    fn summarise_hypothesis(
        &self,
        effect: &str,
        h: Hypothesis,
        baseline: Option<(&Fitted, &[PhaseResidual], f64, &[FeatureResidual])>,
        spans: &[super::phases::PhaseSpan],
        wall_s: f64,
    ) -> Candidate {
        let pred = h.prediction_mm;
        let z: Vec<f64> = (0..self.data.len())
            .map(|i| (self.data[i] - pred[i]) / self.sigma_eff[i])
            .collect();
        let chi2: f64 = z.iter().map(|v| v * v).sum();
        let k = h.n_params;
        let bic = chi2 + k as f64 * self.n.ln();
        // whiteness channel by channel, the worse one kept (each at the
        // 1e-3 level halved when there are two)
        let nd = self.n_dx;
        let mut tests = vec![ljung_box(&z[..nd], 20)];
        if z.len() > nd {
            tests.push(ljung_box(&z[nd..], 20));
        }
        let level = 1e-3 / tests.len() as f64;
        let whiteness = tests
            .into_iter()
            .flatten()
            .min_by(|a, b| a.p_value.total_cmp(&b.p_value));
        // χ² channel by channel, each against its own bound (the
        // parameters shared out by the channels' sample counts): one
        // channel's slack (P1's, whose σ carries the systematic floor)
        // must not hide the other's misfit
        let chi2_ok = |range: std::ops::Range<usize>| {
            let n_c = range.len() as f64;
            let chi2_c: f64 = z[range].iter().map(|v| v * v).sum();
            let dof = (n_c - k as f64 * n_c / self.n).max(1.0);
            chi2_c <= dof + 3.0 * (2.0 * dof).sqrt()
        };
        let statistically = chi2_ok(0..nd)
            && (z.len() == nd || chi2_ok(nd..z.len()))
            && whiteness.is_none_or(|w| w.p_value >= level);
        let gap_after = gap_um(&self.data[..nd], &pred[..nd], &self.sigma_eff[..nd]);
        // the systematic part of what is left, against the chain's floors
        let gap_p1 = if z.len() > nd {
            gap_um(&self.data[nd..], &pred[nd..], &self.sigma_eff[nd..])
        } else {
            0.0
        };
        let within_floor = gap_after <= self.dx_floor_um && gap_p1 <= self.p1_floor_um;
        let consistent = statistically || within_floor;
        let table = channel_table(self, spans, pred);
        let features = feature_table(
            &self.tau[..nd],
            &self.data[..nd],
            &pred[..nd],
            &self.sigma_eff[..nd],
            FEATURE_REPLICATES,
            1,
        );
        // how much the hypothesis changes the prediction, channel by channel
        // (RMS about the mean: the offsets are nuisances), in µm
        let (effect_dx, effect_p1) = match baseline {
            None => (0.0, 0.0),
            Some((b, ..)) => (
                rms_about_mean_um(&pred[..nd], &b.prediction_mm[..nd]),
                rms_about_mean_um(&pred[nd..], &b.prediction_mm[nd..]),
            ),
        };
        let above_floor = effect_dx > self.dx_floor_um || effect_p1 > self.p1_floor_um;
        let (delta_bic, gap_before, phases_improved) = match baseline {
            None => (0.0, gap_after, Vec::new()),
            Some((b, before, bic_b, features_before)) => {
                let gap_b = gap_um(
                    &self.data[..nd],
                    &b.prediction_mm[..nd],
                    &self.sigma_eff[..nd],
                );
                let improved = before
                    .iter()
                    .filter(|p| p.significant)
                    .filter(|p| {
                        table
                            .iter()
                            .find(|q| q.phase == p.phase && q.channel == p.channel)
                            .is_some_and(|q| !q.significant || q.z < 0.5 * p.z)
                    })
                    .map(row_name)
                    .chain(
                        features_before
                            .iter()
                            .filter(|f| f.significant)
                            .filter(|f| {
                                features
                                    .iter()
                                    .find(|g| g.feature == f.feature)
                                    .is_some_and(|g| !g.significant)
                            })
                            .map(|f| format!("feature {}", f.feature)),
                    )
                    .collect();
                (bic_b - bic, gap_b, improved)
            }
        };
        Candidate {
            effect: effect.to_string(),
            params: h.params,
            chi2,
            n_params: k,
            delta_bic,
            gap_before_um: gap_before,
            gap_after_um: gap_after,
            shrink_pct: if gap_before > 0.0 {
                100.0 * (1.0 - gap_after / gap_before)
            } else {
                0.0
            },
            phases_improved,
            features,
            whiteness,
            consistent_with_noise: consistent,
            statistically_consistent: statistically,
            within_systematic_floor: within_floor,
            gap_p1_um: gap_p1,
            effect_rms_um: effect_dx,
            effect_p1_rms_um: effect_p1,
            effect_above_floor: above_floor,
            evaluations: h.evaluations,
            motion_s: h.times.motion_s,
            optics_s: h.times.optics_s,
            engine: h.engine,
            wall_s,
        }
    }
}

/// `specs` started at the baseline optimum where it has their key, and a
/// term's own values at the base scene's where that lies in the box (its
/// neutral, e.g. no stage overshoot, no pretension): the start of the
/// candidate's LM run is then the baseline's optimum itself, so such a
/// nested hypothesis never ends worse than the baseline. A neutral outside
/// the box (the rigid globe, 0 Hz standing for ∞) keeps the box's default
/// start: clamping it would start at the opposite extreme.
fn started_at(specs: &[ParamSpec], baseline: &Fitted, base: &Scene) -> Vec<ParamSpec> {
    specs
        .iter()
        .map(|p| {
            let start = match baseline.report.param(&p.key) {
                Some(r) => Some(r.value),
                None => crate::scene::keys::get_si(base, &p.key)
                    .ok()
                    .filter(|v| *v >= p.lo_si && *v <= p.hi_si),
            };
            start
                .and_then(|v| p.clone().with_start(v).ok())
                .unwrap_or_else(|| p.clone())
        })
        .collect()
}

/// The Levenberg–Marquardt stops of a diagnosis' fits: looser than a
/// stand-alone fit's (1e-10/1e-12), because a hypothesis is compared by
/// its χ², and a relative χ² change of 1e-8 is 10⁻⁶ of the ΔBIC threshold
/// at these χ² (≈ n = 10²…10³).
fn screening_lm() -> crate::fit::LmOptions {
    crate::fit::LmOptions {
        gtol: 1e-6,
        xtol: 1e-8,
        ftol: 1e-8,
        ..crate::fit::LmOptions::default()
    }
}

/// The baseline's fit settings: the default multi-start, no profiles.
fn baseline_options() -> FitOptions {
    FitOptions {
        profile: false,
        lm: screening_lm(),
        ..FitOptions::default()
    }
}

/// The fit settings of the candidates: a smaller multi-start than a
/// stand-alone fit (the baseline's values are the start), no profiles
/// (Wald intervals in the ranking). `n_physical`: the parameters the
/// design spans (the nuisances are projected, see `fit::global`).
fn candidate_options(n_physical: usize) -> FitOptions {
    FitOptions {
        profile: false,
        lm: screening_lm(),
        global: Some(crate::fit::GlobalOptions {
            n_seeds: 16 + 8 * n_physical,
            n_refine: 2,
            seed: 0,
        }),
        ..FitOptions::default()
    }
}

/// The terms a request tests (fast-model terms), their fit parameters,
/// and the ones it lists as untested.
struct Plan {
    tested: Vec<&'static EffectTerm>,
    term_params: Vec<Vec<ParamSpec>>,
    /// Terms for the full model's screening, and their parameters.
    full: Vec<&'static EffectTerm>,
    full_params: Vec<Vec<ParamSpec>>,
    untested: Vec<Untested>,
}

fn plan(request: &DiagnosisRequest) -> Result<Plan, DiagnosisError> {
    let base = &request.scene;
    // the candidates: registry terms, fast ones tested, the rest listed
    let names: Vec<&str> = if request.candidates.is_empty() {
        REGISTRY.iter().map(|t| t.name).collect()
    } else {
        request.candidates.iter().map(String::as_str).collect()
    };
    let mut tested: Vec<&'static EffectTerm> = Vec::new();
    let mut full: Vec<&'static EffectTerm> = Vec::new();
    let mut untested = Vec::new();
    for name in names {
        let t = term(name).ok_or_else(|| DiagnosisError::Term {
            name: name.into(),
            reason: format!(
                "not in the registry (known: {})",
                REGISTRY
                    .iter()
                    .map(|t| t.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
        if t.fast {
            tested.push(t);
        } else if request.full_screening {
            full.push(t);
        } else {
            untested.push(Untested {
                effect: t.name.into(),
                reason: "needs the full FE model, and the full screening is off".into(),
            });
        }
    }
    for p in &request.baseline {
        if !fast_supports(&p.key) {
            return Err(DiagnosisError::Term {
                name: p.key.clone(),
                reason: "a baseline parameter the fast model does not represent (the diagnosis runs on the fast model)".into(),
            });
        }
    }
    let mut term_params = Vec::new();
    for t in &tested {
        term_params.push(term_specs(t, base)?);
    }
    let mut full_params = Vec::new();
    for t in &full {
        full_params.push(term_specs(t, base)?);
    }
    Ok(Plan {
        tested,
        term_params,
        full,
        full_params,
        untested,
    })
}

/// Builds the fast model a diagnosis of `request` runs on: one model for
/// the box of the baseline's and every tested term's parameters. Requests
/// with the same scene, overrides, baseline and candidates can share it
/// (`bench diagnose` builds it once for all its recordings).
pub fn diagnosis_fast_model(
    request: &DiagnosisRequest,
    progress: &Progress,
) -> Result<Arc<FastModel>, DiagnosisError> {
    let plan = plan(request)?;
    let mut ranges: Vec<KeyRange> = request.baseline.iter().map(key_range).collect();
    for specs in &plan.term_params {
        ranges.extend(specs.iter().map(key_range));
    }
    progress.report(0.0, "diagnosis: building the fast model");
    let training =
        training_scenes(&request.scene, &ranges, request.training_interior).map_err(|e| {
            DiagnosisError::Term {
                name: "training scenes".into(),
                reason: e.to_string(),
            }
        })?;
    let forward = ForwardRequest {
        scene: request.scene.clone(),
        scene_dir: None,
        mesh: None,
        overrides: request.overrides.clone(),
        model: ModelKind::Full,
    };
    Ok(Arc::new(FastModel::build(
        &forward,
        &training,
        &request.fast_options,
        &crate::fsi::NoControl,
    )?))
}

/// Runs the diagnosis of `request` (see the module doc of `diagnosis`),
/// building its fast model first.
pub fn diagnose(
    request: &DiagnosisRequest,
    progress: &Progress,
) -> Result<Diagnosis, DiagnosisError> {
    let fast = diagnosis_fast_model(request, progress)?;
    diagnose_with(request, &fast, progress)
}

/// How a consistent hypothesis is consistent, for the verdict's reason.
fn consistency(c: &Candidate) -> &'static str {
    if c.statistically_consistent {
        "consistent with noise"
    } else {
        "within the chain's systematic floor (not white noise, but no larger than the detector's systematic error)"
    }
}

/// Screens `terms` on the full model within the request's run budget (a
/// reserve of two runs per held-out recording kept for a screened
/// verdict's held-out check); terms left out or failing go to `untested`.
fn screen_all(
    input: &ScreenInput,
    terms: &[&'static EffectTerm],
    params: &[Vec<ParamSpec>],
    request: &DiagnosisRequest,
    progress: &Progress,
    untested: &mut Vec<Untested>,
) -> (Vec<Screened>, Option<FullScreening>) {
    let clock = Instant::now();
    // the baseline's space-mapping run counts against the budget
    let reserve = 2 * request.held_out.len() + usize::from(request.space_mapping);
    let reference = match Reference::new(input, progress) {
        Ok(r) => r,
        Err(e) => {
            for t in terms {
                untested.push(Untested {
                    effect: t.name.into(),
                    reason: format!("the full model's run at the baseline failed: {e}"),
                });
            }
            return (Vec::new(), None);
        }
    };
    let mut runs = reference.full_runs;
    let mut screened = Vec::new();
    let mut names = Vec::new();
    for (t, specs) in terms.iter().zip(params) {
        let need = Reference::runs_needed(t);
        if runs + need + reserve > request.max_full_runs {
            untested.push(Untested {
                effect: t.name.into(),
                reason: format!(
                    "the full-run budget ({} runs, {runs} used, {reserve} kept for the held-out check) leaves no room for its {need}",
                    request.max_full_runs
                ),
            });
            continue;
        }
        match reference.screen(input, t, specs, progress) {
            Ok(sc) => {
                runs += sc.full_runs;
                names.push(t.name.to_string());
                screened.push(sc);
            }
            Err(e) => {
                runs += need;
                untested.push(Untested {
                    effect: t.name.into(),
                    reason: format!("its full-model screening failed: {e}"),
                });
            }
        }
    }
    let summary = FullScreening {
        terms: names,
        runs,
        wall_s: clock.elapsed().as_secs_f64(),
    };
    (screened, Some(summary))
}

/// As [`diagnose`] on a fast model already built by
/// [`diagnosis_fast_model`] for an equivalent request.
pub fn diagnose_with(
    request: &DiagnosisRequest,
    fast: &Arc<FastModel>,
    progress: &Progress,
) -> Result<Diagnosis, DiagnosisError> {
    let clock = Instant::now();
    let base = &request.scene;
    let Plan {
        tested,
        term_params,
        full,
        full_params,
        untested,
    } = plan(request)?;
    let fast_build = fast.parametric().build.clone();
    // the target and the noise
    let channels = recording_channels(
        &request.target,
        request.window_s,
        request.use_p1,
        1e-3 * request.p1_floor_um,
    )?;
    let tau = channels.target.times_s().expect("a trace").to_vec();
    let data = channels.target.values().to_vec();
    let sigma = channels.target.sigma().to_vec();
    let n_dx = channels.n_dx();
    let exposure = request.target.exposure_s;
    let options = baseline_options();
    progress.report(0.1, "diagnosis: baseline fit");
    let mut baseline_params = request.baseline.clone();
    baseline_params.extend(nuisances(&channels));
    let t0 = Instant::now();
    let mut base_fit = fit_hypothesis(
        base,
        fast,
        &baseline_params,
        &channels,
        exposure,
        &options,
        None,
        progress,
    )?;
    // the fast model corrected by the full one at the baseline's optimum,
    // and the baseline refitted on it from there
    let mut correction = None;
    let mut baseline_mapping = None;
    if request.space_mapping {
        progress.report(
            0.12,
            "diagnosis: full FE run at the baseline (space mapping)",
        );
        let c = Instant::now();
        let defect = motion_defect_at(&base_fit.scene, fast, &request.overrides)?;
        let full_run_s = c.elapsed().as_secs_f64();
        let chi2_fast = base_fit.report.chi2;
        let restart = started_at(&baseline_params, &base_fit, base);
        base_fit = fit_hypothesis(
            base,
            fast,
            &restart,
            &channels,
            exposure,
            &options,
            Some(&defect),
            progress,
        )?;
        let (dec_mm, tilt_deg) = defect.peak();
        baseline_mapping = Some(BaselineMapping {
            full_run_s,
            peak_defect_dec_um: 1e3 * dec_mm,
            peak_defect_tilt_deg: tilt_deg,
            chi2_fast,
            chi2_corrected: base_fit.report.chi2,
        });
        correction = Some(defect);
    }
    let base_wall = t0.elapsed().as_secs_f64();
    // the measured noise of Δx (the P1 σ is measured already)
    let z0: Vec<f64> = (0..n_dx)
        .map(|i| (data[i] - base_fit.prediction_mm[i]) / sigma[i])
        .collect();
    let s = noise_scale(&z0).unwrap_or(1.0).max(1e-3);
    let ctx = Context {
        fast: fast.clone(),
        correction,
        sigma_eff: (0..sigma.len())
            .map(|i| if i < n_dx { sigma[i] * s } else { sigma[i] })
            .collect(),
        n: data.len() as f64,
        channels,
        tau,
        data,
        n_dx,
        dx_floor_um: request.dx_floor_um,
        p1_floor_um: if request.use_p1 {
            request.p1_floor_um
        } else {
            0.0
        },
    };
    // where
    let commanded = trapezoid_profile(&base.rotation).ok_or_else(|| DiagnosisError::Term {
        name: "rotation".into(),
        reason: "the diagnosis needs the trapezoidal profile (its phases)".into(),
    })?;
    let spans = phases(
        &commanded,
        commanded.end_s(),
        &ctx.tau[..n_dx],
        &base_fit.prediction_mm[..n_dx],
    );
    let where_ = channel_table(&ctx, &spans, &base_fit.prediction_mm);
    let baseline_keys: Vec<String> = request.baseline.iter().map(|p| p.key.clone()).collect();
    let baseline = ctx.summarise(
        "baseline",
        &base_fit,
        &baseline_keys,
        None,
        &spans,
        base_wall,
    );
    let bic_base = baseline.chi2 + baseline.n_params as f64 * ctx.n.ln();
    // which: every tested term, then pairs with the best
    let fit_candidate =
        |name: &str, term_specs: &[ParamSpec]| -> Result<(Candidate, Outcome), DiagnosisError> {
            let mut params = request.baseline.clone();
            params.extend(term_specs.iter().cloned());
            params.extend(nuisances(&ctx.channels));
            let params = started_at(&params, &base_fit, base);
            let keys: Vec<String> = params
                .iter()
                .filter(|p| !p.nuisance)
                .map(|p| p.key.clone())
                .collect();
            let c = Instant::now();
            let options = candidate_options(keys.len());
            let fitted = fit_hypothesis(
                base,
                &ctx.fast,
                &params,
                &ctx.channels,
                exposure,
                &options,
                ctx.correction.as_ref(),
                progress,
            )?;
            let cand = ctx.summarise(
                name,
                &fitted,
                &keys,
                Some((&base_fit, &where_, bic_base, &baseline.features)),
                &spans,
                c.elapsed().as_secs_f64(),
            );
            let outcome = Outcome {
                scene: fitted.scene,
                prediction_mm: fitted.prediction_mm,
                fast: true,
            };
            Ok((cand, outcome))
        };
    let mut ranking: Vec<(Candidate, Outcome)> = Vec::new();
    let total = tested.len() + 1;
    let mut untested = untested;
    // the candidates' fits are independent: spread over the request's
    // threads, results in registry order (the same for any thread count)
    let fits = crate::parallel::map_in_order(tested.len(), request.threads, &|k| {
        progress.report(
            0.15 + 0.7 * k as f64 / total as f64,
            &format!("diagnosis: candidate {}", tested[k].name),
        );
        fit_candidate(tested[k].name, &term_params[k])
    });
    for (t, fitted) in tested.iter().zip(fits) {
        // a candidate whose fit fails (e.g. a start where the pattern is
        // lost) is reported, not the end of the diagnosis
        match fitted {
            Ok(c) => ranking.push(c),
            Err(e) => untested.push(Untested {
                effect: t.name.into(),
                reason: format!("its fit failed: {e}"),
            }),
        }
    }
    // the terms only the full model represents: screened (`screen`)
    let full_screening = if full.is_empty() {
        None
    } else {
        progress.report(0.7, "diagnosis: full-model screening");
        let input = ScreenInput {
            base,
            fast: &ctx.fast,
            specs: &baseline_params,
            baseline: &base_fit,
            channels: &ctx.channels,
            data: &ctx.data,
            sigma: &ctx.sigma_eff,
            exposure_s: exposure,
            overrides: &request.overrides,
        };
        let (screened, summary) = screen_all(
            &input,
            &full,
            &full_params,
            request,
            progress,
            &mut untested,
        );
        for sc in screened {
            let hypothesis = Hypothesis {
                prediction_mm: &sc.prediction_mm,
                n_params: sc.n_params,
                params: sc.params.clone(),
                evaluations: sc.full_runs,
                times: crate::fit::scene_model::EvaluationTimes {
                    evaluations: sc.full_runs,
                    motion_s: sc.wall_s,
                    ..Default::default()
                },
                engine: "full screen",
            };
            let cand = ctx.summarise_hypothesis(
                &sc.effect,
                hypothesis,
                Some((&base_fit, &where_, bic_base, &baseline.features)),
                &spans,
                sc.wall_s,
            );
            let outcome = Outcome {
                scene: sc.scene,
                prediction_mm: sc.prediction_mm,
                fast: false,
            };
            ranking.push((cand, outcome));
        }
        summary
    };
    ranking.sort_by(|a, b| b.0.delta_bic.total_cmp(&a.0.delta_bic));
    let nameable = |c: &Candidate| {
        c.delta_bic >= request.delta_bic_threshold
            && c.consistent_with_noise
            && c.effect_above_floor
    };
    let best_single_ok = ranking.first().is_some_and(|(c, _)| nameable(c));
    // pairs: the best fast-model term with each other one that gains
    // (a second effect can rank low alone when the first hides it), fitted
    // in parallel
    let fast_gains: Vec<(String, f64)> = ranking
        .iter()
        .filter(|(_, o)| o.fast)
        .map(|(c, _)| (c.effect.clone(), c.delta_bic))
        .collect();
    if let [(a, _), rest @ ..] = &fast_gains[..]
        && !best_single_ok
    {
        let partners: Vec<&String> = rest
            .iter()
            .filter(|(_, gain)| *gain > 0.0)
            .map(|(b, _)| b)
            .collect();
        let mut pairs = Vec::new();
        for b in partners {
            let mut specs = Vec::new();
            for name in [a, b] {
                let t = term(name).expect("a registry term");
                specs.extend(term_specs(t, base)?);
            }
            pairs.push((format!("{a}+{b}"), specs));
        }
        let fits = crate::parallel::map_in_order(pairs.len(), request.threads, &|k| {
            progress.report(0.85, &format!("diagnosis: pair {}", pairs[k].0));
            fit_candidate(&pairs[k].0, &pairs[k].1)
        });
        for ((pair, _), fitted) in pairs.iter().zip(fits) {
            match fitted {
                Ok(c) => ranking.push(c),
                Err(e) => untested.push(Untested {
                    effect: pair.clone(),
                    reason: format!("its fit failed: {e}"),
                }),
            }
        }
        ranking.sort_by(|a, b| b.0.delta_bic.total_cmp(&a.0.delta_bic));
    }
    // the verdict
    let bics: Vec<f64> = std::iter::once(0.0)
        .chain(ranking.iter().map(|(c, _)| -c.delta_bic))
        .collect();
    let best_bic = bics.iter().cloned().fold(f64::INFINITY, f64::min);
    let weights: Vec<f64> = bics.iter().map(|b| (-(b - best_bic) / 2.0).exp()).collect();
    let wsum: f64 = weights.iter().sum();
    let thr = request.delta_bic_threshold;
    let named = ranking.iter().enumerate().find(|(_, (c, _))| nameable(c));
    let verdict = if let Some((i, (c, _))) = named {
        Verdict {
            effect: c.effect.clone(),
            params: c.params.clone(),
            confidence: weights[i + 1] / wsum,
            reason: format!(
                "ΔBIC {:.1} over the baseline; the residual left is {} (χ² {:.0} for {} samples, systematic part {:.2} µm)",
                c.delta_bic,
                consistency(c),
                c.chi2,
                ctx.n,
                c.gap_after_um
            ),
        }
    } else if baseline.consistent_with_noise
        && ranking
            .iter()
            .all(|(c, _)| c.delta_bic < thr || !c.effect_above_floor)
    {
        Verdict {
            effect: "none".into(),
            params: baseline.params.clone(),
            confidence: weights[0] / wsum,
            reason: format!(
                "the baseline fit is {} (χ² {:.0} for {} samples, systematic part {:.2} µm) and no term gains ΔBIC ≥ {thr} with an effect above the chain's systematic floor",
                consistency(&baseline),
                baseline.chi2,
                ctx.n,
                baseline.gap_after_um
            ),
        }
    } else {
        let left: Vec<String> = where_
            .iter()
            .filter(|p| p.significant)
            .map(|p| format!("{} ({:.1} µm RMS)", p.phase.name(), p.rms_um))
            .collect();
        let best = ranking.first().map_or("no candidate".to_string(), |(c, _)| {
            format!(
                "the best, {}, gains ΔBIC {:.1} and shrinks the gap by {:.0} % but leaves a residual that is not noise",
                c.effect, c.delta_bic, c.shrink_pct
            )
        });
        Verdict {
            effect: "unexplained".into(),
            params: BTreeMap::new(),
            confidence: f64::NAN,
            reason: format!(
                "no term or pair brings the residual to the noise: {best}; significant misfit in {}",
                if left.is_empty() {
                    "no single phase".to_string()
                } else {
                    left.join(", ")
                }
            ),
        }
    };
    // how much, on held-out recordings
    let best = ranking
        .iter()
        .find(|(c, _)| c.effect == verdict.effect)
        .or(ranking.first());
    let held_out = if request.held_out.is_empty() {
        None
    } else {
        progress.report(0.9, "diagnosis: held-out recordings");
        let (after_scene, after_fast) = match (&verdict.effect[..], best) {
            ("none", _) | ("unexplained", _) | (_, None) => (base_fit.scene.clone(), true),
            (_, Some((_, f))) => (f.scene.clone(), f.fast),
        };
        // a screened term runs on the full model, and so does its
        // baseline then (the same footing before and after)
        let engine = || {
            if after_fast {
                Engine::Fast(fast.clone())
            } else {
                Engine::Full(request.overrides.clone())
            }
        };
        let mut per = Vec::new();
        for rec in &request.held_out {
            let c = recording_channels(
                rec,
                request.window_s,
                request.use_p1,
                1e-3 * request.p1_floor_um,
            )?;
            let k = c.n_dx();
            let values = &c.target.values()[..k];
            let s_eff: Vec<f64> = c.target.sigma()[..k].iter().map(|v| v * s).collect();
            // the fast model's correction holds for this eye's motion, not
            // for one recording's: it applies to the held-out fits too
            let correction = if after_fast {
                ctx.correction.as_ref()
            } else {
                None
            };
            let before = held_out_fit(
                &base_fit.scene,
                engine(),
                &c,
                rec.exposure_s,
                correction,
                progress,
            )?;
            let after = held_out_fit(
                &after_scene,
                engine(),
                &c,
                rec.exposure_s,
                correction,
                progress,
            )?;
            per.push([
                gap_um(values, &before.prediction_mm[..k], &s_eff),
                gap_um(values, &after.prediction_mm[..k], &s_eff),
            ]);
        }
        Some(HeldOut {
            recordings: per.len(),
            gap_before_um: median(&per.iter().map(|p| p[0]).collect::<Vec<_>>()),
            gap_after_um: median(&per.iter().map(|p| p[1]).collect::<Vec<_>>()),
            per_recording: per,
        })
    };
    let evaluations =
        baseline.evaluations + ranking.iter().map(|(c, _)| c.evaluations).sum::<usize>();
    let traces = DiagnosisTraces {
        tau_s: ctx.tau[..n_dx].to_vec(),
        data_mm: ctx.data[..n_dx].to_vec(),
        sigma_mm: ctx.sigma_eff[..n_dx].to_vec(),
        baseline_mm: base_fit.prediction_mm[..n_dx].to_vec(),
        best_mm: best.map_or(&base_fit.prediction_mm, |(_, f)| &f.prediction_mm)[..n_dx].to_vec(),
        best_effect: best.map_or("baseline".into(), |(c, _)| c.effect.clone()),
    };
    Ok(Diagnosis {
        n_data: ctx.n as usize,
        n_p1: ctx.data.len() - n_dx,
        noise_scale: s,
        where_features: baseline.features.clone(),
        baseline,
        where_,
        ranking: ranking.into_iter().map(|(c, _)| c).collect(),
        untested,
        verdict,
        held_out,
        fast_build,
        full_screening,
        baseline_mapping,
        evaluations,
        wall_s: clock.elapsed().as_secs_f64(),
        traces,
    })
}
