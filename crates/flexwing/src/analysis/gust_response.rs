//! The closed-loop time response of the aeroservoelastic plant and a controller to gusts, with
//! the actuator's position and rate limits active (issue 14, `simulate --speed U --controller`).
//!
//! **The loop.** The connection is [`super::closed_loop::close_loop`]'s: controller inputs are
//! plant outputs and its outputs plant inputs, matched by canonical label, u = K(y) applied as
//! it is; every other plant input (the gust; a flap the controller does not drive) is an
//! exogenous input with a signal.
//!
//! **Integration: exact linear steps, saturation between them.** With a step h:
//! - *continuous controller*: the closed loop (plant and controller states) is discretized
//!   exactly by zero-order hold at h ([`crate::time::discretize`], Van Loan's block exponential):
//!   x_{k+1} = Φ x_k + Γ w_k, exact when w is constant over the step;
//! - *discrete controller* (its dt = m·h, m a whole number ≥ 1): the sampled-data loop. The
//!   plant is discretized by ZOH at h; at every m-th step the controller reads
//!   y_k = C_y x_k + D_yu u_k + D_yw w_k, its command u_k = F(C_k ξ_k + D_k(C_y x_k + D_yw w_k))
//!   (F = (I − D_k D_yu)⁻¹, as in the closed loop) is held over the next m steps, and
//!   ξ_{k+m} = A_k ξ_k + B_k y_k. With m = 1 and no limit reached this is exactly the
//!   sampled-data loop of `close_loop`.
//!
//! After each step the limits are applied to the actuator's states (as
//! [`crate::time::simulate_saturated`] does for the open plant): the rate state is clipped to
//! ±max_rate and the angle's step to ±max_rate·h, then the angle is clipped to ±max_angle and a
//! rate pushing further out is zeroed (the servo on its stop). The controller sees the clipped
//! states through the measurements only (it keeps commanding; an LQG estimator does not know of
//! the saturation), as a real loop does. The scheme is linear-exact until the first clip and
//! first order in h once a limit is active (a projection after each exact step): the tests show
//! the convergence in h. The recorded flap angle and rate are within the limits exactly.
//!
//! **Outputs**: every plant output asked for, then per flap `flapN.angle` and `flapN.rate` (the
//! servo states; for a first-order servo, which has no rate state, the backward difference of
//! the angle), then the commands (the controller's outputs, by the plant's input labels,
//! `flap1.command`). The summary per flap: peak |angle|, peak |rate|, the fraction of the run's
//! steps on each limit (a clip engaged), the first time a limit was hit; a limit hit is a
//! warning in the result, never silent.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;

use super::closed_loop::{self, close_loop};
use super::{Air, check_speed, density_kg_m3, mode_count};
use crate::aero::ase::{FlapAngleStates, PlantInput, PlantOutput};
use crate::assembly::assemble;
use crate::assembly::channels::canonical_label;
use crate::damping::damping_matrix;
use crate::error::{Error, InputError};
use crate::modal;
use crate::model::Model;
use crate::statespace::StateSpace;
use crate::time::turbulence::{Band, Synthesis};
use crate::time::{self, Hold, Signal, TimeHistory, VonKarman};

/// Plant outputs recorded when none are asked for (besides the flap states and commands).
pub const DEFAULT_OUTPUTS: [&str; 3] = ["tip.v", "tip.phi", "root.bending_moment"];

/// The actuator's limits (`None`: no limit).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlapLimits {
    /// |β| ≤ angle_rad (rad).
    pub angle_rad: Option<f64>,
    /// |β̇| ≤ rate_rad_s (rad/s).
    pub rate_rad_s: Option<f64>,
}

impl FlapLimits {
    fn check(&self) -> Result<(), Error> {
        for (field, v, unit) in [
            ("limits.angle_rad", self.angle_rad, "rad"),
            ("limits.rate_rad_s", self.rate_rad_s, "rad/s"),
        ] {
            if let Some(v) = v
                && !(v > 0.0 && v.is_finite())
            {
                return Err(InputError::new(
                    field,
                    format!("an actuator limit must be a finite number > 0 {unit}, got {v}"),
                )
                .hint("leave the limit out for none")
                .into());
            }
        }
        Ok(())
    }
}

