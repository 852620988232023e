//! Folders written whole: a new version is written into `DIR.partial` and
//! swapped in when complete (see the module doc of [`super`]).

use super::file::{sync_folder, write_atomic};
use super::{AtomicError, Result};
use std::path::{Path, PathBuf};

/// The file that marks a folder as a command's output; it holds the
/// command's name.
pub const MARKER_FILE: &str = ".overshoot-output";

/// A folder being written; [`StagedDir::publish`] puts it in place.
/// Dropped unpublished (an error on the way), its partial folder is removed.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    owner: String,
    expected: Vec<String>,
    published: bool,
}

/// `DIR` with `.SUFFIX` appended to its last component (`begin` refuses a
/// target without one).
fn sibling(target: &Path, suffix: &str) -> PathBuf {
    let name = target.file_name().unwrap_or_default().to_string_lossy();
    target.with_file_name(format!("{name}.{suffix}"))
}

impl StagedDir {
    /// Start a new version of `target`, written by `owner` (e.g.
    /// `overshoot-cli synth`), whose top-level entries are among `expected`
    /// (what an output of that command holds; used to recognise one made
    /// before the marker existed). Refused, before any work, when `target`
    /// holds anything else. A leftover `DIR.partial` is removed; a lone
    /// `DIR.previous` is put back as `DIR` first.
    pub fn begin(target: &Path, owner: &str, expected: &[&str]) -> Result<Self> {
        if target.file_name().is_none() {
            return Err(AtomicError::NotAnOutput {
                path: target.to_path_buf(),
                owner: owner.to_string(),
                entry: "no folder name (`.`, `..` or a root)".into(),
            });
        }
        let previous = sibling(target, "previous");
        if !target.exists() && previous.is_dir() {
            std::fs::rename(&previous, target)
                .map_err(|e| AtomicError::io(&previous, "putting the earlier output back", e))?;
        }
        let staged = StagedDir {
            target: target.to_path_buf(),
            staging: sibling(target, "partial"),
            owner: owner.to_string(),
            expected: expected.iter().map(|s| s.to_string()).collect(),
            published: false,
        };
        staged.check_replaceable()?;
        if staged.staging.exists() {
            std::fs::remove_dir_all(&staged.staging).map_err(|e| {
                AtomicError::io(&staged.staging, "removing an interrupted run's folder", e)
            })?;
        }
        std::fs::create_dir_all(&staged.staging)
            .map_err(|e| AtomicError::io(&staged.staging, "creating", e))?;
        write_atomic(&staged.staging.join(MARKER_FILE), owner.as_bytes())?;
        Ok(staged)
    }

