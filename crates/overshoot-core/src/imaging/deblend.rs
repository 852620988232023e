//! Spot-level deblending of ring members: the light of a foreign spot
//! merged with a member is fitted and the member's centre taken from a
//! template of its ring's clean members.
//!
//! Why: a foreign spot (P2, a stray) a few pixels from a ring member merges
//! with it above the centroid level; the centroid moves towards it (P4's
//! end spots with P2 1.5–7 px away: 0.2–0.7 px, BENCHMARKS.md "Video
//! robustness"). [`super::merged`] leaves strongly merged members out of
//! the circle fit; this module corrects the weakly merged ones, below its
//! floors, and members with another spot close by.
//!
//! Which members: per ring (P1 and P4), a member is *suspect* when its
//! ln flux or RMS radius exceeds the ring's median by more than
//! max(`suspect_k`·robust σ, floor) (flux floor `suspect_flux_ln`, size
//! floor `suspect_rms_frac`·median), or when another detected spot lies
//! within `neighbour_px`. Saturated members are never touched (their
//! centre comes from the censored fit). The other, unsaturated members are
//! the ring's clean members; with fewer than `min_template_members` of
//! them nothing is done. Clean frames thus keep their results.
//!
//! Template: the clean members' pixels, background-subtracted (median of
//! each member's patch border) and normalised to unit flux, at their
//! offsets u = x − cⱼ from the member's detected centre cⱼ, are fitted by
//! least squares with a sum of concentric Gaussians
//! T(u) = Σₖ aₖ·exp(−uᵀMu / 2sₖ²), sₖ = qₖ·σ₀ (q = 2/√n, n = 16, 8, 4,
//! 2, 1: one exp per pixel), M and σ₀
//! from the clean light's second moments (det M = 1). A ring's spots are
//! images of the same LEDs through the same surfaces, so they share a
//! shape (Gaussian, doughnut, disc, motion smear); the template is
//! point-symmetric by construction, which keeps the fitted centre at a
//! symmetric spot's centre, and smooth (a first version splatted the
//! pixels into a 1-px grid: its interpolation blur, ≈ 0.6 px, left
//! 0.05–0.09 px of error on noise-free blends). (Point-symmetric deblending of the pixels
//! themselves, min(I(x), I(2c − x)) after the SDSS deblender, was tried
//! first and runs away: about a wrong centre it removes light on the side
//! towards the true centre.)
//!
//! Fit: on the square patch of half-size H (≈ 3 RMS radii + 2 px) around a
//! suspect member, Levenberg–Marquardt on
//!
//! ```text
//! I(x) ≈ b + F₁·T(x − c₁) + F₂/(2π s_x s_y)·exp(−(x−x₂)²/2s_x² − (y−y₂)²/2s_y²)
//! ```
//!
//! (9 parameters: background b, the member's flux F₁ and centre c₁, the
//! neighbour's flux F₂, centre c₂ and widths s; stopped when c₁ moves
//! less than 10⁻³ px), skipped when the one-component residual's largest
//! 3×3 sum is below `min_neighbour_snr` times its noise (3σ), started from the detected centre and, for the
//! neighbour, the largest residual of the one-component model. The new
//! centre c₁ is kept only when the neighbour is real and the member
//! kept its own light: F₁ ≥ `min_member_flux_frac` times the clean
//! members' median flux, F₂ ≥
//! `min_neighbour_snr`·σ(F₂) (σ from the fit's covariance, residual scale
//! floored at the frame's noise), F₂ ≥ `min_neighbour_flux_frac`·F₁,
//! |c₂ − c₁| ≥ 1 px, and |c₁ − c₀| ≤ `max_shift_px`. Otherwise the member
//! keeps its detected centre.
//!
//! Units: pixels, DN, DN·px.

use super::frame::Frame;
use super::rings::RingFit;
use super::saturated::solve_spd;
use super::spots::Spot;
use serde::{Deserialize, Serialize};

