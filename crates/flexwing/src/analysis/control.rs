//! LQG flutter-suppression design on the aeroservoelastic plant at one flight condition
//! (issue 14, `flexwing control`): the plant, optionally balanced-reduced, an LQ regulator on
//! weighted outputs and the command, a Kalman filter with the gust as process noise and sensor
//! noise, the compensator (labelled: inputs the sensors, outputs the commands), and the loop
//! closed on the **full** plant as the check of what was designed.
//!
//! **Regulator.** Performance outputs z = C_z x + D_z u (plant outputs by label, default
//! `root.bending_moment` and `tip.phi`), each divided by its scale s_i, the output's
//! steady-state gain from the commands (the channels mix N·m and rad; a channel with none, a
//! rate or an acceleration, by its peak gain; [`crate::control::design`]) and weighted by w_i,
//! and the command weight r: J = ∫ Σ w_i ((c_i x + d_i u)/s_i)² + r uᵀu dt, i.e.
//! Q = Ĉ_zᵀWĈ_z, N = Ĉ_zᵀWD̂_z, R = rI + D̂_zᵀWD̂_z ([`crate::control::lqr`]). No state weight:
//! every weight is a transfer-function quantity, so the design does not depend on the plant's
//! realisation (a similarity transform or a lossless `reduce` gives the same compensator).
//!
//! **Estimator.** Process noise on the gust input with intensity q_w ((m/s)²·s), sensor noise
//! on each measurement y_i with intensity (σ s_i)², σ relative (default 1e-2) to the sensor's
//! scale s_i (as above): [`crate::control::lqe`] on (A, B_gust, C_y, q_w, diag(σ²s_i²)).
//!
//! **Loop transfer recovery** (Doyle & Stein 1979, 1981; Skogestad & Postlethwaite 2005,
//! § 9.2.3), `ltr = q`: fictitious process noise of intensity q² on the commands, i.e. the
//! filter's process noise G Q_n Gᵀ = q_w B_g B_gᵀ + q² B_u B_uᵀ. As q → ∞ the LQG loop broken at
//! the plant input tends to the LQR loop K(sI − A)⁻¹B_u, whose return difference satisfies
//! |1 + L| ≥ 1 (Kalman's inequality, N = 0): gain margins at least (−6 dB, ∞), phase margin at
//! least 60°, for a minimum-phase plant; a non-minimum-phase u → y recovers only in part.
//!
//! Riccati solutions are checked by the solvers (relative residual ≤ 1e-10, stabilising); a
//! pair with no stabilising solution (an unstable mode the commands cannot move, or the sensors
//! cannot see) is an analysis failure, [`Error::Singular`], not an input error.

use faer::Mat;
use faer::c64;

use super::plant::{PlantOptions, plant};
use super::{Air, closed_loop};
use crate::assembly::channels::canonical_label;
use crate::control::{
    LqgProblem, OutputScale, Reduction, balanced_residualization, balanced_truncation,
    synthesize_lqg,
};
use crate::error::{Error, InputError};
use crate::model::Model;
use crate::statespace::StateSpace;
use crate::time::{Hold, discretize};

/// The default performance outputs and their weights.
pub const DEFAULT_WEIGHTS: [(&str, f64); 2] = [("root.bending_moment", 1.0), ("tip.phi", 1.0)];

/// What [`design_lqg`] designs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LqgOptions {
    pub speed_m_s: f64,
    pub air: Option<Air>,
    pub modes: Option<usize>,
    /// The measured plant outputs (at least one).
    pub sensors: Vec<String>,
    /// The commanded plant inputs; empty: every flap command.
    pub commands: Vec<String>,
    /// Performance outputs and weights; empty: [`DEFAULT_WEIGHTS`].
    pub weights: Vec<(String, f64)>,
    /// The command weight r (> 0).
    pub command_weight: f64,
    /// The gust's process-noise intensity q_w ((m/s)²·s, ≥ 0).
    pub gust_intensity: f64,
    /// Sensor noise relative to each sensor's scale, its steady-state gain from the commands
    /// (> 0; module doc).
    pub sensor_noise: f64,
    /// Reduce the plant to this many states before the design (balanced; unstable kept).
    pub reduce: Option<usize>,
    /// Residualization instead of truncation.
    pub residualize: bool,
    /// Discretize the compensator by ZOH at this sample time (s).
    pub discrete_dt_s: Option<f64>,
    /// Loop transfer recovery at the plant input: q of the fictitious process noise
    /// q²·B_u B_uᵀ added to the Kalman filter's (module doc); `None`: off.
    #[serde(default)]
    pub ltr: Option<f64>,
}

impl LqgOptions {
    pub fn new(speed_m_s: f64, sensors: Vec<String>) -> LqgOptions {
        LqgOptions {
            speed_m_s,
            air: None,
            modes: None,
            sensors,
            commands: Vec::new(),
            weights: Vec::new(),
            command_weight: 1.0,
            gust_intensity: 1.0,
            sensor_noise: 1e-2,
            reduce: None,
            residualize: false,
            discrete_dt_s: None,
            ltr: None,
        }
    }
}

