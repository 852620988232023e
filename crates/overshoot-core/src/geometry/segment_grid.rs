//! A uniform bucket grid over straight segments: crossing checks, distance to
//! the nearest segment, and point location by a ray cast towards +x.

use nalgebra::Point2;

/// One straight segment with the ids of its end points (for "shares an end" tests)
/// and the regions on its left and right when walking from `a` to `b`.
#[derive(Clone, Copy, Debug)]
pub struct GridSegment {
    pub a: Point2<f64>,
    pub b: Point2<f64>,
    pub ids: [usize; 2],
    pub left: Option<usize>,
    pub right: Option<usize>,
}

pub struct SegmentGrid {
    pub segments: Vec<GridSegment>,
    origin: Point2<f64>,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl SegmentGrid {
    /// Bucket `segments` into square cells of about `cell` (m).
    pub fn new(segments: Vec<GridSegment>, cell: f64) -> SegmentGrid {
        let (mut lo, mut hi) = (
            Point2::new(f64::INFINITY, f64::INFINITY),
            Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for s in &segments {
            for p in [s.a, s.b] {
                lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
            }
        }
        let pad = cell;
        let origin = Point2::new(lo.x - pad, lo.y - pad);
        let nx = (((hi.x - lo.x + 2.0 * pad) / cell).ceil() as usize).clamp(1, 4096);
        let ny = (((hi.y - lo.y + 2.0 * pad) / cell).ceil() as usize).clamp(1, 4096);
        let cell =
            ((hi.x - lo.x + 2.0 * pad) / nx as f64).max((hi.y - lo.y + 2.0 * pad) / ny as f64);
        let mut grid = SegmentGrid {
            segments,
            origin,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        };
        for (i, s) in grid.segments.iter().enumerate() {
            let (c0, r0) = grid.cell_of(Point2::new(s.a.x.min(s.b.x), s.a.y.min(s.b.y)));
            let (c1, r1) = grid.cell_of(Point2::new(s.a.x.max(s.b.x), s.a.y.max(s.b.y)));
            for r in r0..=r1 {
                for c in c0..=c1 {
                    grid.cells[r * nx + c].push(i as u32);
                }
            }
        }
        grid
    }

    fn cell_of(&self, p: Point2<f64>) -> (usize, usize) {
        let c = ((p.x - self.origin.x) / self.cell).floor();
        let r = ((p.y - self.origin.y) / self.cell).floor();
        (
            (c.max(0.0) as usize).min(self.nx - 1),
            (r.max(0.0) as usize).min(self.ny - 1),
        )
    }

    /// Pairs of segments that cross or touch other than at a shared end point.
    pub fn crossings(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for cell in &self.cells {
            for (k, &i) in cell.iter().enumerate() {
                for &j in &cell[k + 1..] {
                    let (si, sj) = (&self.segments[i as usize], &self.segments[j as usize]);
                    let shared = si.ids.iter().any(|id| sj.ids.contains(id));
                    if !shared && segments_intersect(si.a, si.b, sj.a, sj.b) {
                        let pair = (i.min(j) as usize, i.max(j) as usize);
                        if !out.contains(&pair) {
                            out.push(pair);
                        }
                    }
                }
            }
        }
        out
    }

    /// Distance from `p` to the nearest segment, searched within `radius`
    /// (returns `radius` or more when nothing is closer).
    pub fn distance(&self, p: Point2<f64>, radius: f64) -> f64 {
        let (c0, r0) = self.cell_of(Point2::new(p.x - radius, p.y - radius));
        let (c1, r1) = self.cell_of(Point2::new(p.x + radius, p.y + radius));
        let mut best = f64::INFINITY;
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &i in &self.cells[r * self.nx + c] {
                    let s = &self.segments[i as usize];
                    best = best.min(point_segment_distance(p, s.a, s.b));
                }
            }
        }
        best
    }

    /// Region at `p` (by the first segment hit by a ray towards +x), `None` outside.
    pub fn locate(&self, p: Point2<f64>) -> Option<usize> {
        let (c0, r) = self.cell_of(p);
        let row = &self.cells[r * self.nx..(r + 1) * self.nx];
        let mut best: Option<(f64, usize)> = None;
        for (c, cell) in row.iter().enumerate().skip(c0) {
            for &i in cell {
                let s = &self.segments[i as usize];
                if (s.a.y > p.y) == (s.b.y > p.y) {
                    continue;
                }
                let x = s.a.x + (p.y - s.a.y) * (s.b.x - s.a.x) / (s.b.y - s.a.y);
                if x >= p.x && best.is_none_or(|(bx, _)| x < bx) {
                    best = Some((x, i as usize));
                }
            }
            let cell_right = self.origin.x + (c + 1) as f64 * self.cell;
            if best.is_some_and(|(bx, _)| bx <= cell_right) {
                break;
            }
        }
        let (_, i) = best?;
        let s = &self.segments[i];
        if s.b.y > s.a.y { s.left } else { s.right }
    }
}

pub fn point_segment_distance(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

fn orient(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> f64 {
    (b - a).perp(&(c - a))
}

/// Closed-segment intersection test (touching counts).
pub fn segments_intersect(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>, d: Point2<f64>) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: Point2<f64>, q: Point2<f64>, r: Point2<f64>, o: f64| {
        o == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(a: (f64, f64), b: (f64, f64), ids: [usize; 2]) -> GridSegment {
        GridSegment {
            a: Point2::new(a.0, a.1),
            b: Point2::new(b.0, b.1),
            ids,
            left: Some(0),
            right: None,
        }
    }

    #[test]
    fn locates_inside_a_square_and_finds_crossings() {
        // CCW unit square: region 0 on the left of every edge.
        let sq = vec![
            seg((0.0, 0.0), (1.0, 0.0), [0, 1]),
            seg((1.0, 0.0), (1.0, 1.0), [1, 2]),
            seg((1.0, 1.0), (0.0, 1.0), [2, 3]),
            seg((0.0, 1.0), (0.0, 0.0), [3, 0]),
        ];
        let g = SegmentGrid::new(sq.clone(), 0.1);
        assert_eq!(g.locate(Point2::new(0.5, 0.5)), Some(0));
        assert_eq!(g.locate(Point2::new(0.05, 0.95)), Some(0));
        assert_eq!(g.locate(Point2::new(1.5, 0.5)), None);
        assert_eq!(g.locate(Point2::new(-0.5, 0.5)), None);
        assert!(g.crossings().is_empty());
        assert!((g.distance(Point2::new(0.5, 0.4), 1.0) - 0.4).abs() < 1e-12);
        let mut bad = sq;
        bad.push(seg((0.5, -0.5), (0.5, 0.5), [4, 5]));
        assert_eq!(SegmentGrid::new(bad, 0.1).crossings(), vec![(0, 4)]);
    }
}
