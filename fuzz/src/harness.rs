//! One function per fuzz target: feed one input to one reader of outside
//! input, exactly as the application reads that file, and check the
//! reader's promises. Each returns `Ok(())` when the reader accepted the
//! input and `Err(message)` when it refused it; it panics (a finding) when
//! the reader panics, or accepts input and then hands back non-finite
//! numbers or an inconsistent value.
//!
//! Readers that only read from a path (MRAW, TIFF, frame folders) get their
//! files written into a fresh scratch directory (in `/dev/shm` when there
//! is one), so the real path code runs.
//!
//! Deliberate limits, so that an input that is valid but merely large does
//! not count as a hang: a case file is only built (meshed) when its mesh is
//! small (see [`case_toml`]), and at most [`MAX_FRAMES`] frames of a
//! recording are read.

use super::container::split;
use overshoot_core::case::Case;
use overshoot_core::case::format::{CaseFile, MeshSpec, RotationSpec};
use overshoot_core::fit::feature_target::FeatureTarget;
use overshoot_core::fit::scene_fit::RecordedTarget;
use overshoot_core::fit::{ParamSpec, Target};
use overshoot_core::fsi::RotationProfile;
use overshoot_core::fsi::rotation::CsvQuantity;
use overshoot_core::imaging::folder::{FolderSource, Sidecar};
use overshoot_core::imaging::frame::{Frame, Pixels};
use overshoot_core::imaging::mraw::{MrawSource, parse_cih_text, parse_cihx_bytes};
use overshoot_core::imaging::source::FrameSource;
use overshoot_core::imaging::tiff_stack::TiffStackSource;
use overshoot_core::mesh::gmsh::read_msh_str;
use overshoot_core::scene::Scene;
use overshoot_core::signal::align::stop_from_log_str;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Frames read from one recording at most (the first ones and the last).
pub const MAX_FRAMES: usize = 6;

/// What a target returns: accepted, or refused with the reader's message.
pub type Outcome = Result<(), String>;

fn text(data: &[u8]) -> Result<&str, String> {
    // The path readers use `read_to_string`, which refuses non-UTF-8.
    std::str::from_utf8(data).map_err(|e| format!("not UTF-8: {e}"))
}

/// A directory of its own for one call, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Scratch {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let shm = Path::new("/dev/shm");
        let base = if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        };
        let dir = base.join(format!(
            "overshoot-fuzz-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch directory");
        Scratch(dir)
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).expect("scratch file");
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A frame handed out by a reader must be whole and within its bit depth.
fn check_frame(f: &Frame, width_px: u32, height_px: u32) {
    assert_eq!(
        (f.width_px, f.height_px),
        (width_px, height_px),
        "frame size"
    );
    let n = width_px as usize * height_px as usize;
    match &f.pixels {
        Pixels::U8(p) => assert_eq!(p.len(), n, "8-bit pixel count"),
        Pixels::U16(p) => {
            assert_eq!(p.len(), n, "16-bit pixel count");
            let max = ((1u32 << f.bit_depth.min(16)) - 1) as u16;
            assert!(
                p.iter().all(|&v| v <= max),
                "a pixel exceeds the frame's {}-bit depth",
                f.bit_depth
            );
        }
    }
}

/// Read the first frames and the last one of `source`; the first error
/// is the outcome (a reader may refuse a frame, never panic).
fn read_frames(source: &mut dyn FrameSource) -> Outcome {
    let meta = source.metadata().clone();
    let count = meta.frame_count;
    let mut indices: Vec<usize> = (0..count.min(MAX_FRAMES - 1)).collect();
    if count > 0 {
        indices.push(count - 1);
    }
    indices.push(count); // one past the end: must be refused
    let mut reused = Frame::empty();
    let mut outcome = Ok(());
    for i in indices {
        match source.read_frame_into(i, &mut reused) {
            Ok(()) => {
                assert!(i < count, "frame {i} of {count} read");
                check_frame(&reused, meta.width_px, meta.height_px);
            }
            Err(e) => {
                if outcome.is_ok() {
                    outcome = Err(e.to_string());
                }
            }
        }
    }
    outcome
}

/// Scene TOML (`Scene::load`); an accepted scene must save and load back
/// to the same scene.
pub fn scene_toml(data: &[u8]) -> Outcome {
    let scene =
        Scene::from_toml_str(text(data)?, Path::new("fuzz.toml")).map_err(|e| e.to_string())?;
    let saved = scene.to_toml();
    let again = Scene::from_toml_str(&saved, Path::new("saved.toml"))
        .unwrap_or_else(|e| panic!("a loaded scene does not load back after saving: {e}"));
    assert!(again == scene, "load → save → load changed the scene");
    Ok(())
}

