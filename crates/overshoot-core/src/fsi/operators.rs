//! Global operators of the monolithic formulation (see the module doc of
//! [`fsi`](super) for the weak form) and the constrained system matrix.
//!
//! Unknown vector layout: `[v_x (n_v), v_y (n_v), p (n_p)]` with `n_v` the
//! P2 dofs and `n_p` the group-wise P1 pressure dofs (one group for all
//! fluid regions, one per solid region; rigid regions carry none).

use crate::fem::element::QuadPoint;
use crate::fem::local;
use crate::fem::quadrature::TriQuadrature;
use crate::fem::space::{P1GroupSpace, P2Space};
use crate::fem::sparse::{CsrMatrix, Triplets};
use crate::mesh::TriMesh;

use super::error::FsiError;
use super::params::{BoundaryCondition, FsiParams, Material, VelocityProfile};
use super::terms::FsiTerm;

/// Material data of one triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ElemMaterial {
    Fluid {
        rho: f64,
        mu: f64,
    },
    Solid {
        rho: f64,
        shear_pa: f64,
        lambda_pa: f64,
    },
    Rigid,
}

impl ElemMaterial {
    pub fn rho(&self) -> f64 {
        match *self {
            Self::Fluid { rho, .. } | Self::Solid { rho, .. } => rho,
            Self::Rigid => 0.0,
        }
    }
}

/// Velocity dofs with prescribed values: `value(t) = amp · ramp(t)`.
#[derive(Clone, Debug, Default)]
pub struct Dirichlet {
    /// Index into the unknown vector.
    pub index: Vec<usize>,
    pub amp: Vec<f64>,
    pub ramp_s: Vec<f64>,
    /// `is_fixed[i]` for every unknown.
    pub is_fixed: Vec<bool>,
}

/// Smooth ramp `(1 − cos(π t/T))/2` for `t < T`, then 1.
pub fn ramp(t: f64, ramp_s: f64) -> f64 {
    if ramp_s <= 0.0 || t >= ramp_s {
        1.0
    } else if t <= 0.0 {
        0.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / ramp_s).cos())
    }
}

/// The symmetric form of the step system (see
/// [`Operators::symmetric_system`]).
#[derive(Debug, Clone)]
pub struct SymmetricSystem {
    /// Symmetric matrix, identity on the prescribed unknowns.
    pub matrix: CsrMatrix,
    /// Eliminated entries (free row, prescribed column).
    pub lift: CsrMatrix,
    /// Expected LDLᵀ pivot sign per unknown (+1 velocity / prescribed, −1 pressure).
    pub pivot_signs: Vec<i8>,
}

/// All assembled operators.
#[derive(Clone, Debug)]
pub struct Operators {
    pub vspace: P2Space,
    pub pspace: P1GroupSpace,
    pub n_v: usize,
    pub n_p: usize,
    pub elem: Vec<ElemMaterial>,
    /// Triangle carries Kelvin–Voigt damping.
    pub damped: Vec<bool>,
    /// Scalar ρ-weighted P2 mass (n_v × n_v).
    pub mass: CsrMatrix,
    /// Fluid viscous operator `2μ ε:ε` (2n_v × 2n_v).
    pub visc: CsrMatrix,
    /// Unit Kelvin–Voigt operator `2 ε:ε` over damped triangles.
    pub damp: CsrMatrix,
    /// Solid shear stiffness `2G ε:ε`, plus the stiffness of the active
    /// terms (e.g. the initial-stress stiffness of pretension, a gel
    /// humor's shear stiffness; [`super::terms`]).
    pub stiff: CsrMatrix,
    /// `B_(q)(i) = ∫ q div φ_i` (n_p × 2n_v).
    pub div: CsrMatrix,
    /// Solid pressure mass `∫ q r / λ` (n_p × n_p; zero on fluid dofs).
    pub pmass: CsrMatrix,
    /// Pressure dof belongs to a solid group.
    pub p_solid: Vec<bool>,
    /// `∫ ρ (x − x_c) φ`, `∫ ρ (y − y_c) φ` (for Euler/centrifugal forces).
    pub gx: Vec<f64>,
    pub gy: Vec<f64>,
    pub dirichlet: Dirichlet,
    /// Pressure dof pinned to 0 (enclosed fluid), as an unknown index.
    pub pinned: Option<usize>,
    /// Region index of each triangle (copy of the mesh's).
    pub tri_region: Vec<usize>,
    pub quad: TriQuadrature,
    /// Keep every velocity–velocity and velocity–pressure pair of each
    /// solid element in the step matrix's pattern, also where the linear
    /// operators are exactly zero (set for geometric nonlinearity, whose
    /// tangent fills them; see [`super::nonlinear::SvkTangent`]).
    pub solid_pattern: bool,
}

