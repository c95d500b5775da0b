//! Global assembly: [`DofMap`] bookkeeping, global M and K, root support.
//!
//! Global DoFs are stored node by node, `[v, θ, φ]` per node from root to tip (the paper's
//! vector X of eq. 17), which keeps the bandwidth at 5 (6-DoF elements overlapping by 3).

pub mod channels;
pub mod damping;

pub use channels::{InputChannel, OutputChannel, Quantity};
pub use damping::{DampingMatrix, damping_matrix};

use faer::{Mat, MatRef};

use crate::element;
use crate::model::{Model, Support};

/// Nodal DoFs in storage order: deflection, slope, twist.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dof {
    /// Deflection v (m, positive up); its generalized force is a force (N).
    V = 0,
    /// Slope θ = dv/dx (rad); its generalized force is a bending moment (N·m).
    Theta = 1,
    /// Twist φ (rad, positive nose-up); its generalized force is a torque (N·m).
    Phi = 2,
}

impl Dof {
    pub const ALL: [Dof; 3] = [Dof::V, Dof::Theta, Dof::Phi];
    pub fn name(self) -> &'static str {
        match self {
            Dof::V => "v",
            Dof::Theta => "theta",
            Dof::Phi => "phi",
        }
    }
    pub fn parse(s: &str) -> Option<Dof> {
        match s.trim().to_ascii_lowercase().as_str() {
            "v" | "w" | "deflection" => Some(Dof::V),
            "theta" | "slope" => Some(Dof::Theta),
            "phi" | "twist" => Some(Dof::Phi),
            _ => None,
        }
    }
}

/// (node, dof) → equation number; `None` where the DoF is eliminated by the support.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    eq: Vec<Option<usize>>,
    dof_of: Vec<(usize, Dof)>,
    /// Equations that carry a penalty (the paper's clamp); empty for an eliminated clamp.
    penalized: Vec<usize>,
}

impl DofMap {
    pub fn new(n_nodes: usize, support: Support) -> DofMap {
        let mut eq = Vec::with_capacity(3 * n_nodes);
        let mut dof_of = Vec::new();
        let mut penalized = Vec::new();
        for node in 0..n_nodes {
            for dof in Dof::ALL {
                let kept = node != 0 || matches!(support, Support::Penalty { .. });
                if kept {
                    if node == 0 {
                        penalized.push(dof_of.len());
                    }
                    eq.push(Some(dof_of.len()));
                    dof_of.push((node, dof));
                } else {
                    eq.push(None);
                }
            }
        }
        DofMap {
            eq,
            dof_of,
            penalized,
        }
    }
    pub fn node_count(&self) -> usize {
        self.eq.len() / 3
    }
    /// Number of equations (free DoFs, plus penalized root DoFs).
    pub fn len(&self) -> usize {
        self.dof_of.len()
    }
    pub fn is_empty(&self) -> bool {
        self.dof_of.is_empty()
    }
    pub fn eq(&self, node: usize, dof: Dof) -> Option<usize> {
        self.eq.get(3 * node + dof as usize).copied().flatten()
    }
    pub fn dof_of(&self, eq: usize) -> (usize, Dof) {
        self.dof_of[eq]
    }
    /// `"NODE.DOF"` with the 1-based node number, e.g. `5.phi`.
    pub fn label(&self, eq: usize) -> String {
        let (node, dof) = self.dof_of[eq];
        format!("{}.{}", node + 1, dof.name())
    }
    pub fn penalized(&self) -> &[usize] {
        &self.penalized
    }
    /// Equation numbers of the 6 element DoFs of element `e` (between nodes e and e + 1).
    fn element_eqs(&self, e: usize) -> [Option<usize>; 6] {
        let mut out = [None; 6];
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.eq[3 * e + i];
        }
        out
    }
}

/// The assembled structure: M and K over the equations of `dofs`.
///
/// Stored dense for now; callers use the accessors so a banded/sparse store can replace it.
#[derive(Debug, Clone)]
pub struct Structure {
    pub dofs: DofMap,
    m: Mat<f64>,
    k: Mat<f64>,
}

impl Structure {
    pub fn mass(&self) -> MatRef<'_, f64> {
        self.m.as_ref()
    }
    pub fn stiffness(&self) -> MatRef<'_, f64> {
        self.k.as_ref()
    }
    pub fn len(&self) -> usize {
        self.dofs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }
}

/// Assembles M and K of a model (paper Fig. 5), adds point masses and applies the support.
pub fn assemble(model: &Model) -> Structure {
    let dofs = DofMap::new(model.node_count(), model.support);
    let n = dofs.len();
    let mut m = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    for (e, el) in model.elements.iter().enumerate() {
        let p = el.props;
        let ke = element::stiffness(el.length_m, p.ei, p.gj);
        let me = element::mass(el.length_m, p.m, p.j, p.static_unbalance());
        let eqs = dofs.element_eqs(e);
        for (r, gr) in eqs.iter().enumerate() {
            let Some(gr) = *gr else { continue };
            for (c, gc) in eqs.iter().enumerate() {
                let Some(gc) = *gc else { continue };
                k[(gr, gc)] += ke[r][c];
                m[(gr, gc)] += me[r][c];
            }
        }
    }
    for pm in &model.point_masses {
        let (v, phi) = (dofs.eq(pm.node, Dof::V), dofs.eq(pm.node, Dof::Phi));
        if let Some(v) = v {
            m[(v, v)] += pm.mass_kg;
        }
        if let Some(p) = phi {
            m[(p, p)] += pm.inertia_kg_m2;
        }
        if let (Some(v), Some(p)) = (v, phi) {
            m[(v, p)] -= pm.mass_kg * pm.offset_m;
            m[(p, v)] -= pm.mass_kg * pm.offset_m;
        }
    }
    if let Support::Penalty {
        stiffness_factor,
        mass_factor,
    } = model.support
    {
        let kmax = (0..n).map(|i| k[(i, i)]).fold(0.0, f64::max);
        let mmax = (0..n).map(|i| m[(i, i)]).fold(0.0, f64::max);
        for &i in dofs.penalized() {
            k[(i, i)] += stiffness_factor * kmax;
            m[(i, i)] += mass_factor * mmax;
        }
    }
    Structure { dofs, m, k }
}
