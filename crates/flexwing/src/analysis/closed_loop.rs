//! The closed loop of the aeroservoelastic plant and a controller (issue 14): the interconnection
//! by label, continuous or sampled-data, and the closed-loop stability boundary over speed.
//!
//! **Connection.** The controller's inputs are plant outputs and its outputs plant inputs, each
//! matched by [`canonical_label`] of both sides (`flap1_command` is `flap1.command`), so a
//! controller written by python-control or MATLAB on an exported plant connects as is. The
//! sign is the controller's: u = K(y) is applied to the plant as it is (positive feedback in
//! MATLAB's and python-control's `feedback(P, K, +1)`); the LQG compensator of
//! [`crate::control::lqg`] carries its own minus sign. Plant inputs the controller does not
//! drive (the gust) stay inputs of the closed loop.
//!
//! **Equations.** Plant ẋ = Ax + B_u u + B_w w, y_k = C_y x + D_yu u + D_yw w (the controller's
//! measurements), all outputs y = Cx + D_u u + D_w w; controller ẋ_k = A_k x_k + B_k y_k,
//! u = C_k x_k + D_k y_k. The algebraic loop u = C_k x_k + D_k(C_y x + D_yu u + D_yw w) is
//! solved with F = (I − D_k D_yu)⁻¹ (refused when singular: the loop is ill-posed):
//! u = G_x x + G_k x_k + G_w w with G_x = F D_k C_y, G_k = F C_k, G_w = F D_k D_yw, and
//!
//! ```text
//! A_cl = [A + B_u G_x,           B_u G_k           ]   B_cl = [B_w + B_u G_w          ]
//!        [B_k (C_y + D_yu G_x),  A_k + B_k D_yu G_k]          [B_k (D_yw + D_yu G_w)  ]
//! C_cl = [C + D_u G_x, D_u G_k],  D_cl = D_w + D_u G_w
//! ```
//!
//! (Zhou, Doyle & Glover 1996, § 5.1, the well-posed feedback interconnection.)
//!
//! **Sampled data.** A discrete controller (dt > 0) closes the loop on the plant discretized by
//! zero-order hold at its dt ([`crate::time::discretize`]): the same equations in x[k+1]. Its
//! poles z are compared with the unit circle; the rate σ = ln|z|/dt (1/s) and the frequency
//! arg z/(2π dt) (Hz) put them on the continuous loop's scale. A discrete plant must have the
//! controller's dt.
//!
//! **Boundary.** At each speed the loop's growth rate max Re λ (or max ln|z|/dt) is computed;
//! each sign change between neighbouring speeds is refined by bisection to `tolerance_m_s`. An
//! onset on an oscillatory pole (|Im λ| > 10⁻⁶|λ|) is closed-loop flutter, on a real pole
//! divergence. A pole counts as unstable when its rate exceeds [`MARGINAL_RATE`] times its own
//! scale max(|λ|, ω₁) (ω₁ the lowest structural frequency; a sampled pole also above the
//! round-off of ln|z|/dt): a marginally stable pole's round-off is not an onset, and a fast pole
//! that does not couple changes nothing (`analysis/stability.rs`).

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, c64};

use super::Air;
pub(super) use super::loop_plants::{LoopPlants, channels};
use crate::assembly::assemble;
use crate::assembly::channels::canonical_label;
use crate::error::{Error, InputError};
use crate::model::Model;
use crate::statespace::StateSpace;
use crate::time::{Hold, discretize};

pub use super::stability::MARGINAL_RATE;
use super::stability::{RateScale, to_s_plane};

/// The closed loop of a plant and a controller.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// States: the plant's, then `controller.<state>`; inputs: the plant inputs the controller
    /// does not drive; outputs: every plant output. Continuous, or discrete at the
    /// controller's dt.
    pub system: StateSpace,
    /// Eigenvalues of the closed-loop A (z for a sampled-data loop).
    pub poles: Vec<c64>,
}

