//! Global first stage: deterministic multi-start.
//!
//! `n_seeds` points fill the unit box with a Halton sequence (bases the first
//! `n` primes, point `i` has coordinate `j` = the radical inverse of `i` in base
//! `p_j`), shifted modulo 1 by a Cranley–Patterson rotation drawn from `seed`
//! (SplitMix64), so runs are reproducible and different seeds give different
//! designs. χ² is evaluated at every point; Levenberg–Marquardt is then run
//! from the user's start and from the `n_refine` best seeds that are at least
//! `0.05` (box fraction, ∞-norm) from each other, each to a screening
//! tolerance (within 0.1 standard errors of its local optimum: a
//! Gauss–Newton decrement below 1 % of χ²/ν); the lowest χ² wins and only
//! it is converged to the caller's tolerances.
//!
//! The design spans the **physical** parameters only: a nuisance keeps
//! its start value (for the diagnosis: the baseline fit's optimum), and a
//! nuisance the model declares an additive offset of a block of outputs
//! ([`AdditiveOffset`], e.g. the Δx baseline) is set at each design point to
//! its weighted least-squares value, in closed form (variable projection:
//! no extra evaluation). Spread over the offsets' boxes (±0.5 mm for a
//! Δx signal of a few µm), the design points would be ranked by how close
//! their random offsets fell to the data's, not by their physics. Without
//! nuisances the design spans every parameter, as before.
//!
//! Why multi-start rather than CMA-ES: the fits here have few parameters
//! (≤ ~10) and a few separated basins (ringing frequency, clock offset); a
//! space-filling design finds the basins in a fixed, predictable number of
//! evaluations, and LM converges fast inside each. CMA-ES would pay off for
//! many parameters or rugged objectives.

use super::lm::{LmError, LmOptions, LmResult, levenberg_marquardt};
use super::model::AdditiveOffset;
use super::objective::{EvalError, Objective};
use super::param::Scale;
use serde::Serialize;

/// Settings of the multi-start stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GlobalOptions {
    /// Number of design points; 0 means `max(64, 20 n)` (default 0).
    pub n_seeds: usize,
    /// LM runs from the best distinct seeds, besides the user's start (default 3).
    pub n_refine: usize,
    /// Seed of the design's random shift (default 0).
    pub seed: u64,
}

impl Default for GlobalOptions {
    fn default() -> Self {
        Self {
            n_seeds: 0,
            n_refine: 3,
            seed: 0,
        }
    }
}

/// One local minimum found by the stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalMinimum {
    pub chi2: f64,
    /// SI parameter values.
    pub x_si: Vec<f64>,
}

const PRIMES: [u64; 20] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71,
];

fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut value, mut factor) = (0.0, 1.0 / base as f64);
    while i > 0 {
        value += (i % base) as f64 * factor;
        i /= base;
        factor /= base as f64;
    }
    value
}

fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The shifted Halton design: `count` points in `[0, 1)^dim`.
pub fn halton_design(count: usize, dim: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed;
    let shift: Vec<f64> = (0..dim).map(|_| splitmix(&mut state)).collect();
    (1..=count as u64)
        .map(|i| {
            (0..dim)
                .map(|j| {
                    // Bases beyond the table: the j-th odd number, still coprime enough for a few extra dims.
                    let base = PRIMES.get(j).copied().unwrap_or(2 * j as u64 + 1);
                    (radical_inverse(i, base) + shift[j]).fract()
                })
                .collect()
        })
        .collect()
}

