//! The simulated camera frame at the lab's cursor: the simulated pose at
//! that instant (exposure-averaged, `model::camera::exposed_pose`) rendered
//! by the core's renderer (`optics_view::pose_render`, the Optics tab's
//! job) on a [`LatestJob`], newest pose first, with the traced spots and
//! fitted P1/P4 circles over it (`optics_view::purkinje_image`).

use crate::optics_view::pose_render::{PoseFrame, PoseRenderer, PoseRequest};
use crate::optics_view::purkinje_image;
use crate::worker::{JobOutcome, LatestJob};
use overshoot_core::optics::EyePose;
use overshoot_core::scene::Scene;
use std::sync::{Arc, Mutex};

/// The lab's simulated frame.
#[derive(Default)]
pub struct SimFrame {
    job: Option<LatestJob<PoseRequest, Result<PoseFrame, String>>>,
    scene: Option<Arc<Scene>>,
    scene_key: u64,
    requested: Option<(u64, [u64; 3])>,
    shown: Option<PoseFrame>,
    texture: Option<egui::TextureHandle>,
    error: Option<String>,
}

fn pose_bits(p: &EyePose) -> [u64; 3] {
    [
        p.lens.tilt_rad.to_bits(),
        p.lens.decentration_m.to_bits(),
        p.globe_rad.to_bits(),
    ]
}

impl SimFrame {
    /// The rendered frame on screen.
    pub fn shown(&self) -> Option<&PoseFrame> {
        self.shown.as_ref()
    }

    pub fn is_rendering(&self) -> bool {
        self.job.as_ref().is_some_and(LatestJob::is_busy)
    }

    /// Ask for `pose` of `scene` (nothing new when it is the one asked last).
    pub fn request(&mut self, ctx: &egui::Context, scene: &Scene, pose: EyePose) {
        if self.scene.as_deref() != Some(scene) {
            self.scene = Some(Arc::new(scene.clone()));
            self.scene_key += 1;
        }
        let key = (self.scene_key, pose_bits(&pose));
        if self.requested == Some(key) {
            return;
        }
        self.requested = Some(key);
        let job = self.job.get_or_insert_with(|| {
            let renderer = Arc::new(Mutex::new(PoseRenderer::default()));
            let repaint_ctx = ctx.clone();
            LatestJob::new(
                "lab-render",
                Arc::new(move || repaint_ctx.request_repaint()),
                move |request: PoseRequest, _job| match renderer.lock() {
                    Ok(mut r) => r.render(request),
                    Err(_) => Err("the renderer stopped after an error".into()),
                },
            )
        });
        if let Some(scene) = &self.scene {
            job.submit(PoseRequest {
                scene: scene.clone(),
                scene_key: self.scene_key,
                pose,
            });
        }
    }

    /// Take in a finished render.
    pub fn poll(&mut self, ctx: &egui::Context) {
        let Some(job) = &mut self.job else { return };
        while let Some((_, outcome)) = job.poll() {
            match outcome {
                JobOutcome::Done(Ok(frame)) => {
                    let options = egui::TextureOptions::LINEAR;
                    match &mut self.texture {
                        Some(t) => t.set(frame.image.clone(), options),
                        None => {
                            self.texture = Some(ctx.load_texture(
                                "lab_sim_frame",
                                frame.image.clone(),
                                options,
                            ))
                        }
                    }
                    self.error = None;
                    self.shown = Some(frame);
                }
                JobOutcome::Done(Err(e)) | JobOutcome::Lost(e) => self.error = Some(e),
            }
        }
    }

    /// Draw the frame in `height` points.
    pub fn ui(&self, ui: &mut egui::Ui, height: f32) {
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, format!("cannot render: {e}"));
        }
        match (&self.shown, &self.texture) {
            (Some(frame), Some(texture)) => {
                let dx = frame
                    .truth
                    .dx_mm
                    .map_or(crate::numbers::MISSING.to_string(), |v| {
                        crate::numbers::with_unit(crate::numbers::signed(v, 4), "mm")
                    });
                ui.label(format!("simulated Δx P4−P1 = {dx}"));
                purkinje_image::show(ui, frame, texture, height);
            }
            _ => {
                ui.horizontal(|ui| {
                    if self.is_rendering() {
                        ui.spinner();
                        ui.label("rendering the simulated frame…");
                    } else {
                        ui.label("no simulated frame yet (the model has not run)");
                    }
                });
            }
        }
    }
}
