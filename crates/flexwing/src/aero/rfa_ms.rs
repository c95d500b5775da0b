//! Karpel's minimum-state rational-function approximation of the generalized aerodynamic matrix
//! (Karpel 1982, "Design for active flutter suppression and gust alleviation using state-space
//! aeroelastic modeling", J. Aircraft 19(3); the iterative least squares of Tiffany & Adams 1988,
//! NASA TP-2776). With p̄ = ik and Â(k) = A(ik)/(ρU²) as in [`super::rfa`]:
//!
//! ```text
//! Â(p̄) ≈ A₀ + A₁ p̄ + A₂ p̄² + D (p̄ I − R)⁻¹ E p̄,   R = −diag(β₁ … β_L)
//!       = A₀ + A₁ p̄ + A₂ p̄² + Σⱼ D₍:,ⱼ₎ E₍ⱼ,:₎ p̄/(p̄ + βⱼ)
//! ```
//! i.e. Roger's form with every lag coefficient of rank one. D (n × L) and E (L × m) are found by
//! alternating linear least squares: with D fixed the problem is linear in (A₀, A₁, A₂, E), with
//! E fixed linear in (A₀, A₁, A₂, D). The A's are eliminated by projecting every k-sampled entry
//! (real and imaginary rows, as Roger's fit) onto the complement of the polynomial part, so each
//! half step is one small least-squares problem with many right-hand sides:
//!
//! ```text
//! J(D, E) = Σ_rc ‖M (y_rc − Σⱼ D_rj E_jc φⱼ)‖²,   M = I − P P⁺
//! ```
//! with y_rc the samples of entry (r, c), φⱼ the samples of p̄/(p̄ + βⱼ), P those of 1, p̄, p̄². Each
//! half step minimises J over its block exactly, so J never increases; the iteration stops when
//! its relative decrease falls below [`MinimumStateOptions::tolerance`] or after
//! [`MinimumStateOptions::max_iterations`] (then `converged` is false, and the callers warn).
//! The start is Roger's fit with the same lags: D₍:,ⱼ₎ = σ₁u₁ of the rank-one SVD of Roger's
//! A₂₊ⱼ. After each iteration every row of E is scaled to unit length (largest entry positive)
//! and D's column by the inverse, which leaves DE unchanged and makes the pair unique.
//!
//! In the time domain the lag states are L in all (Roger's are L per column):
//! ẋ = E ξ̇ − (U/b) diag(β) x, force −ρU² [A₀ξ + A₁(b/U)ξ̇ + A₂(b/U)²ξ̈ + D x], ξ = [η; flap angles].

use faer::Mat;
use faer::linalg::solvers::{Solve, SolveLstsq};

use super::ase::PlantLayout;
use super::operator::AeroOperator;
use super::rfa::{
    RogerInput, RogerOutput, Servo, check_channels, output_rows, structural_channels,
};
use crate::error::{Error, InputError};
use crate::modal::Modes;
use crate::statespace::StateSpace;

/// The iteration of the alternating least squares.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinimumStateOptions {
    /// Iteration cap; a fit still improving there is returned with `converged: false`.
    pub max_iterations: usize,
    /// Converged when the cost J decreases by less than this fraction in one iteration (or J
    /// is below 1e-28 of the data's ‖My‖², the fit being exact to round-off).
    pub tolerance: f64,
}

/// The defaults: 2000 iterations, relative cost decrease 1e-9. One iteration on the Goland
/// doublet-lattice table (10 modes + flap, 11 k, 4 lags) is two least-squares solves of a few
/// hundred rows: the cap costs well under a second.
impl Default for MinimumStateOptions {
    fn default() -> Self {
        MinimumStateOptions {
            max_iterations: 2000,
            tolerance: 1e-9,
        }
    }
}

