//! The target element size `h(p)` (m) of the built-in eye's mesh.
//!
//! Sources are points sampled along the geometry's curves, each with the size
//! wanted on that curve (zonule bands finest, then the lens and the fluid
//! walls where the Stokes layers sit, coarser on the rigid sclera's outside).
//! The field grows linearly away from every source and is capped:
//!
//! ```text
//! h(p) = min( h_max, min_i ( h_i + g · |p − p_i| ) )
//! ```
//!
//! so it is `g`-Lipschitz (`g` = grading, e.g. 0.25: neighbouring elements
//! differ by about 25 %). Queries walk a bucket grid of sources outwards and
//! stop once no farther source can beat the best value found.

use nalgebra::Point2;

/// A graded size field built from point sources.
pub struct SizeField {
    sources: Vec<(Point2<f64>, f64)>,
    origin: Point2<f64>,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    /// Smallest source size in each cell (for pruning).
    cell_min: Vec<f64>,
    grading: f64,
    h_max: f64,
    h_min_source: f64,
}

impl SizeField {
    /// `sources`: (position, size there); `grading` g; `h_max` the cap (m).
    pub fn new(sources: Vec<(Point2<f64>, f64)>, grading: f64, h_max: f64) -> SizeField {
        let (mut lo, mut hi) = (
            Point2::new(f64::INFINITY, f64::INFINITY),
            Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        let mut h_min_source = h_max;
        for (p, h) in &sources {
            lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
            h_min_source = h_min_source.min(*h);
        }
        if sources.is_empty() {
            lo = Point2::origin();
            hi = Point2::new(1.0, 1.0);
        }
        let extent = (hi.x - lo.x).max(hi.y - lo.y).max(1e-9);
        let cell = (extent / 96.0).max(1e-9);
        let nx = ((hi.x - lo.x) / cell).ceil() as usize + 1;
        let ny = ((hi.y - lo.y) / cell).ceil() as usize + 1;
        let mut cells = vec![Vec::new(); nx * ny];
        let mut cell_min = vec![f64::INFINITY; nx * ny];
        for (i, (p, h)) in sources.iter().enumerate() {
            let c = (((p.x - lo.x) / cell) as usize).min(nx - 1);
            let r = (((p.y - lo.y) / cell) as usize).min(ny - 1);
            cells[r * nx + c].push(i as u32);
            cell_min[r * nx + c] = cell_min[r * nx + c].min(*h);
        }
        SizeField {
            sources,
            origin: lo,
            cell,
            nx,
            ny,
            cells,
            cell_min,
            grading,
            h_max,
            h_min_source,
        }
    }

    pub fn h_max(&self) -> f64 {
        self.h_max
    }

    /// Target element size at `p` (m).
    pub fn at(&self, p: Point2<f64>) -> f64 {
        let mut best = self.h_max;
        let fc = ((p.x - self.origin.x) / self.cell).floor();
        let fr = ((p.y - self.origin.y) / self.cell).floor();
        let (c0, r0) = (fc as i64, fr as i64);
        // Distance from p to the outside of its own cell box, used for the ring bound.
        let max_ring = (self.nx.max(self.ny)) as i64 + 1;
        for ring in 0..=max_ring {
            // Any source in ring `ring` or beyond is at least (ring − 1) cells away.
            let lower = ((ring - 1).max(0)) as f64 * self.cell;
            if self.h_min_source + self.grading * lower >= best {
                break;
            }
            for r in (r0 - ring)..=(r0 + ring) {
                if r < 0 || r >= self.ny as i64 {
                    continue;
                }
                let on_edge_row = r == r0 - ring || r == r0 + ring;
                let step = if on_edge_row { 1 } else { (2 * ring).max(1) };
                let mut c = c0 - ring;
                while c <= c0 + ring {
                    if c >= 0 && c < self.nx as i64 {
                        let k = r as usize * self.nx + c as usize;
                        // Distance from p to this cell's box bounds every source in it.
                        let x0 = self.origin.x + c as f64 * self.cell;
                        let y0 = self.origin.y + r as f64 * self.cell;
                        let dx = (x0 - p.x).max(p.x - x0 - self.cell).max(0.0);
                        let dy = (y0 - p.y).max(p.y - y0 - self.cell).max(0.0);
                        if self.cell_min[k] + self.grading * dx.hypot(dy) >= best {
                            c += step;
                            continue;
                        }
                        for &i in &self.cells[k] {
                            let (q, h) = self.sources[i as usize];
                            let v = h + self.grading * (p - q).norm();
                            if v < best {
                                best = v;
                            }
                        }
                    }
                    c += step;
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force_and_is_capped() {
        let mut sources = Vec::new();
        for i in 0..200 {
            let t = i as f64 * 0.031;
            sources.push((
                Point2::new(t.cos() * 0.01, t.sin() * 0.007),
                2e-5 + 1e-6 * i as f64,
            ));
        }
        let f = SizeField::new(sources.clone(), 0.3, 5e-4);
        for k in 0..500 {
            let p = Point2::new(
                -0.012 + 0.024 * ((k * 37) % 500) as f64 / 500.0,
                -0.012 + 0.024 * ((k * 91) % 500) as f64 / 500.0,
            );
            let brute = sources
                .iter()
                .map(|(q, h)| h + 0.3 * (p - q).norm())
                .fold(5e-4, f64::min);
            assert!((f.at(p) - brute).abs() < 1e-15, "{p:?}");
        }
    }
}