/// What drives an exogenous input.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// A deterministic signal (`1-cos:DURATION:A[:T0]` for a discrete gust, m/s).
    Signal(Signal),
    /// Continuous von Kármán turbulence ([`crate::time::turbulence`]).
    VonKarman(VonKarman),
}

impl Excitation {
    /// `vonkarman:SIGMA:L[:DURATION]` or any [`Signal`] (`1-cos:DURATION:A[:T0]`: a gust of
    /// length U·DURATION).
    pub fn parse(text: &str, field: &str) -> Result<Excitation, Error> {
        if let Some(v) = VonKarman::parse(text, field)? {
            return Ok(Excitation::VonKarman(v));
        }
        Ok(Excitation::Signal(Signal::parse(text, field)?))
    }
    fn natural_end_s(&self) -> Option<f64> {
        match self {
            Excitation::Signal(s) => s.natural_end_s(),
            Excitation::VonKarman(v) => v.duration_s,
        }
    }
}

/// What [`simulate_closed_loop`] runs.
#[derive(Debug, Clone, PartialEq)]
pub struct GustResponseOptions {
    pub speed_m_s: f64,
    /// Air density; `None`: the case's.
    pub air: Option<Air>,
    /// Modes of the plant's structural basis; `None`: [`super::DEFAULT_MODES`].
    pub modes: Option<usize>,
    /// The exogenous plant inputs (`gust`, m/s; a flap the controller does not drive; a force
    /// `NODE.DOF`) and what drives each. At least one.
    pub excitation: Vec<(String, Excitation)>,
    /// Plant outputs recorded; empty: [`DEFAULT_OUTPUTS`].
    pub outputs: Vec<String>,
    /// The integration step h (s); with a discrete controller its dt must be a whole multiple.
    pub dt_s: f64,
    /// The run's length (s); `None`: the excitations' natural end (a 1-cos pulse: twice its
    /// end; turbulence: its DURATION).
    pub duration_s: Option<f64>,
    /// The limits; a `None` field takes the case's `[actuator] max_angle` / `max_rate`.
    pub limits: FlapLimits,
    /// The seed of the turbulence's random line amplitudes (the j-th von Kármán input uses seed + j).
    pub seed: u64,
}

impl GustResponseOptions {
    /// A gust `excitation` at `speed_m_s`, step 1 ms, the default outputs, the case's limits.
    pub fn new(speed_m_s: f64, gust: Excitation) -> GustResponseOptions {
        GustResponseOptions {
            speed_m_s,
            air: None,
            modes: None,
            excitation: vec![("gust".into(), gust)],
            outputs: Vec::new(),
            dt_s: 1e-3,
            duration_s: None,
            limits: FlapLimits::default(),
            seed: 0,
        }
    }
}

/// What one flap did over the run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FlapSummary {
    /// `flap1`, …
    pub flap: String,
    pub peak_angle_rad: f64,
    pub peak_rate_rad_s: f64,
    pub angle_limit_rad: Option<f64>,
    pub rate_limit_rad_s: Option<f64>,
    /// Fraction of the steps after which the position clip engaged (0..1).
    pub time_on_angle_limit: f64,
    /// Fraction of the steps after which the rate clip engaged (0..1).
    pub time_on_rate_limit: f64,
    /// The time (s) of the first sample set by a clip, if any.
    pub first_limit_s: Option<f64>,
}

impl FlapSummary {
    /// No limit was reached.
    pub fn linear(&self) -> bool {
        self.first_limit_s.is_none()
    }
}

/// The loop's run: the history and the flap summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopRun {
    /// inputs: the exogenous inputs; outputs: the plant outputs, `flapN.angle`, `flapN.rate`,
    /// the commands.
    pub history: TimeHistory,
    pub flaps: Vec<FlapSummary>,
}

/// The closed-loop response and what it says.
#[derive(Debug, Clone, serde::Serialize)]
pub struct GustResponse {
    pub speed_m_s: f64,
    pub density_kg_m3: f64,
    pub dt_s: f64,
    pub duration_s: f64,
    pub steps: usize,
    /// The controller's sample time (s); 0: continuous.
    pub controller_dt_s: f64,
    pub controller_states: usize,
    /// Rightmost Re λ (or max ln|z|/dt) of the linear closed loop (1/s).
    pub closed_loop_rate_1_s: f64,
    pub flaps: Vec<FlapSummary>,
    /// Per output: peak |y|.
    pub peaks: Vec<(String, f64)>,
    /// The run stayed linear: no limit reached.
    pub linear: bool,
    #[serde(skip)]
    pub history: TimeHistory,
    /// Per von Kármán input: the synthesis and the band it had to hold.
    pub turbulence: Vec<TurbulenceSummary>,
    pub warnings: Vec<String>,
}

