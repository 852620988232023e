//! The core's modules import one way: a module may use its own layer's
//! lower ranks and everything below, never a higher layer. This test reads
//! the sources (test code excluded: files named `*tests.rs` and the
//! trailing `#[cfg(test)] mod …` of a file) and fails on an upward
//! `crate::…` path, naming the file, line and the two modules.
//!
//! ```text
//! 0 scene, interp, progress, rng,    (data and small utilities)
//!   atomic_io, plot_png, plot_svg
//! 1 geometry
//! 2 mesh
//! 3 fem
//! 4 fsi
//! 5 optics, signal, verification   (verification: the fsi benchmark catalogue)
//! 6 imaging, study, case   (case: the solver case-file format)
//! 7 model
//! 8 synth, fit
//! ```

use std::path::{Path, PathBuf};

const LAYERS: &[(&str, u32)] = &[
    ("scene", 0),
    ("interp", 0),
    ("progress", 0),
    ("rng", 0),
    ("parallel", 0),
    ("atomic_io", 0),
    ("plot_png", 0),
    ("plot_svg", 0),
    ("geometry", 1),
    ("mesh", 2),
    ("fem", 3),
    ("fsi", 4),
    ("optics", 5),
    ("signal", 5),
    ("verification", 5),
    ("case", 6),
    ("imaging", 6),
    ("study", 6),
    ("model", 7),
    ("synth", 8),
    ("fit", 8),
    ("diagnosis", 9),
];

/// Known upward imports still to remove, with the reason they remain.
const EXCEPTIONS: &[(&str, &str, &str)] = &[(
    "scene",
    "geometry",
    "Scene::validate checks that the geometry can be built, to report the scene line",
)];

fn rank(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, r)| *r)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn core_modules_import_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut problems = Vec::new();
    let mut unknown = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let name = rel.to_string_lossy();
        if name.ends_with("tests.rs") || name == "lib.rs" {
            continue;
        }
        let module = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        let Some(own) = rank(&module) else {
            unknown.push(module);
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let code = text
            .find("\n#[cfg(test)]\nmod ")
            .map_or(text.as_str(), |i| &text[..i]);
        for (n, line) in code.lines().enumerate() {
            let line = line.trim_start();
            if line.starts_with("//") {
                continue;
            }
            for (at, _) in line.match_indices("crate::") {
                let rest = &line[at + 7..];
                let target: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let Some(theirs) = rank(&target) else {
                    continue;
                };
                let excepted = EXCEPTIONS
                    .iter()
                    .any(|(from, to, _)| *from == module && *to == target);
                if theirs > own && !excepted {
                    problems.push(format!(
                        "{name}:{}: `{module}` (layer {own}) uses `{target}` (layer {theirs})",
                        n + 1
                    ));
                }
            }
        }
    }
    assert!(
        unknown.is_empty(),
        "modules without a layer (add them to LAYERS): {unknown:?}"
    );
    assert!(
        problems.is_empty(),
        "upward imports:\n{}",
        problems.join("\n")
    );
}
