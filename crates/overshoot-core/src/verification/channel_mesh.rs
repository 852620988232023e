//! Mesh of the Turek–Hron channel (cylinder + flag) by constrained Delaunay
//! refinement (spade): the outline is sampled with a fine spacing on the
//! cylinder and flag and a coarser one on the channel walls; Ruppert/Chew
//! refinement with a 25° angle bound grades the mesh between them, capped
//! by a maximum area in the far field. Triangles are classified by their
//! centroid: inside the circle → dropped (rigid cylinder), inside the flag
//! rectangle → `bar` (solid or dropped), else `fluid`.
//!
//! Boundaries: `inlet` (x = 0), `outlet` (x = L), `walls` (y = 0, H),
//! `cylinder` (the circle, including the flag's clamped end), `bar` (the
//! flag surface facing the fluid).

use std::collections::HashMap;

use nalgebra::Point2;
use spade::{AngleLimit, ConstrainedDelaunayTriangulation, RefinementParameters, Triangulation};

use crate::fem::test_meshes::region;
use crate::mesh::{BoundaryEdge, BoundaryInfo, RegionKind, TriMesh};

/// Geometry of the Turek–Hron benchmark (m).
pub const LENGTH_M: f64 = 2.5;
pub const HEIGHT_M: f64 = 0.41;
pub const CENTRE_M: [f64; 2] = [0.2, 0.2];
pub const RADIUS_M: f64 = 0.05;
pub const BAR_END_X_M: f64 = 0.6;
pub const BAR_HALF_THICKNESS_M: f64 = 0.01;

/// Mesh resolution: spacing on cylinder/bar, on the channel walls, and far-field area cap.
#[derive(Clone, Copy, Debug)]
pub struct ChannelResolution {
    pub h_body_m: f64,
    pub h_wall_m: f64,
    pub max_area_m2: f64,
}

impl ChannelResolution {
    /// The resolution used by the CFD tests: 1.5 mm on body, 15 mm on walls
    /// (measured: CFD1 drag 14.296, lift 1.1192 with 49k unknowns).
    pub fn cfd() -> Self {
        Self {
            h_body_m: 0.0015,
            h_wall_m: 0.015,
            max_area_m2: 2e-4,
        }
    }

    /// A resolution level: 0 coarse, 1 medium, 2 fine, ...
    pub fn level(k: u32) -> Self {
        let f = 0.5f64.powi(k as i32);
        Self {
            h_body_m: 0.006 * f,
            h_wall_m: 0.03 * f,
            max_area_m2: 8e-4 * f * f,
        }
    }
}

fn sample_segment(a: [f64; 2], b: [f64; 2], h: f64, out: &mut Vec<[f64; 2]>) {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let n = (len / h).ceil().max(1.0) as usize;
    for k in 0..n {
        let s = k as f64 / n as f64;
        out.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
    }
}

fn sample_arc(from: f64, to: f64, h: f64, out: &mut Vec<[f64; 2]>) {
    let n = ((to - from).abs() * RADIUS_M / h).ceil().max(1.0) as usize;
    for k in 0..n {
        let a = from + (to - from) * k as f64 / n as f64;
        out.push([
            CENTRE_M[0] + RADIUS_M * a.cos(),
            CENTRE_M[1] + RADIUS_M * a.sin(),
        ]);
    }
}