impl ClosedLoop {
    /// The poles as continuous-time equivalents: λ, or ln(z)/dt for a sampled-data loop.
    pub fn poles_s(&self) -> Vec<c64> {
        to_s_plane(&self.poles, self.system.dt)
    }
}

pub(super) fn controller_error(field: &str, message: String) -> Error {
    InputError::new(field, message)
        .hint("name the controller's inputs after plant outputs and its outputs after plant inputs (flexwing's labels, '.' or '_')")
        .into()
}

/// Positions of `wanted` (by canonical label) in `labels`; an unknown or repeated label is an
/// input error on `field` naming it.
fn match_labels(
    labels: &[String],
    wanted: &[String],
    field: &str,
    side: &str,
) -> Result<Vec<usize>, Error> {
    let canon: Vec<String> = labels.iter().map(|l| canonical_label(l)).collect();
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for w in wanted {
        let c = canonical_label(w);
        if seen.contains(&c) {
            return Err(controller_error(field, format!("`{w}` appears twice")));
        }
        let Some(i) = canon.iter().position(|l| *l == c) else {
            return Err(controller_error(
                field,
                format!("`{w}` is not {side} ({})", labels.join(", ")),
            ));
        };
        seen.push(c);
        out.push(i);
    }
    Ok(out)
}

/// How a controller meets a plant: the plant outputs it reads (`iy`, by `canonical_label`), the
/// plant inputs it drives (`iu`), and the plant at the controller's sampling (discretized by ZOH
/// for a discrete controller) — one statement for the closed loop and its margins.
pub(super) struct Connection {
    pub(super) iy: Vec<usize>,
    pub(super) iu: Vec<usize>,
    pub(super) plant: StateSpace,
}

pub(super) fn connect(plant: &StateSpace, k: &StateSpace) -> Result<Connection, Error> {
    let iy = match_labels(
        &plant.outputs,
        &k.inputs,
        "controller.inputs",
        "a plant output",
    )?;
    let iu = match_labels(
        &plant.inputs,
        &k.outputs,
        "controller.outputs",
        "a plant input",
    )?;
    let p = if k.dt > 0.0 {
        if plant.dt == 0.0 {
            discretize(plant, k.dt, Hold::Zoh)?
        } else if (plant.dt - k.dt).abs() <= 1e-12 * k.dt {
            plant.clone()
        } else {
            return Err(InputError::new(
                "controller.dt",
                format!(
                    "the controller samples at {} s, the plant at {} s",
                    k.dt, plant.dt
                ),
            )
            .hint("give a continuous plant (it is discretized at the controller's rate)")
            .into());
        }
    } else if plant.dt > 0.0 {
        return Err(InputError::new(
            "controller.dt",
            format!(
                "a continuous controller and a plant sampled at {} s",
                plant.dt
            ),
        )
        .into());
    } else {
        plant.clone()
    };
    Ok(Connection { iy, iu, plant: p })
}

/// The controller's matrices and labels agree in shape.
fn check_shapes(k: &StateSpace) -> Result<(), Error> {
    let nk = k.a.nrows();
    let (mk, pk) = (k.c.nrows(), k.b.ncols());
    if k.a.ncols() != nk
        || k.b.nrows() != nk
        || k.c.ncols() != nk
        || k.d.nrows() != mk
        || k.d.ncols() != pk
        || k.inputs.len() != pk
        || k.outputs.len() != mk
    {
        return Err(InputError::new(
            "controller",
            format!(
                "inconsistent shapes: A {}×{}, B {}×{}, C {}×{}, D {}×{}, {} inputs, {} outputs",
                k.a.nrows(),
                k.a.ncols(),
                k.b.nrows(),
                k.b.ncols(),
                k.c.nrows(),
                k.c.ncols(),
                k.d.nrows(),
                k.d.ncols(),
                k.inputs.len(),
                k.outputs.len()
            ),
        )
        .into());
    }
    Ok(())
}

