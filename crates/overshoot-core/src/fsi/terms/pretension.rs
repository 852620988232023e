//! # Term: the resting tension of pre-stressed bands (zonular pretension)
//!
//! A band (a zonule, a strip) carries its resting tension along its length:
//! `σ₀ = s t⊗t` with `t` the band's unit direction. Each connected piece of
//! a pre-stressed region (triangles sharing edges) is taken as one band, and
//! `t` is the long principal axis of its triangle centroids — exact for a
//! straight band, the mean direction for a gently curved one. Linearised
//! about that pre-stressed equilibrium it adds the initial-stress stiffness
//! `∫ s (t·∇w)·(t·∇u)` ([`crate::fem::local::fibre_tension_p2`]): it
//! stiffens the band against turning (transverse deflection), as a taut
//! string, and leaves the rotation of its cross-sections alone (an
//! isotropic `s I` would also resist that and overstiffen a bending band:
//! measured 36 % on the strip test at s = 1 kPa). The pre-stress itself is
//! assumed balanced by what the model leaves out (ciliary tone), so it
//! applies no load.
//!
//! * Parameters: [`FsiParams::prestress`] ([`RegionPrestress`] per region);
//!   scenes set every zonule region from `zonules.pretension`, case files
//!   with `[[prestress]]`.
//! * Energy: part of the elastic energy (it is a stiffness).
//! * Reduced model: projected (it is in `K`; the fast parametric model
//!   keeps it as an affine piece in `s`).
//! * Verified by `fsi::prestress_tests` (a taut string's transverse
//!   frequency) and the strip test.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::{ElementBlock, FsiTerm, ReducedSupport, SceneKeyDoc, TermEnergy, TermEntry, TermInput};
use crate::fem::element::QuadPoint;
use crate::fem::local::fibre_tension_p2;
use crate::fsi::params::{FsiParams, Material, ParamError, range, require_region};
use crate::mesh::TriMesh;
use crate::scene::Scene;

/// A fibre tension `σ₀ = s t⊗t` carried by a solid region in the reference
/// state (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionPrestress {
    pub region: String,
    /// Tension (Pa), ≥ 0.
    pub stress_pa: f64,
}

pub const ENTRY: TermEntry = TermEntry {
    name: "pretension",
    summary: "resting fibre tension of pre-stressed bands: initial-stress stiffness s (t·∇w)(t·∇u)",
    scene_keys: &[SceneKeyDoc {
        key: "zonules.pretension",
        unit: "Pa",
        help: "Resting tension of the zonular bands along their length (0 = slack)",
    }],
    reduced: ReducedSupport::Projected,
    validate,
    from_scene,
    build,
};

/// Checked against the mesh only (the regions must exist and be solid).
fn validate(params: &FsiParams, mesh: Option<&TriMesh>) -> Result<(), ParamError> {
    let Some(mesh) = mesh else {
        return Ok(());
    };
    for ps in &params.prestress {
        require_region(mesh, "prestress.region", &ps.region)?;
        let solid = params
            .material(&ps.region)
            .is_some_and(|m| matches!(m, Material::Solid { .. }));
        range(
            format!("prestress[{}].stress_pa", ps.region),
            ps.stress_pa,
            solid && ps.stress_pa >= 0.0,
            "a tension ≥ 0 Pa in a solid region",
        )?;
    }
    Ok(())
}

/// Whether a (lower-cased) mesh region name is one of the zonule bands,
/// which take the scene's `[zonules]` material and pretension.
pub fn is_zonule_region(lower_name: &str) -> bool {
    lower_name.contains("zonule")
}

/// Every zonule region carries `zonules.pretension` (none when 0).
fn from_scene(scene: &Scene, mesh: &TriMesh, params: &mut FsiParams) {
    let s = scene.zonules.pretension.si();
    params.prestress = if s <= 0.0 {
        Vec::new()
    } else {
        mesh.regions
            .iter()
            .filter(|r| is_zonule_region(&r.name.to_lowercase()))
            .map(|r| RegionPrestress {
                region: r.name.clone(),
                stress_pa: s,
            })
            .collect()
    };
}

