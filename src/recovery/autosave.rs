//! Debounced autosave of the workspace to the recovery file.
//!
//! The app calls [`Autosave::tick`] once per frame with a cheap *key* of
//! what it would save (counters and paths, no copies of the data). When the
//! key differs from the one last seen, the workspace has changed; the
//! snapshot is then taken and sent to a writer thread, at most once every
//! [`MIN_INTERVAL`] (the first change after a quiet period goes out at
//! once). Nothing is written while nothing changes. `tick` returns when the
//! next write is due, so the app can ask for a repaint then even when the
//! user is idle.
//!
//! The UI thread only takes the snapshot (the scene's TOML text, a few kB,
//! and a fit's or diagnosis's JSON when there is one); encoding and the
//! atomic write (`fsync` included) happen on the thread `recovery-writer`,
//! which keeps only the newest request when several are queued. A
//! snapshot of `None` ("nothing worth keeping": the scene is saved and
//! nothing else is held) removes the file instead.

use super::file::{self, Snapshot};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The shortest time between two writes.
pub const MIN_INTERVAL: Duration = Duration::from_secs(2);

enum Job {
    Write(Box<Snapshot>),
    Remove,
}

/// What the writer thread has done (read by the app and the tests).
#[derive(Clone, Debug, Default)]
pub struct WriterReport {
    /// Files written since the start.
    pub writes: u64,
    /// Time of the last write: encode + atomic write with `fsync` (ms).
    pub last_write_ms: Option<f64>,
    /// The last failure, until the app has shown it.
    pub error: Option<String>,
}

/// The autosave of one app (see the module doc). `K` is the key type.
pub struct Autosave<K> {
    path: PathBuf,
    sender: Option<Sender<Job>>,
    thread: Option<JoinHandle<()>>,
    report: Arc<Mutex<WriterReport>>,
    last_key: Option<K>,
    pending: bool,
    last_sent: Option<Instant>,
    /// A file of ours may be on disk (so "nothing to keep" must remove it).
    on_disk: bool,
    paused: bool,
    /// Time the last snapshot took on the caller's (UI) thread (ms).
    last_snapshot_ms: Option<f64>,
}

impl<K: PartialEq + Clone> Autosave<K> {
    /// Autosave into `path` (`…/recovery.toml`), starting the writer thread.
    pub fn new(path: PathBuf) -> Self {
        let report = Arc::new(Mutex::new(WriterReport::default()));
        let (sender, receiver) = mpsc::channel();
        let thread = {
            let path = path.clone();
            let report = report.clone();
            std::thread::Builder::new()
                .name("recovery-writer".into())
                .spawn(move || writer(&path, &receiver, &report))
        };
        let (sender, thread, paused) = match thread {
            Ok(t) => (Some(sender), Some(t), false),
            Err(e) => {
                if let Ok(mut r) = report.lock() {
                    r.error = Some(format!("autosave is off: cannot start its thread: {e}"));
                }
                (None, None, true)
            }
        };
        Self {
            on_disk: path.exists(),
            path,
            sender,
            thread,
            report,
            last_key: None,
            pending: false,
            last_sent: None,
            paused,
            last_snapshot_ms: None,
        }
    }