/// What [`Operators`] assembles.
#[derive(Clone, Debug, PartialEq, Eq)]
enum AssemblyScope {
    Everything,
    /// The solids' stiffness: of every solid region (`None`) or of the
    /// listed region indices only.
    SolidStiffness(Option<Vec<usize>>),
}

impl AssemblyScope {
    /// Does the scope assemble the elements of `region` (a solid's)?
    fn has_solid_region(&self, region: usize) -> bool {
        match self {
            Self::Everything | Self::SolidStiffness(None) => true,
            Self::SolidStiffness(Some(list)) => list.contains(&region),
        }
    }
}

impl Operators {
    /// Total number of unknowns.
    pub fn n(&self) -> usize {
        2 * self.n_v + self.n_p
    }

    /// Quadrature points of triangle `t`.
    pub fn qps(&self, t: usize) -> Result<Vec<QuadPoint>, FsiError> {
        self.vspace
            .geometry(t)
            .quad_points(&self.quad)
            .ok_or(FsiError::DegenerateElement { triangle: t })
    }

    /// Unknown index of component `c` of P2 dof `a` of triangle `t`.
    #[inline]
    pub fn vidx(&self, t: usize, local: usize) -> usize {
        let (c, a) = (local / 6, local % 6);
        c * self.n_v + self.vspace.elem_dofs[t][a]
    }

    /// Assembles everything for `mesh` and `params` (validated by the caller).
    pub fn assemble(mesh: &TriMesh, params: &FsiParams, vspace: P2Space) -> Result<Self, FsiError> {
        Self::assemble_scoped(mesh, params, vspace, AssemblyScope::Everything)
    }

    /// Only what the solids' stiffness needs: `stiff`, the solid rows of
    /// `div`, `pmass` (and the dof layout, Dirichlet rows and pressure
    /// pin); `mass`, `visc`, `damp`, `gx`, `gy` stay empty and the fluid
    /// elements are skipped. `stiff`, `pmass` and the solid rows of `div`
    /// are those of [`assemble`](Self::assemble), bit for bit (the same
    /// triplets in the same order). For the fast model's stiffness slopes:
    /// the full assembly's triplet lists of every operator at once were the
    /// build's peak memory.
    pub fn assemble_solid_stiffness(
        mesh: &TriMesh,
        params: &FsiParams,
        vspace: P2Space,
    ) -> Result<Self, FsiError> {
        Self::assemble_scoped(mesh, params, vspace, AssemblyScope::SolidStiffness(None))
    }

    /// The solid stiffness of the listed regions only (indices into
    /// `mesh.regions`): as [`assemble_solid_stiffness`](Self::assemble_solid_stiffness)
    /// with every other element skipped, and `p_solid` marking only those
    /// regions' pressure unknowns (each solid region has its own pressure
    /// group, so their condensed volumetric stiffness is theirs alone).
    /// Two such assemblies that differ only in those regions' materials
    /// differ exactly as the whole stiffness does: the fast model's slopes
    /// in the zonular modulus and pretension, without the lens, capsule
    /// and cornea (1.7 s of the porcine build before).
    pub fn assemble_region_stiffness(
        mesh: &TriMesh,
        params: &FsiParams,
        vspace: P2Space,
        regions: &[usize],
    ) -> Result<Self, FsiError> {
        let scope = AssemblyScope::SolidStiffness(Some(regions.to_vec()));
        Self::assemble_scoped(mesh, params, vspace, scope)
    }