/// The interconnection's pieces (module doc): the connected plant's partitions by the
/// controller's channels and the loop gains G_x = F D_k C_y, G_k = F C_k.
struct LoopGains {
    plant: StateSpace,
    n: usize,
    iw: Vec<usize>,
    bu: Mat<f64>,
    bw: Mat<f64>,
    cy: Mat<f64>,
    dyu: Mat<f64>,
    dyw: Mat<f64>,
    du: Mat<f64>,
    dw: Mat<f64>,
    f: Mat<f64>,
    gx: Mat<f64>,
    gk: Mat<f64>,
}

impl LoopGains {
    fn new(plant: &StateSpace, k: &StateSpace) -> Result<LoopGains, Error> {
        check_shapes(k)?;
        let mk = k.c.nrows();
        let Connection { iy, iu, plant: p } = connect(plant, k)?;
        let n = p.a.nrows();
        let iw: Vec<usize> = (0..p.inputs.len()).filter(|j| !iu.contains(j)).collect();
        let cols =
            |m: &Mat<f64>, idx: &[usize]| Mat::from_fn(m.nrows(), idx.len(), |i, j| m[(i, idx[j])]);
        let rows =
            |m: &Mat<f64>, idx: &[usize]| Mat::from_fn(idx.len(), m.ncols(), |i, j| m[(idx[i], j)]);
        let (bu, bw) = (cols(&p.b, &iu), cols(&p.b, &iw));
        let cy = rows(&p.c, &iy);
        let dy = rows(&p.d, &iy);
        let (dyu, dyw) = (cols(&dy, &iu), cols(&dy, &iw));
        let (du, dw) = (cols(&p.d, &iu), cols(&p.d, &iw));
        // F = (I − D_k D_yu)⁻¹.
        let f = if mk == 0 {
            Mat::zeros(0, 0)
        } else {
            let i_m = Mat::<f64>::identity(mk, mk) - &k.d * &dyu;
            let lu = i_m.full_piv_lu();
            let f = lu.inverse();
            let cond = i_m.norm_l2() * f.norm_l2();
            if !(cond.is_finite() && cond < 1e12) {
                return Err(Error::Singular {
                    stage: "closed loop".into(),
                    detail: format!(
                        "I − D_k D_yu is singular (condition {cond:.3e}): the feedthrough loop is ill-posed"
                    ),
                });
            }
            f
        };
        let gx = &f * &k.d * &cy;
        let gk = &f * &k.c;
        Ok(LoopGains {
            plant: p,
            n,
            iw,
            bu,
            bw,
            cy,
            dyu,
            dyw,
            du,
            dw,
            f,
            gx,
            gk,
        })
    }

    /// A_cl of the module doc.
    fn closed_a(&self, k: &StateSpace) -> Mat<f64> {
        let (n, nk) = (self.n, k.a.nrows());
        let a11 = &self.plant.a + &self.bu * &self.gx;
        let a12 = &self.bu * &self.gk;
        let a21 = &k.b * (&self.cy + &self.dyu * &self.gx);
        let a22 = &k.a + &k.b * &self.dyu * &self.gk;
        Mat::from_fn(n + nk, n + nk, |i, j| match (i < n, j < n) {
            (true, true) => a11[(i, j)],
            (true, false) => a12[(i, j - n)],
            (false, true) => a21[(i - n, j)],
            (false, false) => a22[(i - n, j - n)],
        })
    }
}

/// The closed loop's poles only, as continuous-time equivalents ([`ClosedLoop::poles_s`]):
/// A_cl without B, C, D, for the sweeps; the checks and errors of [`close_loop`].
pub(super) fn closed_loop_poles_s(plant: &StateSpace, k: &StateSpace) -> Result<Vec<c64>, Error> {
    let g = LoopGains::new(plant, k)?;
    let poles = crate::control::lq::eigenvalues(&g.closed_a(k), "the closed-loop A")?;
    Ok(to_s_plane(&poles, g.plant.dt))
}

