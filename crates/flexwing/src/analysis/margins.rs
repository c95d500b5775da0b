//! Stability margins of the loop broken at the actuator input (issue 14): at one speed
//! ([`loop_margins`]) and over a speed sweep ([`margins_over_speeds`]).
//!
//! **Loop.** Broken at the plant inputs the controller drives (the flap commands), in the
//! negative-feedback convention L(s) = −K(s) P_yu(s) (K the controller as it is connected,
//! u = K y, P_yu the plant from those inputs to the controller's measurements), so the closed
//! loop's return difference is I + L. For a sampled-data loop s = iω is z = e^{iωdt} and P_yu is
//! the plant sampled by ZOH ([`super::closed_loop::close_loop`]'s connection).
//!
//! **Classical margins read from the Nyquist criterion.** With a gain k on the loop, the closed
//! loop has Z = N + P poles in the right half plane, P the open-loop (plant and controller)
//! unstable poles and N the clockwise encirclements of −1/k by the Nyquist curve L(iω)
//! (Nyquist 1932; Skogestad & Postlethwaite 2005, § 2.4.3 and Theorem 4.9). N changes only
//! when −1/k crosses the curve, i.e. where L(iω) is real and negative (ω ∈ [0, ∞), both halves
//! of the curve cross at the same points). So a loop verified stable at k = 1 (Z = 0, by its
//! poles) stays stable for k between the nearest crossing gains below and above 1:
//!
//! - **upper gain margin** GM⁺ = min{1/|L(iω_p)| > 1} (dB > 0): the gain *increase* that
//!   destabilises;
//! - **lower gain margin** GM⁻ = max{1/|L(iω_p)| < 1} (dB < 0): the gain *reduction* that
//!   destabilises. An open-loop unstable loop (P > 0) always has one: at k → 0 the closed loop
//!   is the open loop, Z = P;
//! - **phase margin**: N changes with a phase perturbation e^{−iφ} only where |L| = 1, so
//!   PM = min over the gain crossovers ω_c of |φ_c|, φ_c = (arg L(iω_c) mod 360°) − 180°
//!   (python-control's signed convention, each crossover listed with its sign).
//!
//! For an open-loop unstable plant a negative signed φ_c or a crossing gain below 1 does *not*
//! mean instability (the classical reading assumes P = 0); only the intervals above do, and
//! only once the nominal loop's stability is checked by its poles. A loop unstable at k = 1 has
//! no margins: they are `None`, with a warning.
//!
//! **Disk margins** (Blight, Dailey & Gangsaas 1994; Seiler, Packard & Gahinet 2020). The
//! balanced (skew σ = 0) disk margin α = 1/max_ω σ̄(S − I/2), S = (I + L)⁻¹: the loop stays
//! stable for every simultaneous gain and phase change f ∈ D(α) = {(1 + δ/2)/(1 − δ/2), |δ| < α},
//! hence the disk gain margin ±20 log₁₀((2 + α)/(2 − α)) dB and the disk phase margin
//! ±2 atan(α/2). For one command α = min_ω 2|1 + L|/|1 − L| (python-control's `disk_margins`
//! with `skew = 0`); for several, the unstructured σ̄ (one full complex block: conservative
//! against python-control's diagonal, loop-at-a-time bound from SLICOT AB13MD). Skew σ = +1 is
//! the return difference: min_ω σ_min(I + L) = 1/‖S‖∞, also reported. Both rest on the small
//! gain theorem around the *closed* loop, so they hold for open-loop unstable plants.
//!
//! **Numerics.** L is evaluated exactly (a complex LU per frequency) on [`margin_grid`]; each
//! sign change of Im L or |L| − 1 between neighbouring points is bisected to round-off
//! (≤ 2 ulp of ω), each local minimum of α(ω) and σ_min(ω) within 10 % of the grid's smallest
//! refined by golden section. ω = 0 (and ω = π/dt for a sampled loop), where L is real, are
//! checked as crossings themselves. What the grid cannot see: two crossings between the same
//! neighbouring points, crossings below 10⁻² rad/s (other than ω = 0) or above the grid's top.

use faer::{Mat, c64};

