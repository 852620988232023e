//! The blind benchmark of the diagnosis: what withheld effect each
//! generated recording carries (drawn here, written apart as the truth),
//! the generator-only effects outside the registry, and the scorer.
//!
//! The recordings themselves are made by the **full chain** (full FE
//! model, exact optics, renderer, noise, detector; `overshoot-cli bench
//! diagnose`), never by the fast model that diagnoses. Classes, in a fixed
//! cycle of eight so every prefix of the datasets is balanced:
//!
//! | class | share | what is withheld |
//! |---|---:|---|
//! | `null` | 2/8 | nothing (only noise and the stop jitter) |
//! | `one` | 3/8 | one fast-model term of the registry at a random magnitude |
//! | `two` | 1/8 | two such terms at once |
//! | `outside` | 2/8 | a generator-only change the registry has no term for |
//!
//! One of every four single `stage_overshoot_deg` datasets uses synth's
//! own ringing shape (`A sin(2πft) e^(−t/τ)` after the stop, not the
//! registry's overshoot-and-return), so the term is also tested on a
//! shape it was not written with.
//!
//! Outside the registry ([`OutsideEffect`], applied to the lens pose of
//! the base motion before rendering):
//! * `lens_mode` — an extra damped mode of the lens decentration after
//!   the stop, `A e^(−τ/T) sin(2π f τ)` (f 60–140 Hz, T 8–25 ms): a
//!   structure the 2D model does not have;
//! * `lens_creep` — a slow relaxation of the decentration after the stop,
//!   `B (1 − e^(−τ/T))` (T 30–120 ms): a viscoelastic (gel-like) vitreous,
//!   which the registry does not offer yet.
//!
//! Scoring ([`score`]): top-1 accuracy (the verdict is the withheld term;
//! for pairs, top-2: both terms among the two best-ranked candidates),
//! the null false-alarm rate (a null dataset not called `none`), the
//! outside → `unexplained` rate, the relative error of each withheld
//! parameter, the median held-out gap reduction, and the time per
//! diagnosis; by class and by signal-to-noise ratio (SNR: the RMS over
//! the recording of the clean trace with the effect minus the clean trace
//! without it, over the per-frame noise σ).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::rng::Rng;

/// What a dataset withholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DatasetClass {
    Null,
    One,
    Two,
    Outside,
}

/// A generator-only effect (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "snake_case")]
pub enum OutsideEffect {
    LensMode {
        amplitude_mm: f64,
        frequency_hz: f64,
        decay_s: f64,
    },
    LensCreep {
        amplitude_mm: f64,
        time_constant_s: f64,
    },
}

impl OutsideEffect {
    /// The decentration it adds at `tau_s` after the stop (mm).
    pub fn dec_mm(&self, tau_s: f64) -> f64 {
        if tau_s <= 0.0 {
            return 0.0;
        }
        match *self {
            OutsideEffect::LensMode {
                amplitude_mm,
                frequency_hz,
                decay_s,
            } => {
                amplitude_mm
                    * (-tau_s / decay_s).exp()
                    * (2.0 * std::f64::consts::PI * frequency_hz * tau_s).sin()
            }
            OutsideEffect::LensCreep {
                amplitude_mm,
                time_constant_s,
            } => amplitude_mm * (1.0 - (-tau_s / time_constant_s).exp()),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            OutsideEffect::LensMode { .. } => "lens_mode",
            OutsideEffect::LensCreep { .. } => "lens_creep",
        }
    }
}

/// The truth of one dataset (written apart; read by the scorer only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetTruth {
    pub index: usize,
    pub class: DatasetClass,
    /// The withheld registry terms (empty for null and outside).
    pub terms: Vec<String>,
    /// The withheld scene values (SI), by scene key.
    pub values_si: BTreeMap<String, f64>,
    /// Synth's own stage ringing (deg) instead of the registry's shape.
    pub synth_stage_overshoot_deg: Option<f64>,
    pub outside: Option<OutsideEffect>,
    /// Noise seeds of the fitted and the held-out recording.
    pub seed: u64,
    pub held_out_seed: u64,
}

impl DatasetTruth {
    /// The name the verdict should give: a term, `a+b` (in either
    /// order), "none" or "unexplained".
    pub fn expected(&self) -> String {
        match self.class {
            DatasetClass::Null => "none".into(),
            DatasetClass::Outside => "unexplained".into(),
            _ => self.terms.join("+"),
        }
    }
}

