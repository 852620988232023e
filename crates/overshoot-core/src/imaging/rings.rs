//! Grouping spots into the P1 and P4 LED rings.
//!
//! The 7 LEDs sit on a semicircle, so each Purkinje image is 7 spots on an arc
//! of a circle. Method:
//!
//! 1. Candidates: the `max_candidates` spots of largest flux.
//! 2. Ring search (exhaustive RANSAC over triplets): every triplet of similar
//!    flux (|Δ ln F| ≤ `flux_gate_ln`) defines a circle; circles with radius in
//!    [`r_min_px`, `r_max_px`] score Σ (1 − (dᵢ/tol)²)·exp(−(ln Fᵢ − ln F̄)²/(2s²))
//!    over the candidates within tol = `inlier_tol_px` of the circle (dᵢ their
//!    distance to it, Fᵢ their flux, F̄ the triplet's geometric-mean flux,
//!    s = `flux_spread_ln`): an MSAC score that prefers tight rings of
//!    equally bright spots over larger mixed sets. The best ring with ≥ `min_spots` inliers is refined
//!    (Taubin + geometric fit, iterative rejection of residuals above
//!    max(`outlier_k`·1.4826·MAD, `outlier_floor_px`) (capped at the inlier
//!    tolerance), rejection of spots off the LED angle grid (the LEDs are
//!    evenly spaced: seen from the ring centre their angles are φ + k·
//!    `led_step_deg`, φ from the circular mean of the angles modulo the step;
//!    deviations above `angle_tol_deg` are foreign spots), re-admission of
//!    spots near the refined circle, at most `n_leds` spots kept), its spots
//!    removed, and the search repeated, up to `max_rings` rings.
//! 3. Labelling: P1 = the brightest ring (median spot peak; median flux when
//!    the peaks are within 5 %, as when both rings saturate). P4 = among the others,
//!    the ring whose arc opens the other way (P4 is an inverted image; its
//!    mean spot direction from its centre points against P1's) when
//!    `p4_inverted`, else the next brightest. P2/P3 clutter rings open the same
//!    way as P1 and are left unlabelled.
//! 4. Joint clean-up ([`resolve`]): spots of P1 and P4 (and free candidates)
//!    are reassigned to the ring whose circle and angle grid they fit best,
//!    and both rings refitted (guards against coincidences where a spot of
//!    one ring lies near the other's circle).
//! 5. Merged members ([`super::merged`]): members whose flux or RMS radius
//!    stand out above their ring's median (a foreign spot merged with
//!    them) are left out and the ring refitted. (Weaker merges are
//!    re-centred afterwards by [`super::deblend`], run by
//!    [`super::detect_frame`], which refits the ring with [`refit`].)
//!
//! Units: pixels.

use super::circle_fit::{fit_circle, residuals};
use super::merged::merged_members;
use super::spots::Spot;
use serde::{Deserialize, Serialize};

/// Parameters of ring grouping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RingParams {
    /// LEDs on the illuminator. Default 7.
    pub n_leds: usize,
    /// Fewest spots accepted for a ring. Default 4.
    pub min_spots: usize,
    /// Smallest ring radius [px]. Default 20.
    pub r_min_px: f64,
    /// Largest ring radius [px]. Default 250.
    pub r_max_px: f64,
    /// Distance from the circle counted as on it [px]. Default 1.0.
    pub inlier_tol_px: f64,
    /// Expected spread of ln(flux) among one ring's spots. Default 0.4.
    pub flux_spread_ln: f64,
    /// Largest |ln F − ln F̄| of a ring member (flux gate; 0.5 ≈ ×1.65).
    /// Default 0.5.
    pub flux_gate_ln: f64,
    /// Spots considered (brightest first). Default 32.
    pub max_candidates: usize,
    /// Outlier threshold in robust σ. Default 4.
    pub outlier_k: f64,
    /// Residuals below this are never outliers [px]. Default 0.3.
    pub outlier_floor_px: f64,
    /// Rings searched for. Default 4.
    pub max_rings: usize,
    /// P4's arc opens opposite to P1's. Default true.
    pub p4_inverted: bool,
    /// Angular step between neighbouring LEDs seen from the ring centre [deg]
    /// (7 LEDs evenly on a semicircle: 30); 0 disables the angle check.
    pub led_step_deg: f64,
    /// Largest deviation of a spot from the LED angle grid [deg]. Default 6.
    pub angle_tol_deg: f64,
    /// Merged-member test ([`super::merged`]): a member whose ln flux or RMS
    /// radius exceeds the ring's median by more than `merged_k` robust σ
    /// (and the floors below) is left out of the circle fit; 0 disables.
    /// Default 4.
    pub merged_k: f64,
    /// Smallest ln-flux excess counted as merged (0.12 ≈ +13 %). Default 0.12.
    pub merged_flux_excess_ln: f64,
    /// Smallest RMS-radius excess counted as merged, as a fraction of the
    /// ring's median. Default 0.1.
    pub merged_rms_excess_frac: f64,
}