/// Whether building the case's mesh stays cheap (≲ 10⁴ cells) and reads
/// no file (files named by a case are fuzzed by their own targets).
fn small_case(case: &CaseFile) -> bool {
    let mesh_ok = match &case.mesh {
        MeshSpec::Rectangle {
            cells_x, cells_y, ..
        }
        | MeshSpec::TurekHronFlag { cells_x, cells_y } => cells_x.saturating_mul(*cells_y) <= 4096,
        MeshSpec::Disc { rings, .. } => *rings <= 24,
        MeshSpec::ToyEye { rings, .. } => *rings <= 12,
        MeshSpec::TurekHronChannel {
            body_spacing,
            wall_spacing,
            max_cell_area,
            ..
        } => body_spacing.si() >= 0.01 && wall_spacing.si() >= 0.02 && max_cell_area.si() >= 1e-3,
        MeshSpec::Gmsh { .. } => false,
    };
    mesh_ok && !matches!(case.rotation, RotationSpec::Csv { .. })
}

/// Case TOML (`Case::load`): parsed always, built when [`small_case`].
pub fn case_toml(data: &[u8]) -> Outcome {
    let text = text(data)?;
    let raw: CaseFile = toml::from_str(text).map_err(|e| e.to_string())?;
    if !small_case(&raw) {
        return Err("skipped: the mesh is large or read from a file".into());
    }
    Case::from_toml_str(text, Path::new("/nonexistent/fuzz/case.toml"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Gmsh MSH 4.1 ASCII (`read_msh_file`); an accepted mesh is finite.
pub fn gmsh_msh(data: &[u8]) -> Outcome {
    let mesh = read_msh_str(text(data)?, Path::new("fuzz.msh")).map_err(|e| e.to_string())?;
    assert!(
        mesh.nodes
            .iter()
            .all(|p| p.x.is_finite() && p.y.is_finite()),
        "accepted mesh has a non-finite node"
    );
    assert!(!mesh.triangles.is_empty(), "accepted mesh has no triangles");
    Ok(())
}

/// CIH text header (read lossily, as `MrawSource::open` does).
pub fn cih_text(data: &[u8]) -> Outcome {
    let h = parse_cih_text(Path::new("fuzz.cih"), &String::from_utf8_lossy(data))
        .map_err(|e| e.to_string())?;
    assert!(
        h.width_px > 0 && h.height_px > 0 && h.total_frames > 0,
        "empty header accepted"
    );
    Ok(())
}

/// CIHX header (binary preamble, then XML).
pub fn cihx_xml(data: &[u8]) -> Outcome {
    let h = parse_cihx_bytes(Path::new("fuzz.cihx"), data).map_err(|e| e.to_string())?;
    assert!(
        h.width_px > 0 && h.height_px > 0 && h.total_frames > 0,
        "empty header accepted"
    );
    Ok(())
}

/// MRAW with its header ([`split`]: selector bit 0 = CIHX, else CIH; first
/// part the header, second the raw frames), opened and read as a recording.
pub fn mraw(data: &[u8]) -> Outcome {
    let parts = split(data).ok_or("input too short")?;
    let dir = Scratch::new();
    let header = if parts.selector & 1 == 1 {
        "rec.cihx"
    } else {
        "rec.cih"
    };
    dir.write(header, parts.first);
    let path = dir.write("rec.mraw", parts.second);
    let mut source = MrawSource::open(&path).map_err(|e| e.to_string())?;
    let complete = source.complete_frames();
    assert!(
        complete <= source.metadata().frame_count,
        "more complete frames than frames"
    );
    read_frames(&mut source)
}

/// Multi-page TIFF (`TiffStackSource::open`), its pages read as frames.
pub fn tiff_stack(data: &[u8]) -> Outcome {
    let dir = Scratch::new();
    let path = dir.write("stack.tif", data);
    let mut source = TiffStackSource::open(&path).map_err(|e| e.to_string())?;
    read_frames(&mut source)
}

/// The frame folder's sidecar (selector bit 0 = JSON, else TOML syntax).
pub fn folder_sidecar(data: &[u8]) -> Outcome {
    let (selector, body) = data.split_first().ok_or("empty input")?;
    let name = if selector & 1 == 1 {
        "overshoot-video.json"
    } else {
        "overshoot-video.toml"
    };
    let (_, bits) = Sidecar::parse(text(body)?, Path::new(name)).map_err(|e| e.to_string())?;
    assert!(
        bits.is_none_or(|b| (8..=16).contains(&b)),
        "significant bits out of 8..=16"
    );
    Ok(())
}

/// A frame folder: one image (selector mod 3: PNG, TIFF, BMP) and, when
/// the first part is not empty, an `overshoot-video.json` sidecar.
pub fn folder_frame(data: &[u8]) -> Outcome {
    let parts = split(data).ok_or("input too short")?;
    let dir = Scratch::new();
    if !parts.first.is_empty() {
        dir.write("overshoot-video.json", parts.first);
    }
    let ext = ["png", "tif", "bmp"][parts.selector as usize % 3];
    dir.write(&format!("frame_0.{ext}"), parts.second);
    let mut source = FolderSource::open(&dir.0).map_err(|e| e.to_string())?;
    read_frames(&mut source)
}

/// Rotation-profile CSV (a measured `[rotation]`), as angles and as
/// velocities; an accepted profile gives finite ω and θ.
pub fn rotation_csv(data: &[u8]) -> Outcome {
    let text = text(data)?;
    let mut outcome = Ok(());
    for q in [CsvQuantity::AngleDeg, CsvQuantity::OmegaDegS] {
        match RotationProfile::from_csv_str(text, q) {
            Ok(p) => {
                let RotationProfile::Sampled { t_s, .. } = &p else {
                    panic!("a CSV gives a sampled profile");
                };
                let (t0, t1) = (t_s[0], t_s[t_s.len() - 1]);
                for t in [t0 - 1.0, t0, 0.5 * (t0 + t1), t1, t1 + 1.0] {
                    let (w, a) = (p.omega_rad_s(t), p.angle_rad(t));
                    assert!(
                        w.is_finite() && a.is_finite(),
                        "ω or θ at t = {t} is not finite"
                    );
                }
            }
            Err(e) => outcome = Err(e.to_string()),
        }
    }
    outcome
}

/// `analyze-video`'s trace.csv as the fit target (`fit`, `diagnose`).
pub fn trace_csv(data: &[u8]) -> Outcome {
    let target = RecordedTarget::from_trace_csv_str(text(data)?, "trace.csv", 1e-3)
        .map_err(|e| e.to_string())?;
    assert!(
        target.times_from_stop_s.iter().all(|t| t.is_finite()),
        "non-finite time kept"
    );
    Target::trace(&target.times_from_stop_s, &target.dx_mm, &target.sigma_mm)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// A `features.json` fit target (`fit --target features.json`): an
/// accepted file lists finite values with σ > 0, and makes a fit target.
pub fn features_json(data: &[u8]) -> Outcome {
    let t = FeatureTarget::parse(text(data)?).map_err(|e| e.to_string())?;
    assert!(
        !t.features.is_empty()
            && t.features
                .iter()
                .all(|f| f.value.is_finite() && f.sigma.is_finite() && f.sigma > 0.0),
        "accepted features with a non-finite value or σ ≤ 0: {:?}",
        t.features
    );
    let labels: Vec<&str> = t.features.iter().map(|f| f.name.label()).collect();
    let values: Vec<f64> = t.features.iter().map(|f| f.value).collect();
    let sigma: Vec<f64> = t.features.iter().map(|f| f.sigma).collect();
    Target::features(&labels, &values, &sigma)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Stage-log CSV (`analyze-video --stage-log`): an accepted log gives a
/// finite stop time.
pub fn stage_log(data: &[u8]) -> Outcome {
    let stop = stop_from_log_str(text(data)?, "stage.csv", 0.01).map_err(|e| e.to_string())?;
    assert!(
        stop.t_stop_s.is_finite() && stop.peak_speed.is_finite(),
        "stage log accepted with a non-finite stop ({} s, peak {})",
        stop.t_stop_s,
        stop.peak_speed
    );
    Ok(())
}

/// A fit parameter spec (`fit --param key=lo..hi`): an accepted box is
/// finite and ordered, its start inside.
pub fn param_spec(data: &[u8]) -> Outcome {
    let p = ParamSpec::parse(text(data)?).map_err(|e| e.to_string())?;
    assert!(
        p.lo_si.is_finite() && p.hi_si.is_finite() && p.lo_si < p.hi_si,
        "accepted box {}..{} is not finite and ordered",
        p.lo_si,
        p.hi_si
    );
    assert!(
        p.start_si >= p.lo_si && p.start_si <= p.hi_si,
        "start {} outside {}..{}",
        p.start_si,
        p.lo_si,
        p.hi_si
    );
    Ok(())
}

/// A fuzz target: one input in, the reader's verdict out.
pub type TargetFn = fn(&[u8]) -> Outcome;

/// Every target by name, for the regression test and the tools.
pub const TARGETS: [(&str, TargetFn); 14] = [
    ("scene_toml", scene_toml),
    ("case_toml", case_toml),
    ("gmsh_msh", gmsh_msh),
    ("cih_text", cih_text),
    ("cihx_xml", cihx_xml),
    ("mraw", mraw),
    ("tiff_stack", tiff_stack),
    ("folder_sidecar", folder_sidecar),
    ("folder_frame", folder_frame),
    ("rotation_csv", rotation_csv),
    ("trace_csv", trace_csv),
    ("features_json", features_json),
    ("stage_log", stage_log),
    ("param_spec", param_spec),
];
