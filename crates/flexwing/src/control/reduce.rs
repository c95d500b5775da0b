//! Balanced truncation and balanced residualization by the square-root method, and the H∞
//! error of a reduction on a frequency grid.
//!
//! Gramians (Moore 1981): A P + P Aᵀ + B Bᵀ = 0 and Aᵀ Q + Q A + Cᵀ C = 0 ([`lyap`]); the
//! Hankel singular values σ_i = √λ_i(PQ). Square-root method (Tombs & Postlethwaite 1987;
//! Laub, Heath, Paige & Ward 1987): with factors P = L_c L_cᵀ, Q = L_o L_oᵀ and the SVD
//! L_oᵀ L_c = U Σ Vᵀ, the balancing projections T_r = L_c V_r Σ_r^{-1/2},
//! T_l = L_o U_r Σ_r^{-1/2} (T_lᵀ T_r = I) give A_r = T_lᵀ A T_r, B_r = T_lᵀ B, C_r = C T_r
//! without forming the ill-conditioned balancing transformation itself. The factors come from
//! the symmetric eigendecomposition P = V Λ Vᵀ, L = V Λ^{1/2} (negative round-off eigenvalues
//! set to 0), which works for semidefinite Gramians where a Cholesky factorisation fails.
//!
//! Truncation keeps D; residualization (singular perturbation, Liu & Anderson 1989) sets the
//! discarded balanced states' derivatives to zero: A_r = A₁₁ − A₁₂A₂₂⁻¹A₂₁, B_r = B₁ − A₁₂A₂₂⁻¹B₂,
//! C_r = C₁ − C₂A₂₂⁻¹A₂₁, D_r = D − C₂A₂₂⁻¹B₂ (exact at ω = 0). Both satisfy the bound
//! ‖G − G_r‖_∞ ≤ 2 Σ_{i>r} σ_i (Glover 1984; Zhou, Doyle & Glover 1996, Thm 7.9).
//!
//! The state is first scaled by a diagonal similarity (powers of 2, Parlett & Reinsch 1969).
//! Unstable systems: sign(A) splits the state space into the stable and antistable invariant
//! subspaces (spectral projectors (I ∓ sign(A))/2; Kenney & Laub 1995 § 7); the stable part is
//! reduced and the unstable part kept exactly (Zhou, Doyle & Glover 1996 § 7.3 remark), so the
//! bound is on the stable part's error, which is the whole error.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, Side, c64};

use super::riccati::{lyap, matrix_sign};
use super::{all_finite, bad, check_shape, fro, transpose};
use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

/// A reduced system and what bounds its error.
#[derive(Debug, Clone)]
pub struct Reduction {
    /// The reduced system: the original inputs and outputs, states `bt.1..r` (the reduced
    /// stable part, balanced, in decreasing σ) then `bt.unstable.1..` (the kept unstable part).
    pub system: StateSpace,
    /// Hankel singular values of the stable part, decreasing (all of them).
    pub hankel: Vec<f64>,
    /// The a-priori bound 2 Σ of the discarded Hankel singular values on ‖G − G_r‖_∞.
    pub bound: f64,
    /// States of the unstable part (kept exactly).
    pub unstable: usize,
}

fn check_system(sys: &StateSpace) -> Result<(usize, usize, usize), Error> {
    sys.require_continuous("balanced reduction")?;
    let n = sys.a.nrows();
    let (m, p) = (sys.b.ncols(), sys.c.nrows());
    check_shape("a", &sys.a, n, n)?;
    check_shape("b", &sys.b, n, m)?;
    check_shape("c", &sys.c, p, n)?;
    check_shape("d", &sys.d, p, m)?;
    Ok((n, m, p))
}

