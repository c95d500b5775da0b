//! Soft elastic-root springs: the modes to ~ε however small the spring k > 0 is.
//!
//! Why the plain reduction fails: the statics flexibility of an elastic root is
//! F = F_c + Σ_d r_d r_dᵀ / k_d, where F_c is the wing's flexibility with the soft root DoFs held
//! and r_d the rigid motion of root DoF d (heave: v = 1; root rotation: v = x, θ = 1; twist:
//! φ = 1). A soft k makes the rank-r term dominate: the flexibility's sums (the root motion
//! swamps the elastic deflection) and the eigensolver of C = Lᵀ F L (absolute error ε‖C‖ =
//! ε/ω²_rigid) give the wing modes' μ = 1/ω² only to ε·ω²/ω²_rigid relative — no digit at all on
//! the Goland wing at k_v = 1e-9 N/m (ω² ratio 10¹⁵).
//!
//! The exact split: coordinates z = (q, u), x = T z = u + Σ_d r_d q_d, with q the root motions
//! and u the displacements relative to the rigid motion (zero on the soft root DoFs). Each r_d
//! moves the unsupported wing rigidly and touches no spring but its own (its only root component
//! is d itself), so K r_d = k_d e_d and Tᵀ K T = diag(κ, K_c): the inverse diag(κ⁻¹, F_c) keeps
//! the two scales in separate blocks. With Tᵀ M T = L Lᵀ (q first) the reduced flexibility is
//! C = Lᵀ diag(κ⁻¹, F_c) L = [[A, B], [Bᵀ, E]], the large part confined to the r×r block A. The
//! rigid-like modes span [I; X], where X solves the Riccati equation X A = Bᵀ + E X − X B X
//! (from C [I; X] = [I; X](A + B X)); the fixed point X ← (Bᵀ + E X − X B X) A⁻¹ from X = 0
//! contracts by ρ = ‖A⁻¹‖(‖E‖ + ‖B‖) while ‖X‖ ≤ 2‖B‖‖A⁻¹‖. The wing modes span the orthogonal
//! complement [−Xᵀ; I], on which C is H = E + X (A Xᵀ − B) − Bᵀ Xᵀ with Gram matrix I + X Xᵀ:
//! entries of the wing's own scale (X A Xᵀ ≈ B A⁻¹ Bᵀ is small), so the wing modes come out as
//! accurately as a clamped wing's, and the rigid-like ones (r×r: A + B X + Xᵀ Bᵀ + Xᵀ E X with
//! Gram I + XᵀX) to ~ε of their own ω².
//!
//! Which springs: all kept elastic-root DoFs first; while ρ > [`RHO_MAX`] or cond(A) >
//! [`COND_MAX`] the spring with the smallest rigid compliance m_d/k_d (m_d = r_dᵀ M r_d) goes
//! back into F_c. With no soft spring
//! left the plain reduction is used, and it is accurate there: every deflation candidate failed
//! because λ_min(A) < (‖E‖ + ‖B‖)/ρ_max, so ‖C‖ is a few times the wing's own ‖E‖.

use faer::{Mat, Side};

use crate::assembly::{Dof, Structure};
use crate::error::Error;

/// Largest contraction factor of the Riccati fixed point accepted for a deflation: about 26
/// iterations to ε at the limit, 2–3 for a spring soft enough to need it.
pub const RHO_MAX: f64 = 0.25;

/// Largest condition number of the block A accepted: A is formed whole, so its smallest
/// eigenvalue carries an error ε·λ_max(A); a spring much stiffer than the softest one (a mixed
/// setting) goes back into F_c instead, keeping that loss (and the wing modes' ε·cond(A)·ρ through
/// A⁻¹) below 1e-10.
pub const COND_MAX: f64 = 1e6;

/// Eigenpairs of the deflated reduction.
pub(super) struct Deflated {
    /// ω² ascending (rad²/s²).
    pub omega2: Vec<f64>,
    /// Shapes (physical DoFs), one column per mode, not yet normalised.
    pub phi: Mat<f64>,
    /// The lowest wing (not rigid-like) eigenvalue: the scale of the operator that gave the wing
    /// modes, for the round-off estimates.
    pub lambda_ref: f64,
}

/// The lowest `count` modes with the soft root springs deflated; `None` when no spring is soft
/// enough to need it (or the support is not an elastic root).
pub(super) fn pairs(s: &Structure, count: usize) -> Result<Option<Deflated>, Error> {
    if s.root_spring().is_some() || !s.dofs.penalized().is_empty() {
        return Ok(None); // the penalty clamp: stiff springs, filtered modes
    }
    let springs = s.root_springs();
    let mut soft: Vec<Dof> = Dof::ALL
        .into_iter()
        .filter(|&d| {
            let k = springs[d as usize];
            s.dofs.eq(0, d).is_some() && k > 0.0 && k.is_finite()
        })
        .collect();
    while !soft.is_empty() {
        match attempt(s, &soft, count)? {
            Attempt::Done(d) => return Ok(Some(d)),
            Attempt::Drop(d) => soft.retain(|&x| x != d),
        }
    }
    Ok(None)
}