/// The closed loop of `plant` and `controller` (module doc). Errors: labels
/// ([`Error::Input`] `controller.inputs` / `controller.outputs`, naming the label), shapes,
/// a discrete plant of another dt ([`Error::Input`] `controller.dt`), an ill-posed loop
/// ([`Error::Singular`]), the discretization's errors.
pub fn close_loop(plant: &StateSpace, controller: &StateSpace) -> Result<ClosedLoop, Error> {
    let k = controller;
    let nk = k.a.nrows();
    let g = LoopGains::new(plant, k)?;
    let (p, n, nt) = (&g.plant, g.n, g.n + nk);
    let a = g.closed_a(k);
    let (bu, bw, dyu, dyw) = (&g.bu, &g.bw, &g.dyu, &g.dyw);
    let (du, dw, gx, gk) = (&g.du, &g.dw, &g.gx, &g.gk);
    let iw = &g.iw;
    let gw = &g.f * &k.d * dyw;
    let b1 = bw + bu * &gw;
    let b2 = &k.b * (dyw + dyu * &gw);
    let b = Mat::from_fn(nt, iw.len(), |i, j| {
        if i < n { b1[(i, j)] } else { b2[(i - n, j)] }
    });
    let c1 = &p.c + du * gx;
    let c2 = du * gk;
    let c = Mat::from_fn(p.c.nrows(), nt, |i, j| {
        if j < n { c1[(i, j)] } else { c2[(i, j - n)] }
    });
    let d = dw + du * &gw;
    let poles = crate::control::lq::eigenvalues(&a, "the closed-loop A")?;
    let mut states = p.states.clone();
    states.extend(k.states.iter().map(|s| format!("controller.{s}")));
    Ok(ClosedLoop {
        system: StateSpace {
            a,
            b,
            c,
            d,
            dt: p.dt,
            states,
            inputs: iw.iter().map(|&j| p.inputs[j].clone()).collect(),
            outputs: p.outputs.clone(),
        },
        poles,
    })
}

pub use super::margins::{Margins, loop_margins};

pub(super) fn response_at(sys: &StateSpace, w: f64) -> Result<Mat<c64>, Error> {
    use faer::linalg::solvers::Solve;
    let n = sys.a.nrows();
    // s = iω, or z = e^{iωdt} for a discrete system.
    let s = if sys.dt > 0.0 {
        c64::new((w * sys.dt).cos(), (w * sys.dt).sin())
    } else {
        c64::new(0.0, w)
    };
    let m = Mat::<c64>::from_fn(n, n, |i, j| {
        let a = c64::new(-sys.a[(i, j)], 0.0);
        if i == j { a + s } else { a }
    });
    let b = Mat::<c64>::from_fn(n, sys.b.ncols(), |i, j| c64::new(sys.b[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&b);
    let c = Mat::<c64>::from_fn(sys.c.nrows(), n, |i, j| c64::new(sys.c[(i, j)], 0.0));
    let mut h = &c * &x;
    for i in 0..h.nrows() {
        for j in 0..h.ncols() {
            h[(i, j)] += c64::new(sys.d[(i, j)], 0.0);
        }
    }
    if !(0..h.ncols())
        .all(|j| (0..h.nrows()).all(|i| h[(i, j)].re.is_finite() && h[(i, j)].im.is_finite()))
    {
        return Err(Error::Singular {
            stage: "loop margins".into(),
            detail: format!("a pole on the frequency grid at ω = {w} rad/s"),
        });
    }
    Ok(h)
}

/// What [`closed_loop_flutter`] sweeps.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClosedLoopOptions {
    /// Speeds (m/s), ascending, at least 2; `None`: the case's `[aero]` sweep.
    pub speeds_m_s: Option<Vec<f64>>,
    /// Air density; `None`: the case's.
    pub air: Option<Air>,
    /// Modes of the plant's structural basis; `None`: [`super::DEFAULT_MODES`].
    pub modes: Option<usize>,
    /// Bisection tolerance (m/s) of the crossings.
    pub tolerance_m_s: f64,
}

impl Default for ClosedLoopOptions {
    fn default() -> Self {
        ClosedLoopOptions {
            speeds_m_s: None,
            air: None,
            modes: None,
            tolerance_m_s: super::FLUTTER_TOLERANCE_M_S,
        }
    }
}

/// A change of closed-loop stability between two speeds of the sweep, refined.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// `flutter` (an oscillatory pole) or `divergence` (a real pole).
    pub kind: &'static str,
    /// `onset` (stable below, unstable above) or `restabilisation`.
    pub direction: &'static str,
    pub speed_m_s: f64,
    /// |Im λ|/2π of the critical pole (Hz); 0 for divergence.
    pub frequency_hz: f64,
}

