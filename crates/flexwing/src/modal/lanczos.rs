//! Shift-invert Lanczos with thick restart (Krylov–Schur form, Stewart 2001; for a symmetric
//! operator this is the thick-restart Lanczos of Wu & Simon 2000) in the M inner product.
//!
//! The operator is T = (K − σM)⁻¹M, self-adjoint in ⟨x, y⟩_M = xᵀMy; its largest eigenvalues
//! θ = 1/(ω² − σ) are the modes nearest σ from above. Every new Krylov vector is M-orthogonalised
//! against the whole basis twice (classical Gram–Schmidt, "twice is enough"), so the basis stays
//! M-orthonormal to ~ε and no spurious copies appear. After `ncv` vectors the projected matrix is
//! diagonalised, the `keep` best Ritz vectors are kept with their coupling to the residual vector
//! (the relation T V = V S + v bᵀ), and the expansion continues. A Ritz pair is converged when its
//! residual ‖Tφ − θφ‖_M = |b·y| is at most `tol·θ`.
//!
//! Storage: the basis, n·(ncv + 1) doubles; restarts rotate it in place.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};

use crate::error::Error;

/// Settings of the iteration.
#[derive(Debug, Clone, Copy)]
pub struct LanczosOptions {
    /// Basis size before a restart (at least wanted + 2).
    pub ncv: usize,
    /// Relative residual of a converged Ritz pair, ‖Tφ − θφ‖_M ≤ tol·θ.
    pub tol: f64,
    pub max_restarts: usize,
}

/// Ritz values (descending) and M-orthonormal Ritz vectors of the `wanted` largest eigenvalues.
pub struct LanczosResult {
    pub theta: Vec<f64>,
    pub vectors: Mat<f64>,
    /// ‖Tφ − θφ‖_M / θ for each pair.
    pub residuals: Vec<f64>,
}