    /// The recovery file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Stop or resume writing (changes seen meanwhile are written on resume).
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused || self.sender.is_none();
    }

    /// What the writer has done so far.
    pub fn report(&self) -> WriterReport {
        self.report.lock().map(|r| r.clone()).unwrap_or_default()
    }

    /// Time the last snapshot took on the UI thread (ms): what autosave
    /// costs a frame (encoding and writing are on the writer thread).
    pub fn last_snapshot_ms(&self) -> Option<f64> {
        self.last_snapshot_ms
    }

    /// The writer's last failure, once (for the status bar).
    pub fn take_error(&self) -> Option<String> {
        self.report.lock().ok().and_then(|mut r| r.error.take())
    }

    /// Look at the workspace's `key`; write `snapshot()` when it changed and
    /// [`MIN_INTERVAL`] has passed. Returns the time until a write that is
    /// due but waiting, if any.
    pub fn tick(
        &mut self,
        now: Instant,
        key: &K,
        snapshot: impl FnOnce() -> Option<Snapshot>,
    ) -> Option<Duration> {
        match &self.last_key {
            // The state at start is what the app opened: nothing to save yet.
            None => self.last_key = Some(key.clone()),
            Some(last) if last != key => {
                self.last_key = Some(key.clone());
                self.pending = true;
            }
            Some(_) => {}
        }
        if !self.pending || self.paused {
            return None;
        }
        if let Some(sent) = self.last_sent {
            let since = now.saturating_duration_since(sent);
            if since < MIN_INTERVAL {
                return Some(MIN_INTERVAL - since);
            }
        }
        let started = Instant::now();
        let job = match snapshot() {
            Some(s) => Some(Job::Write(Box::new(s))),
            // Nothing to keep and nothing written: no job, and the next
            // change is not held back by the interval.
            None if !self.on_disk => None,
            None => Some(Job::Remove),
        };
        self.last_snapshot_ms = Some(started.elapsed().as_secs_f64() * 1e3);
        self.pending = false;
        if let Some(job) = job {
            self.on_disk = matches!(job, Job::Write(_));
            if let Some(sender) = &self.sender {
                let _ = sender.send(job);
            }
            self.last_sent = Some(now);
        }
        None
    }

    /// Remove the recovery file (through the writer, after what is queued).
    pub fn remove(&mut self) {
        if let Some(sender) = &self.sender {
            let _ = sender.send(Job::Remove);
        }
        self.pending = false;
        self.on_disk = false;
    }

    /// A clean exit: let the writer finish, then remove the file.
    pub fn finish_clean(&mut self) {
        self.stop_writer();
        if let Err(e) = file::remove(&self.path) {
            eprintln!(
                "overshoot: cannot remove the recovery file {}: {e}",
                self.path.display()
            );
        }
    }

    fn stop_writer(&mut self) {
        self.sender = None;
        self.paused = true;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl<K> Drop for Autosave<K> {
    fn drop(&mut self) {
        // Let a queued write finish (the file stays: no clean exit said so).
        self.sender = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn writer(path: &Path, receiver: &Receiver<Job>, report: &Mutex<WriterReport>) {
    while let Ok(mut job) = receiver.recv() {
        // Only the newest request matters.
        while let Ok(newer) = receiver.try_recv() {
            job = newer;
        }
        let started = Instant::now();
        let outcome = match job {
            Job::Write(snapshot) => file::write(path, &snapshot).map_err(|e| e.to_string()),
            Job::Remove => file::remove(path)
                .map_err(|e| format!("{}: cannot remove the recovery file: {e}", path.display())),
        };
        let ms = started.elapsed().as_secs_f64() * 1e3;
        let Ok(mut r) = report.lock() else { return };
        match outcome {
            Ok(()) => {
                r.writes += 1;
                r.last_write_ms = Some(ms);
            }
            Err(e) => r.error = Some(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recovery::file::SceneState;

    fn snapshot(dirty: bool) -> Snapshot {
        Snapshot::new(SceneState {
            dirty,
            path: None,
            toml: overshoot_core::scene::Scene::porcine_default().to_toml(),
        })
    }

    fn wait_for(what: &str, mut done: impl FnMut() -> bool) {
        let start = Instant::now();
        while !done() {
            assert!(start.elapsed() < Duration::from_secs(10), "{what}");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn writes_only_after_a_change_and_at_most_once_per_interval() {
        let dir =
            std::env::temp_dir().join(format!("overshoot-autosave-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join(file::FILE_NAME);
        let mut autosave = Autosave::<u32>::new(path.clone());
        let t0 = Instant::now();
        let mut calls = 0;
        // The first key is the start: no write; the same key again: none.
        for _ in 0..3 {
            assert_eq!(
                autosave.tick(t0, &0, || {
                    calls += 1;
                    Some(snapshot(true))
                }),
                None
            );
        }
        assert_eq!(calls, 0);
        // Nothing to keep and nothing on disk: no job, no interval started.
        autosave.tick(t0, &9, || {
            calls += 1;
            None
        });
        assert_eq!(calls, 1);
        calls = 0;
        assert!(autosave.report().writes == 0 && !path.exists());
        // A change: written at once.
        autosave.tick(t0, &1, || {
            calls += 1;
            Some(snapshot(true))
        });
        assert_eq!(calls, 1);
        wait_for("the first write", || autosave.report().writes == 1);
        assert!(file::read(&path).unwrap().snapshot.scene.dirty);
        // Another change within the interval waits, and says for how long.
        let due = autosave.tick(t0 + Duration::from_millis(500), &2, || {
            calls += 1;
            None
        });
        assert_eq!(due, Some(MIN_INTERVAL - Duration::from_millis(500)));
        assert_eq!(calls, 1);
        // After the interval it goes out; `None` removes the file.
        autosave.tick(t0 + MIN_INTERVAL, &2, || {
            calls += 1;
            None
        });
        assert_eq!(calls, 2);
        wait_for("the removal", || !path.exists());
        // Paused: changes wait for the resume.
        autosave.set_paused(true);
        autosave.tick(t0 + 3 * MIN_INTERVAL, &3, || {
            calls += 1;
            Some(snapshot(false))
        });
        assert_eq!(calls, 2);
        autosave.set_paused(false);
        autosave.tick(t0 + 3 * MIN_INTERVAL, &3, || {
            calls += 1;
            Some(snapshot(false))
        });
        assert_eq!(calls, 3);
        wait_for("the write after the pause", || path.exists());
        autosave.finish_clean();
        assert!(!path.exists(), "a clean exit removes the file");
        assert!(autosave.take_error().is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_write_that_fails_is_reported() {
        // A regular file where the folder should be.
        let blocker =
            std::env::temp_dir().join(format!("overshoot-autosave-blocker-{}", std::process::id()));
        std::fs::write(&blocker, "not a folder").unwrap();
        let mut autosave = Autosave::<u32>::new(blocker.join(file::FILE_NAME));
        let t0 = Instant::now();
        autosave.tick(t0, &0, || None);
        autosave.tick(t0, &1, || Some(snapshot(true)));
        let mut error = None;
        wait_for("the error", || {
            error = error.take().or_else(|| autosave.take_error());
            error.is_some()
        });
        let _ = std::fs::remove_file(&blocker);
    }
}
