//! Construction of the parametric eye from the scene values.
//!
//! The right half (+x) is built by [`Builder::side`] and mirrored for the left
//! half; the curves on the optical axis side (cornea, lens) are split at the
//! axis so the vertices A, B, D, E are shared key points. Every curve carries
//! the two regions it separates; region loops are then chained automatically
//! (see `regions.rs`), so no loop is written by hand.

use super::conic::ConicSurface;
use super::curve::CurveShape;
use super::error::{GeometryError, mm};
use super::{Curve, CurveClass, RegionId};
use crate::scene::Scene;
use nalgebra::{Point2, Vector2};
use std::f64::consts::PI;

/// Values of the scene in SI, with the derived positions along the axis.
pub(crate) struct Layout {
    pub r_outer: f64,
    pub r_inner: f64,
    pub r_ciliary: f64,
    pub cornea_anterior: ConicSurface,
    pub cornea_posterior: ConicSurface,
    pub lens_anterior: ConicSurface,
    pub lens_posterior: ConicSurface,
    pub y_equator: f64,
    pub x_equator: f64,
}

/// Key points and curves under construction.
#[derive(Default)]
pub(crate) struct Builder {
    pub points: Vec<Point2<f64>>,
    pub curves: Vec<Curve>,
}

fn err(field: &str, reason: String) -> GeometryError {
    GeometryError::new(field, reason)
}

/// One zonule band edge: where it meets the ciliary face and the lens.
#[derive(Clone, Copy)]
struct BandEdge {
    band: usize,
    ciliary_angle: f64,
    /// 0 anterior lens surface, 1 posterior.
    lens_surface: usize,
    lens_t: f64,
    /// Position along the right half of the lens outline: 0 at E, 1 at the equator, 2 at D.
    u: f64,
}

const BAND_REGIONS: [RegionId; 3] = [
    RegionId::ZonulePosterior,
    RegionId::ZonuleEquatorial,
    RegionId::ZonuleAnterior,
];

/// Regions met successively along the ciliary face and the lens outline, from
/// the back (vitreous) to the front (aqueous), between the zonule band edges.
const STRIP_REGIONS: [RegionId; 7] = [
    RegionId::Vitreous,
    RegionId::ZonulePosterior,
    RegionId::PetitCanal,
    RegionId::ZonuleEquatorial,
    RegionId::PetitCanal,
    RegionId::ZonuleAnterior,
    RegionId::Aqueous,
];