/// Runs the iteration. `solve(x)` overwrites x by (K − σM)⁻¹x, `mass(x, y)` writes M x into y
/// (one column each); T = solve ∘ mass.
pub fn largest(
    n: usize,
    wanted: usize,
    opts: LanczosOptions,
    mut solve: impl FnMut(&mut Mat<f64>),
    mass: impl Fn(MatRef<'_, f64>, &mut Mat<f64>),
) -> Result<LanczosResult, Error> {
    let ncv = opts.ncv.max(wanted + 2).min(n);
    let keep = (wanted + (ncv - wanted) / 2).min(ncv - 1).max(wanted);
    let mut v = Mat::<f64>::zeros(n, ncv + 1);
    // Projected matrix: T V[:, ..p] = V[:, ..=p] H[..=p, ..p].
    let mut h = Mat::<f64>::zeros(ncv + 1, ncv);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut random = |x: &mut Mat<f64>| {
        for e in x.col_mut(0).iter_mut() {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            *e = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        }
    };
    let dot = |a: &Mat<f64>, b: &Mat<f64>| -> f64 { a.col(0).transpose() * b.col(0) };
    // Work vectors, allocated once: a fresh n-vector per operation costs page faults.
    let mut w = Mat::<f64>::zeros(n, 1);
    let mut mw = Mat::<f64>::zeros(n, 1);
    let mut z = Mat::<f64>::zeros(n, 1); // M v_j of the newest basis vector
    // M-orthogonalise x against V[:, ..k] by classical Gram–Schmidt, repeated while a pass
    // shrinks the norm by more than 1/√2 (Daniel–Gragg–Kaufman–Stewart). `mx` = M x on entry
    // and on return; returns the coefficients and the final M-norm.
    let orthogonalize = |v: &Mat<f64>, x: &mut Mat<f64>, mx: &mut Mat<f64>, k: usize| {
        let mut coef = Mat::<f64>::zeros(k, 1);
        let mut c = Mat::<f64>::zeros(k, 1);
        let mut norm = dot(x, mx).max(0.0).sqrt();
        for _ in 0..3 {
            matmul(
                c.as_mut(),
                Accum::Replace,
                v.subcols(0, k).transpose(),
                mx.as_ref(),
                1.0,
                PAR,
            );
            matmul(
                x.as_mut(),
                Accum::Add,
                v.subcols(0, k),
                c.as_ref(),
                -1.0,
                PAR,
            );
            coef += &c;
            mass(x.as_ref(), mx);
            let new = dot(x, mx).max(0.0).sqrt();
            let done = new > std::f64::consts::FRAC_1_SQRT_2 * norm;
            norm = new;
            if done {
                break;
            }
        }
        (coef, norm)
    };
    random(&mut w);
    mass(w.as_ref(), &mut mw);
    let nw = dot(&w, &mw).sqrt();
    v.col_mut(0).copy_from((&w * (1.0 / nw)).col(0));
    z.copy_from(&mw * (1.0 / nw));
    let mut p = 0; // vectors in the relation
    for restart in 0..=opts.max_restarts {
        for j in p..ncv {
            w.copy_from(&z);
            solve(&mut w);
            if j > p {
                // Three-term Lanczos step first (T is M-self-adjoint: T v_j couples only to
                // v_{j-1}, v_j, v_{j+1}); the full pass then removes what round-off left.
                let alpha = dot(&z, &w);
                let b_prev = h[(j, j - 1)];
                let (vj, vp) = (v.col(j), v.col(j - 1));
                for ((wi, a), b) in w.col_mut(0).iter_mut().zip(vj.iter()).zip(vp.iter()) {
                    *wi -= alpha * a + b_prev * b;
                }
                h[(j, j)] += alpha;
                h[(j - 1, j)] += b_prev;
            }
            mass(w.as_ref(), &mut mw);
            let (coef, mut beta) = orthogonalize(&v, &mut w, &mut mw, j + 1);
            for i in 0..=j {
                h[(i, j)] += coef[(i, 0)];
            }
            let scale = (0..=j).map(|i| h[(i, j)].abs()).fold(0.0, f64::max);
            if beta <= 1e-13 * scale {
                // Invariant subspace: continue from a fresh direction, uncoupled.
                random(&mut w);
                mass(w.as_ref(), &mut mw);
                let (_, nw) = orthogonalize(&v, &mut w, &mut mw, j + 1);
                beta = 0.0;
                w *= 1.0 / nw;
                mw *= 1.0 / nw;
            } else {
                w *= 1.0 / beta;
                mw *= 1.0 / beta;
            }
            v.col_mut(j + 1).copy_from(w.col(0));
            std::mem::swap(&mut z, &mut mw);
            h[(j + 1, j)] = beta;
        }
        let s = Mat::from_fn(ncv, ncv, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
        let evd = s
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| Error::NoConvergence {
                what: "Lanczos projected eigenproblem".into(),
            })?;
        // Descending Ritz values; coupling to the residual vector is H[ncv, ..] · y.
        let order: Vec<usize> = (0..ncv).rev().collect();
        let theta: Vec<f64> = order.iter().map(|&i| evd.S()[i]).collect();
        let coupling: Vec<f64> = order
            .iter()
            .map(|&i| (0..ncv).map(|r| h[(ncv, r)] * evd.U()[(r, i)]).sum())
            .collect();
        let residual: Vec<f64> = (0..ncv)
            .map(|i| coupling[i].abs() / theta[i].abs().max(f64::MIN_POSITIVE))
            .collect();
        let converged = residual[..wanted].iter().all(|&r| r <= opts.tol);
        let kept = if converged { wanted } else { keep };
        let y = Mat::from_fn(ncv, kept, |r, c| evd.U()[(r, order[c])]);
        // V[:, ..kept] ← V[:, ..ncv] Y, in place by blocks of rows (no n × kept temporary).
        ritz_in_place(&mut v, ncv, &y);
        if converged || restart == opts.max_restarts {
            if !converged {
                return Err(Error::NoConvergence {
                    what: format!(
                        "Lanczos: {wanted} modes not converged to {:.0e} after {restart} restarts (worst residual {:.1e})",
                        opts.tol,
                        residual[..wanted].iter().fold(0.0f64, |a, &b| a.max(b))
                    ),
                });
            }
            // Shrink the basis to the Ritz vectors in place.
            let mut vectors = v;
            vectors.truncate(n, wanted);
            return Ok(LanczosResult {
                theta: theta[..wanted].to_vec(),
                vectors,
                residuals: residual[..wanted].to_vec(),
            });
        }
        // Thick restart: V[:, ..kept] = Ritz vectors, V[:, kept] = the residual vector, whose
        // M product `z` is the newest one.
        let last = v.col(ncv).to_owned();
        v.col_mut(kept).copy_from(&last);
        h.fill(0.0);
        for i in 0..kept {
            h[(i, i)] = theta[i];
            h[(kept, i)] = coupling[i];
        }
        p = kept;
    }
    unreachable!("the loop returns at the last restart")
}

/// Parallelism of the basis products (memory-bound; both cores help on the 2-core machine).
const PAR: Par = Par::Rayon(std::num::NonZeroUsize::new(2).unwrap());

/// V[:, ..k] ← V[:, ..ncv] · Y (Y is ncv × k, k ≤ ncv), a block of rows at a time.
fn ritz_in_place(v: &mut Mat<f64>, ncv: usize, y: &Mat<f64>) {
    const ROWS: usize = 2048;
    let (n, k) = (v.nrows(), y.ncols());
    let mut tmp = Mat::<f64>::zeros(ROWS.min(n), k);
    let mut r0 = 0;
    while r0 < n {
        let rows = ROWS.min(n - r0);
        matmul(
            tmp.subrows_mut(0, rows),
            Accum::Replace,
            v.subrows(r0, rows).subcols(0, ncv),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        v.subrows_mut(r0, rows)
            .subcols_mut(0, k)
            .copy_from(tmp.subrows(0, rows));
        r0 += rows;
    }
}