    fn assemble_scoped(
        mesh: &TriMesh,
        params: &FsiParams,
        vspace: P2Space,
        scope: AssemblyScope,
    ) -> Result<Self, FsiError> {
        let nt = mesh.triangles.len();
        if mesh.triangle_region.len() != nt {
            return Err(FsiError::BadMesh(
                "triangle_region length differs from triangles".into(),
            ));
        }
        let mut elem = Vec::with_capacity(nt);
        let mut group = Vec::with_capacity(nt);
        for &r in &mesh.triangle_region {
            let info = mesh
                .regions
                .get(r)
                .ok_or_else(|| FsiError::BadMesh(format!("region index {r} out of range")))?;
            let mat = params.material(&info.name).ok_or_else(|| {
                FsiError::BadMesh(format!("no material for region `{}`", info.name))
            })?;
            let (m, g) = match *mat {
                Material::Fluid {
                    density_kg_m3,
                    viscosity_pa_s,
                } => (
                    ElemMaterial::Fluid {
                        rho: density_kg_m3,
                        mu: viscosity_pa_s,
                    },
                    Some(0),
                ),
                Material::Solid { .. } => {
                    let (g, l) = mat.lame_pa().expect("solid");
                    let rho = match *mat {
                        Material::Solid { density_kg_m3, .. } => density_kg_m3,
                        _ => unreachable!(),
                    };
                    (
                        ElemMaterial::Solid {
                            rho,
                            shear_pa: g,
                            lambda_pa: l,
                        },
                        Some(1 + r),
                    )
                }
                Material::Rigid => (ElemMaterial::Rigid, None),
            };
            elem.push(m);
            group.push(g);
        }
        let damped_regions: Vec<usize> = params
            .damping
            .iter()
            .flat_map(|d| d.regions.iter())
            .filter_map(|n| mesh.region_index(n))
            .collect();
        let damped: Vec<bool> = (0..nt)
            .map(|t| {
                damped_regions.contains(&mesh.triangle_region[t]) && elem[t] != ElemMaterial::Rigid
            })
            .collect();
        let pspace = P1GroupSpace::new(mesh, &group);
        let n_v = vspace.n_dofs();
        let n_p = pspace.n_dofs();
        // a solid group g is region g − 1's
        let p_solid: Vec<bool> = pspace
            .dof_owner
            .iter()
            .map(|&(_, g)| g > 0 && scope.has_solid_region(g - 1))
            .collect();
        let quad = TriQuadrature::degree5();
        let mut ops = Self {
            vspace,
            pspace,
            n_v,
            n_p,
            elem,
            damped,
            mass: CsrMatrix::default(),
            visc: CsrMatrix::default(),
            damp: CsrMatrix::default(),
            stiff: CsrMatrix::default(),
            div: CsrMatrix::default(),
            pmass: CsrMatrix::default(),
            p_solid,
            gx: vec![0.0; n_v],
            gy: vec![0.0; n_v],
            dirichlet: Dirichlet::default(),
            pinned: None,
            tri_region: mesh.triangle_region.clone(),
            quad,
            solid_pattern: params.geometric_nonlinearity,
        };
        let terms = super::terms::active_terms(mesh, params);
        ops.assemble_matrices(params.rotation_centre_m, &terms, &scope)?;
        ops.build_dirichlet(mesh, params);
        ops.find_pressure_pin(mesh);
        Ok(ops)
    }