use super::closed_loop::{
    ClosedLoopOptions, Connection, LoopPlants, close_loop, connect, response_at,
};
use super::stability::{RateScale, to_s_plane};
use crate::error::{Error, InputError};
use crate::model::Model;
use crate::statespace::StateSpace;

/// Log-spaced points of [`margin_grid`].
pub const GRID_POINTS: usize = 2000;

/// A point where L(iω) crosses the negative real axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PhaseCrossover {
    pub frequency_hz: f64,
    /// 20 log₁₀(1/|L|): the gain change (dB) that puts a closed-loop pole on the axis here.
    pub gain_db: f64,
}

/// A point where |L(iω)| = 1.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GainCrossover {
    pub frequency_hz: f64,
    /// (arg L mod 360°) − 180°, python-control's signed phase margin at this crossover.
    pub phase_deg: f64,
}

/// Stability margins of the loop broken at the commands (module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Margins {
    /// The nominal closed loop (k = 1) is stable, by its poles. `false`: every margin is `None`.
    pub closed_loop_stable: bool,
    /// P of the Nyquist criterion: unstable poles of the plant and of the controller (Re λ, or
    /// ln|z|/dt, above [`super::closed_loop::MARGINAL_RATE`] of the pole's own scale).
    pub open_loop_unstable_poles: usize,
    /// One command only: GM⁺ (dB > 0), the gain increase that destabilises; `None`: none on
    /// the grid (or several commands, or an unstable loop).
    pub gain_margin_db_upper: Option<f64>,
    pub gain_margin_upper_frequency_hz: Option<f64>,
    /// One command only: GM⁻ (dB < 0), the gain reduction that destabilises.
    pub gain_margin_db_lower: Option<f64>,
    pub gain_margin_lower_frequency_hz: Option<f64>,
    /// The one of GM⁺, GM⁻ of smaller magnitude (python-control's `stability_margins` gm).
    pub gain_margin_db: Option<f64>,
    pub gain_margin_frequency_hz: Option<f64>,
    /// One command only: min |φ_c| over the gain crossovers (degrees).
    pub phase_margin_deg: Option<f64>,
    pub phase_margin_frequency_hz: Option<f64>,
    /// The balanced (skew 0) disk margin α = 1/max σ̄(S − I/2).
    pub disk_margin: Option<f64>,
    pub disk_margin_frequency_hz: Option<f64>,
    /// ±20 log₁₀((2 + α)/(2 − α)) dB; `None` for α ≥ 2 (unbounded) or an unstable loop.
    pub disk_gain_margin_db: Option<f64>,
    /// ±2 atan(α/2) in degrees.
    pub disk_phase_margin_deg: Option<f64>,
    /// min σ_min(I + L(iω)) = 1/‖S‖∞ (skew +1): the return difference's distance from
    /// singularity (1 without feedback).
    pub min_singular_value: f64,
    pub min_singular_value_frequency_hz: f64,
    /// Every negative-real-axis crossing found (one command only), by frequency.
    pub phase_crossovers: Vec<PhaseCrossover>,
    /// Every |L| = 1 crossing found (one command only), by frequency.
    pub gain_crossovers: Vec<GainCrossover>,
    pub warnings: Vec<String>,
}

/// The margins' grid: [`GRID_POINTS`] log-spaced frequencies from 10⁻² rad/s to 10 × the
/// largest |λ| of `poles` (below 0.999 π/dt for a sampled loop), with every pole's Im λ > 0
/// added (the lightly damped peaks), sorted.
pub fn margin_grid(poles: &[c64], dt: f64) -> Vec<f64> {
    crate::control::design::pole_grid(poles, dt, GRID_POINTS)
}

/// The loop L(iω) = −K P_yu of a connection.
struct Loop<'a> {
    k: &'a StateSpace,
    sub: StateSpace,
    m: usize,
}