/// Builds the mesh; with `with_bar` the flag is a solid region `bar`, else a hole.
pub fn channel_mesh(res: ChannelResolution, with_bar: bool) -> Result<TriMesh, String> {
    let mut cdt = ConstrainedDelaunayTriangulation::<spade::Point2<f64>>::new();
    let add_loop = |pts: &[[f64; 2]],
                    cdt: &mut ConstrainedDelaunayTriangulation<spade::Point2<f64>>|
     -> Result<(), String> {
        let hs: Vec<_> = pts
            .iter()
            .map(|p| {
                cdt.insert(spade::Point2::new(p[0], p[1]))
                    .map_err(|e| format!("{e:?}"))
            })
            .collect::<Result<_, _>>()?;
        for k in 0..hs.len() {
            cdt.add_constraint(hs[k], hs[(k + 1) % hs.len()]);
        }
        Ok(())
    };
    let mut outer = Vec::new();
    let (l, h) = (LENGTH_M, HEIGHT_M);
    sample_segment([0.0, 0.0], [l, 0.0], res.h_wall_m, &mut outer);
    sample_segment([l, 0.0], [l, h], res.h_wall_m, &mut outer);
    sample_segment([l, h], [0.0, h], res.h_wall_m, &mut outer);
    sample_segment([0.0, h], [0.0, 0.0], res.h_wall_m, &mut outer);
    add_loop(&outer, &mut cdt)?;
    let th0 = (BAR_HALF_THICKNESS_M / RADIUS_M).asin();
    let xa = CENTRE_M[0] + RADIUS_M * th0.cos();
    let (yb, yt) = (
        CENTRE_M[1] - BAR_HALF_THICKNESS_M,
        CENTRE_M[1] + BAR_HALF_THICKNESS_M,
    );
    let mut obstacle = Vec::new();
    sample_arc(
        th0,
        std::f64::consts::TAU - th0,
        res.h_body_m,
        &mut obstacle,
    );
    sample_segment([xa, yb], [BAR_END_X_M, yb], res.h_body_m, &mut obstacle);
    sample_segment(
        [BAR_END_X_M, yb],
        [BAR_END_X_M, yt],
        res.h_body_m,
        &mut obstacle,
    );
    sample_segment([BAR_END_X_M, yt], [xa, yt], res.h_body_m, &mut obstacle);
    add_loop(&obstacle, &mut cdt)?;
    // clamped end of the bar: the circle arc inside the bar
    let mut arc = Vec::new();
    sample_arc(-th0, th0, res.h_body_m, &mut arc);
    arc.push([xa, yt]);
    let hs: Vec<_> = arc
        .iter()
        .map(|p| {
            cdt.insert(spade::Point2::new(p[0], p[1]))
                .map_err(|e| format!("{e:?}"))
        })
        .collect::<Result<_, _>>()?;
    for w in hs.windows(2) {
        cdt.add_constraint(w[0], w[1]);
    }
    cdt.refine(
        RefinementParameters::<f64>::new()
            .with_angle_limit(AngleLimit::from_deg(25.0))
            .with_max_allowed_area(res.max_area_m2)
            .with_max_additional_vertices(400_000),
    );
    let mut nodes: Vec<Point2<f64>> = cdt
        .vertices()
        .map(|v| Point2::new(v.position().x, v.position().y))
        .collect();
    // Steiner points inserted on circle chords: move them onto the circle
    for p in &mut nodes {
        let (dx, dy) = (p.x - CENTRE_M[0], p.y - CENTRE_M[1]);
        let r = (dx * dx + dy * dy).sqrt();
        if (r - RADIUS_M).abs() < 0.01 * RADIUS_M && r > 0.0 {
            p.x = CENTRE_M[0] + dx * RADIUS_M / r;
            p.y = CENTRE_M[1] + dy * RADIUS_M / r;
        }
    }
    let in_circle = |c: [f64; 2]| (c[0] - CENTRE_M[0]).hypot(c[1] - CENTRE_M[1]) < RADIUS_M;
    let in_bar = |c: [f64; 2]| c[0] > CENTRE_M[0] && c[0] < BAR_END_X_M && c[1] > yb && c[1] < yt;
    let mut triangles = Vec::new();
    let mut triangle_region = Vec::new();
    for f in cdt.inner_faces() {
        let v = f.vertices().map(|x| x.fix().index());
        let c = [
            (nodes[v[0]].x + nodes[v[1]].x + nodes[v[2]].x) / 3.0,
            (nodes[v[0]].y + nodes[v[1]].y + nodes[v[2]].y) / 3.0,
        ];
        if in_circle(c) {
            continue;
        }
        let reg = if in_bar(c) {
            if !with_bar {
                continue;
            }
            1
        } else {
            0
        };
        let (a, b, cc) = (nodes[v[0]], nodes[v[1]], nodes[v[2]]);
        let area = (b - a).perp(&(cc - a));
        triangles.push(if area > 0.0 { v } else { [v[0], v[2], v[1]] });
        triangle_region.push(reg);
    }
    // boundary and interface edges
    let mut count: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
            let e = count.entry((a.min(b), a.max(b))).or_insert((0, t));
            e.0 += 1;
            if triangle_region[e.1] != triangle_region[t] {
                e.0 = 99; // interface
            }
        }
    }
    let mut boundary_edges = Vec::new();
    let eps = 1e-9;
    let mut keys: Vec<_> = count
        .into_iter()
        .filter(|(_, (c, _))| *c == 1 || *c >= 99)
        .collect();
    keys.sort_unstable();
    for ((a, b), _) in keys {
        let m = [
            (nodes[a].x + nodes[b].x) / 2.0,
            (nodes[a].y + nodes[b].y) / 2.0,
        ];
        let on_circle =
            |p: Point2<f64>| ((p.x - CENTRE_M[0]).hypot(p.y - CENTRE_M[1]) - RADIUS_M).abs() < 1e-9;
        let tag = if m[0] < eps {
            0
        } else if m[0] > l - eps {
            1
        } else if m[1] < eps || m[1] > h - eps {
            2
        } else if on_circle(nodes[a]) && on_circle(nodes[b]) {
            3
        } else {
            4
        };
        boundary_edges.push(BoundaryEdge {
            nodes: [a, b],
            boundary: tag,
        });
    }
    let mut regions = vec![region("fluid", RegionKind::Fluid)];
    if with_bar {
        regions.push(region("bar", RegionKind::Solid));
    }
    // drop unused vertices (cylinder interior)
    let mut used = vec![usize::MAX; nodes.len()];
    let mut new_nodes = Vec::new();
    for tri in &triangles {
        for &v in tri {
            if used[v] == usize::MAX {
                used[v] = new_nodes.len();
                new_nodes.push(nodes[v]);
            }
        }
    }
    for tri in &mut triangles {
        *tri = tri.map(|v| used[v]);
    }
    for e in &mut boundary_edges {
        e.nodes = e.nodes.map(|v| used[v]);
    }
    Ok(TriMesh {
        nodes: new_nodes,
        triangles,
        triangle_region,
        regions,
        boundary_edges,
        boundaries: ["inlet", "outlet", "walls", "cylinder", "bar"]
            .iter()
            .map(|n| BoundaryInfo {
                name: n.to_string(),
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_mesh_has_the_right_area_and_tags() {
        let m = channel_mesh(ChannelResolution::level(0), true).unwrap();
        let area: f64 = (0..m.triangles.len()).map(|t| m.triangle_area_m2(t)).sum();
        let exact = LENGTH_M * HEIGHT_M - std::f64::consts::PI * RADIUS_M * RADIUS_M;
        assert!((area - exact).abs() < 1e-4 * exact, "{area} vs {exact}");
        assert!((0..m.triangles.len()).all(|t| m.triangle_area_m2(t) > 0.0));
        for b in 0..5 {
            assert!(
                m.boundary_edges.iter().any(|e| e.boundary == b),
                "boundary {b} empty"
            );
        }
        let bar_area: f64 = (0..m.triangles.len())
            .filter(|&t| m.triangle_region[t] == 1)
            .map(|t| m.triangle_area_m2(t))
            .sum();
        // flag 0.35 × 0.02 m measured from the circle (its clamped end is the arc)
        assert!((bar_area - 0.35 * 0.02).abs() < 3e-5, "bar area {bar_area}");
    }
}
