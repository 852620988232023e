//! The one background job type of the app: work off the UI thread with
//! progress, cancel and latest-wins.
//!
//! - [`Job`]: one piece of work on its own thread. The work receives a
//!   [`JobContext`] through which it reports `(fraction, stage)`, polls the
//!   cancel flag and hands the core a `progress::Progress` or a
//!   `fsi::RunControl`. The UI [`Job::poll`]s once per frame (never
//!   blocking) and reads [`Job::progress`]; the thread asks egui for a
//!   repaint whenever it reports (at most every 30 ms) and when it ends.
//! - [`JobSlot`]: at most one job of a kind; starting a new one cancels the
//!   running one and drops its result (remeshing, fits, a diagnosis).
//! - [`LatestJob`]: latest wins without piling up threads: while a job runs,
//!   a newer request waits in a one-place queue (an older waiting request is
//!   replaced); each finished result is delivered with its request number
//!   (the live preview of the fast model, where an evaluation cannot be
//!   interrupted).
//!
//! No method of these types waits for the worker thread: the UI thread
//! only ever `try_recv`s a channel and locks a mutex the worker holds for
//! a few instructions (tested in `tests/lab_view.rs`).

use overshoot_core::fsi::RunControl;
use overshoot_core::progress::Progress;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Progress of a running job, as last reported by its work.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobProgress {
    /// 0..=1.
    pub fraction: f64,
    pub stage: String,
    pub elapsed_secs: f64,
}

/// How a job ended, as [`Job::poll`] hands it over.
#[derive(Debug)]
pub enum JobOutcome<T> {
    /// The work returned (its value may itself say "cancelled").
    Done(T),
    /// The thread could not start or panicked: the message says so.
    Lost(String),
}

/// What the work sees: progress, cancel, repaint.
#[derive(Clone)]
pub struct JobContext {
    cancel: Arc<AtomicBool>,
    progress: Arc<Mutex<(f64, String)>>,
    repaint: Arc<dyn Fn() + Send + Sync>,
    last_repaint: Arc<Mutex<Instant>>,
}

impl JobContext {
    /// A context with no UI behind it (benchmarks, unit tests).
    pub fn detached() -> Self {
        Self::new(Arc::new(|| {}))
    }

    fn new(repaint: Arc<dyn Fn() + Send + Sync>) -> Self {
        Self {
            cancel: Arc::new(AtomicBool::new(false)),
            progress: Arc::new(Mutex::new((0.0, "starting".into()))),
            repaint,
            last_repaint: Arc::new(Mutex::new(Instant::now())),
        }
    }

    /// Report `fraction` (0..=1) of the work done in `stage` (an empty
    /// stage keeps the previous label).
    pub fn report(&self, fraction: f64, stage: &str) {
        if let Ok(mut p) = self.progress.lock() {
            p.0 = fraction.clamp(0.0, 1.0);
            if !stage.is_empty() {
                p.1 = stage.to_string();
            }
        }
        self.repaint_throttled();
    }

    /// Whether the user asked the job to stop.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The cancel flag, for core APIs that take one.
    pub fn cancel_flag(&self) -> &AtomicBool {
        &self.cancel
    }

    /// Run `f` with a core `Progress` wired to this job; the fractions the
    /// core reports are mapped into `[from, to]` of the job's bar.
    pub fn with_progress<R>(&self, from: f64, to: f64, f: impl FnOnce(&Progress) -> R) -> R {
        let sink = |fraction: f64, stage: &str| self.report(from + (to - from) * fraction, stage);
        let progress = Progress::new(&sink, Some(&self.cancel));
        f(&progress)
    }

    /// A `fsi::RunControl` of this job mapping the run's fraction into
    /// `[from, to]` (simulations and the fast model's build).
    pub fn run_control(&self, from: f64, to: f64) -> JobRunControl<'_> {
        JobRunControl {
            job: self,
            from,
            to,
        }
    }

    fn repaint_throttled(&self) {
        let due = self.last_repaint.lock().map_or(true, |mut last| {
            let due = last.elapsed() > Duration::from_millis(30);
            if due {
                *last = Instant::now();
            }
            due
        });
        if due {
            (self.repaint)();
        }
    }
}

/// [`JobContext::run_control`].
pub struct JobRunControl<'a> {
    job: &'a JobContext,
    from: f64,
    to: f64,
}

impl RunControl for JobRunControl<'_> {
    fn progress(&self, fraction: f64, _t_s: f64) {
        self.job
            .report(self.from + (self.to - self.from) * fraction, "");
    }

    fn cancelled(&self) -> bool {
        self.job.is_cancelled()
    }

    fn stage(&self, label: &str) {
        let fraction = self.job.progress.lock().map_or(self.from, |p| p.0);
        self.job.report(fraction.max(self.from), label);
    }
}

