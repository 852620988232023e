//! Open/save dialogs that never block the UI thread.
//!
//! Each dialog runs on its own thread (rfd's xdg-desktop-portal backend, with
//! its zenity fallback); the answer comes back through a channel that the app
//! polls once per frame. A dismissed dialog gives `None`, which the app treats
//! as "nothing to do". Only one dialog is open at a time.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, TryRecvError};

/// Which question the dialog asked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    OpenScene,
    SaveSceneAs,
    /// A fit's features target (`features.json`, the Fit panel).
    OpenFeatures,
}

impl DialogPurpose {
    /// The file-type filter of the dialog: its name and extensions.
    fn filter(self) -> (&'static str, &'static [&'static str]) {
        match self {
            DialogPurpose::OpenScene | DialogPurpose::SaveSceneAs => ("Overshoot scene", &["toml"]),
            DialogPurpose::OpenFeatures => ("Features target", &["json"]),
        }
    }
}

/// A dialog's answer: the chosen path, or `None` when cancelled.
#[derive(Clone, Debug, PartialEq)]
pub struct DialogAnswer {
    pub purpose: DialogPurpose,
    pub path: Option<PathBuf>,
}

/// At most one file dialog in flight.
#[derive(Default)]
pub struct FileDialogs {
    pending: Option<(DialogPurpose, Receiver<Option<PathBuf>>)>,
}

impl FileDialogs {
    /// Whether a dialog is open (menu entries that open another are disabled).
    pub fn is_open(&self) -> bool {
        self.pending.is_some()
    }

    /// Open a dialog for `purpose`, starting in `directory`; ignored when one is open.
    /// `repaint` is called from the dialog thread when the user answered.
    pub fn open(
        &mut self,
        purpose: DialogPurpose,
        directory: Option<PathBuf>,
        file_name: Option<String>,
        repaint: impl Fn() + Send + 'static,
    ) {
        if self.pending.is_some() {
            return;
        }
        let (tx, rx) = mpsc::channel();
        let spawned = std::thread::Builder::new()
            .name("file-dialog".into())
            .spawn(move || {
                let (filter, extensions) = purpose.filter();
                let mut dialog = rfd::FileDialog::new().add_filter(filter, extensions);
                if let Some(dir) = directory {
                    dialog = dialog.set_directory(dir);
                }
                if let Some(name) = file_name {
                    dialog = dialog.set_file_name(name);
                }
                let path = match purpose {
                    DialogPurpose::OpenScene => dialog.set_title("Open scene").pick_file(),
                    DialogPurpose::SaveSceneAs => dialog.set_title("Save scene as").save_file(),
                    DialogPurpose::OpenFeatures => {
                        dialog.set_title("Open a features target").pick_file()
                    }
                };
                let _ = tx.send(path);
                repaint();
            });
        if spawned.is_ok() {
            self.pending = Some((purpose, rx));
        }
    }

    /// The answer, once the user has given it.
    pub fn poll(&mut self) -> Option<DialogAnswer> {
        let (purpose, rx) = self.pending.as_ref()?;
        let path = match rx.try_recv() {
            Ok(path) => path,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => None,
        };
        let answer = DialogAnswer {
            purpose: *purpose,
            path,
        };
        self.pending = None;
        Some(answer)
    }
}
