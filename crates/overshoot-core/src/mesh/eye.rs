//! The built-in eye's mesh: presets, size field, boundary tags.
//!
//! [`generate_eye_mesh`] builds the geometry from the scene, discretises its
//! curves with the preset's size field ([`eye_domain`]: the very polygons
//! whose areas the mesh reproduces), refines and smooths
//! (`refine.rs`), and tags regions and boundaries:
//!
//! * regions: the geometry's regions, same names and order;
//! * boundaries: `cornea_exterior` and `sclera_exterior` (outside of the eye),
//!   `sclera_wall` (anything against a rigid sclera), and `a|b` for every other
//!   interface, the solid first (`lens|aqueous`, `ciliary_body|vitreous`,
//!   `lens|zonule_anterior`, ...).
//!
//! Sizes (m) per curve class, before `mesh.size_scale`; the zonule edges always
//! get `thickness / elements_across_zonule`:
//!
//! | class            | coarse | paper  |
//! |------------------|--------|--------|
//! | zonule, along    | 3 × across | 1 × across |
//! | lens surface     | 0.20e-3| 0.070e-3|
//! | fluid walls      | 0.25e-3| 0.082e-3|
//! | posterior cornea | 0.20e-3| 0.095e-3|
//! | anterior cornea  | 0.30e-3| 0.18e-3|
//! | limbus           | 0.25e-3| 0.115e-3|
//! | outer sclera     | 0.60e-3| 0.52e-3|
//! | cap `h_max`      | 0.8e-3 | 0.52e-3| (and at most `mesh.max_element_size`)
//! | grading `g`      | 0.45   | 0.22   |
//!
//! The zonules dominate the element count: isotropic 25 µm elements along the
//! 12 bands and the graded halo around them would make most of a coarse
//! mesh, so the coarse preset meshes each band with elongated elements
//! (3:1) on two rows: boundary nodes every 75 µm and the band's centre line
//! as an internal constraint.

use super::refine::{self, Pslg, RefineParams};
use super::size_field::SizeField;
use super::{BoundaryEdge, BoundaryInfo, MeshError, RegionInfo, RegionKind, TriMesh};
use crate::geometry::{CurveClass, EyeGeometry, PolygonalDomain, RegionId};
use crate::progress::Progress;
use crate::scene::{MeshPreset, Scene};
use nalgebra::Point2;

/// Target sizes of one preset (m).
#[derive(Clone, Copy, Debug)]
pub struct PresetSizes {
    /// Element size across a zonule band: `thickness / elements_across_zonule`.
    pub zonule: f64,
    /// Element size along a zonule band (≥ `zonule`); when larger, the band's
    /// centre line is meshed as an internal constraint, so it still has two
    /// elements across, with elongated elements (coarse preview).
    pub zonule_along: f64,
    pub lens: f64,
    pub wall: f64,
    pub cornea_posterior: f64,
    pub cornea_anterior: f64,
    pub limbus: f64,
    pub sclera_outer: f64,
    pub h_max: f64,
    pub grading: f64,
    pub smoothing_sweeps: usize,
}

impl PresetSizes {
    pub fn for_scene(scene: &Scene, preset: MeshPreset) -> PresetSizes {
        let s = scene.mesh.size_scale;
        let across = scene.mesh.elements_across_zonule.max(1) as f64;
        let zonule_limit = scene.zonules.thickness.si() / across;
        let cap = scene.mesh.max_element_size.si();
        let mm = 1e-3;
        let (lens, wall, cp, ca, limbus, outer, h_max, grading, sweeps, aspect) = match preset {
            MeshPreset::Coarse => (0.20, 0.25, 0.20, 0.30, 0.25, 0.60, 0.8, 0.45, 3, 3.0),
            MeshPreset::Paper => (0.07, 0.082, 0.095, 0.18, 0.115, 0.52, 0.52, 0.22, 4, 1.0),
        };
        let zonule = zonule_limit.min(zonule_limit * s);
        PresetSizes {
            zonule,
            zonule_along: if across >= 2.0 {
                zonule * aspect
            } else {
                zonule
            },
            lens: lens * mm * s,
            wall: wall * mm * s,
            cornea_posterior: cp * mm * s,
            cornea_anterior: ca * mm * s,
            limbus: limbus * mm * s,
            sclera_outer: outer * mm * s,
            h_max: (h_max * mm * s).min(cap),
            grading,
            smoothing_sweeps: sweeps,
        }
    }

