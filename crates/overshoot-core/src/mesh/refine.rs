//! Size-driven Delaunay refinement and smoothing over a tagged planar
//! straight-line graph (PSLG), on top of spade's constrained Delaunay
//! triangulation.
//!
//! 1. Triangulate the boundary points with the boundary segments as constraints.
//! 2. Refinement (Chew/Ruppert style, with our own size field): a triangle is
//!    *too big* when its circumradius exceeds `β·h(centroid)` and *skinny*
//!    when its radius-to-shortest-edge ratio exceeds 1 (min angle < 30°) while
//!    its shortest edge is still above `0.3·h`. Its circumcentre is inserted if
//!    it lies inside the domain and at least `γ·h` from every boundary segment
//!    (so boundary segments are never split: the boundary stays exactly the
//!    geometry's polylines, and region areas stay exact).
//! 3. Smoothing: each free node moves towards the area-weighted mean of the
//!    circumcentres of its triangles (optimal Delaunay triangulation, Chen
//!    2004), a move is kept only if every triangle around the node stays
//!    counter-clockwise with a minimum of quality; the Delaunay triangulation
//!    is rebuilt after each sweep.
//!
//! Regions: triangles are grouped by flood fill across unconstrained edges and
//! each group is labelled by locating one of its centroids.

use crate::progress::Progress;
use nalgebra::Point2;
use spade::handles::{FixedFaceHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, Triangulation};
use std::collections::VecDeque;

use super::MeshError;

/// Face data: 0 unknown, `r + 1` inside region `r`, `u16::MAX` outside the domain.
type Cdt = ConstrainedDelaunayTriangulation<spade::Point2<f64>, (), (), u16>;
const OUTSIDE: u16 = u16::MAX;

/// What the refiner needs to know about the domain.
pub struct Pslg<'a> {
    /// Boundary points (never moved).
    pub points: Vec<Point2<f64>>,
    /// Boundary segments (constraints), as point index pairs.
    pub segments: Vec<[usize; 2]>,
    /// Extra fixed nodes inside regions (e.g. probe points).
    pub fixed_interior: Vec<Point2<f64>>,
    /// Region at a point, `None` outside the domain.
    pub locate: &'a (dyn Fn(Point2<f64>) -> Option<usize> + Sync),
    /// Distance from a point to the nearest boundary segment (searched up to the given radius).
    pub boundary_distance: &'a (dyn Fn(Point2<f64>, f64) -> f64 + Sync),
    /// Target element size.
    pub size: &'a (dyn Fn(Point2<f64>) -> f64 + Sync),
}

/// Knobs of the refinement; see the module doc.
#[derive(Clone, Copy, Debug)]
pub struct RefineParams {
    /// Circumradius limit in units of `h` (an equilateral triangle of edge `h` has 0.577).
    pub beta: f64,
    /// Minimum distance of an inserted point from the boundary, in units of `h`.
    pub gamma: f64,
    /// Smoothing sweeps (each followed by a Delaunay rebuild).
    pub smoothing_sweeps: usize,
    /// Stop inserting after this many points (safety cap).
    pub max_points: usize,
}

/// A triangulation: nodes, counter-clockwise triangles and their region.
pub struct Triangulated {
    pub nodes: Vec<Point2<f64>>,
    pub triangles: Vec<[usize; 3]>,
    pub regions: Vec<usize>,
}

fn sp(p: Point2<f64>) -> spade::Point2<f64> {
    spade::Point2::new(p.x, p.y)
}

fn np(p: spade::Point2<f64>) -> Point2<f64> {
    Point2::new(p.x, p.y)
}

fn build_cdt(nodes: &[Point2<f64>], segments: &[[usize; 2]]) -> Result<Cdt, MeshError> {
    let vertices: Vec<_> = nodes.iter().map(|&p| sp(p)).collect();
    let cdt = Cdt::bulk_load_cdt(vertices, segments.to_vec())
        .map_err(|e| MeshError::Triangulation(format!("{e:?}")))?;
    if cdt.num_vertices() != nodes.len() {
        return Err(MeshError::Triangulation(format!(
            "{} of {} nodes coincide with others",
            nodes.len() - cdt.num_vertices(),
            nodes.len()
        )));
    }
    Ok(cdt)
}