/// A minimum-state fit.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumStateFit {
    /// Lag roots βⱼ (reduced): R = −diag(β).
    pub lags: Vec<f64>,
    /// A₀, A₁, A₂ (n × m: rows the modes, columns the modes then the flap rotations).
    pub a: [Mat<f64>; 3],
    /// D (n × L).
    pub d: Mat<f64>,
    /// E (L × m), rows of unit length.
    pub e: Mat<f64>,
    /// Reference semichord of the reduced frequency (m).
    pub b_ref_m: f64,
    /// max over the grid of |Â_fit − Â| / max|Â| (all entries, all k): Roger's measure.
    pub max_rel_error: f64,
    /// The same measure for Roger's fit with the same lags (the start).
    pub roger_max_rel_error: f64,
    /// Iterations of the alternating least squares.
    pub iterations: usize,
    /// Whether the convergence test was met before the cap.
    pub converged: bool,
    /// The cost J at the end (the projected sum of squares).
    pub cost: f64,
}

/// Samples as real rows: entry (r, c) at k → [Re, Im] per k (Roger's row order).
fn realify(samples: &[Mat<faer::c64>], r: usize, c: usize) -> Vec<f64> {
    samples
        .iter()
        .flat_map(|s| [s[(r, c)].re, s[(r, c)].im])
        .collect()
}

/// The real rows of p̄/(p̄ + β) at p̄ = ik: (k² + ikβ)/(k² + β²).
fn lag_rows(ks: &[f64], beta: f64) -> Vec<f64> {
    ks.iter()
        .flat_map(|&k| {
            let d = k * k + beta * beta;
            [k * k / d, k * beta / d]
        })
        .collect()
}

/// The real rows of 1, p̄, p̄².
fn polynomial_rows(ks: &[f64]) -> Mat<f64> {
    Mat::from_fn(2 * ks.len(), 3, |row, col| {
        let k = ks[row / 2];
        match (col, row % 2 == 0) {
            (0, true) => 1.0,
            (1, false) => k,
            (2, true) => -k * k,
            _ => 0.0,
        }
    })
}