impl Loop<'_> {
    fn at(&self, w: f64) -> Result<Mat<c64>, Error> {
        Ok(-(&response_at(self.k, w)? * &response_at(&self.sub, w)?))
    }
    /// L of one command.
    fn siso(&self, w: f64) -> Result<c64, Error> {
        Ok(self.at(w)?[(0, 0)])
    }
    /// (α(ω), σ_min(I + L(iω))).
    fn disks(&self, w: f64) -> Result<(f64, f64), Error> {
        self.disks_of(&self.at(w)?)
    }
    /// (α, σ_min(I + L)) of L at one frequency.
    fn disks_of(&self, l: &Mat<c64>) -> Result<(f64, f64), Error> {
        let one = c64::new(1.0, 0.0);
        if self.m == 1 {
            let l = l[(0, 0)];
            return Ok((2.0 * (one + l).norm() / (one - l).norm(), (one + l).norm()));
        }
        let m = self.m;
        let rd = Mat::<c64>::from_fn(
            m,
            m,
            |i, j| if i == j { l[(i, j)] + one } else { l[(i, j)] },
        );
        let svd = |x: &Mat<c64>, what: &str| {
            x.singular_values().map_err(|_| Error::NoConvergence {
                what: format!("loop margins: SVD of {what}"),
            })
        };
        let sv = svd(&rd, "I + L")?;
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        // S − I/2 = (I + L)⁻¹ − I/2.
        use faer::linalg::solvers::DenseSolveCore;
        let s = rd.full_piv_lu().inverse();
        let st = Mat::<c64>::from_fn(m, m, |i, j| {
            if i == j {
                s[(i, j)] - c64::new(0.5, 0.0)
            } else {
                s[(i, j)]
            }
        });
        let smax = svd(&st, "S − I/2")?.iter().copied().fold(0.0, f64::max);
        Ok((1.0 / smax, smin))
    }
}

/// The root of `f` in [a, b] (f(a), f(b) of opposite signs) by bisection to round-off.
fn bisect(
    f: &dyn Fn(f64) -> Result<f64, Error>,
    (mut a, mut b): (f64, f64),
    mut fa: f64,
) -> Result<f64, Error> {
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if c <= a || c >= b {
            break;
        }
        let fc = f(c)?;
        if fc == 0.0 {
            return Ok(c);
        }
        if (fc > 0.0) == (fa > 0.0) {
            a = c;
            fa = fc;
        } else {
            b = c;
        }
    }
    Ok(0.5 * (a + b))
}

/// The minimum of `f` in [a, b] by golden section, (argmin, min).
fn golden(
    f: &dyn Fn(f64) -> Result<f64, Error>,
    (mut a, mut b): (f64, f64),
) -> Result<(f64, f64), Error> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..200 {
        if b - a <= 1e-13 * b {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d)?;
        }
    }
    Ok(if fc < fd { (c, fc) } else { (d, fd) })
}

/// The global minimum of `values` (sampled on `w`) refined: every local minimum within 10 % of
/// the smallest sample is refined on its neighbours' bracket.
fn refined_min(
    f: &dyn Fn(f64) -> Result<f64, Error>,
    w: &[f64],
    values: &[f64],
) -> Result<(f64, f64), Error> {
    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
    let mut best = (f64::NAN, f64::INFINITY);
    for i in 0..w.len() {
        let v = values[i];
        let left = i == 0 || values[i - 1] >= v;
        let right = i + 1 == w.len() || values[i + 1] >= v;
        if !(left && right && v <= 1.1 * low) {
            continue;
        }
        let (x, fx) = if i == 0 || i + 1 == w.len() {
            (w[i], v)
        } else {
            golden(f, (w[i - 1], w[i + 1]))?
        };
        let (x, fx) = if fx <= v { (x, fx) } else { (w[i], v) };
        if fx < best.1 {
            best = (x, fx);
        }
    }
    Ok(best)
}

fn count_unstable(poles_s: &[c64], scale: &RateScale) -> usize {
    poles_s.iter().filter(|l| scale.unstable(**l)).count()
}

