//! MSH 4.1 tests on hand-written files in the layout Gmsh writes.

use super::*;
use crate::mesh::stats;
use std::path::Path;

/// Two unit squares side by side: "water" (left) and "steel" (right), with an
/// "interface" curve between them carrying one parametric node, "walls" around.
/// The right square's triangles are written clockwise on purpose.
const TWO_SQUARES: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
4
1 10 "walls"
1 11 "interface"
2 1 "water"
2 2 "steel"
$EndPhysicalNames
$Entities
6 7 2 0
1 0 0 0 0
2 1 0 0 0
3 2 0 0 0
4 0 1 0 0
5 1 1 0 0
6 2 1 0 0
1 0 0 0 1 0 0 1 10 2 1 -2
2 1 0 0 2 0 0 1 10 2 2 -3
3 2 0 0 2 1 0 1 10 2 3 -6
4 1 1 0 2 1 0 1 10 2 6 -5
5 0 1 0 1 1 0 1 10 2 5 -4
6 0 0 0 0 1 0 1 10 2 4 -1
7 1 0 0 1 1 0 1 11 2 2 -5
1 0 0 0 1 1 0 1 1 4 1 7 5 6
2 1 0 0 2 1 0 1 2 4 2 3 4 -7
$EndEntities
$Nodes
9 9 1 9
0 1 0 1
1
0 0 0
0 2 0 1
2
1 0 0
0 3 0 1
3
2 0 0
0 4 0 1
4
0 1 0
0 5 0 1
5
1 1 0
0 6 0 1
6
2 1 0
1 7 1 1
9
1 0.5 0 0.5
2 1 0 1
7
0.5 0.5 0
2 2 0 1
8
1.5 0.5 0
$EndNodes
$Elements
6 15 1 15
1 1 1 1
1 1 2
1 2 1 1
2 2 3
1 7 1 2
3 2 9
4 9 5
1 3 1 1
5 3 6
2 1 2 5
6 1 2 7
7 2 9 7
8 9 5 7
9 5 4 7
10 4 1 7
2 2 2 5
11 2 8 3
12 3 8 6
13 6 8 5
14 5 8 9
15 9 8 2
$EndElements
"#;

fn parse(text: &str) -> Result<TriMesh, MeshError> {
    read_msh_str(text, Path::new("test.msh"))
}

#[test]
fn reads_physical_groups_parametric_nodes_and_orientation() {
    let m = parse(TWO_SQUARES).unwrap();
    assert_eq!(m.nodes.len(), 9);
    assert_eq!(m.triangles.len(), 10);
    let names: Vec<_> = m
        .regions
        .iter()
        .map(|r| (r.name.as_str(), r.kind))
        .collect();
    assert_eq!(
        names,
        [("water", RegionKind::Fluid), ("steel", RegionKind::Solid)]
    );
    let s = stats(&m);
    assert!((s.regions["water"].area_m2 - 1.0).abs() < 1e-15);
    assert!((s.regions["steel"].area_m2 - 1.0).abs() < 1e-15);
    for t in 0..m.triangles.len() {
        assert!(
            m.triangle_area_m2(t) > 0.0,
            "triangle {t} not turned counter-clockwise"
        );
    }
    let b: Vec<_> = m.boundaries.iter().map(|b| b.name.as_str()).collect();
    assert!(b.contains(&"walls") && b.contains(&"interface"));
    let iface = m.boundary_index("interface").unwrap();
    assert_eq!(
        m.boundary_edges
            .iter()
            .filter(|e| e.boundary == iface)
            .count(),
        2
    );
    // Edges the file did not tag (top-left/right, left, ...) are tagged `boundary`.
    let walls = m.boundary_index("walls").unwrap();
    let untagged = m
        .boundary_index("boundary")
        .map(|i| m.boundary_edges.iter().filter(|e| e.boundary == i).count());
    assert_eq!(
        m.boundary_edges
            .iter()
            .filter(|e| e.boundary == walls)
            .count(),
        3
    );
    assert_eq!(untagged, Some(3));
    m.validate().unwrap();
}

#[test]
fn second_order_elements_keep_their_corners() {
    let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 6 1 6\n2 1 0 6\n1\n2\n3\n4\n5\n6\n\
                0 0 0\n1 0 0\n0 1 0\n0.5 0 0\n0.5 0.5 0\n0 0.5 0\n$EndNodes\n$Elements\n2 2 1 2\n\
                2 1 9 1\n1 1 2 3 4 5 6\n1 1 8 1\n2 1 2 4\n$EndElements\n";
    let m = parse(text).unwrap();
    // No physical groups: named after the entity; mid-side nodes dropped.
    assert_eq!(m.regions[0].name, "entity_1");
    assert_eq!(m.nodes.len(), 3);
    assert_eq!(m.triangles.len(), 1);
    assert!((m.triangle_area_m2(0) - 0.5).abs() < 1e-15);
}

