//! Model updating: case-file values fitted to measured modes by Levenberg–Marquardt.
//!
//! Unknowns u_k = p_k / p_k⁰ (each parameter relative to its initial value, so the steps and the
//! identifiability test are on a common scale). Residuals, for each pair (test i, model j)
//! re-formed at every evaluation ([`super::pair`]):
//! - frequency: w_f·(f_j / f_i − 1);
//! - shape ([`ShapeResidual::Scaled`], the default): w_s·(a·ψ_j − t_i)_k / ‖t_i‖ at each measured
//!   point k, a = t_iᵀψ_j / ψ_jᵀψ_j the modal scale factor (a test's scaling and sign drop out);
//!   or ([`ShapeResidual::Mac`]) w_s·(1 − MAC). 1 − MAC is flat at its optimum (MAC is largest
//!   there), so it carries no first-order information near the solution; the scaled residuals do.
//!
//! Jacobian from [`super::sensitivity`] (analytic in the eigenpair). Step: the SVD J = U S Vᵀ,
//! δ = −Σ_{σ_k > ρ σ₁} σ_k/(σ_k² + μ) (u_kᵀ r) v_k — Levenberg–Marquardt restricted to the
//! directions the data determine; ρ = [`IDENTIFIABILITY`]. Directions below ρ σ₁ are the
//! non-identifiable combinations: the parameters in them are named and the step leaves them
//! alone (no drift along a null direction). Bounds are enforced by clamping the trial; a step
//! is kept when it lowers ‖r‖² with the same test modes paired, else μ grows. Converged when
//! the largest relative parameter change of an accepted step is below `tol`, or the gradient
//! ‖Jᵀr‖ is below tol·σ₁·‖r‖ (a stationary point of a noisy fit).
//!
//! Standard deviations from the residual covariance: s² = ‖r‖²/(m − rank),
//! cov(u) = s² Σ_k v_k v_kᵀ / σ_k² over the identifiable directions; std(p_k) = p_k⁰ √cov_kk.

use faer::Mat;
use serde::Serialize;

use super::sensitivity::{Case, Sensitivities, sensitivities};
use super::{TestModes, mac_masked, observation, pair, scale_factor};
use crate::error::{Error, InputError};

/// A singular value below this fraction of the largest is a direction the data do not
/// determine. The Jacobian's columns carry relative errors ~1e-10 (the matrix differences, the
/// eigen solve's 1e-12 residuals), so a true σ of zero shows as ≲1e-9 σ₁; 1e-6 keeps three
/// decades from that floor and flags combinations whose effect is a millionth of the strongest.
pub const IDENTIFIABILITY: f64 = 1e-6;
/// Below this ratio (but above [`IDENTIFIABILITY`]) the fit is ill-conditioned: a warning, the
/// parameters still updated (their std says how poorly).
pub const ILL_CONDITIONED: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShapeResidual {
    Scaled,
    Mac,
    None,
}

#[derive(Debug, Clone)]
pub struct UpdateOptions {
    pub freq_weight: f64,
    pub shape_weight: f64,
    pub shape: ShapeResidual,
    pub mac_min: f64,
    pub tol: f64,
    pub max_iterations: usize,
}

