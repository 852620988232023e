//! Rotation profiles of the globe: angle θ(t), angular velocity ω(t) and
//! angular acceleration α(t) about the axis perpendicular to the model plane
//! (positive counter-clockwise, radians inside the solver).
//!
//! * [`RotationProfile::Trapezoidal`]: constant acceleration `a` to the peak
//!   velocity `ω_p`, cruise, constant deceleration `d` to rest, reaching the
//!   total angle `Θ`: ramps `t_a = ω_p/a`, `t_d = ω_p/d`, cruise
//!   `t_c = (Θ − ω_p² (1/a + 1/d)/2)/ω_p`. If `Θ` is too small for the peak,
//!   the profile is triangular with `ω_p = √(2Θ a d/(a + d))`. The default
//!   (paper) is 90°, 1700 °/s, 60000 °/s² both ways: 28.33 ms ramps,
//!   24.61 ms cruise, 81.27 ms total.
//! * [`RotationProfile::Sampled`]: measured samples of ω (rad/s) at
//!   increasing times, interpolated by a monotone piecewise-cubic Hermite
//!   (PCHIP) curve, so ω is C¹ and α = ω' is continuous; θ is its exact
//!   integral (Gauss–Legendre per interval). Built from a CSV of (t, θ) or
//!   (t, ω) by [`RotationProfile::from_csv_str`]; angles are differentiated
//!   by central differences first.
//! * [`RotationProfile::Constant`]: ω fixed for all t ≥ 0 (impulsive
//!   spin-up; α = 0 for t > 0).

use serde::{Deserialize, Serialize};

use crate::interp::Pchip;

/// How the globe rotates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RotationProfile {
    /// No rotation.
    None,
    /// Constant angular velocity (rad/s) from t = 0.
    Constant { omega_rad_s: f64 },
    /// Trapezoidal velocity profile starting at `start_s`.
    Trapezoidal {
        angle_deg: f64,
        peak_deg_s: f64,
        accel_deg_s2: f64,
        decel_deg_s2: f64,
        start_s: f64,
    },
    /// Measured angular velocity samples (rad/s); ω = 0 outside the range.
    Sampled {
        t_s: Vec<f64>,
        omega_rad_s: Vec<f64>,
    },
}

impl Default for RotationProfile {
    /// The paper's profile: 90°, 1700 °/s, ±60000 °/s².
    fn default() -> Self {
        Self::Trapezoidal {
            angle_deg: 90.0,
            peak_deg_s: 1700.0,
            accel_deg_s2: 60000.0,
            decel_deg_s2: 60000.0,
            start_s: 0.0,
        }
    }
}

/// Means of the rotation's load coefficients over one time step
/// ([`RotationProfile::step_means`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMeans {
    /// Mean angular acceleration (rad/s²): the change of ω over the step / Δt.
    pub alpha_rad_s2: f64,
    /// Mean of ω² over the step (rad²/s²).
    pub omega_sq_rad2_s2: f64,
}

/// Errors when reading a rotation CSV.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RotationCsvError {
    #[error("rotation CSV line {line}: expected two numbers `t, value`, got `{text}`")]
    BadLine { line: usize, text: String },
    #[error("rotation CSV line {line}: time {t_s} s is not after the previous one")]
    NotIncreasing { line: usize, t_s: f64 },
    #[error("rotation CSV needs at least 3 samples, got {0}")]
    TooFew(usize),
    #[error(
        "rotation CSV line {line}: the angular velocity there is not finite or above \
         {} °/s (values too large or samples too close in time)",
        MAX_CSV_OMEGA_DEG_S
    )]
    NotFinite { line: usize },
}

/// Largest |ω| a rotation CSV may give (°/s).
pub const MAX_CSV_OMEGA_DEG_S: f64 = 1e7;

/// What the second CSV column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CsvQuantity {
    /// Angle in degrees.
    AngleDeg,
    /// Angular velocity in degrees per second.
    OmegaDegS,
}

/// Trapezoid timing: (t_accel, t_cruise, t_decel, peak ω) in s and rad/s.
fn trapezoid(angle: f64, peak: f64, acc: f64, dec: f64) -> (f64, f64, f64, f64) {
    let need = 0.5 * peak * peak * (1.0 / acc + 1.0 / dec);
    if need <= angle {
        (peak / acc, (angle - need) / peak, peak / dec, peak)
    } else {
        let wp = (2.0 * angle * acc * dec / (acc + dec)).sqrt();
        (wp / acc, 0.0, wp / dec, wp)
    }
}

