//! Replays every input the fuzzers found (`fuzz/regressions/<target>/*`)
//! through the same harness the fuzz targets run (`fuzz/src/harness.rs`,
//! compiled in here), on stable, in the normal test suite: each must be
//! refused with a clear error, and nothing may panic.
//!
//! A new finding: copy the input from `fuzz/artifacts/<target>/` into
//! `fuzz/regressions/<target>/` under a name that says what it was.

#[path = "../../../fuzz/src/container.rs"]
#[allow(dead_code)]
mod container;
#[path = "../../../fuzz/src/harness.rs"]
#[allow(dead_code)]
mod harness;

use std::path::Path;

#[test]
fn every_fuzz_finding_is_refused_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    let mut replayed = 0;
    for (target, run) in harness::TARGETS {
        let dir = root.join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        files.sort();
        for file in files {
            let bytes = std::fs::read(&file).unwrap();
            match run(&bytes) {
                Err(message) => {
                    assert!(!message.is_empty(), "{}: empty message", file.display());
                    eprintln!(
                        "{target}/{}: {message}",
                        file.file_name().unwrap().to_string_lossy()
                    );
                }
                Ok(()) => panic!(
                    "{}: accepted, but it is a known bad input of `{target}`",
                    file.display()
                ),
            }
            replayed += 1;
        }
    }
    assert!(replayed > 0, "no findings under {}", root.display());
    eprintln!("{replayed} fuzz findings replayed");
}

#[test]
fn the_container_layout_round_trips() {
    let joined = container::join(3, b"head", b"body");
    let parts = container::split(&joined).unwrap();
    assert_eq!(
        (parts.selector, parts.first, parts.second),
        (3, &b"head"[..], &b"body"[..])
    );
    assert_eq!(container::split(&[1, 0]), None);
}
