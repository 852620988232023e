//! Finding the ray the telecentric camera accepts, for one LED and one path.
//!
//! The unknown is the aim `q = (x, z)`: the lateral world position of a ray
//! travelling along the camera axis (−y, reversed light). Tracing it through
//! the path gives the point `h(q)` where it crosses the LED plane; we solve
//!
//! ```text
//! f(q) = h(q) − L = 0          (L = the LED's (x, z))
//! ```
//!
//! by a safeguarded quasi-Newton iteration: a Jacobian `J ≈ ∂h/∂q` (from the
//! caller, or forward differences of step `fd_step_m`), the step `δ = −J⁻¹ f`,
//! a backtracking line search that halves `δ` until the ray traces and `|f|`
//! decreases, then Broyden's rank-one update
//! `J ← J + (Δf − J Δq) Δqᵀ / (Δqᵀ Δq)` (superlinear convergence without extra
//! traces); `J` is recomputed by finite differences when the residual does not
//! at least halve in a step or the line search fails. The
//! solution `q*` is the spot centre at the eye (telecentric imaging: the spot
//! sits where the accepted ray leaves the eye, whatever the focus).
//!
//! The iterates are traced with their Fresnel factors (one fused
//! refraction-and-reflectance evaluation per surface), so the converged ray's
//! throughput comes with its last trace; only the finite-difference columns
//! trace the geometry alone.

use super::error::OpticsError;
use super::trace::{PlacedEye, PurkinjeImage, Ray, TraceFailure, TracedRay};
use serde::Serialize;

/// Numerical settings of the aim solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverParams {
    /// Convergence: distance from the LED in the LED plane, m. Default 1e-9 m
    /// (a spot error of ≈ 3e-11 m for P1 with the default 120 mm distance).
    pub tolerance_m: f64,
    /// Iteration cap (Jacobian refreshes and line-search halvings included). Default 60.
    pub max_iterations: usize,
    /// Finite-difference step of the aim, m. Default 1e-7 m.
    pub fd_step_m: f64,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            tolerance_m: 1e-9,
            max_iterations: 60,
            fd_step_m: 1e-7,
        }
    }
}

/// A converged camera-accepted ray.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpotSolution {
    pub led: usize,
    pub image: PurkinjeImage,
    /// Spot centre at the eye: world (x, z) of the accepted ray, m.
    pub position_m: [f64; 2],
    /// Fresnel throughput of the path.
    pub throughput: f64,
    /// The solver's last Jacobian estimate ∂h/∂q (finite differences or
    /// Broyden-updated; row-major: [[∂hx/∂x, ∂hx/∂z], [∂hz/∂x, ∂hz/∂z]]).
    pub jacobian: [[f64; 2]; 2],
    pub iterations: usize,
    /// Final distance from the LED in the LED plane, m.
    pub residual_m: f64,
    /// Where the ray (reversed) leaves the eye and its direction: the light's
    /// last surface point and minus its direction.
    #[serde(skip)]
    pub exit: Ray,
}

/// Where the reversed ray of aim `q` crosses the plane y = `plane_y` (world x, z);
/// the geometry alone (throughput 1).
#[inline]
pub fn plane_hit(
    eye: &PlacedEye,
    image: PurkinjeImage,
    plane_y: f64,
    q: [f64; 2],
) -> Result<([f64; 2], TracedRay), TraceFailure> {
    let ray = eye.camera_ray(q[0], q[1]);
    to_plane(eye.trace_geometry(image, &ray)?, image, plane_y)
}

/// [`plane_hit`] with the Fresnel throughput of the path (the solver's
/// iterates: the converged one is then not traced again).
#[inline]
pub fn plane_hit_with_throughput(
    eye: &PlacedEye,
    image: PurkinjeImage,
    plane_y: f64,
    q: [f64; 2],
) -> Result<([f64; 2], TracedRay), TraceFailure> {
    let ray = eye.camera_ray(q[0], q[1]);
    to_plane(eye.trace(image, &ray, None)?, image, plane_y)
}

#[inline]
fn to_plane(
    traced: TracedRay,
    image: PurkinjeImage,
    plane_y: f64,
) -> Result<([f64; 2], TracedRay), TraceFailure> {
    let (o, d) = (traced.exit.origin, traced.exit.dir);
    if d.y <= 1e-9 {
        // The ray leaves away from the LEDs.
        return Err(TraceFailure::Missed(image.mirror()));
    }
    let s = (plane_y - o.y) / d.y;
    Ok(([o.x + s * d.x, o.z + s * d.z], traced))
}

/// ∂h/∂q by forward differences (backward where the forward ray fails).
pub fn jacobian(
    eye: &PlacedEye,
    image: PurkinjeImage,
    plane_y: f64,
    q: [f64; 2],
    h0: [f64; 2],
    step: f64,
) -> Option<[[f64; 2]; 2]> {
    let mut j = [[0.0; 2]; 2];
    for axis in 0..2 {
        let mut col = None;
        for sign in [1.0, -1.0] {
            let mut qs = q;
            qs[axis] += sign * step;
            if let Ok((h, _)) = plane_hit(eye, image, plane_y, qs) {
                col = Some([
                    (h[0] - h0[0]) / (sign * step),
                    (h[1] - h0[1]) / (sign * step),
                ]);
                break;
            }
        }
        let c = col?;
        j[0][axis] = c[0];
        j[1][axis] = c[1];
    }
    Some(j)
}

