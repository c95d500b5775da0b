//! The LQG design problem posed on the plant's transfer functions only, so that the
//! compensator does not depend on the plant's realisation: a similarity transform x = T x̃ of
//! the plant, or a lossless (balanced, error bound 0) reduction, gives the same compensator
//! transfer function and hence the same loop.
//!
//! **Why every weight is an input/output quantity.** Under x = T x̃ the plant becomes
//! (T⁻¹AT, T⁻¹B, CT, D). The regulator's cost ∫ zᵀWz + r uᵀu dt is invariant when
//! z = C_z x + D_z u is a set of plant *outputs* (then Q = C_zᵀWC_z transforms as TᵀQT, the
//! CARE's solution as TᵀXT and K as KT: u = −K x̂ is unchanged). A state weight εI is not: it
//! becomes ε TᵀT, a different problem in every basis. So is a scaling of an output by its row
//! norm ‖c_i‖, which changes with T. The Kalman filter's noises enter at the plant's inputs
//! (the gust, and with loop transfer recovery the commands: G Q_n Gᵀ → T⁻¹GQ_nGᵀT⁻ᵀ) and its
//! sensor noise is an output quantity, so P → T⁻¹PT⁻ᵀ and L → T⁻¹L. States that are
//! uncontrollable from every input or unobservable from every output (what a lossless
//! reduction removes) drop out of the compensator's transfer function: with no state weight
//! their regulator gain (unobservable) and filter gain (uncontrollable, noise-free, stable) are
//! zero, or their estimates do not reach u.
//!
//! **Output scales.** Performance outputs and sensors mix N·m and rad, so each is measured in a
//! scale of its own, a transfer-function gain from the commands U:
//!
//! ```text
//! s_i = ‖G_{i,U}(0)‖₂ = ‖D_{i,U} − c_i A⁻¹ B_U‖₂         (the steady-state gain)
//! ```
//!
//! the output per radian of steady command: weight 1 on z_i = y_i/s_i and command weight 1
//! compare the output with the steady flap deflection that would produce it. A channel with no
//! steady-state gain (a rate or an acceleration, G_i(0) = 0 up to round-off, or a plant at a
//! control reversal) is scaled by its peak gain max_ω ‖G_{i,U}(iω)‖₂ on a frequency grid
//! instead, when s_i(0) < [`STEADY_STATE_FLOOR`] × the peak (judged against the channel's own
//! scale), and a warning says so. The steady-state gain is smooth through the flutter speed
//! (unlike the peak and the H₂ gain, which grow without bound as the flutter pole nears the
//! imaginary axis, exactly where a flutter-suppression design is made).
//!
//! **No regularisation.** The CARE of (A, B_u, Q = C_zᵀWC_z) has a stabilising solution when
//! (A, B_u) is stabilisable and the Hamiltonian has no imaginary-axis eigenvalue (Zhou, Doyle &
//! Glover 1996, Thm 13.7); the modes of A unobservable from z appear in the Hamiltonian as the
//! pairs ±λ, harmless unless λ is itself on the imaginary axis (an undamped mode no weighted
//! output sees), which the solver then names. So no state weight is added; the aerodynamic lag
//! and gust states the weighted outputs miss are stable.

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

use super::lq::{lqe, lqg, lqr};
use super::riccati::Riccati;
use super::{bad, symmetrize};
use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

/// A steady-state gain below this fraction of the channel's peak gain is not a scale (a rate or
/// acceleration output, whose G(0) is round-off: 1.6e-16 of the peak for the Goland tip
/// acceleration; or a control reversal): the peak gain is used instead (module doc).
pub const STEADY_STATE_FLOOR: f64 = 1e-3;

/// Points of the log-spaced grid on which the peak gain is taken (plus every pole's Im λ).
const PEAK_GRID_POINTS: usize = 2000;

