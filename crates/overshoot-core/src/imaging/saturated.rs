//! Centres of saturated spots by a censored fit of a pixel-integrated
//! Gaussian (step 5 of [`super::spots`]).
//!
//! A spot whose core is clipped at full scale F_s has a flat top: every
//! clipped pixel carries the same value whatever the true centre, so a
//! centroid of the plateau moves in whole pixels (pixel locking; P1 of the
//! traced frames, 6× full scale and σ ≈ 0.6 px, is 4–6 clipped pixels with a
//! one-pixel rim). The position is in the unclipped rim pixels and in the
//! *fact* that the core pixels are at least F_s. Model of a pixel (i, j)
//! (covering [i − ½, i + ½] × [j − ½, j + ½]), in DN:
//!
//! ```text
//! m(i, j) = b + β_x (i − x₀) + β_y (j − y₀) + Φ · g(i; c_x, σ_x) · g(j; c_y, σ_y),
//! g(i; c, σ) = N((i + ½ − c)/σ) − N((i − ½ − c)/σ)      (N: standard normal CDF)
//! ```
//!
//! with the local background b (fixed: the window's border median), an
//! optional background gradient β [DN/px] about the starting centre (x₀, y₀)
//! — it takes up the wing of a dim neighbour overlapping the fit box, such as
//! P2 3.3 px beside each P1 spot —, the flux Φ [DN·px], centre (c_x, c_y)
//! [px] and widths σ_x, σ_y [px] (axis-aligned ellipse). Residuals
//! (Tobit-like censoring):
//!
//! * unclipped pixel of value I: r = I − m;
//! * clipped pixel (I ≥ F_s): r = F_s − m if m < F_s, else 0 — a one-sided
//!   constraint "model ≥ full scale" that is inactive once met.
//!
//! Levenberg–Marquardt on Σ r² over θ = (c_x, c_y, ln Φ, ln σ_x, ln σ_y, β_x,
//! β_y) (logarithms keep Φ and σ positive; β held at 0 unless
//! `fit_gradient`), with the analytic derivatives
//!
//! ```text
//! ∂g/∂c     = −(n(u₊) − n(u₋))/σ,   ∂g/∂ln σ = −(u₊ n(u₊) − u₋ n(u₋)),
//! u± = (i ± ½ − c)/σ,  n = N′.
//! ```
//!
//! The model is separable, so one iteration costs one N and n per pixel
//! column and row edge and a 7×7 normal-equation update per pixel (a P1 spot
//! of the traced frames: ≈ 30 pixels). The fit starts from the windowed
//! centroid and stops when a step moves the centre by less than
//! `tolerance_px`; it is refused (the caller keeps the centroid) when too few
//! rim pixels carry signal, when it does not converge in `max_iterations`, or
//! when it moves the centre farther than `max_shift_px`.
//!
//! Measured: see [`super::spots`] (step 5) and BENCHMARKS.md, "Video".

/// Parameters of the censored fit of saturated spots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CensoredFitParams {
    /// Iterations of Levenberg–Marquardt.
    pub max_iterations: usize,
    /// Largest accepted distance between fit and starting centre [px].
    pub max_shift_px: f64,
    /// Fewest unclipped pixels above b + `wing_floor_dn` required.
    pub min_wing_pixels: usize,
    /// Signal above the background that makes a pixel a wing pixel [DN].
    pub wing_floor_dn: f64,
    /// Converged when an accepted step moves the centre by less than this
    /// (|Δc_x| + |Δc_y|) [px].
    pub tolerance_px: f64,
    /// Fit a background gradient (β_x, β_y) [DN/px] besides the fixed level
    /// b: absorbs the wing of a dim neighbour overlapping the fit box.
    pub fit_gradient: bool,
}

/// One pixel of the fit: position [px], value [DN], clipped at full scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FitPixel {
    pub x: i64,
    pub y: i64,
    pub value: f64,
    pub clipped: bool,
}

/// Result of a converged fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CensoredFit {
    pub x_px: f64,
    pub y_px: f64,
    pub sigma_x_px: f64,
    pub sigma_y_px: f64,
    pub flux: f64,
}

/// Standard normal CDF N(u) (Abramowitz–Stegun 7.1.26 erf, |error| < 1.5e-7).
fn normal_cdf(u: f64) -> f64 {
    let x = u.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = ((((1.061_405_429 * t - 1.453_152_027) * t + 1.421_413_741) * t - 0.284_496_736)
        * t
        + 0.254_829_592)
        * t;
    let erf = 1.0 - poly * (-x * x).exp();
    0.5 * (1.0 + erf.copysign(u))
}

/// Standard normal density n(u).
fn normal_pdf(u: f64) -> f64 {
    (-0.5 * u * u).exp() * 0.398_942_280_401_432_7
}

