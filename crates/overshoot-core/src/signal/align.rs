//! Time alignment to the end of the rotation, t_stop.
//!
//! - From a stage log (ω(t) in °/s, or θ(t) in ° differentiated by central
//!   differences): t_stop is where |ω| last falls below `frac`·max|ω|,
//!   linearly interpolated between the bracketing log samples.
//! - From the recording's P1 track x₁(t) [mm]: P1 moves with the globe
//!   (≈0.066 mm per degree), so its speed |ẋ₁| (central differences over
//!   consecutive valid frames) follows the stage's trapezoidal profile. The
//!   deceleration ramp is linear in time: samples after the last one above
//!   `hi_frac`·peak and down to `lo_frac`·peak are fitted by a line whose zero
//!   is t_stop (sub-frame). With fewer than 2 ramp samples, the first sample
//!   below `lo_frac`·peak is used.
//!
//! **The alignment rule** (one for simulated and recorded traces): both are
//! compared on the stop axis `t − t_stop`, [`on_stop_axis`]; the simulated
//! t_stop is the end of the nominal rotation profile (`model::Motion`), the
//! recorded one comes from the functions here. What the estimate misses
//! is a fit's stop-time offset (a nuisance parameter), never a second rule.
//!
//! Stage-log CSV: a header row naming the columns, `t_s` and either
//! `omega_deg_s` or `theta_deg`; `#` lines are comments.

use super::error::{Result, SignalError};
use super::trace::Trace;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How t_stop was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StopEstimate {
    /// End of the rotation [s, in the trace's clock].
    pub t_stop_s: f64,
    /// "stage-log", "p1-ramp-fit" or "p1-threshold".
    pub method: String,
    /// Peak speed seen (°/s for logs, mm/s for P1).
    pub peak_speed: f64,
    /// Samples used by the ramp fit.
    pub ramp_samples: usize,
}

/// The one alignment rule: `trace` on the stop axis (t = 0 at `t_stop_s`).
pub fn on_stop_axis(trace: &Trace, t_stop_s: f64) -> Trace {
    trace.shifted(t_stop_s)
}

/// t_stop from angular velocity samples.
pub fn stop_from_velocity(t_s: &[f64], omega: &[f64], frac: f64) -> Result<StopEstimate> {
    if t_s.len() != omega.len() {
        return Err(SignalError::LengthMismatch {
            what: "stage log t_s vs omega",
            a: t_s.len(),
            b: omega.len(),
        });
    }
    let peak = omega.iter().map(|w| w.abs()).fold(0.0, f64::max);
    if peak <= 0.0 {
        return Err(SignalError::NotFound("the stage log never moves".into()));
    }
    if !peak.is_finite() {
        return Err(SignalError::NotFound(
            "the stage log's speed is not finite (values too large or samples too close in time)"
                .into(),
        ));
    }
    if !(frac > 0.0 && frac <= 1.0) {
        return Err(SignalError::InvalidParameter {
            field: "frac",
            message: format!(
                "{frac}: the stop threshold is a fraction of the peak speed in (0, 1]"
            ),
        });
    }
    let thr = frac * peak;
    let last = (0..omega.len())
        .rev()
        .find(|&i| omega[i].abs() >= thr)
        .ok_or_else(|| SignalError::NotFound(format!("no speed sample reaches {thr}")))?;
    let t_stop = if last + 1 < omega.len() {
        let (a, b) = (omega[last].abs(), omega[last + 1].abs());
        let w = if a != b { (a - thr) / (a - b) } else { 0.0 };
        t_s[last] + w * (t_s[last + 1] - t_s[last])
    } else {
        t_s[last]
    };
    if !t_stop.is_finite() {
        return Err(SignalError::NotFound(format!(
            "the stop time is not finite (log samples {} and {} at t = {} s)",
            last,
            last + 1,
            t_s[last]
        )));
    }
    Ok(StopEstimate {
        t_stop_s: t_stop,
        method: "stage-log".into(),
        peak_speed: peak,
        ramp_samples: 0,
    })
}

