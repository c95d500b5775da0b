//! Linear-quadratic regulator, estimator and the LQG compensator, in python-control's
//! conventions (`control.lqr`, `control.lqe`).
//!
//! Regulator (ẋ = Ax + Bu, u = −Kx) minimising ∫ xᵀQx + uᵀRu + 2xᵀNu dt:
//! K = R⁻¹(BᵀX + Nᵀ) with X the stabilising solution of the CARE
//! AᵀX + XA − (XB + N)R⁻¹(XB + N)ᵀ + Q = 0 (Zhou, Doyle & Glover 1996, ch. 14).
//!
//! Estimator (ẋ = Ax + Bu + Gw, y = Cx + Du + v, E wwᵀ = QN, E vvᵀ = RN, E wvᵀ = NN) by
//! duality: P the stabilising solution of the CARE of (Aᵀ, Cᵀ, G QN Gᵀ, RN, G NN), the Kalman
//! gain L = (PCᵀ + G NN) RN⁻¹, the estimator dx̂/dt = Ax̂ + Bu + L(y − Cx̂ − Du) with the
//! error poles eig(A − LC).
//!
//! Compensator (separation principle): u = −K x̂, so
//! dx̂/dt = (A − BK − LC + LDK) x̂ + L y, u = −K x̂.

use faer::{Mat, c64};

use super::riccati::{Riccati, care};
use super::{bad, check_shape, transpose};
use crate::error::Error;
use crate::statespace::StateSpace;

/// The LQ regulator of (A, B) with weights Q (n × n), R (m × m) and cross weight N (n × m,
/// `None`: 0): [`Riccati`] with `k` = K (m × n, u = −Kx), `x` = X and `poles` = eig(A − BK).
/// The same K, X, E as python-control's `lqr(A, B, Q, R, N)`. Errors as [`care`].
pub fn lqr(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    n: Option<&Mat<f64>>,
) -> Result<Riccati, Error> {
    care(a, b, q, r, n)
}

/// The Kalman–Bucy estimator gain of ẋ = Ax + Gw, y = Cx + v with process noise intensity QN
/// (g × g, G is n × g), sensor noise intensity RN (p × p, positive definite) and cross
/// intensity NN (g × p, `None`: 0): [`Riccati`] with `k` = L (n × p), `x` = P (the error
/// covariance) and `poles` = eig(A − LC). python-control's `lqe(A, G, C, QN, RN)`.
///
/// Errors: shapes ([`Error::Input`] `g`, `c`, `qn`, `rn`, `nn`), then as [`care`] of the
/// dual problem, (Aᵀ, Cᵀ) not stabilisable meaning (C, A) not detectable.
pub fn lqe(
    a: &Mat<f64>,
    g: &Mat<f64>,
    c: &Mat<f64>,
    qn: &Mat<f64>,
    rn: &Mat<f64>,
    nn: Option<&Mat<f64>>,
) -> Result<Riccati, Error> {
    let n = a.nrows();
    check_shape("a", a, n, n)?;
    check_shape("g", g, n, g.ncols())?;
    check_shape("c", c, c.nrows(), n)?;
    check_shape("qn", qn, g.ncols(), g.ncols())?;
    check_shape("rn", rn, c.nrows(), c.nrows())?;
    let s = match nn {
        Some(nn) => {
            check_shape("nn", nn, g.ncols(), c.nrows())?;
            Some(g * nn)
        }
        None => None,
    };
    let qd = g * qn * g.transpose();
    let mut r = care(&transpose(a), &transpose(c), &qd, rn, s.as_ref()).map_err(|e| match e {
        // The dual's `b` is Cᵀ: say it in the estimator's terms.
        Error::Input(mut ie) if ie.field == "b" => {
            ie.field = "c".into();
            ie.message = ie
                .message
                .replace("(A, B) is not stabilisable", "(C, A) is not detectable");
            Error::Input(ie)
        }
        Error::Input(mut ie) if ie.field == "r" => {
            ie.field = "rn".into();
            Error::Input(ie)
        }
        e => e,
    })?;
    // care returned Lᵀ = RN⁻¹(C P + (G NN)ᵀ).
    r.k = transpose(&r.k);
    r.poles = (a - &r.k * c)
        .eigenvalues()
        .map_err(|_| Error::NoConvergence {
            what: "lqe: eigenvalues of A − LC".into(),
        })?;
    Ok(r)
}