    /// Where to write the new version.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder it will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Put the written folder in place of the target (the earlier version,
    /// if any, is removed once the new one is there).
    pub fn publish(mut self) -> Result<()> {
        self.check_replaceable()?;
        let previous = sibling(&self.target, "previous");
        if previous.exists() {
            std::fs::remove_dir_all(&previous)
                .map_err(|e| AtomicError::io(&previous, "removing", e))?;
        }
        let had_target = self.target.exists();
        if had_target {
            std::fs::rename(&self.target, &previous)
                .map_err(|e| AtomicError::io(&self.target, "moving aside", e))?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if had_target {
                let _ = std::fs::rename(&previous, &self.target);
            }
            return Err(AtomicError::io(&self.target, "renaming into place", e));
        }
        self.published = true;
        if let Some(parent) = self.target.parent() {
            sync_folder(if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            });
        }
        if had_target {
            std::fs::remove_dir_all(&previous)
                .map_err(|e| AtomicError::io(&previous, "removing the earlier output", e))?;
        }
        Ok(())
    }

    /// The target may be replaced: absent, empty, marked by the same owner,
    /// or holding only the expected entries.
    fn check_replaceable(&self) -> Result<()> {
        let refuse = |entry: String| AtomicError::NotAnOutput {
            path: self.target.clone(),
            owner: self.owner.clone(),
            entry,
        };
        if !self.target.exists() {
            return Ok(());
        }
        if !self.target.is_dir() {
            return Err(refuse("a file, not a folder".into()));
        }
        let marker = self.target.join(MARKER_FILE);
        if marker.is_file() {
            let by = std::fs::read_to_string(&marker).unwrap_or_default();
            return if by == self.owner {
                Ok(())
            } else {
                Err(refuse(format!("{MARKER_FILE} of `{by}`")))
            };
        }
        let entries = std::fs::read_dir(&self.target)
            .map_err(|e| AtomicError::io(&self.target, "listing", e))?;
        for entry in entries {
            let entry = entry.map_err(|e| AtomicError::io(&self.target, "listing", e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if !self.expected.contains(&name) {
                return Err(refuse(name));
            }
        }
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.published {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OWNER: &str = "overshoot-cli synth";
    const EXPECTED: &[&str] = &["recording", "truth"];

    fn tmp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("overshoot-staged-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Write one version (`tag`) of an output into `out`.
    fn write_version(out: &Path, tag: &str) -> Result<()> {
        let s = StagedDir::begin(out, OWNER, EXPECTED)?;
        std::fs::create_dir_all(s.path().join("truth")).unwrap();
        std::fs::write(s.path().join("truth/truth.json"), tag).unwrap();
        s.publish()
    }

    fn read(out: &Path) -> String {
        std::fs::read_to_string(out.join("truth/truth.json")).unwrap()
    }

    #[test]
    fn a_rerun_replaces_the_output_and_leaves_no_partial_or_previous() {
        let d = tmp_dir("rerun");
        let out = d.join("exp");
        write_version(&out, "one").unwrap();
        write_version(&out, "two").unwrap();
        assert_eq!(read(&out), "two");
        assert_eq!(
            std::fs::read_to_string(out.join(MARKER_FILE)).unwrap(),
            OWNER
        );
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["exp"]);
    }

    #[test]
    fn an_unpublished_run_leaves_the_earlier_output_and_cleans_its_partial() {
        let d = tmp_dir("abandon");
        let out = d.join("exp");
        write_version(&out, "one").unwrap();
        {
            let s = StagedDir::begin(&out, OWNER, EXPECTED).unwrap();
            std::fs::write(s.path().join("half.png"), "…").unwrap();
            assert!(d.join("exp.partial").exists());
        } // an error on the way: dropped without publish
        assert!(!d.join("exp.partial").exists());
        assert_eq!(read(&out), "one");
    }

    #[test]
    fn a_killed_run_leftover_is_redone_and_a_lone_previous_is_put_back() {
        let d = tmp_dir("killed");
        let out = d.join("exp");
        write_version(&out, "one").unwrap();
        // kill -9 while writing: the partial folder stays.
        std::fs::create_dir_all(d.join("exp.partial/recording")).unwrap();
        std::fs::write(d.join("exp.partial/recording/frame_00000.png"), "half").unwrap();
        write_version(&out, "two").unwrap();
        assert_eq!(read(&out), "two");
        assert!(!d.join("exp.partial").exists());
        // kill -9 between the two renames of publish: only DIR.previous.
        std::fs::rename(&out, d.join("exp.previous")).unwrap();
        let s = StagedDir::begin(&out, OWNER, EXPECTED).unwrap();
        assert_eq!(read(&out), "two", "the earlier output is back");
        drop(s);
    }

    #[test]
    fn a_folder_with_other_files_is_refused_before_any_work() {
        let d = tmp_dir("foreign");
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let e = StagedDir::begin(&d, OWNER, EXPECTED).unwrap_err();
        assert!(e.to_string().contains("notes.txt"), "{e}");
        assert!(!sibling(&d, "partial").exists());
        assert_eq!(
            std::fs::read_to_string(d.join("notes.txt")).unwrap(),
            "mine"
        );
        // Another command's output is refused too; an old output without
        // the marker (only the expected entries) and an empty folder are not.
        let other = d.join("bench");
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join(MARKER_FILE), "overshoot-cli bench diagnose").unwrap();
        let e = StagedDir::begin(&other, OWNER, EXPECTED).unwrap_err();
        assert!(e.to_string().contains("bench diagnose"), "{e}");
        let e = StagedDir::begin(Path::new("."), OWNER, EXPECTED).unwrap_err();
        assert!(e.to_string().contains("no folder name"), "{e}");
        let old = d.join("old");
        std::fs::create_dir_all(old.join("recording")).unwrap();
        write_version(&old, "new").unwrap();
        assert_eq!(read(&old), "new");
        let empty = d.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        write_version(&empty, "x").unwrap();
        assert_eq!(read(&empty), "x");
    }
}
