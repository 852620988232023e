//! # Term: a gel humor — elastic shear stiffness of a fluid region
//!
//! A fresh vitreous is not a Newtonian liquid but a dilute collagen–
//! hyaluronan gel with a shear modulus of a few pascals (porcine and bovine
//! vitreous: storage moduli G′ ≈ 1–10 Pa at 1–10 Hz, Nickerson et al. 2008,
//! J. Biomech. 41:1840; Sharif-Kashani et al. 2011, J. Biomech. Eng.
//! 133:084502). Modelled as a Kelvin–Voigt gel: the region's stress is
//!
//! ```text
//! σ = 2G ε(u) + 2μ ε(v) − p I,   ∇·v = 0,
//! ```
//!
//! with `u = ∫ v dt` its displacement relative to the globe (the solver
//! integrates `u` on every velocity dof, fluid ones included), `μ` the
//! fluid's viscosity and `G` the gel's shear modulus. Discretely it adds
//! `∫ 2G ε(u):ε(w)` to `K` over the region's triangles — the same element
//! operator as a solid's shear stiffness; the fluid's pressure keeps it
//! incompressible. On the solver's fixed mesh the kinematics are linear
//! (small displacements), as for the solids. `G = 0` (the default) is the
//! Newtonian fluid. A Maxwell-type relaxation (a gel that flows at long
//! times) is not modelled.
//!
//! * Parameters: [`FsiParams::gel`] ([`RegionGel`] per fluid region);
//!   scenes set the vitreous regions from `fluids.vitreous.shear_modulus`
//!   and the aqueous ones from `fluids.aqueous.shear_modulus`.
//! * Energy: part of the elastic energy `½ uᵀK u` (it is a stiffness).
//! * Reduced model: refused (its bases are not verified with a stiffness
//!   in the humors); the fast parametric model does not know the key, so
//!   the diagnosis screens the term `vitreous_gel` on the full model.
//! * Verified by `fsi::gel_tests`: a gel square held by its walls rings at
//!   the first Stokes eigenvalue of the square, `ω² = λ₁ G / (ρ a²)`
//!   (λ₁ = 52.3447), and its fluid viscosity damps it at
//!   `ζ = λ₁ μ / (2 ρ a² ω)`.

use serde::{Deserialize, Serialize};

use super::{ElementBlock, FsiTerm, ReducedSupport, SceneKeyDoc, TermEnergy, TermEntry, TermInput};
use crate::fem::element::QuadPoint;
use crate::fem::local::strain_p2;
use crate::fsi::from_scene::fluid_of_region;
use crate::fsi::params::{FsiParams, Material, ParamError, range, require_region};
use crate::mesh::TriMesh;
use crate::scene::Scene;

/// The shear modulus of a gel filling a fluid region (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionGel {
    pub region: String,
    /// Shear modulus G (Pa), ≥ 0.
    pub shear_modulus_pa: f64,
}

pub const ENTRY: TermEntry = TermEntry {
    name: "gel",
    summary: "a gel humor: Kelvin–Voigt shear stiffness 2G ε(u):ε(w) in a fluid region",
    scene_keys: &[
        SceneKeyDoc {
            key: "fluids.vitreous.shear_modulus",
            unit: "Pa",
            help: "Shear modulus of the vitreous as a gel (0 = a Newtonian liquid; fresh vitreous ≈ 1–10 Pa)",
        },
        SceneKeyDoc {
            key: "fluids.aqueous.shear_modulus",
            unit: "Pa",
            help: "Shear modulus of the aqueous humor as a gel (0 = a Newtonian liquid, as it is)",
        },
    ],
    reduced: ReducedSupport::Refused(
        "a gel humor (fluids.*.shear_modulus > 0) is not verified in the reduced bases",
    ),
    validate,
    from_scene,
    build,
};

/// The regions must exist and be fluid; the modulus finite and ≥ 0.
fn validate(params: &FsiParams, mesh: Option<&TriMesh>) -> Result<(), ParamError> {
    for g in &params.gel {
        range(
            format!("gel[{}].shear_modulus_pa", g.region),
            g.shear_modulus_pa,
            g.shear_modulus_pa.is_finite() && g.shear_modulus_pa >= 0.0,
            "a shear modulus ≥ 0 Pa",
        )?;
        let Some(mesh) = mesh else {
            continue;
        };
        require_region(mesh, "gel.region", &g.region)?;
        let fluid = params
            .material(&g.region)
            .is_some_and(|m| matches!(m, Material::Fluid { .. }));
        range(
            format!("gel[{}].region", g.region),
            g.shear_modulus_pa,
            fluid,
            "a gel fills a fluid region",
        )?;
    }
    Ok(())
}

/// Every humor region takes its fluid's `shear_modulus` (none when 0).
fn from_scene(scene: &Scene, mesh: &TriMesh, params: &mut FsiParams) {
    params.gel = mesh
        .regions
        .iter()
        .filter(|r| matches!(params.material(&r.name), Some(Material::Fluid { .. })))
        .filter_map(|r| {
            let fluid = fluid_of_region(scene, &r.name.to_lowercase())?;
            let g = fluid.shear_modulus.si();
            (g > 0.0).then(|| RegionGel {
                region: r.name.clone(),
                shear_modulus_pa: g,
            })
        })
        .collect();
}

fn build(input: &TermInput) -> Option<Box<dyn FsiTerm>> {
    let (mesh, params) = (input.mesh, input.params);
    if params.gel.iter().all(|g| g.shear_modulus_pa <= 0.0) {
        return None;
    }
    let shear_pa = (0..mesh.triangles.len())
        .map(|t| {
            params
                .gel
                .iter()
                .filter(|g| mesh.region_index(&g.region) == Some(mesh.triangle_region[t]))
                .map(|g| g.shear_modulus_pa)
                .sum()
        })
        .collect();
    Some(Box::new(GelTerm { shear_pa }))
}

/// A gel in a solver: its shear modulus per triangle (0 elsewhere).
struct GelTerm {
    shear_pa: Vec<f64>,
}

impl FsiTerm for GelTerm {
    fn name(&self) -> &'static str {
        ENTRY.name
    }

    fn fluid_element_stiffness(&self, t: usize, qps: &[QuadPoint]) -> Option<ElementBlock> {
        let g = self.shear_pa[t];
        (g > 0.0).then(|| strain_p2(qps, g))
    }

    fn energy(&self) -> TermEnergy {
        TermEnergy::StoredInElastic
    }
}