/// The design and its checks.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LqgDesign {
    /// The compensator: inputs the sensors, outputs the commands, u = −K x̂ (connect directly).
    #[serde(skip)]
    pub controller: StateSpace,
    /// The design model (the reduced plant, or the plant) and the regulator gain K on its
    /// states (u = −K x): the LQR loop K(sI − A)⁻¹B_u that loop transfer recovery tends to.
    #[serde(skip)]
    pub design_plant: StateSpace,
    #[serde(skip)]
    pub regulator_gain: Mat<f64>,
    pub speed_m_s: f64,
    pub density_kg_m3: f64,
    pub plant_states: usize,
    /// States of the design model (the reduced plant, or the plant).
    pub design_states: usize,
    /// Hankel singular values and the bound of the reduction, when reduced.
    pub hankel: Option<Vec<f64>>,
    pub reduction_bound: Option<f64>,
    pub regulator_residual: f64,
    pub estimator_residual: f64,
    /// Open-loop rightmost Re λ of the full plant (1/s).
    pub open_loop_rate_1_s: f64,
    /// Rightmost Re λ (or ln|z|/dt) of the compensator on the full plant (1/s).
    pub closed_loop_rate_1_s: f64,
    /// The scales s_i of the performance outputs and of the sensors (module doc).
    pub weight_scales: Vec<OutputScale>,
    pub sensor_scales: Vec<OutputScale>,
    /// Margins at the commands, at the design speed, on the full plant
    /// ([`closed_loop::loop_margins`] on [`margin_grid`]).
    pub margins: closed_loop::Margins,
    pub warnings: Vec<String>,
}

pub use super::margins::margin_grid;

