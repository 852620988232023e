//! Profile-likelihood intervals.
//!
//! For parameter `k` the profile is `χ²_p(z_k) = min over the others of χ²`
//! (a Levenberg–Marquardt run with `z_k` held, warm-started from the previous
//! profile point moved along the covariance's conditional slope
//! `Σ_jk/Σ_kk`). The interval is where the profile crosses
//!
//! ```text
//! Δχ²(z_k) = χ²_p(z_k) − χ²_min = c,   c = t²_{ν, 0.975} · s²   (scaled covariance)
//!                                      c = χ²_{1, 0.95}           (σ taken as known)
//! ```
//!
//! (`t²_{ν,0.975}` is the F(1, ν) quantile, the finite-sample form of
//! `χ²_{1,0.95} = 3.84` for an estimated `s² = χ²_red`; lmfit's
//! `conf_interval` uses the same F test.) On each side the search steps out
//! from the optimum, first by the Wald half-width, then by the secant of
//! `h = √Δχ² − √c` through the optimum (exact for a quadratic profile; at
//! least 1.05×, at most 4× as far), until `Δχ² ≥ c` or the box is reached;
//! a crossing is then refined by Illinois false position on `h` to
//! `|Δχ² − c| ≤ 1e-3 c`. If the box is reached first the end is the
//! bound and `hits_bound` is set. If a profile point falls below the optimum
//! the fit had not found the minimum; this is returned for the report to say.

use super::lm::{LmError, LmOptions, levenberg_marquardt};
use super::objective::{Difference, Objective};

/// The Gauss–Newton decrement tolerance (× χ²/ν) of a profile point's fit.
const PROFILE_CHI2_RED_TOL: f64 = 1e-4;

/// One side of an interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ProfileEnd {
    pub z: f64,
    pub hits_bound: bool,
}

/// A profile: both ends and the points visited `(z_k, Δχ²)`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Profile {
    pub lo: ProfileEnd,
    pub hi: ProfileEnd,
    pub points: Vec<(f64, f64)>,
    /// Lowest χ² met on the profile if below the optimum's (by > 1e-6 relative), with its z.
    pub better: Option<(f64, Vec<f64>)>,
    /// True if some profile point's LM did not converge.
    pub unconverged: bool,
}

