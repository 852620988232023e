//! Sequential exact tracing of the four Purkinje paths through a posed eye.
//!
//! Rays are traced **from the camera into the eye and back out** (reversed
//! light): by reciprocity the ray that enters travelling −y (world) and,
//! after the sequence, passes through an LED is exactly the ray from that LED
//! that the telecentric camera accepts. Sequences (surface: event):
//!
//! ```text
//! P1: cornea front: reflect
//! P2: cornea front: refract in;  cornea back: reflect;  cornea front: refract out
//! P3: cornea front, cornea back: refract in;  lens front: reflect;  back out
//! P4: cornea front, cornea back, lens front: refract in;  lens back: reflect;  back out
//! ```
//!
//! The throughput is the product of the Fresnel transmittances (1 − R) of every
//! refraction and the reflectance R of the mirror surface (unpolarised light).

use super::conic::{PlacedConic, Vec3};
use super::interface::{fresnel_reflectance, reflect, refract, refract_with_reflectance};
use super::pose::{EyePose, PlanarRigid};
use super::prescription::{Prescription, SurfaceId};
use serde::{Deserialize, Serialize};

/// The four Purkinje images.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PurkinjeImage {
    P1,
    P2,
    P3,
    P4,
}

impl PurkinjeImage {
    pub const ALL: [PurkinjeImage; 4] = [
        PurkinjeImage::P1,
        PurkinjeImage::P2,
        PurkinjeImage::P3,
        PurkinjeImage::P4,
    ];

    /// The surface that acts as the mirror.
    pub fn mirror(self) -> SurfaceId {
        SurfaceId::ALL[self as usize]
    }

    /// Number of surface events on the path (2 m + 1 for mirror index m).
    pub fn event_count(self) -> usize {
        2 * (self as usize) + 1
    }

    /// The `i`-th event: which surface, and whether it is the reflection.
    #[inline]
    pub fn event(self, i: usize) -> (usize, bool) {
        let m = self as usize;
        if i < m {
            (i, false)
        } else if i == m {
            (m, true)
        } else {
            (2 * m - i, false)
        }
    }
}

/// Why a ray did not complete its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceFailure {
    /// The ray missed a surface (outside its clear aperture or the conic).
    Missed(SurfaceId),
    /// Total internal reflection where a refraction was needed.
    TotalInternalReflection(SurfaceId),
}

/// A ray (origin, unit direction).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
}

/// The result of one sequential trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TracedRay {
    /// The ray after the last surface (leaving the eye).
    pub exit: Ray,
    /// Product of Fresnel factors along the path.
    pub throughput: f64,
}

/// The four surfaces placed in the world frame for one pose.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedEye {
    pub surfaces: [PlacedConic; 4],
    /// Indices: [air, cornea, aqueous, lens, vitreous]; medium `i` is in front of surface `i`.
    pub media: [f64; 5],
    /// world_from_eye of this pose.
    pub world_from_eye: PlanarRigid,
    /// A plane (world y) in front of the whole eye where camera rays start, m.
    pub start_y_m: f64,
}

impl PlacedEye {
    pub fn new(rx: &Prescription, pose: &EyePose) -> PlacedEye {
        let pivot = Vec3::new(0.0, rx.pivot.y_m, 0.0);
        let mut eye_from_lens = PlanarRigid::rotation_about(pivot, pose.lens.tilt_rad);
        eye_from_lens.shift = Vec3::new(pose.lens.decentration_m, 0.0, 0.0);
        let center = Vec3::new(rx.rotation_center_m[0], rx.rotation_center_m[1], 0.0);
        let world_from_eye = PlanarRigid::rotation_about(center, pose.globe_rad);
        let surfaces = rx.surfaces.map(|s| {
            let mut vertex = Vec3::new(0.0, s.vertex_y_m, 0.0);
            let mut axis = Vec3::new(0.0, -1.0, 0.0);
            if s.id.is_lens() {
                vertex = eye_from_lens.apply(&vertex);
                axis = eye_from_lens.rotate_vector(&axis);
            }
            PlacedConic {
                vertex: world_from_eye.apply(&vertex),
                axis: world_from_eye.rotate_vector(&axis),
                curvature: s.curvature_per_m(),
                conic: s.conic,
                semi_diameter: s.semi_diameter_m,
            }
        });
        let reach = (Vec3::new(0.0, rx.cornea_apex_y_m, 0.0) - center).norm();
        PlacedEye {
            surfaces,
            media: [
                rx.index_air,
                rx.index_cornea,
                rx.index_aqueous,
                rx.index_lens,
                rx.index_vitreous,
            ],
            world_from_eye,
            start_y_m: center.y + reach + 1e-3,
        }
    }