/// Parameters of the deblender.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DeblendParams {
    /// Run the deblender on P1's and P4's members. Default true.
    pub enabled: bool,
    /// A member is suspect when its ln flux or RMS radius exceeds the
    /// ring's median by more than this many robust σ (and the floors).
    /// Default 2.
    pub suspect_k: f64,
    /// Smallest ln-flux excess counted as suspect (0.03 ≈ +3 %). Default 0.03.
    pub suspect_flux_ln: f64,
    /// Smallest RMS-radius excess counted as suspect, as a fraction of the
    /// ring's median. Default 0.03.
    pub suspect_rms_frac: f64,
    /// A member with another detected spot within this distance is
    /// suspect too [px]. Default 8.
    pub neighbour_px: f64,
    /// Smallest significance F₂/σ(F₂) of the fitted neighbour. Default 5.
    pub min_neighbour_snr: f64,
    /// Smallest neighbour flux as a fraction of the member's. Default 0.03.
    pub min_neighbour_flux_frac: f64,
    /// Smallest flux F₁ of the deblended member, as a fraction of the
    /// clean members' median (below it the neighbour component took the
    /// member's own light: measured on P1 6× full scale, where P2 is as
    /// bright as P4, F₁ 5–15 % of the median and the centre moved by
    /// 1–1.4 px). Default 0.5.
    pub min_member_flux_frac: f64,
    /// Largest move of a member's centre accepted [px]. Default 1.5.
    pub max_shift_px: f64,
    /// Fewest clean members to build the template from. Default 3.
    pub min_template_members: usize,
}

