//! Mesh tests on the built-in eye: conformity of every interface, exact
//! region areas, no inverted or degenerate triangles, quality, zonule
//! resolution, both presets; bad geometry and cancellation.

use super::*;
use crate::geometry::{EyeGeometry, RegionId};
use crate::progress::Progress;
use crate::scene::{MeshPreset, Scene};
use std::collections::HashMap;
use std::sync::OnceLock;

fn mesh_of(preset: MeshPreset) -> &'static TriMesh {
    static COARSE: OnceLock<TriMesh> = OnceLock::new();
    static PAPER: OnceLock<TriMesh> = OnceLock::new();
    let cell = match preset {
        MeshPreset::Coarse => &COARSE,
        MeshPreset::Paper => &PAPER,
    };
    cell.get_or_init(|| {
        generate_eye_mesh(&Scene::porcine_default(), preset, &Progress::none())
            .expect("default eye meshes")
    })
}

/// Smallest angle (degrees) at which two boundary curves meet inside a region:
/// no triangle in that corner can have a larger smallest angle, so it bounds
/// the mesh's minimum quality by `angle / 60°`.
fn smallest_input_angle_deg(preset: MeshPreset) -> f64 {
    let (g, domain, _) = eye_domain(&Scene::porcine_default(), preset).unwrap();
    let mut min = 180.0f64;
    for r in &g.regions {
        for lp in &r.loops {
            let nodes = domain.loop_nodes(lp);
            let k = nodes.len();
            for i in 0..k {
                if nodes[i] >= g.points.len() {
                    continue; // only key points, where curves meet
                }
                let p = domain.points[nodes[i]];
                let a = domain.points[nodes[(i + k - 1) % k]] - p;
                let b = domain.points[nodes[(i + 1) % k]] - p;
                // Interior angle of a counter-clockwise polygon at p.
                let mut angle = b.perp(&a).atan2(b.dot(&a)).to_degrees();
                if angle < 0.0 {
                    angle += 360.0;
                }
                min = min.min(angle);
            }
        }
    }
    min
}

fn check_areas(preset: MeshPreset) {
    let mesh = mesh_of(preset);
    let (g, domain, _) = eye_domain(&Scene::porcine_default(), preset).unwrap();
    let polygon = domain.region_areas_m2(&g);
    let exact = g.region_areas_m2();
    let s = stats(mesh);
    for (name, area) in &polygon {
        let got = s.regions[name].area_m2;
        assert!(
            ((got - area) / area).abs() < 1e-9,
            "{name}: mesh {got:e} vs polygons {area:e}"
        );
        // The polygons approximate the exact curves to second order in h
        // (coarse: 0.6 mm chords on the outer sclera cost 0.4 % of its area).
        let tol = match preset {
            MeshPreset::Coarse => 1e-2,
            MeshPreset::Paper => 5e-3,
        };
        let rel = ((area - exact[name]) / exact[name]).abs();
        assert!(rel < tol, "{name}: polygon vs exact {rel:e}");
    }
}

/// Every edge between triangles of different regions, and every outer edge,
/// is a tagged boundary edge whose curve separates exactly those two regions;
/// every tagged edge of an interface has one triangle of each side.
fn check_interfaces(preset: MeshPreset) {
    let mesh = mesh_of(preset);
    let g = EyeGeometry::from_scene(&Scene::porcine_default()).unwrap();
    let mut edge_tris: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            edge_tris.entry((u.min(v), u.max(v))).or_default().push(t);
        }
    }
    let tagged: HashMap<(usize, usize), usize> = mesh
        .boundary_edges
        .iter()
        .map(|e| {
            (
                (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1])),
                e.boundary,
            )
        })
        .collect();
    assert_eq!(
        tagged.len(),
        mesh.boundary_edges.len(),
        "an edge is tagged twice"
    );
    for (edge, tris) in &edge_tris {
        let regions: Vec<&str> = tris
            .iter()
            .map(|&t| mesh.regions[mesh.triangle_region[t]].name.as_str())
            .collect();
        let interface = tris.len() == 1 || regions[0] != regions[1];
        if interface {
            assert!(
                tagged.contains_key(edge),
                "untagged interface edge {edge:?} {regions:?}"
            );
        }
    }
    // Expected region pairs per boundary name, from the geometry's curves.
    type SidePairs<'a> = Vec<(Option<&'a str>, Option<&'a str>)>;
    let mut expected: HashMap<String, SidePairs> = HashMap::new();
    for c in &g.curves {
        let name = super::eye::boundary_name_for_test(&g, c.sides);
        let pair = (
            c.sides[0].map(RegionId::name),
            c.sides[1].map(RegionId::name),
        );
        expected.entry(name).or_default().push(pair);
    }
    for e in &mesh.boundary_edges {
        let key = (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1]));
        let tris = &edge_tris[&key];
        let mut names: Vec<Option<&str>> = tris
            .iter()
            .map(|&t| Some(mesh.regions[mesh.triangle_region[t]].name.as_str()))
            .collect();
        if names.len() == 1 {
            names.push(None);
        }
        assert_eq!(names.len(), 2, "edge {key:?} has {} triangles", tris.len());
        let name = &mesh.boundaries[e.boundary].name;
        let ok = expected[name]
            .iter()
            .any(|&(a, b)| (names[0] == a && names[1] == b) || (names[0] == b && names[1] == a));
        assert!(ok, "edge {key:?} tagged {name} separates {names:?}");
        assert_ne!(names[0], names[1], "tagged edge {key:?} inside one region");
    }
}