    /// Trace `ray` (reversed light, from the camera side) along the path of `image`.
    /// `record`, when given, receives every surface point in order.
    #[inline]
    pub fn trace(
        &self,
        image: PurkinjeImage,
        ray: &Ray,
        record: Option<&mut Vec<Vec3>>,
    ) -> Result<TracedRay, TraceFailure> {
        self.trace_impl::<true>(image, ray, record)
    }

    /// [`Self::trace`] without the Fresnel factors (throughput stays 1): the
    /// geometry alone, for the root finder's inner loop.
    #[inline]
    pub fn trace_geometry(
        &self,
        image: PurkinjeImage,
        ray: &Ray,
    ) -> Result<TracedRay, TraceFailure> {
        self.trace_impl::<false>(image, ray, None)
    }

    #[inline]
    fn trace_impl<const FRESNEL: bool>(
        &self,
        image: PurkinjeImage,
        ray: &Ray,
        mut record: Option<&mut Vec<Vec3>>,
    ) -> Result<TracedRay, TraceFailure> {
        let mut o = ray.origin;
        let mut d = ray.dir;
        let mut throughput = 1.0;
        let m = image as usize;
        for i in 0..image.event_count() {
            let (si, is_mirror) = image.event(i);
            let surface = &self.surfaces[si];
            let id = SurfaceId::ALL[si];
            let (_, p) = surface.intersect(&o, &d).ok_or(TraceFailure::Missed(id))?;
            let n = surface.normal(&p);
            if let Some(points) = record.as_deref_mut() {
                points.push(p);
            }
            if is_mirror {
                if FRESNEL {
                    throughput *= fresnel_reflectance(&d, &n, self.media[si], self.media[si + 1]);
                }
                d = reflect(&d, &n);
            } else {
                // Going in (i < m): from medium si to si + 1; coming out: the reverse.
                let (n1, n2) = if i < m {
                    (self.media[si], self.media[si + 1])
                } else {
                    (self.media[si + 1], self.media[si])
                };
                let tir = TraceFailure::TotalInternalReflection(id);
                if FRESNEL {
                    let (dn, r) = refract_with_reflectance(&d, &n, n1, n2).ok_or(tir)?;
                    throughput *= 1.0 - r;
                    d = dn;
                } else {
                    d = refract(&d, &n, n1, n2).ok_or(tir)?;
                }
            }
            o = p;
        }
        Ok(TracedRay {
            exit: Ray { origin: o, dir: d },
            throughput,
        })
    }

    /// The camera ray at lateral world position (x, z), travelling −y.
    #[inline]
    pub fn camera_ray(&self, x_m: f64, z_m: f64) -> Ray {
        Ray {
            origin: Vec3::new(x_m, self.start_y_m, z_m),
            dir: Vec3::new(0.0, -1.0, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn eye(pose: EyePose) -> PlacedEye {
        PlacedEye::new(
            &Prescription::from_scene(&Scene::porcine_default()).unwrap(),
            &pose,
        )
    }

    #[test]
    fn event_sequences_are_symmetric() {
        let seq: Vec<_> = (0..PurkinjeImage::P4.event_count())
            .map(|i| PurkinjeImage::P4.event(i))
            .collect();
        assert_eq!(
            seq,
            vec![
                (0, false),
                (1, false),
                (2, false),
                (3, true),
                (2, false),
                (1, false),
                (0, false)
            ]
        );
        assert_eq!(PurkinjeImage::P1.event(0), (0, true));
    }

    #[test]
    fn axial_rays_return_along_the_axis_with_normal_incidence_fresnel() {
        let e = eye(EyePose::default());
        let n = e.media;
        let r = |a: f64, b: f64| ((a - b) / (a + b)).powi(2);
        let t = |a: f64, b: f64| 1.0 - r(a, b);
        let expected = [
            r(n[0], n[1]),
            t(n[0], n[1]).powi(2) * r(n[1], n[2]),
            (t(n[0], n[1]) * t(n[1], n[2])).powi(2) * r(n[2], n[3]),
            (t(n[0], n[1]) * t(n[1], n[2]) * t(n[2], n[3])).powi(2) * r(n[3], n[4]),
        ];
        for (image, want) in PurkinjeImage::ALL.into_iter().zip(expected) {
            let out = e.trace(image, &e.camera_ray(0.0, 0.0), None).unwrap();
            assert!((out.exit.dir - Vec3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
            assert!(out.exit.origin.x.abs() < 1e-15);
            assert!(
                (out.throughput - want).abs() < 1e-15 * want.max(1e-3),
                "{image:?}"
            );
        }
    }

    #[test]
    fn ray_outside_the_cornea_misses() {
        let e = eye(EyePose::default());
        assert_eq!(
            e.trace(PurkinjeImage::P1, &e.camera_ray(0.008, 0.0), None),
            Err(TraceFailure::Missed(SurfaceId::CorneaAnterior))
        );
    }
}