/// The closed-loop stability boundary over speed.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ClosedLoopFlutter {
    pub density_kg_m3: f64,
    /// The controller's sample time (s); 0: continuous loop.
    pub dt: f64,
    pub controller_inputs: Vec<String>,
    pub controller_outputs: Vec<String>,
    pub controller_states: usize,
    pub speeds_m_s: Vec<f64>,
    /// max Re λ (or max ln|z|/dt) of the loop at each speed (1/s).
    pub growth_rate_1_s: Vec<f64>,
    /// The loop's poles at each speed as continuous-time equivalents (λ, or ln(z)/dt), [re, im].
    #[serde(serialize_with = "poles_json")]
    pub poles: Vec<Vec<c64>>,
    pub crossings: Vec<Crossing>,
    /// The closed loop's structural branches over speed (its V-g and V-f), their flutter points
    /// and findings, followed as the open loop's state-space sweep follows them
    /// ([`crate::aero::ase::pole_sweep_of`]): the same form as the open loop's `sweep`.
    /// Compensator, servo and lag poles are on no branch by construction only as far as the
    /// one-to-one nearest-pole assignment keeps them off; one that goes unstable is a finding.
    /// JSON: `{flutter, status, findings, branches}` as the open loop's document has them; its
    /// `status` is the branches' — the loop's status of record is [`Self::status`].
    #[serde(serialize_with = "sweep_json")]
    pub sweep: crate::aero::FlutterSweep,
    /// The lowest closed-loop flutter onset (m/s), if any within the sweep.
    pub flutter_speed_m_s: Option<f64>,
    pub flutter_frequency_hz: Option<f64>,
    /// The lowest closed-loop divergence onset (m/s), if any within the sweep.
    pub divergence_speed_m_s: Option<f64>,
    /// `stable` (everywhere in the sweep), `unstable` (an onset within it) or
    /// `unstable_at_lowest` (the loop is unstable at the lowest speed: no boundary found).
    pub status: &'static str,
    pub warnings: Vec<String>,
}

fn poles_json<S: serde::Serializer>(poles: &[Vec<c64>], s: S) -> Result<S::Ok, S::Error> {
    let v: Vec<Vec<[f64; 2]>> = poles
        .iter()
        .map(|p| p.iter().map(|z| [z.re, z.im]).collect())
        .collect();
    serde::Serialize::serialize(&v, s)
}

fn sweep_json<S: serde::Serializer>(
    sweep: &crate::aero::FlutterSweep,
    s: S,
) -> Result<S::Ok, S::Error> {
    use super::flutter::{BranchJson, FlutterMethod};
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(4))?;
    m.serialize_entry("flutter", &sweep.points)?;
    m.serialize_entry("status", sweep.status())?;
    m.serialize_entry("findings", &sweep.findings)?;
    let branches: Vec<BranchJson<'_>> = sweep
        .branches
        .iter()
        .map(|b| BranchJson(b, FlutterMethod::Statespace))
        .collect();
    m.serialize_entry("branches", &branches)?;
    m.end()
}

