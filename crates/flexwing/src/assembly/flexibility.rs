//! K⁻¹ of the cantilever by statics, without factoring K.
//!
//! The wing is statically determinate: the nodal loads f = (F, M, T) (force, bending moment,
//! torque at each node) give the shear S, bending moment and torque in every element by summing
//! from the tip inward, and slope, deflection and twist follow by integrating M/EI and T/GJ from
//! the root outward. With no load between nodes the exact beam solution is cubic in v and linear in
//! φ inside each element, i.e. it lies in the Hermite/linear element space, so this is exactly the
//! finite-element solution K⁻¹f — in exact arithmetic. In floating point it is far better: its sums
//! lose ~ε per element, while any factorization of the assembled K carries a backward error
//! ~ε‖K‖ that, relative to the lowest eigenvalues, grows like cond(K) ~ N⁴ (measured
//! here: at 10⁶ elements the Cholesky of K meets a non-positive pivot; docs/performance.md). O(N) per right-hand side; nothing stored of
//! its own (a view of the structure's mesh runs and DoF map).
//!
//! With the paper's penalty clamp the root node sits on three springs k_p (v, θ, φ), with an
//! elastic root (`[support] kind = "springs"`) on the springs k_v, k_θ, k_φ of the DoFs it keeps;
//! the root's motion is the spring compliance times the total reaction (force, moment, torque)
//! in each kept DoF, zero in an eliminated one, and the cantilever part rides on it (still
//! statically determinate: the root reactions are the sums of the loads).

use faer::MatMut;

use super::{Dof, DofMap, MeshRun};

/// The exact flexibility of a cantilever (or of the penalty-supported beam): a view of the
/// structure's mesh runs and DoF map, nothing stored of its own.
#[derive(Debug, Clone, Copy)]
pub struct Flexibility<'a> {
    pub(super) runs: &'a [MeshRun],
    pub(super) dofs: &'a DofMap,
    /// Spring on each root DoF v, θ, φ (N/m, N·m/rad), used where the DoF is kept (> 0 there).
    pub(super) root_springs: [f64; 3],
}

impl Flexibility<'_> {
    /// The same wing on other root springs (v, θ, φ) where it keeps a root DoF: an infinite one
    /// holds that DoF (no root motion), as the soft-spring deflation of the modal solver needs.
    pub fn with_root_springs(mut self, springs: [f64; 3]) -> Self {
        self.root_springs = springs;
        self
    }

    /// Per element, root to tip: length (m), 1/EI, 1/GJ.
    fn elements(&self) -> impl DoubleEndedIterator<Item = [f64; 3]> + '_ {
        self.runs.iter().flat_map(|r| {
            std::iter::repeat_n([r.element_length_m, 1.0 / r.ei, 1.0 / r.gj], r.elements)
        })
    }

    /// Overwrites each column of `x` (nodal loads over the equations) by K⁻¹ times it.
    pub fn solve_in_place(&self, mut x: MatMut<'_, f64>) {
        let ne: usize = self.runs.iter().map(|r| r.elements).sum();
        let mut internal = vec![[0.0f64; 3]; ne]; // per element: shear, moment at its outer end, torque
        for c in 0..x.ncols() {
            let mut col = x.as_mut().col_mut(c);
            let load = |col: &faer::ColMut<'_, f64>, a: usize, d: Dof| {
                self.dofs.eq(a, d).map_or(0.0, |e| col[e])
            };
            // Tip inward: S_e = Σ F outboard, M at the outer end of e, torque.
            let (mut s, mut m_inner, mut t) = (0.0, 0.0, 0.0);
            for (e, [h, _, _]) in (0..ne).rev().zip(self.elements().rev()) {
                let node = e + 1;
                s += load(&col, node, Dof::V);
                let m_outer = m_inner + load(&col, node, Dof::Theta);
                t += load(&col, node, Dof::Phi);
                internal[e] = [s, m_outer, t];
                m_inner = m_outer + s * h;
            }
            // Root motion: zero where clamped, reaction / k on a kept root DoF's spring.
            let compliance = |d: Dof, reaction: f64| {
                self.dofs
                    .eq(0, d)
                    .map_or(0.0, |_| reaction / self.root_springs[d as usize])
            };
            let mut v = compliance(Dof::V, s + load(&col, 0, Dof::V));
            let mut th = compliance(Dof::Theta, m_inner + load(&col, 0, Dof::Theta));
            let mut ph = compliance(Dof::Phi, t + load(&col, 0, Dof::Phi));
            let put = |col: &mut faer::ColMut<'_, f64>, a: usize, vals: [f64; 3]| {
                for (d, val) in Dof::ALL.into_iter().zip(vals) {
                    if let Some(e) = self.dofs.eq(a, d) {
                        col[e] = val;
                    }
                }
            };
            put(&mut col, 0, [v, th, ph]);
            for (e, [h, inv_ei, inv_gj]) in self.elements().enumerate() {
                let [s, m, t] = internal[e];
                v += th * h + (m * h * h / 2.0 + s * h * h * h / 3.0) * inv_ei;
                th += (m * h + s * h * h / 2.0) * inv_ei;
                ph += t * h * inv_gj;
                put(&mut col, e + 1, [v, th, ph]);
            }
        }
    }
}