/// t_stop from angle samples (differentiated).
pub fn stop_from_angle(t_s: &[f64], theta: &[f64], frac: f64) -> Result<StopEstimate> {
    if t_s.len() != theta.len() || t_s.len() < 3 {
        return Err(SignalError::TooFewSamples {
            what: "stage log (angle)",
            have: t_s.len().min(theta.len()),
            need: 3,
        });
    }
    let n = t_s.len();
    let omega: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (theta[b] - theta[a]) / (t_s[b] - t_s[a])
        })
        .collect();
    stop_from_velocity(t_s, &omega, frac)
}

/// Read a stage log CSV and find t_stop (`frac` of the peak speed).
pub fn stop_from_log_file(path: &Path, frac: f64) -> Result<StopEstimate> {
    let text = std::fs::read_to_string(path).map_err(|e| SignalError::Log {
        path: path.display().to_string(),
        line: None,
        message: e.to_string(),
    })?;
    stop_from_log_str(&text, &path.display().to_string(), frac)
}

/// Parse stage-log CSV text and find t_stop; `source_name` (the path)
/// names it in errors.
pub fn stop_from_log_str(text: &str, source_name: &str, frac: f64) -> Result<StopEstimate> {
    let err = |line: Option<usize>, message: String| SignalError::Log {
        path: source_name.to_string(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| err(None, "empty log".into()))?;
    let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let it = find("t_s").ok_or_else(|| err(Some(hl + 1), "no `t_s` column".into()))?;
    let (iv, is_angle) = match (find("omega_deg_s"), find("theta_deg")) {
        (Some(i), _) => (i, false),
        (None, Some(i)) => (i, true),
        _ => {
            return Err(err(
                Some(hl + 1),
                "need an `omega_deg_s` or `theta_deg` column".into(),
            ));
        }
    };
    let (mut t, mut v) = (Vec::new(), Vec::new());
    for (n, l) in lines {
        let f: Vec<&str> = l.split(',').map(|c| c.trim()).collect();
        let get = |i: usize| -> Result<f64> {
            f.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(
                        Some(n + 1),
                        format!("column {} is not a finite number", i + 1),
                    )
                })
        };
        let ti = get(it)?;
        if let Some(&previous) = t.last()
            && ti <= previous
        {
            return Err(err(
                Some(n + 1),
                format!("t_s = {ti} does not increase (previous {previous})"),
            ));
        }
        t.push(ti);
        v.push(get(iv)?);
    }
    if is_angle {
        stop_from_angle(&t, &v, frac)
    } else {
        stop_from_velocity(&t, &v, frac)
    }
}

/// Parameters of the P1-based stop detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct P1StopParams {
    /// Below this peak speed P1 is deemed not to move [mm/s]. Default 2.
    pub min_peak_speed_mm_s: f64,
    /// Ramp samples start below this fraction of the peak. Default 0.8.
    pub hi_frac: f64,
    /// Ramp samples end at this fraction of the peak. Default 0.15.
    pub lo_frac: f64,
}

impl Default for P1StopParams {
    fn default() -> Self {
        P1StopParams {
            min_peak_speed_mm_s: 2.0,
            hi_frac: 0.8,
            lo_frac: 0.15,
        }
    }
}