/// Profile parameter `k` from the optimum `z_hat` (χ² `chi2_min`), crossing at `c`;
/// `wald_z` is the Wald half-width in the unit box (a first step);
/// `slopes[j]` = `Σ_jk / Σ_kk` of the covariance (0 for `k` itself, or all
/// 0 when unknown) predicts how the others' optimum moves with `z_k`, so
/// each profile point's LM starts near its answer.
#[allow(clippy::too_many_arguments)]
pub(crate) fn profile_parameter(
    obj: &Objective,
    z_hat: &[f64],
    chi2_min: f64,
    k: usize,
    c: f64,
    wald_z: f64,
    slopes: &[f64],
    lm: &LmOptions,
) -> Result<Profile, LmError> {
    let n = z_hat.len();
    let others: Vec<usize> = (0..n).filter(|&j| j != k).collect();
    // A profile point's χ² is needed to 1e-3·c (≥ 3.8e-3 s²), so its LM
    // may stop once a Gauss–Newton step would gain less than 1e-4 s²; its
    // Jacobian only steers that descent (the χ² itself is evaluated), so
    // forward differences (half the evaluations) are enough.
    let lm = &LmOptions {
        chi2_red_tol: lm.chi2_red_tol.max(PROFILE_CHI2_RED_TOL),
        difference: Difference::Forward,
        ..lm.clone()
    };
    let mut points = vec![(z_hat[k], 0.0)];
    let mut better: Option<(f64, Vec<f64>)> = None;
    let mut unconverged = false;
    // Δχ² at z_k, the others' optimum there; warm-started from `warm`
    // moved along the covariance's conditional slopes.
    let mut evaluate = |zk: f64, warm: &[f64]| -> Result<(f64, Vec<f64>), LmError> {
        let mut z0 = warm.to_vec();
        for &j in &others {
            let slope = slopes.get(j).copied().unwrap_or(0.0);
            if slope.is_finite() {
                z0[j] = (warm[j] + slope * (zk - warm[k])).clamp(0.0, 1.0);
            }
        }
        z0[k] = zk;
        let res = levenberg_marquardt(obj, &z0, &others, lm)?;
        unconverged |= !res.stop.converged();
        let delta = res.chi2 - chi2_min;
        points.push((zk, delta));
        if delta < -1e-6 * chi2_min.max(1e-12) && better.as_ref().is_none_or(|(b, _)| res.chi2 < *b)
        {
            better = Some((res.chi2, res.z.clone()));
        }
        Ok((delta, res.z))
    };
    // h(z) = √Δχ² − √c is linear in z_k for a quadratic profile: its
    // roots are found by a secant step from the optimum, then false
    // position (Illinois) on h; Δχ² itself would bend the secant.
    let h = |delta: f64| delta.max(0.0).sqrt() - c.sqrt();
    let tolerance = 1e-3 * c;
    let first_step = if wald_z.is_finite() && wald_z > 0.0 {
        wald_z.clamp(1e-6, 0.25)
    } else {
        0.02
    };
    let mut ends = [ProfileEnd {
        z: 0.0,
        hits_bound: true,
    }; 2];
    for (side, direction) in [(0usize, -1.0f64), (1, 1.0)] {
        let bound = if direction < 0.0 { 0.0 } else { 1.0 };
        // (z, Δχ², others' z) of the last point inside the interval.
        let mut inside = (z_hat[k], 0.0, z_hat.to_vec());
        let mut zk = (z_hat[k] + direction * first_step).clamp(0.0, 1.0);
        let mut crossing: Option<f64> = None;
        let mut outside: Option<(f64, f64)> = None;
        while (inside.0 - bound).abs() > 0.0 {
            let (delta, z) = evaluate(zk, &inside.2)?;
            if (delta - c).abs() <= tolerance {
                crossing = Some(zk);
                break;
            }
            if delta > c {
                outside = Some((zk, delta));
                break;
            }
            inside = (zk, delta, z);
            // the secant of h through the optimum (h = −√c) and this point,
            // at most 4× as far out
            let reach = (inside.0 - z_hat[k]).abs();
            let predicted = if delta > 0.0 {
                reach * (c / delta).sqrt()
            } else {
                4.0 * reach
            };
            zk =
                (z_hat[k] + direction * predicted.clamp(1.05 * reach, 4.0 * reach)).clamp(0.0, 1.0);
        }
        if let Some(z) = crossing {
            ends[side] = ProfileEnd {
                z,
                hits_bound: false,
            };
            continue;
        }
        let Some(out) = outside else {
            ends[side] = ProfileEnd {
                z: bound,
                hits_bound: true,
            };
            continue;
        };
        // Illinois false position on h between `inside` and `out`.
        let (mut a, mut fa) = (inside.0, h(inside.1));
        let (mut b, mut fb) = (out.0, h(out.1));
        let mut warm = inside.2.clone();
        let mut last_side = 0;
        let mut converged = false;
        let mut iterations = 0;
        while !converged && iterations < 40 && (b - a).abs() > 1e-9 {
            iterations += 1;
            let zk = b - fb * (b - a) / (fb - fa);
            let (delta, z) = evaluate(zk, &warm)?;
            if (delta - c).abs() <= tolerance {
                b = zk;
                converged = true;
            } else if delta < c {
                // New inside point; Illinois: halve the end kept twice.
                a = zk;
                fa = h(delta);
                warm = z;
                if last_side == -1 {
                    fb *= 0.5;
                }
                last_side = -1;
            } else {
                b = zk;
                fb = h(delta);
                if last_side == 1 {
                    fa *= 0.5;
                }
                last_side = 1;
            }
        }
        let z_cross = if converged {
            b
        } else {
            // Not refined to tolerance: interpolate between the bracket ends.
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            (b - fb * (b - a) / (fb - fa)).clamp(lo, hi)
        };
        ends[side] = ProfileEnd {
            z: z_cross,
            hits_bound: false,
        };
    }
    points.sort_by(|p, q| p.0.total_cmp(&q.0));
    Ok(Profile {
        lo: ends[0],
        hi: ends[1],
        points,
        better,
        unconverged,
    })
}
