//! # Model terms as modules
//!
//! A *term* is one piece of physics beyond the solver's core operators
//! (mass, fluid viscosity, solid shear and volumetric stiffness, the
//! rotating frame's loads, the walls). Each term is **one module** here and
//! **one line** of [`TERMS`]; the module owns everything about it:
//!
//! * its parameters (a field of [`FsiParams`], typed in the module) and
//!   their validation ([`TermEntry::validate`]);
//! * how a scene sets them ([`TermEntry::from_scene`]) and the scene keys
//!   with units and help ([`TermEntry::scene_keys`]; the CLI's
//!   `overshoot-cli terms`, the GUI's field help and the docs list these);
//! * what it adds to the discrete system ([`FsiTerm`]): a contribution to
//!   the solid (or fluid) element stiffness at assembly, and/or a body load at each
//!   step's θ-point;
//! * where its energy goes in the step's budget ([`TermEnergy`]): stored in
//!   the elastic energy (a stiffness), or an energy flow of its own, listed
//!   by name in [`super::output::EnergyStep::flows`];
//! * whether the reduced model projects it ([`ReducedSupport`]): a term the
//!   reduced model cannot represent makes it refuse, by the term's reason.
//!
//! The solver, the assembly, the reduced model's guard, the scene mapping
//! and the energy budget iterate over the active terms; none of them names
//! a term. Terms here: [`gravity`] (a load), [`pretension`] (a solid
//! stiffness) and [`gel`] (a fluid stiffness). The diagnosis issue's *effect terms* (`model::effects`) are
//! scene-level: they change scene values, which reach the solver through
//! these terms and the core operators.
//!
//! ## Adding a term
//! 1. A module `terms/<name>.rs` with its parameter type, an
//!    [`FsiTerm`] implementation and a `pub const ENTRY: TermEntry`.
//! 2. Its parameter as a field of [`FsiParams`] (`#[serde(default)]`,
//!    neutral by default), and — if a scene sets it — its scene values.
//! 3. One line in [`TERMS`].

pub mod gel;
pub mod gravity;
pub mod pretension;

use crate::fem::element::QuadPoint;
use crate::mesh::TriMesh;
use crate::scene::Scene;

use super::operators::Operators;
use super::params::{FsiParams, ParamError};

/// A solid element's 12 × 12 velocity-dof block (`[x (6), y (6)]`).
pub type ElementBlock = [[f64; 12]; 12];

/// What a term's load sees at one step.
pub struct LoadContext<'a> {
    pub ops: &'a Operators,
    /// The step's θ-point (s).
    pub t_theta_s: f64,
    /// The rotating frame's angle against the lab at the θ-point (rad).
    pub frame_angle_rad: f64,
}

/// Where a term's energy is booked in a step's budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermEnergy {
    /// Part of the elastic energy `½ uᵀK u` (a stiffness term).
    StoredInElastic,
    /// Work done on the system, booked as the flow of this name (J/m).
    Supplied(&'static str),
}

/// Whether the reduced model represents a term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReducedSupport {
    /// Projected like the core operators (it is part of `K` or the loads
    /// the reduced model projects).
    Projected,
    /// Not projected: the reduced model refuses with this reason.
    Refused(&'static str),
}