/// Per-axis factors of the separable model over pixels `lo..=hi`: g, ∂g/∂c,
/// ∂g/∂ln σ, written into `out` as [g, dg_dc, dg_dlns] per pixel.
fn axis_factors(lo: i64, hi: i64, c: f64, sigma: f64, out: &mut Vec<[f64; 3]>) {
    out.clear();
    let edge = |k: i64| {
        let u = (k as f64 - 0.5 - c) / sigma;
        (u, normal_cdf(u), normal_pdf(u))
    };
    let mut prev = edge(lo);
    for k in lo..=hi {
        let next = edge(k + 1);
        let (um, cm, pm) = prev;
        let (up, cp, pp) = next;
        out.push([cp - cm, -(pp - pm) / sigma, -(up * pp - um * pm)]);
        prev = next;
    }
}

/// Sum of squared residuals and (optionally) the normal equations JᵀJ, Jᵀr.
struct Normal {
    cost: f64,
    jtj: [[f64; NP]; NP],
    jtr: [f64; NP],
}

/// Parameters θ = (c_x, c_y, ln Φ, ln σ_x, ln σ_y, β_x, β_y).
const NP: usize = 7;

/// The reusable state of a fit (pixel bounds and per-axis factor buffers).
struct Problem<'a> {
    pixels: &'a [FitPixel],
    bg: f64,
    full: f64,
    x_lo: i64,
    x_hi: i64,
    y_lo: i64,
    y_hi: i64,
    gx: Vec<[f64; 3]>,
    gy: Vec<[f64; 3]>,
    /// Origin of the background gradient [px] (the starting centre).
    origin: (f64, f64),
    fit_gradient: bool,
}

impl Problem<'_> {
    #[allow(clippy::needless_range_loop)] // JᵀJ accumulation by (a, b) indices
    fn evaluate(&mut self, th: &[f64; NP], with_jacobian: bool) -> Normal {
        let (flux, sx, sy) = (th[2].exp(), th[3].exp(), th[4].exp());
        axis_factors(self.x_lo, self.x_hi, th[0], sx, &mut self.gx);
        axis_factors(self.y_lo, self.y_hi, th[1], sy, &mut self.gy);
        let mut n = Normal {
            cost: 0.0,
            jtj: [[0.0; NP]; NP],
            jtr: [0.0; NP],
        };
        for p in self.pixels {
            let fx = self.gx[(p.x - self.x_lo) as usize];
            let fy = self.gy[(p.y - self.y_lo) as usize];
            let s = flux * fx[0] * fy[0];
            let (dx, dy) = (p.x as f64 - self.origin.0, p.y as f64 - self.origin.1);
            let m = self.bg + th[5] * dx + th[6] * dy + s;
            let r = if p.clipped {
                if m >= self.full {
                    continue;
                }
                self.full - m
            } else {
                p.value - m
            };
            n.cost += r * r;
            if !with_jacobian {
                continue;
            }
            // ∂m/∂θ.
            let (jx, jy) = if self.fit_gradient {
                (dx, dy)
            } else {
                (0.0, 0.0)
            };
            let j = [
                flux * fx[1] * fy[0],
                flux * fx[0] * fy[1],
                s,
                flux * fx[2] * fy[0],
                flux * fx[0] * fy[2],
                jx,
                jy,
            ];
            for a in 0..NP {
                n.jtr[a] += j[a] * r;
                for b in 0..=a {
                    n.jtj[a][b] += j[a] * j[b];
                }
            }
        }
        for a in 0..NP {
            for b in 0..a {
                n.jtj[b][a] = n.jtj[a][b];
            }
        }
        if !self.fit_gradient {
            // β stays 0: unit pivots, zero right-hand side.
            n.jtj[5][5] = 1.0;
            n.jtj[6][6] = 1.0;
        }
        n
    }
}

/// Solve the symmetric positive definite system A x = b (Cholesky; also [`super::deblend`]).
#[allow(clippy::needless_range_loop)] // dense factorisation: indices read as the formulas
pub(super) fn solve_spd<const N: usize>(a: &[[f64; N]; N], b: &[f64; N]) -> Option<[f64; N]> {
    let mut l = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s <= 0.0 || !s.is_finite() {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; N];
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Some(x)
}

