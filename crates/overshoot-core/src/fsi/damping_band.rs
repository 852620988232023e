//! The damping-level rule of every stepper (full FE, reduced, lean): the
//! step matrix keeps a piecewise-constant Kelvin–Voigt level `η_k ≥ C(t)`
//! and is refactorised with `η_k = (1 + tol/2) C(t)` when `C(t) > η_k` or
//! `C(t) < η_k/(1 + tol)` (see `DampingParams::level_tolerance` for why the
//! remainder `C − η_k ≤ 0` stays explicit). A fixed level never moves.

use super::params::FsiParams;

/// The current matrix level and how it follows `C(t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampingBand {
    /// The matrix level `η_k` (Pa·s).
    pub level_pa_s: f64,
    /// The band's tolerance `tol` (0 without damping).
    tolerance: f64,
    /// Never refactorise (a fixed level, or no damping).
    pub fixed: bool,
}

impl DampingBand {
    /// The level a run starts at: the scene's fixed level, or `C(0)` raised
    /// by half the band.
    pub fn initial(params: &FsiParams) -> Self {
        let Some(d) = params.damping.as_ref() else {
            return Self {
                level_pa_s: 0.0,
                tolerance: 0.0,
                fixed: true,
            };
        };
        let level_pa_s = d
            .fixed_level_pa_s
            .unwrap_or_else(|| d.c_pa_s(0.0) * (1.0 + 0.5 * d.level_tolerance));
        Self {
            level_pa_s,
            tolerance: d.level_tolerance,
            fixed: d.fixed_level_pa_s.is_some(),
        }
    }

    /// Moves the level when `c_pa_s = C(t)` leaves the band; `true` when it
    /// moved (the step matrix must be refactorised).
    pub fn follow(&mut self, c_pa_s: f64) -> bool {
        if self.fixed {
            return false;
        }
        let out = c_pa_s > self.level_pa_s || c_pa_s < self.level_pa_s / (1.0 + self.tolerance);
        if out {
            self.level_pa_s = c_pa_s * (1.0 + 0.5 * self.tolerance);
        }
        out
    }

    /// Holds the level at `level_pa_s` for the rest of the run.
    pub fn fix_at(&mut self, level_pa_s: f64) {
        self.level_pa_s = level_pa_s;
        self.fixed = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fsi::params::DampingParams;

    #[test]
    fn the_level_stays_above_c_and_within_the_band() {
        let mut p = FsiParams {
            damping: Some(DampingParams::paper_table3(vec!["z".into()])),
            ..Default::default()
        };
        let mut band = DampingBand::initial(&p);
        assert_eq!(band.level_pa_s, 125.0, "C(0) = 100 raised by tol/2 = 0.25");
        let d = p.damping.clone().unwrap();
        let mut moves = 0;
        for k in 0..=400 {
            let c = d.c_pa_s(k as f64 * 5e-4);
            moves += usize::from(band.follow(c));
            assert!(
                band.level_pa_s >= c && c >= band.level_pa_s / 1.5 - 1e-12,
                "{k}"
            );
        }
        assert!((4..40).contains(&moves), "{moves} refactorisations");
        p.damping.as_mut().unwrap().fixed_level_pa_s = Some(400.0);
        let mut fixed = DampingBand::initial(&p);
        assert!(!fixed.follow(1.0) && fixed.level_pa_s == 400.0);
        let mut none = DampingBand::initial(&FsiParams::default());
        assert!(!none.follow(0.0) && none.level_pa_s == 0.0);
    }
}