/// What one turbulence input's record satisfies ([`crate::time::turbulence`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TurbulenceSummary {
    /// The plant input it drives (`gust`).
    pub input: String,
    pub seed: u64,
    /// 0.01 × the first to 10 × the highest retained structural mode's frequency (Hz).
    pub required_band: Band,
    /// Whether the synthesis holds von Kármán's PSD over all of `required_band`.
    pub covers_required_band: bool,
    pub synthesis: Synthesis,
}

fn rows(m: &Mat<f64>, idx: &[usize]) -> Mat<f64> {
    Mat::from_fn(idx.len(), m.ncols(), |i, j| m[(idx[i], j)])
}
fn cols(m: &Mat<f64>, idx: &[usize]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), idx.len(), |i, j| m[(i, idx[j])])
}
fn positions(labels: &[String], wanted: &[String]) -> Vec<usize> {
    wanted
        .iter()
        .map(|w| {
            let c = canonical_label(w);
            labels
                .iter()
                .position(|l| canonical_label(l) == c)
                .expect("checked by close_loop")
        })
        .collect()
}
fn mat_vec(m: &Mat<f64>, x: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum();
    }
}

/// The clips of one flap and what they did.
struct Limiter {
    states: FlapAngleStates,
    limits: FlapLimits,
    angle_steps: usize,
    rate_steps: usize,
    first: Option<usize>,
}

impl Limiter {
    /// Applies the clips to the new state `x` (previous `prev`) of step `k` → k + 1.
    fn apply(&mut self, x: &mut [f64], prev: &[f64], h: f64, k: usize) {
        let (ia, ir) = (self.states.angle, self.states.rate);
        let mut hit = false;
        if let Some(max) = self.limits.rate_rad_s {
            let mut on = false;
            if let Some(r) = ir
                && x[r].abs() > max
            {
                x[r] = max.copysign(x[r]);
                on = true;
            }
            let (lo, hi) = (prev[ia] - max * h, prev[ia] + max * h);
            if x[ia] < lo || x[ia] > hi {
                x[ia] = x[ia].clamp(lo, hi);
                on = true;
            }
            if on {
                self.rate_steps += 1;
                hit = true;
            }
        }
        if let Some(max) = self.limits.angle_rad {
            let v = x[ia];
            if v.abs() > max {
                x[ia] = max.copysign(v);
                if let Some(r) = ir
                    && x[r] * v > 0.0
                {
                    x[r] = 0.0;
                }
                self.angle_steps += 1;
                hit = true;
            }
        }
        if hit && self.first.is_none() {
            self.first = Some(k + 1);
        }
    }
}

