//! Remeshing off the UI thread.
//!
//! [`RemeshWorker::start`] spawns a thread that runs
//! [`crate::mesh_source::build`] with an [`overshoot_core::progress::Progress`]
//! wired to a shared progress value and a cancel flag. A new request cancels
//! the running one (the latest scene wins); results of a superseded job are
//! dropped. The UI polls [`RemeshWorker::poll`] once per frame; the worker
//! asks for a repaint whenever it reports, so the window shows progress
//! without spinning.

use crate::mesh_source::{self, BuildError, MeshProduct};
use overshoot_core::progress::Progress;
use overshoot_core::scene::Scene;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// What a finished job delivers.
pub enum WorkerEvent {
    Finished(Box<MeshProduct>),
    Failed(String),
    Cancelled,
}

/// Progress of the running job, as last reported by the core.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobProgress {
    /// 0..=1.
    pub fraction: f64,
    pub stage: String,
    pub elapsed_secs: f64,
}

struct Job {
    cancel: Arc<AtomicBool>,
    progress: Arc<Mutex<(f64, String)>>,
    result: Receiver<Result<MeshProduct, BuildError>>,
    started: Instant,
}

/// Runs at most one remesh at a time, off the UI thread.
#[derive(Default)]
pub struct RemeshWorker {
    job: Option<Job>,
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
        self.cancel();
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(Mutex::new((0.0, "starting".to_string())));
        let (tx, rx) = mpsc::channel();
        let (cancel_t, progress_t) = (cancel.clone(), progress.clone());
        let spawned = std::thread::Builder::new()
            .name("remesh".into())
            .spawn(move || {
                let sink = |fraction: f64, stage: &str| {
                    if let Ok(mut p) = progress_t.lock() {
                        *p = (fraction, stage.to_string());
                    }
                    repaint();
                };
                let p = Progress::new(&sink, Some(&cancel_t));
                let result = mesh_source::build(&scene, scene_dir.as_deref(), &p);
                // The receiver is gone when the job was superseded: nothing to do.
                let _ = tx.send(result);
                repaint();
            });
        if let Err(e) = spawned {
            let (tx, rx2) = mpsc::channel();
            let _ = tx.send(Err(BuildError::Failed(format!(
                "cannot start the meshing thread: {e}"
            ))));
            self.job = Some(Job {
                cancel,
                progress,
                result: rx2,
                started: Instant::now(),
            });
            return;
        }
        self.job = Some(Job {
            cancel,
            progress,
            result: rx,
            started: Instant::now(),
        });
    }

    /// Ask the running job to stop; it reports [`WorkerEvent::Cancelled`] soon after.
    pub fn cancel(&mut self) {
        if let Some(job) = &self.job {
            job.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Whether a job is running.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// Whether the running job was asked to stop.
    pub fn is_cancelling(&self) -> bool {
        self.job
            .as_ref()
            .is_some_and(|j| j.cancel.load(Ordering::Relaxed))
    }

    /// Progress of the running job, if any.
    pub fn progress(&self) -> Option<JobProgress> {
        let job = self.job.as_ref()?;
        let (fraction, stage) = job
            .progress
            .lock()
            .map(|p| p.clone())
            .unwrap_or_else(|_| (0.0, String::new()));
        Some(JobProgress {
            fraction,
            stage,
            elapsed_secs: job.started.elapsed().as_secs_f64(),
        })
    }

    /// The outcome of the running job once it has ended.
    pub fn poll(&mut self) -> Option<WorkerEvent> {
        let job = self.job.as_ref()?;
        let event = match job.result.try_recv() {
            Ok(Ok(product)) => WorkerEvent::Finished(Box::new(product)),
            Ok(Err(BuildError::Cancelled)) => WorkerEvent::Cancelled,
            Ok(Err(BuildError::Failed(message))) => WorkerEvent::Failed(message),
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => {
                WorkerEvent::Failed("the meshing thread stopped unexpectedly".into())
            }
        };
        self.job = None;
        Some(event)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finishes_off_thread() {
        let mut worker = RemeshWorker::default();
        worker.start(Scene::porcine_default(), None, || {});
        assert!(worker.is_busy());
        let deadline = Instant::now() + std::time::Duration::from_secs(120);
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
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
            }
        }
        assert!(!worker.is_busy());
    }
}