/// Every sign change of the growth rate between neighbouring speeds, bisected to `tol` (m/s)
/// and classed flutter (an oscillatory critical pole) or divergence.
fn growth_crossings(
    at: &(dyn Fn(f64) -> Result<Vec<c64>, Error> + Sync),
    scale: &RateScale,
    speeds: &[f64],
    rates: &[(f64, c64)],
    tol: f64,
) -> Result<Vec<Crossing>, Error> {
    let mut crossings = Vec::new();
    for i in 1..speeds.len() {
        let (r0, r1) = (rates[i - 1].0, rates[i].0);
        if (r0 > 0.0) == (r1 > 0.0) {
            continue;
        }
        // Bisection on the sign of the rate.
        let (mut lo, mut hi) = (speeds[i - 1], speeds[i]);
        let up = r1 > 0.0;
        let mut crit = if up { rates[i].1 } else { rates[i - 1].1 };
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            let (r, cp) = scale.growth(&at(mid)?);
            if (r > 0.0) == up {
                hi = mid;
                crit = cp;
            } else {
                lo = mid;
            }
        }
        let oscillatory = crit.im.abs() > 1e-6 * crit.norm();
        crossings.push(Crossing {
            kind: if oscillatory { "flutter" } else { "divergence" },
            direction: if up { "onset" } else { "restabilisation" },
            speed_m_s: 0.5 * (lo + hi),
            frequency_hz: if oscillatory {
                crit.im.abs() / (2.0 * std::f64::consts::PI)
            } else {
                0.0
            },
        });
    }
    Ok(crossings)
}

