//! The parametric 2D section of the porcine eye (horizontal plane, eye frame).
//!
//! Frame: origin at the centre of the scleral circle, +y along the optical
//! axis towards the cornea, +x to the right, angles counter-clockwise about +z.
//! Lengths in metres.
//!
//! What is built ([`EyeGeometry::from_scene`]):
//!
//! * **cornea**: between the anterior conic (apical radius, conic constant; it
//!   meets the outer scleral circle at the chord `cornea_diameter`, which fixes
//!   the apex A) and the posterior conic (vertex B = A − central thickness; it
//!   meets the inner scleral circle at the inner limbus). The limbus is the
//!   straight segment from the inner to the outer limbus point.
//! * **sclera**: the annulus between the outer and inner circles minus the
//!   corneal opening (rigid when `materials.sclera.rigid`).
//! * **ciliary body** on both sides: the annular band on the inner scleral wall
//!   from the inner limbus backwards by `ciliary_body_length` (axial, along y),
//!   with its inner face on the circle through the point `zonule_span` outside
//!   the lens equator; radial front and back faces.
//! * **lens**: anterior conic from D (= B − anterior chamber depth) and
//!   posterior conic from E (= D − lens thickness); their conic constants are
//!   solved so both pass through the equator (± half the equatorial diameter,
//!   `lens_anterior_depth` behind D). C is the lens centre on the axis at the
//!   equatorial plane.
//! * **zonules**: three bands per side (posterior, equatorial, anterior) of
//!   thickness `zonules.thickness`, straight from roots on the ciliary face to
//!   the lens (equator; anterior/posterior attachments at the given arc
//!   lengths from the equator along the lens surfaces). The roots fan out
//!   backwards: the anterior root is level with the lens equator (the point
//!   `zonule_span` outside it), the equatorial and posterior roots follow at
//!   `ciliary_attachment_spacing` and twice that, as arc length along the
//!   face. (Centring the roots on the equatorial plane does not fit the
//!   default eye: the anterior band, nearly tangent to the face, would run
//!   off the front of the ciliary body.)
//! * **fluids**: `aqueous` in front of the anterior zonules and the lens,
//!   `petit_canal` in the two pockets between the zonule bands on each side,
//!   `vitreous` behind.
//!
//! Every curve carries the two regions it separates; regions are closed loops
//! of curves chained at their key points ([`GeometryRegion::loops`]).
//!
//! Areas: [`EyeGeometry::region_areas_m2`] integrates `½∮(x dy − y dx)` over
//! the exact curves (Gauss–Legendre on conic arcs, closed form elsewhere),
//! ≈1e-13 relative. A mesh approximates the curves by polylines, so its areas
//! differ by O(h²/R²); [`PolygonalDomain::region_areas_m2`] gives the areas of
//! the polygonal approximation the mesher actually uses, which a conforming
//! mesh reproduces to rounding.

mod build;
pub mod conic;
pub mod curve;
mod discretize;
mod error;
mod region_kind;
mod regions;
pub mod segment_grid;

pub use conic::ConicSurface;
pub use curve::CurveShape;
pub use discretize::PolygonalDomain;
pub use error::GeometryError;

use crate::scene::Scene;
use nalgebra::Point2;
pub use region_kind::RegionKind;
use serde::Serialize;
use std::collections::BTreeMap;

/// The regions of the built-in eye.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum RegionId {
    Cornea,
    Sclera,
    CiliaryBody,
    Lens,
    ZonuleAnterior,
    ZonuleEquatorial,
    ZonulePosterior,
    Aqueous,
    PetitCanal,
    Vitreous,
}

impl RegionId {
    pub const ALL: [RegionId; 10] = [
        RegionId::Cornea,
        RegionId::Sclera,
        RegionId::CiliaryBody,
        RegionId::Lens,
        RegionId::ZonuleAnterior,
        RegionId::ZonuleEquatorial,
        RegionId::ZonulePosterior,
        RegionId::Aqueous,
        RegionId::PetitCanal,
        RegionId::Vitreous,
    ];

