//! Structured meshes for tests, examples and benchmarks: rectangles
//! (unit square, channel), discs and annuli built from concentric rings.
//!
//! These are deliberately simple and exactly reproducible; the general
//! mesher (CDT of the eye) lives in [`crate::mesh`].

use nalgebra::Point2;

use crate::mesh::{BoundaryEdge, BoundaryInfo, RegionInfo, RegionKind, TriMesh};

/// Rectangle `[0, lx] × [0, ly]` with `nx × ny` cells, each split along
/// alternating diagonals. Boundaries: `bottom`, `right`, `top`, `left`.
/// `region_of(centroid)` picks the region index of each triangle.
pub fn rectangle(
    nx: usize,
    ny: usize,
    lx: f64,
    ly: f64,
    regions: Vec<RegionInfo>,
    region_of: impl Fn([f64; 2]) -> usize,
) -> TriMesh {
    let nx = nx.max(1);
    let ny = ny.max(1);
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            nodes.push(Point2::new(
                lx * i as f64 / nx as f64,
                ly * j as f64 / ny as f64,
            ));
        }
    }
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    let mut boundary_edges = Vec::new();
    for i in 0..nx {
        boundary_edges.push(BoundaryEdge {
            nodes: [id(i, 0), id(i + 1, 0)],
            boundary: 0,
        });
        boundary_edges.push(BoundaryEdge {
            nodes: [id(i + 1, ny), id(i, ny)],
            boundary: 2,
        });
    }
    for j in 0..ny {
        boundary_edges.push(BoundaryEdge {
            nodes: [id(nx, j), id(nx, j + 1)],
            boundary: 1,
        });
        boundary_edges.push(BoundaryEdge {
            nodes: [id(0, j + 1), id(0, j)],
            boundary: 3,
        });
    }
    finish(
        nodes,
        triangles,
        regions,
        region_of,
        boundary_edges,
        &["bottom", "right", "top", "left"],
    )
}

/// Unit square of one fluid region `fluid`.
pub fn unit_square(n: usize) -> TriMesh {
    rectangle(
        n,
        n,
        1.0,
        1.0,
        vec![region("fluid", RegionKind::Fluid)],
        |_| 0,
    )
}

/// Convenience constructor for a [`RegionInfo`].
pub fn region(name: &str, kind: RegionKind) -> RegionInfo {
    RegionInfo {
        name: name.to_string(),
        kind,
    }
}

/// Disc of radius `radius_m` centred at the origin from `n_rings` rings;
/// ring `k` has radius `radius_m · s(k / n_rings)` and `6k` nodes, where the
/// radial stretching `s(ξ) = ξ + grading · ξ (1 − ξ) ... ` clusters rings
/// near the wall for `grading > 0` (0 = uniform). Boundary: `wall`.
pub fn disc(radius_m: f64, n_rings: usize, grading: f64, kind: RegionKind) -> TriMesh {
    let n = n_rings.max(1);
    let g = grading.clamp(0.0, 0.9);
    let radii: Vec<f64> = (1..=n)
        .map(|k| {
            let xi = k as f64 / n as f64;
            radius_m * (xi + g * xi * (1.0 - xi))
        })
        .collect();
    let counts: Vec<usize> = (1..=n).map(|k| 6 * k).collect();
    rings(&radii, &counts, true, vec![region("disc", kind)], &["wall"])
}

/// [`disc`] with several regions chosen by `region_of(centroid)`.
pub fn disc_with_regions(
    radius_m: f64,
    n_rings: usize,
    grading: f64,
    regions: Vec<RegionInfo>,
    region_of: impl Fn([f64; 2]) -> usize,
) -> TriMesh {
    let mut m = disc(radius_m, n_rings, grading, RegionKind::Fluid);
    m.regions = regions;
    m.triangle_region = m
        .triangles
        .iter()
        .map(|t| {
            let c = t.iter().fold([0.0, 0.0], |acc, &v| {
                [acc[0] + m.nodes[v].x / 3.0, acc[1] + m.nodes[v].y / 3.0]
            });
            region_of(c)
        })
        .collect();
    m
}

/// Annulus `r_in ≤ r ≤ r_out` with `n_r` layers and `n_theta` nodes per ring.
/// Boundaries: `inner`, `outer`.
pub fn annulus(r_in_m: f64, r_out_m: f64, n_r: usize, n_theta: usize, kind: RegionKind) -> TriMesh {
    let n_r = n_r.max(1);
    let radii: Vec<f64> = (0..=n_r)
        .map(|k| r_in_m + (r_out_m - r_in_m) * k as f64 / n_r as f64)
        .collect();
    let counts = vec![n_theta.max(3); n_r + 1];
    rings(
        &radii,
        &counts,
        false,
        vec![region("annulus", kind)],
        &["inner", "outer"],
    )
}