    fn of(&self, class: CurveClass) -> f64 {
        match class {
            CurveClass::Zonule => self.zonule_along,
            CurveClass::Lens => self.lens,
            CurveClass::Wall => self.wall,
            CurveClass::CorneaPosterior => self.cornea_posterior,
            CurveClass::CorneaAnterior => self.cornea_anterior,
            CurveClass::Limbus => self.limbus,
            CurveClass::ScleraOuter => self.sclera_outer,
        }
        .min(self.h_max)
    }
}

/// The size field of the preset over the geometry's curves.
pub fn size_field(g: &EyeGeometry, sizes: &PresetSizes) -> SizeField {
    let mut sources = Vec::new();
    for c in &g.curves {
        let h = sizes.of(c.class);
        let n = ((c.shape.length_m() / h).ceil() as usize).max(1);
        let (t0, t1) = c.shape.t_range();
        for i in 0..=n {
            sources.push((c.shape.point(t0 + (t1 - t0) * i as f64 / n as f64), h));
        }
    }
    SizeField::new(sources, sizes.grading, sizes.h_max)
}

/// The geometry and the polygons the mesh of `preset` is built on.
pub fn eye_domain(
    scene: &Scene,
    preset: MeshPreset,
) -> Result<(EyeGeometry, PolygonalDomain, SizeField), MeshError> {
    let g = EyeGeometry::from_scene(scene)?;
    let sizes = PresetSizes::for_scene(scene, preset);
    let field = size_field(&g, &sizes);
    let domain = g.discretize(&|p| field.at(p));
    Ok((g, domain, field))
}

/// Mesh the scene's eye with `preset`; see the module doc for the tags.
pub fn generate_eye_mesh(
    scene: &Scene,
    preset: MeshPreset,
    progress: &Progress,
) -> Result<TriMesh, MeshError> {
    progress.report(0.0, "mesh: geometry");
    let (g, domain, field) = eye_domain(scene, preset)?;
    let sizes = PresetSizes::for_scene(scene, preset);
    progress.check()?;
    let grid = domain.segment_grid(&g, 2.5e-4);
    let mut points = domain.points.clone();
    let mut segments = domain.segments();
    if sizes.zonule_along > 1.5 * sizes.zonule {
        for line in zonule_centre_lines(&g, sizes.zonule_along) {
            let first = points.len();
            points.extend_from_slice(&line);
            segments.extend((first..points.len() - 1).map(|i| [i, i + 1]));
        }
    }
    // Inserted points keep their distance from every constraint, centre lines included.
    let constraints = crate::geometry::segment_grid::SegmentGrid::new(
        segments
            .iter()
            .map(|&[a, b]| crate::geometry::segment_grid::GridSegment {
                a: points[a],
                b: points[b],
                ids: [a, b],
                left: None,
                right: None,
            })
            .collect(),
        2.5e-4,
    );
    let locate = |p: Point2<f64>| grid.locate(p);
    let distance = |p: Point2<f64>, r: f64| constraints.distance(p, r);
    let size = |p: Point2<f64>| field.at(p);
    let pslg = Pslg {
        points,
        segments,
        fixed_interior: vec![g.probes.c],
        locate: &locate,
        boundary_distance: &distance,
        size: &size,
    };
    let params = RefineParams {
        beta: 0.62,
        gamma: 0.45,
        smoothing_sweeps: sizes.smoothing_sweeps,
        max_points: 400_000,
    };
    let tri = refine::triangulate(&pslg, params, progress)?;
    let mesh = assemble(&g, &domain, tri);
    mesh.validate()?;
    progress.report(1.0, "mesh: done");
    Ok(mesh)
}