/// A factor L with L Lᵀ = P for a symmetric positive semidefinite P.
fn psd_factor(p: &Mat<f64>, what: &str) -> Result<Mat<f64>, Error> {
    let evd = p
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::NoConvergence {
            what: format!("eigendecomposition of the {what} Gramian"),
        })?;
    let (s, u) = (evd.S(), evd.U());
    let n = p.nrows();
    Ok(Mat::from_fn(n, n, |i, j| u[(i, j)] * s[j].max(0.0).sqrt()))
}

/// The stable/unstable split: (A_s, B_s, C_s) and (A_u, B_u, C_u) in the bases of the two
/// invariant subspaces of A.
struct Split {
    stable: (Mat<f64>, Mat<f64>, Mat<f64>),
    unstable: (Mat<f64>, Mat<f64>, Mat<f64>),
}

/// Diagonal balancing by powers of 2 (Parlett & Reinsch 1969, LAPACK `dgebal` without
/// permutations): A ← D⁻¹AD, B ← D⁻¹B, C ← CD with D chosen so that each state's row and
/// column norms are within a factor 2. Exact in floating point; a similarity, so the transfer
/// function and the Hankel singular values are unchanged, while the sign function and the
/// Gramians of a badly scaled plant (the Goland plant mixes m, rad and aerodynamic lag states:
/// ‖A‖_F = 1.9e6 for |λ| ≤ 1.1e3, 3.1e3 balanced) lose far fewer digits.
fn diagonal_balance(sys: &StateSpace) -> StateSpace {
    let mut s = sys.clone();
    let n = s.a.nrows();
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for k in 0..n {
                if k != i {
                    c += s.a[(k, i)] * s.a[(k, i)];
                    r += s.a[(i, k)] * s.a[(i, k)];
                }
            }
            let (mut c, mut r) = (c.sqrt(), r.sqrt());
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let total = c + r;
            let mut f = 1.0;
            while c < r / 2.0 && f < 1e150 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= 2.0 * r && f > 1e-150 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if c + r < 0.95 * total {
                changed = true;
                for k in 0..n {
                    s.a[(k, i)] *= f;
                    s.a[(i, k)] /= f;
                }
                for j in 0..s.b.ncols() {
                    s.b[(i, j)] /= f;
                }
                for k in 0..s.c.nrows() {
                    s.c[(k, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    s
}

fn split(sys: &StateSpace) -> Result<Split, Error> {
    let sys = &diagonal_balance(sys);
    let n = sys.a.nrows();
    let sg = matrix_sign(&sys.a).map_err(|e| match e {
        Error::Singular { .. } => bad(
            "a",
            "has an eigenvalue on the imaginary axis (an integrator or an undamped mode): \
             balanced reduction needs the stable and unstable parts separated",
        ),
        e => e,
    })?;
    // Projector onto the unstable subspace, (I + sign A)/2, of rank trace = n_u.
    let pu = Mat::from_fn(n, n, |i, j| {
        0.5 * (sg[(i, j)] + if i == j { 1.0 } else { 0.0 })
    });
    let nu = (0..n).map(|i| pu[(i, i)]).sum::<f64>().round().max(0.0) as usize;
    let nu = nu.min(n);
    if nu == 0 {
        return Ok(Split {
            stable: (sys.a.clone(), sys.b.clone(), sys.c.clone()),
            unstable: (
                Mat::zeros(0, 0),
                Mat::zeros(0, sys.b.ncols()),
                Mat::zeros(sys.c.nrows(), 0),
            ),
        });
    }
    let ps = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - pu[(i, j)]);
    let basis = |p: &Mat<f64>, r: usize| -> Result<Mat<f64>, Error> {
        let svd = p.svd().map_err(|_| Error::NoConvergence {
            what: "SVD of a spectral projector".into(),
        })?;
        Ok(svd.U().subcols(0, r).to_owned())
    };
    let us = basis(&ps, n - nu)?;
    let uu = basis(&pu, nu)?;
    let t = Mat::from_fn(n, n, |i, j| {
        if j < n - nu {
            us[(i, j)]
        } else {
            uu[(i, j - (n - nu))]
        }
    });
    let lu = t.partial_piv_lu();
    let ti = lu.inverse();
    let at = &ti * &sys.a * &t;
    let bt = &ti * &sys.b;
    let ct = &sys.c * &t;
    if !all_finite(&at) {
        return Err(Error::Singular {
            stage: "balanced reduction".into(),
            detail: "the stable and unstable invariant subspaces of A are nearly parallel".into(),
        });
    }
    let ns = n - nu;
    let coupling =
        fro(&at.submatrix(0, ns, ns, nu).to_owned()) + fro(&at.submatrix(ns, 0, nu, ns).to_owned());
    if coupling > 1e-6 * fro(&sys.a) {
        return Err(Error::Singular {
            stage: "balanced reduction".into(),
            detail: format!(
                "the stable/unstable split of A is inaccurate (coupling {coupling:.3e} vs ‖A‖_F \
                 {:.3e})",
                fro(&sys.a)
            ),
        });
    }
    let au = at.submatrix(ns, ns, nu, nu).to_owned();
    // An eigenvalue at the imaginary axis to working precision lands on either side: refuse it
    // rather than reduce a system whose split is arbitrary.
    let margin = au
        .eigenvalues()
        .map_err(|_| Error::NoConvergence {
            what: "eigenvalues of the unstable part".into(),
        })?
        .iter()
        .map(|l| l.re)
        .fold(f64::INFINITY, f64::min);
    if margin <= 1e-8 * fro(&sys.a) {
        return Err(bad(
            "a",
            format!(
                "has an eigenvalue at the imaginary axis to working precision (Re λ = \
                 {margin:.3e}): balanced reduction needs the stable and unstable parts separated"
            ),
        ));
    }
    Ok(Split {
        stable: (
            at.submatrix(0, 0, ns, ns).to_owned(),
            bt.subrows(0, ns).to_owned(),
            ct.subcols(0, ns).to_owned(),
        ),
        unstable: (
            at.submatrix(ns, ns, nu, nu).to_owned(),
            bt.subrows(ns, nu).to_owned(),
            ct.subcols(ns, nu).to_owned(),
        ),
    })
}

/// σ (decreasing), T_l, T_r.
type Balanced = (Vec<f64>, Mat<f64>, Mat<f64>);

/// The square-root balancing of a stable (A, B, C): the Hankel singular values and the
/// projections T_l, T_r of all `keep` states with σ above the rounding level.
fn balance(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> Result<Balanced, Error> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), Mat::zeros(0, 0), Mat::zeros(0, 0)));
    }
    let p = lyap(a, &(b * b.transpose()))?;
    let q = lyap(&transpose(a), &(c.transpose() * c))?;
    let lc = psd_factor(&p, "controllability")?;
    let lo = psd_factor(&q, "observability")?;
    let svd = (lo.transpose() * &lc)
        .svd()
        .map_err(|_| Error::NoConvergence {
            what: "SVD of the Gramian factors' product".into(),
        })?;
    let sigma: Vec<f64> = (0..n).map(|i| svd.S()[i]).collect();
    // States with σ_i below n ε σ₁ are uncontrollable or unobservable to working precision:
    // they are never kept (their Σ^{-1/2} would amplify round-off).
    let floor = n as f64 * f64::EPSILON * sigma[0];
    let keep = sigma.iter().take_while(|&&s| s > floor).count();
    let (u, v) = (svd.U(), svd.V());
    let tr = Mat::from_fn(n, keep, |i, j| {
        (0..n).map(|k| lc[(i, k)] * v[(k, j)]).sum::<f64>() / sigma[j].sqrt()
    });
    let tl = Mat::from_fn(n, keep, |i, j| {
        (0..n).map(|k| lo[(i, k)] * u[(k, j)]).sum::<f64>() / sigma[j].sqrt()
    });
    Ok((sigma, tl, tr))
}

