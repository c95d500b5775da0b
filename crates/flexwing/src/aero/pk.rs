//! The p-k sweep (Hassig 1971) of a [`FlutterProblem`]: per branch and speed, the root p of
//!
//! ```text
//! T(p, ω) η = [p² I + p (Ĉ_s + A_I(ω)/ω + gΩ²/ω) + Ω² + A_R(ω)] η = 0,   ω = |Im p|
//! ```
//!
//! (A = A_R + i A_I the aerodynamic operator at the current ω, see `aero_omega` for overdamped
//! roots), followed from speed to speed by eigenvector continuity, sign changes of ζ refined by
//! bisection with the root re-tracked from the stable side. The result types and the k method
//! are in flutter.rs.

use faer::{Mat, c64};

use super::flutter::{
    Branch, Crossing, Finding, FlutterPoint, FlutterProblem, FlutterSweep, MAX_BRACKET_ZETA_STEP,
    MAX_TRACK_SOLVES, MIN_AERO_OMEGA_FRACTION, Root, TRACK_MAX_DP, TRACK_MIN_MAC, mac,
};
use crate::error::Error;

use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// What the p-k solver spent, summed over every sweep of the process since it started (the
/// counters are process-wide; take the difference of two [`work`] readings around a sweep).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PkWork {
    /// Root solves: one per branch and speed, and per trial speed of a re-tracking or bisection.
    pub solves: u64,
    /// Newton iterations over all solves (each one evaluation of A(iω) and dA/dω and one
    /// (r + 1) × (r + 1) complex LU).
    pub newton_iterations: u64,
    /// Solves in which Newton did not converge or landed on another shape, so the full eigen
    /// solve decided.
    pub eigen_fallbacks: u64,
    /// Full 2r × 2r real eigen solves (all inside the fallbacks).
    pub eigen_solves: u64,
}

impl std::ops::Sub for PkWork {
    type Output = PkWork;
    fn sub(self, o: PkWork) -> PkWork {
        PkWork {
            solves: self.solves - o.solves,
            newton_iterations: self.newton_iterations - o.newton_iterations,
            eigen_fallbacks: self.eigen_fallbacks - o.eigen_fallbacks,
            eigen_solves: self.eigen_solves - o.eigen_solves,
        }
    }
}

static SOLVES: AtomicU64 = AtomicU64::new(0);
static NEWTON_ITERATIONS: AtomicU64 = AtomicU64::new(0);
static EIGEN_FALLBACKS: AtomicU64 = AtomicU64::new(0);
static EIGEN_SOLVES: AtomicU64 = AtomicU64::new(0);

/// The p-k work done so far by this process (see [`PkWork`]).
pub fn work() -> PkWork {
    PkWork {
        solves: SOLVES.load(Relaxed),
        newton_iterations: NEWTON_ITERATIONS.load(Relaxed),
        eigen_fallbacks: EIGEN_FALLBACKS.load(Relaxed),
        eigen_solves: EIGEN_SOLVES.load(Relaxed),
    }
}

fn aero_omega(p: c64) -> f64 {
    p.im.abs().max(MIN_AERO_OMEGA_FRACTION * p.norm()).max(1e-9)
}

/// Which Jacobian [`FlutterProblem::pk_newton`] uses.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Jacobian {
    /// With dT/dω: Newton on the p-k condition, quadratic.
    Exact,
    /// Without it (ω lagged one step): Newton on p for the current ω, a successive
    /// substitution on ω, linear at the rate |∂p/∂ω|.
    Lagged,
}

/// Steps of the exact Newton on an oscillatory root: from a guess inside its basin it
/// converges in 2–5 (quadratic); more means it is wandering (past a fold there is no root to
/// converge to), and the eigen solve chooses instead. Nearly real roots, on which ω is lagged,
/// keep the 60 steps of the linear iteration.
const EXACT_NEWTON_STEPS: usize = 12;

/// Rounds of eigen solve and polish of [`FlutterProblem::pk_solve`]'s fallback.
const EIGEN_ROUNDS: usize = 2;

