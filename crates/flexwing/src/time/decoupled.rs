//! Exact ZOH/FOH discretization of a structure mode by mode.
//!
//! A fine mesh's physical state matrix A = [0, I; −M⁻¹K, −M⁻¹C] is stiff (ω_max/ω₁ ~ 10⁵ at
//! 100 elements) and far from normal (‖A‖₁ ~ 10¹²): one exponential of it by scaling and squaring
//! loses the low modes (measured at 100 elements: the chirp response off by a factor 2). flexwing's viscous damping is classical, so
//! the structure is a set of independent oscillators (see [`Decoupled`]):
//!
//! ```text
//! η̈ᵢ + cᵢ η̇ᵢ + ωᵢ² ηᵢ = fᵢ,   fᵢ = gᵢᵀ u
//! ```
//!
//! Each one is discretized exactly by the Van Loan block exponential of its own 2×2 system in the
//! scaled state [ηᵢ, η̇ᵢ/ωᵢ] (a near-normal matrix of norm ~ωᵢ·dt, where scaling and squaring is
//! accurate), and the blocks are mapped back by x = T z. The time loop runs in z, O(modes) a
//! step, so a physical-coordinate simulation never forms the dense discrete matrix.

use faer::Mat;

use super::{Hold, expm};
use crate::error::Error;
use crate::statespace::{Decoupled, StateSpace};

/// One oscillator's discrete step for a unit modal force: z⁺ = Φ z + γ₁ f_k (+ γ₂ (f_{k+1} − f_k)
/// for FOH, module doc of [`crate::time`]), z = [η, η̇].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeStep {
    pub phi: [[f64; 2]; 2],
    pub gamma1: [f64; 2],
    pub gamma2: [f64; 2],
}

/// The exact step of η̈ + c η̇ + ω² η = f over `dt`.
pub fn mode_step(omega: f64, c: f64, dt: f64, hold: Hold) -> Result<ModeStep, Error> {
    // Scaled state z = [η, η̇/w]: A_s = [0, w; −ω²/w, −c], b_s = [0, 1/w].
    let w = if omega > 0.0 { omega } else { 1.0 };
    let size = match hold {
        Hold::Zoh => 3,
        Hold::Foh => 4,
    };
    let mut big = Mat::<f64>::zeros(size, size);
    big[(0, 1)] = w * dt;
    big[(1, 0)] = -omega * omega / w * dt;
    big[(1, 1)] = -c * dt;
    big[(1, 2)] = dt / w;
    if hold == Hold::Foh {
        big[(2, 3)] = 1.0;
    }
    let e = expm(&big).map_err(|e| super::expm_refused(e, dt))?;
    let unscale = |r: usize, v: f64| if r == 1 { v * w } else { v };
    let step = ModeStep {
        phi: [[e[(0, 0)], e[(0, 1)] / w], [e[(1, 0)] * w, e[(1, 1)]]],
        gamma1: [unscale(0, e[(0, 2)]), unscale(1, e[(1, 2)])],
        gamma2: if hold == Hold::Foh {
            [unscale(0, e[(0, 3)]), unscale(1, e[(1, 3)])]
        } else {
            [0.0; 2]
        },
    };
    let all = step
        .phi
        .iter()
        .flatten()
        .chain(&step.gamma1)
        .chain(&step.gamma2);
    if all.clone().any(|v| !v.is_finite()) {
        return Err(Error::non_finite(
            "exact discretization",
            format!("mode with ω = {omega} rad/s, dt = {dt} s gave a non-finite step"),
        ));
    }
    Ok(step)
}

/// The steps of every oscillator of `d`.
fn steps(d: &Decoupled, dt: f64, hold: Hold) -> Result<Vec<ModeStep>, Error> {
    d.omega_rad_s
        .iter()
        .zip(&d.damping_per_s)
        .map(|(&w, &c)| mode_step(w, c, dt, hold))
        .collect()
}

