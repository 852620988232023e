//! Writes the seed corpora of the fuzz targets into `fuzz/seeds/<target>/`
//! from the project's own fixtures and writers (the bundled scene and
//! cases, the Gmsh fixtures, the MRAW and TIFF writers, the synthetic
//! recording's sidecar and first frame). Ignored in the normal suite;
//! `scripts/fuzz.sh` runs it when a seed folder is missing:
//!
//! ```text
//! cargo test -p overshoot-core --test fuzz_seeds -- --ignored
//! ```
//!
//! Two-file inputs (MRAW + header, sidecar + frame) use the layout of
//! `fuzz/src/container.rs`, compiled in here.

#[path = "../../../fuzz/src/container.rs"]
#[allow(dead_code)]
mod container;

use overshoot_core::fem::test_meshes;
use overshoot_core::imaging::frame::Frame;
use overshoot_core::imaging::mraw::{HeaderKind, MrawWriter};
use overshoot_core::imaging::tiff_stack::write_tiff_stack;
use overshoot_core::mesh::RegionKind;
use overshoot_core::mesh::gmsh::write_msh_string;
use overshoot_core::scene::Scene;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Writes `bytes` as seed `name` of `target`.
fn seed(target: &str, name: &str, bytes: &[u8]) {
    let dir = repo().join("fuzz/seeds").join(target);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn read(rel: &str) -> Vec<u8> {
    std::fs::read(repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// A small test frame with a gradient (values up to `max`).
fn frame(index: usize, w: u32, h: u32, max: u16) -> Frame {
    let n = (w * h) as usize;
    let values: Vec<u16> = (0..n)
        .map(|i| ((i * 37 + index * 11) % (max as usize + 1)) as u16)
        .collect();
    if max <= 255 {
        Frame::from_u8(index, w, h, values.iter().map(|&v| v as u8).collect()).unwrap()
    } else {
        Frame::from_u16(index, w, h, 16, values).unwrap()
    }
}

fn scene_seeds() {
    let text = read("scenes/porcine_ex_vivo_2024.toml");
    seed("scene_toml", "porcine_ex_vivo_2024.toml", &text);
    let saved = Scene::porcine_default().to_toml();
    seed("scene_toml", "porcine_saved.toml", saved.as_bytes());
}

fn case_seeds() {
    let dir = repo().join("scenes/benchmarks");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    for p in names {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&p).unwrap();
        seed("case_toml", &name, text.as_bytes());
        // A small-mesh twin of each case, so the fuzzer's inputs get built.
        let small: String = text
            .lines()
            .map(|l| {
                let key = l.split('=').next().unwrap_or("").trim();
                match key {
                    "rings" => "rings = 6".to_string(),
                    "cells_x" => "cells_x = 8".to_string(),
                    "cells_y" => "cells_y = 4".to_string(),
                    "body_spacing" => "body_spacing = \"0.02 m\"".to_string(),
                    "wall_spacing" => "wall_spacing = \"0.05 m\"".to_string(),
                    "max_cell_area" => "max_cell_area = \"2e-3 m^2\"".to_string(),
                    _ => l.to_string(),
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        seed("case_toml", &format!("small_{name}"), small.as_bytes());
    }
}

fn gmsh_seeds() {
    for f in ["ring_gmsh4.msh", "ring_gmsh4_order2.msh"] {
        seed(
            "gmsh_msh",
            f,
            &read(&format!("crates/overshoot-core/src/mesh/gmsh/fixtures/{f}")),
        );
    }
    let regions = vec![
        test_meshes::region("lens", RegionKind::Solid),
        test_meshes::region("aqueous", RegionKind::Fluid),
    ];
    let mesh = test_meshes::rectangle(4, 3, 2.0, 1.0, regions, |c| usize::from(c[0] > 1.0));
    seed(
        "gmsh_msh",
        "rectangle_two_regions.msh",
        write_msh_string(&mesh).as_bytes(),
    );
}

fn mraw_seeds() {
    let tmp = std::env::temp_dir().join(format!("overshoot-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for (bits, max) in [(8u8, 255u16), (12, 4095), (16, 65535)] {
        for (kind, selector, ext) in [(HeaderKind::Cih, 0u8, "cih"), (HeaderKind::Cihx, 1, "cihx")]
        {
            let stem = tmp.join(format!("rec{bits}_{ext}"));
            let mut w = MrawWriter::create(&stem, 8, 4, bits, 640.0, kind)
                .unwrap()
                .with_start_frame(-2);
            for i in 0..3 {
                w.write_frame(&frame(i, 8, 4, max)).unwrap();
            }
            let (mraw, header) = w.finish().unwrap();
            let (h, m) = (
                std::fs::read(&header).unwrap(),
                std::fs::read(&mraw).unwrap(),
            );
            let name = format!("{bits}bit_{ext}");
            let header_target = if selector == 1 {
                "cihx_xml"
            } else {
                "cih_text"
            };
            seed(header_target, &format!("{name}.{ext}"), &h);
            seed("mraw", &name, &container::join(selector, &h, &m));
            // Truncated inside the last frame.
            seed(
                "mraw",
                &format!("{name}_truncated"),
                &container::join(selector, &h, &m[..m.len() - 5]),
            );
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

fn photron_cih_seed() {
    let cih = "#Camera Information Header\nDate : 2016/4/21\nCamera Type : FASTCAM Mini UX50\n\
               Record Rate(fps) : 640\nTotal Frame : 12\nStart Frame : -20\nImage Width : 896\n\
               Image Height : 368\nColor Type : Mono\nColor Bit : 16\nFile Format : MRaw\n\
               EffectiveBit Depth : 12\nEffectiveBit Side : Lower\n\nEND\n";
    seed("cih_text", "photron_mini_ux50.cih", cih.as_bytes());
}

fn tiff_seeds() {
    let tmp = std::env::temp_dir().join(format!("overshoot-seeds-tif-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for (name, max) in [("stack8.tif", 255u16), ("stack16.tif", 4095)] {
        let p = tmp.join(name);
        let frames: Vec<Frame> = (0..3).map(|i| frame(i, 8, 4, max)).collect();
        write_tiff_stack(&p, &frames).unwrap();
        seed("tiff_stack", name, &std::fs::read(&p).unwrap());
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

fn folder_seeds() {
    let json = read("assets/synthetic_porcine/recording/overshoot-video.json");
    let mut sel_json = vec![1u8];
    sel_json.extend_from_slice(&json);
    seed("folder_sidecar", "synthetic_porcine.json", &sel_json);
    let toml =
        b"\0fps = 640.0\npixel_pitch_um = 10.0\nmagnification = 0.5\nsignificant_bits = 12\n";
    seed("folder_sidecar", "bits12.toml", toml);
    let with_bits = br#"{"fps": 640, "significant_bits": 10, "synthetic": false}"#;
    let mut sel = vec![1u8];
    sel.extend_from_slice(with_bits);
    seed("folder_sidecar", "bits10.json", &sel);

    // Frames: the bundled recording's first PNG, and small PNG / TIFF / BMP.
    let png = read("assets/synthetic_porcine/recording/frame_00000.png");
    seed(
        "folder_frame",
        "synthetic_porcine_png",
        &container::join(0, &json, &png),
    );
    let small = image::GrayImage::from_fn(8, 4, |x, y| image::Luma([(x * 30 + y * 7) as u8]));
    let small16 = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(8, 4, |x, y| {
        image::Luma([(x * 500 + y) as u16])
    });
    for (selector, format) in [
        (0u8, image::ImageFormat::Png),
        (1, image::ImageFormat::Tiff),
        (2, image::ImageFormat::Bmp),
    ] {
        let mut bytes = std::io::Cursor::new(Vec::new());
        small.write_to(&mut bytes, format).unwrap();
        let name = format!("small8_{format:?}").to_lowercase();
        seed(
            "folder_frame",
            &name,
            &container::join(selector, b"", bytes.get_ref()),
        );
        if format != image::ImageFormat::Bmp {
            let mut bytes = std::io::Cursor::new(Vec::new());
            small16.write_to(&mut bytes, format).unwrap();
            let name = format!("small16_{format:?}").to_lowercase();
            seed(
                "folder_frame",
                &name,
                &container::join(selector, with_bits, bytes.get_ref()),
            );
        }
    }
}

fn csv_seeds() {
    // Rotation profiles: a trapezoid as θ(t) and as ω(t).
    let (mut theta, mut omega) = (
        String::from("t_s,theta_deg\n"),
        String::from("# stage\nt_s;omega_deg_s\n"),
    );
    let (mut log_w, mut log_th) = (
        String::from("t_s,omega_deg_s\n"),
        String::from("# log\nt_s,theta_deg\n"),
    );
    for i in 0..=30 {
        let t = i as f64 * 0.01;
        let w = if t < 0.1 {
            900.0 * t / 0.1
        } else if t < 0.2 {
            900.0
        } else {
            900.0 * (0.3 - t) / 0.1
        };
        let th = if t < 0.1 {
            4500.0 * t * t
        } else if t < 0.2 {
            45.0 + 900.0 * (t - 0.1)
        } else {
            135.0 + 900.0 * (t - 0.2) - 4500.0 * (t - 0.2) * (t - 0.2)
        };
        theta += &format!("{t},{th}\n");
        omega += &format!("{t};{w}\n");
        log_w += &format!("{t},{w}\n");
        log_th += &format!("{t},{th}\n");
    }
    seed("rotation_csv", "trapezoid_theta.csv", theta.as_bytes());
    seed("rotation_csv", "trapezoid_omega.csv", omega.as_bytes());
    seed("stage_log", "omega.csv", log_w.as_bytes());
    seed("stage_log", "theta.csv", log_th.as_bytes());

    // analyze-video's trace.csv: some rejected frames and frames before the stop.
    let mut trace = String::from("frame,t_s,t_from_stop_s,dx_mm,sigma_dx_mm,p1_x_mm\n");
    for i in 0..40 {
        let t = 0.07 + i as f64 / 640.0;
        let tau = if i < 3 {
            String::new()
        } else {
            format!("{}", t - 0.075)
        };
        let dx = if i % 7 == 5 {
            String::new()
        } else {
            format!("{}", 0.2 * (-(i as f64) / 9.0).exp())
        };
        let sigma = if i % 11 == 4 {
            String::new()
        } else {
            "0.004".to_string()
        };
        trace += &format!("{i},{t},{tau},{dx},{sigma},0.3\n");
    }
    seed("trace_csv", "trace.csv", trace.as_bytes());
    let motion = read("assets/synthetic_porcine/truth/clean_trace.csv");
    let head: Vec<&[u8]> = motion.split(|&b| b == b'\n').take(20).collect();
    seed("trace_csv", "clean_trace_head.csv", &head.join(&b'\n'));
    seed(
        "features_json",
        "study_table2.json",
        &read("assets/study_table2_features.json"),
    );

    for (i, spec) in [
        "zonules.youngs_modulus=10kPa..2MPa",
        "damping.points[2].value=1 Pa s..500 Pa s",
        "stop_offset_s=-5ms..5ms,nuisance",
        "lens.tilt=-4..4 deg,start=0.5 deg",
        "amp=0.1..10,linear",
    ]
    .iter()
    .enumerate()
    {
        seed("param_spec", &format!("spec{i}"), spec.as_bytes());
    }
}

#[test]
#[ignore = "writes fuzz/seeds; run by scripts/fuzz.sh"]
fn write_fuzz_seeds() {
    scene_seeds();
    case_seeds();
    gmsh_seeds();
    mraw_seeds();
    photron_cih_seed();
    tiff_seeds();
    folder_seeds();
    csv_seeds();
}