/// [`aero_omega`] and the gradient (∂ω/∂σ, ∂ω/∂Im p) at p = σ + i Im p that Newton's step
/// uses: (0, sign Im p) on an oscillatory root (ω = |Im p|); 0 on a nearly real one
/// (ω = 1 % of |p|, or the floor), where ω stays lagged one step as in the linear iteration:
/// ω = |p|/100 has a kink at p = 0, where a real root crosses zero at divergence, and strip
/// theory's A_I/ω varies like ln k there, so T(p, ω(p)) is not differentiable at the crossing;
/// with ω frozen T is a quadratic in p, and the substitution on ω contracts (|∂ω/∂p| = 1/100).
fn aero_omega_with_gradient(p: c64) -> (f64, (f64, f64)) {
    let w = aero_omega(p);
    let grad = if p.im.abs() == w {
        (0.0, p.im.signum())
    } else {
        (0.0, 0.0)
    };
    (w, grad)
}

/// One p-k branch: its table, flutter points, findings and root at every speed.
type BranchSweep = (Branch, Vec<FlutterPoint>, Vec<Finding>, Vec<Root>);

impl FlutterProblem {
    /// Roots p (Im p > 0) and their displacement eigenvectors of the p-k matrix at (U, ω).
    fn pk_roots(&self, u: f64, omega: f64) -> Result<Vec<(c64, Vec<c64>)>, Error> {
        let n = self.n();
        let a = self.aero.try_evaluate(self.rho, u, omega)?;
        let w = omega.max(1e-9);
        let mut sys = Mat::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            sys[(i, n + i)] = 1.0;
            for j in 0..n {
                let kstr = if i == j {
                    self.basis.omega_rad_s[i].powi(2)
                } else {
                    0.0
                };
                sys[(n + i, j)] = -(kstr + a[(i, j)].re);
                sys[(n + i, n + j)] =
                    -(self.damping[(i, j)] + a[(i, j)].im / w + self.g * kstr / w);
            }
        }
        let evd = sys.eigen().map_err(|_| Error::NoConvergence {
            what: "p-k eigenvalues".into(),
        })?;
        let (s, v) = (evd.S(), evd.U());
        Ok((0..2 * n)
            // Oscillatory roots (Im p > 0) and real roots (an overdamped branch, Im p = 0).
            .filter(|&i| s[i].im > 0.0 || s[i].im.abs() <= 1e-12 * s[i].norm())
            .map(|i| {
                (
                    c64::new(s[i].re, s[i].im.abs()),
                    (0..n).map(|r| v[(r, i)]).collect(),
                )
            })
            .collect())
    }

    /// Converges one branch at speed `u` from a previous root (or a guess extrapolated from
    /// it): Newton on the p-k condition itself ([`Self::pk_newton`], quadratic), falling back to
    /// the full eigen solve with MAC selection, polished by the same Newton, when Newton fails or
    /// lands on a shape unlike the previous one. `None` when neither converges to a root of
    /// that shape: the p-k condition has no solution near `prev` (past a fold where an
    /// oscillatory root leaves for the real axis).
    fn pk_solve(&self, u: f64, prev: &Root) -> Result<Option<Root>, Error> {
        SOLVES.fetch_add(1, Relaxed);
        if let Some((r, _)) = self.pk_newton(u, prev, Jacobian::Exact)
            && mac(&r.vec, &prev.vec) > 0.5
        {
            return Ok(Some(r));
        }
        self.pk_solve_eigen(u, prev)
    }

    /// The full eigen solve of the p-k matrix at ω = ω(prev), the root chosen by MAC with
    /// `prev` ([`Self::pk_pick`]), polished by [`Self::pk_newton`]; the ω of the chosen root
    /// for the next round when the polish fails, at most [`EIGEN_ROUNDS`] rounds.
    fn pk_solve_eigen(&self, u: f64, prev: &Root) -> Result<Option<Root>, Error> {
        EIGEN_FALLBACKS.fetch_add(1, Relaxed);
        let mut omega = aero_omega(prev.p);
        for _ in 0..EIGEN_ROUNDS {
            let Some(pick) = self.pk_pick(u, omega, prev)? else {
                return Ok(None);
            };
            if let Some((r, _)) = self.pk_newton(u, &pick, Jacobian::Exact)
                && mac(&r.vec, &prev.vec) > 0.5
            {
                return Ok(Some(r));
            }
            let w = aero_omega(pick.p);
            if (w - omega).abs() <= 1e-10 * omega {
                break;
            }
            omega = w;
        }
        Ok(None)
    }

    /// The root of the p-k matrix at (U, ω) most like `prev`: complex MAC with its eigenvector,
    /// less 1e-3 × the relative distance of Im p from ω.
    fn pk_pick(&self, u: f64, omega: f64, prev: &Root) -> Result<Option<Root>, Error> {
        EIGEN_SOLVES.fetch_add(1, Relaxed);
        let roots = self.pk_roots(u, omega)?;
        Ok(roots
            .into_iter()
            .max_by(|a, b| {
                let sa = mac(&a.1, &prev.vec) - 1e-3 * ((a.0.im - omega) / omega.max(1.0)).abs();
                let sb = mac(&b.1, &prev.vec) - 1e-3 * ((b.0.im - omega) / omega.max(1.0)).abs();
                sa.total_cmp(&sb)
            })
            .map(|(p, vec)| Root::new(p, vec)))
    }

    /// The successive-substitution solve of a sweep step that the quadratic solve could not
    /// continue (see `pk_branch`): Newton on p with ω lagged one step ([`Jacobian::Lagged`]),
    /// then the eigen solve iterated on ω (|Δω| ≤ 1e-10 ω, at most 100 solves), keeping its
    /// last root. Where the oscillatory root ends at a fold (the fixed point ω = Im p(ω)
    /// vanishes as a pair turns overdamped), this iteration has no fixed point to stop at and
    /// drifts down the fold to the real axis: onto the slow real root the pair becomes (the one
    /// that crosses zero at divergence), where the exact Newton, attracted by any root, may land
    /// on another branch's root.
    fn pk_solve_lagged(&self, u: f64, prev: &Root) -> Result<Root, Error> {
        SOLVES.fetch_add(1, Relaxed);
        if let Some((r, _)) = self.pk_newton(u, prev, Jacobian::Lagged)
            && mac(&r.vec, &prev.vec) > 0.5
        {
            return Ok(r);
        }
        EIGEN_FALLBACKS.fetch_add(1, Relaxed);
        let mut omega = aero_omega(prev.p);
        let mut best = prev.clone();
        for _ in 0..100 {
            let Some(pick) = self.pk_pick(u, omega, prev)? else {
                break;
            };
            let w = aero_omega(pick.p);
            best = pick;
            if (w - omega).abs() <= 1e-10 * omega {
                return Ok(best);
            }
            omega = w;
        }
        Ok(best)
    }

    /// Newton's method on the p-k condition itself: T(p, ω(p)) x = 0, cᴴx = 1, with
    /// T(p, ω) = p² I + p B(ω) + K(ω), B = Ĉ_s + A_I(ω)/ω + gΩ²/ω, K = Ω² + A_R(ω) and ω = ω(p)
    /// of [`aero_omega`] (|Im p| on an oscillatory root), so the fixed point is reached
    /// quadratically. Converged when the error left in p, |Δp| or, once the steps contract by
    /// q < 1/2, the next step's estimate |Δp| q/(1 − q), is at most 1e-12 max(|p|, ω_min),
    /// ω_min the basis's lowest frequency: a test relative to |p| alone asks for less than
    /// round-off where a real root passes through zero (divergence). At most 60 steps, of
    /// which `EXACT_NEWTON_STEPS` on an oscillatory root.
    ///
    /// ω(p) is not analytic in p (Im p is a real function of p), so the step is real-linear in
    /// Δp = Δσ + iΔω: linearising T(p + Δp, ω + Δω̃)(x + Δx) with Δω̃ = ω_σΔσ + ω_ωΔω (the
    /// gradient of ω(p); (0, ±1) on an oscillatory root) gives
    ///
    /// ```text
    /// J [Δx; Δp] = r − t Δω̃,   J = [T  T_p x; cᴴ  0],   r = [−T x; 1 − cᴴx],   t = [T_ω x; 0]
    /// T_p = 2p I + B,   T_ω = p B′ + K′,   B′ = A_I′/ω − (A_I + gΩ²)/ω²,   K′ = A_R′
    /// ```
    ///
    /// (A′ = dA/dω, [`AeroOperator::try_evaluate_with_slope`]). With y_r = J⁻¹r and y_t = J⁻¹t
    /// (one LU, two right-hand sides), Δ = y_r − y_t Δω̃, and Δω̃ closes the system:
    /// Δω̃ (1 + ω_σ Re y_t,p + ω_ω Im y_t,p) = ω_σ Re y_r,p + ω_ω Im y_r,p.
    ///
    /// [`AeroOperator::try_evaluate_with_slope`]: super::operator::AeroOperator::try_evaluate_with_slope
    fn pk_newton(&self, u: f64, prev: &Root, jacobian: Jacobian) -> Option<(Root, usize)> {
        let n = self.n();
        let cnorm = prev.vec.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        let c: Vec<c64> = prev.vec.iter().map(|v| v / cnorm).collect();
        let cx: c64 = c.iter().zip(&prev.vec).map(|(a, b)| a.conj() * b).sum();
        let mut x: Vec<c64> = prev.vec.iter().map(|v| v / cx).collect();
        let mut p = prev.p;
        let m = n + 1;
        let zero = c64::new(0.0, 0.0);
        let mut jac = vec![zero; m * m];
        let mut rhs = vec![[zero; 2]; m];
        let floor = self
            .basis
            .omega_rad_s
            .iter()
            .fold(f64::INFINITY, |a, &w| a.min(w.abs()));
        let mut oscillatory_steps = 0;
        let mut last_step = f64::INFINITY;
        for step in 1..=60 {
            NEWTON_ITERATIONS.fetch_add(1, Relaxed);
            let (w, (w_s, w_w), a, da) = match jacobian {
                Jacobian::Exact => {
                    let (w, grad) = aero_omega_with_gradient(p);
                    if grad.1 != 0.0 {
                        oscillatory_steps += 1;
                        if oscillatory_steps > EXACT_NEWTON_STEPS {
                            return None;
                        }
                    }
                    let (a, da) = self.aero.try_evaluate_with_slope(self.rho, u, w).ok()?;
                    (w, grad, a, da)
                }
                Jacobian::Lagged => {
                    let w = aero_omega(p);
                    let a = self.aero.try_evaluate(self.rho, u, w).ok()?;
                    (w, (0.0, 0.0), a, Mat::zeros(n, n))
                }
            };
            for i in 0..n {
                let mut tx = c64::new(0.0, 0.0);
                let mut tpx = c64::new(0.0, 0.0);
                let mut twx = c64::new(0.0, 0.0);
                for j in 0..n {
                    let kstr = if i == j {
                        self.basis.omega_rad_s[i].powi(2)
                    } else {
                        0.0
                    };
                    let (aij, daij) = (a[(i, j)], da[(i, j)]);
                    let b = self.damping[(i, j)] + aij.im / w + self.g * kstr / w;
                    let db = daij.im / w - (aij.im + self.g * kstr) / (w * w);
                    let mut t = p * b + kstr + aij.re;
                    let mut tp = c64::new(b, 0.0);
                    if i == j {
                        t += p * p;
                        tp += 2.0 * p;
                    }
                    jac[i * m + j] = t;
                    tx += t * x[j];
                    tpx += tp * x[j];
                    twx += (p * db + daij.re) * x[j];
                }
                jac[i * m + n] = tpx;
                jac[n * m + i] = c[i].conj();
                rhs[i] = [-tx, twx];
            }
            jac[n * m + n] = zero;
            let cx: c64 = c.iter().zip(&x).map(|(a, b)| a.conj() * b).sum();
            rhs[n] = [c64::new(1.0, 0.0) - cx, zero];
            if !solve_small(&mut jac, m, &mut rhs) {
                return None;
            }
            let y = &rhs;
            let (yr, yt) = (y[n][0], y[n][1]);
            let dw = (w_s * yr.re + w_w * yr.im) / (1.0 + w_s * yt.re + w_w * yt.im);
            let dp = yr - yt * dw;
            if !(dp.re.is_finite() && dp.im.is_finite()) {
                return None;
            }
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += y[i][0] - y[i][1] * dw;
            }
            p += dp;
            // The error left in p is about the next step, |Δp| q/(1 − q) for the observed
            // contraction q = |Δp|/|Δp_prev| (q ~ |Δp| when convergence is quadratic), so a
            // step that contracts fast stops one iteration early at the same accuracy.
            let tol = 1e-12 * p.norm().max(floor);
            let size = dp.norm();
            let q = if last_step.is_finite() {
                size / last_step
            } else {
                f64::NAN
            };
            last_step = size;
            if size <= tol || (q.is_finite() && q > 0.0 && q < 0.5 && size * q / (1.0 - q) <= tol) {
                let p = c64::new(p.re, p.im.abs());
                return Some((Root::new(p, x), step));
            }
        }
        None
    }

    /// p-k sweep over `speeds` (ascending) for every mode branch. Every sign change of a
    /// branch's ζ between neighbouring speeds is refined to `tol_m_s` by bisection, the root
    /// re-tracked from the stable side at each trial speed (never interpolated across a jump):
    /// onsets on an oscillatory root are flutter points, the others are [`Finding`]s, as are
    /// branches unstable at the lowest speed and crossings the re-tracking cannot follow.
    pub fn pk(&self, speeds: &[f64], tol_m_s: f64) -> Result<FlutterSweep, Error> {
        use rayon::prelude::*;
        let per_branch: Vec<BranchSweep> = (0..self.n())
            .into_par_iter()
            .map(|mode| self.pk_branch(mode, speeds, tol_m_s))
            .collect::<Result<_, _>>()?;
        let mut out = FlutterSweep {
            branches: Vec::with_capacity(per_branch.len()),
            points: Vec::new(),
            findings: Vec::new(),
            range_m_s: (
                speeds.first().copied().unwrap_or(0.0),
                speeds.last().copied().unwrap_or(0.0),
            ),
        };
        let mut roots = Vec::with_capacity(per_branch.len());
        for (b, p, f, r) in per_branch {
            out.branches.push(b);
            out.points.extend(p);
            out.findings.extend(f);
            roots.push(r);
        }
        // Two branches on one root: p-k converged both to the same eigenvalue (a lost branch).
        // Flagged for both, at the first speed it happens, unless a branch is flagged already.
        for i in 0..roots.len() {
            for j in i + 1..roots.len() {
                let shared = (0..speeds.len()).find(|&k| {
                    let (a, b) = (&roots[i][k], &roots[j][k]);
                    (a.p - b.p).norm() <= 1e-6 * a.p.norm().max(b.p.norm())
                        && mac(&a.vec, &b.vec) >= TRACK_MIN_MAC
                });
                if let Some(k) = shared {
                    for (me, other) in [(i, j), (j, i)] {
                        let flagged = out.findings.iter().any(
                            |f| matches!(f, Finding::TrackingLost { branch, .. } if *branch == me),
                        );
                        if !flagged {
                            out.findings.push(Finding::TrackingLost {
                                branch: me,
                                label: out.branches[me].label.clone(),
                                speed_m_s: speeds[k],
                                reason: format!(
                                    "it converged to the same root as branch {} ({})",
                                    other + 1,
                                    out.branches[other].label
                                ),
                            });
                        }
                    }
                }
            }
        }
        out.sort();
        Ok(out)
    }

    /// Whether `b` continues `a` on one branch (see [`TRACK_MIN_MAC`]); `scale` is the
    /// branch's structural ω.
    fn continuous(a: &Root, b: &Root, scale: f64) -> bool {
        let size = a.p.norm().max(b.p.norm()).max(0.01 * scale);
        mac(&a.vec, &b.vec) >= TRACK_MIN_MAC && (b.p - a.p).norm() <= TRACK_MAX_DP * size
    }

    /// Follows the root `from` at speed `u0` continuously to speed `u1` (either direction),
    /// halving the step where a step is not continuous; `None` when the step falls below
    /// 1e-6 of the interval or after [`MAX_TRACK_SOLVES`] solves (the root cannot be followed).
    fn track(&self, mode: usize, u0: f64, from: &Root, u1: f64) -> Result<Option<Root>, Error> {
        let scale = self.basis.omega_rad_s[mode];
        let span = u1 - u0;
        let (mut u, mut r) = (u0, from.clone());
        let mut step = span;
        let mut solves = 0;
        while u != u1 {
            solves += 1;
            if solves > MAX_TRACK_SOLVES {
                return Ok(None);
            }
            let target = if (u1 - u).abs() <= step.abs() * (1.0 + 1e-12) {
                u1
            } else {
                u + step
            };
            let cand = self.pk_solve(target, &r)?;
            if let Some(cand) = cand.filter(|c| Self::continuous(&r, c, scale)) {
                u = target;
                r = cand;
                step *= 2.0;
            } else {
                step *= 0.5;
                if step.abs() < 1e-6 * span.abs() {
                    return Ok(None);
                }
            }
        }
        Ok(Some(r))
    }

    /// One branch of the p-k sweep, from structural mode `mode`, with its flutter crossings and
    /// its root at every speed.
    fn pk_branch(&self, mode: usize, speeds: &[f64], tol_m_s: f64) -> Result<BranchSweep, Error> {
        let mut b = self.empty_branch(mode);
        let mut roots: Vec<Root> = Vec::with_capacity(speeds.len());
        let mut prev = self.start(mode);
        let mut prev_u = 0.0;
        let mut findings = Vec::new();
        let scale = self.basis.omega_rad_s[mode];
        // A sweep that starts at speed: follow the structural mode continuously from 5 % of the
        // lowest speed, so the branch at the lowest speed is this mode's root.
        // A tabulated operator (the doublet lattice) starts no lower than where the mode's
        // structural k = ω b_ref/U is 80 % of the table's top (it has no values above).
        let ua = speeds.first().map(|&u0| match self.aero.k_range() {
            None => 0.05 * u0,
            Some((_, k_max)) => (0.05 * u0)
                .max(1.25 * scale * self.aero.b_ref_m() / k_max)
                .min(u0),
        });
        if let (Some(&u0), Some(ua)) = (speeds.first(), ua)
            && ua < u0
        {
            let ra = match self.pk_solve(ua, &prev)? {
                Some(r) => r,
                None => self.pk_solve_lagged(ua, &prev)?,
            };
            // Where it cannot be followed (a complex pair turning into two real roots) the
            // structural start is kept; a branch that lands on another branch's root is flagged
            // by `pk` (TrackingLost).
            if let Some(r) = self.track(mode, ua, &ra, u0)? {
                prev = r;
                prev_u = u0;
            }
        }
        // The root two speeds back, for a linear extrapolation of the starting guess.
        // (The eigenvector is not extrapolated: where two roots merge, as at the flutter
        // coalescence of steady aerodynamics, the extrapolated vectors of both branches point
        // past the merging to the same member of the pair, and both branches land on it.)
        let mut before: Option<(f64, c64)> = None;
        for &u in speeds {
            let mut guess = prev.clone();
            if let Some((u0, p0)) = before
                && prev_u != u0
            {
                guess.p = prev.p + (prev.p - p0) * ((u - prev_u) / (prev_u - u0));
            }
            let root = if u == prev_u {
                prev.clone()
            } else {
                let accept = |c: &Root| prev_u == 0.0 || Self::continuous(&prev, c, scale);
                match self.pk_solve(u, &guess)? {
                    Some(cand) if accept(&cand) => cand,
                    // A step the quadratic solve does not continue is solved by successive
                    // substitution (which follows a pair down a fold onto its real root), then,
                    // if that jumps too (low MAC or a large move of p), re-tracked in smaller
                    // steps; where even that fails (a pair meeting the real axis ends the
                    // branch), the successive-substitution root is kept and a landing on another
                    // branch's root is flagged by `pk`.
                    _ => {
                        let cand = self.pk_solve_lagged(u, &guess)?;
                        if accept(&cand) {
                            cand
                        } else {
                            self.track(mode, prev_u, &prev, u)?.unwrap_or(cand)
                        }
                    }
                }
            };
            before = Some((prev_u, prev.p));
            b.speed_m_s.push(u);
            b.omega_rad_s.push(root.omega);
            b.damping.push(root.zeta);
            b.k.push(root.omega * self.aero.b_ref_m() / u);
            roots.push(root.clone());
            prev = root;
            prev_u = u;
        }
        let mut points = Vec::new();
        if let Some(r) = roots.first()
            && r.zeta < 0.0
        {
            findings.push(Finding::UnstableAtLowest {
                branch: mode,
                label: b.label.clone(),
                speed_m_s: speeds[0],
                damping: r.zeta,
                omega_rad_s: r.omega.abs(),
                crossing_m_s: None,
            });
        }
        for i in 1..roots.len() {
            let (z0, z1) = (roots[i - 1].zeta, roots[i].zeta);
            let onset = z0 >= 0.0 && z1 < 0.0;
            let recovery = z0 < 0.0 && z1 >= 0.0;
            if !(onset || recovery) {
                continue;
            }
            // Bisection from the stable side.
            let (s, u) = if onset { (i - 1, i) } else { (i, i - 1) };
            match self.refine(mode, speeds[s], &roots[s], speeds[u], tol_m_s)? {
                Crossing::Flutter { speed, omega } => {
                    if onset {
                        points.push(FlutterPoint {
                            speed_m_s: speed,
                            omega_rad_s: omega,
                            k: omega * self.aero.b_ref_m() / speed,
                            branch: mode,
                            label: b.label.clone(),
                        });
                    } else {
                        findings.push(Finding::Restabilises {
                            branch: mode,
                            label: b.label.clone(),
                            speed_m_s: speed,
                            omega_rad_s: omega,
                        });
                    }
                }
                Crossing::RealRoot { speed } => findings.push(Finding::RealRootCrossing {
                    branch: mode,
                    label: b.label.clone(),
                    speed_m_s: speed,
                }),
                Crossing::Unresolved(reason) => findings.push(Finding::Unresolved {
                    branch: mode,
                    label: b.label.clone(),
                    stable_m_s: speeds[s],
                    unstable_m_s: speeds[u],
                    reason,
                }),
            }
        }
        Ok((b, points, findings, roots))
    }

    /// Bisection on speed between a stable speed `us` (root `at_s`) and an unstable speed `uu`
    /// (either order), each trial root re-tracked from the current stable-side root.
    fn refine(
        &self,
        mode: usize,
        mut us: f64,
        at_s: &Root,
        mut uu: f64,
        tol: f64,
    ) -> Result<Crossing, Error> {
        let mut rs = at_s.clone();
        let Some(mut ru) = self.track(mode, us, &rs, uu)? else {
            return Ok(Crossing::Unresolved(format!(
                "the root stable at {us} m/s cannot be followed continuously to {uu} m/s"
            )));
        };
        if ru.zeta >= 0.0 {
            return Ok(Crossing::Unresolved(format!(
                "the root stable at {us} m/s stays stable when re-tracked to {uu} m/s \
                 (ζ = {:.4}, {:.3} rad/s); the sweep jumped to another root there",
                ru.zeta, ru.omega
            )));
        }
        while (uu - us).abs() > tol {
            let mid = 0.5 * (us + uu);
            let Some(r) = self.track(mode, us, &rs, mid)? else {
                return Ok(Crossing::Unresolved(format!(
                    "the root cannot be followed continuously from {us} to {mid} m/s"
                )));
            };
            if r.zeta >= 0.0 {
                us = mid;
                rs = r;
            } else {
                uu = mid;
                ru = r;
            }
        }
        let real = |r: &Root| r.p.im.abs() <= 1e-6 * r.p.norm();
        if real(&rs) && real(&ru) {
            return Ok(Crossing::RealRoot {
                speed: 0.5 * (us + uu),
            });
        }
        let (z0, z1) = (rs.zeta, ru.zeta);
        if z0 - z1 > MAX_BRACKET_ZETA_STEP {
            return Ok(Crossing::Unresolved(format!(
                "ζ jumps from {z0:.4} to {z1:.4} between {us:.4} and {uu:.4} m/s"
            )));
        }
        // Linear interpolation of ζ = 0 inside the final bracket.
        let f = if z0 != z1 { z0 / (z0 - z1) } else { 0.5 };
        Ok(Crossing::Flutter {
            speed: us + f * (uu - us),
            omega: rs.omega + f * (ru.omega - rs.omega),
        })
    }
}