impl Default for RingParams {
    fn default() -> Self {
        RingParams {
            n_leds: 7,
            min_spots: 4,
            r_min_px: 20.0,
            r_max_px: 250.0,
            inlier_tol_px: 1.0,
            flux_spread_ln: 0.4,
            flux_gate_ln: 0.5,
            max_candidates: 32,
            outlier_k: 4.0,
            outlier_floor_px: 0.3,
            max_rings: 4,
            p4_inverted: true,
            led_step_deg: 30.0,
            angle_tol_deg: 6.0,
            merged_k: 4.0,
            merged_flux_excess_ln: 0.12,
            merged_rms_excess_frac: 0.1,
        }
    }
}

/// A ring of spots and its fitted circle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RingFit {
    pub center_x_px: f64,
    pub center_y_px: f64,
    pub radius_px: f64,
    /// Standard errors of the centre [px] (from the fit residuals).
    pub sigma_x_px: f64,
    pub sigma_y_px: f64,
    pub rms_residual_px: f64,
    /// Indices into the frame's spot list.
    pub spots: Vec<usize>,
    /// Median peak of its spots [DN].
    pub median_peak: f64,
    /// Median flux of its spots [DN·px] (orders rings by brightness; unlike
    /// the peak it still separates rings when both saturate).
    pub median_flux: f64,
    /// Unit vector from the centre towards the middle of the arc.
    pub arc_direction: (f64, f64),
}

/// Rings found in one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rings {
    pub p1: Option<RingFit>,
    pub p4: Option<RingFit>,
    /// Rings found but not labelled (clutter).
    pub others: Vec<RingFit>,
}

