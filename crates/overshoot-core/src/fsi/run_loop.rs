//! The one run loop of every transient stepper (the full FE solver, the
//! reduced model's recorded and lean runs): how many steps to the end
//! time, which steps are output steps, and when progress is reported and
//! cancellation polled. A stepper supplies its step and its output action;
//! the loop owns the cadence and the `Cancelled` error.

use super::error::FsiError;
use super::output::RunControl;
use super::params::TimeParams;

/// Steps left to `time.end_s` from `t_now_s`, and the output cadence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepPlan {
    pub n_steps: usize,
    /// Every `every`-th step (by the global step count) is an output step.
    pub every: usize,
}

impl StepPlan {
    pub fn new(time: &TimeParams, t_now_s: f64) -> Self {
        Self {
            n_steps: ((time.end_s - t_now_s) / time.dt_s).round().max(0.0) as usize,
            every: ((time.output_interval_s / time.dt_s).round() as usize).max(1),
        }
    }

    /// Whether the `k`-th step of this run (1-based), global step `step`,
    /// records output: every `every` steps and always the last.
    pub fn is_output(&self, step: usize, k: usize) -> bool {
        step.is_multiple_of(self.every) || k == self.n_steps
    }
}

/// When the loop reports progress and polls for cancellation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PollAt {
    /// After every step (the full solver: steps are slow).
    EveryStep,
    /// After output steps only (the lean reduced run: steps are µs).
    OutputSteps,
}

/// Runs the `plan`'s steps: `step` advances one step, `output` records an
/// output step; `clock` reads the stepper's `(t_s, step)`. Stops with
/// [`FsiError::Cancelled`] when `control` asks.
pub fn run_steps<S>(
    stepper: &mut S,
    plan: StepPlan,
    control: &dyn RunControl,
    poll: PollAt,
    mut step: impl FnMut(&mut S) -> Result<(), FsiError>,
    mut output: impl FnMut(&mut S) -> Result<(), FsiError>,
    clock: impl Fn(&S) -> (f64, usize),
) -> Result<(), FsiError> {
    for k in 1..=plan.n_steps {
        step(stepper)?;
        let (t_s, global) = clock(stepper);
        let is_output = plan.is_output(global, k);
        if is_output {
            output(stepper)?;
        }
        if is_output || poll == PollAt::EveryStep {
            control.progress(k as f64 / plan.n_steps as f64, t_s);
            if control.cancelled() {
                return Err(FsiError::Cancelled { t_s, step: global });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    struct Counter {
        t_s: f64,
        step: usize,
        outputs: Vec<usize>,
    }

    struct CancelAfter(usize, Cell<usize>);
    impl RunControl for CancelAfter {
        fn cancelled(&self) -> bool {
            self.1.set(self.1.get() + 1);
            self.1.get() > self.0
        }
    }

    fn time(end_s: f64, out_s: f64) -> TimeParams {
        TimeParams {
            dt_s: 0.1,
            end_s,
            output_interval_s: out_s,
            theta: 0.5,
        }
    }

    fn run(
        plan: StepPlan,
        control: &dyn RunControl,
        poll: PollAt,
    ) -> (Counter, Result<(), FsiError>) {
        let mut c = Counter {
            t_s: 0.0,
            step: 0,
            outputs: Vec::new(),
        };
        let r = run_steps(
            &mut c,
            plan,
            control,
            poll,
            |c| {
                c.step += 1;
                c.t_s += 0.1;
                Ok(())
            },
            |c| {
                c.outputs.push(c.step);
                Ok(())
            },
            |c| (c.t_s, c.step),
        );
        (c, r)
    }

    #[test]
    fn outputs_every_interval_and_at_the_end() {
        let plan = StepPlan::new(&time(1.05, 0.3), 0.0);
        assert_eq!(
            plan,
            StepPlan {
                n_steps: 11,
                every: 3
            }
        );
        let (c, r) = run(plan, &super::super::output::NoControl, PollAt::EveryStep);
        r.expect("runs");
        assert_eq!(c.outputs, [3, 6, 9, 11]);
    }

    #[test]
    fn cancel_is_polled_per_step_or_per_output_step() {
        let plan = StepPlan::new(&time(1.0, 0.4), 0.0);
        let (c, r) = run(plan, &CancelAfter(2, Cell::new(0)), PollAt::EveryStep);
        assert!(
            matches!(r, Err(FsiError::Cancelled { step: 3, .. })),
            "{r:?}"
        );
        assert_eq!(c.step, 3);
        let (c, r) = run(plan, &CancelAfter(1, Cell::new(0)), PollAt::OutputSteps);
        assert!(
            matches!(r, Err(FsiError::Cancelled { step: 8, .. })),
            "{r:?}"
        );
        assert_eq!(c.outputs, [4, 8]);
    }
}
