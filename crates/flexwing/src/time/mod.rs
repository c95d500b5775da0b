//! Time simulation: exact discretization of a state space (zero- and first-order hold) and
//! Newmark-β on the second-order form.
//!
//! - ZOH: x_{k+1} = Φ x_k + Γ₁ u_k, exact when u is constant over each step.
//! - FOH (triangle hold): x_{k+1} = Φ x_k + (Γ₁ − Γ₂) u_k + Γ₂ u_{k+1}, exact when u is linear
//!   between samples. Written as a standard system with ξ = x − Γ₂u:
//!   ξ_{k+1} = Φ ξ_k + (Φ Γ₂ + Γ₁ − Γ₂) u_k, y_k = C ξ_k + (D + C Γ₂) u_k.
//!
//! Φ, Γ₁, Γ₂ come from one block exponential (Van Loan 1978):
//! `exp([[A, B, 0], [0, 0, I/T], [0, 0, 0]]·T) = [[Φ, Γ₁, Γ₂], [0, I, I], [0, 0, I]]`.
//!
//! Two routes to it:
//! - a structure ([`crate::statespace::Decoupled`]): mode by mode, each oscillator's own small
//!   block exponential, exact at any mesh and sample time ([`decoupled`]);
//! - any other system (the aeroservoelastic plant): one balanced block exponential ([`expm()`]).
//!
//! A sample time that is not a positive finite number, or one beyond 10¹⁸ of the fastest time
//! scale, is an input error; a non-finite matrix or sample is [`Error::NonFinite`].

pub mod decoupled;
pub mod expm;
pub mod newmark;
pub mod signal;
pub mod turbulence;

pub use decoupled::{discretize_decoupled, simulate_decoupled};
pub use expm::expm;
pub use signal::Signal;
pub use turbulence::VonKarman;

use faer::Mat;

use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

/// How the input is held between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hold {
    #[default]
    Zoh,
    Foh,
}

/// The discrete-time system with sample time `dt` (s); labels are kept. For FOH the state is
/// ξ = x − Γ₂u (module doc).
pub fn discretize(ss: &StateSpace, dt: f64, hold: Hold) -> Result<StateSpace, Error> {
    Ok(discretize_blocks(ss, dt, hold)?.0)
}

/// A sample time must be a positive finite number of seconds.
pub(crate) fn check_sample_time(dt: f64) -> Result<(), Error> {
    if dt > 0.0 && dt.is_finite() {
        Ok(())
    } else {
        Err(InputError::new(
            "dt",
            format!("sample time must be a finite number > 0 s, got {dt}"),
        )
        .into())
    }
}

/// The error for an exponential of a sampled system that [`expm()`] refused.
pub(crate) fn expm_refused(e: expm::ExpmError, dt: f64) -> Error {
    let too_long = |why: String| -> Error {
        InputError::new(
            "sample time",
            format!("{dt:e} s is too long for this system: {why}"),
        )
        .hint("use a shorter sample time")
        .into()
    };
    match e {
        expm::ExpmError::NonFinite => Error::non_finite(
            "discretization",
            format!("A·dt or B·dt is not finite (dt = {dt:e} s)"),
        ),
        expm::ExpmError::TooStiff {
            norm_bound,
            squarings,
        } => too_long(format!(
            "‖A·dt‖ ≈ {norm_bound:.3e} (fastest mode) needs {squarings} squarings of the Padé approximant, at most {}",
            expm::MAX_SQUARINGS
        )),
        expm::ExpmError::Overflow => too_long("e^(A·dt) overflows double precision".to_string()),
    }
}

