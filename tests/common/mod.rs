//! Shared helpers of the GUI tests: the real app in a kittest harness with the
//! wgpu renderer (Mesa lavapipe on CI), and waiting for the remesh worker.

#![allow(dead_code)]

pub mod lab;
pub mod recording;

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, wgpu::WgpuTestRenderer};
use overshoot::{AppOptions, OvershootApp};
use std::time::{Duration, Instant};

/// Window size of the tests and screenshots, in points.
pub const SIZE: [f32; 2] = [1400.0, 880.0];

/// The whole app, rendered by wgpu, sharing one render state with the harness
/// so the mesh view's paint callback finds its pipelines.
pub fn app_harness(options: AppOptions) -> Harness<'static, OvershootApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = OvershootApp::with_render_state(Some(&render_state), None, options);
    Harness::builder()
        .with_size(SIZE)
        .renderer(WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut OvershootApp| app.show(ui), app)
}

/// Step frames until the worker has delivered a mesh newer than `after`
/// (or failed); panics after `timeout`.
pub fn wait_for_mesh(harness: &mut Harness<'_, OvershootApp>, after: u64) {
    let timeout = Duration::from_secs(120);
    let start = Instant::now();
    loop {
        harness.step();
        let app = harness.state();
        if app.mesh_generation() > after && !app.is_remeshing() {
            break;
        }
        if !app.is_remeshing()
            && app.mesh_generation() <= after
            && let Some(m) = app.message()
        {
            panic!("remesh ended without a new mesh: {}", m.text);
        }
        assert!(start.elapsed() < timeout, "no mesh after {timeout:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
    // Let the new mesh reach the screen.
    harness.run_steps(2);
}

/// Replace the text of the field labelled `label` by `text` and press Enter.
pub fn type_into_field(harness: &mut Harness<'_, OvershootApp>, label: &str, text: &str) {
    let field = harness.get_by_role_and_label(egui::accesskit::Role::TextInput, label);
    field.focus();
    harness.run_steps(1);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run_steps(1);
    let field = harness.get_by_role_and_label(egui::accesskit::Role::TextInput, label);
    field.type_text(text);
    harness.run_steps(1);
    harness.key_press(egui::Key::Enter);
    harness.run_steps(2);
}

/// Step frames until `done(app)` holds; panics after two minutes with `what`.
pub fn step_until(
    harness: &mut Harness<'_, OvershootApp>,
    what: &str,
    done: impl Fn(&OvershootApp) -> bool,
) {
    let timeout = Duration::from_secs(120);
    let start = Instant::now();
    while !done(harness.state()) {
        assert!(
            start.elapsed() < timeout,
            "{what}: not done after {timeout:?}"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Step until the Optics tab shows the render of its newest pose.
pub fn wait_for_optics(harness: &mut Harness<'_, OvershootApp>) {
    step_until(harness, "the optics render", |a| {
        a.optics_view().frame().is_some() && !a.optics_view().is_rendering()
    });
    harness.run_steps(2);
}

/// As [`step_until`] with a timeout of `seconds` (the ignored long tests).
pub fn step_until_long(
    harness: &mut Harness<'_, OvershootApp>,
    what: &str,
    seconds: u64,
    done: impl Fn(&OvershootApp) -> bool,
) {
    let timeout = Duration::from_secs(seconds);
    let start = Instant::now();
    while !done(harness.state()) {
        assert!(
            start.elapsed() < timeout,
            "{what}: not done after {timeout:?}"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(50));
    }
}