/// `J⁻¹ v` for a 2×2 matrix, `None` if singular.
#[inline]
pub fn solve2(j: &[[f64; 2]; 2], v: [f64; 2]) -> Option<[f64; 2]> {
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let scale = j[0][0]
        .abs()
        .max(j[1][1].abs())
        .max(j[0][1].abs())
        .max(j[1][0].abs());
    if det.is_nan() || det.abs() <= 1e-14 * scale * scale {
        return None;
    }
    Some([
        (j[1][1] * v[0] - j[0][1] * v[1]) / det,
        (j[0][0] * v[1] - j[1][0] * v[0]) / det,
    ])
}

/// The LED a ray must reach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LedTarget {
    /// Index of the LED in the illuminator.
    pub led: usize,
    /// World (x, z) of the LED, m.
    pub xz_m: [f64; 2],
    /// World y of the LED plane, m.
    pub plane_y_m: f64,
}

/// Find the accepted ray of `target` for `image`, from the aim `guess` and
/// (optionally) a Jacobian estimate there.
pub fn find_spot(
    eye: &PlacedEye,
    image: PurkinjeImage,
    target: &LedTarget,
    guess: [f64; 2],
    jacobian_guess: Option<[[f64; 2]; 2]>,
    params: &SolverParams,
) -> Result<SpotSolution, OpticsError> {
    let (led, led_xz, plane_y) = (target.led, target.xz_m, target.plane_y_m);
    let fail =
        |iterations: usize, residual_m: f64, reason: &'static str| OpticsError::NoConvergence {
            led,
            image,
            iterations,
            residual_m,
            reason,
        };
    let residual = |h: [f64; 2]| [h[0] - led_xz[0], h[1] - led_xz[1]];
    // Residuals are 1e-12 … 1e-2 m: no overflow, and cheaper than `hypot`.
    let norm = |f: [f64; 2]| (f[0] * f[0] + f[1] * f[1]).sqrt();
    let mut q = guess;
    let (mut h, mut traced) = plane_hit_with_throughput(eye, image, plane_y, q)
        .map_err(|_| fail(0, f64::INFINITY, "the initial aim misses the path"))?;
    let mut f = residual(h);
    let mut j = match jacobian_guess {
        Some(j) => j,
        None => jacobian(eye, image, plane_y, q, h, params.fd_step_m).ok_or_else(|| {
            fail(
                0,
                norm(f),
                "no finite-difference Jacobian at the initial aim",
            )
        })?,
    };
    let mut fresh = jacobian_guess.is_none();
    let mut iterations = 0;
    while norm(f) > params.tolerance_m {
        if iterations >= params.max_iterations {
            return Err(fail(iterations, norm(f), "iteration cap reached"));
        }
        iterations += 1;
        let delta = solve2(&j, f).ok_or_else(|| fail(iterations, norm(f), "singular Jacobian"))?;
        let mut lambda = 1.0;
        let mut accepted = None;
        while lambda > 1e-6 {
            let qn = [q[0] - lambda * delta[0], q[1] - lambda * delta[1]];
            if let Ok((hn, tn)) = plane_hit_with_throughput(eye, image, plane_y, qn) {
                let fn_ = residual(hn);
                if norm(fn_) < norm(f) {
                    accepted = Some((qn, hn, tn, fn_));
                    break;
                }
            }
            lambda *= 0.5;
        }
        match accepted {
            Some((qn, hn, tn, fn_)) => {
                let ratio = norm(fn_) / norm(f);
                let dq = [qn[0] - q[0], qn[1] - q[1]];
                let df = [fn_[0] - f[0], fn_[1] - f[1]];
                q = qn;
                h = hn;
                traced = tn;
                f = fn_;
                // A stale Jacobian shows as slow convergence: refresh it.
                if ratio > 0.5 && norm(f) > params.tolerance_m {
                    j = jacobian(eye, image, plane_y, q, h, params.fd_step_m).ok_or_else(|| {
                        fail(iterations, norm(f), "no finite-difference Jacobian")
                    })?;
                    fresh = true;
                } else {
                    // Broyden: make J reproduce the secant Δf = J Δq.
                    let dq2 = dq[0] * dq[0] + dq[1] * dq[1];
                    if dq2 > 0.0 {
                        for (row, dfr) in j.iter_mut().zip(df) {
                            let r = (dfr - (row[0] * dq[0] + row[1] * dq[1])) / dq2;
                            row[0] += r * dq[0];
                            row[1] += r * dq[1];
                        }
                    }
                    fresh = false;
                }
            }
            None if !fresh => {
                j = jacobian(eye, image, plane_y, q, h, params.fd_step_m)
                    .ok_or_else(|| fail(iterations, norm(f), "no finite-difference Jacobian"))?;
                fresh = true;
            }
            None => return Err(fail(iterations, norm(f), "line search found no decrease")),
        }
    }
    Ok(SpotSolution {
        led,
        image,
        position_m: q,
        throughput: traced.throughput,
        jacobian: j,
        iterations,
        residual_m: norm(f),
        exit: traced.exit,
    })
}
