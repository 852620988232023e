//! The optical prescription derived from a [`Scene`]: four conic surfaces,
//! the media between them, the pivot points, the LEDs and the camera.
//!
//! The surfaces come from [`crate::geometry::EyeGeometry`] (the same section the
//! mesh is built from), so one edit of the scene changes mechanics and optics
//! together; this module adds the media, the pivot, the LEDs and the camera.
//! The formulas below are those of `geometry/` and are re-checked here by hand
//! calculations in the tests.
//!
//! # Frame and signs
//! Eye frame as in the scene: origin at the scleral centre, +y along the optical
//! axis towards the cornea and the camera, +x to the camera's right, z up.
//! Each surface is a conic of revolution about the eye's y axis, written in the
//! depth coordinate `t = y_vertex − y` (pointing *into* the eye, the direction of
//! the light coming from the LEDs) and the radial distance `r`:
//!
//! ```text
//! t(r) = c r² / (1 + sqrt(1 − (1 + k) c² r²)),      c = 1/R
//! ```
//!
//! `R` is signed like in Zemax/OpticStudio for light travelling into the eye:
//! `R > 0` when the centre of curvature lies deeper in the eye (cornea, anterior
//! lens), `R < 0` when it lies in front (posterior lens). `k` is the conic
//! constant (0 sphere, −1 paraboloid, < −1 hyperboloid, > 0 oblate ellipsoid).
//!
//! # Derived positions (metres, eye frame)
//! - Anterior corneal apex: the anterior surface meets the outer scleral circle
//!   (radius `Rs`) at the half-chord `d/2 = cornea_diameter/2`, so
//!   `apex_y = sqrt(Rs² − (d/2)²) + t_cornea(d/2)`.
//! - Posterior corneal vertex: `apex_y − cornea_central_thickness`.
//! - Point D (anterior lens vertex): posterior corneal vertex − `anterior_chamber_depth`.
//! - Point E (posterior lens vertex): D − `lens_thickness`; equator plane at
//!   `D − lens_anterior_depth`.
//! - Lens conics: each lens surface passes through the equator, semi-diameter
//!   `h = lens_equatorial_diameter/2`, at sag `z` (`lens_anterior_depth` for the
//!   front, `lens_thickness − lens_anterior_depth` for the back):
//!   `h² − 2 R z + (1 + k) z² = 0`, i.e. `k = (2 R z − h²)/z² − 1` (the same with
//!   magnitudes or with signed R and z).
//! - Clear semi-diameters: anterior cornea `d/2` (the outer limbus), posterior
//!   cornea the inner limbus (where it meets the inner scleral circle), lens
//!   surfaces the equatorial half-diameter.
//! - Pivots (probe points of the study, all on the axis): A anterior corneal
//!   apex, B posterior corneal apex, C lens centre (equatorial plane), D
//!   anterior lens vertex, E posterior lens vertex.
//!
//! # LEDs (world frame = eye frame at globe angle 0)
//! LED `i` sits at `(ρ cos φᵢ, apex_y + distance, ρ sin φᵢ)` with
//! `φᵢ = arc_start + i·arc/(n−1)` (`arc/n` for a full ring), `ρ = ring_radius`.

use super::error::OpticsError;
use crate::geometry::{ConicSurface, EyeGeometry};
use crate::scene::Scene;
use serde::Serialize;

/// Which of the four optical surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceId {
    CorneaAnterior,
    CorneaPosterior,
    LensAnterior,
    LensPosterior,
}

impl SurfaceId {
    pub const ALL: [SurfaceId; 4] = [
        SurfaceId::CorneaAnterior,
        SurfaceId::CorneaPosterior,
        SurfaceId::LensAnterior,
        SurfaceId::LensPosterior,
    ];

    /// Whether the surface moves with the lens pose.
    pub fn is_lens(self) -> bool {
        matches!(self, SurfaceId::LensAnterior | SurfaceId::LensPosterior)
    }
}

/// One rotationally symmetric conic surface, in the eye frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Surface {
    pub id: SurfaceId,
    /// Vertex position on the eye's optical axis (y, eye frame), m.
    pub vertex_y_m: f64,
    /// Signed apical radius, m (see the module doc for the sign).
    pub radius_m: f64,
    /// Conic constant k.
    pub conic: f64,
    /// Clear semi-diameter (radial), m: rays beyond it miss the surface.
    pub semi_diameter_m: f64,
    /// Index on the camera side (in front of the surface).
    pub index_front: f64,
    /// Index on the eye side (behind the surface).
    pub index_back: f64,
}

impl Surface {
    /// Apical curvature c = 1/R, 1/m.
    pub fn curvature_per_m(&self) -> f64 {
        1.0 / self.radius_m
    }
}

/// A tilt pivot: the probe point about which lens tilt is applied.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pivot {
    /// Probe point name, `A`–`E`.
    pub name: String,
    /// Position on the eye axis (y, eye frame), m.
    pub y_m: f64,
}