/// The Hankel singular values of the stable part of `sys`, decreasing.
pub fn hankel_singular_values(sys: &StateSpace) -> Result<Vec<f64>, Error> {
    check_system(sys)?;
    let sp = split(sys)?;
    let (a, b, c) = &sp.stable;
    Ok(balance(a, b, c)?.0)
}

fn reduce(sys: &StateSpace, order: usize, residualize: bool) -> Result<Reduction, Error> {
    let (n, m, p) = check_system(sys)?;
    // N ≥ n reduces nothing: refused rather than returning the (possibly smaller, minimal)
    // balanced realisation under a name that promises a reduction to N states.
    if order >= n {
        return Err(InputError::new(
            "order",
            format!("is {order}, at or above the system's order ({n} states): nothing to reduce"),
        )
        .hint(format!(
            "N < {n}; the Hankel singular values printed by a smaller N show how many states \
             matter"
        ))
        .into());
    }
    let sp = split(sys)?;
    let nu = sp.unstable.0.nrows();
    if order < nu {
        return Err(bad(
            "order",
            format!("is {order}, below the {nu} unstable states that are kept exactly"),
        ));
    }
    let (a, b, c) = &sp.stable;
    let ns = a.nrows();
    let r = (order - nu).min(ns);
    let (sigma, tl, tr) = balance(a, b, c)?;
    let keep = tl.ncols();
    // fold from +0 (an empty f64 sum is −0).
    let bound = 2.0 * sigma.iter().skip(r).fold(0.0, |a, s| a + s);
    let rk = r.min(keep);
    // The balanced realization of the kept (minimal) part.
    let ab = tl.transpose() * a * &tr;
    let bb = tl.transpose() * b;
    let cb = c * &tr;
    let (ar, br, cr, dr) = if residualize && rk < keep {
        let a11 = ab.submatrix(0, 0, rk, rk).to_owned();
        let a12 = ab.submatrix(0, rk, rk, keep - rk).to_owned();
        let a21 = ab.submatrix(rk, 0, keep - rk, rk).to_owned();
        let a22 = ab.submatrix(rk, rk, keep - rk, keep - rk).to_owned();
        let lu = a22.partial_piv_lu();
        let x = lu.solve(&a21);
        let y = lu.solve(bb.subrows(rk, keep - rk).to_owned());
        if !all_finite(&x) || !all_finite(&y) {
            return Err(Error::Singular {
                stage: "balanced residualization".into(),
                detail: "A₂₂ of the discarded states is singular".into(),
            });
        }
        let b1 = bb.subrows(0, rk).to_owned();
        let c1 = cb.subcols(0, rk).to_owned();
        let c2 = cb.subcols(rk, keep - rk).to_owned();
        (
            &a11 - &a12 * &x,
            &b1 - &a12 * &y,
            &c1 - &c2 * &x,
            &sys.d - &c2 * &y,
        )
    } else {
        (
            ab.submatrix(0, 0, rk, rk).to_owned(),
            bb.subrows(0, rk).to_owned(),
            cb.subcols(0, rk).to_owned(),
            sys.d.clone(),
        )
    };
    let (au, bu, cu) = &sp.unstable;
    let nr = rk + nu;
    let a_full = Mat::from_fn(nr, nr, |i, j| match (i < rk, j < rk) {
        (true, true) => ar[(i, j)],
        (false, false) => au[(i - rk, j - rk)],
        _ => 0.0,
    });
    let b_full = Mat::from_fn(
        nr,
        m,
        |i, j| if i < rk { br[(i, j)] } else { bu[(i - rk, j)] },
    );
    let c_full = Mat::from_fn(
        p,
        nr,
        |i, j| if j < rk { cr[(i, j)] } else { cu[(i, j - rk)] },
    );
    let mut states: Vec<String> = (1..=rk).map(|i| format!("bt.{i}")).collect();
    states.extend((1..=nu).map(|i| format!("bt.unstable.{i}")));
    Ok(Reduction {
        system: StateSpace {
            a: a_full,
            b: b_full,
            c: c_full,
            d: dr,
            dt: 0.0,
            states,
            inputs: sys.inputs.clone(),
            outputs: sys.outputs.clone(),
        },
        hankel: sigma,
        bound,
        unstable: nu,
    })
}