    fn assemble_matrices(
        &mut self,
        centre: [f64; 2],
        terms: &[Box<dyn FsiTerm>],
        scope: &AssemblyScope,
    ) -> Result<(), FsiError> {
        let everything = *scope == AssemblyScope::Everything;
        let (n_v, n_p) = (self.n_v, self.n_p);
        let mut tm = Triplets::new(n_v, n_v);
        let mut ta = Triplets::new(2 * n_v, 2 * n_v);
        let mut td = Triplets::new(2 * n_v, 2 * n_v);
        let mut tk = Triplets::new(2 * n_v, 2 * n_v);
        let mut tb = Triplets::new(n_p, 2 * n_v);
        let mut tp = Triplets::new(n_p, n_p);
        for t in 0..self.elem.len() {
            let mat = self.elem[t];
            let solid = matches!(mat, ElemMaterial::Solid { .. });
            if mat == ElemMaterial::Rigid
                || !(everything || solid && scope.has_solid_region(self.tri_region[t]))
            {
                continue;
            }
            let qps = self.qps(t)?;
            let dofs = self.vspace.elem_dofs[t];
            let idx: [usize; 12] = std::array::from_fn(|l| self.vidx(t, l));
            if everything {
                // ρ φ_a φ_b
                let m = local::mass_p2(&qps, mat.rho());
                for a in 0..6 {
                    for b in 0..6 {
                        tm.push(dofs[a], dofs[b], m[a][b]);
                    }
                }
                // ∫ ρ (x − x_c) φ_a
                for q in &qps {
                    for a in 0..6 {
                        self.gx[dofs[a]] += mat.rho() * (q.x[0] - centre[0]) * q.phi2[a] * q.jxw;
                        self.gy[dofs[a]] += mat.rho() * (q.x[1] - centre[1]) * q.phi2[a] * q.jxw;
                    }
                }
            }
            match mat {
                ElemMaterial::Fluid { mu, .. } => {
                    let a = local::strain_p2(&qps, mu);
                    push12(&mut ta, &idx, &a);
                    for term in terms {
                        if let Some(g) = term.fluid_element_stiffness(t, &qps) {
                            push12(&mut tk, &idx, &g);
                        }
                    }
                }
                ElemMaterial::Solid {
                    shear_pa,
                    lambda_pa,
                    ..
                } => {
                    let k = local::strain_p2(&qps, shear_pa);
                    push12(&mut tk, &idx, &k);
                    for term in terms {
                        if let Some(g) = term.solid_element_stiffness(t, &qps) {
                            push12(&mut tk, &idx, &g);
                        }
                    }
                    let pm = local::mass_p1(&qps, 1.0 / lambda_pa);
                    let pd = self.pspace.elem_dofs[t].expect("solid has pressure");
                    for i in 0..3 {
                        for j in 0..3 {
                            tp.push(pd[i], pd[j], pm[i][j]);
                        }
                    }
                }
                ElemMaterial::Rigid => {}
            }
            if everything && self.damped[t] {
                let d = local::strain_p2(&qps, 1.0);
                push12(&mut td, &idx, &d);
            }
            let b = local::div_p2p1(&qps);
            let pd = self.pspace.elem_dofs[t].expect("active element has pressure");
            for k in 0..3 {
                for l in 0..12 {
                    tb.push(pd[k], idx[l], b[k][l]);
                }
            }
        }
        self.mass = CsrMatrix::from_triplets(&tm);
        self.visc = CsrMatrix::from_triplets(&ta);
        self.damp = CsrMatrix::from_triplets(&td);
        self.stiff = CsrMatrix::from_triplets(&tk);
        self.div = CsrMatrix::from_triplets(&tb);
        self.pmass = CsrMatrix::from_triplets(&tp);
        Ok(())
    }

    fn build_dirichlet(&mut self, mesh: &TriMesh, params: &FsiParams) {
        let n = self.n();
        let n_v = self.n_v;
        let mut amp = vec![f64::NAN; 2 * n_v];
        let mut ramp_s = vec![0.0; 2 * n_v];
        let mut fixed = vec![false; n];
        // prescribed velocities first, then no-slip, then rigid/unused (they win)
        for bc in &params.boundary_conditions {
            if let BoundaryCondition::Velocity {
                boundary,
                profile,
                ramp_s: r,
            } = bc
            {
                let Some(b) = mesh.boundary_index(boundary) else {
                    continue;
                };
                let dofs = self.vspace.boundary_dofs(mesh, b);
                let vals = profile_values(profile, &dofs, &self.vspace.dof_coords);
                for (d, v) in dofs.iter().zip(vals) {
                    for c in 0..2 {
                        fixed[c * n_v + d] = true;
                        amp[c * n_v + d] = v[c];
                        ramp_s[c * n_v + d] = *r;
                    }
                }
            }
        }
        let mut zero = vec![false; n_v];
        for bc in &params.boundary_conditions {
            if let BoundaryCondition::NoSlip { boundary } = bc
                && let Some(b) = mesh.boundary_index(boundary)
            {
                for d in self.vspace.boundary_dofs(mesh, b) {
                    zero[d] = true;
                }
            }
        }
        let mut active = vec![false; n_v];
        for t in 0..self.elem.len() {
            let dofs = self.vspace.elem_dofs[t];
            if self.elem[t] == ElemMaterial::Rigid {
                for d in dofs {
                    zero[d] = true;
                }
            } else {
                for d in dofs {
                    active[d] = true;
                }
            }
        }
        for d in 0..n_v {
            if zero[d] || !active[d] {
                for c in 0..2 {
                    fixed[c * n_v + d] = true;
                    amp[c * n_v + d] = 0.0;
                }
            }
        }
        let mut dir = Dirichlet {
            is_fixed: fixed,
            ..Default::default()
        };
        for i in 0..2 * n_v {
            if dir.is_fixed[i] {
                dir.index.push(i);
                dir.amp.push(amp[i]);
                dir.ramp_s.push(ramp_s[i]);
            }
        }
        self.dirichlet = dir;
    }