/// Everything the tracer needs, in SI units and the eye frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prescription {
    /// Front to back: anterior cornea, posterior cornea, anterior lens, posterior lens.
    pub surfaces: [Surface; 4],
    pub wavelength_m: f64,
    pub index_air: f64,
    pub index_cornea: f64,
    pub index_aqueous: f64,
    pub index_lens: f64,
    pub index_vitreous: f64,
    /// Anterior corneal apex (y), m.
    pub cornea_apex_y_m: f64,
    /// Point D, anterior lens vertex (y), m.
    pub point_d_y_m: f64,
    /// Point E, posterior lens vertex (y), m.
    pub point_e_y_m: f64,
    /// Lens equatorial plane (y), m.
    pub lens_equator_y_m: f64,
    /// Tilt pivot (on the axis), from `optics.tilt_pivot`.
    pub pivot: Pivot,
    /// Globe rotation centre (x, y), eye frame, m.
    pub rotation_center_m: [f64; 2],
    /// LED positions in the world (camera) frame, m.
    pub leds_m: Vec<[f64; 3]>,
    /// The plane of the LEDs (world y), m.
    pub led_plane_y_m: f64,
    /// Sensor size / object size of the telecentric lens.
    pub magnification: f64,
    /// Sensor pixel pitch, m.
    pub pixel_pitch_m: f64,
}

/// Sag `t(r)` of a conic with curvature `c` and conic constant `k`, or `None`
/// beyond the conic's reach (`(1+k) c² r² > 1`).
pub fn conic_sag(c: f64, k: f64, r: f64) -> Option<f64> {
    let arg = 1.0 - (1.0 + k) * c * c * r * r;
    if arg < 0.0 {
        return None;
    }
    Some(c * r * r / (1.0 + arg.sqrt()))
}

impl Prescription {
    /// Build the prescription from a validated scene.
    pub fn from_scene(scene: &Scene) -> Result<Prescription, OpticsError> {
        let o = &scene.optics;
        let geometry =
            EyeGeometry::from_scene(scene).map_err(|e| OpticsError::InvalidGeometry {
                field: e.field,
                reason: e.reason,
            })?;
        let cornea = geometry.cornea_surfaces();
        let lens = geometry.lens_surfaces();
        let probes = geometry.probes;
        let apex_y = probes.a.y;
        let d_y = probes.d.y;
        let e_y = probes.e.y;
        let equator_y = probes.c.y;
        let from_geometry = |id: SurfaceId, c: &ConicSurface, front: f64, back: f64| Surface {
            id,
            vertex_y_m: c.vertex_y_m,
            radius_m: c.radius_m,
            conic: c.conic_constant,
            semi_diameter_m: c.semi_diameter_m,
            index_front: front,
            index_back: back,
        };
        let (n_air, n_c, n_aq, n_l, n_v) = (
            o.index_air,
            o.index_cornea,
            o.index_aqueous,
            o.index_lens,
            o.index_vitreous,
        );
        let surfaces = [
            from_geometry(SurfaceId::CorneaAnterior, &cornea.anterior, n_air, n_c),
            from_geometry(SurfaceId::CorneaPosterior, &cornea.posterior, n_c, n_aq),
            from_geometry(SurfaceId::LensAnterior, &lens.anterior, n_aq, n_l),
            from_geometry(SurfaceId::LensPosterior, &lens.posterior, n_l, n_v),
        ];
        let pivot_y = match o.tilt_pivot.as_str() {
            "A" => apex_y,
            "B" => probes.b.y,
            "C" => equator_y,
            "D" => d_y,
            "E" => e_y,
            other => return Err(OpticsError::UnsupportedPivot(other.to_string())),
        };
        let il = &o.illuminator;
        let n = il.led_count as usize;
        let arc = il.arc.si();
        let full_ring = arc >= std::f64::consts::TAU - 1e-9;
        let step = match (n, full_ring) {
            (0 | 1, _) => 0.0,
            (_, true) => arc / n as f64,
            (_, false) => arc / (n - 1) as f64,
        };
        let rho = il.ring_radius.si();
        let led_plane_y = apex_y + il.distance.si();
        let leds_m = (0..n)
            .map(|i| {
                let phi = il.arc_start.si() + step * i as f64;
                [rho * phi.cos(), led_plane_y, rho * phi.sin()]
            })
            .collect();
        Ok(Prescription {
            surfaces,
            wavelength_m: o.wavelength.si(),
            index_air: n_air,
            index_cornea: n_c,
            index_aqueous: n_aq,
            index_lens: n_l,
            index_vitreous: n_v,
            cornea_apex_y_m: apex_y,
            point_d_y_m: d_y,
            point_e_y_m: e_y,
            lens_equator_y_m: equator_y,
            pivot: Pivot {
                name: o.tilt_pivot.clone(),
                y_m: pivot_y,
            },
            rotation_center_m: [geometry.rotation_center.x, geometry.rotation_center.y],
            leds_m,
            led_plane_y_m: led_plane_y,
            magnification: scene.camera.magnification,
            pixel_pitch_m: scene.camera.pixel_pitch.si(),
        })
    }

    pub fn surface(&self, id: SurfaceId) -> &Surface {
        &self.surfaces[id as usize]
    }