/// Levenberg–Marquardt from `th`; the parameters and whether it converged.
fn levenberg_marquardt(
    prob: &mut Problem,
    mut th: [f64; NP],
    p: &CensoredFitParams,
) -> ([f64; NP], bool) {
    let mut cur = prob.evaluate(&th, true);
    let mut lambda = 1e-3;
    for _ in 0..p.max_iterations {
        let mut a = cur.jtj;
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += lambda * cur.jtj[i][i].max(1e-12);
        }
        let Some(step) = solve_spd(&a, &cur.jtr) else {
            lambda *= 10.0;
            continue;
        };
        let mut trial = th;
        for (t, d) in trial.iter_mut().zip(&step) {
            *t += d;
        }
        // Widths outside [0.2, 50] px are not this kind of spot.
        trial[3] = trial[3].clamp(0.2f64.ln(), 50f64.ln());
        trial[4] = trial[4].clamp(0.2f64.ln(), 50f64.ln());
        let next = prob.evaluate(&trial, true);
        if next.cost.is_finite() && next.cost <= cur.cost {
            let moved = (trial[0] - th[0]).abs() + (trial[1] - th[1]).abs();
            th = trial;
            cur = next;
            lambda = (lambda * 0.3).max(1e-7);
            // The centre is what is wanted: stop when it stands still (the
            // widths and flux may still creep along their shallow valley).
            if moved < p.tolerance_px {
                return (th, true);
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e6 {
                // No descent left even for tiny steps: at the minimum to
                // rounding (a noise-free spot the model fits exactly).
                return (th, true);
            }
        }
    }
    (th, false)
}

/// Fit the censored Gaussian to `pixels` (background `bg`, full scale
/// `full`, DN) from the centre `start` [px] and width `sigma0_px`; `None`
/// when refused (see the module doc).
pub(super) fn fit_censored_gaussian(
    pixels: &[FitPixel],
    bg: f64,
    full: f64,
    start: (f64, f64),
    sigma0_px: f64,
    p: &CensoredFitParams,
) -> Option<CensoredFit> {
    let wings = pixels
        .iter()
        .filter(|q| !q.clipped && q.value > bg + p.wing_floor_dn)
        .count();
    let clipped = pixels.iter().filter(|q| q.clipped).count();
    if wings < p.min_wing_pixels || clipped == 0 {
        return None;
    }
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
    for q in pixels {
        x_lo = x_lo.min(q.x);
        x_hi = x_hi.max(q.x);
        y_lo = y_lo.min(q.y);
        y_hi = y_hi.max(q.y);
    }
    let mut prob = Problem {
        pixels,
        bg,
        full,
        x_lo,
        x_hi,
        y_lo,
        y_hi,
        gx: Vec::with_capacity((x_hi - x_lo + 1) as usize),
        gy: Vec::with_capacity((y_hi - y_lo + 1) as usize),
        origin: start,
        fit_gradient: p.fit_gradient,
    };
    // Start: the Gaussian of width σ₀ whose clipped disc has the area of the
    // clipped pixels, i.e. peak = F_s·exp(r_c²/2σ₀²) with π r_c² = clipped.
    let s0 = sigma0_px.max(0.3);
    let rc2 = clipped as f64 / std::f64::consts::PI;
    let peak0 = (full - bg) * (rc2 / (2.0 * s0 * s0)).min(20.0).exp();
    let flux0 = peak0 * 2.0 * std::f64::consts::PI * s0 * s0;
    let th0 = [start.0, start.1, flux0.ln(), s0.ln(), s0.ln(), 0.0, 0.0];
    let (th, converged) = levenberg_marquardt(&mut prob, th0, p);
    let shift = ((th[0] - start.0).powi(2) + (th[1] - start.1).powi(2)).sqrt();
    let ok = converged && th.iter().all(|v| v.is_finite()) && shift <= p.max_shift_px;
    ok.then(|| CensoredFit {
        x_px: th[0],
        y_px: th[1],
        sigma_x_px: th[3].exp(),
        sigma_y_px: th[4].exp(),
        flux: th[2].exp(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_matches_known_values() {
        for (u, want) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-1.0, 0.158_655_254),
            (2.5, 0.993_790_335),
        ] {
            assert!((normal_cdf(u) - want).abs() < 2e-7, "N({u})");
        }
    }

    #[test]
    fn axis_factor_derivatives_match_finite_differences() {
        let (c, s, h) = (0.37, 0.8, 1e-6);
        let (mut f, mut fc, mut fs) = (Vec::new(), Vec::new(), Vec::new());
        axis_factors(-3, 3, c, s, &mut f);
        axis_factors(-3, 3, c + h, s, &mut fc);
        axis_factors(-3, 3, c, s * h.exp(), &mut fs);
        for k in 0..f.len() {
            let dc = (fc[k][0] - f[k][0]) / h;
            let ds = (fs[k][0] - f[k][0]) / h;
            assert!((dc - f[k][1]).abs() < 1e-4, "{k}: {dc} vs {}", f[k][1]);
            assert!((ds - f[k][2]).abs() < 1e-4, "{k}: {ds} vs {}", f[k][2]);
        }
    }
}