/// One piece of work on its own thread.
pub struct Job<T> {
    context: JobContext,
    result: Receiver<T>,
    started: Instant,
    spawn_error: Option<String>,
}

impl<T: Send + 'static> Job<T> {
    /// Start `work` on a thread called `name`; `repaint` is called from
    /// the thread when there is news.
    pub fn spawn(
        name: &str,
        repaint: impl Fn() + Send + Sync + 'static,
        work: impl FnOnce(&JobContext) -> T + Send + 'static,
    ) -> Self {
        let context = JobContext::new(Arc::new(repaint));
        let (tx, result) = mpsc::channel();
        let thread_context = context.clone();
        let spawned = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                let value = work(&thread_context);
                // The receiver is gone when the job was superseded: nothing to do.
                let _ = tx.send(value);
                (thread_context.repaint)();
            });
        Self {
            context,
            result,
            started: Instant::now(),
            spawn_error: spawned
                .err()
                .map(|e| format!("cannot start the {name} thread: {e}")),
        }
    }

    /// Ask the work to stop (it polls the flag; see its own docs for how soon).
    pub fn cancel(&self) {
        self.context.cancel.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelling(&self) -> bool {
        self.context.is_cancelled()
    }

    pub fn progress(&self) -> JobProgress {
        let (fraction, stage) = self
            .context
            .progress
            .lock()
            .map(|p| p.clone())
            .unwrap_or_default();
        JobProgress {
            fraction,
            stage,
            elapsed_secs: self.started.elapsed().as_secs_f64(),
        }
    }

    /// The outcome once the work has returned (never waits).
    pub fn poll(&mut self) -> Option<JobOutcome<T>> {
        if let Some(e) = self.spawn_error.take() {
            return Some(JobOutcome::Lost(e));
        }
        match self.result.try_recv() {
            Ok(value) => Some(JobOutcome::Done(value)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(JobOutcome::Lost(
                "the worker thread stopped unexpectedly".into(),
            )),
        }
    }
}

/// At most one job of a kind; a new one supersedes (cancels) the running one.
pub struct JobSlot<T> {
    job: Option<Job<T>>,
}

impl<T> Default for JobSlot<T> {
    fn default() -> Self {
        Self { job: None }
    }
}

impl<T: Send + 'static> JobSlot<T> {
    /// Start `work`, cancelling the running job (whose result is dropped).
    pub fn start(
        &mut self,
        name: &str,
        repaint: impl Fn() + Send + Sync + 'static,
        work: impl FnOnce(&JobContext) -> T + Send + 'static,
    ) {
        self.cancel();
        self.job = Some(Job::spawn(name, repaint, work));
    }

    pub fn cancel(&mut self) {
        if let Some(job) = &self.job {
            job.cancel();
        }
    }

    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    pub fn is_cancelling(&self) -> bool {
        self.job.as_ref().is_some_and(Job::is_cancelling)
    }

    pub fn progress(&self) -> Option<JobProgress> {
        self.job.as_ref().map(Job::progress)
    }

    /// The outcome of the running job once it has ended (the slot is then free).
    pub fn poll(&mut self) -> Option<JobOutcome<T>> {
        let outcome = self.job.as_mut()?.poll()?;
        self.job = None;
        Some(outcome)
    }
}

type LatestWork<Req, T> = Arc<dyn Fn(Req, &JobContext) -> T + Send + Sync>;

/// Latest wins: one job at a time, the newest waiting request next.
pub struct LatestJob<Req, T> {
    name: String,
    work: LatestWork<Req, T>,
    running: Option<(u64, Job<T>)>,
    waiting: Option<(u64, Req)>,
    submitted: u64,
    delivered: u64,
    repaint: Arc<dyn Fn() + Send + Sync>,
}