fn rate(poles: &[c64]) -> f64 {
    poles.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

fn index(labels: &[String], wanted: &str, field: &str) -> Result<usize, Error> {
    let c = canonical_label(wanted);
    labels
        .iter()
        .position(|l| canonical_label(l) == c)
        .ok_or_else(|| {
            InputError::new(
                field,
                format!(
                    "`{wanted}` is not a channel of the plant ({})",
                    labels.join(", ")
                ),
            )
            .into()
        })
}

/// The LQG compensator of `model` at `opts.speed_m_s` (module doc). Errors: input errors name
/// the option field (`sensors`, `weights`, `command_weight`, `gust_intensity`,
/// `sensor_noise`, `reduce`); no stabilising Riccati solution is [`Error::Singular`].
pub fn design_lqg(model: &Model, opts: &LqgOptions) -> Result<LqgDesign, Error> {
    if opts.sensors.is_empty() {
        return Err(
            InputError::new("sensors", "at least one measured output is needed")
                .hint("e.g. tip.phi,root.bending_moment")
                .into(),
        );
    }
    if let Some(q) = opts.ltr
        && !(q.is_finite() && q >= 0.0)
    {
        return Err(InputError::new("ltr", format!("must be >= 0, got {q}"))
            .hint("q of the recovery noise q²·B_u B_uᵀ, e.g. 10, 100, 1000")
            .into());
    }
    for (field, v, strict) in [
        ("command_weight", opts.command_weight, true),
        ("gust_intensity", opts.gust_intensity, false),
        ("sensor_noise", opts.sensor_noise, true),
    ] {
        if !(v.is_finite() && (v > 0.0 || (!strict && v == 0.0))) {
            return Err(InputError::new(
                field,
                format!("must be {} 0, got {v}", if strict { ">" } else { ">=" }),
            )
            .into());
        }
    }
    let weights: Vec<(String, f64)> = if opts.weights.is_empty() {
        DEFAULT_WEIGHTS
            .iter()
            .map(|(l, w)| (l.to_string(), *w))
            .collect()
    } else {
        opts.weights.clone()
    };
    if let Some((l, w)) = weights.iter().find(|(_, w)| !(w.is_finite() && *w >= 0.0)) {
        return Err(InputError::new(
            "weights",
            format!("the weight of `{l}` must be >= 0, got {w}"),
        )
        .into());
    }
    let mut outputs: Vec<String> = opts.sensors.iter().map(|s| canonical_label(s)).collect();
    for (l, _) in &weights {
        let c = canonical_label(l);
        if !outputs.contains(&c) {
            outputs.push(c);
        }
    }
    let mut po = PlantOptions::new(opts.speed_m_s);
    po.air = opts.air;
    po.modes = opts.modes;
    po.outputs = outputs.clone();
    // The plant's channels come in the order asked for (under the plant's own labels, e.g.
    // `tip.phi` is `21.phi.disp`): positions, not labels, pick them below.
    po.inputs = if opts.commands.is_empty() {
        Vec::new()
    } else {
        let mut v = opts.commands.clone();
        v.push("gust".into());
        v
    };
    let full = plant(model, &po).map_err(|e| match e {
        Error::Input(mut ie) if ie.field == "inputs" => {
            ie.field = "commands".into();
            Error::Input(ie)
        }
        Error::Input(mut ie) if ie.field == "outputs" => {
            ie.field = "sensors".into();
            Error::Input(ie)
        }
        e => e,
    })?;
    let p_full = full.state_space.clone();
    let iu: Vec<usize> = if opts.commands.is_empty() {
        (0..p_full.inputs.len())
            .filter(|&j| p_full.inputs[j].ends_with(".command"))
            .collect()
    } else {
        (0..opts.commands.len()).collect()
    };
    if iu.is_empty() {
        return Err(
            InputError::new("commands", "the plant has no flap command to drive")
                .hint("add a [[flap]] and an [actuator] to the case")
                .into(),
        );
    }
    let mut warnings = Vec::new();
    let (design, reduction): (StateSpace, Option<Reduction>) = match opts.reduce {
        Some(order) => {
            let r = if opts.residualize {
                balanced_residualization(&p_full, order)
            } else {
                balanced_truncation(&p_full, order)
            }
            .map_err(|e| match e {
                Error::Input(mut ie) if ie.field == "order" => {
                    ie.field = "reduce".into();
                    Error::Input(ie)
                }
                e => e,
            })?;
            (r.system.clone(), Some(r))
        }
        None => (p_full.clone(), None),
    };
    let p = &design;
    let n = p.n_states();
    let ig = index(&p.inputs, "gust", "gust_intensity")?;
    let at = |l: &str| {
        let c = canonical_label(l);
        outputs.iter().position(|o| *o == c).unwrap_or(0)
    };
    let problem = LqgProblem {
        commands: iu,
        gust: ig,
        sensors: opts.sensors.iter().map(|l| at(l)).collect(),
        weights: weights.iter().map(|(l, w)| (at(l), *w)).collect(),
        command_weight: opts.command_weight,
        gust_intensity: opts.gust_intensity,
        sensor_noise: opts.sensor_noise,
        ltr: opts.ltr.unwrap_or(0.0),
    };
    let syn = synthesize_lqg(p, &problem)?;
    warnings.extend(syn.warnings.iter().cloned());
    let (reg, est) = (&syn.regulator, &syn.estimator);
    let mut k = syn.controller.clone();
    if let Some(dt) = opts.discrete_dt_s {
        k = discretize(&k, dt, Hold::Zoh).map_err(|e| match e {
            Error::Input(mut ie) => {
                ie.field = "discrete_dt_s".into();
                Error::Input(ie)
            }
            e => e,
        })?;
    }
    // The check on the full plant (the reduction and the sampling are part of the design).
    let cl = closed_loop::close_loop(&p_full, &k)?;
    let cl_rate = rate(&cl.poles_s());
    let ol_rate = rate(&full.poles);
    if cl_rate > 0.0 {
        warnings.push(format!(
            "the compensator does not stabilise the full plant at {} m/s: closed-loop rate {cl_rate:.4e} 1/s",
            opts.speed_m_s
        ));
    }
    // The grid resolves the plant's and (continuous) the compensator's peaks.
    let mut grid_poles = full.poles.clone();
    if k.dt == 0.0 {
        grid_poles.extend(k.poles()?);
    }
    let margins = closed_loop::loop_margins(&p_full, &k, &margin_grid(&grid_poles, k.dt))?;
    Ok(LqgDesign {
        margins,
        controller: k,
        regulator_gain: reg.k.clone(),
        design_plant: design.clone(),
        speed_m_s: full.speed_m_s,
        density_kg_m3: full.density_kg_m3,
        plant_states: p_full.n_states(),
        design_states: n,
        hankel: reduction.as_ref().map(|r| r.hankel.clone()),
        weight_scales: syn.weight_scales.clone(),
        sensor_scales: syn.sensor_scales.clone(),
        reduction_bound: reduction.as_ref().map(|r| r.bound),
        regulator_residual: reg.residual,
        estimator_residual: est.residual,
        open_loop_rate_1_s: ol_rate,
        closed_loop_rate_1_s: cl_rate,
        warnings,
    })
}

/// The design options of a case's `[control]` table (its keys are the `control` command's
/// flags, docs/case-file.md): `weights.command` is the command weight r, `noise.gust` and
/// `noise.sensor` the noise intensities; the rest as [`LqgOptions::new`].
pub fn lqg_options_of(spec: &crate::model::case::ControlSpec) -> LqgOptions {
    let mut o = LqgOptions::new(spec.speed_m_s, spec.sensors.clone());
    o.commands = spec.commands.clone().unwrap_or_default();
    for (k, w) in spec.weights.iter().flatten() {
        if k == "command" {
            o.command_weight = *w;
        } else {
            o.weights.push((k.clone(), *w));
        }
    }
    if let Some(n) = &spec.noise {
        o.gust_intensity = n.gust.unwrap_or(o.gust_intensity);
        o.sensor_noise = n.sensor.unwrap_or(o.sensor_noise);
    }
    o.ltr = spec.ltr;
    o.reduce = spec.reduce;
    o
}