    /// Pins one fluid pressure dof if the fluid pressure is only defined up
    /// to a constant: no free (traction) fluid boundary and no solid neighbour.
    fn find_pressure_pin(&mut self, mesh: &TriMesh) {
        let n_v = self.n_v;
        let mut solid_vertex = vec![false; mesh.nodes.len()];
        let mut edge_count: std::collections::HashMap<(usize, usize), (usize, usize)> =
            Default::default();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if matches!(self.elem[t], ElemMaterial::Solid { .. }) {
                for &v in tri {
                    solid_vertex[v] = true;
                }
            }
            if self.elem[t] != ElemMaterial::Rigid {
                for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                    let e = edge_count.entry((a.min(b), a.max(b))).or_insert((0, t));
                    e.0 += 1;
                }
            }
        }
        let mut has_fluid = false;
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if let ElemMaterial::Fluid { .. } = self.elem[t] {
                has_fluid = true;
                if tri.iter().any(|&v| solid_vertex[v]) {
                    return;
                }
            }
        }
        if !has_fluid {
            return;
        }
        for (&(a, b), &(count, t)) in &edge_count {
            if count == 1
                && matches!(self.elem[t], ElemMaterial::Fluid { .. })
                && let Some(m) = self.vspace.edge_dof(a, b)
                && (!self.dirichlet.is_fixed[m] || !self.dirichlet.is_fixed[n_v + m])
            {
                return; // free (natural) boundary fixes the pressure level
            }
        }
        if let Some(k) = self.pspace.dof_owner.iter().position(|&(_, g)| g == 0) {
            self.pinned = Some(2 * n_v + k);
        }
    }

    /// The constrained system matrix
    /// `[[M/Δt + θ(A + η D) + θ²Δt K, −Bᵀ], [−B, −P_s/(θ²Δt)]]`
    /// with Dirichlet rows (and a pinned pressure row) replaced by identity.
    /// The sparsity pattern does not depend on `dt`, `theta` or `eta`.
    pub fn system_matrix(&self, dt: f64, theta: f64, eta: f64) -> CsrMatrix {
        let mut t = Triplets::new(self.n(), self.n());
        self.for_each_system_entry(dt, theta, eta, |i, j, v| {
            if !self.is_fixed_unknown(i) {
                t.entries.push((i, j, v));
            }
        });
        self.push_fixed_identity(&mut t);
        CsrMatrix::from_triplets(&t)
    }

    /// The same system with the prescribed unknowns eliminated from rows
    /// **and** columns (identity on them), which keeps it symmetric, and the
    /// eliminated column entries `lift` (rows free, columns fixed): the
    /// right-hand side of the free rows must be reduced by `lift · g` for
    /// prescribed values `g`.
    pub fn symmetric_system(&self, dt: f64, theta: f64, eta: f64) -> SymmetricSystem {
        let n = self.n();
        let mut t = Triplets::new(n, n);
        let mut lift = Triplets::new(n, n);
        self.for_each_system_entry(dt, theta, eta, |i, j, v| {
            match (self.is_fixed_unknown(i), self.is_fixed_unknown(j)) {
                (false, false) => t.entries.push((i, j, v)),
                (false, true) => lift.entries.push((i, j, v)),
                _ => {}
            }
        });
        self.push_fixed_identity(&mut t);
        let n_v2 = 2 * self.n_v;
        let pivot_signs = (0..n)
            .map(|i| {
                if i < n_v2 || self.is_fixed_unknown(i) {
                    1
                } else {
                    -1
                }
            })
            .collect();
        SymmetricSystem {
            matrix: CsrMatrix::from_triplets(&t),
            lift: CsrMatrix::from_triplets(&lift),
            pivot_signs,
        }
    }

    /// Whether unknown `i` is prescribed (a Dirichlet velocity or the pinned
    /// pressure).
    pub fn is_fixed_unknown(&self, i: usize) -> bool {
        (i < 2 * self.n_v && self.dirichlet.is_fixed[i]) || self.pinned == Some(i)
    }

    fn push_fixed_identity(&self, t: &mut Triplets) {
        for i in 0..self.n() {
            if self.is_fixed_unknown(i) {
                t.entries.push((i, i, 1.0));
            }
        }
    }

    /// Every entry `(i, j, value)` of the unconstrained system matrix
    /// (duplicates are summed by the caller's triplet assembly).
    fn for_each_system_entry(
        &self,
        dt: f64,
        theta: f64,
        eta: f64,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let n_v = self.n_v;
        let (m, a, d, k, b, pm) = (
            &self.mass,
            &self.visc,
            &self.damp,
            &self.stiff,
            &self.div,
            &self.pmass,
        );
        for c in 0..2 {
            for i in 0..n_v {
                for q in m.row_ptr[i]..m.row_ptr[i + 1] {
                    put(c * n_v + i, c * n_v + m.col[q], m.val[q] / dt);
                }
            }
        }
        for (mat, s) in [(a, theta), (d, theta * eta), (k, theta * theta * dt)] {
            for i in 0..2 * n_v {
                for q in mat.row_ptr[i]..mat.row_ptr[i + 1] {
                    put(i, mat.col[q], s * mat.val[q]);
                }
            }
        }
        for r in 0..self.n_p {
            for q in b.row_ptr[r]..b.row_ptr[r + 1] {
                let j = b.col[q];
                put(2 * n_v + r, j, -b.val[q]);
                put(j, 2 * n_v + r, -b.val[q]);
            }
            for q in pm.row_ptr[r]..pm.row_ptr[r + 1] {
                put(
                    2 * n_v + r,
                    2 * n_v + pm.col[q],
                    -pm.val[q] / (theta * theta * dt),
                );
            }
        }
        if self.solid_pattern {
            self.for_each_solid_pair(|i, j| put(i, j, 0.0));
        }
    }

    /// Every pair `(i, j)` coupled inside a solid element: its 12 × 12
    /// velocity unknowns, and its 3 pressure unknowns with them (both
    /// orders). Duplicates across elements are not removed.
    fn for_each_solid_pair(&self, mut put: impl FnMut(usize, usize)) {
        let n_v2 = 2 * self.n_v;
        for t in 0..self.elem.len() {
            if !matches!(self.elem[t], ElemMaterial::Solid { .. }) {
                continue;
            }
            let Some(pd) = self.pspace.elem_dofs[t] else {
                continue;
            };
            let idx: [usize; 12] = std::array::from_fn(|l| self.vidx(t, l));
            for &i in &idx {
                for &j in &idx {
                    put(i, j);
                }
                for &k in &pd {
                    put(i, n_v2 + k);
                    put(n_v2 + k, i);
                }
            }
        }
    }

    /// Prescribed value of every fixed velocity unknown at time `t`.
    pub fn dirichlet_values(&self, t: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        let d = &self.dirichlet;
        d.index
            .iter()
            .zip(d.amp.iter().zip(&d.ramp_s))
            .map(move |(&i, (&a, &r))| (i, a * ramp(t, r)))
    }
}

