//! `overshoot-cli optics <scene>`: the optical prescription derived from a
//! scene, in mm, for checking in Zemax/OpticStudio or other software.

use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::optics::paraxial::paraxial_image;
use overshoot_core::optics::{Prescription, PurkinjeImage};
use overshoot_core::scene::Scene;
use serde_json::json;
use std::path::PathBuf;

#[derive(Args)]
pub struct OpticsArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Print `text` and a newline to stdout; a closed pipe (`… | head`) ends the
/// output quietly instead of panicking like `println!`.
pub fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

pub fn load_prescription(path: &std::path::Path) -> Result<(Scene, Prescription)> {
    let scene = Scene::load(path)?;
    let rx = Prescription::from_scene(&scene)
        .with_context(|| format!("building the optical model of {}", path.display()))?;
    Ok((scene, rx))
}

pub fn prescription_json(rx: &Prescription) -> serde_json::Value {
    let mm = |m: f64| m * 1e3;
    let surfaces: Vec<_> = rx
        .surfaces
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let next = rx
                .surfaces
                .get(i + 1)
                .map(|n| mm(s.vertex_y_m - n.vertex_y_m));
            json!({
                "surface": s.id,
                "vertex_y_mm": mm(s.vertex_y_m),
                "radius_mm": mm(s.radius_m),
                "conic": s.conic,
                "semi_diameter_mm": mm(s.semi_diameter_m),
                "index_front": s.index_front,
                "index_back": s.index_back,
                "thickness_to_next_mm": next,
            })
        })
        .collect();
    let paraxial: Vec<_> = PurkinjeImage::ALL
        .iter()
        .map(|&i| {
            let p = paraxial_image(rx, i);
            json!({
                "image": i,
                "spot_per_led_height": 1.0 / p.spot_gain,
                "image_depth_behind_apex_mm": mm(p.image_depth_m),
            })
        })
        .collect();
    json!({
        "conventions": "eye frame: origin scleral centre, +y optical axis towards the camera, +x camera right, z up; light travels -y into the eye; radius > 0 when the centre of curvature lies deeper in the eye (Zemax sign for light entering the eye); sag t(r) = c r^2/(1+sqrt(1-(1+k)c^2 r^2)) measured into the eye",
        "wavelength_nm": rx.wavelength_m * 1e9,
        "surfaces": surfaces,
        "indices": {
            "air": rx.index_air, "cornea": rx.index_cornea, "aqueous": rx.index_aqueous,
            "lens": rx.index_lens, "vitreous": rx.index_vitreous,
        },
        "cornea_apex_y_mm": mm(rx.cornea_apex_y_m),
        "point_d_y_mm": mm(rx.point_d_y_m),
        "point_e_y_mm": mm(rx.point_e_y_m),
        "lens_equator_y_mm": mm(rx.lens_equator_y_m),
        "tilt_pivot": { "name": rx.pivot.name, "y_mm": mm(rx.pivot.y_m) },
        "rotation_center_mm": [mm(rx.rotation_center_m[0]), mm(rx.rotation_center_m[1])],
        "led_plane_y_mm": mm(rx.led_plane_y_m),
        "leds_mm": rx.leds_m.iter().map(|p| [mm(p[0]), mm(p[1]), mm(p[2])]).collect::<Vec<_>>(),
        "camera": {
            "telecentric_axis": "+y (world)",
            "magnification": rx.magnification,
            "pixel_at_eye_um": rx.pixel_at_eye_m() * 1e6,
        },
        "paraxial": paraxial,
    })
}

pub fn run(args: OpticsArgs) -> Result<()> {
    let (_, rx) = load_prescription(&args.scene)?;
    if args.json {
        emit(&serde_json::to_string_pretty(&prescription_json(&rx))?)?;
        return Ok(());
    }
    println!(
        "Prescription of {} (eye frame, mm; light enters along -y)",
        args.scene.display()
    );
    println!(
        "{:<18} {:>10} {:>10} {:>9} {:>8} {:>8} {:>8}",
        "surface", "vertex_y", "radius", "conic", "semi_d", "n_front", "n_back"
    );
    for s in &rx.surfaces {
        println!(
            "{:<18} {:>10.5} {:>10.5} {:>9.5} {:>8.3} {:>8.4} {:>8.4}",
            format!("{:?}", s.id),
            s.vertex_y_m * 1e3,
            s.radius_m * 1e3,
            s.conic,
            s.semi_diameter_m * 1e3,
            s.index_front,
            s.index_back
        );
    }
    println!(
        "D {:.5} mm, E {:.5} mm, equator {:.5} mm, pivot {} at {:.5} mm, LED plane {:.3} mm",
        rx.point_d_y_m * 1e3,
        rx.point_e_y_m * 1e3,
        rx.lens_equator_y_m * 1e3,
        rx.pivot.name,
        rx.pivot.y_m * 1e3,
        rx.led_plane_y_m * 1e3
    );
    for i in PurkinjeImage::ALL {
        let p = paraxial_image(&rx, i);
        println!(
            "paraxial {i:?}: spot = {:.6} x LED height, virtual image {:.4} mm behind the apex",
            1.0 / p.spot_gain,
            p.image_depth_m * 1e3
        );
    }
    Ok(())
}