#[test]
fn malformed_files_name_the_line() {
    let line_of = |e: MeshError| match e {
        MeshError::Gmsh { line, message, .. } => (line, message),
        other => panic!("expected a Gmsh error, got {other}"),
    };
    let bad_number = TWO_SQUARES.replace("1.5 0.5 0", "1.5 x 0");
    let (line, msg) = line_of(parse(&bad_number).unwrap_err());
    let expected = bad_number.lines().position(|l| l == "1.5 x 0").unwrap() + 1;
    assert_eq!(line, expected, "{msg}");
    assert!(msg.contains("'x'"), "{msg}");

    let (line, msg) = line_of(parse(&TWO_SQUARES.replace("4.1 0 8", "2.2 0 8")).unwrap_err());
    assert_eq!(line, 2);
    assert!(msg.contains("4.1"), "{msg}");
    let (_, msg) = line_of(parse(&TWO_SQUARES.replace("4.1 0 8", "4.1 1 8")).unwrap_err());
    assert!(msg.contains("binary"), "{msg}");

    let quads = TWO_SQUARES.replace("2 1 2 5\n", "2 1 3 5\n");
    let (line, msg) = line_of(parse(&quads).unwrap_err());
    assert_eq!(
        line,
        quads.lines().position(|l| l == "2 1 3 5").unwrap() + 1
    );
    assert!(msg.contains("element type 3"), "{msg}");

    let missing_node = TWO_SQUARES.replace("15 9 8 2", "15 9 8 42");
    let (line, msg) = line_of(parse(&missing_node).unwrap_err());
    assert_eq!(
        line,
        missing_node.lines().position(|l| l == "15 9 8 42").unwrap() + 1
    );
    assert!(msg.contains("node 42"), "{msg}");

    let truncated = &TWO_SQUARES[..TWO_SQUARES.find("$EndNodes").unwrap()];
    let (_, msg) = line_of(parse(truncated).unwrap_err());
    assert!(
        msg.contains("end of file") || msg.contains("$EndNodes"),
        "{msg}"
    );

    let (line, _) = line_of(parse("hello\n").unwrap_err());
    assert_eq!(line, 1);
}

#[test]
fn region_kinds_follow_the_naming_rule() {
    assert_eq!(region_kind_from_name("Vitreous humour"), RegionKind::Fluid);
    assert_eq!(region_kind_from_name("petit_canal"), RegionKind::Fluid);
    assert_eq!(region_kind_from_name("rigid_frame"), RegionKind::Rigid);
    assert_eq!(region_kind_from_name("sclera"), RegionKind::Rigid);
    assert_eq!(region_kind_from_name("lens"), RegionKind::Solid);
}

#[test]
fn eye_mesh_round_trips_through_msh() {
    let scene = crate::scene::Scene::porcine_default();
    let mesh = crate::mesh::generate_eye_mesh(
        &scene,
        crate::scene::MeshPreset::Coarse,
        &crate::progress::Progress::none(),
    )
    .unwrap();
    let text = write_msh_string(&mesh);
    let back = parse(&text).unwrap();
    assert_eq!(back.nodes, mesh.nodes);
    assert_eq!(back.regions, mesh.regions);
    let names = |m: &TriMesh| {
        m.boundaries
            .iter()
            .map(|b| b.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&back), names(&mesh));
    assert_eq!(back.boundary_edges.len(), mesh.boundary_edges.len());
    // Same triangles per region (the writer groups them by region).
    let mut a: Vec<_> = mesh.triangles.iter().zip(&mesh.triangle_region).collect();
    let mut b: Vec<_> = back.triangles.iter().zip(&back.triangle_region).collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
}

/// Files written by Gmsh 4.15 itself (`fixtures/make_ring.py`): a fluid disc
/// inside a solid ring, first and second order.
#[test]
fn reads_files_written_by_gmsh() {
    for (text, name) in [
        (include_str!("fixtures/ring_gmsh4.msh"), "order 1"),
        (include_str!("fixtures/ring_gmsh4_order2.msh"), "order 2"),
    ] {
        let m = parse(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        m.validate().unwrap();
        let s = stats(&m);
        let disc = s.regions["Vitreous humour"].area_m2;
        let ring = s.regions["rubber"].area_m2;
        let pi = std::f64::consts::PI;
        // Polygonal approximations of the circles (about 12 chords on the disc
        // at mesh size 0.25): a little less than exact.
        assert!(
            disc < 0.25 * pi && disc > 0.95 * 0.25 * pi,
            "{name}: {disc}"
        );
        assert!(
            ((disc + ring) / pi - 1.0).abs() < 0.03,
            "{name}: {}",
            disc + ring
        );
        let kinds: Vec<_> = m.regions.iter().map(|r| r.kind).collect();
        assert!(kinds.contains(&RegionKind::Fluid) && kinds.contains(&RegionKind::Solid));
        let b: Vec<_> = m.boundaries.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(b, ["outside", "interface"], "{name}");
        // Every node is a triangle corner (second-order mid-side nodes dropped).
        let mut used = vec![false; m.nodes.len()];
        m.triangles.iter().flatten().for_each(|&i| used[i] = true);
        assert!(used.iter().all(|&u| u), "{name}");
    }
}