fn pick(labels: &[String], wanted: &[String], field: &str) -> Result<Vec<usize>, Error> {
    if wanted.is_empty() {
        return Ok((0..labels.len()).collect());
    }
    wanted
        .iter()
        .map(|w| {
            labels.iter().position(|l| l == w).ok_or_else(|| {
                bad(
                    field,
                    format!(
                        "`{w}` is not one of the plant's channels ({})",
                        labels.join(", ")
                    ),
                )
            })
        })
        .collect()
}

/// The LQG compensator of a continuous plant as a labelled [`StateSpace`]: from the
/// measurements y to the commands u, with u = −K x̂ and the Kalman estimator
///
/// ```text
/// dx̂/dt = (A − B_u K − L C_y + L D_yu K) x̂ + L y,     u = −K x̂
/// ```
///
/// where B_u are the plant's input columns `commands` and C_y, D_yu its output rows
/// `measurements` (each by label; empty: all of them). `k` is commands × n (from [`lqr`] on
/// (A, B_u)) and `l` n × measurements (from [`lqe`] on (A, G, C_y)). Negative feedback is in
/// the compensator: connect u = compensator(y) to the plant directly. The compensator's inputs
/// are the measurement labels, its outputs the command labels, its states
/// `lqg.x_hat.<plant state>`.
///
/// Errors: a discrete plant, unknown labels ([`Error::Input`] `commands`/`measurements`),
/// gain shapes ([`Error::Input`] `k`, `l`).
pub fn lqg(
    plant: &StateSpace,
    commands: &[String],
    measurements: &[String],
    k: &Mat<f64>,
    l: &Mat<f64>,
) -> Result<StateSpace, Error> {
    plant.require_continuous("the LQG compensator")?;
    let n = plant.n_states();
    let (m, p) = (plant.inputs.len(), plant.outputs.len());
    check_shape("plant.a", &plant.a, n, n)?;
    check_shape("plant.b", &plant.b, n, m)?;
    check_shape("plant.c", &plant.c, p, n)?;
    check_shape("plant.d", &plant.d, p, m)?;
    if plant.states.len() != n {
        return Err(bad(
            "plant.states",
            format!("has {} labels for {n} states", plant.states.len()),
        ));
    }
    let iu = pick(&plant.inputs, commands, "commands")?;
    let iy = pick(&plant.outputs, measurements, "measurements")?;
    check_shape("k", k, iu.len(), n)?;
    check_shape("l", l, n, iy.len())?;
    let bu = Mat::from_fn(n, iu.len(), |i, j| plant.b[(i, iu[j])]);
    let cy = Mat::from_fn(iy.len(), n, |i, j| plant.c[(iy[i], j)]);
    let dyu = Mat::from_fn(iy.len(), iu.len(), |i, j| plant.d[(iy[i], iu[j])]);
    let a = &plant.a - &bu * k - l * &cy + l * &dyu * k;
    let c = Mat::from_fn(iu.len(), n, |i, j| -k[(i, j)]);
    Ok(StateSpace {
        a,
        b: l.clone(),
        c,
        d: Mat::zeros(iu.len(), iy.len()),
        dt: 0.0,
        states: plant
            .states
            .iter()
            .map(|s| format!("lqg.x_hat.{s}"))
            .collect(),
        inputs: iy.iter().map(|&i| plant.outputs[i].clone()).collect(),
        outputs: iu.iter().map(|&i| plant.inputs[i].clone()).collect(),
    })
}

/// The eigenvalues of a matrix, as a typed error on failure (used for closed loops).
pub fn eigenvalues(a: &Mat<f64>, what: &str) -> Result<Vec<c64>, Error> {
    let l = a.eigenvalues().map_err(|_| Error::NoConvergence {
        what: format!("eigenvalues of {what}"),
    })?;
    // A NaN pole has no stability verdict: never let it pass as stable.
    if let Some(p) = l.iter().find(|p| p.re.is_nan() || p.im.is_nan()) {
        return Err(Error::non_finite(
            format!("eigenvalues of {what}"),
            format!("a pole is {} + {}i", p.re, p.im),
        ));
    }
    Ok(l)
}