/// Point location over zonule triangles: the triangle containing each station
/// of a band's centreline must not span the whole band thickness, so each
/// cross-section meets at least two elements.
fn check_zonule_resolution(preset: MeshPreset) {
    let mesh = mesh_of(preset);
    let g = EyeGeometry::from_scene(&Scene::porcine_default()).unwrap();
    let t = g.zonule_thickness_m;
    for id in [
        RegionId::ZonuleAnterior,
        RegionId::ZonuleEquatorial,
        RegionId::ZonulePosterior,
    ] {
        let r = mesh.region_index(id.name()).unwrap();
        let tris: Vec<usize> = (0..mesh.triangles.len())
            .filter(|&k| mesh.triangle_region[k] == r)
            .collect();
        // Band edges: the two zonule curves bordering the band on one side of the eye.
        for c in g.curves.iter().filter(|c| {
            c.sides.contains(&Some(id))
                && matches!(c.shape, crate::geometry::CurveShape::Segment { .. })
                && c.sides.iter().any(|s| s.is_some_and(|s| s.is_fluid()))
        }) {
            let (a, b) = (g.points[c.start], g.points[c.end]);
            let dir = (b - a).normalize();
            let normal = nalgebra::Vector2::new(-dir.y, dir.x);
            // Which side is the band? Probe half a thickness away.
            let len = (b - a).norm();
            for k in 2..18 {
                let base = a + (b - a) * (k as f64 / 20.0);
                for sign in [-1.0, 1.0] {
                    let p = base + normal * (sign * 0.5 * t);
                    let Some(&tri) = tris.iter().find(|&&q| {
                        let [x, y, z] = mesh.triangles[q].map(|i| mesh.nodes[i]);
                        let s1 = (y - x).perp(&(p - x));
                        let s2 = (z - y).perp(&(p - y));
                        let s3 = (x - z).perp(&(p - z));
                        s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0
                    }) else {
                        continue;
                    };
                    let offsets = mesh.triangles[tri].map(|i| (mesh.nodes[i] - a).dot(&normal));
                    let extent = offsets.iter().cloned().fold(f64::MIN, f64::max)
                        - offsets.iter().cloned().fold(f64::MAX, f64::min);
                    assert!(
                        extent < 0.999 * t,
                        "{}: a triangle spans the whole band ({extent:e} m) at {:.2} of {len:e}",
                        id.name(),
                        k as f64 / 20.0
                    );
                }
            }
        }
    }
}

#[test]
fn coarse_mesh_is_valid_conforming_and_exact() {
    let mesh = mesh_of(MeshPreset::Coarse);
    mesh.validate().unwrap();
    let s = stats(mesh);
    eprintln!(
        "coarse: {} elements, {} nodes, quality min {:.3} mean {:.3}",
        s.elements, s.nodes, s.quality_min, s.quality_mean
    );
    assert!(s.elements > 2_000 && s.elements < 20_000, "{}", s.elements);
    // The minimum is set by the sharpest corner of the geometry (the anterior
    // zonule meets the ciliary face at ≈ 10°).
    let bound = (smallest_input_angle_deg(MeshPreset::Coarse) / 60.0).min(1.0);
    assert!(
        s.quality_min >= 0.9 * bound,
        "{} vs corner bound {bound}",
        s.quality_min
    );
    assert!(s.quality_mean > 0.75, "{}", s.quality_mean);
    for (name, r) in &s.regions {
        assert!(r.elements > 0, "{name} has no elements");
    }
    check_areas(MeshPreset::Coarse);
    check_interfaces(MeshPreset::Coarse);
    check_zonule_resolution(MeshPreset::Coarse);
}

