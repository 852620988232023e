//! GUI tests of the real app with egui_kittest (wgpu renderer): open the
//! default scene, edit a value, see the mesh change; a bad value shows its
//! error and keeps the scene; a few image snapshots with thresholds (taken
//! once the Optics tab of the right panel has its first render).
//!
//! Snapshots live in `tests/snapshots/`; regenerate with
//! `UPDATE_SNAPSHOTS=1 cargo test -p overshoot --test gui`.

mod common;

use common::{app_harness, type_into_field, wait_for_mesh, wait_for_optics};
use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::Queryable;
use overshoot::AppOptions;
use overshoot::command::{ColorMode, Command};
use overshoot_core::scene::MeshPreset;

/// Software rendering differs a little between Mesa versions: allow small
/// per-pixel differences and a few hundred differing pixels in 1.2 M.
fn snapshot_options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(1.5).max_failed_pixels(600)
}

#[test]
fn replacing_an_edited_scene_asks_first() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    type_into_field(&mut harness, "Lens thickness", "7.1");
    assert!(harness.state().is_dirty());

    harness.state_mut().submit(Command::NewDefaultScene);
    // The modal fades in over a few frames.
    harness.run_steps(4);
    assert!(harness.state().is_asking_to_discard());
    harness.get_by_label("Discard unsaved changes?");
    harness.get_by_label("Keep editing").click_accesskit();
    harness.run_steps(2);
    assert!(!harness.state().is_asking_to_discard());
    assert!((harness.state().scene().geometry.lens_thickness.si() - 7.1e-3).abs() < 1e-12);

    harness.state_mut().submit(Command::NewDefaultScene);
    harness.run_steps(4);
    harness.get_by_label("Discard changes").click_accesskit();
    harness.run_steps(2);
    let app = harness.state();
    assert!(!app.is_dirty());
    assert!((app.scene().geometry.lens_thickness.si() - 7.4e-3).abs() < 1e-12);
}

/// The app without wall-clock timings on screen (they vary between runs).
fn snapshot_app() -> AppOptions {
    AppOptions {
        hide_timings: true,
        ..AppOptions::model_workspace()
    }
}

#[test]
fn opens_the_default_scene_and_shows_its_mesh() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    let app = harness.state();
    assert_eq!(
        app.scene().name,
        overshoot_core::scene::Scene::porcine_default().name
    );
    let mesh = app.mesh().expect("a mesh after the first remesh");
    assert!(mesh.summary.elements > 0);
    assert!(app.mesh_is_current());
    // The editor shows fields with their units, the status bar the statistics.
    harness.get_by_label("Lens thickness");
    harness.get_by_label_contains("elements ·");
    harness.get_by_label("Colour by");
}

#[test]
fn editing_a_value_remeshes_and_the_mesh_changes() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    let before = harness.state().mesh().unwrap().mesh.clone();
    let generation = harness.state().mesh_generation();

    type_into_field(&mut harness, "Sclera outer radius", "10.5");
    let app = harness.state();
    assert!((app.scene().geometry.sclera_outer_radius.si() - 10.5e-3).abs() < 1e-12);
    assert_eq!(app.scene().geometry.sclera_outer_radius.unit(), "mm");
    assert!(app.is_dirty());

    wait_for_mesh(&mut harness, generation);
    let after = &harness.state().mesh().unwrap().mesh;
    let max_x =
        |m: &overshoot_core::mesh::TriMesh| m.nodes.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    assert!(
        before.nodes.len() != after.nodes.len() || (max_x(&before) - max_x(after)).abs() > 1e-6,
        "the mesh did not change after the edit"
    );
    assert!(
        (max_x(after) - 10.5e-3).abs() < 1e-3,
        "globe radius not followed: {}",
        max_x(after)
    );
}

#[test]
fn a_value_in_a_unit_of_another_dimension_is_refused_with_its_message() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    let scene_before = harness.state().scene().clone();
    let generation = harness.state().mesh_generation();

    type_into_field(&mut harness, "Lens thickness", "7 MPa");
    let app = harness.state();
    let error = app
        .field_error("geometry.lens_thickness")
        .expect("an error next to the field");
    assert!(error.contains("not a unit of length"), "{error}");
    assert_eq!(
        app.scene(),
        &scene_before,
        "a refused value must not change the scene"
    );
    assert!(!app.is_remeshing());
    assert_eq!(app.mesh_generation(), generation);
    // The message is on screen next to the field.
    harness.get_by_label_contains("not a unit of length");
}

#[test]
fn out_of_range_and_inconsistent_values_are_refused() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    let scene_before = harness.state().scene().clone();

    type_into_field(&mut harness, "Lens thickness", "40");
    harness.get_by_label_contains("out of range: allowed 1 mm … 12 mm");

    type_into_field(&mut harness, "Lens anterior depth", "9");
    harness.get_by_label_contains("inconsistent geometry");
    assert_eq!(harness.state().scene(), &scene_before);

    // In range, but the eye cannot be built: no posterior lens conic
    // reaches the equator that deep.
    type_into_field(&mut harness, "Lens thickness", "10");
    harness.get_by_label_contains("no conic of apical radius");
    assert_eq!(harness.state().scene(), &scene_before);

    // Typing a valid value clears the message and is accepted.
    type_into_field(&mut harness, "Lens thickness", "7.2");
    assert!(
        harness
            .state()
            .field_error("geometry.lens_thickness")
            .is_none()
    );
    assert!((harness.state().scene().geometry.lens_thickness.si() - 7.2e-3).abs() < 1e-12);
}

