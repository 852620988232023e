//! A catalogue of test problems with known answers, shared by the fit tests.

use crate::fit::{FitModel, FitModelError, ParamSpec, Target};
use crate::imaging::rng::Rng;

/// `n` samples evenly on `[0, t_end_s]`.
pub fn times(n: usize, t_end_s: f64) -> Vec<f64> {
    (0..n)
        .map(|i| t_end_s * i as f64 / (n - 1) as f64)
        .collect()
}

/// A trace target: `truth(t)` plus Gaussian noise of `sigma` (seeded).
pub fn noisy_target(t: &[f64], truth: impl Fn(f64) -> f64, sigma: f64, seed: u64) -> Target {
    let mut rng = Rng::new(seed);
    let y: Vec<f64> = t.iter().map(|&t| truth(t) + sigma * rng.normal()).collect();
    Target::trace(t, &y, &vec![sigma; t.len()]).unwrap()
}

/// `y = A e^{−ζωt} sin(ω_d t + φ)`, `ω_d = ω√(1 − ζ²)`; x = [A, ζ, ω (rad/s), φ (rad)].
pub struct DampedSine {
    pub t: Vec<f64>,
}

impl DampedSine {
    /// The truth of the calibration and profile tests: A, ζ, ω (12 Hz), φ.
    pub const TRUTH: [f64; 4] = [1.0, 0.08, 2.0 * std::f64::consts::PI * 12.0, 0.4];
    /// The parameters' keys, in `x` order.
    pub const KEYS: [&str; 4] = ["amp", "zeta", "omega", "phi"];
    /// Their boxes.
    pub const BOXES: [&str; 4] = [
        "amp=0.1..10",
        "zeta=0.01..0.5",
        "omega=30..150",
        "phi=-1.5..1.5",
    ];

    /// The specs of [`Self::BOXES`].
    pub fn specs() -> Vec<ParamSpec> {
        Self::BOXES.map(|s| ParamSpec::parse(s).unwrap()).to_vec()
    }

    /// [`Self::specs`] started `factor` × the truth (tests about the
    /// intervals, not the search).
    pub fn specs_started_at_truth_times(factor: f64) -> Vec<ParamSpec> {
        Self::specs()
            .into_iter()
            .zip(Self::TRUTH)
            .map(|(s, x)| s.with_start(x * factor).unwrap())
            .collect()
    }

    pub fn value(x: &[f64], t: f64) -> f64 {
        let (a, zeta, omega, phi) = (x[0], x[1], x[2], x[3]);
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        a * (-zeta * omega * t).exp() * (omega_d * t + phi).sin()
    }
}

impl FitModel for DampedSine {
    fn n_outputs(&self) -> usize {
        self.t.len()
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), FitModelError> {
        for (o, &t) in out.iter_mut().zip(&self.t) {
            *o = Self::value(x, t);
        }
        Ok(())
    }
}

/// Sample standard deviation.
pub fn std_dev(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}