/// The closed-loop flutter and divergence speeds of `model` with `controller` over the speed
/// sweep (module doc). The plant at each speed has exactly the controller's channels (its
/// outputs as plant inputs, its inputs as plant outputs, by canonical label).
///
/// Errors: as [`close_loop`]; a controller label that is no plant channel ([`Error::Input`]
/// `controller.inputs`/`controller.outputs` naming it); the plant's errors (a DLM case, modes,
/// speeds as `speeds_m_s`).
pub fn closed_loop_flutter(
    model: &Model,
    controller: &StateSpace,
    options: &ClosedLoopOptions,
) -> Result<ClosedLoopFlutter, Error> {
    use rayon::prelude::*;
    let tol = options.tolerance_m_s;
    if !(tol > 0.0 && tol.is_finite()) {
        return Err(InputError::new("tolerance_m_s", format!("must be > 0 m/s, got {tol}")).into());
    }
    let plants = LoopPlants::new(model, controller, options)?;
    let (speeds, rho) = (plants.speeds.clone(), plants.rho);
    let at =
        |u: f64| -> Result<Vec<c64>, Error> { closed_loop_poles_s(&plants.at(u)?, controller) };
    let poles: Vec<Vec<c64>> = speeds
        .par_iter()
        .map(|&u| at(u))
        .collect::<Result<_, _>>()?;
    // Rates on each pole's own scale, slow poles on the wing's lowest elastic mode's (a soft
    // root spring's rigid-like mode is no scale: its ω is as small as the spring is soft).
    let scale = RateScale {
        omega_ref_rad_s: plants.modes.reference_omega_rad_s(),
        dt: controller.dt,
    };
    let rates: Vec<(f64, c64)> = poles.iter().map(|p| scale.growth(p)).collect();
    // The structural branches through the loop's poles (its V-g), from the poles just computed,
    // followed while the growth rate's crossings are bisected (independent: one each core).
    let branch_poles = |u: f64, r: f64| -> Result<Vec<c64>, Error> {
        closed_loop_poles_s(&plants.at_density(u, r)?, controller)
    };
    let (sweep, crossings) = rayon::join(
        || {
            crate::aero::ase::pole_sweep_of(
                poles.clone(),
                &branch_poles,
                &plants.modes,
                &plants.flap_branches,
                plants.b_ref_m,
                rho,
                &speeds,
                tol,
            )
            .map(|s| s.flutter())
        },
        || growth_crossings(&at, &scale, &speeds, &rates, tol),
    );
    let crossings = crossings?;
    let mut warnings = plants.warnings.clone();
    // The branches are a view of the loop, the growth rate is its boundary of record: a branch
    // sweep that fails (a trial point of its start path or re-tracking) leaves the boundary
    // standing and says so.
    let sweep = sweep.unwrap_or_else(|e| {
        warnings.push(format!(
            "the closed-loop branches (V-g) could not be followed: {e}; the boundary above is the growth rate's"
        ));
        crate::aero::FlutterSweep {
            branches: Vec::new(),
            points: Vec::new(),
            findings: Vec::new(),
            range_m_s: (speeds[0], speeds[speeds.len() - 1]),
        }
    });
    // A sampled-data loop's poles ln(z)/dt alias above the Nyquist frequency: branches of modes
    // there do not follow their modes. And its rates are resolved to the round-off of ln|z|/dt
    // only: coarser than 10⁻⁴ of the wing's lowest frequency, the onset speed carries it.
    if controller.dt > 0.0 {
        let floor = scale.threshold(c64::new(0.0, 0.0));
        if floor > 1e-4 * scale.omega_ref_rad_s {
            warnings.push(format!(
                "the sample time {:e} s resolves the loop's growth rates only to ±{floor:.2e} 1/s (the round-off of ln|z|/dt, |z| − 1 ~ σ·dt): the onset speed carries that rate over the rate's slope",
                controller.dt
            ));
        }
        let nyquist = std::f64::consts::PI / controller.dt;
        let above = plants
            .modes
            .omega_rad_s
            .iter()
            .filter(|&&w| w >= nyquist)
            .count();
        if above > 0 {
            warnings.push(format!(
                "{above} structural mode(s) lie above the controller's Nyquist frequency π/dt = {nyquist:.1} rad/s: their closed-loop branches alias (ln z/dt folds them) and are not reliable"
            ));
        }
    }
    let first = |kind: &str| {
        crossings
            .iter()
            .find(|c| c.kind == kind && c.direction == "onset")
    };
    let unstable_low = rates[0].0 > 0.0;
    if unstable_low {
        warnings.push(format!(
            "the closed loop is unstable at the lowest speed {} m/s (rate {:.4e} 1/s): no stability boundary within the sweep",
            speeds[0], rates[0].0
        ));
    }
    // The boundary (growth rate of every pole) and the branches must tell the same story: an
    // onset that no branch point shows and no branch finding brackets is said so here.
    if let Some(c) = crossings
        .iter()
        .find(|c| c.kind == "flutter" && c.direction == "onset")
    {
        let u = c.speed_m_s;
        let near = sweep
            .points
            .iter()
            .any(|p| (p.speed_m_s - u).abs() <= (10.0 * tol).max(1e-3 * u));
        let bracketed = sweep.findings.iter().any(|f| match f {
            crate::aero::Finding::Unresolved {
                stable_m_s,
                unstable_m_s,
                ..
            } => stable_m_s.min(*unstable_m_s) <= u && u <= stable_m_s.max(*unstable_m_s),
            _ => false,
        });
        if !near && !bracketed {
            warnings.push(format!(
                "the closed-loop flutter onset at {u:.2} m/s ({:.3} Hz) is not resolved on a structural branch of the closed-loop V-g (a compensator, servo or aerodynamic-lag pole, or a branch the tracking lost): the root locus shows every pole",
                c.frequency_hz
            ));
        }
    }
    // And the other way: a branch flutter point must lie on an unstable stretch of the rate.
    for p in &sweep.points {
        let u = p.speed_m_s;
        let on_onset = crossings
            .iter()
            .any(|c| (c.speed_m_s - u).abs() <= (10.0 * tol).max(1e-3 * u));
        let unstable_there = speeds
            .iter()
            .zip(&rates)
            .any(|(&v, r)| v > u && r.0 > 0.0 && v - u <= 0.1 * u);
        if !on_onset && !unstable_there {
            warnings.push(format!(
                "the closed-loop branch {} ({}) flutters at {u:.2} m/s, but the growth rate of the loop's poles shows no instability there: the boundary and the V-g disagree",
                p.branch + 1,
                p.label
            ));
        }
    }
    let status = if unstable_low {
        "unstable_at_lowest"
    } else if rates.iter().all(|r| r.0 <= 0.0) {
        "stable"
    } else {
        "unstable"
    };
    Ok(ClosedLoopFlutter {
        density_kg_m3: rho,
        dt: controller.dt,
        controller_inputs: controller.inputs.clone(),
        controller_outputs: controller.outputs.clone(),
        controller_states: controller.n_states(),
        growth_rate_1_s: rates.iter().map(|r| r.0).collect(),
        speeds_m_s: speeds,
        poles,
        flutter_speed_m_s: first("flutter").map(|c| c.speed_m_s),
        flutter_frequency_hz: first("flutter").map(|c| c.frequency_hz),
        divergence_speed_m_s: first("divergence").map(|c| c.speed_m_s),
        crossings,
        sweep,
        status,
        warnings,
    })
}