impl Default for DeblendParams {
    fn default() -> Self {
        DeblendParams {
            enabled: true,
            suspect_k: 2.0,
            suspect_flux_ln: 0.03,
            suspect_rms_frac: 0.03,
            neighbour_px: 8.0,
            min_neighbour_snr: 5.0,
            min_neighbour_flux_frac: 0.03,
            min_member_flux_frac: 0.5,
            max_shift_px: 1.5,
            min_template_members: 3,
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Median of the pixels on the border of the square of half-size `h`
/// around (`ix`, `iy`) (inside the frame).
fn border_median(frame: &Frame, ix: i64, iy: i64, h: i64) -> f64 {
    let mut v = Vec::with_capacity((8 * h) as usize);
    for k in -h..=h {
        v.push(frame.get((ix + k) as usize, (iy - h) as usize) as f64);
        v.push(frame.get((ix + k) as usize, (iy + h) as usize) as f64);
        if k.abs() < h {
            v.push(frame.get((ix - h) as usize, (iy + k) as usize) as f64);
            v.push(frame.get((ix + h) as usize, (iy + k) as usize) as f64);
        }
    }
    median(v)
}

fn inside(frame: &Frame, ix: i64, iy: i64, h: i64) -> bool {
    ix - h >= 0 && iy - h >= 0 && ix + h < frame.width_px as i64 && iy + h < frame.height_px as i64
}

/// Widths of the template's basis, in units of the clean members' σ:
/// qₖ = 2/√nₖ with nₖ = 16, 8, 4, 2, 1, so that every term is a power
/// e^(nₖ) of the widest one's e = exp(−uᵀMu/2(2σ₀)²) (one exp per pixel).
const BASIS_N: [i32; NB] = [16, 8, 4, 2, 1];
const NB: usize = 5;

/// A point-symmetric spot template of unit flux: a sum of concentric
/// Gaussians T(u) = Σₖ aₖ·exp(−uᵀMu / 2sₖ²) with widths sₖ = qₖ·σ₀ and a
/// common metric M (det M = 1, the clean members' second moments: round
/// for round spots, elongated along a motion smear), the aₖ by least
/// squares on the clean members' pixels. Any sum of such terms is
/// point-symmetric, and the sum fits Gaussians, doughnuts (a wide term
/// minus a narrow one) and discs closely, with no interpolation blur.
#[derive(Clone, Debug)]
pub struct Template {
    /// M as (m_xx, m_xy, m_yy).
    metric: (f64, f64, f64),
    /// 1/(2s²) of the widest term, s = 2σ₀.
    inv2s2: f64,
    a: [f64; NB],
    /// Median flux of the spots it was fitted to, within `half_px` [DN·px].
    pub flux: f64,
}

impl Template {
    /// The template of the spots centred at `centres` (detected centres of
    /// clean spots), fitted over squares of half-size `half_px` + 2, each
    /// spot's background the median of the square's border and its light
    /// normalised to unit flux within `half_px`; `None` when no centre's
    /// square lies inside the frame or the fit fails.
    pub fn from_spots(frame: &Frame, centres: &[(f64, f64)], half_px: usize) -> Option<Template> {
        let g = half_px as i64 + 2;
        let h = half_px as i64;
        // (offset x, offset y, normalised value) of every used pixel.
        let mut samples: Vec<(f64, f64, f64)> = Vec::new();
        let mut fluxes = Vec::with_capacity(centres.len());
        for &(cx, cy) in centres {
            let (ix, iy) = (cx.round() as i64, cy.round() as i64);
            if !inside(frame, ix, iy, g + 1) {
                continue;
            }
            let bg = border_median(frame, ix, iy, g + 1);
            let mut flux = 0.0;
            for y in iy - h..=iy + h {
                for x in ix - h..=ix + h {
                    flux += frame.get(x as usize, y as usize) as f64 - bg;
                }
            }
            if flux <= 0.0 {
                continue;
            }
            fluxes.push(flux);
            for y in iy - g..=iy + g {
                for x in ix - g..=ix + g {
                    let v = (frame.get(x as usize, y as usize) as f64 - bg) / flux;
                    samples.push((x as f64 - cx, y as f64 - cy, v));
                }
            }
        }
        if samples.is_empty() {
            return None;
        }
        // Second moments of the positive light within the inner squares.
        let (mut sw, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0);
        for &(u, v, w) in &samples {
            if u.abs() <= h as f64 && v.abs() <= h as f64 && w > 0.0 {
                sw += w;
                sxx += w * u * u;
                sxy += w * u * v;
                syy += w * v * v;
            }
        }
        if sw <= 0.0 {
            return None;
        }
        let (cxx, cxy, cyy) = (sxx / sw, sxy / sw, syy / sw);
        let det = cxx * cyy - cxy * cxy;
        if det <= 0.0 || !det.is_finite() {
            return None;
        }
        // M = C⁻¹·√det C (det M = 1); σ₀ = (det C)^¼.
        let sq = det.sqrt();
        let metric = (cyy / sq, -cxy / sq, cxx / sq);
        let sigma0 = sq.sqrt();
        let inv2s2 = 1.0 / (2.0 * (2.0 * sigma0).powi(2));
        let mut t = Template {
            metric,
            inv2s2,
            a: [0.0; NB],
            flux: median(fluxes),
        };
        let (mut ata, mut atb) = ([[0.0; NB]; NB], [0.0; NB]);
        for &(u, v, w) in &samples {
            let phi = t.basis(u, v);
            for i in 0..NB {
                atb[i] += phi[i] * w;
                for j in 0..NB {
                    ata[i][j] += phi[i] * phi[j];
                }
            }
        }
        let ridge = 1e-9 * (0..NB).map(|i| ata[i][i]).sum::<f64>();
        for (i, row) in ata.iter_mut().enumerate() {
            row[i] += ridge;
        }
        t.a = solve_spd(&ata, &atb)?;
        Some(t)
    }

    fn r2(&self, u: f64, v: f64) -> f64 {
        let (mxx, mxy, myy) = self.metric;
        mxx * u * u + 2.0 * mxy * u * v + myy * v * v
    }

    /// The basis terms [e¹⁶, e⁸, e⁴, e², e] at (u, v).
    fn basis(&self, u: f64, v: f64) -> [f64; NB] {
        let e1 = (-self.r2(u, v) * self.inv2s2).exp();
        let e2 = e1 * e1;
        let e4 = e2 * e2;
        let e8 = e4 * e4;
        [e8 * e8, e8, e4, e2, e1]
    }

    /// T at offset (u, v) [px].
    pub fn value(&self, u: f64, v: f64) -> f64 {
        self.value_and_gradient(u, v).0
    }

    /// (T, ∂T/∂u, ∂T/∂v) at (u, v).
    fn value_and_gradient(&self, u: f64, v: f64) -> (f64, f64, f64) {
        let (mxx, mxy, myy) = self.metric;
        // ∂(uᵀMu)/∂u = 2·(Mu).
        let (gx, gy) = (2.0 * (mxx * u + mxy * v), 2.0 * (mxy * u + myy * v));
        let phi = self.basis(u, v);
        let (mut t, mut d) = (0.0, 0.0);
        for ((a, e), n) in self.a.iter().zip(&phi).zip(BASIS_N) {
            t += a * e;
            d -= a * e * n as f64 * self.inv2s2;
        }
        (t, d * gx, d * gy)
    }
}

/// A member's deblended centre and its fitted neighbour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deblended {
    pub x_px: f64,
    pub y_px: f64,
    /// The member's flux F₁ [DN·px].
    pub flux: f64,
    pub neighbour_x_px: f64,
    pub neighbour_y_px: f64,
    /// The neighbour's flux F₂ [DN·px] and its significance F₂/σ(F₂).
    pub neighbour_flux: f64,
    pub neighbour_snr: f64,
}

const NP: usize = 9;

struct Patch {
    /// (x, y, value) of every pixel of the patch.
    pixels: Vec<(f64, f64, f64)>,
}

/// Model value and Jacobian row at a pixel; θ = [b, F₁, x₁, y₁, F₂, x₂, y₂,
/// ln s_x, ln s_y].
fn model(t: &Template, th: &[f64; NP], x: f64, y: f64) -> (f64, [f64; NP]) {
    let (tv, tu, tw) = t.value_and_gradient(x - th[2], y - th[3]);
    let (sx, sy) = (th[7].exp(), th[8].exp());
    let (dx, dy) = (x - th[5], y - th[6]);
    let e = (-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy))).exp();
    let g = e / (2.0 * std::f64::consts::PI * sx * sy);
    let n = th[4] * g;
    let m = th[0] + th[1] * tv + n;
    let j = [
        1.0,
        tv,
        -th[1] * tu,
        -th[1] * tw,
        g,
        n * dx / (sx * sx),
        n * dy / (sy * sy),
        n * (dx * dx / (sx * sx) - 1.0),
        n * (dy * dy / (sy * sy) - 1.0),
    ];
    (m, j)
}