/// Solves A Y = B in place for a small dense complex A (m × m, row-major; B and then Y as m
/// rows of two right-hand sides) by Gaussian elimination with partial pivoting on |Re| + |Im|
/// (LAPACK zgesv's choice, unblocked): at the bordered p-k Jacobian's size (r + 1, a few tens)
/// a blocked library LU spends more in set-up and allocation than in its ~m³/3 multiply-adds.
/// `false` when a pivot column is exactly zero (a singular Jacobian: Newton gives up).
fn solve_small(a: &mut [c64], m: usize, b: &mut [[c64; 2]]) -> bool {
    let size = |z: c64| z.re.abs() + z.im.abs();
    for k in 0..m {
        let (piv, big) = (k..m)
            .map(|i| (i, size(a[i * m + k])))
            .fold((k, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if big <= 0.0 {
            return false;
        }
        if piv != k {
            for j in k..m {
                a.swap(k * m + j, piv * m + j);
            }
            b.swap(k, piv);
        }
        let inv = c64::new(1.0, 0.0) / a[k * m + k];
        let (top, rest) = a.split_at_mut((k + 1) * m);
        let row_k = &top[k * m..];
        let bk = b[k];
        for (i, row) in rest.chunks_exact_mut(m).enumerate() {
            let l = row[k] * inv;
            if l == c64::new(0.0, 0.0) {
                continue;
            }
            for j in k + 1..m {
                row[j] -= l * row_k[j];
            }
            let bi = &mut b[k + 1 + i];
            bi[0] -= l * bk[0];
            bi[1] -= l * bk[1];
        }
    }
    for k in (0..m).rev() {
        let mut s = b[k];
        for j in k + 1..m {
            s[0] -= a[k * m + j] * b[j][0];
            s[1] -= a[k * m + j] * b[j][1];
        }
        let inv = c64::new(1.0, 0.0) / a[k * m + k];
        b[k] = [s[0] * inv, s[1] * inv];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::{AeroModel, Theory};
    use std::sync::Arc;

    fn goland() -> FlutterProblem {
        let text = include_str!("../../../../examples/goland_wing.toml");
        let model = crate::model::Model::from_toml_str(text, None).unwrap();
        let s = crate::assembly::assemble(&model);
        let modes = crate::modal::solve(&s, Some(10)).unwrap();
        let aero = AeroModel::new(&model, &s, modes.shapes(), Theory::Unsteady).unwrap();
        FlutterProblem::new(Arc::new(aero), Arc::new(modes), 1.225).unwrap()
    }

    /// With dA/dω in the Jacobian Newton converges quadratically: from the 1T root at 137 m/s
    /// (near flutter) with p moved by 2 %, at most 5 steps to the root the successive
    /// substitution (ω lagged) reaches, which needs several times more; the root satisfies the
    /// p-k condition ω = Im p (its ω is the one A was evaluated at).
    #[test]
    fn exact_newton_converges_quadratically() {
        let p = goland();
        let speeds: Vec<f64> = (5..=137).map(f64::from).collect();
        let (_, _, _, roots) = p.pk_branch(1, &speeds, 1e-3).unwrap();
        let root = roots.last().unwrap().clone();
        let mut start = root.clone();
        start.p *= 1.02;
        let (exact, n_exact) = p.pk_newton(137.0, &start, Jacobian::Exact).unwrap();
        let (lagged, n_lagged) = p.pk_newton(137.0, &start, Jacobian::Lagged).unwrap();
        assert!(n_exact <= 5, "exact Newton took {n_exact} steps");
        assert!(
            n_lagged >= 2 * n_exact,
            "lagged {n_lagged}, exact {n_exact}"
        );
        assert!((exact.p - root.p).norm() <= 1e-10 * root.p.norm());
        assert!((lagged.p - root.p).norm() <= 1e-10 * root.p.norm());
        // T(p, Im p) x = 0: the smallest singular value of T is round-off of its norm.
        let a = p.aero.evaluate(p.rho, 137.0, exact.p.im);
        let n = p.n();
        let t = Mat::<c64>::from_fn(n, n, |i, j| {
            let k = if i == j {
                p.basis.omega_rad_s[i].powi(2)
            } else {
                0.0
            };
            let b = a[(i, j)].im / exact.p.im;
            let d = if i == j {
                exact.p * exact.p
            } else {
                c64::new(0.0, 0.0)
            };
            d + exact.p * b + k + a[(i, j)].re
        });
        let sv = t.singular_values().unwrap();
        assert!(
            sv[n - 1] <= 1e-11 * sv[0],
            "σ_min/σ_max = {:.1e}",
            sv[n - 1] / sv[0]
        );
    }
}