impl<Req: Send + 'static, T: Send + 'static> LatestJob<Req, T> {
    pub fn new(
        name: &str,
        repaint: Arc<dyn Fn() + Send + Sync>,
        work: impl Fn(Req, &JobContext) -> T + Send + Sync + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            work: Arc::new(work),
            running: None,
            waiting: None,
            submitted: 0,
            delivered: 0,
            repaint,
        }
    }

    /// Ask for `request`; returns its number. Starts at once when idle,
    /// else replaces the waiting request.
    pub fn submit(&mut self, request: Req) -> u64 {
        self.submitted += 1;
        self.waiting = Some((self.submitted, request));
        self.start_waiting();
        self.submitted
    }

    fn start_waiting(&mut self) {
        if self.running.is_some() {
            return;
        }
        let Some((id, request)) = self.waiting.take() else {
            return;
        };
        let work = self.work.clone();
        let repaint = self.repaint.clone();
        let job = Job::spawn(&self.name, move || repaint(), move |c| work(request, c));
        self.running = Some((id, job));
    }

    /// The result of the job that finished since the last call, with its
    /// request number (a newer request may be waiting or running already).
    pub fn poll(&mut self) -> Option<(u64, JobOutcome<T>)> {
        let (id, job) = self.running.as_mut()?;
        let id = *id;
        let outcome = job.poll()?;
        self.running = None;
        self.delivered = id;
        self.start_waiting();
        Some((id, outcome))
    }

    /// Whether the newest request has not delivered yet.
    pub fn is_busy(&self) -> bool {
        self.delivered < self.submitted
    }

    /// Number of the newest request submitted.
    pub fn submitted(&self) -> u64 {
        self.submitted
    }

    /// Cancel the running job and forget the waiting request.
    pub fn cancel(&mut self) {
        self.waiting = None;
        if let Some((_, job)) = &self.running {
            job.cancel();
        }
    }

    pub fn progress(&self) -> Option<JobProgress> {
        self.running.as_ref().map(|(_, j)| j.progress())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wait<T>(mut poll: impl FnMut() -> Option<T>) -> T {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Some(v) = poll() {
                return v;
            }
            assert!(Instant::now() < deadline, "the job never finished");
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    #[test]
    fn a_job_reports_progress_and_stops_when_cancelled() {
        let mut slot: JobSlot<usize> = JobSlot::default();
        slot.start(
            "test",
            || {},
            |c| {
                let mut steps = 0;
                while !c.is_cancelled() && steps < 100_000 {
                    c.report(0.5, "looping");
                    steps += 1;
                    std::thread::sleep(Duration::from_millis(1));
                }
                steps
            },
        );
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(slot.progress().unwrap().stage, "looping");
        slot.cancel();
        assert!(slot.is_cancelling());
        let JobOutcome::Done(steps) = wait(|| slot.poll()) else {
            panic!("lost")
        };
        assert!(steps < 100_000, "the cancel flag was not seen");
        assert!(!slot.is_busy());
    }

    /// The UI's calls never wait for the work: with the work blocked until
    /// a watchdog releases it (10 s later), a thousand polls, progress
    /// reads, submits and a cancel all return before the release.
    #[test]
    fn the_ui_thread_never_waits_on_a_worker() {
        let (release, blocked) = mpsc::channel::<()>();
        let blocked = Arc::new(Mutex::new(blocked));
        let b = blocked.clone();
        let mut latest = LatestJob::new("test", Arc::new(|| {}), move |x: u32, c| {
            c.report(0.3, "blocked");
            if let Ok(rx) = b.lock() {
                let _ = rx.recv_timeout(Duration::from_secs(30));
            }
            x
        });
        let mut slot: JobSlot<()> = JobSlot::default();
        let b = blocked.clone();
        slot.start(
            "test-slot",
            || {},
            move |_| {
                std::thread::sleep(Duration::from_millis(50));
                drop(b.lock()); // waits behind the latest job's lock
            },
        );
        latest.submit(1);
        let start = Instant::now();
        let watchdog = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(10));
            let _ = release.send(());
            let _ = release.send(());
        });
        for k in 0..1000 {
            assert!(latest.poll().is_none());
            assert!(slot.poll().is_none());
            let _ = latest.progress();
            let _ = slot.progress();
            if k % 100 == 0 {
                latest.submit(k);
            }
        }
        slot.cancel();
        let ui_calls = start.elapsed();
        assert!(
            ui_calls < Duration::from_secs(5),
            "the UI calls waited for the worker: {ui_calls:?}"
        );
        watchdog.join().unwrap();
    }

    #[test]
    fn latest_job_runs_one_at_a_time_and_skips_superseded_requests() {
        let running = Arc::new(AtomicBool::new(false));
        let r = running.clone();
        let mut latest = LatestJob::new("test", Arc::new(|| {}), move |x: u32, _c| {
            assert!(!r.swap(true, Ordering::SeqCst), "two jobs at once");
            std::thread::sleep(Duration::from_millis(20));
            r.store(false, Ordering::SeqCst);
            x * 2
        });
        for x in 0..20 {
            latest.submit(x);
        }
        let mut delivered = Vec::new();
        while latest.is_busy() {
            if let Some((id, JobOutcome::Done(v))) = latest.poll() {
                delivered.push((id, v));
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        // The first request ran, the ones queued behind it were replaced
        // by the newest, which ran next.
        assert_eq!(delivered, vec![(1, 0), (20, 38)]);
    }
}