/// Checks that every channel of `controller` is a channel of `model`'s plant (its outputs plant
/// inputs, its inputs plant outputs): the fast check a front end runs before the sweep.
pub fn check_controller(model: &Model, controller: &StateSpace) -> Result<(), Error> {
    channels(model, &assemble(model), controller).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sys(
        a: &[&[f64]],
        b: &[&[f64]],
        c: &[&[f64]],
        d: &[&[f64]],
        i: &[&str],
        o: &[&str],
    ) -> StateSpace {
        let m = |r: &[&[f64]], nr: usize, nc: usize| Mat::from_fn(nr, nc, |i, j| r[i][j]);
        let n = a.len();
        StateSpace {
            a: m(a, n, n),
            b: m(b, n, i.len()),
            c: m(c, o.len(), n),
            d: m(d, o.len(), i.len()),
            dt: 0.0,
            states: (0..n).map(|k| format!("x{k}")).collect(),
            inputs: i.iter().map(|s| s.to_string()).collect(),
            outputs: o.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// A scalar loop by hand: plant ẋ = x + u + w, y = x (+ 0.5u feedthrough); controller a
    /// static gain u = −3y: x' = x + u, u = −3(x + 0.5u) → u = −3x/2.5 → λ = 1 − 1.2 = −0.2.
    #[test]
    fn scalar_loop_with_feedthrough() {
        let p = sys(
            &[&[1.0]],
            &[&[1.0, 1.0]],
            &[&[1.0]],
            &[&[0.5, 0.0]],
            &["flap1.command", "gust"],
            &["tip.phi"],
        );
        let k = StateSpace {
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, 1),
            c: Mat::zeros(1, 0),
            d: Mat::from_fn(1, 1, |_, _| -3.0),
            dt: 0.0,
            states: vec![],
            inputs: vec!["tip_phi".into()],
            outputs: vec!["flap1_command".into()],
        };
        let cl = close_loop(&p, &k).unwrap();
        assert_eq!(cl.poles.len(), 1);
        assert!((cl.poles[0].re + 0.2).abs() < 1e-14, "{:?}", cl.poles);
        assert_eq!(cl.system.inputs, ["gust"]);
        // Missing labels are named.
        let mut bad = k.clone();
        bad.inputs = vec!["tip.theta".into()];
        let e = close_loop(&p, &bad).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "controller.inputs" && ie.message.contains("tip.theta")),
            "{e}"
        );
        let mut bad = k.clone();
        bad.outputs = vec!["flap2.command".into()];
        let e = close_loop(&p, &bad).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "controller.outputs"),
            "{e}"
        );
        // D_k D_yu = 1: ill-posed.
        let mut k2 = k.clone();
        k2.d[(0, 0)] = 2.0;
        assert!(matches!(
            close_loop(&p, &k2).unwrap_err(),
            Error::Singular { .. }
        ));
    }
}