/// Cost, JᵀJ and Jᵀr of the patch at θ.
#[allow(clippy::needless_range_loop)] // dense normal equations: indices read as the formulas
fn normal(t: &Template, patch: &Patch, th: &[f64; NP]) -> (f64, [[f64; NP]; NP], [f64; NP]) {
    let (mut cost, mut jtj, mut jtr) = (0.0, [[0.0; NP]; NP], [0.0; NP]);
    for &(x, y, v) in &patch.pixels {
        let (m, j) = model(t, th, x, y);
        let r = v - m;
        cost += r * r;
        for a in 0..NP {
            jtr[a] += j[a] * r;
            for b in 0..=a {
                jtj[a][b] += j[a] * j[b];
            }
        }
    }
    for a in 0..NP {
        for b in a + 1..NP {
            jtj[a][b] = jtj[b][a];
        }
    }
    (cost, jtj, jtr)
}

/// Deblend the spot detected at `c0` (patch half-size `half_px`) with the
/// ring's `template`: its new centre, or `None` when no real neighbour is
/// found (see the module doc). `noise_dn` floors the residual scale.
pub fn deblend_spot(
    frame: &Frame,
    template: &Template,
    c0: (f64, f64),
    half_px: usize,
    noise_dn: f64,
    p: &DeblendParams,
) -> Option<Deblended> {
    let h = half_px as i64;
    let (ix, iy) = (c0.0.round() as i64, c0.1.round() as i64);
    if !inside(frame, ix, iy, h + 1) {
        return None;
    }
    let b0 = border_median(frame, ix, iy, h + 1);
    let mut patch = Patch {
        pixels: Vec::with_capacity(((2 * h + 1) * (2 * h + 1)) as usize),
    };
    for y in iy - h..=iy + h {
        for x in ix - h..=ix + h {
            let v = frame.get(x as usize, y as usize) as f64;
            patch.pixels.push((x as f64, y as f64, v));
        }
    }
    // One component: F₁ by linear least squares at the detected centre.
    let (mut stv, mut stt) = (0.0, 0.0);
    for &(x, y, v) in &patch.pixels {
        let tv = template.value(x - c0.0, y - c0.1);
        stv += tv * (v - b0);
        stt += tv * tv;
    }
    if stt <= 0.0 || stv <= 0.0 {
        return None;
    }
    let f1 = stv / stt;
    // The neighbour starts at the largest 3×3-summed residual.
    let side = (2 * h + 1) as usize;
    let res: Vec<f64> = patch
        .pixels
        .iter()
        .map(|&(x, y, v)| v - b0 - f1 * template.value(x - c0.0, y - c0.1))
        .collect();
    let mut best = (f64::MIN, 0usize);
    for j in 1..side - 1 {
        for i in 1..side - 1 {
            let mut s = 0.0;
            for dj in 0..3 {
                for di in 0..3 {
                    s += res[(j + dj - 1) * side + i + di - 1];
                }
            }
            if s > best.0 {
                best = (s, j * side + i);
            }
        }
    }
    // No neighbour's light above the noise of a 3×3 sum (3σ): nothing to
    // fit (most suspects flagged by noise in their flux or size).
    if best.0 <= p.min_neighbour_snr * 3.0 * noise_dn {
        return None;
    }
    let (nx, ny, _) = patch.pixels[best.1];
    let s0: f64 = 1.5;
    let mut th = [b0, f1, c0.0, c0.1, best.0, nx, ny, s0.ln(), s0.ln()];
    let (mut cost, mut jtj, mut jtr) = normal(template, &patch, &th);
    let mut lambda = 1e-3;
    for _ in 0..30 {
        let mut a = jtj;
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += lambda * jtj[i][i].max(1e-12);
        }
        let Some(step) = solve_spd(&a, &jtr) else {
            lambda *= 10.0;
            if lambda > 1e6 {
                break;
            }
            continue;
        };
        let mut trial = th;
        for (t, d) in trial.iter_mut().zip(&step) {
            *t += d;
        }
        trial[4] = trial[4].max(0.0);
        trial[7] = trial[7].clamp(0.5f64.ln(), 6f64.ln());
        trial[8] = trial[8].clamp(0.5f64.ln(), 6f64.ln());
        let (c, jj, jr) = normal(template, &patch, &trial);
        if c.is_finite() && c <= cost {
            let moved = (trial[2] - th[2]).abs() + (trial[3] - th[3]).abs();
            th = trial;
            (cost, jtj, jtr) = (c, jj, jr);
            lambda = (lambda * 0.3).max(1e-7);
            // The member's centre is what is wanted: stop when it stands
            // still.
            if moved < 1e-3 {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e6 {
                break;
            }
        }
    }
    // σ(F₂) from the covariance σ̂²·(JᵀJ)⁻¹.
    let dof = (patch.pixels.len() as f64 - NP as f64).max(1.0);
    let s2 = (cost / dof).max(noise_dn * noise_dn).max(1e-12);
    let mut e = [0.0; NP];
    e[4] = 1.0;
    let col = solve_spd(&jtj, &e)?;
    let sigma_f2 = (col[4] * s2).max(0.0).sqrt();
    let snr = th[4] / sigma_f2.max(1e-300);
    let sep = ((th[5] - th[2]).powi(2) + (th[6] - th[3]).powi(2)).sqrt();
    let shift = ((th[2] - c0.0).powi(2) + (th[3] - c0.1).powi(2)).sqrt();
    let real = th[1] >= p.min_member_flux_frac * template.flux
        && snr >= p.min_neighbour_snr
        && th[4] >= p.min_neighbour_flux_frac * th[1]
        && sep >= 1.0
        && shift <= p.max_shift_px;
    real.then_some(Deblended {
        x_px: th[2],
        y_px: th[3],
        flux: th[1],
        neighbour_x_px: th[5],
        neighbour_y_px: th[6],
        neighbour_flux: th[4],
        neighbour_snr: snr,
    })
}