/// An orthonormal basis of the columns of `p` (modified Gram–Schmidt, twice for round-off);
/// columns that vanish (k = 0 only: p̄ and p̄² are zero) are dropped.
fn orthonormal(p: &Mat<f64>) -> Vec<Vec<f64>> {
    let mut q: Vec<Vec<f64>> = Vec::new();
    let scale = (0..p.ncols())
        .flat_map(|j| (0..p.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| p[(i, j)].abs())
        .fold(0.0, f64::max);
    for j in 0..p.ncols() {
        let mut v: Vec<f64> = (0..p.nrows()).map(|i| p[(i, j)]).collect();
        for _ in 0..2 {
            for u in &q {
                let d: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(x, a)| *x -= d * a);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-12 * scale.max(1e-300) {
            q.push(v.into_iter().map(|x| x / norm).collect());
        }
    }
    q
}

/// M v = v − Q Qᵀ v.
fn project(q: &[Vec<f64>], v: &mut [f64]) {
    for u in q {
        let d: f64 = u.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
        v.iter_mut().zip(u).for_each(|(x, a)| *x -= d * a);
    }
}

/// Solves min ‖G X − Y‖ column by column (G tall, full column rank); None when the solution is
/// not finite (a rank-deficient G: a lag that carries nothing).
fn lstsq(g: &Mat<f64>, mut y: Mat<f64>) -> Option<Mat<f64>> {
    g.qr().solve_lstsq_in_place(y.as_mut());
    let x = y.subrows(0, g.ncols()).to_owned();
    let finite = (0..x.nrows()).all(|i| (0..x.ncols()).all(|j| x[(i, j)].is_finite()));
    finite.then_some(x)
}

/// Fits the operator over reduced frequencies `ks` with lag roots `lags` (as [`super::rfa::fit`]).
pub fn fit(
    aero: &dyn AeroOperator,
    ks: &[f64],
    lags: &[f64],
    opts: MinimumStateOptions,
) -> Result<MinimumStateFit, Error> {
    let b = aero.b_ref_m();
    let samples: Vec<Mat<faer::c64>> = ks
        .iter()
        .map(|&k| aero.try_evaluate(1.0, 1.0, k / b))
        .collect::<Result<_, _>>()?;
    fit_samples(&samples, ks, lags, b, opts)
}

/// Fits sampled Â(k) (n × m each, one per k of `ks`; the columns past n are flap coordinates)
/// with lag roots `lags` (finite, > 0, distinct, as Roger's); `b` is the semichord of k.
pub fn fit_samples(
    samples: &[Mat<faer::c64>],
    ks: &[f64],
    lags: &[f64],
    b: f64,
    opts: MinimumStateOptions,
) -> Result<MinimumStateFit, Error> {
    fit_from(samples, ks, lags, b, opts, None)
}

/// [`fit_samples`] from the starting D `start` (n × L) instead of Roger's.
fn fit_from(
    samples: &[Mat<faer::c64>],
    ks: &[f64],
    lags: &[f64],
    b: f64,
    opts: MinimumStateOptions,
    start: Option<Mat<f64>>,
) -> Result<MinimumStateFit, Error> {
    if opts.max_iterations == 0 || !(opts.tolerance > 0.0 && opts.tolerance.is_finite()) {
        return Err(InputError::new(
            "max_iterations",
            format!(
                "the minimum-state iteration needs a cap ≥ 1 and a tolerance > 0, got {} and {}",
                opts.max_iterations, opts.tolerance
            ),
        )
        .into());
    }
    // Roger's fit with the same lags checks the lags and the k count, and is the start.
    let roger = super::rfa::fit_samples(samples, ks, lags, b)?;
    let n = samples.first().map_or(0, |s| s.nrows());
    let ncol = samples.first().map_or(0, |s| s.ncols());
    let nl = lags.len();
    if nl == 0 {
        return Err(
            InputError::new("lags", "the minimum-state fit needs at least one lag")
                .hint("e.g. `lags` 0.1,0.3,0.6,1.0")
                .into(),
        );
    }
    let m = 2 * ks.len();
    let p = polynomial_rows(ks);
    let q = orthonormal(&p);
    let psi: Vec<Vec<f64>> = lags
        .iter()
        .map(|&beta| {
            let mut v = lag_rows(ks, beta);
            project(&q, &mut v);
            v
        })
        .collect();
    // z_rc = M y_rc, by entry (r, c).
    let z: Vec<Vec<Vec<f64>>> = (0..n)
        .map(|r| {
            (0..ncol)
                .map(|c| {
                    let mut v = realify(samples, r, c);
                    project(&q, &mut v);
                    v
                })
                .collect()
        })
        .collect();
    let data: f64 = z.iter().flatten().flatten().map(|x| x * x).sum();
    let singular = |what: &str| -> Error {
        Error::Singular {
            stage: "Karpel's minimum-state fit".into(),
            detail: format!(
                "the {what} least-squares problem is rank deficient: a lag carries no part of \
                 the aerodynamics (give fewer or other lag roots)"
            ),
        }
    };
    // Start: D₍:,ⱼ₎ = σ₁u₁ of Roger's A₂₊ⱼ.
    let mut d = Mat::<f64>::zeros(n, nl);
    for j in (0..nl).filter(|_| start.is_none()) {
        let svd = roger.coefficients[3 + j]
            .thin_svd()
            .map_err(|_| singular("starting (SVD)"))?;
        let s0 = svd.S().column_vector()[0];
        for r in 0..n {
            d[(r, j)] = s0 * svd.U()[(r, 0)];
        }
    }
    if let Some(d0) = start {
        d = d0;
    }
    let mut e = Mat::<f64>::zeros(nl, ncol);
    let cost = |d: &Mat<f64>, e: &Mat<f64>| -> f64 {
        let mut s = 0.0;
        for r in 0..n {
            for c in 0..ncol {
                for i in 0..m {
                    let fit: f64 = (0..nl).map(|j| d[(r, j)] * e[(j, c)] * psi[j][i]).sum();
                    s += (z[r][c][i] - fit).powi(2);
                }
            }
        }
        s
    };
    let mut prev = f64::INFINITY;
    let mut iterations = 0;
    let mut converged = false;
    let mut j_now = f64::INFINITY;
    while iterations < opts.max_iterations {
        iterations += 1;
        // E step: rows (r, i), column j = D_rj ψⱼ; one right-hand side per column c.
        let g = Mat::from_fn(n * m, nl, |row, j| d[(row / m, j)] * psi[j][row % m]);
        let y = Mat::from_fn(n * m, ncol, |row, c| z[row / m][c][row % m]);
        e = lstsq(&g, y).ok_or_else(|| singular("E"))?;
        // D step: rows (c, i), column j = E_jc ψⱼ; one right-hand side per row r.
        let h = Mat::from_fn(ncol * m, nl, |row, j| e[(j, row / m)] * psi[j][row % m]);
        let y = Mat::from_fn(ncol * m, n, |row, r| z[r][row / m][row % m]);
        let dt = lstsq(&h, y).ok_or_else(|| singular("D"))?;
        d = dt.transpose().to_owned();
        // Unit rows of E, largest entry positive; D's columns take the scale.
        for j in 0..nl {
            let norm = (0..ncol).map(|c| e[(j, c)].powi(2)).sum::<f64>().sqrt();
            let big = (0..ncol)
                .map(|c| e[(j, c)])
                .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            // A zero (or NaN) row: the lag carries nothing.
            if norm.is_nan() || norm <= 0.0 {
                return Err(singular("E"));
            }
            let s = norm * big.signum();
            (0..ncol).for_each(|c| e[(j, c)] /= s);
            (0..n).for_each(|r| d[(r, j)] *= s);
        }
        j_now = cost(&d, &e);
        // The first iteration has no previous cost to compare with (∞ − J ≤ tol·∞ would hold).
        if j_now <= 1e-28 * data || (prev.is_finite() && prev - j_now <= opts.tolerance * prev) {
            converged = true;
            break;
        }
        prev = j_now;
    }
    // A₀, A₁, A₂ per entry: the polynomial least squares of what the lags leave.
    let lag_full: Vec<Vec<f64>> = lags.iter().map(|&beta| lag_rows(ks, beta)).collect();
    let y = Mat::from_fn(m, n * ncol, |i, col| {
        let (r, c) = (col / ncol, col % ncol);
        let v = samples[i / 2][(r, c)];
        let yv = if i % 2 == 0 { v.re } else { v.im };
        yv - (0..nl)
            .map(|j| d[(r, j)] * e[(j, c)] * lag_full[j][i])
            .sum::<f64>()
    });
    let mut sol = y;
    p.qr().solve_lstsq_in_place(sol.as_mut());
    let a: [Mat<f64>; 3] =
        std::array::from_fn(|t| Mat::from_fn(n, ncol, |r, c| sol[(t, r * ncol + c)]));
    let mut fit = MinimumStateFit {
        lags: lags.to_vec(),
        a,
        d,
        e,
        b_ref_m: b,
        max_rel_error: 0.0,
        roger_max_rel_error: roger.max_rel_error,
        iterations,
        converged,
        cost: j_now,
    };
    let scale = samples
        .iter()
        .flat_map(|s| (0..n).flat_map(move |i| (0..ncol).map(move |j| s[(i, j)].norm())))
        .fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for (ik, &k) in ks.iter().enumerate() {
        let v = fit.evaluate(k);
        for r in 0..n {
            for c in 0..ncol {
                worst = worst.max((v[(r, c)] - samples[ik][(r, c)]).norm() / scale);
            }
        }
    }
    if !worst.is_finite() {
        return Err(singular("final"));
    }
    fit.max_rel_error = worst;
    Ok(fit)
}

impl MinimumStateFit {
    /// The fitted Â at reduced frequency k.
    pub fn evaluate(&self, k: f64) -> Mat<faer::c64> {
        let p = faer::c64::new(0.0, k);
        let (n, m) = (self.a[0].nrows(), self.a[0].ncols());
        Mat::from_fn(n, m, |r, c| {
            let mut v = self.a[0][(r, c)] + p * self.a[1][(r, c)] + p * p * self.a[2][(r, c)];
            for (j, beta) in self.lags.iter().enumerate() {
                v += p / (p + beta) * (self.d[(r, j)] * self.e[(j, c)]);
            }
            v
        })
    }

    /// The number of flap columns of the fit.
    pub fn flaps(&self) -> usize {
        self.a[0].ncols() - self.a[0].nrows()
    }

    /// The aerodynamic lag states of the plant: L, whatever the number of columns.
    pub fn lag_states(&self) -> usize {
        self.lags.len()
    }

    /// The lag states Roger's fit with the same lags needs for `flaps` of the fit's flap columns:
    /// L per column.
    pub fn roger_lag_states(&self, flaps: usize) -> usize {
        self.lags.len() * (self.a[0].nrows() + flaps)
    }

    /// The plant without flap states (the flaps held at zero), as [`super::rfa::RogerFit::plant`].
    pub fn plant(
        &self,
        modes: &Modes,
        damping: &Mat<f64>,
        u: f64,
        rho: f64,
        input_eqs: &[(usize, String)],
        outputs: &[crate::assembly::OutputChannel],
    ) -> Result<StateSpace, Error> {
        let (inputs, outs) = structural_channels(input_eqs, outputs);
        self.plant_with_flaps(modes, damping, u, rho, None, &inputs, &outs)
    }

    /// The minimum-state plant at speed `u` and density `rho`: states [η, η̇, x₁ … x_L, then per
    /// flap its servo angle β_f and rate β̇_f] (None: no flap states, the flaps held at zero),
    /// ```text
    /// (I + q(b/U)² A₂) η̈ = −Ω²η − Ĉη̇ − q[A₀ξ + A₁(b/U)ξ̇ + D x] − q(b/U)² A₂,flap β̈ + Φᵀf
    /// ẋ = E ξ̇ − (U/b) diag(β) x,   β̈ = ω²(β_c − β) − 2ζωβ̇,   ξ = [η; β]
    /// ```
    /// (q = ρU²), with the channels of Roger's plant.
    #[allow(clippy::too_many_arguments)]
    pub fn plant_with_flaps(
        &self,
        modes: &Modes,
        damping: &Mat<f64>,
        u: f64,
        rho: f64,
        servo: Option<Servo>,
        inputs: &[(RogerInput, String)],
        outputs: &[RogerOutput],
    ) -> Result<StateSpace, Error> {
        if !(u > 0.0 && u.is_finite()) {
            return Err(
                InputError::new("speed_m_s", format!("speed must be > 0 m/s, got {u}")).into(),
            );
        }
        let n = modes.len();
        let neq = modes.shapes().nrows();
        super::rfa::check_fit_shapes("the minimum-state plant", n, damping, &self.a[0])?;
        let nf = if servo.is_some() { self.flaps() } else { 0 };
        check_channels(inputs, outputs, neq, nf)?;
        let nl = self.lags.len();
        let lag0 = 2 * n;
        let beta_of = |f: usize| lag0 + nl + 2 * f;
        let nx = lag0 + nl + 2 * nf;
        let nu = inputs.len();
        let (q, tb) = (rho * u * u, self.b_ref_m / u);
        let [a0, a1, a2] = &self.a;
        let mtot = Mat::from_fn(
            n,
            n,
            |i, j| if i == j { 1.0 } else { 0.0 } + q * tb * tb * a2[(i, j)],
        );
        let mut f = Mat::<f64>::zeros(n, nx);
        let mut fu = Mat::<f64>::zeros(n, nu);
        let phi = modes.shapes();
        for i in 0..n {
            for j in 0..n {
                let kst = if i == j {
                    modes.omega_rad_s[i].powi(2)
                } else {
                    0.0
                };
                f[(i, j)] = -(kst + q * a0[(i, j)]);
                f[(i, n + j)] = -(damping[(i, j)] + q * tb * a1[(i, j)]);
            }
            for l in 0..nl {
                f[(i, lag0 + l)] = -q * self.d[(i, l)];
            }
            if let Some(sv) = servo {
                let (w, z) = (sv.omega_rad_s, sv.zeta);
                for fl in 0..nf {
                    let c = n + fl;
                    let m2 = q * tb * tb * a2[(i, c)];
                    // −q tb² A₂ β̈ with β̈ = ω²(β_c − β) − 2ζωβ̇.
                    f[(i, beta_of(fl))] = -q * a0[(i, c)] + m2 * w * w;
                    f[(i, beta_of(fl) + 1)] = -q * tb * a1[(i, c)] + m2 * 2.0 * z * w;
                    for (k, (inp, _)) in inputs.iter().enumerate() {
                        if *inp == RogerInput::FlapCommand(fl) {
                            fu[(i, k)] = -m2 * w * w;
                        }
                    }
                }
            }
            for (k, (inp, _)) in inputs.iter().enumerate() {
                if let RogerInput::Force(eq) = inp {
                    fu[(i, k)] = phi[(*eq, i)];
                }
            }
        }
        let lu = mtot.partial_piv_lu();
        let (ax, bx) = (lu.solve(&f), lu.solve(&fu));
        let mut a = Mat::<f64>::zeros(nx, nx);
        let mut b = Mat::<f64>::zeros(nx, nu);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..nx {
                a[(n + i, j)] = ax[(i, j)];
            }
            for j in 0..nu {
                b[(n + i, j)] = bx[(i, j)];
            }
        }
        for (l, beta) in self.lags.iter().enumerate() {
            let row = lag0 + l;
            for j in 0..n {
                a[(row, n + j)] = self.e[(l, j)];
            }
            for fl in 0..nf {
                a[(row, beta_of(fl) + 1)] = self.e[(l, n + fl)];
            }
            a[(row, row)] = -beta / tb;
        }
        if let Some(sv) = servo {
            let (w, z) = (sv.omega_rad_s, sv.zeta);
            for fl in 0..nf {
                let ib = beta_of(fl);
                a[(ib, ib + 1)] = 1.0;
                a[(ib + 1, ib)] = -w * w;
                a[(ib + 1, ib + 1)] = -2.0 * z * w;
                for (k, (inp, _)) in inputs.iter().enumerate() {
                    if *inp == RogerInput::FlapCommand(fl) {
                        b[(ib + 1, k)] = w * w;
                    }
                }
            }
        }
        let (c, d) = output_rows(outputs, phi, &a, &b, beta_of);
        let states = PlantLayout::karpel(modes, nl, nf).labels();
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            dt: 0.0,
            states,
            inputs: inputs.iter().map(|x| x.1.clone()).collect(),
            outputs: outputs.iter().map(RogerOutput::label).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    /// A deterministic pseudo-random number in (−1, 1) (xorshift), so the test needs no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Validation (a): a table sampled from a known minimum-state function (random A₀, A₁, A₂,
    /// D, E; lags 0.2, 0.5, 1.1; 5 × 6 with a flap-like column; 21 k on 0..2) is recovered: the
    /// fit reproduces the samples at every k to ~1e-10 of max|Â|: measured 2.0e-16 from Roger's
    /// start (exact here, every lag coefficient being of rank one: 1 iteration) and 1.1e-15 after
    /// 280 iterations from a random D. The fit's D E equals the true one's (the pair is unique up
    /// to the normalization), checked on the product. Bound 1e-10: the issue's.
    #[test]
    fn recovers_a_known_minimum_state_function() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let (n, m, lags) = (5, 6, vec![0.2, 0.5, 1.1]);
        let nl = lags.len();
        let mut rand = |r, c| Mat::from_fn(r, c, |_, _| rng.next());
        let truth = MinimumStateFit {
            lags: lags.clone(),
            a: [rand(n, m), rand(n, m), rand(n, m)],
            d: rand(n, nl),
            e: rand(nl, m),
            b_ref_m: 1.0,
            max_rel_error: 0.0,
            roger_max_rel_error: 0.0,
            iterations: 0,
            converged: true,
            cost: 0.0,
        };
        let ks: Vec<f64> = (0..21).map(|i| 0.1 * i as f64).collect();
        let samples: Vec<Mat<c64>> = ks.iter().map(|&k| truth.evaluate(k)).collect();
        let fit = fit_samples(&samples, &ks, &lags, 1.0, MinimumStateOptions::default()).unwrap();
        eprintln!(
            "known function: error {:.3e} after {} iterations (Roger start {:.3e})",
            fit.max_rel_error, fit.iterations, fit.roger_max_rel_error
        );
        assert!(fit.converged);
        assert!(fit.max_rel_error < 1e-10, "{}", fit.max_rel_error);
        let de_true = &truth.d * &truth.e;
        let de = &fit.d * &fit.e;
        let scale = (0..n)
            .flat_map(|r| (0..m).map(move |c| (r, c)))
            .map(|(r, c)| de_true[(r, c)].abs())
            .fold(0.0, f64::max);
        for r in 0..n {
            for c in 0..m {
                assert!(
                    (de[(r, c)] - de_true[(r, c)]).abs() < 1e-8 * scale,
                    "DE ({r}, {c}): {} vs {}",
                    de[(r, c)],
                    de_true[(r, c)]
                );
            }
        }
        assert_eq!(fit.lag_states(), 3);
        assert_eq!(fit.roger_lag_states(1), 3 * 6);
        // Roger's start is exact here (every lag coefficient is of rank one); from a random D
        // the alternating least squares itself must find the function (measured: see the line).
        let d0 = Mat::from_fn(n, nl, |_, _| rng.next());
        let opts = MinimumStateOptions {
            max_iterations: 20000,
            tolerance: 1e-14,
        };
        let fit = fit_from(&samples, &ks, &lags, 1.0, opts, Some(d0)).unwrap();
        eprintln!(
            "known function from a random start: error {:.3e} after {} iterations",
            fit.max_rel_error, fit.iterations
        );
        assert!(fit.max_rel_error < 1e-10, "{}", fit.max_rel_error);
    }

    /// The plant's transfer function at s = iω is the fitted Â in the structural equation:
    /// (−ω² + iωĈ + Ω² + ρU² Â_fit(k)) η = Φᵀ f, checked against a direct solve at three
    /// frequencies to 1e-9 (both are exact algebra on the same fit).
    #[test]
    fn plant_realises_the_fitted_function() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/goland_wing.toml"
        );
        let model = crate::model::Model::load(std::path::Path::new(path)).unwrap();
        let s = crate::assembly::assemble(&model);
        let modes = crate::modal::solve(&s, Some(3)).unwrap();
        let phi = modes.shapes();
        let mut rng = Rng(12345);
        let (n, lags) = (3, vec![0.3, 0.9]);
        let mut rand = |r, c, s: f64| Mat::from_fn(r, c, |_, _| s * rng.next());
        let fit = MinimumStateFit {
            lags: lags.clone(),
            a: [rand(n, n, 0.3), rand(n, n, 0.1), rand(n, n, 0.01)],
            d: rand(n, 2, 0.2),
            e: rand(2, n, 1.0),
            b_ref_m: 0.9,
            max_rel_error: 0.0,
            roger_max_rel_error: 0.0,
            iterations: 0,
            converged: true,
            cost: 0.0,
        };
        let damping = Mat::from_fn(n, n, |i, j| if i == j { 0.5 } else { 0.0 });
        let (u, rho) = (50.0, 1.1);
        assert!(phi.nrows() > 10);
        let ss = fit
            .plant(
                &modes,
                &damping,
                u,
                rho,
                &[(7, "f7".into())],
                &[crate::assembly::OutputChannel {
                    label: "y".into(),
                    eq: 10,
                    quantity: crate::assembly::Quantity::Disp,
                    sign: 1.0,
                }],
            )
            .unwrap();
        assert_eq!(ss.n_states(), 2 * n + 2);
        let nx = ss.n_states();
        for w in [5.0, 20.0, 60.0] {
            let iw = c64::new(0.0, w);
            let k = w * fit.b_ref_m / u;
            let af = fit.evaluate(k);
            let z = Mat::from_fn(n, n, |i, j| {
                let diag = if i == j {
                    modes.omega_rad_s[i].powi(2) - w * w
                } else {
                    0.0
                };
                c64::new(diag, 0.0) + iw * damping[(i, j)] + af[(i, j)] * (rho * u * u)
            });
            let rhs = Mat::from_fn(n, 1, |i, _| c64::new(phi[(7, i)], 0.0));
            let eta = z.partial_piv_lu().solve(&rhs);
            let y: c64 = (0..n).map(|i| eta[(i, 0)] * phi[(10, i)]).sum();
            let sa = Mat::from_fn(nx, nx, |i, j| {
                (if i == j { iw } else { c64::new(0.0, 0.0) }) - c64::new(ss.a[(i, j)], 0.0)
            });
            let bb = Mat::from_fn(nx, 1, |i, _| c64::new(ss.b[(i, 0)], 0.0));
            let x = sa.partial_piv_lu().solve(&bb);
            let h: c64 = (0..nx).map(|j| x[(j, 0)] * ss.c[(0, j)]).sum();
            assert!((h - y).norm() < 1e-9 * y.norm(), "ω = {w}: {h} vs {y}");
        }
    }
}