/// One active term in a solver (built by [`TermEntry::build`]).
pub trait FsiTerm: Send + Sync {
    /// The registry name (as in [`TERMS`]).
    fn name(&self) -> &'static str;
    /// Stiffness added to solid element `t` at assembly (its quadrature
    /// points given), or `None`.
    fn solid_element_stiffness(&self, _t: usize, _qps: &[QuadPoint]) -> Option<ElementBlock> {
        None
    }
    /// Stiffness added to fluid element `t` at assembly (a gel humor), or
    /// `None`. The solver integrates `u = ∫ v dt` on fluid dofs too, so a
    /// fluid stiffness acts on the humor's displacement.
    fn fluid_element_stiffness(&self, _t: usize, _qps: &[QuadPoint]) -> Option<ElementBlock> {
        None
    }
    /// Called once after assembly, before the first step.
    fn attach(&mut self, _ops: &Operators) {}
    /// Adds the term's body load at the θ-point to `forces` (velocity dofs,
    /// `[x (n_v), y (n_v)]`, N/m). Returns whether it added anything.
    fn add_load(&self, _ctx: &LoadContext, _forces: &mut [f64]) -> bool {
        false
    }
    fn energy(&self) -> TermEnergy;
    /// The registry line's [`TermEntry::reduced`].
    fn reduced_support(&self) -> ReducedSupport {
        entry(self.name()).map_or(
            ReducedSupport::Refused("a term outside the registry"),
            |e| e.reduced,
        )
    }
}

/// A scene value a term reads: dotted key, SI unit and help text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneKeyDoc {
    pub key: &'static str,
    pub unit: &'static str,
    pub help: &'static str,
}

/// What the solver is given to build a term.
pub struct TermInput<'a> {
    pub mesh: &'a TriMesh,
    pub params: &'a FsiParams,
}

/// One registry line: a term's name, docs and entry points.
pub struct TermEntry {
    pub name: &'static str,
    /// One line of physics, for listings.
    pub summary: &'static str,
    pub scene_keys: &'static [SceneKeyDoc],
    /// Whether the reduced model represents it.
    pub reduced: ReducedSupport,
    /// Range and name checks of the term's parameters (`mesh` for names).
    pub validate: fn(&FsiParams, Option<&TriMesh>) -> Result<(), ParamError>,
    /// Sets the term's parameters from a scene (its mesh given).
    pub from_scene: fn(&Scene, &TriMesh, &mut FsiParams),
    /// The term as it acts in a solver, or `None` when its parameters are
    /// neutral (it is then off).
    pub build: fn(&TermInput) -> Option<Box<dyn FsiTerm>>,
}

/// Every term, in the order their loads are summed and their flows listed.
pub const TERMS: &[TermEntry] = &[pretension::ENTRY, gel::ENTRY, gravity::ENTRY];

/// The registry line of `name`.
pub fn entry(name: &str) -> Option<&'static TermEntry> {
    TERMS.iter().find(|e| e.name == name)
}

/// The active terms of `params` on `mesh`, in registry order.
pub fn active_terms(mesh: &TriMesh, params: &FsiParams) -> Vec<Box<dyn FsiTerm>> {
    let input = TermInput { mesh, params };
    TERMS.iter().filter_map(|e| (e.build)(&input)).collect()
}

/// Every term's parameter checks.
pub fn validate_terms(params: &FsiParams, mesh: Option<&TriMesh>) -> Result<(), ParamError> {
    TERMS.iter().try_for_each(|e| (e.validate)(params, mesh))
}

/// Every term's parameters from the scene.
pub fn terms_from_scene(scene: &Scene, mesh: &TriMesh, params: &mut FsiParams) {
    for e in TERMS {
        (e.from_scene)(scene, mesh, params);
    }
}

/// The first active term the reduced model cannot represent, with its reason.
pub fn reduced_refusal(mesh: &TriMesh, params: &FsiParams) -> Option<(&'static str, &'static str)> {
    active_terms(mesh, params)
        .iter()
        .find_map(|t| match t.reduced_support() {
            ReducedSupport::Refused(why) => Some((t.name(), why)),
            ReducedSupport::Projected => None,
        })
}

/// The names of the energy flows the active terms supply, in order.
pub fn supplied_flows(terms: &[Box<dyn FsiTerm>]) -> Vec<&'static str> {
    terms
        .iter()
        .filter_map(|t| match t.energy() {
            TermEnergy::Supplied(name) => Some(name),
            TermEnergy::StoredInElastic => None,
        })
        .collect()
}

#[cfg(test)]
mod tests;