/// The discrete system in the coordinates of `d.ss` (for FOH in the state ξ = x − Γ₂u, as
/// [`crate::time::discretize`]), built from the exact oscillator steps: Φ_d = T blockdiag(Φᵢ) T⁻¹.
pub fn discretize_decoupled(d: &Decoupled, dt: f64, hold: Hold) -> Result<StateSpace, Error> {
    super::check_sample_time(dt)?;
    let st = steps(d, dt, hold)?;
    let nm = st.len();
    let nu = d.gain.ncols();
    // In z = [η; η̇]: block entries of Φ, the input columns b_z and Γ₂ (per unit u).
    let b_z: Vec<InputColumns> = st.iter().map(|s| InputColumns::new(s, hold)).collect();
    // One component (η or η̇) of the b or Γ₂ column of every mode.
    let col = |which: usize, component: usize| -> Vec<f64> {
        b_z.iter().map(|c| c.get(which, component)).collect()
    };
    let (a, b, g2) = match &d.basis {
        None => {
            let mut a = Mat::<f64>::zeros(2 * nm, 2 * nm);
            for (i, s) in st.iter().enumerate() {
                for r in 0..2 {
                    for c in 0..2 {
                        a[(r * nm + i, c * nm + i)] = s.phi[r][c];
                    }
                }
            }
            let gz = |which: usize| {
                let parts = [col(which, 0), col(which, 1)];
                Mat::from_fn(2 * nm, nu, |r, j| {
                    let (half, i) = (r / nm, r % nm);
                    parts[half][i] * d.gain[(i, j)]
                })
            };
            (a, gz(0), gz(1))
        }
        Some((phi, left)) => {
            let n = phi.nrows();
            let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
            for r in 0..2 {
                for c in 0..2 {
                    let scaled = Mat::from_fn(n, nm, |p, i| phi[(p, i)] * st[i].phi[r][c]);
                    let block = &scaled * left;
                    a.submatrix_mut(r * n, c * n, n, n).copy_from(&block);
                }
            }
            let gz = |which: usize| {
                let mut out = Mat::<f64>::zeros(2 * n, nu);
                for half in 0..2 {
                    let v = col(which, half);
                    let scaled = Mat::from_fn(nm, nu, |i, j| v[i] * d.gain[(i, j)]);
                    out.submatrix_mut(half * n, 0, n, nu)
                        .copy_from(phi * &scaled);
                }
                out
            };
            (a, gz(0), gz(1))
        }
    };
    let dmat = match hold {
        Hold::Zoh => d.ss.d.clone(),
        Hold::Foh => &d.ss.d + &d.ss.c * &g2,
    };
    let sd = StateSpace {
        a,
        b,
        c: d.ss.c.clone(),
        d: dmat,
        dt,
        states: d.ss.states.clone(),
        inputs: d.ss.inputs.clone(),
        outputs: d.ss.outputs.clone(),
    };
    super::check_finite_system(&sd, "exact discretization")?;
    Ok(sd)
}

/// One oscillator's input columns in the ξ-form (unit modal force), each [η, η̇].
#[derive(Clone, Copy)]
struct InputColumns {
    /// ZOH: γ₁; FOH: Φγ₂ + γ₁ − γ₂.
    b: [f64; 2],
    /// γ₂ (zero for ZOH).
    gamma2: [f64; 2],
}

impl InputColumns {
    fn new(s: &ModeStep, hold: Hold) -> Self {
        let b = match hold {
            Hold::Zoh => s.gamma1,
            Hold::Foh => [0, 1].map(|r| {
                s.phi[r][0] * s.gamma2[0] + s.phi[r][1] * s.gamma2[1] + s.gamma1[r] - s.gamma2[r]
            }),
        };
        InputColumns {
            b,
            gamma2: s.gamma2,
        }
    }
    /// which = 0: b, 1: γ₂; component 0: η, 1: η̇.
    fn get(&self, which: usize, component: usize) -> f64 {
        if which == 0 {
            self.b[component]
        } else {
            self.gamma2[component]
        }
    }
}