/// The closed loop of a continuous `plant` (with its flaps' angle and rate states `flaps`) and
/// `controller`, run from rest over the exogenous inputs `w[input][k]` (the plant inputs the
/// controller does not drive, in the plant's order) with step `dt_s` and the `limits` on every
/// flap (module doc). Errors: as [`close_loop`]; a discrete plant; a controller dt that is not
/// a whole multiple of `dt_s` ([`Error::Input`] `dt_s`); `w` of the wrong shape; a non-finite
/// response (an unstable loop over a long run).
pub fn simulate_loop(
    plant: &StateSpace,
    flaps: &[FlapAngleStates],
    controller: &StateSpace,
    w: &[Vec<f64>],
    dt_s: f64,
    limits: FlapLimits,
) -> Result<LoopRun, Error> {
    limits.check()?;
    time::check_sample_time(dt_s).map_err(|e| rename(e, "dt_s"))?;
    if plant.dt != 0.0 {
        return Err(InputError::new(
            "plant",
            "the gust response takes the continuous plant (it is sampled at the step)",
        )
        .into());
    }
    // The connection, checked (labels, shapes, a well-posed loop) as the closed loop makes it.
    close_loop(plant, controller)?;
    let k = controller;
    let iy = positions(&plant.outputs, &k.inputs);
    let iu = positions(&plant.inputs, &k.outputs);
    let iw: Vec<usize> = (0..plant.inputs.len())
        .filter(|j| !iu.contains(j))
        .collect();
    let steps = w.first().map_or(0, Vec::len);
    if w.len() != iw.len() || w.iter().any(|r| r.len() != steps) {
        return Err(InputError::new(
            "excitation",
            format!(
                "{} exogenous histories for {} inputs ({}), all of one length",
                w.len(),
                iw.len(),
                iw.iter()
                    .map(|&j| plant.inputs[j].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
        .into());
    }
    let n = plant.n_states();
    let (p, m) = (plant.outputs.len(), iu.len());
    let mut limiters: Vec<Limiter> = flaps
        .iter()
        .map(|&states| Limiter {
            states,
            limits,
            angle_steps: 0,
            rate_steps: 0,
            first: None,
        })
        .collect();
    // Rows recorded per step: plant outputs, flap angle and rate, commands.
    let nf = flaps.len();
    let mut y: Vec<Vec<f64>> = vec![Vec::with_capacity(steps); p + 2 * nf + m];
    let mut wk = vec![0.0; iw.len()];
    let record_flaps = |y: &mut [Vec<f64>], x: &[f64], prev_angle: &mut [f64], k: usize| {
        for (f, st) in flaps.iter().enumerate() {
            let a = x[st.angle];
            let r = match st.rate {
                Some(r) => x[r],
                None if k == 0 => 0.0,
                None => (a - prev_angle[f]) / dt_s,
            };
            prev_angle[f] = a;
            y[p + 2 * f].push(a);
            y[p + 2 * f + 1].push(r);
        }
    };
    let mut prev_angle = vec![0.0; nf];
    if k.dt == 0.0 {
        // The plant with one more output per command (C = 0, D = e_j): the loop's output rows
        // for them are the commands u = G_x x + G_k ξ + G_w w.
        let mut aug = plant.clone();
        aug.c = Mat::from_fn(p + m, n, |i, j| if i < p { plant.c[(i, j)] } else { 0.0 });
        aug.d = Mat::from_fn(p + m, plant.inputs.len(), |i, j| {
            if i < p {
                plant.d[(i, j)]
            } else if j == iu[i - p] {
                1.0
            } else {
                0.0
            }
        });
        aug.outputs
            .extend((0..m).map(|j| format!("command.{}", plant.inputs[iu[j]])));
        let cl = close_loop(&aug, k)?.system;
        let sd = time::discretize(&cl, dt_s, Hold::Zoh).map_err(|e| rename(e, "dt_s"))?;
        let nt = cl.n_states();
        let (mut x, mut xn) = (vec![0.0; nt], vec![0.0; nt]);
        let mut tmp = vec![0.0; nt.max(p + m)];
        let mut tmp2 = vec![0.0; nt.max(p + m)];
        for step in 0..steps {
            for (j, v) in wk.iter_mut().enumerate() {
                *v = w[j][step];
            }
            mat_vec(&sd.c, &x, &mut tmp[..p + m]);
            mat_vec(&sd.d, &wk, &mut tmp2[..p + m]);
            for i in 0..p {
                y[i].push(tmp[i] + tmp2[i]);
            }
            record_flaps(&mut y, &x, &mut prev_angle, step);
            for j in 0..m {
                y[p + 2 * nf + j].push(tmp[p + j] + tmp2[p + j]);
            }
            mat_vec(&sd.a, &x, &mut xn);
            mat_vec(&sd.b, &wk, &mut tmp[..nt]);
            for i in 0..nt {
                xn[i] += tmp[i];
            }
            for l in &mut limiters {
                l.apply(&mut xn, &x, dt_s, step);
            }
            std::mem::swap(&mut x, &mut xn);
        }
    } else {
        let ratio = k.dt / dt_s;
        let every = ratio.round();
        if !(every >= 1.0 && (ratio - every).abs() <= 1e-9 * every) {
            return Err(InputError::new(
                "dt_s",
                format!(
                    "the controller samples every {} s: the step {dt_s} s must divide it a whole number of times",
                    k.dt
                ),
            )
            .hint(format!("use dt_s = {} (or a whole fraction of it)", k.dt))
            .into());
        }
        let every = every as usize;
        let pd = time::discretize(plant, dt_s, Hold::Zoh).map_err(|e| rename(e, "dt_s"))?;
        let (gu, gw) = (cols(&pd.b, &iu), cols(&pd.b, &iw));
        let (cy, dy) = (rows(&plant.c, &iy), rows(&plant.d, &iy));
        let (dyu, dyw) = (cols(&dy, &iu), cols(&dy, &iw));
        let (du, dw) = (cols(&plant.d, &iu), cols(&plant.d, &iw));
        let f = if m == 0 {
            Mat::zeros(0, 0)
        } else {
            (Mat::<f64>::identity(m, m) - &k.d * &dyu)
                .full_piv_lu()
                .inverse()
        };
        let nk = k.n_states();
        let (mut x, mut xn) = (vec![0.0; n], vec![0.0; n]);
        let mut xi = vec![0.0; nk];
        let mut xin = vec![0.0; nk];
        let mut u = vec![0.0; m];
        let my = iy.len();
        let (mut yk, mut t1, mut t2) = (vec![0.0; my], vec![0.0; my.max(m)], vec![0.0; m]);
        let mut tp = vec![0.0; p.max(n)];
        let mut tq = vec![0.0; p.max(n)];
        for step in 0..steps {
            for (j, v) in wk.iter_mut().enumerate() {
                *v = w[j][step];
            }
            if step % every == 0 {
                // u = F (C_k ξ + D_k (C_y x + D_yw w)).
                mat_vec(&cy, &x, &mut yk);
                mat_vec(&dyw, &wk, &mut t1[..my]);
                for i in 0..my {
                    yk[i] += t1[i];
                }
                mat_vec(&k.c, &xi, &mut t2);
                mat_vec(&k.d, &yk, &mut t1[..m]);
                for i in 0..m {
                    t2[i] += t1[i];
                }
                mat_vec(&f, &t2, &mut u);
                // y = C_y x + D_yu u + D_yw w; ξ ← A_k ξ + B_k y.
                mat_vec(&dyu, &u, &mut t1[..my]);
                for i in 0..my {
                    yk[i] += t1[i];
                }
                mat_vec(&k.a, &xi, &mut xin);
                let mut bk = vec![0.0; nk];
                mat_vec(&k.b, &yk, &mut bk);
                for i in 0..nk {
                    xin[i] += bk[i];
                }
                std::mem::swap(&mut xi, &mut xin);
            }
            mat_vec(&plant.c, &x, &mut tp[..p]);
            mat_vec(&du, &u, &mut tq[..p]);
            for i in 0..p {
                tp[i] += tq[i];
            }
            mat_vec(&dw, &wk, &mut tq[..p]);
            for i in 0..p {
                y[i].push(tp[i] + tq[i]);
            }
            record_flaps(&mut y, &x, &mut prev_angle, step);
            for j in 0..m {
                y[p + 2 * nf + j].push(u[j]);
            }
            mat_vec(&pd.a, &x, &mut xn);
            mat_vec(&gu, &u, &mut tp[..n]);
            mat_vec(&gw, &wk, &mut tq[..n]);
            for i in 0..n {
                xn[i] += tp[i] + tq[i];
            }
            for l in &mut limiters {
                l.apply(&mut xn, &x, dt_s, step);
            }
            std::mem::swap(&mut x, &mut xn);
        }
    }
    let mut outputs = plant.outputs.clone();
    for st in flaps {
        outputs.push(format!("flap{}.angle", st.flap + 1));
        outputs.push(format!("flap{}.rate", st.flap + 1));
    }
    outputs.extend(iu.iter().map(|&j| plant.inputs[j].clone()));
    time::check_finite_history(&y, &outputs, "closed-loop gust response")?;
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let flaps_out = limiters
        .iter()
        .enumerate()
        .map(|(f, l)| FlapSummary {
            flap: format!("flap{}", l.states.flap + 1),
            peak_angle_rad: peak(&y[p + 2 * f]),
            peak_rate_rad_s: peak(&y[p + 2 * f + 1]),
            angle_limit_rad: limits.angle_rad,
            rate_limit_rad_s: limits.rate_rad_s,
            time_on_angle_limit: l.angle_steps as f64 / steps.max(1) as f64,
            time_on_rate_limit: l.rate_steps as f64 / steps.max(1) as f64,
            first_limit_s: l.first.filter(|&s| s < steps).map(|s| s as f64 * dt_s),
        })
        .collect();
    Ok(LoopRun {
        history: TimeHistory {
            t_s: (0..steps).map(|s| s as f64 * dt_s).collect(),
            inputs: iw.iter().map(|&j| plant.inputs[j].clone()).collect(),
            u: w.to_vec(),
            outputs,
            y,
        },
        flaps: flaps_out,
    })
}

fn rename(e: Error, field: &str) -> Error {
    match e {
        Error::Input(mut i) if i.field == "dt" || i.field == "sample time" => {
            i.field = field.into();
            Error::Input(i)
        }
        e => e,
    }
}

/// The closed-loop gust response of `model` with `controller` at `opts.speed_m_s` (module doc):
/// the strip-theory plant with the controller's channels, the exogenous inputs and the outputs
/// asked for, the signals sampled (turbulence from `opts.seed`), [`simulate_loop`], and the
/// summary with a warning for every limit reached and for an unstable linear loop.
///
/// Errors: a channel the case's plant cannot carry (the lattice's: a flap on a hinge spring,
/// a first-order servo); the speed, density, modes (as the plant's fields); a
/// controller label that is no plant channel (`controller.inputs` / `controller.outputs`); an
/// exogenous input that is no plant input, repeated or driven by the controller
/// (`excitation`); limits ≤ 0 (`limits.angle_rad`, `limits.rate_rad_s`); the step, the
/// duration and the signals' windows (`dt_s`, `duration_s`, `excitation`).
pub fn simulate_closed_loop(
    model: &Model,
    controller: &StateSpace,
    opts: &GustResponseOptions,
) -> Result<GustResponse, Error> {
    let speed = check_speed("speed_m_s", opts.speed_m_s)?;
    let limits = FlapLimits {
        angle_rad: opts.limits.angle_rad.or(model.actuator.max_angle_rad),
        rate_rad_s: opts.limits.rate_rad_s.or(model.actuator.max_rate_rad_s),
    };
    limits.check()?;
    let dt = opts.dt_s;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(
            InputError::new("dt_s", format!("time step must be > 0 s, got {dt}"))
                .hint("e.g. `dt_s` 1e-3")
                .into(),
        );
    }
    if opts.excitation.is_empty() {
        return Err(InputError::new("excitation", "no exogenous input")
            .hint("e.g. gust=1-cos:0.3:1")
            .into());
    }
    let rho = density_kg_m3(opts.air, model)?;
    let s = assemble(model);
    let nmodes = mode_count(opts.modes, &s)?;
    let (mut inputs, mut outputs) = closed_loop::channels(model, &s, controller)?;
    let (mk, pk) = (inputs.len(), outputs.len());
    for (label, _) in &opts.excitation {
        let i = PlantInput::parse(label, model, &s).map_err(|e| {
            Error::from(
                InputError::new(
                    "excitation",
                    format!("`{label}` is not a plant input: {}", e.message),
                )
                .hint("gust, flapN (a flap the controller does not drive) or NODE.DOF"),
            )
        })?;
        if let Some(j) = inputs.iter().position(|x| *x == i) {
            let what = if j < mk {
                "is driven by the controller"
            } else {
                "appears twice"
            };
            return Err(InputError::new("excitation", format!("`{label}` {what}")).into());
        }
        inputs.push(i);
    }
    let wanted: Vec<String> = if opts.outputs.is_empty() {
        DEFAULT_OUTPUTS.iter().map(|s| s.to_string()).collect()
    } else {
        opts.outputs.clone()
    };
    for label in &wanted {
        let o = PlantOutput::parse(label, model, &s).map_err(Error::from)?;
        // Flap angles are recorded from the servo states anyway.
        if !outputs.contains(&o) && !matches!(o, PlantOutput::FlapAngle(_)) {
            outputs.push(o);
        }
    }
    let c = damping_matrix(&s, &model.damping)?;
    let modes = modal::solve(&s, Some(nmodes))?;
    let cv = c.viscous("the closed-loop gust response")?;
    // The plant the case's theory builds (Jones' strip plant, or the fit of the lattice's
    // table with its gust column), with the flap states a limited actuator clips.
    let family = super::loop_plants::controller_plant(model, &s, &modes, cv, inputs, outputs)?;
    let fitted = family.rfa().is_some();
    let (plant, layout) = family.at_with_layout(speed, rho)?;
    // The controller relabelled with the plant's spelling of the same channels (built in its
    // order): `tip.phi` is the plant's `21.phi.disp`.
    let mut k = controller.clone();
    k.outputs = plant.inputs[..mk].to_vec();
    k.inputs = plant.outputs[..pk].to_vec();
    // Steps.
    let duration = match opts.duration_s {
        Some(d) if d > 0.0 && d.is_finite() => d,
        Some(d) => {
            return Err(InputError::new("duration_s", format!("must be > 0 s, got {d}")).into());
        }
        None => opts
            .excitation
            .iter()
            .filter_map(|(_, e)| e.natural_end_s())
            .reduce(f64::max)
            .ok_or_else(|| {
                Error::from(
                    InputError::new("duration_s", "none of the excitations ends by itself")
                        .hint("give `duration_s` SECONDS"),
                )
            })?,
    };
    let steps_f = (duration / dt).round() + 1.0;
    if steps_f.is_nan() || steps_f > super::structural::MAX_STEPS as f64 {
        return Err(InputError::new(
            "dt_s",
            format!(
                "{duration} s in steps of {dt} s is {steps_f:.4e} steps, more than {}",
                super::structural::MAX_STEPS
            ),
        )
        .hint("use a larger `dt_s` or a shorter `duration_s`")
        .into());
    }
    let steps = steps_f as usize;
    crate::limits::check_memory(
        "dt_s",
        "the closed-loop time history",
        steps as f64
            * (opts.excitation.len() + plant.outputs.len() + 3 * model.flaps.len() + 1) as f64
            * 8.0,
    )?;
    let mut w = Vec::with_capacity(opts.excitation.len());
    let mut notes = Vec::new();
    let mut turbulence = Vec::new();
    for (j, (label, e)) in opts.excitation.iter().enumerate() {
        match e {
            Excitation::Signal(sig) => {
                sig.check_window(dt, steps, "excitation")?;
                let (_, u) = time::sample_checked(std::slice::from_ref(sig), dt, steps)
                    .map_err(|e| rename_field(e, "excitation"))?;
                w.push(u.into_iter().next().unwrap_or_default());
            }
            Excitation::VonKarman(v) => {
                let seed = opts.seed.wrapping_add(j as u64);
                let (note, summary, record) =
                    turbulence_record(v, label, speed, dt, steps, seed, &modes)?;
                w.push(record);
                notes.push(note);
                turbulence.push(summary);
            }
        }
    }
    // The plant's exogenous inputs in its order are exactly the excitations in theirs (built
    // after the controller's commands).
    let run = simulate_loop(&plant, &layout.flap_angles(), &k, &w, dt, limits)?;
    let cl = close_loop(&plant, &k)?;
    let rate = cl
        .poles_s()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut warnings = modes.warnings.clone();
    warnings.extend(notes);
    if rate > 0.0 {
        warnings.push(format!(
            "the linear closed loop is unstable at {speed} m/s (rightmost Re λ = {rate:.4e} 1/s): the response grows"
        ));
    }
    for f in &run.flaps {
        if let Some(t) = f.first_limit_s {
            warnings.push(format!(
                "{} reached its actuator limits (first at t = {t:.4} s): on the position limit {:.2} % of the run, on the rate limit {:.2} %; the response is nonlinear",
                f.flap,
                100.0 * f.time_on_angle_limit,
                100.0 * f.time_on_rate_limit
            ));
            // Roger's fit takes the flap acceleration of its apparent-mass term (A₂) from the
            // servo equation; clipping the flap's states leaves that term the servo's commanded
            // acceleration while the flap sits on its stop.
            if fitted {
                warnings.push(format!(
                    "{}: on its limits, the fitted (Roger) plant's apparent-mass term still sees the servo's commanded flap acceleration: the response while limited is approximate",
                    f.flap
                ));
            }
        }
    }
    // A response still at its largest in the run's last tenth has not settled: above the
    // flutter speed a loop whose flap sits on its limits can lose the wing.
    let tail = (run.history.t_s.len() * 9) / 10;
    for (label, y) in run.history.outputs.iter().zip(&run.history.y) {
        let peak = y.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let late = y[tail..].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if peak > 0.0 && late >= 0.999 * peak && run.history.t_s.len() >= 10 {
            warnings.push(format!(
                "{label} is at its largest ({peak:.4e}) in the last tenth of the run: the response has not settled (growing, or lengthen the run)"
            ));
            break;
        }
    }
    if limits.angle_rad.is_none() && limits.rate_rad_s.is_none() {
        warnings.push(
            "no actuator limits (`[actuator] max_angle`/`max_rate` or the options): the flap is unbounded, the response linear".into(),
        );
    }
    let peaks = run
        .history
        .outputs
        .iter()
        .zip(&run.history.y)
        .map(|(l, y)| (l.clone(), y.iter().fold(0.0f64, |a, b| a.max(b.abs()))))
        .collect();
    Ok(GustResponse {
        speed_m_s: speed,
        density_kg_m3: rho,
        dt_s: dt,
        duration_s: duration,
        steps,
        controller_dt_s: controller.dt,
        controller_states: controller.n_states(),
        closed_loop_rate_1_s: rate,
        linear: run.flaps.iter().all(FlapSummary::linear),
        flaps: run.flaps,
        peaks,
        history: run.history,
        turbulence,
        warnings,
    })
}

fn rename_field(e: Error, field: &str) -> Error {
    match e {
        Error::Input(mut i) => {
            i.field = field.into();
            Error::Input(i)
        }
        e => e,
    }
}

/// The turbulence record of input `label` (seed `seed`) over the run, with the note the user
/// sees and the summary: the band von Kármán's PSD must hold is 0.01 × the first to 10 × the
/// highest retained mode (the modes of the plant's basis); the synthesis holds it from 10 lines
/// up to Nyquist (time::turbulence). A band it cannot hold (a step too coarse for 10 × the
/// highest mode, a period capped below 0.01 × the first) is said in the note.
fn turbulence_record(
    v: &VonKarman,
    label: &str,
    speed: f64,
    dt: f64,
    steps: usize,
    seed: u64,
    modes: &modal::Modes,
) -> Result<(String, TurbulenceSummary, Vec<f64>), Error> {
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    let first = hz(modes
        .omega_rad_s
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min));
    let highest = hz(modes.omega_rad_s.iter().copied().fold(0.0, f64::max));
    let band = Band::around_modes(first, highest);
    let mut syn = v.synthesize(speed, dt, steps, seed, band)?;
    let record = std::mem::take(&mut syn.samples);
    let covers = syn.covers(&band);
    // The loop holds each sample over its step (ZOH): the continuous plant sees the sequence's
    // PSD × sinc²(π f h) (the hold's transfer, |sin(x)/x|², x = π f h).
    let sinc2 = |f: f64| {
        let x = std::f64::consts::PI * f * dt;
        if x == 0.0 { 1.0 } else { (x.sin() / x).powi(2) }
    };
    let mut note = format!(
        "{label}: von Kármán turbulence σ = {} m/s, L = {} m, seed {seed}, by spectral synthesis \
         ({} points, the record repeats every {:.1} s): one-sided PSD (per rad/s) within {:.2} % \
         of von Kármán's from {:.4e} to {:.4e} Hz (the required band, 0.01 × the first mode \
         {first:.4} Hz to 10 × the highest retained {highest:.4} Hz, is {:.4e} to {:.4e} Hz); \
         expected variance {:.4} σ² (none above the Nyquist frequency {:.4e} Hz); held over each \
         {dt} s step, the plant sees the PSD × sinc²(π f h) = {:.4} at the highest mode",
        v.sigma_m_s,
        v.length_m,
        syn.points,
        syn.period_s,
        100.0 * syn.psd_error,
        syn.band_hz.0,
        syn.band_hz.1,
        band.low_hz,
        band.high_hz,
        syn.variance_m2_s2 / v.sigma_m_s.powi(2),
        syn.nyquist_hz,
        sinc2(highest),
    );
    if !covers {
        note.push_str(&if band.high_hz > syn.band_hz.1 {
            format!(
                "; the step {dt} s resolves the turbulence only to {:.4e} Hz, below 10 × the highest retained mode (use --dt ≤ {:.3e} s for all of it)",
                syn.band_hz.1,
                // Nyquist 2 % above the band's top: its last line below Nyquist clears it.
                0.49 / band.high_hz
            )
        } else {
            format!(
                "; the synthesis is capped at {} points, whose lines are {:.4e} Hz apart: the PSD is von Kármán's only from {:.4e} Hz, above 0.01 × the first mode",
                syn.points, syn.line_spacing_hz, syn.band_hz.0
            )
        });
    }
    let summary = TurbulenceSummary {
        input: label.to_string(),
        seed,
        required_band: band,
        covers_required_band: covers,
        synthesis: syn,
    };
    Ok((note, summary, record))
}
