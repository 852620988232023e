//! The lens suspension, measured: which regions touch the lens and the
//! zonule bands, how the fluid is split into closed cavities, the static
//! stiffness `k'` (N/m per metre of depth) of the lens under a uniform body
//! force, and the analytic band estimate it is compared with.
//!
//! Transient: [`lens_step_ringing`] switches the same load on at t = 0 and
//! records the lens centroid; the matrix pencil gives the lens mode (its
//! frequency includes the added mass of the fluid).
//!
//! Static solve: one θ = 1 step of the transient solver from rest with a
//! very long step (`STATIC_DT_S`), no rotation and no damping. With
//! `u¹ = Δt v¹` the momentum rows read `K u + (A/Δt) u + M u/Δt² − Bᵀp = F`,
//! so for Δt → ∞ this is static elasticity in which every fluid region is
//! an incompressible medium without shear stiffness (it carries pressure
//! only): the equilibrium of the lens on its suspension, inside closed
//! fluid cavities.
//!
//! Analytic estimate: each zonule band is a straight plane-strain bar of
//! thickness `t` and length `L` (area / t) at angle `β` to the load; its
//! axial stiffness per depth is `E t / ((1 − ν²) L)`, and a rigid lens
//! translated along `e` stretches it by `u·cos β`, so `k'_e = Σ E t cos²β /
//! ((1 − ν²) L)`. This neglects band bending (∝ (t/L)², 10⁻³ here), the
//! compliance of the lens and the ciliary body (E 1.5 and 11 MPa against the
//! 0.95 MPa band over 30× its cross-section) and the tilt that a
//! fore–aft asymmetric suspension couples to the translation.

use crate::mesh::{RegionKind, TriMesh};

use crate::fsi::FsiError;
use crate::fsi::locate::RigidFit;
use crate::fsi::params::{FsiParams, Material};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::solver::FsiSolver;
use crate::signal::pencil::{PencilParams, Ringing, dominant_ringing, matrix_pencil};

/// Step length of the static solve (s): viscous forces of the fluid scale
/// as `μ/Δt` and are 10⁻¹³ of the elastic ones at this value.
pub const STATIC_DT_S: f64 = 10.0;

/// One zonule band as meshed.
#[derive(Clone, Debug)]
pub struct BandSummary {
    pub region: String,
    /// Area-weighted centroid (m).
    pub centroid_m: [f64; 2],
    pub area_m2: f64,
    /// `area / thickness`: the band's centreline length.
    pub length_m: f64,
    /// Direction of the band's principal axis, angle to +x in [0°, 180°).
    pub angle_deg: f64,
    /// `√(12 λ_min / area)` with `λ_min` the minor principal value of the
    /// area-weighted spread of the triangle centroids: ≈ 0 for a straight
    /// band one element thick, of the order of its sagitta for a curved one.
    pub lateral_spread_m: f64,
    /// Regions sharing at least one vertex with the band, with the count.
    pub contacts: Vec<(String, usize)>,
}

/// Triangles selected by `keep`, grouped into components joined through shared edges.
pub fn edge_components(mesh: &TriMesh, keep: impl Fn(usize) -> bool) -> Vec<Vec<usize>> {
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut edge_owner = std::collections::HashMap::new();
    let mut parent: Vec<usize> = (0..mesh.triangles.len()).collect();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if !keep(t) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if let Some(&o) = edge_owner.get(&(a.min(b), a.max(b))) {
                let (ra, rb) = (root(&mut parent, t), root(&mut parent, o));
                parent[ra] = rb;
            } else {
                edge_owner.insert((a.min(b), a.max(b)), t);
            }
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for t in 0..mesh.triangles.len() {
        if keep(t) {
            let r = root(&mut parent, t);
            groups.entry(r).or_default().push(t);
        }
    }
    groups.into_values().collect()
}

/// Regions sharing vertices with the triangles `tris`, with the number of shared vertices.
pub fn contacts_of(mesh: &TriMesh, tris: &[usize]) -> Vec<(String, usize)> {
    let n = mesh.nodes.len();
    let mut mine = vec![false; n];
    let mut in_set = vec![false; mesh.triangles.len()];
    for &t in tris {
        in_set[t] = true;
        for &v in &mesh.triangles[t] {
            mine[v] = true;
        }
    }
    let mut other = vec![vec![false; n]; mesh.regions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if !in_set[t] {
            for &v in tri {
                other[mesh.triangle_region[t]][v] = true;
            }
        }
    }
    let mut out = Vec::new();
    for (r, marks) in other.iter().enumerate() {
        let shared = (0..n).filter(|&v| mine[v] && marks[v]).count();
        if shared > 0 {
            out.push((mesh.regions[r].name.clone(), shared));
        }
    }
    out
}