/// Concentric rings; `radii[k]` has `counts[k]` nodes starting at angle 0.
/// With `centre`, a node at the origin is added inside the first ring.
fn rings(
    radii: &[f64],
    counts: &[usize],
    centre: bool,
    regions: Vec<RegionInfo>,
    names: &[&str],
) -> TriMesh {
    let mut nodes = Vec::new();
    let mut ring_ids: Vec<Vec<usize>> = Vec::new();
    if centre {
        nodes.push(Point2::new(0.0, 0.0));
        ring_ids.push(vec![0]);
    }
    for (&r, &m) in radii.iter().zip(counts) {
        let ids: Vec<usize> = (0..m)
            .map(|j| {
                let a = std::f64::consts::TAU * j as f64 / m as f64;
                nodes.push(Point2::new(r * a.cos(), r * a.sin()));
                nodes.len() - 1
            })
            .collect();
        ring_ids.push(ids);
    }
    let mut triangles = Vec::new();
    for w in ring_ids.windows(2) {
        zip_rings(&w[0], &w[1], &mut triangles);
    }
    let mut boundary_edges = Vec::new();
    let outer = ring_ids.last().expect("at least one ring");
    let nb = names.len();
    for j in 0..outer.len() {
        boundary_edges.push(BoundaryEdge {
            nodes: [outer[j], outer[(j + 1) % outer.len()]],
            boundary: nb - 1,
        });
    }
    if !centre && nb > 1 {
        let inner = &ring_ids[0];
        for j in 0..inner.len() {
            boundary_edges.push(BoundaryEdge {
                nodes: [inner[(j + 1) % inner.len()], inner[j]],
                boundary: 0,
            });
        }
    }
    finish(nodes, triangles, regions, |_| 0, boundary_edges, names)
}

/// Triangulates the band between two closed rings whose first nodes are at angle 0.
fn zip_rings(inner: &[usize], outer: &[usize], tris: &mut Vec<[usize; 3]>) {
    let (m, big_m) = (inner.len(), outer.len());
    let ang = |k: usize, n: usize| k as f64 / n as f64;
    let (mut i, mut j) = (0usize, 0usize);
    while j < big_m || (i < m && m > 1) {
        let next_outer = ang(j + 1, big_m);
        let next_inner = ang(i + 1, m);
        if j < big_m && (i >= m || m == 1 || next_outer <= next_inner) {
            tris.push([inner[i % m], outer[j % big_m], outer[(j + 1) % big_m]]);
            j += 1;
        } else {
            tris.push([inner[i % m], outer[j % big_m], inner[(i + 1) % m]]);
            i += 1;
        }
    }
}

fn finish(
    nodes: Vec<Point2<f64>>,
    triangles: Vec<[usize; 3]>,
    regions: Vec<RegionInfo>,
    region_of: impl Fn([f64; 2]) -> usize,
    boundary_edges: Vec<BoundaryEdge>,
    names: &[&str],
) -> TriMesh {
    let triangle_region = triangles
        .iter()
        .map(|t| {
            let c = t.iter().fold([0.0, 0.0], |acc, &v| {
                [acc[0] + nodes[v].x / 3.0, acc[1] + nodes[v].y / 3.0]
            });
            region_of(c)
        })
        .collect();
    TriMesh {
        nodes,
        triangles,
        triangle_region,
        regions,
        boundary_edges,
        boundaries: names
            .iter()
            .map(|n| BoundaryInfo {
                name: n.to_string(),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total_area(m: &TriMesh) -> f64 {
        (0..m.triangles.len()).map(|t| m.triangle_area_m2(t)).sum()
    }

    #[test]
    fn meshes_are_ccw_and_have_the_right_area() {
        let sq = unit_square(7);
        assert!((0..sq.triangles.len()).all(|t| sq.triangle_area_m2(t) > 0.0));
        assert!((total_area(&sq) - 1.0).abs() < 1e-12);
        let d = disc(2.0, 10, 0.5, RegionKind::Fluid);
        assert!((0..d.triangles.len()).all(|t| d.triangle_area_m2(t) > 0.0));
        // inscribed polygon area → π R² from below
        let a = total_area(&d);
        assert!(
            a < std::f64::consts::PI * 4.0 && a > 0.99 * std::f64::consts::PI * 4.0,
            "{a}"
        );
        let an = annulus(1.0, 2.0, 4, 64, RegionKind::Solid);
        assert!((0..an.triangles.len()).all(|t| an.triangle_area_m2(t) > 0.0));
        assert_eq!(an.boundary_edges.len(), 128);
    }
}