impl RotationProfile {
    /// (t_accel, t_cruise, t_decel) in s and the peak ω in rad/s of a
    /// trapezoidal profile; all zero for any other profile.
    fn trapezoid_phases(&self) -> (f64, f64, f64, f64) {
        match self {
            Self::Trapezoidal {
                angle_deg,
                peak_deg_s,
                accel_deg_s2,
                decel_deg_s2,
                ..
            } => trapezoid(
                angle_deg.to_radians(),
                peak_deg_s.to_radians(),
                accel_deg_s2.to_radians(),
                decel_deg_s2.to_radians(),
            ),
            _ => (0.0, 0.0, 0.0, 0.0),
        }
    }

    /// Reads `t_s, theta_deg` or `t_s, omega_deg_s` lines (comments `#` and a
    /// non-numeric header line are skipped).
    pub fn from_csv_str(text: &str, quantity: CsvQuantity) -> Result<Self, RotationCsvError> {
        let mut t = Vec::new();
        let mut y = Vec::new();
        let mut lines = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let parts: Vec<&str> = line
                .split([',', ';', '\t', ' '])
                .filter(|s| !s.is_empty())
                .collect();
            let nums: Option<Vec<f64>> = parts.iter().take(2).map(|s| s.parse().ok()).collect();
            match nums {
                Some(v) if v.len() == 2 && v.iter().all(|x| x.is_finite()) => {
                    if let Some(&last) = t.last()
                        && v[0] <= last
                    {
                        return Err(RotationCsvError::NotIncreasing {
                            line: k + 1,
                            t_s: v[0],
                        });
                    }
                    t.push(v[0]);
                    y.push(v[1].to_radians());
                    lines.push(k + 1);
                }
                _ if t.is_empty() && parts.iter().any(|s| s.parse::<f64>().is_err()) => continue,
                _ => {
                    return Err(RotationCsvError::BadLine {
                        line: k + 1,
                        text: raw.to_string(),
                    });
                }
            }
        }
        if t.len() < 3 {
            return Err(RotationCsvError::TooFew(t.len()));
        }
        let omega = match quantity {
            CsvQuantity::OmegaDegS => y,
            CsvQuantity::AngleDeg => {
                let n = t.len();
                (0..n)
                    .map(|i| {
                        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                        (y[b] - y[a]) / (t[b] - t[a])
                    })
                    .collect()
            }
        };
        // ω and its integral θ(t) must stay finite and physical (1e308°
        // samples overflow the differences): |ω| ≤ 10⁷ °/s, 500 × the
        // scene's trapezoid limit.
        let span = t[t.len() - 1] - t[0];
        let limit = MAX_CSV_OMEGA_DEG_S.to_radians();
        if let Some(i) = omega
            .iter()
            .position(|w: &f64| !(w.abs() <= limit && (w * span).is_finite()))
        {
            return Err(RotationCsvError::NotFinite { line: lines[i] });
        }
        Ok(Self::Sampled {
            t_s: t,
            omega_rad_s: omega,
        })
    }

    /// Angular velocity ω(t) in rad/s.
    pub fn omega_rad_s(&self, t: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Constant { omega_rad_s } => *omega_rad_s,
            Self::Trapezoidal { start_s, .. } => {
                let (ta, tc, td, wp) = self.trapezoid_phases();
                let s = t - start_s;
                if s <= 0.0 || s >= ta + tc + td {
                    0.0
                } else if s < ta {
                    wp * s / ta
                } else if s < ta + tc {
                    wp
                } else {
                    wp * (ta + tc + td - s) / td
                }
            }
            Self::Sampled { t_s, omega_rad_s } => Pchip::new(t_s, omega_rad_s).value(t),
        }
    }

    /// Angular acceleration α(t) in rad/s² (one-sided at kinks of the trapezoid).
    pub fn alpha_rad_s2(&self, t: f64) -> f64 {
        match self {
            Self::None | Self::Constant { .. } => 0.0,
            Self::Trapezoidal { start_s, .. } => {
                let (ta, tc, td, wp) = self.trapezoid_phases();
                let s = t - start_s;
                if s <= 0.0 || s >= ta + tc + td {
                    0.0
                } else if s < ta {
                    wp / ta
                } else if s < ta + tc {
                    0.0
                } else {
                    -wp / td
                }
            }
            Self::Sampled { t_s, omega_rad_s } => Pchip::new(t_s, omega_rad_s).derivative(t),
        }
    }

    /// Angle θ(t) in rad (θ(0) = 0).
    pub fn angle_rad(&self, t: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Constant { omega_rad_s } => omega_rad_s * t.max(0.0),
            Self::Trapezoidal { start_s, .. } => {
                let (ta, tc, td, wp) = self.trapezoid_phases();
                let s = (t - start_s).clamp(0.0, ta + tc + td);
                if s < ta {
                    0.5 * wp * s * s / ta
                } else if s < ta + tc {
                    0.5 * wp * ta + wp * (s - ta)
                } else {
                    let r = ta + tc + td - s;
                    0.5 * wp * ta + wp * tc + 0.5 * wp * td - 0.5 * wp * r * r / td
                }
            }
            Self::Sampled { t_s, omega_rad_s } => Pchip::new(t_s, omega_rad_s).integral(0.0, t),
        }
    }

    /// θ at each of the increasing times `t_s` (rad): for a sampled
    /// profile by adding the integral over each interval to the last
    /// angle (linear in the knots overall instead of quadratic), for the
    /// others [`angle_rad`](Self::angle_rad) at each time.
    pub fn angles_at(&self, t_s: &[f64]) -> Vec<f64> {
        match self {
            Self::Sampled {
                t_s: knots,
                omega_rad_s,
            } => {
                let p = Pchip::new(knots, omega_rad_s);
                let mut out = Vec::with_capacity(t_s.len());
                let (mut last_t, mut angle) = (0.0, 0.0);
                for &t in t_s {
                    if t >= last_t {
                        angle += p.integral(last_t, t);
                    } else {
                        angle = p.integral(0.0, t);
                    }
                    last_t = t;
                    out.push(angle);
                }
                out
            }
            _ => t_s.iter().map(|&t| self.angle_rad(t)).collect(),
        }
    }

    /// Means of α and ω² over the step `[t0, t1]`, for the step's load.
    ///
    /// The Euler and centrifugal forces are linear in α and ω², so their
    /// impulse over a step is exact when the load uses these means instead
    /// of values at one instant: `ᾱ = (ω(t1) − ω(t0))/Δt` exactly, and ω² is
    /// integrated by 4-point Gauss–Legendre on each smooth piece (split at
    /// the trapezoid's kinks or the samples' knots; exact for both, ω² being
    /// at most a degree-6 polynomial there). A point value would put the
    /// jumps of α at the trapezoid's kinks anywhere inside the step: an
    /// impulse error of up to `|Δα| Δt/2` at each kink.
    pub fn step_means(&self, t0: f64, t1: f64) -> StepMeans {
        let dt = t1 - t0;
        if !(dt > 0.0) {
            let w = self.omega_rad_s(t0);
            return StepMeans {
                alpha_rad_s2: self.alpha_rad_s2(t0),
                omega_sq_rad2_s2: w * w,
            };
        }
        let mut cuts = vec![t0];
        cuts.extend(self.breakpoints_within(t0, t1));
        cuts.push(t1);
        // Gauss–Legendre 4-point nodes and weights on [−1, 1]
        const X: [f64; 4] = [
            -0.861_136_311_594_052_6,
            -0.339_981_043_584_856_3,
            0.339_981_043_584_856_3,
            0.861_136_311_594_052_6,
        ];
        const W: [f64; 4] = [
            0.347_854_845_137_453_9,
            0.652_145_154_862_546_1,
            0.652_145_154_862_546_1,
            0.347_854_845_137_453_9,
        ];
        let mut integral = 0.0;
        for piece in cuts.windows(2) {
            let (a, b) = (piece[0], piece[1]);
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            for (x, w) in X.iter().zip(&W) {
                let omega = self.omega_rad_s(mid + half * x);
                integral += w * half * omega * omega;
            }
        }
        StepMeans {
            alpha_rad_s2: (self.omega_rad_s(t1) - self.omega_rad_s(t0)) / dt,
            omega_sq_rad2_s2: integral / dt,
        }
    }

    /// Times strictly inside `(t0, t1)` where ω is not smooth (kinks of
    /// the trapezoid, sample knots), in order.
    fn breakpoints_within(&self, t0: f64, t1: f64) -> Vec<f64> {
        let inside = |b: &f64| *b > t0 && *b < t1;
        match self {
            Self::Sampled { t_s, .. } => {
                // the knots are increasing: a slice, not a copy of all of them
                let from = t_s.partition_point(|&b| b <= t0);
                let to = t_s.partition_point(|&b| b < t1);
                t_s[from..to.max(from)].to_vec()
            }
            _ => self.breakpoints().into_iter().filter(inside).collect(),
        }
    }

    /// Times where ω has a kink (the trapezoid's phase boundaries; the
    /// knots of a sampled profile).
    pub fn kink_times(&self) -> Vec<f64> {
        self.breakpoints()
    }

    /// Times where ω is not smooth (kinks of the trapezoid, sample knots).
    fn breakpoints(&self) -> Vec<f64> {
        match self {
            Self::None => Vec::new(),
            Self::Constant { .. } => vec![0.0],
            Self::Trapezoidal { start_s, .. } => {
                let (ta, tc, td, _) = self.trapezoid_phases();
                vec![
                    *start_s,
                    start_s + ta,
                    start_s + ta + tc,
                    start_s + ta + tc + td,
                ]
            }
            Self::Sampled { t_s, .. } => t_s.clone(),
        }
    }

    /// Time (s) after which ω stays 0 (∞ for constant rotation).
    pub fn end_s(&self) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Constant { .. } => f64::INFINITY,
            Self::Trapezoidal { start_s, .. } => {
                let (ta, tc, td, _) = self.trapezoid_phases();
                start_s + ta + tc + td
            }
            Self::Sampled { t_s, .. } => *t_s.last().unwrap_or(&0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_at_adds_up_to_the_angle_of_each_time() {
        let t: Vec<f64> = (0..=400).map(|k| k as f64 * 1e-3).collect();
        let w: Vec<f64> = t.iter().map(|&x| (20.0 * x).sin() * 10.0).collect();
        let p = RotationProfile::Sampled {
            t_s: t,
            omega_rad_s: w,
        };
        let times: Vec<f64> = (0..50).map(|k| 0.003 + k as f64 * 0.0077).collect();
        let fast = p.angles_at(&times);
        for (a, &t) in fast.iter().zip(&times) {
            assert!((a - p.angle_rad(t)).abs() < 1e-12, "t {t}");
        }
        let trap = RotationProfile::default();
        assert_eq!(
            trap.angles_at(&[0.01, 0.05]),
            vec![trap.angle_rad(0.01), trap.angle_rad(0.05)]
        );
    }

    #[test]
    fn paper_trapezoid_timing_and_angle() {
        let p = RotationProfile::default();
        assert!((p.end_s() - 0.081275).abs() < 1e-5, "{}", p.end_s());
        assert!((p.angle_rad(1.0).to_degrees() - 90.0).abs() < 1e-9);
        assert!((p.omega_rad_s(0.05).to_degrees() - 1700.0).abs() < 1e-9);
        assert!((p.alpha_rad_s2(0.01).to_degrees() - 60000.0).abs() < 1e-6);
        // α integrates to ω, ω to θ (midpoint check)
        let h = 1e-7;
        for t in [0.01, 0.04, 0.07] {
            let dth = (p.angle_rad(t + h) - p.angle_rad(t - h)) / (2.0 * h);
            assert!((dth - p.omega_rad_s(t)).abs() < 1e-5);
        }
    }

    #[test]
    fn step_means_are_exact_across_the_kinks() {
        let p = RotationProfile::default();
        let (ta, tc, _, wp) = p.trapezoid_phases();
        // a step straddling the end of the acceleration ramp
        let (t0, t1) = (ta - 1e-4, ta + 3e-4);
        let m = p.step_means(t0, t1);
        let alpha_exact = (wp - wp * t0 / ta) / (t1 - t0);
        assert!((m.alpha_rad_s2 - alpha_exact).abs() < 1e-9 * alpha_exact.abs());
        // ∫ω² by a fine midpoint sum
        let n = 200_000;
        let h = (t1 - t0) / n as f64;
        let fine: f64 = (0..n)
            .map(|k| p.omega_rad_s(t0 + (k as f64 + 0.5) * h).powi(2) * h)
            .sum::<f64>()
            / (t1 - t0);
        assert!(
            (m.omega_sq_rad2_s2 - fine).abs() < 1e-8 * fine,
            "{} vs {fine}",
            m.omega_sq_rad2_s2
        );
        // ... while the point value at the step's midpoint misses the kink
        let point = p.alpha_rad_s2(0.5 * (t0 + t1));
        assert!((point - m.alpha_rad_s2).abs() > 0.2 * m.alpha_rad_s2.abs());
        // in the cruise both vanish / agree
        let c = p.step_means(ta + 0.5 * tc, ta + 0.5 * tc + 4e-4);
        assert!(
            c.alpha_rad_s2.abs() < 1e-6 && (c.omega_sq_rad2_s2 - wp * wp).abs() < 1e-9 * wp * wp
        );
    }

    #[test]
    fn csv_angle_profile_reproduces_the_trapezoid() {
        let p = RotationProfile::default();
        let mut text = String::from("t_s,theta_deg\n");
        for k in 0..=200 {
            let t = k as f64 * 0.0005;
            text.push_str(&format!("{t},{}\n", p.angle_rad(t).to_degrees()));
        }
        let s = RotationProfile::from_csv_str(&text, CsvQuantity::AngleDeg).unwrap();
        assert!((s.angle_rad(0.1).to_degrees() - 90.0).abs() < 0.1);
        assert!((s.omega_rad_s(0.05) - p.omega_rad_s(0.05)).abs() < 1e-6);
        assert!(matches!(
            RotationProfile::from_csv_str("0,1\n0,2\n1,3\n", CsvQuantity::AngleDeg),
            Err(RotationCsvError::NotIncreasing { line: 2, .. })
        ));
        assert!(matches!(
            RotationProfile::from_csv_str("0,1\nx y z\n", CsvQuantity::AngleDeg),
            Err(RotationCsvError::BadLine { line: 2, .. })
        ));
    }
}