/// The [`Margins`] of `plant` and `controller` on the frequency grid `omega_rad_s` (ascending,
/// positive; for a discrete controller below the Nyquist frequency π/dt), module doc. Errors:
/// as [`close_loop`]; a pole on the grid ([`Error::Singular`]).
pub fn loop_margins(
    plant: &StateSpace,
    controller: &StateSpace,
    omega_rad_s: &[f64],
) -> Result<Margins, Error> {
    if omega_rad_s.is_empty()
        || omega_rad_s.windows(2).any(|w| w[1] <= w[0])
        || omega_rad_s[0] <= 0.0
    {
        return Err(
            InputError::new("omega_rad_s", "an ascending grid of positive frequencies").into(),
        );
    }
    // The connection (labels, sampling) exactly as the closed loop makes it.
    let cl = close_loop(plant, controller)?;
    let k = controller;
    let Connection { iy, iu, plant: p } = connect(plant, k)?;
    let sub = StateSpace {
        a: p.a.clone(),
        b: Mat::from_fn(p.a.nrows(), iu.len(), |i, j| p.b[(i, iu[j])]),
        c: Mat::from_fn(iy.len(), p.a.nrows(), |i, j| p.c[(iy[i], j)]),
        d: Mat::from_fn(iy.len(), iu.len(), |i, j| p.d[(iy[i], iu[j])]),
        ..p.clone()
    };
    let dt = p.dt;
    let m = iu.len();
    let lp = Loop { k, sub, m };
    // Each pole judged on its own scale, the slow ones on the plant's lowest oscillatory pole's.
    let plant_s = to_s_plane(&p.poles()?, dt);
    let scale = RateScale::of_poles(&plant_s, dt);
    let cl_poles = cl.poles_s();
    let stable = !cl_poles.iter().any(|l| scale.unstable(*l));
    let open_unstable =
        count_unstable(&plant_s, &scale) + count_unstable(&to_s_plane(&k.poles()?, dt), &scale);
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut warnings = Vec::new();

    // Disk margin and return difference on the grid, then refined.
    let mut alpha = Vec::with_capacity(omega_rad_s.len());
    let mut sigma = Vec::with_capacity(omega_rad_s.len());
    let mut siso = Vec::new();
    for &w in omega_rad_s {
        let l = lp.at(w)?;
        let (a, s) = lp.disks_of(&l)?;
        alpha.push(a);
        sigma.push(s);
        if m == 1 {
            siso.push(l[(0, 0)]);
        }
    }
    let f_alpha = |w: f64| lp.disks(w).map(|d| d.0);
    let f_sigma = |w: f64| lp.disks(w).map(|d| d.1);
    let (w_alpha, alpha_min) = refined_min(&f_alpha, omega_rad_s, &alpha)?;
    let (w_sigma, sigma_min) = refined_min(&f_sigma, omega_rad_s, &sigma)?;

    let mut phase_crossovers = Vec::new();
    let mut gain_crossovers = Vec::new();
    if m == 1 {
        let im = |w: f64| lp.siso(w).map(|l| l.im);
        let mag = |w: f64| lp.siso(w).map(|l| l.norm() - 1.0);
        // The real points of the curve: ω = 0 (z = 1) and, sampled, ω = π/dt (z = −1). A pole
        // there (an integrator) puts the curve at infinity: no finite crossing.
        let mut ends = vec![0.0];
        if dt > 0.0 {
            ends.push(std::f64::consts::PI / dt);
        }
        for w in ends {
            if let Ok(l) = lp.siso(w)
                && l.re < 0.0
            {
                phase_crossovers.push(PhaseCrossover {
                    frequency_hz: w / two_pi,
                    gain_db: -20.0 * l.norm().log10(),
                });
            }
        }
        for i in 1..omega_rad_s.len() {
            let (w0, w1) = (omega_rad_s[i - 1], omega_rad_s[i]);
            let (l0, l1) = (siso[i - 1], siso[i]);
            if (l0.im > 0.0) != (l1.im > 0.0) {
                let w = bisect(&im, (w0, w1), l0.im)?;
                let l = lp.siso(w)?;
                if l.re < 0.0 {
                    phase_crossovers.push(PhaseCrossover {
                        frequency_hz: w / two_pi,
                        gain_db: -20.0 * l.norm().log10(),
                    });
                }
            }
            let (g0, g1) = (l0.norm() - 1.0, l1.norm() - 1.0);
            if (g0 > 0.0) != (g1 > 0.0) {
                let w = bisect(&mag, (w0, w1), g0)?;
                let l = lp.siso(w)?;
                gain_crossovers.push(GainCrossover {
                    frequency_hz: w / two_pi,
                    phase_deg: l.im.atan2(l.re).to_degrees().rem_euclid(360.0) - 180.0,
                });
            }
        }
        phase_crossovers.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    }
    let upper = phase_crossovers
        .iter()
        .filter(|c| c.gain_db > 0.0)
        .min_by(|a, b| a.gain_db.total_cmp(&b.gain_db));
    let lower = phase_crossovers
        .iter()
        .filter(|c| c.gain_db < 0.0)
        .max_by(|a, b| a.gain_db.total_cmp(&b.gain_db));
    let pm = gain_crossovers
        .iter()
        .min_by(|a, b| a.phase_deg.abs().total_cmp(&b.phase_deg.abs()));
    let gm = match (upper, lower) {
        (Some(u), Some(l)) => Some(if u.gain_db <= -l.gain_db { u } else { l }),
        (u, l) => u.or(l),
    };
    if !stable {
        warnings.push(format!(
            "the closed loop is unstable (rightmost Re λ = {:.4e} 1/s): no stability margins",
            cl_poles
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max)
        ));
    } else if m == 1 && open_unstable > 0 && lower.is_none() {
        // Nyquist: with P > 0 the loop is unstable at k → 0, so a crossing below k = 1 exists.
        warnings.push(format!(
            "{open_unstable} open-loop unstable pole(s) but no lower gain margin on the grid (below {:.3e} Hz?)",
            omega_rad_s[0] / two_pi
        ));
    }
    if m == 1 && dt == 0.0 {
        // L(∞) = −D_k D_yu: a negative real feedthrough is a crossing at ω = ∞ the grid does
        // not reach (flexwing's LQG compensators have D_k = 0).
        let linf = -(&k.d * &lp.sub.d)[(0, 0)];
        if linf < 0.0 {
            warnings.push(format!(
                "L(∞) = {linf:.4e} (controller feedthrough): the crossing at ω → ∞ (gain {:.3} dB) is not among the margins",
                -20.0 * (-linf).log10()
            ));
        }
    }
    let ok = |v: Option<f64>| if stable { v } else { None };
    let disk = stable.then_some(alpha_min);
    Ok(Margins {
        closed_loop_stable: stable,
        open_loop_unstable_poles: open_unstable,
        gain_margin_db_upper: ok(upper.map(|c| c.gain_db)),
        gain_margin_upper_frequency_hz: ok(upper.map(|c| c.frequency_hz)),
        gain_margin_db_lower: ok(lower.map(|c| c.gain_db)),
        gain_margin_lower_frequency_hz: ok(lower.map(|c| c.frequency_hz)),
        gain_margin_db: ok(gm.map(|c| c.gain_db)),
        gain_margin_frequency_hz: ok(gm.map(|c| c.frequency_hz)),
        phase_margin_deg: ok(pm.map(|c| c.phase_deg.abs())),
        phase_margin_frequency_hz: ok(pm.map(|c| c.frequency_hz)),
        disk_margin: disk,
        disk_margin_frequency_hz: stable.then_some(w_alpha / two_pi),
        disk_gain_margin_db: disk
            .filter(|a| *a < 2.0)
            .map(|a| 20.0 * ((2.0 + a) / (2.0 - a)).log10()),
        disk_phase_margin_deg: disk.map(|a| 2.0 * (a / 2.0).atan().to_degrees()),
        min_singular_value: sigma_min,
        min_singular_value_frequency_hz: w_sigma / two_pi,
        phase_crossovers,
        gain_crossovers,
        warnings,
    })
}