/// The fast-model terms the benchmark withholds, with the ranges of their
/// values (SI; log-uniform where `log`): realistic magnitudes inside the
/// registry's search ranges, away from their edges.
/// A drawn value: scene key, low and high bound (SI), log-uniform.
type Drawn = (&'static str, f64, f64, bool);

const DRAWN: [(&str, &[Drawn]); 3] = [
    (
        "stage_overshoot_deg",
        &[
            (
                "effects.stage_overshoot",
                0.05f64.to_radians(),
                0.5f64.to_radians(),
                true,
            ),
            ("effects.stage_overshoot_frequency", 10.0, 60.0, true),
            ("effects.stage_overshoot_damping_ratio", 0.1, 0.5, false),
        ],
    ),
    (
        "globe_compliance",
        &[
            ("effects.globe_natural_frequency", 20.0, 200.0, true),
            ("effects.globe_damping_ratio", 0.1, 0.7, false),
        ],
    ),
    (
        "zonule_pretension_kpa",
        &[("zonules.pretension", 1e3, 30e3, true)],
    ),
];

fn draw(rng: &mut Rng, lo: f64, hi: f64, log: bool) -> f64 {
    if log {
        (lo.ln() + rng.uniform() * (hi.ln() - lo.ln())).exp()
    } else {
        rng.range(lo, hi)
    }
}

/// The class of dataset `index` (the cycle of the module doc).
pub fn class_of(index: usize) -> DatasetClass {
    match index % 8 {
        0 | 4 => DatasetClass::Null,
        1 | 3 | 6 => DatasetClass::One,
        5 => DatasetClass::Two,
        _ => DatasetClass::Outside,
    }
}

/// Draws dataset `index` of a benchmark seeded by `seed` (deterministic).
pub fn draw_dataset(index: usize, seed: u64) -> DatasetTruth {
    let mut rng = Rng::new(seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(index as u64 + 1)));
    let class = class_of(index);
    let mut truth = DatasetTruth {
        index,
        class,
        terms: Vec::new(),
        values_si: BTreeMap::new(),
        synth_stage_overshoot_deg: None,
        outside: None,
        seed: rng.next_u64() % 1_000_000,
        held_out_seed: rng.next_u64() % 1_000_000,
    };
    let n_terms = match class {
        DatasetClass::One => 1,
        DatasetClass::Two => 2,
        _ => 0,
    };
    let mut order: Vec<usize> = (0..DRAWN.len()).collect();
    for k in (1..order.len()).rev() {
        order.swap(k, rng.below(k + 1));
    }
    for &t in order.iter().take(n_terms) {
        let (name, params) = DRAWN[t];
        truth.terms.push(name.to_string());
        if name == "stage_overshoot_deg" && n_terms == 1 && rng.below(4) == 0 {
            let a = draw(&mut rng, params[0].1, params[0].2, true);
            truth.synth_stage_overshoot_deg = Some(a.to_degrees());
            continue;
        }
        for &(key, lo, hi, log) in params {
            truth
                .values_si
                .insert(key.to_string(), draw(&mut rng, lo, hi, log));
        }
    }
    truth.terms.sort();
    if class == DatasetClass::Outside {
        truth.outside = Some(if rng.below(2) == 0 {
            OutsideEffect::LensMode {
                amplitude_mm: draw(&mut rng, 2e-3, 10e-3, true),
                frequency_hz: draw(&mut rng, 60.0, 140.0, true),
                decay_s: draw(&mut rng, 8e-3, 25e-3, true),
            }
        } else {
            OutsideEffect::LensCreep {
                amplitude_mm: draw(&mut rng, 2e-3, 10e-3, true)
                    * if rng.below(2) == 0 { 1.0 } else { -1.0 },
                time_constant_s: draw(&mut rng, 30e-3, 120e-3, true),
            }
        });
    }
    truth
}

/// What the benchmark kept of one diagnosis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetResult {
    pub index: usize,
    pub verdict: String,
    /// The ranking's effects, best first.
    pub ranking: Vec<String>,
    /// The fitted values of the verdict (SI), by scene key.
    pub values_si: BTreeMap<String, f64>,
    /// Held-out gap before and after (µm), if measured.
    pub held_out_um: Option<[f64; 2]>,
    pub snr: f64,
    pub wall_s: f64,
    /// The error that stopped the diagnosis, if any.
    pub error: Option<String>,
}