fn circumcircle(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> Option<(f64, f64, f64)> {
    let d = 2.0 * (a.0 * (b.1 - c.1) + b.0 * (c.1 - a.1) + c.0 * (a.1 - b.1));
    if d.abs() < 1e-9 {
        return None;
    }
    let (a2, b2, c2) = (
        a.0 * a.0 + a.1 * a.1,
        b.0 * b.0 + b.1 * b.1,
        c.0 * c.0 + c.1 * c.1,
    );
    let ux = (a2 * (b.1 - c.1) + b2 * (c.1 - a.1) + c2 * (a.1 - b.1)) / d;
    let uy = (a2 * (c.0 - b.0) + b2 * (a.0 - c.0) + c2 * (b.0 - a.0)) / d;
    let r = ((a.0 - ux).powi(2) + (a.1 - uy).powi(2)).sqrt();
    Some((ux, uy, r))
}

/// Best ring among `cand` (indices into `spots`): its inlier indices.
fn search(spots: &[Spot], cand: &[usize], p: &RingParams) -> Option<Vec<usize>> {
    let n = cand.len();
    let flux: Vec<f64> = cand.iter().map(|&i| spots[i].flux.max(1e-9)).collect();
    let pos: Vec<(f64, f64)> = cand
        .iter()
        .map(|&i| (spots[i].x_px, spots[i].y_px))
        .collect();
    let lr = p.flux_gate_ln;
    let lf: Vec<f64> = flux.iter().map(|f| f.ln()).collect();
    let mut best: Option<(f64, Vec<usize>)> = None;
    let inv2s2 = 1.0 / (2.0 * p.flux_spread_ln * p.flux_spread_ln);
    let dmax = 2.0 * p.r_max_px;
    let mut inl = Vec::with_capacity(n);
    for i in 0..n {
        for j in i + 1..n {
            if (lf[i] - lf[j]).abs() > lr {
                continue;
            }
            let dij = ((pos[i].0 - pos[j].0).powi(2) + (pos[i].1 - pos[j].1).powi(2)).sqrt();
            if dij > dmax {
                continue;
            }
            for k in j + 1..n {
                if (lf[i] - lf[k]).abs() > lr || (lf[j] - lf[k]).abs() > lr {
                    continue;
                }
                let Some((ux, uy, r)) = circumcircle(pos[i], pos[j], pos[k]) else {
                    continue;
                };
                if r < p.r_min_px || r > p.r_max_px {
                    continue;
                }
                let lm = (lf[i] + lf[j] + lf[k]) / 3.0;
                inl.clear();
                let mut score = 0.0;
                for m in 0..n {
                    let df = lf[m] - lm;
                    if df.abs() > lr {
                        continue;
                    }
                    let d = ((pos[m].0 - ux).powi(2) + (pos[m].1 - uy).powi(2)).sqrt() - r;
                    if d.abs() <= p.inlier_tol_px {
                        inl.push(m);
                        let q = d / p.inlier_tol_px;
                        score += (1.0 - q * q) * (-df * df * inv2s2).exp();
                    }
                }
                let better = best.as_ref().is_none_or(|(s, _)| score > *s);
                if better && inl.len() >= p.min_spots {
                    best = Some((score, inl.iter().map(|&m| cand[m]).collect()));
                }
            }
        }
    }
    best.map(|b| b.1)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The members of `kept` whose angle about the circle centre `(cx, cy)` lies
/// on the LED angle grid (within `angle_tol_deg`); all of them when the grid
/// check is off (`led_step_deg = 0`) or fewer than 3 spots remain.
fn keep_on_angle_grid(
    spots: &[Spot],
    kept: Vec<usize>,
    cx: f64,
    cy: f64,
    p: &RingParams,
) -> Vec<usize> {
    if !(p.led_step_deg > 0.0 && kept.len() >= 3) {
        return kept;
    }
    let ar = angle_grid_residuals(spots, &kept, cx, cy, p.led_step_deg);
    kept.iter()
        .zip(&ar)
        .filter(|(_, a)| a.abs() <= p.angle_tol_deg)
        .map(|(&i, _)| i)
        .collect()
}

/// Deviation of each point's angle (about `c`) from the best-fitting grid
/// θ = φ + k·step [deg]; φ from the circular mean of the angles modulo step.
fn angle_grid_residuals(
    spots: &[Spot],
    members: &[usize],
    cx: f64,
    cy: f64,
    step_deg: f64,
) -> Vec<f64> {
    let step = step_deg.to_radians();
    let ang: Vec<f64> = members
        .iter()
        .map(|&i| (spots[i].y_px - cy).atan2(spots[i].x_px - cx))
        .collect();
    let k = std::f64::consts::TAU / step;
    let (s, c) = ang.iter().fold((0.0, 0.0), |a, t| {
        (a.0 + (k * t).sin(), a.1 + (k * t).cos())
    });
    let phi = s.atan2(c) / k;
    ang.iter()
        .map(|t| {
            let d = (t - phi) / step;
            ((d - d.round()) * step).to_degrees()
        })
        .collect()
}

/// Fit, reject outliers, re-admit nearby spots, fit again.
fn refine(
    spots: &[Spot],
    mut members: Vec<usize>,
    pool: &[usize],
    p: &RingParams,
) -> Option<RingFit> {
    let pts = |m: &[usize]| {
        m.iter()
            .map(|&i| (spots[i].x_px, spots[i].y_px))
            .collect::<Vec<_>>()
    };
    for _round in 0..4 {
        let fit = fit_circle(&pts(&members))?;
        let res = residuals(&fit.circle, &pts(&members));
        let mad = median(res.iter().map(|r| r.abs()).collect());
        let thr = (p.outlier_k * 1.4826 * mad)
            .max(p.outlier_floor_px)
            .min(p.inlier_tol_px);
        let mut kept: Vec<usize> = members
            .iter()
            .zip(&res)
            .filter(|(_, r)| r.abs() <= thr)
            .map(|(&i, _)| i)
            .collect();
        kept = keep_on_angle_grid(spots, kept, fit.circle.cx, fit.circle.cy, p);
        // Re-admit pool spots on the refined circle with similar flux.
        let lm = median(kept.iter().map(|&i| spots[i].flux.max(1e-9).ln()).collect());
        for &i in pool {
            if kept.contains(&i) {
                continue;
            }
            let d = ((spots[i].x_px - fit.circle.cx).powi(2)
                + (spots[i].y_px - fit.circle.cy).powi(2))
            .sqrt()
                - fit.circle.r;
            if d.abs() <= thr && (spots[i].flux.max(1e-9).ln() - lm).abs() <= p.flux_gate_ln {
                kept.push(i);
            }
        }
        kept = keep_on_angle_grid(spots, kept, fit.circle.cx, fit.circle.cy, p);
        if kept.len() > p.n_leds {
            let c = fit.circle;
            kept.sort_by(|&a, &b| {
                let d = |i: usize| {
                    (((spots[i].x_px - c.cx).powi(2) + (spots[i].y_px - c.cy).powi(2)).sqrt() - c.r)
                        .abs()
                };
                d(a).total_cmp(&d(b))
            });
            kept.truncate(p.n_leds);
        }
        kept.sort_unstable();
        if kept.len() < p.min_spots {
            return None;
        }
        if kept == members {
            break;
        }
        members = kept;
    }
    ring_from_members(spots, members)
}

/// The ring refitted to its members' current positions (after
/// [`super::deblend`] moved some of them).
pub(crate) fn refit(spots: &[Spot], ring: &RingFit) -> Option<RingFit> {
    ring_from_members(spots, ring.spots.clone())
}

/// Fit a ring to exactly these spots.
fn ring_from_members(spots: &[Spot], members: Vec<usize>) -> Option<RingFit> {
    let pts: Vec<(f64, f64)> = members
        .iter()
        .map(|&i| (spots[i].x_px, spots[i].y_px))
        .collect();
    let fit = fit_circle(&pts)?;
    let c = fit.circle;
    let (mut ux, mut uy) = (0.0, 0.0);
    for &(x, y) in &pts {
        let (dx, dy) = (x - c.cx, y - c.cy);
        let n = (dx * dx + dy * dy).sqrt().max(1e-12);
        ux += dx / n;
        uy += dy / n;
    }
    let un = (ux * ux + uy * uy).sqrt().max(1e-12);
    Some(RingFit {
        center_x_px: c.cx,
        center_y_px: c.cy,
        radius_px: c.r,
        sigma_x_px: fit.sigma[0],
        sigma_y_px: fit.sigma[1],
        rms_residual_px: fit.rms,
        median_peak: median(members.iter().map(|&i| spots[i].peak).collect()),
        median_flux: median(members.iter().map(|&i| spots[i].flux).collect()),
        spots: members,
        arc_direction: (ux / un, uy / un),
    })
}

/// Joint clean-up of P1 and P4: every spot of either ring (and every free
/// candidate) goes to the ring it fits best, judged by
/// cost = (radial residual / s)² + (angle-grid residual / angle_tol)², with s
/// the ring's robust radial scatter (≥ 0.02 px); free candidates join only
/// within 3 s and the angle tolerance. Both rings are refitted; the change is
/// kept only if both keep ≥ `min_spots` spots.
fn resolve(
    spots: &[Spot],
    a: &RingFit,
    b: &RingFit,
    free: &[usize],
    p: &RingParams,
) -> Option<(RingFit, RingFit)> {
    let scale = |r: &RingFit| {
        let res: Vec<f64> = r
            .spots
            .iter()
            .map(|&i| {
                ((((spots[i].x_px - r.center_x_px).powi(2)
                    + (spots[i].y_px - r.center_y_px).powi(2))
                .sqrt())
                    - r.radius_px)
                    .abs()
            })
            .collect();
        (1.4826 * median(res)).max(0.02)
    };
    let (sa, sb) = (scale(a), scale(b));
    // Leave-one-out: a member is judged against its ring fitted without it.
    let without = |r: &RingFit, i: usize| -> Option<RingFit> {
        if !r.spots.contains(&i) || r.spots.len() <= 4 {
            return None;
        }
        ring_from_members(spots, r.spots.iter().copied().filter(|&j| j != i).collect())
    };
    let cost = |r: &RingFit, s: f64, i: usize| {
        let d = ((spots[i].x_px - r.center_x_px).powi(2) + (spots[i].y_px - r.center_y_px).powi(2))
            .sqrt()
            - r.radius_px;
        let ang = if p.led_step_deg > 0.0 {
            let mut m: Vec<usize> = r.spots.iter().copied().filter(|&j| j != i).collect();
            m.push(i);
            let ar = angle_grid_residuals(spots, &m, r.center_x_px, r.center_y_px, p.led_step_deg);
            ar[m.len() - 1] / p.angle_tol_deg
        } else {
            0.0
        };
        ((d / s).powi(2) + ang * ang, (d / s).abs(), ang.abs())
    };
    let (mut ma, mut mb) = (Vec::new(), Vec::new());
    let mut all: Vec<usize> = a.spots.iter().chain(&b.spots).copied().collect();
    all.sort_unstable();
    all.dedup();
    for &i in &all {
        let ca = match without(a, i) {
            Some(r) => cost(&r, scale(&r), i).0,
            None => cost(a, sa, i).0,
        };
        let cb = match without(b, i) {
            Some(r) => cost(&r, scale(&r), i).0,
            None => cost(b, sb, i).0,
        };
        if ca <= cb { ma.push(i) } else { mb.push(i) }
    }
    // The caller's pool of free candidates is not updated between rounds:
    // a candidate taken into either ring in an earlier round is no longer
    // free (else it would enter the ring twice).
    for &i in free.iter().filter(|i| !all.contains(i)) {
        let (ca, da, aa) = cost(a, sa, i);
        let (cb, db, ab) = (cost(b, sb, i).0, cost(b, sb, i).1, cost(b, sb, i).2);
        if ca <= cb && da <= 3.0 && aa <= 1.0 {
            ma.push(i);
        } else if cb < ca && db <= 3.0 && ab <= 1.0 {
            mb.push(i);
        }
    }
    for (m, r, s) in [(&mut ma, a, sa), (&mut mb, b, sb)] {
        if m.len() > p.n_leds {
            m.sort_by(|&x, &y| cost(r, s, x).0.total_cmp(&cost(r, s, y).0));
            m.truncate(p.n_leds);
        }
        m.sort_unstable();
    }
    if ma == a.spots && mb == b.spots {
        return None;
    }
    if ma.len() < p.min_spots || mb.len() < p.min_spots {
        return None;
    }
    Some((ring_from_members(spots, ma)?, ring_from_members(spots, mb)?))
}

/// Find and label the rings of one frame.
pub fn find_rings(spots: &[Spot], p: &RingParams) -> Rings {
    let mut order: Vec<usize> = (0..spots.len()).collect();
    order.sort_by(|&a, &b| spots[b].flux.total_cmp(&spots[a].flux));
    order.truncate(p.max_candidates);
    let mut pool = order.clone();
    let mut rings: Vec<RingFit> = Vec::new();
    while rings.len() < p.max_rings && pool.len() >= p.min_spots {
        let Some(members) = search(spots, &pool, p) else {
            break;
        };
        // Members unlike the rest of their ring go back to the pool: they
        // may belong to another image whose circle crosses this one.
        match refine(spots, members.clone(), &pool, p).map(|r| without_merged(spots, r, p)) {
            Some(r) => {
                pool.retain(|i| !r.spots.contains(i));
                rings.push(r);
            }
            None => pool.retain(|i| !members.contains(i)),
        }
    }
    if rings.is_empty() {
        return Rings::default();
    }
    // Brightest first: by median peak, unless the peaks are within 5 % (e.g.
    // both rings saturate), then by median flux. Peak first keeps a large
    // diffuse P3 (big flux, low peak) from passing for P1.
    rings.sort_by(|a, b| {
        let hi = a.median_peak.max(b.median_peak).max(1e-9);
        if (a.median_peak - b.median_peak).abs() <= 0.05 * hi {
            b.median_flux.total_cmp(&a.median_flux)
        } else {
            b.median_peak.total_cmp(&a.median_peak)
        }
    });
    let p1 = rings.remove(0);
    let p4_pos = if p.p4_inverted {
        rings.iter().position(|r| {
            r.arc_direction.0 * p1.arc_direction.0 + r.arc_direction.1 * p1.arc_direction.1 < 0.0
        })
    } else if rings.is_empty() {
        None
    } else {
        Some(0)
    };
    let mut p1 = p1;
    let mut p4 = p4_pos.map(|k| rings.remove(k));
    if let Some(b) = p4.as_mut() {
        for _ in 0..3 {
            match resolve(spots, &p1, b, &pool, p) {
                Some((na, nb)) => {
                    p1 = na;
                    *b = nb;
                }
                None => break,
            }
        }
    }
    let p1 = without_merged(spots, p1, p);
    let p4 = p4.map(|r| without_merged(spots, r, p));
    Rings {
        p1: Some(p1),
        p4,
        others: rings,
    }
}

/// The ring refitted without its members merged with a foreign spot
/// ([`super::merged`]); unchanged when none is.
fn without_merged(spots: &[Spot], ring: RingFit, p: &RingParams) -> RingFit {
    let drop = merged_members(spots, &ring.spots, p);
    if drop.is_empty() {
        return ring;
    }
    let kept = ring
        .spots
        .iter()
        .copied()
        .filter(|i| !drop.contains(i))
        .collect();
    ring_from_members(spots, kept).unwrap_or(ring)
}