/// Members of `ring` to deblend (see the module doc), and the clean ones.
fn suspects(spots: &[Spot], ring: &RingFit, p: &DeblendParams) -> (Vec<usize>, Vec<usize>) {
    let m: Vec<usize> = ring
        .spots
        .iter()
        .copied()
        .filter(|&i| !spots[i].saturated)
        .collect();
    if m.len() < 3 {
        return (Vec::new(), m);
    }
    let excess = |v: &[f64], floor: f64| {
        let med = median(v.to_vec());
        let mad = median(v.iter().map(|x| (x - med).abs()).collect());
        let thr = (p.suspect_k * 1.4826 * mad).max(floor).max(1e-12);
        v.iter().map(|x| x - med > thr).collect::<Vec<bool>>()
    };
    let lf: Vec<f64> = m.iter().map(|&i| spots[i].flux.max(1e-9).ln()).collect();
    let rr: Vec<f64> = m.iter().map(|&i| spots[i].rms_radius_px).collect();
    let rmed = median(rr.clone());
    let (ef, er) = (
        excess(&lf, p.suspect_flux_ln),
        excess(&rr, p.suspect_rms_frac * rmed),
    );
    let near = |i: usize| {
        spots.iter().enumerate().any(|(j, s)| {
            j != i
                && (s.x_px - spots[i].x_px).powi(2) + (s.y_px - spots[i].y_px).powi(2)
                    <= p.neighbour_px * p.neighbour_px
        })
    };
    let (mut sus, mut clean) = (Vec::new(), Vec::new());
    for (k, &i) in m.iter().enumerate() {
        if ef[k] || er[k] || near(i) {
            sus.push(i);
        } else {
            clean.push(i);
        }
    }
    (sus, clean)
}