    /// Pixel size at the eye, m.
    pub fn pixel_at_eye_m(&self) -> f64 {
        self.pixel_pitch_m / self.magnification
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_rx() -> Prescription {
        Prescription::from_scene(&Scene::porcine_default()).unwrap()
    }

    #[test]
    fn default_positions_follow_the_documented_formulas() {
        let p = default_rx();
        // Hand calculation for the default scene (mm): sqrt(11.2² − 7²) + 8.2 − sqrt(8.2² − 7²).
        let apex = (11.2f64.powi(2) - 49.0).sqrt() + 8.2 - (8.2f64.powi(2) - 49.0).sqrt();
        assert!((p.cornea_apex_y_m * 1e3 - apex).abs() < 1e-12);
        assert!((p.point_d_y_m * 1e3 - (apex - 0.9 - 2.0)).abs() < 1e-12);
        assert!((p.point_e_y_m * 1e3 - (apex - 0.9 - 2.0 - 7.4)).abs() < 1e-12);
        assert_eq!(p.pivot.y_m, p.point_d_y_m);
        // k = (2 R z − h²)/z² − 1 by hand: front 23/9 − 1, back (48.4 − 25)/19.36 − 1.
        assert!((p.surfaces[2].conic - (23.0 / 9.0 - 1.0)).abs() < 1e-12);
        assert!((p.surfaces[3].conic - (23.4 / 19.36 - 1.0)).abs() < 1e-12);
        assert!(p.surfaces[3].radius_m < 0.0);
    }

    #[test]
    fn lens_surfaces_pass_through_the_equator() {
        let p = default_rx();
        let h = 5e-3;
        let front = &p.surfaces[2];
        let back = &p.surfaces[3];
        let t_front = conic_sag(front.curvature_per_m(), front.conic, h).unwrap();
        let t_back = conic_sag(back.curvature_per_m(), back.conic, h).unwrap();
        assert!((front.vertex_y_m - t_front - p.lens_equator_y_m).abs() < 1e-12);
        assert!((back.vertex_y_m - t_back - p.lens_equator_y_m).abs() < 1e-12);
    }

    #[test]
    fn anterior_cornea_meets_the_scleral_circle_at_the_limbus() {
        let p = default_rx();
        let s = &p.surfaces[0];
        let half = s.semi_diameter_m;
        let y = s.vertex_y_m - conic_sag(s.curvature_per_m(), s.conic, half).unwrap();
        assert!(((half * half + y * y).sqrt() - 11.2e-3).abs() < 1e-12);
    }

    #[test]
    fn leds_lie_on_the_semicircle_in_the_led_plane() {
        let p = default_rx();
        assert_eq!(p.leds_m.len(), 7);
        for led in &p.leds_m {
            assert!((led[0].hypot(led[2]) - 0.030).abs() < 1e-12);
            assert!((led[1] - p.cornea_apex_y_m - 0.120).abs() < 1e-12);
            assert!(led[2] >= -1e-15);
        }
        assert!((p.leds_m[6][0] + 0.030).abs() < 1e-12);
    }

    #[test]
    fn every_probe_point_can_be_the_pivot() {
        let mut scene = Scene::porcine_default();
        let d = default_rx();
        for (name, y) in [
            ("A", d.cornea_apex_y_m),
            ("B", d.surfaces[1].vertex_y_m),
            ("C", d.lens_equator_y_m),
            ("E", d.point_e_y_m),
        ] {
            scene.optics.tilt_pivot = name.into();
            assert_eq!(Prescription::from_scene(&scene).unwrap().pivot.y_m, y);
        }
    }

    #[test]
    fn surfaces_are_the_geometry_surfaces() {
        let scene = Scene::porcine_default();
        let g = EyeGeometry::from_scene(&scene).unwrap();
        let p = Prescription::from_scene(&scene).unwrap();
        let pairs = [
            g.cornea_surfaces().anterior,
            g.cornea_surfaces().posterior,
            g.lens_surfaces().anterior,
            g.lens_surfaces().posterior,
        ];
        for (s, c) in p.surfaces.iter().zip(pairs) {
            assert_eq!(
                (s.vertex_y_m, s.radius_m, s.conic, s.semi_diameter_m),
                (
                    c.vertex_y_m,
                    c.radius_m,
                    c.conic_constant,
                    c.semi_diameter_m
                )
            );
        }
    }

    #[test]
    fn unknown_pivot_is_a_typed_error() {
        let mut scene = Scene::porcine_default();
        scene.optics.tilt_pivot = "X".into();
        assert!(matches!(
            Prescription::from_scene(&scene),
            Err(OpticsError::UnsupportedPivot(_))
        ));
    }

    #[test]
    fn lens_too_flat_to_reach_the_equator_is_a_typed_error() {
        let mut scene = Scene::porcine_default();
        // The vertex branch reaches (h, z) only if h² ≥ R z: R 10 mm, z 3 mm, h 5 mm fails.
        scene.geometry.lens_anterior_radius =
            crate::scene::quantity::Quantity::new(10.0, "mm").unwrap();
        assert!(matches!(
            Prescription::from_scene(&scene),
            Err(OpticsError::InvalidGeometry { .. })
        ));
    }
}