enum Attempt {
    Done(Deflated),
    /// Not separated enough: retry without this spring.
    Drop(Dof),
}

/// The rigid motion r_d of root DoF `d` over the equations (see the module doc).
pub(super) fn rigid_motion(s: &Structure, d: Dof) -> Vec<f64> {
    let mut r = vec![0.0; s.len()];
    let mut set = |node: usize, dof: Dof, v: f64| {
        if let Some(e) = s.dofs.eq(node, dof) {
            r[e] = v;
        }
    };
    let lengths = s
        .runs
        .iter()
        .flat_map(|run| std::iter::repeat_n(run.element_length_m, run.elements));
    let mut x = 0.0;
    for (node, h) in std::iter::once(0.0).chain(lengths).enumerate() {
        x += h;
        match d {
            Dof::V => set(node, Dof::V, 1.0),
            Dof::Theta => {
                set(node, Dof::V, x);
                set(node, Dof::Theta, 1.0);
            }
            Dof::Phi => set(node, Dof::Phi, 1.0),
        }
    }
    r
}

fn attempt(s: &Structure, soft: &[Dof], count: usize) -> Result<Attempt, Error> {
    let n = s.len();
    let r = soft.len();
    let springs = s.root_springs();
    let slots: Vec<usize> = soft
        .iter()
        .map(|&d| s.dofs.eq(0, d).expect("kept root DoF"))
        .collect();
    let rig: Vec<Vec<f64>> = soft.iter().map(|&d| rigid_motion(s, d)).collect();
    // order[a]: the equation of z's a-th component (q first, then u in equation order).
    let order: Vec<usize> = slots
        .iter()
        .copied()
        .chain((0..n).filter(|i| !slots.contains(i)))
        .collect();
    // M_T = Tᵀ M T; T = I except column slot_d = r_d.
    let m = s.mass();
    let mut mt = m.to_owned();
    for (c, rd) in rig.iter().enumerate() {
        let col = Mat::from_fn(n, 1, |i, _| (0..n).map(|k| m[(i, k)] * rd[k]).sum::<f64>());
        for i in 0..n {
            mt[(i, slots[c])] = col[(i, 0)];
        }
    }
    let mtc = mt.clone();
    for (c, rd) in rig.iter().enumerate() {
        for j in 0..n {
            mt[(slots[c], j)] = (0..n).map(|k| rd[k] * mtc[(k, j)]).sum();
        }
    }
    let mo = Mat::from_fn(n, n, |a, b| {
        0.5 * (mt[(order[a], order[b])] + mt[(order[b], order[a])])
    });
    let md: Vec<f64> = (0..r).map(|c| mo[(c, c)]).collect();
    let llt = mo
        .llt(Side::Lower)
        .map_err(|_| Error::NotPositiveDefinite {
            matrix: "mass",
            free_dofs: n,
        })?;
    let l = llt.L().to_owned();
    // F_T L: the q rows by κ⁻¹, the u rows by the flexibility with the soft root DoFs held.
    let mut held = springs;
    for &d in soft {
        held[d as usize] = f64::INFINITY;
    }
    let mut xs = Mat::<f64>::zeros(n, n);
    for a in 0..n {
        for j in 0..n {
            xs[(order[a], j)] = l[(a, j)];
        }
    }
    s.flexibility()
        .with_root_springs(held)
        .solve_in_place(xs.as_mut());
    let fl = Mat::from_fn(n, n, |a, j| {
        if a < r {
            l[(a, j)] / springs[soft[a] as usize]
        } else {
            xs[(order[a], j)]
        }
    });
    let c = l.transpose() * &fl;
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let nu = n - r;
    let a = c.submatrix(0, 0, r, r).to_owned();
    let b = c.submatrix(0, r, r, nu).to_owned();
    let e = c.submatrix(r, r, nu, nu).to_owned();
    let eig_err = || Error::NoConvergence {
        what: "symmetric eigensolver (soft root springs)".into(),
    };
    let ea = a.self_adjoint_eigen(Side::Lower).map_err(|_| eig_err())?;
    let (amin, amax) = (ea.S()[0], ea.S()[r - 1]);
    let rho = (e.norm_l2() + b.norm_l2()) / amin;
    // Negated on purpose: a NaN ρ (or a non-positive λ_min(A)) is not separated either.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(amin > 0.0 && rho <= RHO_MAX && amax <= COND_MAX * amin) {
        let stiffest = (0..r)
            .min_by(|&i, &j| {
                (md[i] / springs[soft[i] as usize]).total_cmp(&(md[j] / springs[soft[j] as usize]))
            })
            .unwrap_or(0);
        return Ok(Attempt::Drop(soft[stiffest]));
    }
    let ainv = Mat::from_fn(r, r, |i, j| {
        (0..r)
            .map(|k| ea.U()[(i, k)] * ea.U()[(j, k)] / ea.S()[k])
            .sum::<f64>()
    });
    let bt = b.transpose().to_owned();
    let mut x = &bt * &ainv;
    let mut last = f64::INFINITY;
    let mut converged = false;
    for _ in 0..200 {
        let bx = &b * &x;
        let next = (&bt + &e * &x - &x * &bx) * &ainv;
        let diff = (&next - &x).norm_l2();
        x = next;
        let scale = x.norm_l2();
        if diff <= 8.0 * f64::EPSILON * scale || (diff >= last && diff <= 1e-12 * scale) {
            converged = true;
            break;
        }
        last = diff;
    }
    if !converged {
        return Err(Error::NoConvergence {
            what: format!(
                "soft root springs: the rigid-like modes' subspace (Riccati fixed point, contraction {rho:.2e})"
            ),
        });
    }
    // Wing block on [−Xᵀ; I].
    let axt_b = &a * x.transpose() - &b;
    let h = &e + &x * &axt_b - &bt * x.transpose();
    let gw = Mat::<f64>::identity(nu, nu) + &x * x.transpose();
    let (mu_w, t_w) = reduced_eigen(h, gw)?;
    // Rigid-like block on [I; X].
    let hr = &a + &b * &x + x.transpose() * &bt + x.transpose() * &e * &x;
    let gr = Mat::<f64>::identity(r, r) + x.transpose() * &x;
    let (mu_r, t_r) = reduced_eigen(hr, gr)?;
    // (μ, y) with y in z's (q, u) coordinates, descending μ.
    let mut cand: Vec<(f64, Mat<f64>)> = Vec::with_capacity(n);
    for k in 0..r {
        let t = t_r.col(k);
        let xt = &x * t;
        cand.push((
            mu_r[k],
            Mat::from_fn(n, 1, |i, _| if i < r { t[i] } else { xt[i - r] }),
        ));
    }
    for k in 0..nu.min(count) {
        let t = t_w.col(k);
        let xt = x.transpose() * t;
        cand.push((
            mu_w[k],
            Mat::from_fn(n, 1, |i, _| if i < r { -xt[i] } else { t[i - r] }),
        ));
    }
    cand.sort_by(|p, q| q.0.total_cmp(&p.0));
    cand.truncate(count);
    let mut y = Mat::from_fn(n, cand.len(), |i, j| cand[j].1[(i, 0)]);
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    // Physical shapes x = u + Σ_d r_d q_d (u is zero on the soft slots, r_d is 1 there).
    let mut place = vec![0; n];
    for (p, &o) in order.iter().enumerate() {
        place[o] = p;
    }
    let phi = Mat::from_fn(n, y.ncols(), |i, j| {
        let u = if place[i] >= r { y[(place[i], j)] } else { 0.0 };
        u + (0..r).map(|c| rig[c][i] * y[(c, j)]).sum::<f64>()
    });
    Ok(Attempt::Done(Deflated {
        omega2: cand.iter().map(|p| 1.0 / p.0).collect(),
        phi,
        lambda_ref: 1.0 / mu_w[0],
    }))
}

/// Eigenpairs of H t = μ G t (G SPD, near I), μ descending, t G-orthonormal.
fn reduced_eigen(h: Mat<f64>, g: Mat<f64>) -> Result<(Vec<f64>, Mat<f64>), Error> {
    let k = h.nrows();
    let g = Mat::from_fn(k, k, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let lg = g.llt(Side::Lower).map_err(|_| Error::NoConvergence {
        what: "soft root springs: Gram matrix of the split".into(),
    })?;
    let lg = lg.L().to_owned();
    let mut w = h;
    lg.solve_lower_triangular_in_place(w.as_mut());
    let mut w = w.transpose().to_owned();
    lg.solve_lower_triangular_in_place(w.as_mut());
    let w = Mat::from_fn(k, k, |i, j| 0.5 * (w[(i, j)] + w[(j, i)]));
    let evd = w
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::NoConvergence {
            what: "symmetric eigensolver (soft root springs)".into(),
        })?;
    let mut t = Mat::from_fn(k, k, |i, c| evd.U()[(i, k - 1 - c)]);
    lg.transpose().solve_upper_triangular_in_place(t.as_mut());
    Ok(((0..k).map(|c| evd.S()[k - 1 - c]).collect(), t))
}
