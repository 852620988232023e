//! Progress reporting and cancellation for long work (meshing, simulation,
//! rendering, video analysis), shared by the GUI worker threads and the CLI.
//!
//! The core never spawns threads for this: a caller passes a [`Progress`]
//! that forwards fractions to whoever listens and carries a cancel flag that
//! long loops poll through [`Progress::check`].

use std::sync::atomic::{AtomicBool, Ordering};

/// Returned by long work when the user cancelled it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("cancelled by the user")]
pub struct Cancelled;

/// A progress sink plus a cancel flag. Cheap to pass by reference.
pub struct Progress<'a> {
    report: &'a (dyn Fn(f64, &str) + Sync),
    cancel: Option<&'a AtomicBool>,
}

impl<'a> Progress<'a> {
    /// Progress that reports to `report(fraction 0..=1, stage label)` and stops when `cancel` is set.
    pub fn new(report: &'a (dyn Fn(f64, &str) + Sync), cancel: Option<&'a AtomicBool>) -> Self {
        Self { report, cancel }
    }

    /// Progress that goes nowhere and is never cancelled.
    pub fn none() -> Progress<'static> {
        Progress {
            report: &|_, _| {},
            cancel: None,
        }
    }

    /// Report `fraction` (clamped to 0..=1) of the work done, in `stage`.
    pub fn report(&self, fraction: f64, stage: &str) {
        (self.report)(fraction.clamp(0.0, 1.0), stage);
    }

    /// `Err(Cancelled)` once the cancel flag is set.
    pub fn check(&self) -> Result<(), Cancelled> {
        match self.cancel {
            Some(flag) if flag.load(Ordering::Relaxed) => Err(Cancelled),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn reports_and_cancels() {
        let seen = Mutex::new(Vec::new());
        let sink = |f: f64, s: &str| seen.lock().unwrap().push((f, s.to_string()));
        let flag = AtomicBool::new(false);
        let p = Progress::new(&sink, Some(&flag));
        p.report(1.5, "mesh");
        assert!(p.check().is_ok());
        flag.store(true, Ordering::Relaxed);
        assert_eq!(p.check(), Err(Cancelled));
        assert_eq!(seen.lock().unwrap()[0], (1.0, "mesh".to_string()));
        assert!(Progress::none().check().is_ok());
    }
}
