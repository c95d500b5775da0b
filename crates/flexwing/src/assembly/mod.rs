//! Global assembly: [`DofMap`] bookkeeping, global M and K, root support.
//!
//! Global DoFs are stored node by node, `[v, θ, φ]` per node from root to tip (the paper's
//! vector X of eq. 17), which keeps the bandwidth at 5 (6-DoF elements overlapping by 3).

pub mod band;
pub mod channels;
pub mod flexibility;

pub use band::SymBand;
pub use channels::{InputChannel, OutputChannel, Quantity};
pub use flexibility::Flexibility;

use std::sync::OnceLock;

use faer::sparse::SparseColMat;
use faer::{Mat, MatRef};

use crate::element;
use crate::error::InputError;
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
    /// `Some(2)` for a typical section ([`crate::model::TypicalSection`]): its structural modes
    /// are plunge and pitch; the lowered beam's own modes are not the section's.
    section_modes: Option<usize>,
}

impl DofMap {
    pub fn new(n_nodes: usize, support: Support) -> DofMap {
        let mut eq = Vec::with_capacity(3 * n_nodes);
        let mut dof_of = Vec::new();
        let mut penalized = Vec::new();
        for node in 0..n_nodes {
            for dof in Dof::ALL {
                let kept = node != 0 || support.keeps_root_dof(dof as usize);
                if kept {
                    if node == 0 && matches!(support, Support::Penalty { .. }) {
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
            section_modes: None,
        }
    }
    /// The structural modes of a typical section (2: plunge and pitch); `None` for a wing.
    pub fn section_modes(&self) -> Option<usize> {
        self.section_modes
    }
    /// The same map without the section's mode limit (to solve the lowered beam's every mode).
    pub(crate) fn clear_section(&mut self) {
        self.section_modes = None;
    }
    /// Whether the structure is a `[section]`'s: channels `section.h` and `section.alpha`.
    pub fn is_section(&self) -> bool {
        self.section_modes.is_some()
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
/// Stored in symmetric band form ([`SymBand`], half-bandwidth 5 for the node-by-node ordering),
/// with compressed-column and dense copies made on request (factorizations, exports, the dense
/// analyses of small models). The exact cantilever flexibility K⁻¹ ([`Flexibility`]) travels with
/// it.
#[derive(Debug, Clone)]
pub struct Structure {
    pub dofs: DofMap,
    m: SymBand,
    k: SymBand,
    /// The penalty spring on each root DoF; `None` for the eliminated clamp.
    root_spring: Option<f64>,
    /// The spring on each kept root DoF (v, θ, φ): the penalty's, or the elastic root's
    /// (`[support] kind = "springs"`); unused where the DoF is eliminated.
    root_springs: [f64; 3],
    /// The mesh as runs of equal elements, root to tip (error estimates, the flexibility).
    pub runs: Vec<MeshRun>,
    dense: OnceLock<(Mat<f64>, Mat<f64>)>,
}

/// Largest model (equations) the dense analyses accept: 20 000 DoFs is 3.2 GB per dense matrix.
pub const DENSE_MAX_DOFS: usize = 20_000;

impl Structure {
    /// The penalty spring on each root DoF (N/m, N·m/rad); `None` for the eliminated clamp.
    pub fn root_spring(&self) -> Option<f64> {
        self.root_spring
    }
    /// The spring on each root DoF (v, θ, φ; N/m, N·m/rad) where the DoF is kept: the penalty's
    /// or the elastic root's; meaningless where the DoF is eliminated.
    pub fn root_springs(&self) -> [f64; 3] {
        self.root_springs
    }
    /// Dense M; built on first use. Callers on large models use [`Structure::mass_band`].
    pub fn mass(&self) -> MatRef<'_, f64> {
        self.dense().0.as_ref()
    }
    /// Dense K; built on first use.
    pub fn stiffness(&self) -> MatRef<'_, f64> {
        self.dense().1.as_ref()
    }
    pub fn mass_band(&self) -> &SymBand {
        &self.m
    }
    pub fn stiffness_band(&self) -> &SymBand {
        &self.k
    }
    /// M in compressed columns (both triangles), built on each call.
    pub fn mass_sparse(&self) -> SparseColMat<usize, f64> {
        self.m.to_csc()
    }
    /// K in compressed columns (both triangles), built on each call.
    pub fn stiffness_sparse(&self) -> SparseColMat<usize, f64> {
        self.k.to_csc()
    }
    /// K⁻¹ by statics, exact for this structure (see [`Flexibility`]).
    pub fn flexibility(&self) -> Flexibility<'_> {
        Flexibility {
            runs: &self.runs,
            dofs: &self.dofs,
            root_springs: self.root_springs,
        }
    }
    pub fn len(&self) -> usize {
        self.dofs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }
    /// An input error when the model is too large for an analysis that needs dense matrices.
    pub fn check_dense(&self, analysis: &str) -> Result<(), InputError> {
        if self.len() > DENSE_MAX_DOFS {
            return Err(InputError::new(
                "elements",
                format!(
                    "{analysis} needs dense {n}×{n} matrices ({gb:.1} GB each); the limit is {DENSE_MAX_DOFS} DoFs",
                    n = self.len(),
                    gb = (self.len() as f64).powi(2) * 8e-9
                ),
            )
            .hint("use modal superposition (`modes`) or a coarser mesh"));
        }
        Ok(())
    }
    /// A copy of the band M and K, DoF map and mesh runs without the dense copies (O(n) memory,
    /// whether or not [`Structure::mass`] has built them), for solvers that keep the structure.
    pub fn band_copy(&self) -> Structure {
        Structure {
            dofs: self.dofs.clone(),
            m: self.m.clone(),
            k: self.k.clone(),
            root_spring: self.root_spring,
            root_springs: self.root_springs,
            runs: self.runs.clone(),
            dense: OnceLock::new(),
        }
    }
    fn dense(&self) -> &(Mat<f64>, Mat<f64>) {
        self.dense
            .get_or_init(|| (self.m.to_dense(), self.k.to_dense()))
    }
}

/// Consecutive elements with the same length and properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshRun {
    pub elements: usize,
    pub element_length_m: f64,
    pub ei: f64,
    pub gj: f64,
    /// Mass per length (kg/m) and polar inertia per length about the elastic axis (kg·m).
    pub m: f64,
    pub j: f64,
}

/// Assembles M and K of a model (paper Fig. 5), adds point masses and applies the support.
pub fn assemble(model: &Model) -> Structure {
    let mut dofs = DofMap::new(model.node_count(), model.support);
    dofs.section_modes = model.section.map(|_| 2);
    let n = dofs.len();
    let mut kb = SymBand::zeros(n, 5);
    let mut mb = SymBand::zeros(n, 5);
    for (e, el) in model.elements.iter().enumerate() {
        let p = el.props;
        let ke = element::stiffness(el.length_m, p.ei, p.gj);
        let me = element::mass(el.length_m, p.m, p.j, p.static_unbalance());
        let eqs = dofs.element_eqs(e);
        for (r, gr) in eqs.iter().enumerate() {
            let Some(gr) = *gr else { continue };
            for (c, gc) in eqs.iter().enumerate() {
                let Some(gc) = *gc else { continue };
                if gr >= gc {
                    kb.add(gr, gc, ke[r][c]);
                    mb.add(gr, gc, me[r][c]);
                }
            }
        }
    }
    for pm in &model.point_masses {
        let (v, phi) = (dofs.eq(pm.node, Dof::V), dofs.eq(pm.node, Dof::Phi));
        if let Some(v) = v {
            mb.add(v, v, pm.mass_kg);
        }
        if let Some(p) = phi {
            mb.add(p, p, pm.inertia_kg_m2);
        }
        if let (Some(v), Some(p)) = (v, phi) {
            mb.add(v, p, -pm.mass_kg * pm.offset_m);
        }
    }
    let mut root_spring = None;
    if let Support::Penalty {
        stiffness_factor,
        mass_factor,
    } = model.support
    {
        let kmax = kb.diagonal().into_iter().fold(0.0, f64::max);
        let mmax = mb.diagonal().into_iter().fold(0.0, f64::max);
        for &i in dofs.penalized() {
            kb.add(i, i, stiffness_factor * kmax);
            mb.add(i, i, mass_factor * mmax);
        }
        root_spring = Some(stiffness_factor * kmax);
    }
    let mut root_springs = [root_spring.unwrap_or(0.0); 3];
    if let Support::Springs { k } = model.support {
        // The elastic root: a real spring on each kept root DoF, part of the structure (its
        // modes are wing modes; nothing is filtered as with the penalty).
        for (d, k) in k.into_iter().enumerate() {
            if let (Some(k), Some(i)) = (k, dofs.eq(0, Dof::ALL[d])) {
                kb.add(i, i, k);
                root_springs[d] = k;
            }
        }
    }
    let mut runs: Vec<MeshRun> = Vec::new();
    for el in &model.elements {
        let p = el.props;
        let run = MeshRun {
            elements: 1,
            element_length_m: el.length_m,
            ei: p.ei,
            gj: p.gj,
            m: p.m,
            j: p.j,
        };
        match runs.last_mut() {
            Some(last)
                if MeshRun {
                    elements: 1,
                    ..*last
                } == run =>
            {
                last.elements += 1
            }
            _ => runs.push(run),
        }
    }
    Structure {
        dofs,
        m: mb,
        k: kb,
        root_spring,
        root_springs,
        runs,
        dense: OnceLock::new(),
    }
}