fn build(input: &TermInput) -> Option<Box<dyn FsiTerm>> {
    let (mesh, params) = (input.mesh, input.params);
    if params.prestress.iter().all(|p| p.stress_pa <= 0.0) {
        return None;
    }
    let stress_pa: Vec<f64> = (0..mesh.triangles.len())
        .map(|t| {
            params
                .prestress
                .iter()
                .filter(|p| mesh.region_index(&p.region) == Some(mesh.triangle_region[t]))
                .map(|p| p.stress_pa)
                .sum()
        })
        .collect();
    let regions: Vec<usize> = params
        .prestress
        .iter()
        .filter_map(|p| mesh.region_index(&p.region))
        .collect();
    Some(Box::new(PretensionTerm {
        stress_pa,
        fibre_direction: fibre_directions(mesh, &regions),
    }))
}

/// Pretension in a solver: the tension and fibre direction per triangle.
struct PretensionTerm {
    /// `s` (Pa) per triangle, 0 where none.
    stress_pa: Vec<f64>,
    fibre_direction: Vec<Option<[f64; 2]>>,
}

impl FsiTerm for PretensionTerm {
    fn name(&self) -> &'static str {
        ENTRY.name
    }

    fn solid_element_stiffness(&self, t: usize, qps: &[QuadPoint]) -> Option<ElementBlock> {
        match (self.stress_pa[t], self.fibre_direction[t]) {
            (s, Some(dir)) if s > 0.0 => Some(fibre_tension_p2(qps, s, dir)),
            _ => None,
        }
    }

    fn energy(&self) -> TermEnergy {
        TermEnergy::StoredInElastic
    }
}

/// Unit fibre direction per triangle of the listed regions (`None` elsewhere).
pub fn fibre_directions(mesh: &TriMesh, regions: &[usize]) -> Vec<Option<[f64; 2]>> {
    let nt = mesh.triangles.len();
    let in_set = |t: usize| regions.contains(&mesh.triangle_region[t]);
    // union–find over triangles of the same region that share an edge
    let mut parent: Vec<usize> = (0..nt).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut edge_owner: HashMap<(usize, usize), usize> = HashMap::new();
    for t in (0..nt).filter(|&t| in_set(t)) {
        let tri = mesh.triangles[t];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            match edge_owner.get(&key) {
                Some(&o) if mesh.triangle_region[o] == mesh.triangle_region[t] => {
                    let (ra, rb) = (root(&mut parent, o), root(&mut parent, t));
                    parent[ra] = rb;
                }
                Some(_) => {}
                None => {
                    edge_owner.insert(key, t);
                }
            }
        }
    }
    let centroid = |t: usize| {
        let [a, b, c] = mesh.triangles[t].map(|n| mesh.nodes[n]);
        [(a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0]
    };
    // per piece: mean and second moments of the centroids
    let mut moments: HashMap<usize, [f64; 6]> = HashMap::new();
    for t in (0..nt).filter(|&t| in_set(t)) {
        let r = root(&mut parent, t);
        let c = centroid(t);
        let m = moments.entry(r).or_insert([0.0; 6]);
        m[0] += 1.0;
        m[1] += c[0];
        m[2] += c[1];
        m[3] += c[0] * c[0];
        m[4] += c[0] * c[1];
        m[5] += c[1] * c[1];
    }
    let axis: HashMap<usize, [f64; 2]> = moments
        .into_iter()
        .map(|(r, m)| {
            let n = m[0];
            let (mx, my) = (m[1] / n, m[2] / n);
            let (sxx, sxy, syy) = (m[3] / n - mx * mx, m[4] / n - mx * my, m[5] / n - my * my);
            // long principal axis of [[sxx, sxy], [sxy, syy]]
            let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
            (r, [angle.cos(), angle.sin()])
        })
        .collect();
    (0..nt)
        .map(|t| in_set(t).then(|| axis[&root(&mut parent, t)]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::test_meshes::{rectangle, region};
    use crate::mesh::RegionKind;

    #[test]
    fn a_strip_gets_its_long_axis_as_fibre_direction() {
        // strips along x (10 × 1 mm) and along y (1 × 10 mm)
        for (nx, ny, lx, ly, along) in [(20, 2, 10e-3, 1e-3, 0), (2, 20, 1e-3, 10e-3, 1)] {
            let regions = vec![region("band", RegionKind::Solid)];
            let mesh = rectangle(nx, ny, lx, ly, regions, |_| 0);
            for d in fibre_directions(&mesh, &[0]) {
                let d = d.expect("in the region");
                assert!((d[along].abs() - 1.0).abs() < 1e-12, "{d:?}");
                assert!(d[1 - along].abs() < 1e-12, "{d:?}");
            }
            assert!(fibre_directions(&mesh, &[]).iter().all(Option::is_none));
        }
    }
}