/// One scored row (a dataset).
#[derive(Clone, Debug, Serialize)]
pub struct ScoredDataset {
    pub index: usize,
    pub class: DatasetClass,
    pub expected: String,
    pub verdict: String,
    pub correct: bool,
    /// For pairs: both withheld terms among the two best-ranked.
    pub top2: Option<bool>,
    pub snr: f64,
    /// |fitted − true| / true of each withheld value the verdict fitted.
    pub param_rel_error: BTreeMap<String, f64>,
    pub held_out_reduction_pct: Option<f64>,
    pub wall_s: f64,
}

/// The benchmark's figures (see the module doc; rates are NaN when no
/// dataset of that kind was scored).
#[derive(Clone, Debug, Serialize)]
pub struct BenchScore {
    pub datasets: usize,
    pub failed: usize,
    pub top1_snr_ge_3: f64,
    pub n_snr_ge_3: usize,
    pub top1_all_terms: f64,
    pub top2_pairs: f64,
    pub null_false_alarm: f64,
    pub outside_unexplained: f64,
    pub median_held_out_reduction_pct: f64,
    pub median_param_rel_error: f64,
    pub median_wall_s: f64,
    pub rows: Vec<ScoredDataset>,
}

fn same_effect(a: &str, b: &str) -> bool {
    let norm = |s: &str| {
        let mut v: Vec<&str> = s.split('+').collect();
        v.sort();
        v.join("+")
    };
    norm(a) == norm(b)
}

fn rate(hits: usize, n: usize) -> f64 {
    if n == 0 {
        f64::NAN
    } else {
        hits as f64 / n as f64
    }
}