/// t_stop from P1's horizontal track [mm].
pub fn stop_from_p1(p1_x: &Trace, p: &P1StopParams) -> Result<StopEstimate> {
    let n = p1_x.len();
    let (t, x) = (&p1_x.t_s, &p1_x.value_mm);
    let mut speed = vec![f64::NAN; n];
    for i in 1..n.saturating_sub(1) {
        if x[i - 1].is_finite() && x[i + 1].is_finite() && x[i].is_finite() {
            speed[i] = ((x[i + 1] - x[i - 1]) / (t[i + 1] - t[i - 1])).abs();
        }
    }
    let (kp, peak) = speed
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, s)| (i, *s))
        .ok_or(SignalError::TooFewSamples {
            what: "P1 track (3 consecutive valid frames)",
            have: p1_x.valid_count(),
            need: 3,
        })?;
    if peak < p.min_peak_speed_mm_s {
        return Err(SignalError::NotFound(format!(
            "P1 does not move (peak speed {peak:.3} mm/s < {} mm/s): give a stage log",
            p.min_peak_speed_mm_s
        )));
    }
    // Last sample above hi·peak, then the ramp down to lo·peak.
    let start = (kp..n)
        .rev()
        .find(|&i| speed[i].is_finite() && speed[i] >= p.hi_frac * peak)
        .unwrap_or(kp);
    let mut ramp = Vec::new();
    let mut first_below = None;
    for (i, &s) in speed.iter().enumerate().skip(start + 1) {
        if !s.is_finite() {
            continue;
        }
        if s < p.lo_frac * peak {
            first_below = Some(i);
            break;
        }
        ramp.push(i);
    }
    if ramp.len() >= 2 {
        let m = ramp.len() as f64;
        let (st, ss) = ramp
            .iter()
            .fold((0.0, 0.0), |a, &i| (a.0 + t[i], a.1 + speed[i]));
        let (mt, ms) = (st / m, ss / m);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for &i in &ramp {
            sxy += (t[i] - mt) * (speed[i] - ms);
            sxx += (t[i] - mt).powi(2);
        }
        let slope = sxy / sxx;
        if slope < 0.0 {
            return Ok(StopEstimate {
                t_stop_s: mt - ms / slope,
                method: "p1-ramp-fit".into(),
                peak_speed: peak,
                ramp_samples: ramp.len(),
            });
        }
    }
    let i = first_below
        .ok_or_else(|| SignalError::NotFound("P1 never stops in the recording".into()))?;
    Ok(StopEstimate {
        t_stop_s: t[i],
        method: "p1-threshold".into(),
        peak_speed: peak,
        ramp_samples: ramp.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trapezoid: accelerate 0..ta, cruise, decelerate to stop at t_stop.
    fn trapezoid_angle(t: f64, t_stop: f64) -> f64 {
        let (w, ta, tc) = (1700.0, 1700.0 / 60000.0, 0.0246);
        let t0 = t_stop - 2.0 * ta - tc;
        let u = t - t0;
        if u <= 0.0 {
            0.0
        } else if u < ta {
            0.5 * 60000.0 * u * u
        } else if u < ta + tc {
            0.5 * w * ta + w * (u - ta)
        } else if u < 2.0 * ta + tc {
            let v = u - ta - tc;
            0.5 * w * ta + w * tc + w * v - 0.5 * 60000.0 * v * v
        } else {
            w * ta + w * tc
        }
    }

    #[test]
    fn p1_ramp_fit_finds_the_stop_to_a_fraction_of_a_frame() {
        let t_stop = 0.0731;
        let fps = 640.0;
        let x: Vec<f64> = (0..200)
            .map(|i| 0.066 * (trapezoid_angle(i as f64 / fps, t_stop) - 90.0))
            .collect();
        let tr = Trace::uniform(0.0, 1.0 / fps, x);
        let s = stop_from_p1(&tr, &P1StopParams::default()).unwrap();
        assert_eq!(s.method, "p1-ramp-fit");
        assert!((s.t_stop_s - t_stop).abs() < 0.2 / fps, "{s:?}");
    }

    #[test]
    fn stage_angle_log_gives_the_stop() {
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-4).collect();
        let th: Vec<f64> = t.iter().map(|&t| trapezoid_angle(t, 0.09)).collect();
        let s = stop_from_angle(&t, &th, 0.01).unwrap();
        // 1 % of peak speed is reached 0.28 ms before the stop on a 60000 °/s² ramp.
        assert!((s.t_stop_s - 0.09).abs() < 5e-4, "{s:?}");
    }

    #[test]
    fn still_p1_is_refused() {
        let tr = Trace::uniform(0.0, 1.0 / 640.0, vec![1.0; 50]);
        assert!(matches!(
            stop_from_p1(&tr, &P1StopParams::default()),
            Err(SignalError::NotFound(_))
        ));
    }
}