/// Simulates `d` from the physical (or modal) state `x0` over inputs `u[input][k]` sampled every
/// `dt`, exactly for piecewise-constant (ZOH) or piecewise-linear (FOH) inputs, in the decoupled
/// coordinates: O(modes·(inputs + outputs)) a step, no dense discrete matrix. `step` is called
/// after every step; [`Error::Interrupted`] when the current [`crate::cancel`] token is set.
pub fn simulate_decoupled(
    d: &Decoupled,
    dt: f64,
    hold: Hold,
    u: &[Vec<f64>],
    x0: &[f64],
    mut step: impl FnMut(),
) -> Result<Vec<Vec<f64>>, Error> {
    super::check_sample_time(dt)?;
    let st = steps(d, dt, hold)?;
    let cols: Vec<InputColumns> = st.iter().map(|s| InputColumns::new(s, hold)).collect();
    let nm = st.len();
    let (nu, p) = (d.gain.ncols(), d.ss.c.nrows());
    // Outputs through the modal basis: C T (p × 2nm); initial z = T⁻¹ x0.
    let (ct, mut z) = match &d.basis {
        None => (d.ss.c.clone(), x0.to_vec()),
        Some((phi, left)) => {
            let n = phi.nrows();
            let mut ct = Mat::<f64>::zeros(p, 2 * nm);
            for half in 0..2 {
                ct.submatrix_mut(0, half * nm, p, nm)
                    .copy_from(d.ss.c.submatrix(0, half * n, p, n) * phi);
            }
            let x = Mat::from_fn(n, 2, |i, h| x0[h * n + i]);
            let zz = left * &x;
            let z: Vec<f64> = (0..2)
                .flat_map(|h| (0..nm).map(move |i| (h, i)))
                .map(|(h, i)| zz[(i, h)])
                .collect();
            (ct, z)
        }
    };
    let steps_n = u.first().map_or(0, |v| v.len());
    let modal_force =
        |k: usize, i: usize| -> f64 { (0..nu).map(|j| d.gain[(i, j)] * u[j][k]).sum() };
    // FOH: ξ = z − Γ₂ f₀, y = C T ξ + (D + C T Γ₂) u.
    let mut g2_ct_d = d.ss.d.clone();
    if hold == Hold::Foh {
        for i in 0..nm {
            let f0 = if steps_n > 0 { modal_force(0, i) } else { 0.0 };
            z[i] -= cols[i].gamma2[0] * f0;
            z[nm + i] -= cols[i].gamma2[1] * f0;
        }
        for r in 0..p {
            for j in 0..nu {
                g2_ct_d[(r, j)] += (0..nm)
                    .map(|i| {
                        (ct[(r, i)] * cols[i].gamma2[0] + ct[(r, nm + i)] * cols[i].gamma2[1])
                            * d.gain[(i, j)]
                    })
                    .sum::<f64>();
            }
        }
    }
    let ct_rows: Vec<Vec<f64>> = (0..p)
        .map(|r| (0..2 * nm).map(|k| ct[(r, k)]).collect())
        .collect();
    let mut y = vec![Vec::with_capacity(steps_n); p];
    let mut f = vec![0.0; nm];
    for k in 0..steps_n {
        if k % crate::cancel::STEPS_PER_CHECK == 0 {
            crate::cancel::checkpoint()?;
        }
        for (r, yr) in y.iter_mut().enumerate() {
            let free: f64 = ct_rows[r].iter().zip(&z).map(|(a, b)| a * b).sum();
            let forced: f64 = (0..nu).map(|j| g2_ct_d[(r, j)] * u[j][k]).sum();
            yr.push(free + forced);
        }
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = modal_force(k, i);
        }
        for (i, s) in st.iter().enumerate() {
            let (e, v) = (z[i], z[nm + i]);
            z[i] = s.phi[0][0] * e + s.phi[0][1] * v + cols[i].b[0] * f[i];
            z[nm + i] = s.phi[1][0] * e + s.phi[1][1] * v + cols[i].b[1] * f[i];
        }
        step();
    }
    super::check_finite_history(&y, &d.ss.outputs, "exact ZOH/FOH simulation")?;
    Ok(y)
}