    /// Stable name used in meshes, scenes and files.
    pub fn name(self) -> &'static str {
        match self {
            RegionId::Cornea => "cornea",
            RegionId::Sclera => "sclera",
            RegionId::CiliaryBody => "ciliary_body",
            RegionId::Lens => "lens",
            RegionId::ZonuleAnterior => "zonule_anterior",
            RegionId::ZonuleEquatorial => "zonule_equatorial",
            RegionId::ZonulePosterior => "zonule_posterior",
            RegionId::Aqueous => "aqueous",
            RegionId::PetitCanal => "petit_canal",
            RegionId::Vitreous => "vitreous",
        }
    }

    pub fn is_zonule(self) -> bool {
        matches!(
            self,
            RegionId::ZonuleAnterior | RegionId::ZonuleEquatorial | RegionId::ZonulePosterior
        )
    }

    pub fn is_fluid(self) -> bool {
        matches!(
            self,
            RegionId::Aqueous | RegionId::PetitCanal | RegionId::Vitreous
        )
    }
}

/// What a curve is, for mesh sizing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum CurveClass {
    /// Zonule band edges and the lens/ciliary pieces they cover.
    Zonule,
    /// The lens surface in contact with the humors.
    Lens,
    /// Fluid against the sclera or the ciliary body (Stokes layers).
    Wall,
    CorneaPosterior,
    CorneaAnterior,
    Limbus,
    ScleraOuter,
}

/// One boundary curve between two key points.
#[derive(Clone, Debug)]
pub struct Curve {
    pub shape: CurveShape,
    /// Key point indices ([`EyeGeometry::points`]) at `t0` and `t1`.
    pub start: usize,
    pub end: usize,
    /// The two regions it separates (`None`: outside the eye), unordered.
    pub sides: [Option<RegionId>; 2],
    pub class: CurveClass,
    /// Scene field to blame when this curve cannot be built.
    pub field: &'static str,
}

/// One piece of a region loop: a curve, walked backwards when `reversed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoopPiece {
    pub curve: usize,
    pub reversed: bool,
}

/// A region: one or more counter-clockwise loops (one per connected piece).
#[derive(Clone, Debug)]
pub struct GeometryRegion {
    pub id: RegionId,
    pub kind: RegionKind,
    pub loops: Vec<Vec<LoopPiece>>,
}

/// The probe points of the study (Figure 3B) and the rotation centre, eye frame (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ProbePoints {
    /// Anterior corneal apex.
    pub a: Point2<f64>,
    /// Posterior corneal apex.
    pub b: Point2<f64>,
    /// Lens centre: on the axis at the equatorial plane.
    pub c: Point2<f64>,
    /// Anterior lens vertex (the tilt/decentration pivot of the study).
    pub d: Point2<f64>,
    /// Posterior lens vertex.
    pub e: Point2<f64>,
}

/// Anterior and posterior surfaces of a refracting element.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SurfacePair {
    pub anterior: ConicSurface,
    pub posterior: ConicSurface,
}

/// The built section: key points, curves, regions, probes and prescriptions.
#[derive(Clone, Debug)]
pub struct EyeGeometry {
    pub points: Vec<Point2<f64>>,
    pub curves: Vec<Curve>,
    pub regions: Vec<GeometryRegion>,
    pub probes: ProbePoints,
    pub rotation_center: Point2<f64>,
    pub sclera_outer_radius_m: f64,
    pub sclera_inner_radius_m: f64,
    pub ciliary_face_radius_m: f64,
    pub zonule_thickness_m: f64,
    cornea: SurfacePair,
    lens: SurfacePair,
}

impl EyeGeometry {
    /// Build the section from the scene, or say which value makes it impossible.
    pub fn from_scene(scene: &Scene) -> Result<EyeGeometry, GeometryError> {
        let lay = build::Layout::from_scene(scene)?;
        let b = build::Builder::eye(scene, &lay)?;
        let mut geometry = EyeGeometry {
            points: b.points,
            curves: b.curves,
            regions: Vec::new(),
            probes: ProbePoints {
                a: Point2::new(0.0, lay.cornea_anterior.vertex_y_m),
                b: Point2::new(0.0, lay.cornea_posterior.vertex_y_m),
                c: Point2::new(0.0, lay.y_equator),
                d: Point2::new(0.0, lay.lens_anterior.vertex_y_m),
                e: Point2::new(0.0, lay.lens_posterior.vertex_y_m),
            },
            rotation_center: Point2::new(
                scene.geometry.rotation_center_offset_x.si(),
                scene.geometry.rotation_center_offset_y.si(),
            ),
            sclera_outer_radius_m: lay.r_outer,
            sclera_inner_radius_m: lay.r_inner,
            ciliary_face_radius_m: lay.r_ciliary,
            zonule_thickness_m: scene.zonules.thickness.si(),
            cornea: SurfacePair {
                anterior: lay.cornea_anterior,
                posterior: lay.cornea_posterior,
            },
            lens: SurfacePair {
                anterior: lay.lens_anterior,
                posterior: lay.lens_posterior,
            },
        };
        let sclera_kind = if scene.materials.sclera.rigid {
            RegionKind::Rigid
        } else {
            RegionKind::Solid
        };
        geometry.regions = regions::chain_regions(&geometry, sclera_kind)?;
        geometry.check_no_crossings()?;
        if geometry.rotation_center.coords.norm() >= lay.r_inner {
            return Err(GeometryError::new(
                "geometry.rotation_center_offset_x",
                "the rotation centre lies outside the globe",
            ));
        }
        Ok(geometry)
    }