/// Centre lines of the zonule bands, as node polylines spaced `spacing`,
/// stopping `spacing` short of the band ends. They are meshed as internal
/// constraints (no tag): no triangle can cross them, so every cross-section of
/// a band meets at least two elements even when the elements are elongated
/// (see [`PresetSizes::zonule_along`]).
fn zonule_centre_lines(g: &EyeGeometry, spacing: f64) -> Vec<Vec<Point2<f64>>> {
    let mut out = Vec::new();
    for r in g.regions.iter().filter(|r| r.id.is_zonule()) {
        for lp in &r.loops {
            // The two long edges: straight curves with a fluid on the other side.
            let edges: Vec<usize> = lp
                .iter()
                .map(|p| p.curve)
                .filter(|&c| {
                    let curve = &g.curves[c];
                    matches!(curve.shape, crate::geometry::CurveShape::Segment { .. })
                        && curve.sides.iter().flatten().any(|s| s.is_fluid())
                })
                .collect();
            let [e0, e1] = edges[..] else { continue };
            let (c0, c1) = (&g.curves[e0], &g.curves[e1]);
            // Both edges run from the ciliary face to the lens.
            let start = Point2::from((g.points[c0.start].coords + g.points[c1.start].coords) * 0.5);
            let end = Point2::from((g.points[c0.end].coords + g.points[c1.end].coords) * 0.5);
            let n = ((end - start).norm() / spacing).ceil() as usize;
            if n >= 3 {
                out.push(
                    (1..n)
                        .map(|k| start + (end - start) * (k as f64 / n as f64))
                        .collect(),
                );
            }
        }
    }
    out
}

/// Name of the boundary between two regions of the eye.
fn boundary_name(g: &EyeGeometry, sides: [Option<RegionId>; 2]) -> String {
    let kind = |id: RegionId| {
        g.regions
            .iter()
            .find(|r| r.id == id)
            .map(|r| r.kind)
            .unwrap_or(RegionKind::Solid)
    };
    match sides {
        [Some(a), None] | [None, Some(a)] => format!("{}_exterior", a.name()),
        [Some(a), Some(b)] => {
            if (a == RegionId::Sclera && kind(a) == RegionKind::Rigid)
                || (b == RegionId::Sclera && kind(b) == RegionKind::Rigid)
            {
                return "sclera_wall".into();
            }
            let rank = |id: RegionId| match kind(id) {
                RegionKind::Rigid => 0,
                RegionKind::Solid => 1,
                RegionKind::Fluid => 2,
            };
            let (first, second) = if (rank(a), a) <= (rank(b), b) {
                (a, b)
            } else {
                (b, a)
            };
            format!("{}|{}", first.name(), second.name())
        }
        [None, None] => "unassigned".into(),
    }
}

#[cfg(test)]
pub(crate) fn boundary_name_for_test(g: &EyeGeometry, sides: [Option<RegionId>; 2]) -> String {
    boundary_name(g, sides)
}

fn assemble(g: &EyeGeometry, domain: &PolygonalDomain, tri: refine::Triangulated) -> TriMesh {
    let regions: Vec<RegionInfo> = g
        .regions
        .iter()
        .map(|r| RegionInfo {
            name: r.id.name().to_string(),
            kind: r.kind,
        })
        .collect();
    let mut boundaries: Vec<BoundaryInfo> = Vec::new();
    let mut boundary_edges = Vec::new();
    for (ci, c) in g.curves.iter().enumerate() {
        let name = boundary_name(g, c.sides);
        let index = match boundaries.iter().position(|b| b.name == name) {
            Some(i) => i,
            None => {
                boundaries.push(BoundaryInfo { name });
                boundaries.len() - 1
            }
        };
        for w in domain.curve_nodes[ci].windows(2) {
            boundary_edges.push(BoundaryEdge {
                nodes: [w[0], w[1]],
                boundary: index,
            });
        }
    }
    TriMesh {
        nodes: tri.nodes,
        triangles: tri.triangles,
        triangle_region: tri.regions,
        regions,
        boundary_edges,
        boundaries,
    }
}