/// Regions sharing vertices with region `region`, with the number of shared vertices.
pub fn region_contacts(mesh: &TriMesh, region: usize) -> Vec<(String, usize)> {
    let tris: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&t| mesh.triangle_region[t] == region)
        .collect();
    contacts_of(mesh, &tris)
}

/// The zonule bands: each connected piece of a region whose name contains
/// `zonule` (the left and right bands of one region are separate pieces).
pub fn zonule_bands(mesh: &TriMesh, thickness_m: f64) -> Vec<BandSummary> {
    let mut out = Vec::new();
    for (r, info) in mesh.regions.iter().enumerate() {
        if !info.name.to_lowercase().contains("zonule") {
            continue;
        }
        for tris in edge_components(mesh, |t| mesh.triangle_region[t] == r) {
            let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
            let mut parts = Vec::new();
            for &t in &tris {
                let at = mesh.triangle_area_m2(t).abs();
                let c = mesh.triangles[t].iter().fold([0.0, 0.0], |s, &v| {
                    [s[0] + mesh.nodes[v].x / 3.0, s[1] + mesh.nodes[v].y / 3.0]
                });
                a += at;
                cx += at * c[0];
                cy += at * c[1];
                parts.push((at, c));
            }
            if a <= 0.0 {
                continue;
            }
            let (cx, cy) = (cx / a, cy / a);
            let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
            for (at, c) in &parts {
                let (dx, dy) = (c[0] - cx, c[1] - cy);
                sxx += at * dx * dx;
                sxy += at * dx * dy;
                syy += at * dy * dy;
            }
            let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
            let mean = 0.5 * (sxx + syy);
            let lambda_min = mean - (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
            out.push(BandSummary {
                region: info.name.clone(),
                centroid_m: [cx, cy],
                area_m2: a,
                length_m: a / thickness_m,
                angle_deg: angle.to_degrees().rem_euclid(180.0),
                lateral_spread_m: (12.0 * lambda_min.max(0.0) / a).sqrt(),
                contacts: contacts_of(mesh, &tris),
            });
        }
    }
    out
}

/// Connected fluid cavities (fluid triangles joined through shared
/// edges): `(region names, area m²)` per cavity, largest first.
pub fn fluid_cavities(mesh: &TriMesh) -> Vec<(Vec<String>, f64)> {
    let fluid = |t: usize| mesh.regions[mesh.triangle_region[t]].kind == RegionKind::Fluid;
    let mut v: Vec<(Vec<String>, f64)> = edge_components(mesh, fluid)
        .into_iter()
        .map(|tris| {
            let mut names: Vec<String> = Vec::new();
            let mut area = 0.0;
            for t in tris {
                let name = &mesh.regions[mesh.triangle_region[t]].name;
                if !names.contains(name) {
                    names.push(name.clone());
                }
                area += mesh.triangle_area_m2(t).abs();
            }
            (names, area)
        })
        .collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    v
}

/// Analytic suspension stiffness (N/m²) of straight bands for a rigid
/// lens translation along the unit vector `dir`.
pub fn band_stiffness_n_per_m2(
    bands: &[BandSummary],
    young_pa: f64,
    poisson: f64,
    thickness_m: f64,
    dir: [f64; 2],
) -> f64 {
    bands
        .iter()
        .map(|b| {
            let (s, c) = b.angle_deg.to_radians().sin_cos();
            let cos_b = c * dir[0] + s * dir[1];
            young_pa * thickness_m * cos_b * cos_b / ((1.0 - poisson * poisson) * b.length_m)
        })
        .sum()
}

/// Static response of the lens to a uniform acceleration load on it.
#[derive(Clone, Debug)]
pub struct StaticLensResponse {
    /// Lens mass per depth (kg/m).
    pub lens_mass_kg_per_m: f64,
    /// Displacement of the lens centroid (m) by the rigid fit.
    pub centroid_disp_m: [f64; 2],
    /// Rigid rotation of the lens (deg, counter-clockwise).
    pub tilt_deg: f64,
    /// `m'·|a| / (centroid displacement along a)` (N/m²).
    pub stiffness_n_per_m2: f64,
}

/// A solver for the lens alone loaded by the body force `ρ_lens · accel`
/// (every other region unloaded), without rotation, damping or convection,
/// with step `dt_s` and θ; plus the rigid fit of the lens, its pivot (the
/// area centroid) and its mass per depth.
struct LensLoad {
    solver: FsiSolver,
    fit: RigidFit,
    centroid_m: [f64; 2],
    mass_kg_per_m: f64,
}

fn lens_load(
    mesh: &TriMesh,
    params: &FsiParams,
    lens_region: &str,
    accel_m_s2: [f64; 2],
    dt_s: f64,
    theta: f64,
) -> Result<LensLoad, FsiError> {
    let region = crate::fsi::params::require_region(mesh, "lens region", lens_region)?;
    let rho = params
        .regions
        .iter()
        .find(|r| r.region == lens_region)
        .map(|r| match r.material {
            Material::Solid { density_kg_m3, .. } => density_kg_m3,
            _ => 0.0,
        })
        .unwrap_or(0.0);
    let mut p = params.clone();
    p.rotation = RotationProfile::None;
    p.damping = None;
    p.convection = false;
    p.geometric_nonlinearity = false;
    p.time.dt_s = dt_s;
    p.time.theta = theta;
    p.time.end_s = dt_s;
    p.time.output_interval_s = dt_s;
    // the divergence guard is for dynamics; a long static step puts in
    // work and stores it as elastic energy in one go
    p.energy_growth_limit = 1e300;
    let mut solver = FsiSolver::new(mesh, p)?;
    solver.set_extra_load(Box::new(move |_, _, r| {
        if r == region {
            [rho * accel_m_s2[0], rho * accel_m_s2[1]]
        } else {
            [0.0, 0.0]
        }
    }));
    let fit = RigidFit::for_region(mesh, region);
    let wsum: f64 = fit.weights.iter().sum();
    let mut c = [0.0; 2];
    for (w, x) in fit.weights.iter().zip(&fit.reference) {
        c[0] += w * x[0] / wsum;
        c[1] += w * x[1] / wsum;
    }
    Ok(LensLoad {
        solver,
        fit,
        centroid_m: c,
        mass_kg_per_m: rho * wsum,
    })
}

impl LensLoad {
    /// `(tilt rad, centroid displacement m)` of the current state.
    fn pose(&self) -> (f64, [f64; 2]) {
        self.fit
            .fit(&self.solver.state.u, self.solver.ops.n_v, self.centroid_m)
    }
}

/// Puts the body force `ρ_lens · accel` on the lens region only (every
/// other region unloaded), solves the static equilibrium (module doc) and
/// fits a rigid motion to the lens vertices.
pub fn static_lens_response(
    mesh: &TriMesh,
    params: &FsiParams,
    lens_region: &str,
    accel_m_s2: [f64; 2],
) -> Result<StaticLensResponse, FsiError> {
    let mut load = lens_load(mesh, params, lens_region, accel_m_s2, STATIC_DT_S, 1.0)?;
    load.solver.step()?;
    let (phi, d) = load.pose();
    let amag = accel_m_s2[0].hypot(accel_m_s2[1]).max(1e-300);
    let along = (d[0] * accel_m_s2[0] + d[1] * accel_m_s2[1]) / amag;
    let mass = load.mass_kg_per_m;
    Ok(StaticLensResponse {
        lens_mass_kg_per_m: mass,
        centroid_disp_m: d,
        tilt_deg: phi.to_degrees(),
        stiffness_n_per_m2: mass * amag / along,
    })
}

/// The lens mode seen in a transient run.
#[derive(Clone, Debug)]
pub struct LensRinging {
    /// Centroid displacement along the load (m) at every step, from t = Δt.
    pub disp_m: Vec<f64>,
    pub dt_s: f64,
    /// Dominant oscillating mode of `disp_m` (matrix pencil).
    pub ringing: Option<Ringing>,
}

/// Step load: the body force `ρ_lens · accel` switched on at t = 0 on the
/// lens at rest (no rotation, no damping: only the fluid viscosity
/// dissipates), `n_steps` Crank–Nicolson steps of `dt_s`; the centroid
/// displacement along the load rings about the static value at the lens
/// mode's frequency with the fluid's added mass. Crank–Nicolson lowers a
/// frequency `f` by the factor `atan(πfΔt)/(πfΔt)` (0.2 % at 270 Hz, 0.1 ms).
pub fn lens_step_ringing(
    mesh: &TriMesh,
    params: &FsiParams,
    lens_region: &str,
    accel_m_s2: [f64; 2],
    dt_s: f64,
    n_steps: usize,
) -> Result<LensRinging, FsiError> {
    let mut load = lens_load(mesh, params, lens_region, accel_m_s2, dt_s, 0.5)?;
    let amag = accel_m_s2[0].hypot(accel_m_s2[1]).max(1e-300);
    let mut disp_m = Vec::with_capacity(n_steps);
    for _ in 0..n_steps {
        load.solver.step()?;
        let (_, d) = load.pose();
        disp_m.push((d[0] * accel_m_s2[0] + d[1] * accel_m_s2[1]) / amag);
    }
    let ringing = matrix_pencil(&disp_m, dt_s, &PencilParams::default())
        .ok()
        .and_then(|m| dominant_ringing(&m));
    Ok(LensRinging {
        disp_m,
        dt_s,
        ringing,
    })
}