impl Layout {
    pub fn from_scene(scene: &Scene) -> Result<Layout, GeometryError> {
        let g = &scene.geometry;
        let r_outer = g.sclera_outer_radius.si();
        let r_inner = r_outer - g.sclera_thickness.si();
        if r_inner <= 0.0 {
            return Err(err(
                "geometry.sclera_thickness",
                "the sclera is thicker than the globe radius".into(),
            ));
        }
        let x_limbus = 0.5 * g.cornea_diameter.si();
        if x_limbus >= r_outer {
            return Err(err(
                "geometry.cornea_diameter",
                format!(
                    "the corneal diameter {} exceeds the globe diameter {}",
                    mm(2.0 * x_limbus),
                    mm(2.0 * r_outer)
                ),
            ));
        }
        let y_limbus = (r_outer * r_outer - x_limbus * x_limbus).sqrt();
        let mut cornea_anterior = ConicSurface {
            vertex_y_m: 0.0,
            radius_m: g.cornea_anterior_radius.si(),
            conic_constant: g.cornea_anterior_conic,
            semi_diameter_m: x_limbus,
        };
        let sag = cornea_anterior.sag_m(x_limbus).ok_or_else(|| {
            err(
                "geometry.cornea_anterior_conic",
                format!(
                    "the anterior corneal conic does not reach the limbus at {} from the axis \
                     (it ends at {})",
                    mm(x_limbus),
                    mm(cornea_anterior.max_r_m())
                ),
            )
        })?;
        cornea_anterior.vertex_y_m = y_limbus + sag;
        // The anterior cornea must bulge out of the globe everywhere inside the limbus.
        for i in 0..200 {
            let x = x_limbus * i as f64 / 200.0;
            let p = cornea_anterior.point(cornea_anterior.param_of_x(x));
            if p.coords.norm() <= r_outer {
                return Err(err(
                    "geometry.cornea_anterior_radius",
                    format!(
                        "the anterior cornea dips inside the outer scleral circle at {} from the \
                         axis: the cornea must bulge out of the globe (use a larger radius or a \
                         smaller corneal diameter)",
                        mm(x)
                    ),
                ));
            }
        }
        let y_b = cornea_anterior.vertex_y_m - g.cornea_central_thickness.si();
        if y_b <= r_inner {
            return Err(err(
                "geometry.cornea_central_thickness",
                format!(
                    "the posterior corneal vertex (y = {}) lies inside the inner scleral circle \
                     (radius {}): the cornea is too thick or too flat",
                    mm(y_b),
                    mm(r_inner)
                ),
            ));
        }
        let mut cornea_posterior = ConicSurface {
            vertex_y_m: y_b,
            radius_m: g.cornea_posterior_radius.si(),
            conic_constant: g.cornea_posterior_conic,
            semi_diameter_m: 0.0,
        };
        // Inner limbus: where the posterior surface meets the inner scleral circle.
        let f = |x: f64| -> Option<f64> {
            let s = cornea_posterior.sag_m(x)?;
            Some(x * x + (y_b - s).powi(2) - r_inner * r_inner)
        };
        let x_max = r_inner.min(cornea_posterior.max_r_m());
        let n = 4000;
        let mut x_inner = None;
        let mut prev = 0.0;
        for i in 1..=n {
            let x = x_max * i as f64 / n as f64;
            match f(x) {
                Some(v) if v <= 0.0 => {
                    let (mut lo, mut hi) = (prev, x);
                    for _ in 0..100 {
                        let mid = 0.5 * (lo + hi);
                        if f(mid).is_some_and(|v| v > 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    x_inner = Some(0.5 * (lo + hi));
                    break;
                }
                Some(_) => prev = x,
                None => break,
            }
        }
        let x_inner = x_inner.ok_or_else(|| {
            err(
                "geometry.cornea_posterior_radius",
                "the posterior corneal surface never meets the inner scleral circle".into(),
            )
        })?;
        if x_inner >= x_limbus {
            return Err(err(
                "geometry.cornea_posterior_radius",
                format!(
                    "the posterior corneal surface meets the inner scleral circle at {} from the \
                     axis, outside the limbus ({})",
                    mm(x_inner),
                    mm(x_limbus)
                ),
            ));
        }
        cornea_posterior.semi_diameter_m = x_inner;

        let y_d = y_b - g.anterior_chamber_depth.si();
        let depth_ant = g.lens_anterior_depth.si();
        let depth_post = g.lens_thickness.si() - depth_ant;
        let y_equator = y_d - depth_ant;
        let y_e = y_equator - depth_post;
        let x_equator = 0.5 * g.lens_equatorial_diameter.si();
        if x_equator >= r_inner {
            return Err(err(
                "geometry.lens_equatorial_diameter",
                format!(
                    "the lens ({} wide) is wider than the inside of the globe ({})",
                    mm(2.0 * x_equator),
                    mm(2.0 * r_inner)
                ),
            ));
        }
        if y_e <= -r_inner {
            return Err(err(
                "geometry.lens_thickness",
                format!(
                    "the posterior lens vertex (y = {}) lies behind the back of the globe",
                    mm(y_e)
                ),
            ));
        }
        let conic_for = |radius: f64, depth: f64, field: &str, what: &str| {
            ConicSurface::solve_conic_constant(radius, x_equator, depth).ok_or_else(|| {
                err(
                    field,
                    format!(
                        "no conic of apical radius {} reaches the lens equator ({} from the axis) \
                         at a depth of {} from the {what} vertex: the depth must be at most \
                         r²/R = {}",
                        mm(radius),
                        mm(x_equator),
                        mm(depth),
                        mm(x_equator * x_equator / radius)
                    ),
                )
            })
        };
        let ra = g.lens_anterior_radius.si();
        let rp = g.lens_posterior_radius.si();
        let lens_anterior = ConicSurface {
            vertex_y_m: y_d,
            radius_m: ra,
            conic_constant: conic_for(ra, depth_ant, "geometry.lens_anterior_depth", "anterior")?,
            semi_diameter_m: x_equator,
        };
        let lens_posterior = ConicSurface {
            vertex_y_m: y_e,
            radius_m: -rp,
            conic_constant: conic_for(rp, depth_post, "geometry.lens_thickness", "posterior")?,
            semi_diameter_m: x_equator,
        };

        // The lens must stay behind the posterior cornea.
        let x_check = x_equator.min(x_inner);
        for i in 0..=400 {
            let x = x_check * i as f64 / 400.0;
            let lens_y = lens_anterior.point(lens_anterior.param_of_x(x)).y;
            let cornea_y = cornea_posterior.point(cornea_posterior.param_of_x(x)).y;
            if lens_y >= cornea_y {
                return Err(err(
                    "geometry.anterior_chamber_depth",
                    format!(
                        "the anterior lens surface touches the posterior cornea {} from the axis",
                        mm(x)
                    ),
                ));
            }
        }
        let span = g.zonule_span.si();
        let r_ciliary = (x_equator + span).hypot(y_equator);
        let ciliary_thickness = r_inner - r_ciliary;
        if ciliary_thickness < 1e-4 {
            return Err(err(
                "geometry.zonule_span",
                format!(
                    "the ciliary body would be {} thick (at least 0.1 mm is needed): the lens \
                     equator plus the zonule span reach {} from the scleral centre, the inner \
                     scleral wall is at {}",
                    mm(ciliary_thickness),
                    mm(r_ciliary),
                    mm(r_inner)
                ),
            ));
        }
        Ok(Layout {
            r_outer,
            r_inner,
            r_ciliary,
            cornea_anterior,
            cornea_posterior,
            lens_anterior,
            lens_posterior,
            y_equator,
            x_equator,
        })
    }
}

impl Builder {
    pub fn point(&mut self, p: Point2<f64>) -> usize {
        self.points.push(p);
        self.points.len() - 1
    }

    #[allow(clippy::too_many_arguments)]
    pub fn curve(
        &mut self,
        shape: CurveShape,
        start: usize,
        end: usize,
        sides: [Option<RegionId>; 2],
        class: CurveClass,
        field: &'static str,
    ) -> usize {
        self.curves.push(Curve {
            shape,
            start,
            end,
            sides,
            class,
            field,
        });
        self.curves.len() - 1
    }

    /// Build everything: both halves, then the curves that cross the axis.
    pub fn eye(scene: &Scene, lay: &Layout) -> Result<Builder, GeometryError> {
        let mut b = Builder::default();
        let a = b.point(Point2::new(0.0, lay.cornea_anterior.vertex_y_m));
        let bb = b.point(Point2::new(0.0, lay.cornea_posterior.vertex_y_m));
        let d = b.point(Point2::new(0.0, lay.lens_anterior.vertex_y_m));
        let e = b.point(Point2::new(0.0, lay.lens_posterior.vertex_y_m));
        let axis = [a, bb, d, e];
        let right = b.side(scene, lay, 1.0, axis)?;
        let left = b.side(scene, lay, -1.0, axis)?;
        // Outer scleral circle around the back, from the left to the right outer limbus.
        let angle = |p: Point2<f64>| p.y.atan2(p.x);
        let (ol_r, ol_l) = (right.outer_limbus, left.outer_limbus);
        let t_r = angle(b.points[ol_r]);
        let t_l = angle(b.points[ol_l]) - 2.0 * PI;
        b.curve(
            arc(lay.r_outer, t_l, t_r),
            ol_l,
            ol_r,
            [Some(RegionId::Sclera), None],
            CurveClass::ScleraOuter,
            "geometry.sclera_outer_radius",
        );
        // Inner scleral wall behind the ciliary bodies.
        let (cb_r, cb_l) = (right.ciliary_back_outer, left.ciliary_back_outer);
        let t_r = angle(b.points[cb_r]);
        let t_l = angle(b.points[cb_l]) - 2.0 * PI;
        b.curve(
            arc(lay.r_inner, t_l, t_r),
            cb_l,
            cb_r,
            [Some(RegionId::Sclera), Some(RegionId::Vitreous)],
            CurveClass::Wall,
            "geometry.sclera_thickness",
        );
        Ok(b)
    }

    /// The key points and curves of one half; `s` is +1 (right) or −1 (left).
    fn side(
        &mut self,
        scene: &Scene,
        lay: &Layout,
        s: f64,
        [a, b_apex, d, e]: [usize; 4],
    ) -> Result<SideIds, GeometryError> {
        use RegionId::*;
        let g = &scene.geometry;
        let z = &scene.zonules;
        let mirror = |p: Point2<f64>| Point2::new(s * p.x, p.y);
        // Angles are computed on the right half and mirrored: θ ↦ π − θ.
        let mirror_angle = |t: f64| if s > 0.0 { t } else { PI - t };

        // Cornea.
        let ca = lay.cornea_anterior;
        let cp = lay.cornea_posterior;
        let t_ol = ca.param_of_x(ca.semi_diameter_m);
        let t_il = cp.param_of_x(cp.semi_diameter_m);
        let ol = self.point(mirror(Point2::new(
            ca.semi_diameter_m,
            (lay.r_outer.powi(2) - ca.semi_diameter_m.powi(2)).sqrt(),
        )));
        let il_right = cp.point(t_il);
        let il = self.point(mirror(il_right));
        self.curve(
            conic(ca, 0.0, s * t_ol),
            a,
            ol,
            [Some(Cornea), None],
            CurveClass::CorneaAnterior,
            "geometry.cornea_anterior_radius",
        );
        self.curve(
            conic(cp, 0.0, s * t_il),
            b_apex,
            il,
            [Some(Cornea), Some(Aqueous)],
            CurveClass::CorneaPosterior,
            "geometry.cornea_posterior_radius",
        );
        self.curve(
            segment(self.points[il], self.points[ol]),
            il,
            ol,
            [Some(Cornea), Some(Sclera)],
            CurveClass::Limbus,
            "geometry.cornea_diameter",
        );

        // Ciliary body: annular band from the inner limbus backwards.
        let r_i = lay.r_inner;
        let r_c = lay.r_ciliary;
        let phi_front = il_right.y.atan2(il_right.x);
        let y_back = il_right.y - g.ciliary_body_length.si();
        if y_back <= -r_i * 0.99 {
            return Err(err(
                "geometry.ciliary_body_length",
                format!(
                    "the ciliary body ({} long from the inner limbus) runs past the back of the globe",
                    mm(g.ciliary_body_length.si())
                ),
            ));
        }
        let phi_back = (y_back / r_i).asin();
        let cf_o = il;
        let cf_i = self.point(mirror(polar(r_c, phi_front)));
        let cb_o = self.point(mirror(polar(r_i, phi_back)));
        let cb_i = self.point(mirror(polar(r_c, phi_back)));
        self.curve(
            arc(r_i, mirror_angle(phi_front), mirror_angle(phi_back)),
            cf_o,
            cb_o,
            [Some(CiliaryBody), Some(Sclera)],
            CurveClass::Wall,
            "geometry.ciliary_body_length",
        );
        self.curve(
            segment(self.points[cf_o], self.points[cf_i]),
            cf_o,
            cf_i,
            [Some(CiliaryBody), Some(Aqueous)],
            CurveClass::Wall,
            "geometry.ciliary_body_length",
        );
        self.curve(
            segment(self.points[cb_o], self.points[cb_i]),
            cb_o,
            cb_i,
            [Some(CiliaryBody), Some(Vitreous)],
            CurveClass::Wall,
            "geometry.ciliary_body_length",
        );

        // Zonule roots on the ciliary face and attachments on the lens.
        let x_eq = lay.x_equator;
        let y_eq = lay.y_equator;
        let phi_eq = y_eq.atan2(x_eq + g.zonule_span.si());
        if !(phi_eq > phi_back && phi_eq < phi_front) {
            return Err(err(
                "geometry.ciliary_body_length",
                format!(
                    "the equatorial zonule root (y = {}) is not on the ciliary body face, which \
                     spans y = {} … {}",
                    mm(y_eq),
                    mm(r_c * phi_back.sin()),
                    mm(r_c * phi_front.sin())
                ),
            ));
        }
        let t = z.thickness.si();
        let half = 0.5 * t;
        let spacing = z.ciliary_attachment_spacing.si();
        if spacing < 2.0 * t {
            return Err(err(
                "zonules.ciliary_attachment_spacing",
                format!(
                    "zonule roots {} apart overlap: at least twice the band thickness ({}) is needed",
                    mm(spacing),
                    mm(2.0 * t)
                ),
            ));
        }
        // The zonules fan out from the ciliary face: the anterior root is level
        // with the lens equator (where the zonule span is measured), the
        // equatorial and posterior roots follow backwards along the face.
        let d_phi = spacing / r_c;
        let root_angles = [phi_eq - 2.0 * d_phi, phi_eq - d_phi, phi_eq];
        if root_angles[0] - (half + t) / r_c < phi_back {
            return Err(err(
                "zonules.ciliary_attachment_spacing",
                format!(
                    "the posterior zonule root falls off the back of the ciliary body: {} of face \
                     behind the equatorial plane, {} needed",
                    mm((phi_eq - phi_back) * r_c),
                    mm(2.0 * spacing + half + t)
                ),
            ));
        }
        let la = CurveShape::Conic {
            surface: lay.lens_anterior,
            t0: 0.0,
            t1: lay.lens_anterior.param_of_x(x_eq),
        };
        let lp = CurveShape::Conic {
            surface: lay.lens_posterior,
            t0: 0.0,
            t1: lay.lens_posterior.param_of_x(x_eq),
        };
        let lens = [&la, &lp];
        let t_eq = [la.t_range().1, lp.t_range().1];
        let attach = |shape: &CurveShape, te: f64, len: f64, field: &str, what: &str| {
            let total = shape.length_between(te, 0.0).abs();
            match shape.param_at_length(te, 0.0, len) {
                Some(tp) if len + t < total => Ok(tp),
                _ => Err(err(
                    field,
                    format!(
                        "the {what} zonule attachment ({} from the equator) does not fit on the \
                         {what} lens surface ({} from the equator to the vertex)",
                        mm(len),
                        mm(total)
                    ),
                )),
            }
        };
        let t_post = attach(
            &lp,
            t_eq[1],
            z.posterior_attachment.si(),
            "zonules.posterior_attachment",
            "posterior",
        )?;
        let t_ant = attach(
            &la,
            t_eq[0],
            z.anterior_attachment.si(),
            "zonules.anterior_attachment",
            "anterior",
        )?;
        let lens_points = [lp.point(t_post), Point2::new(x_eq, y_eq), la.point(t_ant)];
        let band_fields = [
            "zonules.posterior_attachment",
            "geometry.zonule_span",
            "zonules.anterior_attachment",
        ];
        let u_of = |surface: usize, tl: f64| {
            if surface == 1 {
                tl / t_eq[1]
            } else {
                2.0 - tl / t_eq[0]
            }
        };
        let mut edges: Vec<BandEdge> = Vec::with_capacity(6);
        for band in 0..3 {
            let pc = polar(r_c, root_angles[band]);
            let pl = lens_points[band];
            let reach = (pl - pc).norm();
            let dir = (pl - pc) / reach;
            let normal = Vector2::new(-dir.y, dir.x);
            // The centreline must not cross the lens before reaching its attachment.
            for shape in lens.iter() {
                let (t0, t1) = shape.t_range();
                for tc in shape.line_crossings(t0, t1, pc, dir) {
                    let lam = (shape.point(tc) - pc).dot(&dir);
                    if lam > 0.0 && lam < reach - 2.0 * t {
                        return Err(err(
                            band_fields[band],
                            format!(
                                "the {} zonule crosses the lens before reaching its attachment",
                                ["posterior", "equatorial", "anterior"][band]
                            ),
                        ));
                    }
                }
            }
            for offset in [-half, half] {
                let q = pc + normal * offset;
                // Ciliary circle: |q + λ d|² = r_c², the root nearest λ = 0.
                let qd = q.coords.dot(&dir);
                let disc = qd * qd - q.coords.norm_squared() + r_c * r_c;
                let lam_c = if disc >= 0.0 {
                    let r1 = -qd + disc.sqrt();
                    let r2 = -qd - disc.sqrt();
                    if r1.abs() < r2.abs() { r1 } else { r2 }
                } else {
                    f64::NAN
                };
                let pcil = q + dir * lam_c;
                let mut best: Option<(f64, usize, f64)> = None;
                for (k, shape) in lens.iter().enumerate() {
                    let (t0, t1) = shape.t_range();
                    for tc in shape.line_crossings(t0, t1, q, dir) {
                        let dist = (shape.point(tc) - (q + dir * reach)).norm();
                        if best.is_none_or(|(bd, _, _)| dist < bd) {
                            best = Some((dist, k, tc));
                        }
                    }
                }
                match best {
                    Some((dist, k, tl)) if dist < 4.0 * t && lam_c.is_finite() => {
                        edges.push(BandEdge {
                            band,
                            ciliary_angle: pcil.y.atan2(pcil.x),
                            lens_surface: k,
                            lens_t: tl,
                            u: u_of(k, tl),
                        });
                    }
                    _ => {
                        return Err(err(
                            band_fields[band],
                            format!(
                                "the {} zonule band cannot reach the lens from the ciliary body",
                                ["posterior", "equatorial", "anterior"][band]
                            ),
                        ));
                    }
                }
            }
        }
        // Each band's footprint on the ciliary face must stay on the face.
        for edge in &edges {
            let margin = t / r_c;
            if edge.ciliary_angle > phi_front - margin || edge.ciliary_angle < phi_back + margin {
                return Err(err(
                    "zonules.ciliary_attachment_spacing",
                    format!(
                        "the {} zonule band runs off the ciliary body face",
                        ["posterior", "equatorial", "anterior"][edge.band]
                    ),
                ));
            }
        }
        let mut by_u = edges.clone();
        by_u.sort_by(|p, q| p.u.total_cmp(&q.u));
        let mut by_angle = edges.clone();
        by_angle.sort_by(|p, q| p.ciliary_angle.total_cmp(&q.ciliary_angle));
        let order: Vec<usize> = by_u.iter().map(|e| e.band).collect();
        if order != [0, 0, 1, 1, 2, 2]
            || by_angle.iter().map(|e| e.band).collect::<Vec<_>>() != [0, 0, 1, 1, 2, 2]
        {
            return Err(err(
                "zonules.anterior_attachment",
                "the zonule bands overlap each other on the lens or on the ciliary body".into(),
            ));
        }
        // Pair each band edge's lens point with its ciliary point: the edge nearer
        // the back on the lens must also be nearer the back on the ciliary face.
        for band in 0..3 {
            let (l0, l1) = (by_u[2 * band], by_u[2 * band + 1]);
            let (c0, c1) = (by_angle[2 * band], by_angle[2 * band + 1]);
            if l0.ciliary_angle != c0.ciliary_angle || l1.ciliary_angle != c1.ciliary_angle {
                return Err(err(
                    band_fields[band],
                    "a zonule band is twisted between the ciliary body and the lens".into(),
                ));
            }
        }
        let mirror_t = |t: f64| s * t;
        let lens_key = |b: &mut Builder, surface: usize, tl: f64| {
            let p = lens[surface].point(tl);
            b.point(mirror(p))
        };
        let mut lens_ids = Vec::with_capacity(6);
        let mut cil_ids = Vec::with_capacity(6);
        for edge in &by_u {
            let lid = lens_key(self, edge.lens_surface, edge.lens_t);
            let cid = self.point(mirror(polar(r_c, edge.ciliary_angle)));
            lens_ids.push(lid);
            cil_ids.push(cid);
        }
        // Band edges: from the ciliary face to the lens.
        for (i, edge) in by_u.iter().enumerate() {
            let band_region = BAND_REGIONS[edge.band];
            let outside = STRIP_REGIONS[if i % 2 == 0 {
                2 * edge.band
            } else {
                2 * edge.band + 2
            }];
            self.curve(
                segment(self.points[cil_ids[i]], self.points[lens_ids[i]]),
                cil_ids[i],
                lens_ids[i],
                [Some(band_region), Some(outside)],
                CurveClass::Zonule,
                band_fields[edge.band],
            );
        }
        // Ciliary face pieces, from the back corner to the front corner.
        let mut face_nodes = vec![(cb_i, phi_back)];
        for (i, edge) in by_u.iter().enumerate() {
            face_nodes.push((cil_ids[i], edge.ciliary_angle));
        }
        face_nodes.push((cf_i, phi_front));
        for k in 0..7 {
            let (p0, a0) = face_nodes[k];
            let (p1, a1) = face_nodes[k + 1];
            self.curve(
                arc(r_c, mirror_angle(a0), mirror_angle(a1)),
                p0,
                p1,
                [Some(CiliaryBody), Some(STRIP_REGIONS[k])],
                if STRIP_REGIONS[k].is_zonule() {
                    CurveClass::Zonule
                } else {
                    CurveClass::Wall
                },
                "geometry.zonule_span",
            );
        }
        // Lens outline pieces, from E (u = 0) through the equator (u = 1) to D (u = 2).
        let equator = self.point(mirror(Point2::new(x_eq, y_eq)));
        let mut nodes: Vec<(usize, f64, usize)> = vec![(e, 0.0, 0)]; // (point, u, strip index)
        for (i, edge) in by_u.iter().enumerate() {
            nodes.push((lens_ids[i], edge.u, i + 1));
        }
        nodes.push((d, 2.0, 7));
        // Insert the equator in order; it continues the strip it falls into.
        let pos = nodes.partition_point(|n| n.1 < 1.0);
        let strip_at_eq = nodes[pos - 1].2;
        nodes.insert(pos, (equator, 1.0, strip_at_eq));
        let t_of_u = |u: f64| -> (usize, f64) {
            if u <= 1.0 {
                (1, u * t_eq[1])
            } else {
                (0, (2.0 - u) * t_eq[0])
            }
        };
        for k in 0..nodes.len() - 1 {
            let (p0, u0, strip) = nodes[k];
            let (p1, u1, _) = nodes[k + 1];
            // Each piece lies on one surface (the equator is a node).
            let surface = if u1 <= 1.0 { 1 } else { 0 };
            let ta = if u0 == 1.0 && surface == 0 {
                t_eq[0]
            } else {
                t_of_u(u0).1
            };
            let tb = if u1 == 1.0 && surface == 1 {
                t_eq[1]
            } else {
                t_of_u(u1).1
            };
            let sf = if surface == 0 {
                lay.lens_anterior
            } else {
                lay.lens_posterior
            };
            let region = STRIP_REGIONS[strip];
            self.curve(
                conic(sf, mirror_t(ta), mirror_t(tb)),
                p0,
                p1,
                [Some(Lens), Some(region)],
                if region.is_zonule() {
                    CurveClass::Zonule
                } else {
                    CurveClass::Lens
                },
                "geometry.lens_equatorial_diameter",
            );
        }
        Ok(SideIds {
            outer_limbus: ol,
            ciliary_back_outer: cb_o,
        })
    }
}

pub(crate) struct SideIds {
    outer_limbus: usize,
    ciliary_back_outer: usize,
}

fn polar(r: f64, phi: f64) -> Point2<f64> {
    Point2::new(r * phi.cos(), r * phi.sin())
}

fn arc(r: f64, t0: f64, t1: f64) -> CurveShape {
    CurveShape::Arc {
        center: Point2::origin(),
        radius_m: r,
        t0,
        t1,
    }
}

fn segment(a: Point2<f64>, b: Point2<f64>) -> CurveShape {
    CurveShape::Segment { a, b }
}

fn conic(surface: ConicSurface, t0: f64, t1: f64) -> CurveShape {
    CurveShape::Conic { surface, t0, t1 }
}
