//! Polyline approximation of the eye's curves: the boundary the mesher meshes.
//!
//! Each curve is sampled so that the spacing between consecutive points
//! follows a size function `h(p)`: the number of pieces is the rounded
//! integral `∫ ds / h`, and points sit at equal increments of that integral.
//! Every point lies on the exact curve (to rounding); key points are shared
//! by all curves meeting there, so neighbouring regions share their boundary.

use super::segment_grid::{GridSegment, SegmentGrid};
use super::{EyeGeometry, LoopPiece};
use nalgebra::Point2;
use std::collections::BTreeMap;

/// The eye's regions as polygons over one shared set of boundary points.
#[derive(Clone, Debug)]
pub struct PolygonalDomain {
    /// Key points of the geometry first (same indices), then curve interiors.
    pub points: Vec<Point2<f64>>,
    /// Point indices along each curve, from its start to its end key point.
    pub curve_nodes: Vec<Vec<usize>>,
    /// Curve of each segment of [`Self::segments`].
    pub segment_curve: Vec<usize>,
}

impl PolygonalDomain {
    pub(crate) fn new(g: &EyeGeometry, size_m: &dyn Fn(Point2<f64>) -> f64) -> PolygonalDomain {
        let mut points = g.points.clone();
        let mut curve_nodes = Vec::with_capacity(g.curves.len());
        let mut segment_curve = Vec::new();
        for (ci, c) in g.curves.iter().enumerate() {
            let (t0, t1) = c.shape.t_range();
            let length = c.shape.length_m();
            // Estimate the smallest target size along the curve to choose the table resolution.
            let mut h_min = f64::INFINITY;
            for i in 0..=64 {
                h_min = h_min.min(size_m(c.shape.point(t0 + (t1 - t0) * i as f64 / 64.0)));
            }
            let m = ((4.0 * length / h_min).ceil() as usize).clamp(16, 200_000);
            // Table of parameter and cumulative ∫ ds / h.
            let mut ts = Vec::with_capacity(m + 1);
            let mut cum = Vec::with_capacity(m + 1);
            let mut prev_p = c.shape.point(t0);
            let mut prev_h = size_m(prev_p);
            ts.push(t0);
            cum.push(0.0);
            for i in 1..=m {
                let t = t0 + (t1 - t0) * i as f64 / m as f64;
                let p = c.shape.point(t);
                let h = size_m(p);
                let ds = (p - prev_p).norm();
                cum.push(cum[i - 1] + ds * 0.5 * (1.0 / prev_h + 1.0 / h));
                ts.push(t);
                prev_p = p;
                prev_h = h;
            }
            let total = cum[m];
            let n = (total.round() as usize).max(1);
            let mut nodes = Vec::with_capacity(n + 1);
            nodes.push(c.start);
            let mut k = 0;
            for j in 1..n {
                let target = total * j as f64 / n as f64;
                while cum[k + 1] < target {
                    k += 1;
                }
                let f = (target - cum[k]) / (cum[k + 1] - cum[k]);
                let t = ts[k] + f * (ts[k + 1] - ts[k]);
                points.push(c.shape.point(t));
                nodes.push(points.len() - 1);
            }
            nodes.push(c.end);
            segment_curve.extend(std::iter::repeat_n(ci, n));
            curve_nodes.push(nodes);
        }
        PolygonalDomain {
            points,
            curve_nodes,
            segment_curve,
        }
    }

    /// All boundary segments as node pairs, curve by curve, start to end.
    pub fn segments(&self) -> Vec<[usize; 2]> {
        self.curve_nodes
            .iter()
            .flat_map(|nodes| nodes.windows(2).map(|w| [w[0], w[1]]))
            .collect()
    }

    /// Node indices of one region loop, counter-clockwise, without repeating the first.
    pub fn loop_nodes(&self, pieces: &[LoopPiece]) -> Vec<usize> {
        let mut out = Vec::new();
        for p in pieces {
            let nodes = &self.curve_nodes[p.curve];
            let walk: Vec<usize> = if p.reversed {
                nodes.iter().rev().copied().collect()
            } else {
                nodes.clone()
            };
            out.extend_from_slice(&walk[..walk.len() - 1]);
        }
        out
    }

    /// Area of every region's polygon (m²), by name (shoelace formula).
    pub fn region_areas_m2(&self, g: &EyeGeometry) -> BTreeMap<String, f64> {
        let mut out = BTreeMap::new();
        for r in &g.regions {
            let mut area = 0.0;
            for lp in &r.loops {
                let nodes = self.loop_nodes(lp);
                for (i, &a) in nodes.iter().enumerate() {
                    let b = nodes[(i + 1) % nodes.len()];
                    let (pa, pb) = (self.points[a], self.points[b]);
                    area += 0.5 * (pa.x * pb.y - pa.y * pb.x);
                }
            }
            *out.entry(r.id.name().to_string()).or_insert(0.0) += area;
        }
        out
    }

    /// Segments in a bucket grid, each with the regions on its left and right
    /// (indices into `g.regions`).
    pub fn segment_grid(&self, g: &EyeGeometry, cell_m: f64) -> SegmentGrid {
        let mut left = vec![None; g.curves.len()];
        let mut right = vec![None; g.curves.len()];
        for (ri, r) in g.regions.iter().enumerate() {
            for p in r.loops.iter().flatten() {
                if p.reversed {
                    right[p.curve] = Some(ri);
                } else {
                    left[p.curve] = Some(ri);
                }
            }
        }
        let mut segs = Vec::new();
        for (ci, nodes) in self.curve_nodes.iter().enumerate() {
            for w in nodes.windows(2) {
                segs.push(GridSegment {
                    a: self.points[w[0]],
                    b: self.points[w[1]],
                    ids: [w[0], w[1]],
                    left: left[ci],
                    right: right[ci],
                });
            }
        }
        SegmentGrid::new(segs, cell_m)
    }
}
