//! [`RegionKind`]: what a region is made of, as the solvers see it — named
//! here, where the eye's regions are made, and carried by the mesh.

use serde::{Deserialize, Serialize};

/// What a region is made of, as far as the solvers care.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RegionKind {
    /// Incompressible Newtonian fluid (aqueous, vitreous, channel flow).
    Fluid,
    /// Linear-elastic (optionally St. Venant–Kirchhoff) solid.
    Solid,
    /// Rigid body moving with a prescribed motion (the sclera).
    Rigid,
}