#[test]
fn paper_mesh_matches_the_study() {
    let mesh = mesh_of(MeshPreset::Paper);
    mesh.validate().unwrap();
    let s = stats(mesh);
    eprintln!(
        "paper: {} elements, {} nodes, quality min {:.3} mean {:.3}",
        s.elements, s.nodes, s.quality_min, s.quality_mean
    );
    assert!(s.elements > 40_000 && s.elements < 56_000, "{}", s.elements);
    assert!(s.quality_mean >= 0.82, "{}", s.quality_mean);
    let bound = (smallest_input_angle_deg(MeshPreset::Paper) / 60.0).min(1.0);
    assert!(
        s.quality_min >= 0.9 * bound,
        "{} vs corner bound {bound}",
        s.quality_min
    );
    // Everything away from those few corners is well shaped.
    let q = quality::element_quality(mesh);
    let poor = q.iter().filter(|&&x| x < 0.4).count();
    assert!(poor * 200 < q.len(), "{poor} elements below 0.4");
    check_areas(MeshPreset::Paper);
    check_interfaces(MeshPreset::Paper);
    check_zonule_resolution(MeshPreset::Paper);
}

#[test]
fn boundaries_have_the_documented_names() {
    let mesh = mesh_of(MeshPreset::Coarse);
    let names: Vec<&str> = mesh.boundaries.iter().map(|b| b.name.as_str()).collect();
    for want in [
        "cornea_exterior",
        "sclera_exterior",
        "sclera_wall",
        "cornea|aqueous",
        "lens|aqueous",
        "lens|vitreous",
        "lens|petit_canal",
        "ciliary_body|aqueous",
        "ciliary_body|vitreous",
        "lens|zonule_anterior",
        "zonule_equatorial|petit_canal",
        "zonule_posterior|vitreous",
    ] {
        assert!(
            names.contains(&want),
            "missing boundary {want} in {names:?}"
        );
    }
    // Probe C is a node.
    let g = EyeGeometry::from_scene(&Scene::porcine_default()).unwrap();
    for p in [g.probes.a, g.probes.b, g.probes.c, g.probes.d, g.probes.e] {
        assert!(mesh.nodes.iter().any(|n| (n - p).norm() < 1e-15), "{p:?}");
    }
}

#[test]
fn bad_geometry_is_refused_and_work_can_be_cancelled() {
    let mut s = Scene::porcine_default();
    s.geometry.zonule_span = s.geometry.zonule_span.with_si(2.9e-3);
    match generate_eye_mesh(&s, MeshPreset::Coarse, &Progress::none()) {
        Err(MeshError::Geometry(e)) => assert_eq!(e.field, "geometry.zonule_span"),
        other => panic!("expected a geometry error, got {other:?}"),
    }
    let flag = std::sync::atomic::AtomicBool::new(true);
    let sink = |_: f64, _: &str| {};
    let p = Progress::new(&sink, Some(&flag));
    assert!(matches!(
        generate_eye_mesh(&Scene::porcine_default(), MeshPreset::Coarse, &p),
        Err(MeshError::Cancelled(_))
    ));
}

#[test]
fn validate_catches_broken_meshes() {
    let mut m = mesh_of(MeshPreset::Coarse).clone();
    m.triangles[0].swap(1, 2);
    assert!(matches!(m.validate(), Err(MeshError::Invalid(_))));
    let mut m = mesh_of(MeshPreset::Coarse).clone();
    m.boundary_edges.clear();
    assert!(
        m.validate()
            .unwrap_err()
            .to_string()
            .contains("no boundary tag")
    );
    let mut m = mesh_of(MeshPreset::Coarse).clone();
    m.triangle_region.pop();
    assert!(m.validate().is_err());
}