#[test]
fn a_remesh_can_be_cancelled_and_the_last_mesh_stays() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    let generation = harness.state().mesh_generation();
    // The paper preset (~48k elements) takes long enough to be cancelled.
    // The mesh settings sit at the bottom of the scrolled left panel.
    harness.get_by_label("paper").scroll_to_me();
    harness.run_steps(2);
    harness.get_by_label("paper").click_accesskit();
    for _ in 0..5 {
        if harness.state().scene().mesh.preset == MeshPreset::Paper {
            break;
        }
        harness.step();
    }
    assert_eq!(
        harness.state().scene().mesh.preset,
        MeshPreset::Paper,
        "{:?} {:?}",
        harness.state().field_error("mesh.preset"),
        harness.get_by_label("paper").rect()
    );
    harness.step();
    assert!(harness.state().is_remeshing());
    harness.get_by_label("Cancel").click();
    let start = std::time::Instant::now();
    while harness.state().is_remeshing() {
        assert!(
            start.elapsed().as_secs() < 60,
            "cancel did not stop the remesh"
        );
        harness.step();
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    harness.run_steps(1);
    let app = harness.state();
    assert_eq!(
        app.mesh_generation(),
        generation,
        "a cancelled remesh must not replace the mesh"
    );
    assert!(!app.mesh_is_current());
    assert!(app.mesh().is_some());
    assert!(
        app.message().unwrap().text.contains("cancelled"),
        "{:?}",
        app.message()
    );
}

#[test]
fn save_open_recent_and_a_broken_file() {
    let dir = std::env::temp_dir().join(format!("overshoot-gui-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("edited.toml");
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    type_into_field(&mut harness, "Lens thickness", "7.1");
    harness
        .state_mut()
        .submit(Command::SaveSceneTo(path.clone()));
    harness.run_steps(2);
    assert!(!harness.state().is_dirty());
    assert_eq!(harness.state().scene_path(), Some(path.as_path()));

    // Start over, then open the saved file again: the edit is there.
    harness.state_mut().submit(Command::NewDefaultScene);
    harness.run_steps(2);
    assert!((harness.state().scene().geometry.lens_thickness.si() - 7.4e-3).abs() < 1e-12);
    harness.state_mut().submit(Command::OpenScene(path.clone()));
    harness.run_steps(2);
    let app = harness.state();
    assert!((app.scene().geometry.lens_thickness.si() - 7.1e-3).abs() < 1e-12);
    assert!(app.recent_files().paths()[0].ends_with("edited.toml"));

    // A broken file is refused with its line; the open scene stays.
    let broken = dir.join("broken.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("\"7.1 mm\"", "\"7.1 MPa\"");
    std::fs::write(&broken, text).unwrap();
    harness.state_mut().submit(Command::OpenScene(broken));
    harness.run_steps(2);
    let app = harness.state();
    let message = app.message().unwrap();
    assert!(message.text.contains("broken.toml:"), "{}", message.text);
    assert!(
        message.text.contains("not a unit of length"),
        "{}",
        message.text
    );
    assert_eq!(app.scene_path(), Some(path.as_path()));
    harness.get_by_label_contains("cannot open");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn snapshot_default_scene_by_region() {
    let mut harness = app_harness(snapshot_app());
    wait_for_mesh(&mut harness, 0);
    wait_for_optics(&mut harness);
    harness.snapshot_options("default_scene_region", &snapshot_options());
}

#[test]
fn snapshot_default_scene_by_quality() {
    let mut harness = app_harness(snapshot_app());
    harness.state_mut().mesh_view_mut().settings.color_mode = ColorMode::Quality;
    wait_for_mesh(&mut harness, 0);
    wait_for_optics(&mut harness);
    harness.snapshot_options("default_scene_quality", &snapshot_options());
}

#[test]
fn snapshot_refused_value() {
    let mut harness = app_harness(snapshot_app());
    wait_for_mesh(&mut harness, 0);
    type_into_field(&mut harness, "Lens thickness", "7 MPa");
    wait_for_optics(&mut harness);
    harness.snapshot_options("refused_value", &snapshot_options());
}

#[test]
fn pointer_clicks_reach_the_view_toolbar() {
    let mut harness = app_harness(AppOptions::model_workspace());
    wait_for_mesh(&mut harness, 0);
    harness.get_by_label("Quality").click();
    harness.run_steps(3);
    assert_eq!(
        harness.state_mut().mesh_view_mut().settings.color_mode,
        ColorMode::Quality
    );
}