/// Balanced truncation of `sys` to `order` states (the unstable states, kept exactly,
/// included; fewer when the stable part has fewer minimal states). D is kept.
///
/// Errors: a discrete system or shapes ([`Error::Input`]); `order` below the unstable count or
/// at or above the system's order ([`Error::Input`] `order`); an eigenvalue of A on the imaginary axis ([`Error::Input`] `a`);
/// the Lyapunov solves' errors.
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<Reduction, Error> {
    reduce(sys, order, false)
}

/// Balanced residualization (singular perturbation of the balanced realization) of `sys` to
/// `order` states: matches the DC gain of the stable part exactly. Errors as
/// [`balanced_truncation`].
pub fn balanced_residualization(sys: &StateSpace, order: usize) -> Result<Reduction, Error> {
    reduce(sys, order, true)
}

fn response(sys: &StateSpace, w: f64) -> Result<Mat<c64>, Error> {
    let n = sys.a.nrows();
    let m = Mat::<c64>::from_fn(n, n, |i, j| {
        c64::new(-sys.a[(i, j)], if i == j { w } else { 0.0 })
    });
    let b = Mat::<c64>::from_fn(n, sys.b.ncols(), |i, j| c64::new(sys.b[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&b);
    let c = Mat::<c64>::from_fn(sys.c.nrows(), n, |i, j| c64::new(sys.c[(i, j)], 0.0));
    let d = Mat::<c64>::from_fn(sys.d.nrows(), sys.d.ncols(), |i, j| {
        c64::new(sys.d[(i, j)], 0.0)
    });
    let h = &c * &x + &d;
    let finite = (0..h.ncols())
        .all(|j| (0..h.nrows()).all(|i| h[(i, j)].re.is_finite() && h[(i, j)].im.is_finite()));
    if !finite {
        return Err(Error::Singular {
            stage: "hinf_error_on_grid".into(),
            detail: format!("iωI − A is singular at ω = {w} rad/s (a pole on the grid)"),
        });
    }
    Ok(h)
}

/// max over the grid of σ_max(G(iω) − G_r(iω)) and the ω (rad/s) where it is reached: a lower
/// estimate of ‖G − G_r‖_∞ (the grid must resolve the lightly damped peaks).
///
/// Errors: discrete systems, different channel counts, an empty or non-finite grid
/// ([`Error::Input`] `omega`), a pole on the grid ([`Error::Singular`]).
pub fn hinf_error_on_grid(
    full: &StateSpace,
    reduced: &StateSpace,
    omega: &[f64],
) -> Result<(f64, f64), Error> {
    check_system(full)?;
    check_system(reduced)?;
    if full.b.ncols() != reduced.b.ncols() || full.c.nrows() != reduced.c.nrows() {
        return Err(bad(
            "reduced",
            format!(
                "has {} inputs and {} outputs, the full system {} and {}",
                reduced.b.ncols(),
                reduced.c.nrows(),
                full.b.ncols(),
                full.c.nrows()
            ),
        ));
    }
    if omega.is_empty() || omega.iter().any(|w| !w.is_finite()) {
        return Err(bad(
            "omega",
            "must be a non-empty list of finite frequencies (rad/s)",
        ));
    }
    let mut best = (0.0, omega[0]);
    for &w in omega {
        let e = &response(full, w)? - &response(reduced, w)?;
        let s = e
            .singular_values()
            .map_err(|_| Error::NoConvergence {
                what: "hinf_error_on_grid: SVD".into(),
            })?
            .into_iter()
            .fold(0.0, f64::max);
        if s > best.0 {
            best = (s, w);
        }
    }
    Ok(best)
}
