//! Pan and zoom of the mesh view: a centre in the eye frame (mm) and a scale
//! (points per mm). +y of the eye frame (towards the cornea) points up on
//! screen, +x to the right.

use egui::{Pos2, Rect, Vec2};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye-frame point (mm) shown at the centre of the view.
    pub center_mm: [f64; 2],
    /// Screen points per millimetre.
    pub points_per_mm: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            center_mm: [0.0, 0.0],
            points_per_mm: 20.0,
        }
    }
}

impl Camera {
    /// A camera that shows the box `[min_mm, max_mm]` inside `view` with a margin.
    pub fn fit(min_mm: [f64; 2], max_mm: [f64; 2], view: Rect) -> Self {
        let size = [
            (max_mm[0] - min_mm[0]).max(1e-6),
            (max_mm[1] - min_mm[1]).max(1e-6),
        ];
        let margin = 0.9;
        let scale = (view.width() as f64 / size[0]).min(view.height() as f64 / size[1]) * margin;
        Self {
            center_mm: [0.5 * (min_mm[0] + max_mm[0]), 0.5 * (min_mm[1] + max_mm[1])],
            points_per_mm: scale.max(1e-3),
        }
    }

    /// Screen position of the eye-frame point `p_mm` in `view`.
    pub fn to_screen(&self, p_mm: [f64; 2], view: Rect) -> Pos2 {
        let c = view.center();
        Pos2::new(
            c.x + ((p_mm[0] - self.center_mm[0]) * self.points_per_mm) as f32,
            c.y - ((p_mm[1] - self.center_mm[1]) * self.points_per_mm) as f32,
        )
    }

    /// Eye-frame point (mm) under the screen position `p`.
    pub fn to_world_mm(&self, p: Pos2, view: Rect) -> [f64; 2] {
        let c = view.center();
        [
            self.center_mm[0] + (p.x - c.x) as f64 / self.points_per_mm,
            self.center_mm[1] - (p.y - c.y) as f64 / self.points_per_mm,
        ]
    }

    /// Move the view by a screen drag of `delta` points.
    pub fn pan(&mut self, delta: Vec2) {
        self.center_mm[0] -= delta.x as f64 / self.points_per_mm;
        self.center_mm[1] += delta.y as f64 / self.points_per_mm;
    }

    /// Zoom by `factor` keeping the point under `anchor` fixed.
    pub fn zoom_about(&mut self, factor: f64, anchor: Pos2, view: Rect) {
        let before = self.to_world_mm(anchor, view);
        self.points_per_mm = (self.points_per_mm * factor).clamp(0.5, 50_000.0);
        let after = self.to_world_mm(anchor, view);
        self.center_mm[0] += before[0] - after[0];
        self.center_mm[1] += before[1] - after[1];
    }

    /// The affine map to the viewport's normalised device coordinates:
    /// `ndc = p_mm * [t0, t1] + [t2, t3]` (NDC y points up, like the eye frame).
    pub fn ndc_transform(&self, view: Rect) -> [f32; 4] {
        let sx = self.points_per_mm / (0.5 * view.width().max(1.0) as f64);
        let sy = self.points_per_mm / (0.5 * view.height().max(1.0) as f64);
        [
            sx as f32,
            sy as f32,
            (-self.center_mm[0] * sx) as f32,
            (-self.center_mm[1] * sy) as f32,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screen_and_world_round_trip_and_zoom_keeps_anchor() {
        let view = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(400.0, 300.0));
        let mut cam = Camera::fit([-12.0, -12.0], [12.0, 12.0], view);
        let p = [3.0, -2.0];
        let s = cam.to_screen(p, view);
        let back = cam.to_world_mm(s, view);
        assert!((back[0] - p[0]).abs() < 1e-4 && (back[1] - p[1]).abs() < 1e-4);
        assert!(cam.to_screen([0.0, 1.0], view).y < cam.to_screen([0.0, 0.0], view).y);
        cam.zoom_about(3.0, s, view);
        let s2 = cam.to_screen(p, view);
        assert!((s2 - s).length() < 1e-2);
        // NDC of the view centre is 0, of the right edge 1.
        let t = cam.ndc_transform(view);
        let right = cam.to_world_mm(Pos2::new(view.right(), view.center().y), view);
        assert!((right[0] as f32 * t[0] + t[2] - 1.0).abs() < 1e-4);
    }
}
