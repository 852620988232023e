//! Remeshing off the UI thread, on the app's one job type
//! ([`crate::worker::JobSlot`]).
//!
//! [`RemeshWorker::start`] runs [`crate::mesh_source::build`] with the
//! job's `Progress` (fraction, stage, cancel flag). A new request cancels
//! the running one (the latest scene wins); results of a superseded job
//! are dropped. The UI polls [`RemeshWorker::poll`] once per frame.

use crate::mesh_source::{self, BuildError, MeshProduct};
use crate::worker::{JobOutcome, JobProgress, JobSlot};
use overshoot_core::scene::Scene;
use std::path::PathBuf;

/// What a finished job delivers.
pub enum WorkerEvent {
    Finished(Box<MeshProduct>),
    Failed(String),
    Cancelled,
}

/// Runs at most one remesh at a time, off the UI thread.
#[derive(Default)]
pub struct RemeshWorker {
    slot: JobSlot<Result<MeshProduct, BuildError>>,
}

impl RemeshWorker {
    /// Start meshing `scene`, cancelling any job still running.
    /// `repaint` is called from the worker thread whenever there is news.
    /// `scene_dir` resolves a Gmsh file the scene imports.
    pub fn start(
        &mut self,
        scene: Scene,
        scene_dir: Option<PathBuf>,
        repaint: impl Fn() + Send + Sync + 'static,
    ) {
        self.slot.start("remesh", repaint, move |job| {
            job.with_progress(0.0, 1.0, |p| {
                mesh_source::build(&scene, scene_dir.as_deref(), p)
            })
        });
    }

    /// Ask the running job to stop; it reports [`WorkerEvent::Cancelled`] soon after.
    pub fn cancel(&mut self) {
        self.slot.cancel();
    }

    /// Whether a job is running.
    pub fn is_busy(&self) -> bool {
        self.slot.is_busy()
    }

    /// Whether the running job was asked to stop.
    pub fn is_cancelling(&self) -> bool {
        self.slot.is_cancelling()
    }

    /// Progress of the running job, if any.
    pub fn progress(&self) -> Option<JobProgress> {
        self.slot.progress()
    }

    /// The outcome of the running job once it has ended.
    pub fn poll(&mut self) -> Option<WorkerEvent> {
        Some(match self.slot.poll()? {
            JobOutcome::Done(Ok(product)) => WorkerEvent::Finished(Box::new(product)),
            JobOutcome::Done(Err(BuildError::Cancelled)) => WorkerEvent::Cancelled,
            JobOutcome::Done(Err(BuildError::Failed(message))) => WorkerEvent::Failed(message),
            JobOutcome::Lost(message) => WorkerEvent::Failed(message),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[test]
    fn finishes_off_thread() {
        let mut worker = RemeshWorker::default();
        worker.start(Scene::porcine_default(), None, || {});
        assert!(worker.is_busy());
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            match worker.poll() {
                Some(WorkerEvent::Finished(p)) => {
                    assert!(p.summary.elements > 0);
                    break;
                }
                Some(WorkerEvent::Failed(m)) => panic!("{m}"),
                Some(WorkerEvent::Cancelled) => panic!("cancelled"),
                None => {
                    assert!(Instant::now() < deadline, "meshing took too long");
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
        }
        assert!(!worker.is_busy());
    }
}