/// Scores `results` against `truths` (matched by index).
pub fn score(truths: &[DatasetTruth], results: &[DatasetResult]) -> BenchScore {
    let mut rows = Vec::new();
    let mut failed = 0;
    for t in truths {
        let Some(r) = results.iter().find(|r| r.index == t.index) else {
            continue;
        };
        if r.error.is_some() {
            failed += 1;
            continue;
        }
        let expected = t.expected();
        let correct = same_effect(&r.verdict, &expected);
        let top2 = (t.class == DatasetClass::Two).then(|| {
            t.terms.iter().all(|term| {
                r.ranking.iter().take(2).any(|e| e == term) || same_effect(&r.verdict, &expected)
            })
        });
        let param_rel_error = t
            .values_si
            .iter()
            .filter_map(|(k, &v)| {
                r.values_si
                    .get(k)
                    .filter(|_| correct && v != 0.0)
                    .map(|&f| (k.clone(), ((f - v) / v).abs()))
            })
            .collect();
        let held_out_reduction_pct = r
            .held_out_um
            .filter(|h| h[0] > 0.0 && h.iter().all(|v| v.is_finite()))
            .map(|h| 100.0 * (1.0 - h[1] / h[0]));
        rows.push(ScoredDataset {
            index: t.index,
            class: t.class,
            expected,
            verdict: r.verdict.clone(),
            correct,
            top2,
            snr: r.snr,
            param_rel_error,
            held_out_reduction_pct,
            wall_s: r.wall_s,
        });
    }
    let of = |c: DatasetClass| rows.iter().filter(move |r| r.class == c);
    let terms: Vec<&ScoredDataset> = rows
        .iter()
        .filter(|r| r.class == DatasetClass::One || r.class == DatasetClass::Two)
        .collect();
    let snr3: Vec<&&ScoredDataset> = terms.iter().filter(|r| r.snr >= 3.0).collect();
    let pairs: Vec<&ScoredDataset> = of(DatasetClass::Two).collect();
    let nulls: Vec<&ScoredDataset> = of(DatasetClass::Null).collect();
    let outs: Vec<&ScoredDataset> = of(DatasetClass::Outside).collect();
    let reductions: Vec<f64> = terms
        .iter()
        .filter(|r| r.correct)
        .filter_map(|r| r.held_out_reduction_pct)
        .collect();
    let param_errors: Vec<f64> = terms
        .iter()
        .flat_map(|r| r.param_rel_error.values().copied())
        .collect();
    BenchScore {
        datasets: truths.len(),
        failed,
        top1_snr_ge_3: rate(snr3.iter().filter(|r| r.correct).count(), snr3.len()),
        n_snr_ge_3: snr3.len(),
        top1_all_terms: rate(terms.iter().filter(|r| r.correct).count(), terms.len()),
        top2_pairs: rate(
            pairs.iter().filter(|r| r.top2 == Some(true)).count(),
            pairs.len(),
        ),
        null_false_alarm: rate(nulls.iter().filter(|r| !r.correct).count(), nulls.len()),
        outside_unexplained: rate(outs.iter().filter(|r| r.correct).count(), outs.len()),
        median_held_out_reduction_pct: super::noise::median(&reductions),
        median_param_rel_error: super::noise::median(&param_errors),
        median_wall_s: super::noise::median(&rows.iter().map(|r| r.wall_s).collect::<Vec<_>>()),
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_deterministic_balanced_and_inside_their_ranges() {
        let a: Vec<DatasetTruth> = (0..64).map(|i| draw_dataset(i, 11)).collect();
        let b: Vec<DatasetTruth> = (0..64).map(|i| draw_dataset(i, 11)).collect();
        assert_eq!(a, b);
        assert_ne!(draw_dataset(1, 11), draw_dataset(1, 12));
        let count = |c| a.iter().filter(|t| t.class == c).count();
        assert_eq!(count(DatasetClass::Null), 16);
        assert_eq!(count(DatasetClass::One), 24);
        assert_eq!(count(DatasetClass::Two), 8);
        assert_eq!(count(DatasetClass::Outside), 16);
        for t in &a {
            let n = match t.class {
                DatasetClass::One => 1,
                DatasetClass::Two => 2,
                _ => 0,
            };
            assert_eq!(t.terms.len(), n, "{t:?}");
            assert_eq!(t.outside.is_some(), t.class == DatasetClass::Outside);
            for (k, &v) in &t.values_si {
                let (_, params) = DRAWN
                    .iter()
                    .find(|(_, p)| p.iter().any(|q| q.0 == k))
                    .unwrap();
                let (_, lo, hi, _) = params.iter().find(|q| q.0 == k).unwrap();
                assert!(v >= *lo && v <= *hi, "{k} = {v}");
            }
        }
        // every drawn term occurs, synth's own stage shape too
        for (name, _) in DRAWN {
            assert!(
                a.iter().any(|t| t.terms.iter().any(|x| x == name)),
                "{name}"
            );
        }
        assert!(a.iter().any(|t| t.synth_stage_overshoot_deg.is_some()));
    }

    #[test]
    fn outside_effects_start_at_the_stop() {
        let m = OutsideEffect::LensMode {
            amplitude_mm: 0.005,
            frequency_hz: 100.0,
            decay_s: 0.01,
        };
        assert_eq!(m.dec_mm(-0.01), 0.0);
        assert!((m.dec_mm(0.0025) - 0.005 * (-0.25f64).exp()).abs() < 1e-12);
        let c = OutsideEffect::LensCreep {
            amplitude_mm: 0.004,
            time_constant_s: 0.05,
        };
        assert!((c.dec_mm(10.0) - 0.004).abs() < 1e-12);
    }

    #[test]
    fn scoring_counts_each_kind() {
        let truths: Vec<DatasetTruth> = (0..8).map(|i| draw_dataset(i, 3)).collect();
        let results: Vec<DatasetResult> = truths
            .iter()
            .map(|t| DatasetResult {
                index: t.index,
                // right on everything but the first null
                verdict: if t.index == 0 {
                    "globe_compliance".into()
                } else {
                    t.expected()
                },
                ranking: t.terms.iter().rev().cloned().collect(),
                values_si: t
                    .values_si
                    .iter()
                    .map(|(k, v)| (k.clone(), 1.1 * v))
                    .collect(),
                held_out_um: Some([4.0, 1.0]),
                snr: 5.0,
                wall_s: 10.0,
                error: None,
            })
            .collect();
        let s = score(&truths, &results);
        assert_eq!(s.rows.len(), 8);
        assert_eq!(s.null_false_alarm, 0.5);
        assert_eq!(s.outside_unexplained, 1.0);
        assert_eq!(s.top1_snr_ge_3, 1.0);
        assert_eq!(s.top2_pairs, 1.0);
        assert!((s.median_param_rel_error - 0.1).abs() < 1e-9);
        assert!((s.median_held_out_reduction_pct - 75.0).abs() < 1e-9);
    }
}