/// The margins of one speed of a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpeedMargins {
    pub speed_m_s: f64,
    #[serde(flatten)]
    pub margins: Margins,
}

/// [`Margins`] over a speed sweep.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MarginSweep {
    pub density_kg_m3: f64,
    /// The controller's sample time (s); 0: continuous loop.
    pub dt: f64,
    /// Where the loop is broken: the commands the controller drives.
    pub loop_broken_at: Vec<String>,
    pub margins: Vec<SpeedMargins>,
    pub warnings: Vec<String>,
}

/// The margins of `model`'s plant and `controller` at each speed of `options`' sweep (the
/// plant built with the controller's channels, as [`super::closed_loop::closed_loop_flutter`]
/// builds it), each on [`margin_grid`] of the plant's and the controller's poles. Errors: as
/// [`super::closed_loop::closed_loop_flutter`]; `options.tolerance_m_s` is not used.
pub fn margins_over_speeds(
    model: &Model,
    controller: &StateSpace,
    options: &ClosedLoopOptions,
) -> Result<MarginSweep, Error> {
    use rayon::prelude::*;
    let plants = LoopPlants::new(model, controller, options)?;
    let kp = controller.poles()?;
    let at = |u: f64| -> Result<SpeedMargins, Error> {
        let p = plants.at(u)?;
        // The grid is in ω: the plant's continuous poles, and a continuous controller's.
        let mut poles = p.poles()?;
        if controller.dt == 0.0 {
            poles.extend(kp.iter().copied());
        }
        let grid = margin_grid(&poles, controller.dt);
        Ok(SpeedMargins {
            speed_m_s: u,
            margins: loop_margins(&p, controller, &grid)?,
        })
    };
    let margins: Vec<SpeedMargins> = plants
        .speeds
        .par_iter()
        .map(|&u| at(u))
        .collect::<Result<_, _>>()?;
    let mut warnings = plants.warnings.clone();
    // The unstable speeds in one line (each has no margins); other warnings per speed.
    let unstable: Vec<String> = margins
        .iter()
        .filter(|s| !s.margins.closed_loop_stable)
        .map(|s| s.speed_m_s.to_string())
        .collect();
    if !unstable.is_empty() {
        warnings.push(format!(
            "the closed loop is unstable at {} of {} speeds ({} m/s): no stability margins there",
            unstable.len(),
            margins.len(),
            unstable.join(", ")
        ));
    }
    for s in &margins {
        for w in s
            .margins
            .warnings
            .iter()
            .filter(|_| s.margins.closed_loop_stable)
        {
            warnings.push(format!("{} m/s: {w}", s.speed_m_s));
        }
    }
    Ok(MarginSweep {
        density_kg_m3: plants.rho,
        dt: controller.dt,
        loop_broken_at: controller.outputs.clone(),
        margins,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn siso(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>) -> StateSpace {
        let n = a.nrows();
        StateSpace {
            a,
            b,
            c,
            d: Mat::zeros(1, 1),
            dt: 0.0,
            states: (0..n).map(|i| format!("x{i}")).collect(),
            inputs: vec!["flap1.command".into()],
            outputs: vec!["tip.phi".into()],
        }
    }

    fn gain(k: f64) -> StateSpace {
        StateSpace {
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, 1),
            c: Mat::zeros(1, 0),
            d: Mat::from_fn(1, 1, |_, _| -k),
            dt: 0.0,
            states: vec![],
            inputs: vec!["tip_phi".into()],
            outputs: vec!["flap1_command".into()],
        }
    }

    fn grid() -> Vec<f64> {
        (0..2000)
            .map(|i| 10f64.powf(-2.0 + 4.0 * i as f64 / 1999.0))
            .collect()
    }

    /// L(s) = k/(s + 1)³ with P = 1/(s + 1)³ (controllable canonical form) and K = −k (so that
    /// L = −K P): the phase crosses −180° at ω = √3 where |L| = k/8, so GM⁺ = 20 log₁₀(8/k) dB
    /// (no lower margin: the plant is stable, P = 0); for k = 2 the gain crossover |L| = 1 is at
    /// ω = √(2^{2/3} − 1) and PM = 180° − 3 atan ω (Franklin, Powell & Emami-Naeini, the classic
    /// third-order example). Disk margin: α = min 2|1 + L|/|1 − L| — checked against a dense
    /// brute-force scan of the same formula (10⁶ points); the bisection is to round-off, so
    /// 1e-10 relative on GM and PM.
    #[test]
    fn third_order_loop_margins() {
        let kgain = 2.0;
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 1) | (1, 2) => 1.0,
            (2, 0) => -1.0,
            (2, 1) => -3.0,
            (2, 2) => -3.0,
            _ => 0.0,
        });
        let plant = siso(
            a,
            Mat::from_fn(3, 1, |i, _| if i == 2 { 1.0 } else { 0.0 }),
            Mat::from_fn(1, 3, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        );
        let m = loop_margins(&plant, &gain(kgain), &grid()).unwrap();
        let gm = 20.0 * (8.0 / kgain).log10();
        let wc = (2f64.powf(2.0 / 3.0) - 1.0).sqrt();
        let pm = 180.0 - 3.0 * wc.atan().to_degrees();
        assert!(m.closed_loop_stable);
        assert_eq!(m.open_loop_unstable_poles, 0);
        assert!(
            (m.gain_margin_db_upper.unwrap() - gm).abs() < 1e-10 * gm,
            "{m:?} vs {gm}"
        );
        assert_eq!(m.gain_margin_db_lower, None);
        assert_eq!(m.gain_margin_db, m.gain_margin_db_upper);
        let two_pi = 2.0 * std::f64::consts::PI;
        assert!((m.gain_margin_frequency_hz.unwrap() * two_pi - 3f64.sqrt()).abs() < 1e-12);
        assert!(
            (m.phase_margin_deg.unwrap() - pm).abs() < 1e-10 * pm,
            "{m:?} vs {pm}"
        );
        assert!((m.phase_margin_frequency_hz.unwrap() * two_pi - wc).abs() < 1e-12);
        // Disk margin against a brute-force scan of α(ω) = 2|1 + L|/|1 − L|.
        let l = |w: f64| {
            let s = c64::new(1.0, w);
            c64::new(kgain, 0.0) / (s * s * s)
        };
        let one = c64::new(1.0, 0.0);
        let brute = (0..1_000_000)
            .map(|i| {
                let w = 10f64.powf(-2.0 + 4.0 * i as f64 / 999_999.0);
                2.0 * (one + l(w)).norm() / (one - l(w)).norm()
            })
            .fold(f64::INFINITY, f64::min);
        let alpha = m.disk_margin.unwrap();
        assert!(
            alpha <= brute * (1.0 + 1e-12) && alpha >= brute * (1.0 - 1e-9),
            "{alpha} vs {brute}"
        );
        let dgm = 20.0 * ((2.0 + alpha) / (2.0 - alpha)).log10();
        assert!((m.disk_gain_margin_db.unwrap() - dgm).abs() < 1e-12);
        // The disk margins are inside the classical ones (a disk is one particular
        // perturbation set).
        assert!(dgm <= gm && m.disk_phase_margin_deg.unwrap() <= pm);
        assert!(m.min_singular_value > 0.0 && m.min_singular_value < 1.0);
    }

    /// An unstable plant P = 1/(s − 1) with K = −k: L = k/(s − 1), closed loop s = 1 − k, stable
    /// for k > 1. Nyquist: P = 1, the curve is the circle from −k (ω = 0) to 0 (ω → ∞); −1/g
    /// crosses it only at ω = 0, so the loop stays stable for gains g > 1/k: the lower margin is
    /// 20 log₁₀(1/k) dB at 0 Hz, no upper margin. For k = 2: GM⁻ = −6.0206 dB. The phase
    /// crossover: |L| = 1 at ω = √(k² − 1), arg L = −180° + atan ω, so |φ| = atan √3 = 60°.
    #[test]
    fn unstable_first_order_lower_margin() {
        let plant = siso(
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
        );
        let m = loop_margins(&plant, &gain(2.0), &grid()).unwrap();
        assert!(m.closed_loop_stable);
        assert_eq!(m.open_loop_unstable_poles, 1);
        let gm = -20.0 * 2f64.log10();
        assert!(
            (m.gain_margin_db_lower.unwrap() - gm).abs() < 1e-12,
            "{m:?}"
        );
        assert_eq!(m.gain_margin_lower_frequency_hz, Some(0.0));
        assert_eq!(m.gain_margin_db_upper, None);
        assert!((m.phase_margin_deg.unwrap() - 60.0).abs() < 1e-9, "{m:?}");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        // k = 0.5 < 1: the closed loop is unstable, no margins, a warning.
        let m = loop_margins(&plant, &gain(0.5), &grid()).unwrap();
        assert!(!m.closed_loop_stable);
        assert_eq!(
            (m.gain_margin_db, m.phase_margin_deg, m.disk_margin),
            (None, None, None)
        );
        assert!(m.warnings[0].contains("unstable"), "{:?}", m.warnings);
    }
}
