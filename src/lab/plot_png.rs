//! "Save plots as PNG": the lab's time axis (every plot under the
//! scrubber) as a PNG file. The window is captured by egui's
//! `ViewportCommand::Screenshot`; the capture arrives in a callback, is
//! cropped to the plots' rectangle, encoded and written atomically
//! (`atomic_io::write_atomic`) on a thread of its own, so the UI thread
//! does none of it. SVG export is not offered yet.

use overshoot_core::atomic_io::write_atomic;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// The outcome of the last export, shown under the button.
pub type ExportMessage = Arc<Mutex<Option<Result<String, String>>>>;

/// `image` cropped to `rect` (points) and encoded as PNG.
pub fn crop_png(
    image: &egui::ColorImage,
    rect: egui::Rect,
    pixels_per_point: f32,
) -> Result<Vec<u8>, String> {
    let full = egui::Rect::from_min_size(
        egui::Pos2::ZERO,
        egui::vec2(image.width() as f32, image.height() as f32) / pixels_per_point,
    );
    let rect = rect.intersect(full);
    if rect.width() < 1.0 || rect.height() < 1.0 {
        return Err("the plots are not on screen".into());
    }
    let part = image.region(&rect, Some(pixels_per_point));
    let [w, h] = part.size;
    let rgba: Vec<u8> = part.pixels.iter().flat_map(|c| c.to_array()).collect();
    let buffer = image::RgbaImage::from_raw(w as u32, h as u32, rgba)
        .ok_or("the capture has an unexpected size")?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    buffer
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| format!("PNG encoding: {e}"))?;
    Ok(bytes.into_inner())
}

/// Ask for a capture of the window; the plots in `rect` go to `path`.
pub fn request(ctx: &egui::Context, rect: egui::Rect, path: PathBuf, message: ExportMessage) {
    let pixels_per_point = ctx.pixels_per_point();
    let repaint = ctx.clone();
    if let Ok(mut m) = message.lock() {
        *m = None;
    }
    let callback = egui::ScreenshotCallback::new(move |image: Arc<egui::ColorImage>| {
        let spawned = std::thread::Builder::new()
            .name("plot-png".into())
            .spawn(move || {
                let outcome = crop_png(&image, rect, pixels_per_point).and_then(|png| {
                    write_atomic(&path, &png)
                        .map(|_| format!("wrote {}", path.display()))
                        .map_err(|e| e.to_string())
                });
                if let Ok(mut m) = message.lock() {
                    *m = Some(outcome);
                }
                repaint.request_repaint();
            });
        if let Err(e) = spawned {
            eprintln!("overshoot: cannot start the PNG export thread: {e}");
        }
    });
    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(callback));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crop_is_the_rectangle_in_pixels() {
        let image = egui::ColorImage::filled([200, 100], egui::Color32::RED);
        let png = crop_png(
            &image,
            egui::Rect::from_min_size(egui::pos2(10.0, 5.0), egui::vec2(40.0, 20.0)),
            2.0,
        )
        .unwrap();
        let back = image::load_from_memory(&png).unwrap();
        assert_eq!((back.width(), back.height()), (80, 40));
        let off = egui::Rect::from_min_size(egui::pos2(500.0, 500.0), egui::vec2(10.0, 10.0));
        assert!(crop_png(&image, off, 1.0).is_err());
    }
}
