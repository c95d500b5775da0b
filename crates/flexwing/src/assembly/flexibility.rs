//! K⁻¹ of the cantilever by statics, without factoring K.
//!
//! The wing is statically determinate: the nodal loads f = (F, M, T) (force, bending moment,
//! torque at each node) give the shear S, bending moment and torque in every element by summing
//! from the tip inward, and slope, deflection and twist follow by integrating M/EI and T/GJ from
//! the root outward. With no load between nodes the exact beam solution is cubic in v and linear in
//! φ inside each element, i.e. it lies in the Hermite/linear element space, so this is exactly the
//! finite-element solution K⁻¹f — in exact arithmetic. In floating point it is far better: its sums
//! lose ~ε per element, while any factorization of the assembled K carries a backward error
//! ~ε‖K‖ that, relative to the lowest eigenvalues, grows like cond(K) ~ N⁴ (DEPENDENCIES.md,
//! gotcha 5: at 10⁶ elements the Cholesky of K fails). O(N) per right-hand side, no storage beyond
//! the element properties.
//!
//! With the paper's penalty clamp the root node sits on three springs k_p (v, θ, φ); its motion is
//! the spring compliance times the total reactions, and the cantilever part rides on it.

use faer::MatMut;

use super::{Dof, DofMap};
use crate::model::Model;

/// The exact flexibility of a cantilever (or of the penalty-supported beam).
#[derive(Debug, Clone)]
pub struct Flexibility {
    /// Per element: length (m), 1/EI (1/(N·m²)), 1/GJ.
    elements: Vec<[f64; 3]>,
    /// Equation of each (node, dof), `usize::MAX` where eliminated.
    eqs: Vec<[usize; 3]>,
    /// Penalty spring on each root DoF (N/m, N·m/rad); `None` for an eliminated clamp.
    root_spring: Option<f64>,
}

const NONE: usize = usize::MAX;

impl Flexibility {
    pub(super) fn new(model: &Model, dofs: &DofMap, root_spring: Option<f64>) -> Flexibility {
        let elements = model
            .elements
            .iter()
            .map(|e| [e.length_m, 1.0 / e.props.ei, 1.0 / e.props.gj])
            .collect();
        let eqs = (0..dofs.node_count())
            .map(|a| Dof::ALL.map(|d| dofs.eq(a, d).unwrap_or(NONE)))
            .collect();
        Flexibility {
            elements,
            eqs,
            root_spring,
        }
    }

    /// Overwrites each column of `x` (nodal loads over the equations) by K⁻¹ times it.
    pub fn solve_in_place(&self, mut x: MatMut<'_, f64>) {
        let ne = self.elements.len();
        let mut internal = vec![[0.0f64; 3]; ne]; // per element: shear, moment at its outer end, torque
        for c in 0..x.ncols() {
            let mut col = x.as_mut().col_mut(c);
            let load = |col: &faer::ColMut<'_, f64>, a: usize, d: usize| {
                let e = self.eqs[a][d];
                if e == NONE { 0.0 } else { col[e] }
            };
            // Tip inward: S_e = Σ F outboard, M at the outer end of e, torque.
            let (mut s, mut m_inner, mut t) = (0.0, 0.0, 0.0);
            for e in (0..ne).rev() {
                let node = e + 1;
                s += load(&col, node, 0);
                let m_outer = m_inner + load(&col, node, 1);
                t += load(&col, node, 2);
                internal[e] = [s, m_outer, t];
                m_inner = m_outer + s * self.elements[e][0];
            }
            // Root motion: zero for the clamp, reactions / k_p on the penalty springs.
            let (mut v, mut th, mut ph) = (0.0, 0.0, 0.0);
            if let Some(kp) = self.root_spring {
                v = (s + load(&col, 0, 0)) / kp;
                th = (m_inner + load(&col, 0, 1)) / kp;
                ph = (t + load(&col, 0, 2)) / kp;
            }
            let put = |col: &mut faer::ColMut<'_, f64>, a: usize, vals: [f64; 3]| {
                for (d, val) in vals.into_iter().enumerate() {
                    let e = self.eqs[a][d];
                    if e != NONE {
                        col[e] = val;
                    }
                }
            };
            put(&mut col, 0, [v, th, ph]);
            for (e, &[h, inv_ei, inv_gj]) in self.elements.iter().enumerate() {
                let [s, m, t] = internal[e];
                v += th * h + (m * h * h / 2.0 + s * h * h * h / 3.0) * inv_ei;
                th += (m * h + s * h * h / 2.0) * inv_ei;
                ph += t * h * inv_gj;
                put(&mut col, e + 1, [v, th, ph]);
            }
        }
    }
}
