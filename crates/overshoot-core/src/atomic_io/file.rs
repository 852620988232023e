//! Atomic file writes: a temporary file in the target's folder, flushed to
//! disk, then renamed over the target (see the module doc of
//! [`super`]).

use super::{AtomicError, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporaries made by this process so far (names stay unique across
/// threads).
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// `DIR/.NAME.tmp-PID-N` beside `path`.
fn temp_path(path: &Path) -> Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        AtomicError::io(
            path,
            "choosing a temporary name",
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "the path has no file name",
            ),
        )
    })?;
    let n = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(".{}.tmp-{}-{n}", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(tmp))
}

/// Write a temporary for `path` with `write`, flushed to disk; on any
/// failure the temporary is removed.
fn stage(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<PathBuf> {
    let tmp = temp_path(path)?;
    let written = (|| {
        let mut out = BufWriter::new(File::create(&tmp)?);
        write(&mut out)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    match written {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(AtomicError::io(path, "writing", e))
        }
    }
}

/// Rename the staged temporary over `path` (removing it on failure).
fn commit(tmp: &Path, path: &Path) -> Result<()> {
    if let Err(e) = std::fs::rename(tmp, path) {
        let _ = std::fs::remove_file(tmp);
        return Err(AtomicError::io(path, "renaming into place", e));
    }
    Ok(())
}

/// Flush a folder's entries (the renames) to disk; best effort, and a
/// no-op where folders cannot be opened as files (Windows).
pub(crate) fn sync_folder(dir: &Path) {
    if cfg!(unix)
        && let Ok(d) = File::open(dir)
    {
        let _ = d.sync_all();
    }
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Write `bytes` to `path` atomically: readers see the old file or the new
/// one; on error `path` is as it was and no temporary is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// As [`write_atomic`], the content produced by `write` (e.g. a streamed
/// CSV); when `write` fails the target is untouched.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = stage(path, write)?;
    commit(&tmp, path)?;
    sync_folder(parent_of(path));
    Ok(())
}

/// Write a set of files: every temporary is written and flushed before the
/// first rename, so a failure or an interruption while writing leaves all
/// the targets as they were (the renames that follow take microseconds).
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        match stage(path, |w| w.write_all(bytes)) {
            Ok(tmp) => staged.push(tmp),
            Err(e) => {
                for tmp in &staged {
                    let _ = std::fs::remove_file(tmp);
                }
                return Err(e);
            }
        }
    }
    let mut first_error = None;
    for (tmp, (path, _)) in staged.iter().zip(files) {
        if let Err(e) = commit(tmp, path) {
            first_error.get_or_insert(e);
        }
    }
    for (path, _) in files {
        sync_folder(parent_of(path));
    }
    first_error.map_or(Ok(()), Err)
}

/// [`write_all_atomic`] for a set of files named inside one folder `dir`
/// (the report sets of `fit` and `diagnose`: [`crate::fit::outputs::fit_files`],
/// [`crate::diagnosis::report_md::diagnosis_files`]); the paths written,
/// in order.
pub fn write_named_set_atomic(dir: &Path, files: Vec<(&str, Vec<u8>)>) -> Result<Vec<PathBuf>> {
    let files: Vec<(PathBuf, Vec<u8>)> = files
        .into_iter()
        .map(|(name, bytes)| (dir.join(name), bytes))
        .collect();
    write_all_atomic(&files)?;
    Ok(files.into_iter().map(|(path, _)| path).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("overshoot-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_replaces_the_file_and_leaves_no_temporary() {
        let d = tmp_dir("replace");
        let p = d.join("fit.json");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second, longer").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second, longer");
        assert_eq!(entries(&d), ["fit.json"]);
    }

    #[test]
    fn an_interrupted_write_leaves_the_previous_file_intact() {
        let d = tmp_dir("interrupt");
        let p = d.join("residuals.csv");
        write_atomic(&p, b"t_s,r\n0,1\n").unwrap();
        // The writer fails half way (as a full disk would).
        let e = write_atomic_with(&p, |w| {
            w.write_all(b"t_s,r\n0,")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(
            e.to_string().contains("residuals.csv") && e.to_string().contains("disk full"),
            "{e}"
        );
        assert_eq!(std::fs::read(&p).unwrap(), b"t_s,r\n0,1\n");
        assert_eq!(entries(&d), ["residuals.csv"]);
    }

    #[test]
    fn a_set_fails_before_any_rename_and_keeps_every_earlier_file() {
        let d = tmp_dir("set");
        let (a, b) = (d.join("a.csv"), d.join("b.json"));
        write_all_atomic(&[(a.clone(), b"a1".to_vec()), (b.clone(), b"b1".to_vec())]).unwrap();
        // The second target's folder does not exist: its temporary cannot
        // be made, so the first file must not be replaced either.
        let missing = d.join("no-such-folder").join("c.png");
        let e =
            write_all_atomic(&[(a.clone(), b"a2".to_vec()), (missing, b"c".to_vec())]).unwrap_err();
        assert!(e.to_string().contains("c.png"), "{e}");
        assert_eq!(std::fs::read(&a).unwrap(), b"a1");
        assert_eq!(std::fs::read(&b).unwrap(), b"b1");
        assert_eq!(entries(&d), ["a.csv", "b.json"]);
        write_all_atomic(&[(a.clone(), b"a3".to_vec()), (b.clone(), b"b3".to_vec())]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"a3");
        assert_eq!(std::fs::read(&b).unwrap(), b"b3");
    }

    #[test]
    fn a_path_without_a_file_name_is_refused_with_it() {
        let e = write_atomic(Path::new("/"), b"x").unwrap_err();
        assert!(e.to_string().contains("no file name"), "{e}");
    }
}