    /// Anterior and posterior lens surfaces (vertices D and E).
    pub fn lens_surfaces(&self) -> SurfacePair {
        self.lens
    }

    /// Anterior and posterior corneal surfaces (vertices A and B).
    pub fn cornea_surfaces(&self) -> SurfacePair {
        self.cornea
    }

    /// Exact area of every region (m²), by name.
    pub fn region_areas_m2(&self) -> BTreeMap<String, f64> {
        let mut out = BTreeMap::new();
        for r in &self.regions {
            let area: f64 = r
                .loops
                .iter()
                .flatten()
                .map(|p| {
                    let a = self.curves[p.curve].shape.area_contribution_m2();
                    if p.reversed { -a } else { a }
                })
                .sum();
            *out.entry(r.id.name().to_string()).or_insert(0.0) += area;
        }
        out
    }

    /// Polylines of every curve with about `spacing_m` between points, for drawing.
    pub fn outline_polylines(&self, spacing_m: f64) -> Vec<Vec<Point2<f64>>> {
        self.curves
            .iter()
            .map(|c| {
                let n = ((c.shape.length_m() / spacing_m).ceil() as usize).clamp(1, 10_000);
                let (t0, t1) = c.shape.t_range();
                (0..=n)
                    .map(|i| c.shape.point(t0 + (t1 - t0) * i as f64 / n as f64))
                    .collect()
            })
            .collect()
    }

    /// Approximate the curves by polylines whose spacing follows `size_m(p)` (m).
    pub fn discretize(&self, size_m: &dyn Fn(Point2<f64>) -> f64) -> PolygonalDomain {
        PolygonalDomain::new(self, size_m)
    }

    /// Curves must not cross one another (checked on a fine polyline).
    fn check_no_crossings(&self) -> Result<(), GeometryError> {
        let fine = (0.25 * self.zonule_thickness_m).max(2e-6);
        let coarse = 5e-5;
        let zonule_points: Vec<Point2<f64>> = self
            .curves
            .iter()
            .filter(|c| c.class == CurveClass::Zonule)
            .flat_map(|c| [self.points[c.start], self.points[c.end]])
            .collect();
        // Fine near the zonule attachments, 50 µm elsewhere.
        let size = |p: Point2<f64>| {
            let d = zonule_points
                .iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            (fine + 0.5 * d).min(coarse)
        };
        let domain = self.discretize(&size);
        let grid = domain.segment_grid(self, 2e-4);
        if let Some(&(i, j)) = grid.crossings().first() {
            let (ci, cj) = (domain.segment_curve[i], domain.segment_curve[j]);
            let (a, b) = (&self.curves[ci], &self.curves[cj]);
            let name = |c: &Curve| {
                c.sides
                    .iter()
                    .map(|s| s.map(|r| r.name()).unwrap_or("outside"))
                    .collect::<Vec<_>>()
                    .join("|")
            };
            let p = grid.segments[i].a;
            return Err(GeometryError::new(
                blame(a, b),
                format!(
                    "the {} boundary crosses the {} boundary near x = {}, y = {}",
                    name(a),
                    name(b),
                    error::mm(p.x),
                    error::mm(p.y)
                ),
            ));
        }
        Ok(())
    }
}

/// The scene field most likely responsible when curves `a` and `b` cross.
fn blame(a: &Curve, b: &Curve) -> String {
    let has = |c: &Curve, r: RegionId| c.sides.contains(&Some(r));
    let either = |r: RegionId| has(a, r) || has(b, r);
    if either(RegionId::Lens) && either(RegionId::Cornea) {
        "geometry.anterior_chamber_depth".into()
    } else if either(RegionId::Lens) && (either(RegionId::CiliaryBody) || either(RegionId::Sclera))
    {
        "geometry.lens_equatorial_diameter".into()
    } else if a.class == CurveClass::Zonule {
        a.field.into()
    } else {
        b.field.into()
    }
}

#[cfg(test)]
mod tests;
