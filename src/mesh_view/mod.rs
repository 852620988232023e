//! The central mesh view: the current mesh drawn by a wgpu paint callback
//! ([`gpu`]), coloured by region or by element quality, with the probe
//! points A–E and the rotation centre labelled, a legend and a scale bar.
//!
//! Interaction: drag to pan, scroll (or pinch / ctrl-scroll) to zoom about
//! the cursor, double-click or "Fit" to show the whole eye. The view keeps
//! its camera when the mesh is replaced after an edit, so a change is seen
//! in place.

mod camera;
pub mod colors;
pub mod gpu;
mod overlay;
mod vertices;

pub use camera::Camera;

use crate::command::ColorMode;
use crate::mesh_source::MeshProduct;
use crate::worker::JobProgress;
use egui::{Align2, Color32, FontId, Rect, Sense, Vec2};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// View options the user sets, persisted between runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MeshViewSettings {
    pub color_mode: ColorMode,
    pub show_edges: bool,
    pub show_probes: bool,
}

impl Default for MeshViewSettings {
    fn default() -> Self {
        Self {
            color_mode: ColorMode::Region,
            show_edges: true,
            show_probes: true,
        }
    }
}

/// What the view shows besides the mesh itself.
pub struct ViewStatus<'a> {
    /// Progress of a remesh in flight.
    pub remeshing: Option<JobProgress>,
    /// Why the last remesh failed, when it did.
    pub error: Option<&'a str>,
}

/// The mesh view panel.
pub struct MeshView {
    pub settings: MeshViewSettings,
    /// `None` until the first mesh is fitted (and after "Fit").
    camera: Option<Camera>,
    geometry: Option<Arc<gpu::GpuGeometry>>,
    /// Whether a wgpu render state with the pipelines exists.
    gpu_available: bool,
}

impl MeshView {
    /// A view; `gpu_available` says whether [`gpu::register`] was called.
    pub fn new(settings: MeshViewSettings, gpu_available: bool) -> Self {
        Self {
            settings,
            camera: None,
            geometry: None,
            gpu_available,
        }
    }

    /// Show the whole mesh on the next frame.
    pub fn fit(&mut self) {
        self.camera = None;
    }

    /// Look from `camera` (e.g. zoomed on the lens).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = Some(camera);
    }

    /// The camera, once a mesh has been shown.
    pub fn camera(&self) -> Option<&Camera> {
        self.camera.as_ref()
    }

    fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Colour by");
            ui.selectable_value(&mut self.settings.color_mode, ColorMode::Region, "Region");
            ui.selectable_value(&mut self.settings.color_mode, ColorMode::Quality, "Quality");
            ui.separator();
            ui.checkbox(&mut self.settings.show_edges, "Edges");
            ui.checkbox(&mut self.settings.show_probes, "Probe points");
            ui.separator();
            if ui
                .button("Fit view")
                .on_hover_text("show the whole eye (or double-click the view)")
                .clicked()
            {
                self.fit();
            }
        });
    }

    /// Draw the toolbar and the view. `mesh` is the mesh to show with its
    /// generation (a counter that changes whenever the mesh is replaced).
    pub fn ui(&mut self, ui: &mut egui::Ui, mesh: Option<(&MeshProduct, u64)>, status: ViewStatus) {
        self.toolbar(ui);
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let response =
            response.on_hover_text_at_pointer("drag to pan, scroll to zoom, double-click to fit");
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(248));

        let Some((product, generation)) = mesh else {
            let text = match (&status.remeshing, status.error) {
                (_, Some(error)) => format!("No mesh: {error}"),
                (Some(_), None) => "Meshing…".to_string(),
                (None, None) => "No mesh yet".to_string(),
            };
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                text,
                FontId::proportional(16.0),
                Color32::DARK_GRAY,
            );
            self.paint_status(&painter, rect, &status);
            return;
        };

        let camera = self.camera.get_or_insert_with(|| {
            vertices::bounds_mm(product)
                .map(|(min, max)| Camera::fit(min, max, rect))
                .unwrap_or_default()
        });
        if response.dragged() {
            camera.pan(response.drag_delta());
        }
        if response.hovered() {
            let (scroll, zoom, pointer) = ui.input(|i| {
                (
                    i.smooth_scroll_delta.y,
                    i.zoom_delta(),
                    i.pointer.hover_pos(),
                )
            });
            let factor = zoom as f64 * (scroll as f64 / 300.0).exp();
            if let Some(anchor) = pointer
                && (factor - 1.0).abs() > 1e-6
            {
                camera.zoom_about(factor, anchor, rect);
            }
        }
        if response.double_clicked()
            && let Some((min, max)) = vertices::bounds_mm(product)
        {
            *camera = Camera::fit(min, max, rect);
        }
        let camera = *camera;

        let key =
            generation.wrapping_mul(2) + u64::from(self.settings.color_mode == ColorMode::Quality);
        if self.geometry.as_ref().is_none_or(|g| g.key != key) {
            self.geometry = Some(Arc::new(vertices::build_geometry(
                product,
                self.settings.color_mode,
                key,
            )));
        }
        if self.gpu_available {
            if let Some(geometry) = &self.geometry {
                painter.add(egui_wgpu::Callback::new_paint_callback(
                    rect,
                    gpu::MeshPaint {
                        geometry: geometry.clone(),
                        transform: camera.ndc_transform(rect),
                        show_edges: self.settings.show_edges,
                    },
                ));
            }
        } else {
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                "The mesh view needs the wgpu renderer",
                FontId::proportional(16.0),
                Color32::DARK_RED,
            );
        }

        if self.settings.show_probes {
            overlay::paint_probes(&painter, &camera, rect, product);
        }
        overlay::paint_legend(&painter, rect, product, self.settings.color_mode);
        overlay::paint_scale_bar(&painter, &camera, rect);
        if let Some(pos) = response.hover_pos() {
            let p = camera.to_world_mm(pos, rect);
            painter.text(
                rect.right_bottom() - Vec2::new(8.0, 8.0),
                Align2::RIGHT_BOTTOM,
                format!("x {:.3} mm   y {:.3} mm", p[0], p[1]),
                FontId::monospace(12.0),
                Color32::from_gray(40),
            );
        }
        self.paint_status(&painter, rect, &status);
    }

    /// A banner at the top of the view while remeshing or after a failure.
    fn paint_status(&self, painter: &egui::Painter, rect: Rect, status: &ViewStatus) {
        let text = if let Some(p) = &status.remeshing {
            format!(
                "Remeshing… {:.0} %  {}",
                (p.fraction * 100.0).floor(),
                p.stage
            )
        } else if let Some(error) = status.error {
            format!("Remesh failed, showing the last mesh: {error}")
        } else {
            return;
        };
        let galley = painter.layout_no_wrap(text, FontId::proportional(13.0), Color32::WHITE);
        let banner = Rect::from_min_size(
            rect.left_top() + Vec2::new(8.0, 8.0),
            galley.size() + Vec2::new(16.0, 8.0),
        );
        let fill = if status.remeshing.is_some() {
            Color32::from_rgba_unmultiplied(30, 60, 110, 220)
        } else {
            Color32::from_rgba_unmultiplied(140, 30, 30, 230)
        };
        painter.rect_filled(banner, 4.0, fill);
        painter.galley(banner.min + Vec2::new(8.0, 4.0), galley, Color32::WHITE);
    }
}