/// Deblend the suspect members of `ring`, moving their spots in place;
/// whether any moved (the ring then needs refitting).
pub fn deblend_ring(
    frame: &Frame,
    spots: &mut [Spot],
    ring: &RingFit,
    noise_dn: f64,
    p: &DeblendParams,
) -> bool {
    let (sus, clean) = suspects(spots, ring, p);
    if sus.is_empty() || clean.len() < p.min_template_members.max(1) {
        return false;
    }
    let rmed = median(clean.iter().map(|&i| spots[i].rms_radius_px).collect());
    let half = ((3.0 * rmed).ceil() as usize + 2).clamp(4, 14);
    let centres: Vec<(f64, f64)> = clean
        .iter()
        .map(|&i| (spots[i].x_px, spots[i].y_px))
        .collect();
    let Some(t) = Template::from_spots(frame, &centres, half) else {
        return false;
    };
    let mut moved = false;
    for i in sus {
        if let Some(d) = deblend_spot(frame, &t, (spots[i].x_px, spots[i].y_px), half, noise_dn, p)
        {
            spots[i].x_px = d.x_px;
            spots[i].y_px = d.y_px;
            moved = true;
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::testrender::erf;

    /// Pixel-integrated Gaussians (x, y, flux, σ) on a flat background,
    /// 16-bit, noise-free (`noise` adds a seeded normal deviate of that σ).
    fn frame_of(spots: &[(f64, f64, f64, f64)], bg: f64, noise: f64) -> Frame {
        let (w, h) = (100usize, 100usize);
        let band = |c: f64, p: usize, s: f64| {
            let cdf = |t: f64| 0.5 * (1.0 + erf(t / (s * std::f64::consts::SQRT_2)));
            cdf(p as f64 + 0.5 - c) - cdf(p as f64 - 0.5 - c)
        };
        let mut rng = crate::imaging::rng::Rng::new(5);
        let mut data = vec![0u16; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut v = bg;
                for &(sx, sy, f, s) in spots {
                    if (x as f64 - sx).abs() < 8.0 * s && (y as f64 - sy).abs() < 8.0 * s {
                        v += f * band(sx, x, s) * band(sy, y, s);
                    }
                }
                if noise > 0.0 {
                    v += noise * rng.normal();
                }
                data[y * w + x] = v.round().clamp(0.0, 65535.0) as u16;
            }
        }
        Frame::from_u16(0, w as u32, h as u32, 16, data).unwrap()
    }

    /// Six clean ring members (σ 2 px, flux `f`) in the frame's corners.
    fn members(f: f64) -> Vec<(f64, f64, f64, f64)> {
        [
            (15.3, 15.7),
            (50.1, 14.4),
            (84.6, 15.2),
            (15.8, 84.5),
            (50.45, 85.15),
            (84.25, 84.9),
        ]
        .iter()
        .map(|&(x, y)| (x, y, f, 2.0))
        .collect()
    }

    /// Plain centroid of I − bg within 4 px of (x, y): what a detector
    /// sees of a blend.
    fn centroid(frame: &Frame, x: f64, y: f64, bg: f64) -> (f64, f64) {
        let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for py in (y - 5.0) as usize..=(y + 5.0) as usize {
            for px in (x - 5.0) as usize..=(x + 5.0) as usize {
                if (px as f64 - x).powi(2) + (py as f64 - y).powi(2) > 16.0 {
                    continue;
                }
                let v = (frame.get(px, py) as f64 - bg).max(0.0);
                sw += v;
                sx += v * px as f64;
                sy += v * py as f64;
            }
        }
        (sx / sw, sy / sw)
    }

    const F: f64 = 2000.0 * 2.0 * std::f64::consts::PI * 4.0;
    const WANTED: (f64, f64) = (48.37, 50.61);

    #[test]
    fn the_wanted_centre_of_a_two_spot_blend_is_recovered() {
        let p = DeblendParams::default();
        let mut worst = (0.0f64, 0.0, 0.0, 0.0, 0.0);
        for sep in [2.0, 3.0, 4.0, 5.0, 6.0, 7.0] {
            for ratio in [0.1, 0.3, 0.5, 1.0] {
                for ang in [0.0f64, 37.0, 90.0, 200.0] {
                    let a = ang.to_radians();
                    let nb = (WANTED.0 + sep * a.cos(), WANTED.1 + sep * a.sin());
                    let mut s = members(F);
                    s.push((WANTED.0, WANTED.1, F, 2.0));
                    s.push((nb.0, nb.1, ratio * F, 1.5));
                    let frame = frame_of(&s, 100.0, 0.0);
                    let centres: Vec<(f64, f64)> = s[..6].iter().map(|m| (m.0, m.1)).collect();
                    let t = Template::from_spots(&frame, &centres, 8).unwrap();
                    let c0 = centroid(&frame, WANTED.0, WANTED.1, 100.0);
                    let Some(d) = deblend_spot(&frame, &t, c0, 8, 1.0, &p) else {
                        eprintln!("sep {sep} ratio {ratio} angle {ang}: no neighbour found");
                        worst = (f64::INFINITY, 0.0, sep, ratio, ang);
                        continue;
                    };
                    let e = ((d.x_px - WANTED.0).powi(2) + (d.y_px - WANTED.1).powi(2)).sqrt();
                    let e0 = ((c0.0 - WANTED.0).powi(2) + (c0.1 - WANTED.1).powi(2)).sqrt();
                    if e > worst.0 {
                        worst = (e, e0, sep, ratio, ang);
                    }
                }
            }
        }
        eprintln!(
            "two-spot blends: worst error {:.4} px (centroid {:.3} px) at sep {} px, ratio {}, angle {}°",
            worst.0, worst.1, worst.2, worst.3, worst.4
        );
        assert!(worst.0 < 0.05, "{worst:?}");
    }

    #[test]
    fn a_single_clean_spot_is_left_alone() {
        let p = DeblendParams::default();
        for noise in [0.0, 3.0] {
            let mut s = members(F);
            s.push((WANTED.0, WANTED.1, F, 2.0));
            let frame = frame_of(&s, 100.0, noise);
            let centres: Vec<(f64, f64)> = s[..6].iter().map(|m| (m.0, m.1)).collect();
            let t = Template::from_spots(&frame, &centres, 8).unwrap();
            let c0 = centroid(&frame, WANTED.0, WANTED.1, 100.0);
            let d = deblend_spot(&frame, &t, c0, 8, noise.max(0.5), &p);
            assert!(d.is_none(), "noise {noise}: {d:?}");
        }
    }
}