/// The scale of one output channel (module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OutputScale {
    /// The plant's output label.
    pub output: String,
    /// s_i: the steady-state gain, or the peak gain when the former is below
    /// [`STEADY_STATE_FLOOR`] × the peak (output units per command unit).
    pub scale: f64,
    /// ‖G_{i,U}(0)‖₂.
    pub steady_state_gain: f64,
    /// max over the grid of ‖G_{i,U}(iω)‖₂.
    pub peak_gain: f64,
    /// `"steady_state"` or `"peak"`: which gain `scale` is.
    pub basis: &'static str,
}

/// `points` log-spaced frequencies (rad/s) from 10⁻² rad/s to 10 × the largest |λ| of `poles`
/// (below 0.999 π/dt for a sampled system, dt > 0), with every pole's Im λ > 0 added (where a
/// lightly damped peak is), sorted. The grid follows the poles only, so it is the same for
/// every realisation of the same transfer function: the peak gain's grid and the margins'.
pub fn pole_grid(poles: &[c64], dt: f64, points: usize) -> Vec<f64> {
    let mut top = 10.0 * poles.iter().map(|l| l.norm()).fold(1.0, f64::max);
    if dt > 0.0 {
        top = top.min(0.999 * std::f64::consts::PI / dt);
    }
    let (lo, hi) = (1e-2f64.log10(), top.log10());
    let mut w: Vec<f64> = (0..points)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / (points - 1) as f64))
        .collect();
    w.extend(
        poles
            .iter()
            .filter(|l| l.im > 1e-2 && l.im < top)
            .map(|l| l.im),
    );
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// The scales of the plant outputs `outputs` (indices) from the plant inputs `commands`
/// (module doc), with a warning for every channel scaled by its peak gain.
///
/// Errors: a discrete plant; a pole at s = 0 (no steady-state gain: [`Error::Singular`]); a
/// channel that does not respond to the commands at all ([`Error::Input`] `outputs`).
pub fn output_scales(
    plant: &StateSpace,
    commands: &[usize],
    outputs: &[usize],
) -> Result<(Vec<OutputScale>, Vec<String>), Error> {
    plant.require_continuous("the LQG output scales")?;
    let n = plant.n_states();
    let bu = Mat::from_fn(n, commands.len(), |i, j| plant.b[(i, commands[j])]);
    // ‖D_{i,U} + h_i‖₂ for the rows h_i of C_outputs (sI − A)⁻¹ B_U (or −C A⁻¹ B_U).
    let gain = |h: &dyn Fn(usize, usize) -> c64, i: usize| -> f64 {
        (0..commands.len())
            .map(|j| (h(i, j) + c64::new(plant.d[(outputs[i], commands[j])], 0.0)).norm_sqr())
            .sum::<f64>()
            .sqrt()
    };
    // G(0) = D − C A⁻¹ B_U.
    let x = plant.a.partial_piv_lu().solve(&bu);
    if !super::all_finite(&x) {
        return Err(Error::Singular {
            stage: "LQG output scales".into(),
            detail: "A is singular (a pole at s = 0, e.g. at the divergence speed): the outputs \
                     have no steady-state gain"
                .into(),
        });
    }
    let cy = Mat::from_fn(outputs.len(), n, |i, j| plant.c[(outputs[i], j)]);
    let cx = &cy * &x;
    let dc: Vec<f64> = (0..outputs.len())
        .map(|i| gain(&|i, j| c64::new(-cx[(i, j)], 0.0), i))
        .collect();
    let mut peak = dc.clone();
    let cc = Mat::<c64>::from_fn(outputs.len(), n, |i, j| c64::new(cy[(i, j)], 0.0));
    let bc = Mat::<c64>::from_fn(n, commands.len(), |i, j| c64::new(bu[(i, j)], 0.0));
    for w in pole_grid(&plant.poles()?, 0.0, PEAK_GRID_POINTS) {
        let m = Mat::<c64>::from_fn(n, n, |i, j| {
            c64::new(-plant.a[(i, j)], if i == j { w } else { 0.0 })
        });
        let h = &cc * m.partial_piv_lu().solve(&bc);
        for (i, p) in peak.iter_mut().enumerate() {
            let g = gain(&|i, j| h[(i, j)], i);
            // A pole on the grid (not finite) is skipped: the peak is a scale, and the grid has
            // 2000 other points.
            if g.is_finite() {
                *p = p.max(g);
            }
        }
    }
    let mut warnings = Vec::new();
    let mut scales = Vec::with_capacity(outputs.len());
    for (i, &o) in outputs.iter().enumerate() {
        let label = &plant.outputs[o];
        if peak[i].is_nan() || peak[i] <= 0.0 {
            return Err(InputError::new(
                "outputs",
                format!(
                    "`{label}` does not respond to the commands ({}): it can be neither weighted \
                     nor given a sensor-noise scale",
                    commands
                        .iter()
                        .map(|&j| plant.inputs[j].as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .hint("weight or measure an output the flap moves (tip.phi, root.bending_moment)")
            .into());
        }
        let steady = dc[i] >= STEADY_STATE_FLOOR * peak[i];
        if !steady {
            warnings.push(format!(
                "`{label}` has a steady-state gain from the commands of {:.3e}, below {} × its \
                 peak gain {:.3e} (a rate or acceleration output, or a control reversal): its \
                 weight and sensor noise are scaled by the peak gain",
                dc[i], STEADY_STATE_FLOOR, peak[i]
            ));
        }
        scales.push(OutputScale {
            output: label.clone(),
            scale: if steady { dc[i] } else { peak[i] },
            steady_state_gain: dc[i],
            peak_gain: peak[i],
            basis: if steady { "steady_state" } else { "peak" },
        });
    }
    Ok((scales, warnings))
}

/// An LQG design problem on a plant's channels (indices into its inputs and outputs).
#[derive(Debug, Clone)]
pub struct LqgProblem {
    /// The commanded inputs U (at least one).
    pub commands: Vec<usize>,
    /// The gust input: the process noise of the Kalman filter.
    pub gust: usize,
    /// The measured outputs (at least one).
    pub sensors: Vec<usize>,
    /// Performance outputs and their weights w_i ≥ 0.
    pub weights: Vec<(usize, f64)>,
    /// The command weight r > 0.
    pub command_weight: f64,
    /// The gust's process-noise intensity q_w ≥ 0 ((m/s)²·s).
    pub gust_intensity: f64,
    /// σ > 0: sensor i has noise intensity (σ s_i)².
    pub sensor_noise: f64,
    /// Loop transfer recovery: q of the fictitious process noise q²·B_U B_Uᵀ (0: off).
    pub ltr: f64,
}

/// The compensator and what it was made of.
#[derive(Debug, Clone)]
pub struct LqgSynthesis {
    /// Inputs the sensors, outputs the commands, u = −K x̂ ([`lqg`]).
    pub controller: StateSpace,
    pub regulator: Riccati,
    pub estimator: Riccati,
    /// The scales of the performance outputs, then of the sensors.
    pub weight_scales: Vec<OutputScale>,
    pub sensor_scales: Vec<OutputScale>,
    pub warnings: Vec<String>,
}

/// A Riccati equation with no stabilising solution is an analysis failure, not bad input.
fn no_solution(stage: &str, e: Error) -> Error {
    match e {
        Error::Input(ie)
            if ie.message.contains("not stabilisable") || ie.message.contains("not detectable") =>
        {
            Error::Singular {
                stage: stage.into(),
                detail: format!("no stabilising solution: {}", ie.message),
            }
        }
        e => e,
    }
}

/// The LQG compensator of `plant` for `problem` (module doc): the regulator on
/// z_i = y_i/s_i with weights w_i and command weight r,
///
/// ```text
/// Q = Ĉ_zᵀWĈ_z,  N = Ĉ_zᵀWD̂_z,  R = rI + D̂_zᵀWD̂_z     (Ĉ_z, D̂_z: rows divided by s_i)
/// ```
///
/// and the Kalman filter with process noise q_w on the gust (and q² on the commands with loop
/// transfer recovery) and sensor noise diag((σ s_i)²). Every quantity is a transfer-function
/// one, so the compensator's transfer function does not depend on the plant's realisation.
///
/// Errors: as [`output_scales`] (a channel that does not respond to the commands:
/// [`Error::Input`] `weights` or `sensors`); no stabilising Riccati solution is [`Error::Singular`]
/// (stages "LQR Riccati equation", "Kalman filter Riccati equation").
pub fn synthesize_lqg(plant: &StateSpace, problem: &LqgProblem) -> Result<LqgSynthesis, Error> {
    let p = plant;
    let n = p.n_states();
    let (iu, iy) = (&problem.commands, &problem.sensors);
    if iu.is_empty() || iy.is_empty() {
        return Err(bad(
            "commands",
            "at least one command and one sensor are needed",
        ));
    }
    let iz: Vec<usize> = problem.weights.iter().map(|(i, _)| *i).collect();
    let field = |f: &'static str| {
        move |e: Error| match e {
            Error::Input(mut ie) if ie.field == "outputs" => {
                ie.field = f.into();
                Error::Input(ie)
            }
            e => e,
        }
    };
    let (zs, mut warnings) = output_scales(p, iu, &iz).map_err(field("weights"))?;
    let (ys, wy) = output_scales(p, iu, iy).map_err(field("sensors"))?;
    for w in wy {
        if !warnings.contains(&w) {
            warnings.push(w);
        }
    }
    let bu = Mat::from_fn(n, iu.len(), |i, j| p.b[(i, iu[j])]);
    let nz = iz.len();
    let cz = Mat::from_fn(nz, n, |i, j| p.c[(iz[i], j)] / zs[i].scale);
    let dz = Mat::from_fn(nz, iu.len(), |i, j| p.d[(iz[i], iu[j])] / zs[i].scale);
    let w = Mat::from_fn(
        nz,
        nz,
        |i, j| {
            if i == j { problem.weights[i].1 } else { 0.0 }
        },
    );
    let q = cz.transpose() * &w * &cz;
    let nn = cz.transpose() * &w * &dz;
    let r = Mat::<f64>::identity(iu.len(), iu.len()) * faer::Scale(problem.command_weight)
        + dz.transpose() * &w * &dz;
    let reg = lqr(&p.a, &bu, &symmetrize(&q), &symmetrize(&r), Some(&nn))
        .map_err(|e| no_solution("LQR Riccati equation", e))?;
    let cy = Mat::from_fn(iy.len(), n, |i, j| p.c[(iy[i], j)]);
    let rn = Mat::from_fn(iy.len(), iy.len(), |i, j| {
        if i == j {
            (problem.sensor_noise * ys[i].scale).powi(2)
        } else {
            0.0
        }
    });
    // Process noise: the gust, and with LTR q²·I on the commands (G = [B_gust, B_U]).
    let nl = if problem.ltr > 0.0 { iu.len() } else { 0 };
    let g = Mat::from_fn(n, 1 + nl, |i, j| {
        if j == 0 {
            p.b[(i, problem.gust)]
        } else {
            bu[(i, j - 1)]
        }
    });
    let qn = Mat::from_fn(1 + nl, 1 + nl, |i, j| match (i, j) {
        (0, 0) => problem.gust_intensity,
        _ if i == j => problem.ltr * problem.ltr,
        _ => 0.0,
    });
    let est = lqe(&p.a, &g, &cy, &qn, &rn, None)
        .map_err(|e| no_solution("Kalman filter Riccati equation", e))?;
    let sensors: Vec<String> = iy.iter().map(|&i| p.outputs[i].clone()).collect();
    let cmds: Vec<String> = iu.iter().map(|&i| p.inputs[i].clone()).collect();
    let controller = lqg(p, &cmds, &sensors, &reg.k, &est.k)?;
    Ok(LqgSynthesis {
        controller,
        regulator: reg,
        estimator: est,
        weight_scales: zs,
        sensor_scales: ys,
        warnings,
    })
}