fn push12(t: &mut Triplets, idx: &[usize; 12], m: &[[f64; 12]; 12]) {
    for i in 0..12 {
        for j in 0..12 {
            t.push(idx[i], idx[j], m[i][j]);
        }
    }
}

fn profile_values(profile: &VelocityProfile, dofs: &[usize], coords: &[[f64; 2]]) -> Vec<[f64; 2]> {
    match *profile {
        VelocityProfile::Uniform { velocity_m_s } => vec![velocity_m_s; dofs.len()],
        VelocityProfile::Parabolic {
            mean_m_s,
            direction,
        } => {
            let nrm = (direction[0].powi(2) + direction[1].powi(2))
                .sqrt()
                .max(1e-300);
            let dir = [direction[0] / nrm, direction[1] / nrm];
            let tan = [-dir[1], dir[0]];
            let s: Vec<f64> = dofs
                .iter()
                .map(|&d| coords[d][0] * tan[0] + coords[d][1] * tan[1])
                .collect();
            let lo = s.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = s.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let len = (hi - lo).max(1e-300);
            s.iter()
                .map(|&si| {
                    let xi = (si - lo) / len;
                    let sp = 6.0 * mean_m_s * xi * (1.0 - xi);
                    [sp * dir[0], sp * dir[1]]
                })
                .collect()
        }
    }
}