/// Every entry of a system's matrices is finite.
pub(crate) fn check_finite_system(ss: &StateSpace, stage: &str) -> Result<(), Error> {
    for (name, m) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c), ("D", &ss.d)] {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if !m[(i, j)].is_finite() {
                    return Err(Error::non_finite(
                        stage,
                        format!("{name}[{}, {}] = {}", i + 1, j + 1, m[(i, j)]),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Every sample of every output is finite.
pub(crate) fn check_finite_history(
    y: &[Vec<f64>],
    labels: &[String],
    stage: &str,
) -> Result<(), Error> {
    for (r, yr) in y.iter().enumerate() {
        if let Some(k) = yr.iter().position(|v| !v.is_finite()) {
            return Err(Error::non_finite(
                stage,
                format!(
                    "output {} is {} at sample {k} (an unstable or ill-posed system)",
                    labels.get(r).map_or("?", String::as_str),
                    yr[k]
                ),
            ));
        }
    }
    Ok(())
}

/// Simulates a continuous system from state `x0` over inputs sampled every `dt`,
/// `u[input][k]`; returns `y[output][k]`. Exact for piecewise-constant (ZOH) or piecewise-linear
/// (FOH) inputs.
pub fn simulate(
    ss: &StateSpace,
    dt: f64,
    hold: Hold,
    u: &[Vec<f64>],
    x0: &[f64],
) -> Result<Vec<Vec<f64>>, Error> {
    simulate_observed(ss, dt, hold, u, x0, || {})
}

/// [`simulate`], calling `step` after every time step (a progress bar, say).
pub fn simulate_observed(
    ss: &StateSpace,
    dt: f64,
    hold: Hold,
    u: &[Vec<f64>],
    x0: &[f64],
    mut step: impl FnMut(),
) -> Result<Vec<Vec<f64>>, Error> {
    let (sd, gamma2) = discretize_blocks(ss, dt, hold)?;
    let xi0: Vec<f64> = match &gamma2 {
        Some(g2) => (0..x0.len())
            .map(|i| {
                x0[i]
                    - (0..u.len())
                        .map(|j| g2[(i, j)] * u[j].first().copied().unwrap_or(0.0))
                        .sum::<f64>()
            })
            .collect(),
        None => x0.to_vec(),
    };
    let y = run_discrete_with(&sd, u, &xi0, |_, _| step())?;
    check_finite_history(&y, &ss.outputs, "ZOH/FOH simulation")?;
    Ok(y)
}

/// The discrete system and, for FOH, Γ₂.
fn discretize_blocks(
    ss: &StateSpace,
    dt: f64,
    hold: Hold,
) -> Result<(StateSpace, Option<Mat<f64>>), Error> {
    check_sample_time(dt)?;
    check_finite_system(ss, "continuous system")?;
    let (n, m) = (ss.a.nrows(), ss.b.ncols());
    let size = match hold {
        Hold::Zoh => n + m,
        Hold::Foh => n + 2 * m,
    };
    let mut big = Mat::<f64>::zeros(size, size);
    for i in 0..n {
        for j in 0..n {
            big[(i, j)] = ss.a[(i, j)] * dt;
        }
        for j in 0..m {
            big[(i, n + j)] = ss.b[(i, j)] * dt;
        }
    }
    if hold == Hold::Foh {
        for j in 0..m {
            big[(n + j, n + m + j)] = 1.0; // (I/T)·T
        }
    }
    let e = expm(&big).map_err(|e| expm_refused(e, dt))?;
    let phi = e.submatrix(0, 0, n, n).to_owned();
    let g1 = e.submatrix(0, n, n, m).to_owned();
    let (b, d, gamma2) = match hold {
        Hold::Zoh => (g1, ss.d.clone(), None),
        Hold::Foh => {
            let g2 = e.submatrix(0, n + m, n, m).to_owned();
            let b = &phi * &g2 + &g1 - &g2;
            let d = &ss.d + &ss.c * &g2;
            (b, d, Some(g2))
        }
    };
    let sd = StateSpace {
        a: phi,
        b,
        c: ss.c.clone(),
        d,
        dt,
        states: ss.states.clone(),
        inputs: ss.inputs.clone(),
        outputs: ss.outputs.clone(),
    };
    // The continuous system was finite: a non-finite discrete one is e^(A·dt) (or its input
    // integral) overflowing on a pole that grows over dt — the sample time's fault.
    check_finite_system(&sd, "discretization").map_err(|_| {
        InputError::new(
            "sample time",
            format!(
                "{dt:e} s is too long for this system: e^(A·dt) or its input integral overflows double precision"
            ),
        )
        .hint("use a shorter sample time")
    })?;
    Ok((sd, gamma2))
}

/// Sampled input and output histories.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistory {
    pub t_s: Vec<f64>,
    pub inputs: Vec<String>,
    /// u[input][sample]
    pub u: Vec<Vec<f64>>,
    pub outputs: Vec<String>,
    /// y[output][sample]
    pub y: Vec<Vec<f64>>,
}

/// Samples `signals` (one per input) at t_k = k·dt, k = 0..steps.
pub fn sample(signals: &[Signal], dt: f64, steps: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let t: Vec<f64> = (0..steps).map(|k| k as f64 * dt).collect();
    let u = signals
        .iter()
        .map(|s| t.iter().map(|&tk| s.value(tk, dt)).collect())
        .collect();
    (t, u)
}

/// [`sample`], refused when a sample is not finite (a chirp to 1e308 Hz, say): the input is at
/// fault, not the system. Errors name the option `signals`.
pub fn sample_checked(
    signals: &[Signal],
    dt: f64,
    steps: usize,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), Error> {
    let (t, u) = sample(signals, dt, steps);
    for (j, uj) in u.iter().enumerate() {
        if let Some(k) = uj.iter().position(|v| !v.is_finite()) {
            return Err(InputError::new(
                "signals",
                format!("signal {} is {} at t = {} s", j + 1, uj[k], t[k]),
            )
            .hint("check the signal's frequencies and amplitude")
            .into());
        }
    }
    Ok((t, u))
}

/// Runs a discrete system (from [`discretize`]) over sampled inputs `u[input][k]` from its
/// state `x0` (for FOH that is ξ₀ = x₀ − Γ₂u₀; [`simulate`] takes care of it). Returns
/// `y[output][k]`. Row-major kernels: (n² + n·m + p·n + p·m) multiply–adds a step.
/// [`Error::Interrupted`] when the current [`crate::cancel`] token is set during the run.
pub fn run_discrete(sd: &StateSpace, u: &[Vec<f64>], x0: &[f64]) -> Result<Vec<Vec<f64>>, Error> {
    run_discrete_with(sd, u, x0, |_, _| {})
}

/// A saturation applied after every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StateLimit {
    /// State `index` within ±`max_abs`; on the stop, a `rate_index` state pushing further out is
    /// set to 0 (a servo on its stop).
    Position {
        index: usize,
        max_abs: f64,
        rate_index: Option<usize>,
    },
    /// The state `of` moves by at most `max_abs`·dt per step, and its rate state `index` (when the
    /// model has one) stays within ±`max_abs`.
    Rate {
        index: Option<usize>,
        max_abs: f64,
        of: usize,
    },
}

/// ZOH simulation with saturated states (actuator position and rate limits): the linear step,
/// then every limit applied. A nonlinear simulation; with no limit reached it equals
/// [`simulate`] with ZOH.
pub fn simulate_saturated(
    ss: &StateSpace,
    dt: f64,
    u: &[Vec<f64>],
    x0: &[f64],
    limits: &[StateLimit],
) -> Result<Vec<Vec<f64>>, Error> {
    let sd = discretize(ss, dt, Hold::Zoh)?;
    let y = run_discrete_with(&sd, u, x0, |x, prev| {
        // Rates first (they bound the step of the integrated state), then positions.
        for l in limits {
            if let StateLimit::Rate { index, max_abs, of } = *l {
                if let Some(i) = index {
                    x[i] = x[i].clamp(-max_abs, max_abs);
                }
                x[of] = x[of].clamp(prev[of] - max_abs * dt, prev[of] + max_abs * dt);
            }
        }
        for l in limits {
            if let StateLimit::Position {
                index,
                max_abs,
                rate_index,
            } = *l
            {
                let v = x[index];
                if v.abs() > max_abs {
                    x[index] = max_abs.copysign(v);
                    if let Some(r) = rate_index
                        && x[r] * v > 0.0
                    {
                        x[r] = 0.0;
                    }
                }
            }
        }
    })?;
    check_finite_history(&y, &ss.outputs, "saturated ZOH simulation")?;
    Ok(y)
}

/// [`run_discrete`] with a hook applied to the new state after every step (new, previous).
/// Checks the current [`crate::cancel`] token every [`crate::cancel::STEPS_PER_CHECK`] steps.
fn run_discrete_with(
    sd: &StateSpace,
    u: &[Vec<f64>],
    x0: &[f64],
    mut after_step: impl FnMut(&mut [f64], &[f64]),
) -> Result<Vec<Vec<f64>>, Error> {
    let (n, m, p) = (sd.a.nrows(), sd.b.ncols(), sd.c.nrows());
    let steps = u.first().map_or(0, |v| v.len());
    let row_major = |a: &Mat<f64>| -> Vec<f64> {
        (0..a.nrows())
            .flat_map(|i| (0..a.ncols()).map(move |j| a[(i, j)]))
            .collect()
    };
    let (ad, bd, cd, dd) = (
        row_major(&sd.a),
        row_major(&sd.b),
        row_major(&sd.c),
        row_major(&sd.d),
    );
    let mut x = x0.to_vec();
    let mut xn = vec![0.0; n];
    let mut uk = vec![0.0; m];
    let mut y = vec![Vec::with_capacity(steps); p];
    for k in 0..steps {
        if k % crate::cancel::STEPS_PER_CHECK == 0 {
            crate::cancel::checkpoint()?;
        }
        for (j, uj) in uk.iter_mut().enumerate() {
            *uj = u[j][k];
        }
        for (r, yr) in y.iter_mut().enumerate() {
            let c = &cd[r * n..(r + 1) * n];
            let d = &dd[r * m..(r + 1) * m];
            yr.push(dot(c, &x) + dot(d, &uk));
        }
        for (i, xi) in xn.iter_mut().enumerate() {
            *xi = dot(&ad[i * n..(i + 1) * n], &x) + dot(&bd[i * m..(i + 1) * m], &uk);
        }
        after_step(&mut xn, &x);
        std::mem::swap(&mut x, &mut xn);
    }
    Ok(y)
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pole growing by e^{700} over the step keeps e^(A·dt) finite, but its input integral
    /// (e^{700} − 1)/700 · B overflows: the sample time is refused as too long, with the hint,
    /// not reported as a non-finite matrix entry.
    #[test]
    fn an_overflowing_input_integral_is_a_too_long_sample_time() {
        let ss = StateSpace {
            a: Mat::from_fn(1, 1, |_, _| 700.0),
            b: Mat::from_fn(1, 1, |_, _| 1e300),
            c: Mat::from_fn(1, 1, |_, _| 1.0),
            d: Mat::zeros(1, 1),
            dt: 0.0,
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        };
        let e = discretize(&ss, 1.0, Hold::Zoh).unwrap_err();
        match e {
            Error::Input(i) => {
                assert_eq!(i.field, "sample time");
                assert!(i.message.contains("too long"), "{}", i.message);
            }
            other => panic!("{other:?}"),
        }
    }
}
