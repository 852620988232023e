//! `overshoot [scene.toml]`: the desktop app. Without an argument it opens the
//! built-in porcine scene of the 2024 ex vivo study.

use overshoot::{AppOptions, OvershootApp};

fn main() -> eframe::Result {
    let scene_path = std::env::args_os().nth(1).map(std::path::PathBuf::from);
    // Test-only hooks (`recovery::test_hooks`): unset in normal use.
    let test_hooks = match overshoot::recovery::TestHooks::from_env() {
        Ok(hooks) => hooks,
        Err(e) => {
            eprintln!("overshoot: {e}");
            std::process::exit(2);
        }
    };
    let recovery_dir = overshoot::recovery::file::default_dir();
    if recovery_dir.is_none() {
        eprintln!(
            "overshoot: no folder for the recovery file (set HOME or {}): autosave is off",
            overshoot::recovery::file::DIR_ENV
        );
    }
    let native_options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("Overshoot")
            .with_app_id("overshoot")
            .with_inner_size([1400.0, 880.0])
            .with_min_inner_size([900.0, 560.0]),
        ..Default::default()
    };
    eframe::run_native(
        "overshoot",
        native_options,
        Box::new(move |cc| {
            Ok(Box::new(OvershootApp::new(
                cc,
                AppOptions {
                    scene_path,
                    recovery_dir,
                    test_hooks,
                    ..AppOptions::default()
                },
            )))
        }),
    )
}