impl Default for UpdateOptions {
    fn default() -> Self {
        UpdateOptions {
            freq_weight: 1.0,
            shape_weight: 1.0,
            shape: ShapeResidual::Scaled,
            mac_min: 0.6,
            tol: 1e-8,
            max_iterations: 50,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterResult {
    pub path: String,
    pub initial: f64,
    pub updated: f64,
    /// `None` (null) for a parameter the data cannot determine.
    pub std: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairResult {
    pub test: usize,
    pub model: usize,
    pub f_test_hz: f64,
    pub f_initial_hz: f64,
    pub f_updated_hz: f64,
    pub mac_initial: f64,
    pub mac_updated: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UpdateResult {
    pub parameters: Vec<ParameterResult>,
    pub pairs: Vec<PairResult>,
    pub iterations: usize,
    pub converged: bool,
    pub warnings: Vec<String>,
    /// ‖r‖ at the start and the end.
    pub residual_initial: f64,
    pub residual_updated: f64,
    /// σ_min/σ_max of the final Jacobian.
    pub condition_ratio: f64,
}

/// One evaluation: the model's modes, their pairs with the test, residuals and Jacobian.
struct State {
    u: Vec<f64>,
    /// (test, model, mac, f_model_hz)
    pairs: Vec<(usize, usize, f64, f64)>,
    r: Vec<f64>,
    j: Mat<f64>,
}

fn evaluate(
    case: &Case,
    p0: &[f64],
    u: &[f64],
    test: &TestModes,
    o: &UpdateOptions,
) -> Result<State, Error> {
    let p: Vec<f64> = u.iter().zip(p0).map(|(u, p)| u * p).collect();
    // Pair on the model's modes first (all of them: the dense basis is computed anyway).
    let model = case.model_at(&p)?;
    let s0 = crate::assembly::assemble(&model);
    let t = observation(&model, &s0.dofs, &test.points)?;
    let n_modes = crate::modal::available(&s0);
    let n_wanted = super::model_mode_count(test.modes.len(), n_modes);
    let wanted: Vec<usize> = (0..n_wanted).collect();
    let sens: Sensitivities = sensitivities(case, &p, &wanted)?;
    let psi = &t * sens.modes.shapes().subcols(0, n_wanted);
    let mac = super::mac_matrix(test, &psi);
    let pairs = pair(&mac, o.mac_min);
    let f = sens.modes.f_hz();
    let np = p.len();
    let mut r = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let col = |m: &Mat<f64>, j: usize| -> Vec<f64> { (0..m.nrows()).map(|k| m[(k, j)]).collect() };
    for pr in &pairs {
        let (i, jm) = (pr.test, pr.model);
        let ft = test.modes[i].f_hz;
        // f = √λ/2π: ∂f/∂p = ∂λ/∂p / (8π² f).
        let c = 8.0 * std::f64::consts::PI.powi(2) * f[jm];
        r.push(o.freq_weight * (f[jm] / ft - 1.0));
        rows.push(
            (0..np)
                .map(|k| o.freq_weight * sens.dlambda[(jm, k)] / c / ft * p0[k])
                .collect(),
        );
        let tvec = &test.modes[i].shape;
        let m = col(&psi, jm);
        let dm: Vec<Vec<f64>> = (0..np)
            .map(|k| {
                let d = &t * sens.dphi[k].col(jm);
                (0..d.nrows()).map(|q| d[q] * p0[k]).collect()
            })
            .collect();
        let meas: Vec<usize> = (0..tvec.len()).filter(|&q| tvec[q].is_finite()).collect();
        let dot = |a: &[f64], b: &[f64]| -> f64 { meas.iter().map(|&q| a[q] * b[q]).sum() };
        match o.shape {
            ShapeResidual::None => {}
            ShapeResidual::Scaled => {
                let tn = dot(tvec, tvec).sqrt();
                let a = scale_factor(tvec, &m);
                let mm = dot(&m, &m);
                for &q in &meas {
                    r.push(o.shape_weight * (a * m[q] - tvec[q]) / tn);
                    rows.push(
                        (0..np)
                            .map(|k| {
                                let da = (dot(tvec, &dm[k]) - 2.0 * a * dot(&m, &dm[k])) / mm;
                                o.shape_weight * (da * m[q] + a * dm[k][q]) / tn
                            })
                            .collect(),
                    );
                }
            }
            ShapeResidual::Mac => {
                let mac = mac_masked(tvec, &m);
                let (tm, tt, mm) = (dot(tvec, &m), dot(tvec, tvec), dot(&m, &m));
                r.push(o.shape_weight * (1.0 - mac));
                rows.push(
                    (0..np)
                        .map(|k| {
                            let dmac = 2.0 * tm * dot(tvec, &dm[k]) / (tt * mm)
                                - mac * 2.0 * dot(&m, &dm[k]) / mm;
                            -o.shape_weight * dmac
                        })
                        .collect(),
                );
            }
        }
    }
    let j = Mat::from_fn(rows.len(), np, |a, b| rows[a][b]);
    Ok(State {
        u: u.to_vec(),
        pairs: pairs
            .iter()
            .map(|p| (p.test, p.model, p.mac, f[p.model]))
            .collect(),
        r,
        j,
    })
}

fn norm2(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Singular values (descending), U and V of a thin SVD.
type Svd = (Vec<f64>, Mat<f64>, Mat<f64>);

/// SVD of J: (singular values descending, U, V).
fn svd(j: &Mat<f64>) -> Result<Svd, Error> {
    let s = j.thin_svd().map_err(|_| Error::NoConvergence {
        what: "SVD of the updating Jacobian".into(),
    })?;
    let sv: Vec<f64> = (0..s.S().dim()).map(|k| s.S()[k]).collect();
    Ok((sv, s.U().to_owned(), s.V().to_owned()))
}

/// Fits the case's parameters to the test (see the module doc).
pub fn update(case: &Case, test: &TestModes, o: &UpdateOptions) -> Result<UpdateResult, Error> {
    if !(o.tol > 0.0 && o.tol < 1.0) {
        return Err(
            InputError::new("tol", format!("{}: a relative tolerance in (0, 1)", o.tol)).into(),
        );
    }
    super::check_mac_min(o.mac_min)?;
    let p0 = case.initial_values()?;
    let np = p0.len();
    if np == 0 {
        return Err(InputError::new("parameter", "no parameter to update").into());
    }
    let lo: Vec<f64> = case
        .parameters
        .iter()
        .zip(&p0)
        .map(|(q, p)| bound_u(q.min, q.max, *p).0)
        .collect();
    let hi: Vec<f64> = case
        .parameters
        .iter()
        .zip(&p0)
        .map(|(q, p)| bound_u(q.min, q.max, *p).1)
        .collect();
    let mut warnings = test.warnings.clone();
    let initial = evaluate(case, &p0, &vec![1.0; np], test, o)?;
    if initial.pairs.is_empty() {
        return Err(InputError::new(
            "test",
            format!("no test mode pairs with a model mode at MAC ≥ {}", o.mac_min),
        )
        .hint("check the test points' frame (y spanwise, x aft of the elastic axis) with flexwing correlate")
        .into());
    }
    if initial.r.len() < np {
        return Err(InputError::new(
            "parameter",
            format!(
                "{np} parameters from {} residuals: more unknowns than data",
                initial.r.len()
            ),
        )
        .into());
    }
    let mut cur = initial;
    let first = cur.pairs.clone();
    let r0 = norm2(&cur.r).sqrt();
    let mut mu = f64::NAN;
    let mut converged = false;
    let mut iterations = 0;
    let mut null_named: Vec<String> = Vec::new();
    while iterations < o.max_iterations {
        let (sv, u, v) = svd(&cur.j)?;
        let smax = sv[0];
        if mu.is_nan() {
            mu = 1e-6 * smax * smax;
        }
        let rank = sv.iter().filter(|&&s| s > IDENTIFIABILITY * smax).count();
        for k in rank..sv.len() {
            for (q, par) in case.parameters.iter().enumerate() {
                if v[(q, k)].abs() > 0.1 && !null_named.contains(&par.path) {
                    null_named.push(par.path.clone());
                }
            }
        }
        let utr: Vec<f64> = (0..rank)
            .map(|k| (0..cur.r.len()).map(|a| u[(a, k)] * cur.r[a]).sum())
            .collect();
        let grad: f64 = (0..rank)
            .map(|k| (sv[k] * utr[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if grad <= o.tol * smax * norm2(&cur.r).sqrt() {
            converged = true;
            break;
        }
        let mut accepted = false;
        while mu <= 1e12 * smax * smax {
            let step: Vec<f64> = (0..np)
                .map(|q| {
                    -(0..rank)
                        .map(|k| sv[k] / (sv[k] * sv[k] + mu) * utr[k] * v[(q, k)])
                        .sum::<f64>()
                })
                .collect();
            let trial_u: Vec<f64> = (0..np)
                .map(|q| (cur.u[q] + step[q]).clamp(lo[q], hi[q]))
                .collect();
            let moved = (0..np)
                .map(|q| (trial_u[q] - cur.u[q]).abs())
                .fold(0.0, f64::max);
            iterations += 1;
            let trial = match evaluate(case, &p0, &trial_u, test, o) {
                Ok(t) => Some(t),
                Err(Error::Input(_)) => None, // the trial wing is invalid (a value ≤ 0): shorter step
                Err(e) => return Err(e),
            };
            if let Some(t) = trial
                && t.pairs
                    .iter()
                    .map(|p| p.0)
                    .eq(cur.pairs.iter().map(|p| p.0))
                && norm2(&t.r) < norm2(&cur.r)
            {
                cur = t;
                mu = (mu / 10.0).max(1e-15 * smax * smax);
                accepted = true;
                if moved < o.tol {
                    converged = true;
                }
                break;
            }
            if moved < o.tol {
                // Nothing left to gain at this resolution.
                converged = true;
                break;
            }
            mu *= 10.0;
            if iterations >= o.max_iterations {
                break;
            }
        }
        if converged || !accepted {
            break;
        }
    }
    if !converged {
        warnings.push(format!(
            "not converged in {iterations} evaluations (tolerance {} on the relative parameter step)",
            o.tol
        ));
    }
    let (sv, _, v) = svd(&cur.j)?;
    let smax = sv[0];
    let rank = sv.iter().filter(|&&s| s > IDENTIFIABILITY * smax).count();
    let ratio = sv.last().copied().unwrap_or(0.0) / smax;
    if !null_named.is_empty() || rank < np {
        for k in rank..sv.len() {
            for (q, par) in case.parameters.iter().enumerate() {
                if v[(q, k)].abs() > 0.1 && !null_named.contains(&par.path) {
                    null_named.push(par.path.clone());
                }
            }
        }
        warnings.push(format!(
            "not identifiable: the data cannot separate {} (σ_min/σ_max = {ratio:.1e} < {IDENTIFIABILITY}); the update moved them only along the combination the data determine, std is null",
            null_named.join(", ")
        ));
    } else if ratio < ILL_CONDITIONED {
        warnings.push(format!(
            "ill-conditioned: σ_min/σ_max = {ratio:.1e} (< {ILL_CONDITIONED}); the parameters are poorly separated, see their std"
        ));
    }
    let m = cur.r.len();
    let dof = m.saturating_sub(rank).max(1);
    let s2 = norm2(&cur.r) / dof as f64;
    let parameters = case
        .parameters
        .iter()
        .enumerate()
        .map(|(q, par)| {
            let cov: f64 = (0..rank).map(|k| (v[(q, k)] / sv[k]).powi(2)).sum::<f64>() * s2;
            let at_bound = cur.u[q] <= lo[q] || cur.u[q] >= hi[q];
            if at_bound {
                warnings.push(format!("{}: at its bound", par.path));
            }
            ParameterResult {
                path: par.path.clone(),
                initial: p0[q],
                updated: cur.u[q] * p0[q],
                std: (!null_named.contains(&par.path)).then(|| p0[q].abs() * cov.sqrt()),
            }
        })
        .collect();
    for (i, _, _, _) in &first {
        if !cur.pairs.iter().any(|p| p.0 == *i) {
            warnings.push(format!(
                "test mode {} lost its pair during the update",
                i + 1
            ));
        }
    }
    let pairs = cur
        .pairs
        .iter()
        .map(|&(i, j, mac, f)| {
            let init = first.iter().find(|p| p.0 == i);
            PairResult {
                test: i + 1,
                model: j + 1,
                f_test_hz: test.modes[i].f_hz,
                f_initial_hz: init.map_or(f64::NAN, |p| p.3),
                f_updated_hz: f,
                mac_initial: init.map_or(f64::NAN, |p| p.2),
                mac_updated: mac,
            }
        })
        .collect();
    Ok(UpdateResult {
        parameters,
        pairs,
        iterations,
        converged,
        warnings,
        residual_initial: r0,
        residual_updated: norm2(&cur.r).sqrt(),
        condition_ratio: ratio,
    })
}

/// Bounds in the relative unknown u = p/p⁰ (a negative p⁰ swaps them).
fn bound_u(min: f64, max: f64, p0: f64) -> (f64, f64) {
    let (a, b) = (min / p0, max / p0);
    if p0 > 0.0 { (a, b) } else { (b, a) }
}