/// Run the stage from `z_start` (all parameters free). Returns the best LM
/// result and every distinct minimum found.
pub(crate) fn multi_start(
    obj: &Objective,
    z_start: &[f64],
    opts: &GlobalOptions,
    lm: &LmOptions,
) -> Result<(LmResult, Vec<LmResult>), LmError> {
    let n = z_start.len();
    let dims = design_dims(obj);
    let count = if opts.n_seeds == 0 {
        (20 * dims.len()).max(64)
    } else {
        opts.n_seeds
    };
    let offsets = obj.model.additive_offsets();
    let mut scored: Vec<(f64, Vec<f64>)> = Vec::new();
    for (i, u) in halton_design(count, dims.len(), opts.seed)
        .into_iter()
        .enumerate()
    {
        obj.progress
            .report(i as f64 / count as f64, "fit: global design");
        let mut z = z_start.to_vec();
        for (k, &j) in dims.iter().enumerate() {
            z[j] = u[k];
        }
        match obj.chi2(&z) {
            Ok((_, r)) => scored.push(project_offsets(obj, &offsets, z, r)),
            Err(EvalError::Cancelled) => return Err(LmError::Cancelled),
            Err(EvalError::Budget) => break,
            Err(_) => {} // a failed design point is skipped
        }
    }
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut starts: Vec<Vec<f64>> = vec![z_start.to_vec()];
    for (_, z) in scored {
        if starts.len() > opts.n_refine {
            break;
        }
        let distinct = starts.iter().all(|s| {
            dims.iter()
                .map(|&j| (s[j] - z[j]).abs())
                .fold(0.0, f64::max)
                >= 0.05
        });
        if distinct {
            starts.push(z);
        }
    }
    let free: Vec<usize> = (0..n).collect();
    // Each start is descended to within 0.1 standard errors of its local
    // optimum (its basin is then known far better than the basins differ);
    // only the best is then converged to the caller's tolerances.
    let screening = LmOptions {
        chi2_red_tol: lm.chi2_red_tol.max(SCREENING_CHI2_RED_TOL),
        ..lm.clone()
    };
    let mut results: Vec<LmResult> = Vec::new();
    for (i, z0) in starts.iter().enumerate() {
        obj.progress
            .report(i as f64 / starts.len() as f64, "fit: local refinements");
        match levenberg_marquardt(obj, z0, &free, &screening) {
            Ok(r) => results.push(r),
            Err(LmError::Cancelled) => return Err(LmError::Cancelled),
            Err(e) if i == 0 => return Err(e),
            Err(_) => {} // a seed whose LM failed is dropped
        }
    }
    let best_index = (0..results.len())
        .min_by(|&a, &b| results[a].chi2.total_cmp(&results[b].chi2))
        .expect("the user's start either fails the fit or yields a result");
    obj.progress.report(1.0, "fit: converging the best start");
    match levenberg_marquardt(obj, &results[best_index].z, &free, lm) {
        Ok(r) if r.chi2 <= results[best_index].chi2 => results[best_index] = r,
        Ok(_) => {}
        Err(LmError::Cancelled) => return Err(LmError::Cancelled),
        Err(_) => {} // keep the screened result (it evaluated there already)
    }
    let best = results[best_index].clone();
    Ok((best, results))
}

/// The Gauss–Newton decrement tolerance (× χ²/ν) of the screening descents.
const SCREENING_CHI2_RED_TOL: f64 = 1e-2;

/// The parameters the design spans: the non-nuisances, or all when every
/// parameter is a nuisance.
fn design_dims(obj: &Objective) -> Vec<usize> {
    let physical: Vec<usize> = (0..obj.specs.len())
        .filter(|&j| !obj.specs[j].nuisance)
        .collect();
    if physical.is_empty() {
        (0..obj.specs.len()).collect()
    } else {
        physical
    }
}

/// `z` with every linear, nuisance additive offset moved to its weighted
/// least-squares value given the residuals `r` at `z` (clamped to its
/// box), and the χ² of the result: `r_i += g Δ/σ_i` over the offset's
/// outputs with `Δ = −Σ r_i/σ_i / (g Σ 1/σ_i²)`. The blocks of distinct
/// offsets must not overlap (they do not in the models here: one per
/// channel); an overlapping one is skipped.
fn project_offsets(
    obj: &Objective,
    offsets: &[AdditiveOffset],
    mut z: Vec<f64>,
    mut r: Vec<f64>,
) -> (f64, Vec<f64>) {
    let sigma = obj.target.sigma();
    let mut used: Vec<&std::ops::Range<usize>> = Vec::new();
    for o in offsets {
        let Some(spec) = obj.specs.get(o.param) else {
            continue;
        };
        let overlaps = used
            .iter()
            .any(|u| u.start < o.outputs.end && o.outputs.start < u.end);
        if !spec.nuisance
            || spec.scale != Scale::Linear
            || overlaps
            || o.outputs.end > r.len()
            || !(o.gain.is_finite() && o.gain != 0.0)
        {
            continue;
        }
        let (mut num, mut den) = (0.0, 0.0);
        for i in o.outputs.clone() {
            num += r[i] / sigma[i];
            den += 1.0 / (sigma[i] * sigma[i]);
        }
        if den.is_nan() || den <= 0.0 {
            continue;
        }
        let x0 = spec.from_unit(z[o.param]);
        let x1 = (x0 - num / (o.gain * den)).clamp(spec.lo_si, spec.hi_si);
        let shift = o.gain * (x1 - x0);
        for i in o.outputs.clone() {
            r[i] += shift / sigma[i];
        }
        z[o.param] = spec.to_unit(x1);
        used.push(&o.outputs);
    }
    (r.iter().map(|v| v * v).sum(), z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halton_fills_the_box_evenly_and_is_deterministic() {
        let d = halton_design(256, 3, 7);
        assert_eq!(d, halton_design(256, 3, 7));
        assert_ne!(d, halton_design(256, 3, 8));
        // Every eighth of every axis holds 256/8 = 32 points, ±2 (low discrepancy).
        for j in 0..3 {
            let mut bins = [0usize; 8];
            d.iter().for_each(|p| bins[(p[j] * 8.0) as usize] += 1);
            assert!(
                bins.iter().all(|&b| (30..=34).contains(&b)),
                "axis {j}: {bins:?}"
            );
        }
        assert!((radical_inverse(6, 2) - 0.375).abs() < 1e-15);
    }
}