/// Circumcentre and circumradius of a triangle.
fn circumcircle(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> (Point2<f64>, f64) {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * ab.perp(&ac);
    let (l1, l2) = (ab.norm_squared(), ac.norm_squared());
    let ux = (ac.y * l1 - ab.y * l2) / d;
    let uy = (ab.x * l2 - ac.x * l1) / d;
    let center = Point2::new(a.x + ux, a.y + uy);
    (center, (ux * ux + uy * uy).sqrt())
}

/// Refine, smooth and label: the whole pipeline of this module.
pub fn triangulate(
    pslg: &Pslg,
    params: RefineParams,
    progress: &Progress,
) -> Result<Triangulated, MeshError> {
    let mut nodes = pslg.points.clone();
    nodes.extend_from_slice(&pslg.fixed_interior);
    let n_fixed = nodes.len();
    let mut cdt = build_cdt(&nodes, &pslg.segments)?;
    progress.report(0.05, "mesh: refining");
    refine(&mut cdt, pslg, params, progress)?;
    let mut nodes: Vec<Point2<f64>> = cdt.vertices().map(|v| np(v.position())).collect();
    for sweep in 0..params.smoothing_sweeps {
        progress.check()?;
        progress.report(
            0.6 + 0.35 * sweep as f64 / params.smoothing_sweeps.max(1) as f64,
            "mesh: smoothing",
        );
        let tri = label(&mut cdt, pslg)?;
        smooth(&mut nodes, &tri, n_fixed, pslg);
        cdt = build_cdt(&nodes, &pslg.segments)?;
    }
    let mut out = label(&mut cdt, pslg)?;
    out.nodes = nodes;
    Ok(out)
}

fn refine(
    cdt: &mut Cdt,
    pslg: &Pslg,
    params: RefineParams,
    progress: &Progress,
) -> Result<(), MeshError> {
    // Label the initial faces by flood fill; every face created later is incident
    // to an inserted vertex, which lies strictly inside the region it was located in.
    label(cdt, pslg)?;
    let mut queue: VecDeque<FixedFaceHandle<InnerTag>> = cdt.fixed_inner_faces().collect();
    let mut inserted = 0usize;
    while let Some(fh) = queue.pop_front() {
        if fh.index() >= cdt.num_all_faces() {
            continue;
        }
        let face = cdt.face(fh);
        let [a, b, c] = face.positions().map(np);
        let centroid = Point2::from((a.coords + b.coords + c.coords) / 3.0);
        let mut tag = *face.data();
        if tag == 0 {
            tag = (pslg.locate)(centroid).map_or(OUTSIDE, |r| r as u16 + 1);
            *cdt.face_data_mut(fh) = tag;
        }
        if tag == OUTSIDE {
            continue;
        }
        let face = cdt.face(fh);
        let h = (pslg.size)(centroid);
        let (cc, r) = circumcircle(a, b, c);
        let shortest = (b - a).norm().min((c - b).norm()).min((a - c).norm());
        let too_big = r > params.beta * h;
        let skinny = r > shortest && shortest > 0.6 * h;
        if !(too_big || skinny) || !cc.x.is_finite() {
            continue;
        }
        let h_cc = (pslg.size)(cc);
        if (pslg.boundary_distance)(cc, params.gamma * h_cc) < params.gamma * h_cc {
            continue;
        }
        let Some(region) = (pslg.locate)(cc) else {
            continue;
        };
        let hint = face.vertices()[0].fix();
        let v = cdt
            .insert_with_hint(sp(cc), hint)
            .map_err(|e| MeshError::Triangulation(format!("{e:?}")))?;
        inserted += 1;
        let star: Vec<FixedFaceHandle<InnerTag>> = cdt
            .vertex(v)
            .out_edges()
            .filter_map(|e| e.face().as_inner().map(|f| f.fix()))
            .collect();
        for &f in &star {
            *cdt.face_data_mut(f) = region as u16 + 1;
        }
        queue.extend(star);
        if inserted.is_multiple_of(2048) {
            progress.check()?;
            progress.report(
                0.05 + 0.55 * (inserted as f64 / params.max_points as f64).min(1.0),
                "mesh: refining",
            );
        }
        if inserted >= params.max_points {
            break;
        }
    }
    Ok(())
}

/// Face region by flood fill across unconstrained edges (one location per group).
fn face_regions(cdt: &Cdt, pslg: &Pslg) -> Vec<Option<Option<usize>>> {
    let n_faces = cdt.num_all_faces();
    let mut region: Vec<Option<Option<usize>>> = vec![None; n_faces];
    let mut stack = Vec::new();
    for start in cdt.fixed_inner_faces() {
        if region[start.index()].is_some() {
            continue;
        }
        let face = cdt.face(start);
        let [a, b, c] = face.positions().map(np);
        let label = (pslg.locate)(Point2::from((a.coords + b.coords + c.coords) / 3.0));
        region[start.index()] = Some(label);
        stack.push(start);
        while let Some(f) = stack.pop() {
            for e in cdt.face(f).adjacent_edges() {
                if cdt.is_constraint_edge(e.as_undirected().fix()) {
                    continue;
                }
                if let Some(nb) = e.rev().face().as_inner() {
                    let k = nb.fix().index();
                    if region[k].is_none() {
                        region[k] = Some(label);
                        stack.push(nb.fix());
                    }
                }
            }
        }
    }
    region
}

/// Triangles of the CDT that lie inside the domain, with their region
/// (also stored as face data).
fn label(cdt: &mut Cdt, pslg: &Pslg) -> Result<Triangulated, MeshError> {
    let region = face_regions(cdt, pslg);
    for f in cdt.fixed_inner_faces().collect::<Vec<_>>() {
        *cdt.face_data_mut(f) = match region[f.index()] {
            Some(Some(r)) => r as u16 + 1,
            _ => OUTSIDE,
        };
    }
    let mut triangles = Vec::with_capacity(cdt.num_inner_faces());
    let mut regions = Vec::with_capacity(cdt.num_inner_faces());
    for f in cdt.inner_faces() {
        if let Some(Some(r)) = region[f.fix().index()] {
            triangles.push(f.vertices().map(|v| v.fix().index()));
            regions.push(r);
        }
    }
    Ok(Triangulated {
        nodes: Vec::new(),
        triangles,
        regions,
    })
}

/// One Gauss–Seidel sweep of ODT smoothing over the free nodes (index ≥ `n_fixed`).
fn smooth(nodes: &mut [Point2<f64>], tri: &Triangulated, n_fixed: usize, pslg: &Pslg) {
    let n = nodes.len();
    // Node → incident triangles (CSR).
    let mut count = vec![0usize; n + 1];
    for t in &tri.triangles {
        for &v in t {
            count[v + 1] += 1;
        }
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut incident = vec![0usize; count[n]];
    for (k, t) in tri.triangles.iter().enumerate() {
        for &v in t {
            incident[fill[v]] = k;
            fill[v] += 1;
        }
    }
    // Size at each triangle's centroid, once per sweep.
    let tri_h: Vec<f64> = tri
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nodes[i]);
            (pslg.size)(Point2::from((a.coords + b.coords + c.coords) / 3.0))
        })
        .collect();
    let quality_floor = |a: Point2<f64>, b: Point2<f64>, c: Point2<f64>| {
        let area2 = (b - a).perp(&(c - a));
        let l2 = (b - a).norm_squared() + (c - b).norm_squared() + (a - c).norm_squared();
        // Normalised so an equilateral triangle gives 1.
        2.0 * 3f64.sqrt() * area2 / l2
    };
    for v in n_fixed..n {
        let star = &incident[count[v]..count[v + 1]];
        if star.is_empty() {
            continue;
        }
        let mut sum = nalgebra::Vector2::zeros();
        let mut weight = 0.0;
        for &k in star {
            let [a, b, c] = tri.triangles[k].map(|i| nodes[i]);
            let area = 0.5 * (b - a).perp(&(c - a));
            let (cc, _) = circumcircle(a, b, c);
            if !cc.x.is_finite() || area <= 0.0 {
                continue;
            }
            let w = area / (tri_h[k] * tri_h[k]);
            sum += cc.coords * w;
            weight += w;
        }
        if weight <= 0.0 {
            continue;
        }
        let old = nodes[v];
        let target = Point2::from(sum / weight);
        let worst_before = star
            .iter()
            .map(|&k| {
                let [a, b, c] = tri.triangles[k].map(|i| nodes[i]);
                quality_floor(a, b, c)
            })
            .fold(f64::INFINITY, f64::min);
        let mut step = 1.0;
        for _ in 0..3 {
            let candidate = old + (target - old) * step;
            nodes[v] = candidate;
            let worst_after = star
                .iter()
                .map(|&k| {
                    let [a, b, c] = tri.triangles[k].map(|i| nodes[i]);
                    quality_floor(a, b, c)
                })
                .fold(f64::INFINITY, f64::min);
            if worst_after > 0.05 && worst_after >= 0.7 * worst_before {
                break;
            }
            nodes[v] = old;
            step *= 0.5;
        }
    }
}
