//! The aeroservoelastic plant as one library call: the case at a flight condition → the state
//! space (Jones' strip aerodynamics with flaps and gust, or Roger's fit of the modal
//! aerodynamic matrix), its poles, the modes used, and the typed state layout.
//!
//! Pipeline: speed and sample-time checks, density ([`super::density_kg_m3`]), assembly, the
//! mode count ([`super::mode_count`]), the channels by name, the viscous damping, the modes,
//! the plant ([`crate::aero::ase`] or [`crate::aero::rfa`]), its poles, then the optional ZOH
//! discretization. Errors name the fields of [`PlantOptions`].

use faer::c64;

use super::fitted_plant::FittedPlant;
use super::{Air, check_speed, density_kg_m3, mode_count};
use crate::aero::ase::{PlantBuilder, PlantLayout, least_damped_pole, rightmost_pole};
use crate::aero::dlm::DlmOperator;
use crate::aero::{AeroModel, PlantInput, PlantOutput, Theory, default_channels, rfa};
use crate::assembly::{Structure, assemble};
use crate::damping::damping_matrix;
use crate::error::{Error, InputError};
use crate::modal::{self, Modes};
use crate::model::{AeroTheory, Model};
use crate::statespace::StateSpace;
use crate::time::{Hold, discretize};

/// Roger lag roots (reduced) when none are given.
pub const ROGER_DEFAULT_LAGS: [f64; 4] = [0.1, 0.3, 0.6, 1.0];
/// Highest reduced frequency of Roger's k grid when none is given.
pub const ROGER_DEFAULT_K_MAX: f64 = 2.0;
/// Points of Roger's k grid, 0 to `k_max` evenly.
pub const ROGER_K_POINTS: usize = 41;

/// The time-domain aerodynamics of the plant.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantAero {
    /// The plant the case's aerodynamic theory builds by default ([`PlantAero::resolved`]):
    /// Jones' lags for strip theory, Roger's fit (default lags, k up to 2) of a tabulated
    /// operator (the doublet lattice).
    Default,
    /// Jones' two-lag approximation of Theodorsen's C(k) per strip, with flaps, servo, hinge
    /// moments and the Küssner gust.
    Jones,
    /// Roger's rational-function fit of the modal aerodynamic matrix over k = 0..`k_max`
    /// ([`ROGER_K_POINTS`] points) with the lag roots `lags`: structure and force channels only.
    Roger { lags: Vec<f64>, k_max: f64 },
    /// Karpel's minimum-state fit ([`crate::aero::rfa_ms`]) of the same table with the lag
    /// roots `lags`: L lag states in all instead of Roger's L per column, the same channels.
    Karpel { lags: Vec<f64>, k_max: f64 },
}

impl PlantAero {
    /// [`PlantAero::Default`] made concrete for `model`; the others as they are.
    pub fn resolved(&self, model: &Model) -> PlantAero {
        match self {
            // Roger's default fit, up to k = 2 or the table's end (as the state-space flutter
            // method fits it): a fit past the table would sample an extrapolation.
            PlantAero::Default if model.aero_theory.tabulated() => PlantAero::Roger {
                lags: ROGER_DEFAULT_LAGS.to_vec(),
                k_max: model
                    .dlm
                    .reduced_frequencies
                    .last()
                    .map_or(ROGER_DEFAULT_K_MAX, |&k| ROGER_DEFAULT_K_MAX.min(k)),
            },
            PlantAero::Default => PlantAero::Jones,
            other => other.clone(),
        }
    }

    /// Roger's fit with [`ROGER_DEFAULT_LAGS`] and [`ROGER_DEFAULT_K_MAX`].
    pub fn roger() -> PlantAero {
        PlantAero::Roger {
            lags: ROGER_DEFAULT_LAGS.to_vec(),
            k_max: ROGER_DEFAULT_K_MAX,
        }
    }
}

impl PlantAero {
    /// Karpel's fit with [`ROGER_DEFAULT_LAGS`] and [`ROGER_DEFAULT_K_MAX`].
    pub fn karpel() -> PlantAero {
        PlantAero::Karpel {
            lags: ROGER_DEFAULT_LAGS.to_vec(),
            k_max: ROGER_DEFAULT_K_MAX,
        }
    }
}

/// The rational-function approximation of a tabulated (or sampled) aerodynamic operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RfaMethod {
    /// Roger's (L lag states per column of the aerodynamic matrix).
    #[default]
    Roger,
    /// Karpel's minimum state (L lag states in all).
    Karpel,
}

impl RfaMethod {
    /// `roger` or `karpel` (the JSON `rfa.method`).
    pub fn name(self) -> &'static str {
        match self {
            RfaMethod::Roger => "roger",
            RfaMethod::Karpel => "karpel",
        }
    }
}

/// What [`plant`] builds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantOptions {
    /// Flight speed U (m/s), within the bounds of [`check_speed`].
    pub speed_m_s: f64,
    /// Air density; `None`: the case's `[aero]` density, else sea level.
    pub air: Option<Air>,
    /// Modes of the structural basis; `None`: [`super::DEFAULT_MODES`] (all when fewer).
    pub modes: Option<usize>,
    /// Inputs by name (`flapN`, `gust`, `NODE.DOF`); empty: every flap command and the gust.
    pub inputs: Vec<String>,
    /// Outputs by name (`NODE.DOF[.disp|.vel|.acc]`, `flapN[.angle]`, `flapN.hinge_moment`,
    /// `root.bending_moment`, `root.torque`); empty: [`default_channels`].
    pub outputs: Vec<String>,
    pub aerodynamics: PlantAero,
    /// Discretize by zero-order hold with this sample time (s); `None`: continuous time.
    pub discrete_dt_s: Option<f64>,
}

impl PlantOptions {
    /// The defaults at speed `speed_m_s`: the case's density, [`super::DEFAULT_MODES`] modes,
    /// the default channels, the case's theory's plant ([`PlantAero::Default`]), continuous
    /// time.
    pub fn new(speed_m_s: f64) -> PlantOptions {
        PlantOptions {
            speed_m_s,
            air: None,
            modes: None,
            inputs: Vec::new(),
            outputs: Vec::new(),
            aerodynamics: PlantAero::Default,
            discrete_dt_s: None,
        }
    }
}

/// A pole with its damping ratio and frequency.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    /// ζ = −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Im λ / 2π (Hz).
    pub frequency_hz: f64,
}

impl Pole {
    pub fn new(l: c64) -> Pole {
        Pole {
            re: l.re,
            im: l.im,
            damping_ratio: -l.re / l.norm(),
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
        }
    }
    pub fn value(&self) -> c64 {
        c64::new(self.re, self.im)
    }
}

/// Roger's fit, when the plant uses it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RogerFitSummary {
    pub lags: Vec<f64>,
    pub k_max: f64,
    /// The reduced frequencies fitted: [`ROGER_K_POINTS`] evenly over 0..`k_max` for strip
    /// theory, the doublet-lattice table's own nodes up to `k_max` for `theory = "dlm"`.
    pub k_fitted: Vec<f64>,
    /// max over the grid of |Â_fit − Â| / max|Â|.
    pub max_rel_error: f64,
}

/// The rational-function fit of a plant (JSON `rfa`), either method.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RfaSummary {
    /// `roger` or `karpel`.
    pub method: RfaMethod,
    /// Aerodynamic lag states of the plant: L × (modes + flap columns) for Roger, L for Karpel.
    pub states: usize,
    /// max over the fitted k of |Â_fit − Â| / max|Â| (the same measure for both methods).
    pub max_rel_error: f64,
    /// Iterations of Karpel's alternating least squares (1 for Roger's direct fit).
    pub iterations: usize,
    /// Whether Karpel's iteration met its convergence test (always true for Roger's).
    pub converged: bool,
    pub lags: Vec<f64>,
    pub k_max: f64,
    pub k_fitted: Vec<f64>,
    /// For Karpel: the lag states and the error of Roger's fit with the same lags and columns
    /// (its start), for comparison; absent for Roger.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roger_states: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roger_max_rel_error: Option<f64>,
}

impl RfaSummary {
    /// The warning a fit that did not converge carries (None when it converged).
    pub fn warning(&self) -> Option<String> {
        (!self.converged).then(|| {
            format!(
                "Karpel's minimum-state fit did not converge in {} iterations (the fit cost still \
                 decreased by more than 1e-9 per iteration): its error {:.3e} of max |Q| is that of \
                 the last iterate; try other or fewer lag roots",
                self.iterations, self.max_rel_error
            )
        })
    }
}

/// The modes of the structural basis, as the result reports them.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeSummary {
    pub names: Vec<String>,
    pub labels: Vec<String>,
    pub omega_rad_s: Vec<f64>,
}

/// The plant and what it says about stability.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlantResult {
    pub speed_m_s: f64,
    pub density_kg_m3: f64,
    /// The plant: continuous, or ZOH-discretized when `discrete_dt_s` was given (`dt` set).
    #[serde(serialize_with = "state_space_json")]
    pub state_space: StateSpace,
    /// The states of `state_space`, typed.
    pub layout: PlantLayout,
    /// Eigenvalues of the continuous-time A (before any discretization).
    #[serde(serialize_with = "poles_json")]
    pub poles: Vec<c64>,
    /// Poles with Re λ > 0.
    pub unstable_poles: usize,
    /// The least-damped oscillatory pole (smallest ζ among Im λ > 0).
    pub least_damped: Option<Pole>,
    /// The rightmost oscillatory pole (largest Re λ among Im λ > 0).
    pub rightmost: Option<Pole>,
    /// The modes of the structural basis.
    pub mode_summary: ModeSummary,
    /// The modes themselves (shapes included), for analyses that continue from the plant.
    #[serde(skip)]
    pub modes: Modes,
    /// Roger's fit, for `PlantAero::Roger`.
    pub roger_fit: Option<RogerFitSummary>,
    /// The fit errors of the doublet-lattice plant's gust column and hinge-moment rows, when it
    /// has them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_fits: Option<DlmLoadFits>,
    /// The rational-function fit of either method (`PlantAero::Roger` or `Karpel`).
    pub rfa: Option<RfaSummary>,
    /// What the user must see (a minimum-state fit that did not converge).
    pub warnings: Vec<String>,
}

fn state_space_json<S: serde::Serializer>(ss: &StateSpace, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(ss, s)
}

fn poles_json<S: serde::Serializer>(poles: &[c64], s: S) -> Result<S::Ok, S::Error> {
    let pairs: Vec<[f64; 2]> = poles.iter().map(|p| [p.re, p.im]).collect();
    serde::Serialize::serialize(&pairs, s)
}

/// The aeroservoelastic plant of `model` as `opts` asks.
pub fn plant(model: &Model, opts: &PlantOptions) -> Result<PlantResult, Error> {
    let aerodynamics = opts.aerodynamics.resolved(model);
    if model.aero_theory.tabulated() && aerodynamics == PlantAero::Jones {
        // Jones' lags approximate Theodorsen's C(k) strip by strip; the doublet lattice has no
        // strips: its plant is Roger's fit of the tabulated Q_hh.
        return Err(InputError::new(
            "aero.theory",
            "the plant with Jones' lags is strip theory's, the case has theory = \"dlm\"",
        )
        .hint(
            "use Roger's fit of the doublet-lattice table (`aerodynamics` roger, `ase`'s default \
             with theory = \"dlm\"), or theory = \"strip\"",
        )
        .into());
    }
    let speed = check_speed("speed_m_s", opts.speed_m_s)?;
    if let Some(dt) = opts.discrete_dt_s
        && !(dt > 0.0 && dt.is_finite())
    {
        return Err(InputError::new(
            "discrete_dt_s",
            format!("sample time must be > 0 s, got {dt}"),
        )
        .into());
    }
    let rho = density_kg_m3(opts.air, model)?;
    let s = assemble(model);
    let n = mode_count(opts.modes, &s)?;
    let (inputs, outputs) = channels(model, &s, opts)?;
    let c = damping_matrix(&s, &model.damping)?;
    let modes = modal::solve(&s, Some(n))?;
    let cv = c.viscous("the aeroservoelastic plant")?;
    let mut load_fits = None;
    let (ss, layout, roger_fit, rfa) = match &aerodynamics {
        PlantAero::Jones | PlantAero::Default => {
            let built = PlantBuilder::new(model, &s, &modes, cv)?
                .build_plant(speed, rho, &inputs, &outputs)?;
            (built.state_space, built.layout, None, None)
        }
        PlantAero::Roger { lags, k_max } | PlantAero::Karpel { lags, k_max } => {
            let method = match aerodynamics {
                PlantAero::Karpel { .. } => RfaMethod::Karpel,
                _ => RfaMethod::Roger,
            };
            let (ss, layout, fit, rfa, loads) = roger(
                model,
                &s,
                &modes,
                cv,
                (lags, *k_max, method),
                speed,
                rho,
                opts,
                &inputs,
                &outputs,
            )?;
            load_fits = loads;
            (ss, layout, fit, Some(rfa))
        }
    };
    let warnings = rfa.iter().filter_map(RfaSummary::warning).collect();
    let poles = ss.poles()?;
    let state_space = match opts.discrete_dt_s {
        Some(dt) => discretize(&ss, dt, Hold::Zoh).map_err(|e| match e {
            // The sampler names its own `dt`; here it is this option.
            Error::Input(mut i) => {
                i.field = "discrete_dt_s".into();
                Error::Input(i)
            }
            e => e,
        })?,
        None => ss,
    };
    let unstable_poles = poles.iter().filter(|p| p.re > 0.0).count();
    let least_damped = least_damped_pole(&poles).map(Pole::new);
    let rightmost = rightmost_pole(&poles).map(Pole::new);
    let mode_summary = ModeSummary {
        names: modes.names.clone(),
        labels: modes
            .labels
            .iter()
            .map(|l| l.as_str().to_string())
            .collect(),
        omega_rad_s: modes.omega_rad_s.clone(),
    };
    Ok(PlantResult {
        speed_m_s: speed,
        density_kg_m3: rho,
        state_space,
        layout,
        poles,
        unstable_poles,
        least_damped,
        rightmost,
        mode_summary,
        modes,
        roger_fit,
        load_fits,
        rfa,
        warnings,
    })
}

/// The channels by name, or [`default_channels`] for an empty list.
fn channels(
    model: &Model,
    s: &Structure,
    opts: &PlantOptions,
) -> Result<(Vec<PlantInput>, Vec<PlantOutput>), Error> {
    let (mut inputs, mut outputs) = default_channels(model, s)?;
    if !opts.inputs.is_empty() {
        inputs = opts
            .inputs
            .iter()
            .map(|t| PlantInput::parse(t, model, s))
            .collect::<Result<_, _>>()?;
    }
    if !opts.outputs.is_empty() {
        outputs = opts
            .outputs
            .iter()
            .map(|t| PlantOutput::parse(t, model, s))
            .collect::<Result<_, _>>()?;
    }
    Ok((inputs, outputs))
}

/// Roger's or Karpel's plant at one flight condition: [`FittedPlant`] fitted and built once.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn roger(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    cv: &faer::Mat<f64>,
    fit: (&[f64], f64, RfaMethod),
    speed: f64,
    rho: f64,
    opts: &PlantOptions,
    inputs: &[PlantInput],
    outputs: &[PlantOutput],
) -> Result<
    (
        StateSpace,
        PlantLayout,
        Option<RogerFitSummary>,
        RfaSummary,
        Option<DlmLoadFits>,
    ),
    Error,
> {
    let fp = FittedPlant::new(
        model,
        s,
        modes,
        cv,
        fit,
        super::fitted_plant::named(opts),
        inputs,
        outputs,
    )?;
    let (ss, layout) = fp.build(speed, rho)?;
    Ok((ss, layout, fp.summary, fp.rfa, fp.load_fits))
}

/// The fit errors of the doublet-lattice plant's gust column and hinge-moment rows (each
/// max |Â_fit − Â| / max |Â| over its own entries and the fitted k), when the plant has them.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DlmLoadFits {
    /// The gust column's modal rows (fitted without the p̄, p̄² terms).
    pub gust_max_rel_error: Option<f64>,
    /// The flap rows of Q_hh (and of the gust column with a gust input).
    pub hinge_max_rel_error: Option<f64>,
}

/// Sampled Â(k) per reduced frequency, the reduced frequencies, and b_ref (m).
pub type RfaSamples = (Vec<faer::Mat<c64>>, Vec<f64>, f64);

/// The samples Â(k) = A(ik)/(ρU²) a rational-function fit of the case fits, the reduced
/// frequencies and the reference semichord, as [`roger_fit_with`] takes them: strip theory on
/// [`ROGER_K_POINTS`] even points over 0..`k_max`, the doublet lattice on its table's nodes
/// k ≤ `k_max` (with `flaps` also the flap columns of Q_hh).
pub fn rfa_samples(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    k_max: f64,
    flaps: bool,
) -> Result<RfaSamples, Error> {
    use crate::aero::AeroOperator;
    if !(k_max > 0.0 && k_max.is_finite()) {
        return Err(InputError::new("k_max", format!("must be > 0, got {k_max}")).into());
    }
    let sampled = |aero: &dyn AeroOperator, ks: Vec<f64>| {
        let b = aero.b_ref_m();
        let samples = ks
            .iter()
            .map(|&k| aero.try_evaluate(1.0, 1.0, k / b))
            .collect::<Result<Vec<_>, _>>()?;
        Ok::<_, Error>((samples, ks, b))
    };
    match model.aero_theory {
        AeroTheory::Strip => {
            let aero =
                AeroModel::new(model, s, modes.shapes(), Theory::Unsteady).ok_or_else(|| {
                    Error::from(InputError::new(
                        "segment.chord",
                        "the case has no aerodynamic data",
                    ))
                })?;
            let last = (ROGER_K_POINTS - 1) as f64;
            let ks = (0..ROGER_K_POINTS)
                .map(|i| k_max * i as f64 / last)
                .collect();
            sampled(&aero, ks)
        }
        AeroTheory::Dlm => {
            let ks = dlm_fit_grid(&model.dlm.reduced_frequencies, k_max)?;
            let mach = model.flight.unwrap_or_default().mach;
            let aero = DlmOperator::new(model, s, modes.shapes(), &model.dlm, mach)?;
            if !flaps {
                return sampled(&aero, ks);
            }
            // Â = −½ Q_hh with the flap columns (as `roger_fit_with`).
            let r = modes.len();
            let samples = ks
                .iter()
                .map(|&k| {
                    aero.qhh(k)
                        .map(|q| faer::Mat::from_fn(r, q.ncols(), |i, j| q[(i, j)] * (-0.5)))
                })
                .collect::<Result<_, _>>()?;
            Ok((samples, ks, aero.b_ref_m()))
        }
    }
}

/// Karpel's minimum-state fit of the case's aerodynamics ([`rfa_samples`]) with the lag roots
/// `lags`, and its summary (Roger's state count and error beside it).
pub fn karpel_fit(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    lags: &[f64],
    k_max: f64,
    flaps: bool,
) -> Result<(crate::aero::rfa_ms::MinimumStateFit, RfaSummary), Error> {
    use crate::aero::rfa_ms;
    let (samples, ks, b) = rfa_samples(model, s, modes, k_max, flaps)?;
    let fit = rfa_ms::fit_samples(
        &samples,
        &ks,
        lags,
        b,
        rfa_ms::MinimumStateOptions::default(),
    )?;
    let nf = fit.flaps();
    let summary = RfaSummary {
        method: RfaMethod::Karpel,
        states: fit.lag_states(),
        max_rel_error: fit.max_rel_error,
        iterations: fit.iterations,
        converged: fit.converged,
        lags: lags.to_vec(),
        k_max,
        k_fitted: ks,
        roger_states: Some(fit.roger_lag_states(nf)),
        roger_max_rel_error: Some(fit.roger_max_rel_error),
    };
    Ok((fit, summary))
}

/// Roger's fit of the case's aerodynamic operator in the basis of `modes` with the lag roots
/// `lags` up to `k_max`, and the reduced frequencies fitted: strip theory (unsteady Theodorsen)
/// on [`ROGER_K_POINTS`] even points over 0..`k_max`; the doublet lattice on its table's own
/// nodes k ≤ `k_max` ([`dlm_fit_grid`]: the tabulated Q_hh, not its spline between the nodes).
pub fn roger_fit(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    lags: &[f64],
    k_max: f64,
) -> Result<(rfa::RogerFit, Vec<f64>), Error> {
    roger_fit_with(model, s, modes, lags, k_max, false)
}

/// [`roger_fit`], for a doublet-lattice case with `flaps` also the flap columns of Q_hh
/// (n × (n + flaps) coefficients; the fit error then covers them too).
pub fn roger_fit_with(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    lags: &[f64],
    k_max: f64,
    flaps: bool,
) -> Result<(rfa::RogerFit, Vec<f64>), Error> {
    if !(k_max > 0.0 && k_max.is_finite()) {
        return Err(InputError::new("k_max", format!("must be > 0, got {k_max}")).into());
    }
    match model.aero_theory {
        AeroTheory::Strip => {
            let aero =
                AeroModel::new(model, s, modes.shapes(), Theory::Unsteady).ok_or_else(|| {
                    Error::from(InputError::new(
                        "segment.chord",
                        "the case has no aerodynamic data",
                    ))
                })?;
            let last = (ROGER_K_POINTS - 1) as f64;
            let ks: Vec<f64> = (0..ROGER_K_POINTS)
                .map(|i| k_max * i as f64 / last)
                .collect();
            Ok((rfa::fit(&aero, &ks, lags)?, ks))
        }
        AeroTheory::Dlm => {
            let (fit, ks, _) = dlm_fit(model, s, modes, lags, k_max, flaps)?;
            Ok((fit, ks))
        }
    }
}

/// The doublet-lattice branch of [`roger_fit_with`], with the operator (its Q_hh and gust
/// tables) for the load channels.
pub(super) fn dlm_fit(
    model: &Model,
    s: &Structure,
    modes: &Modes,
    lags: &[f64],
    k_max: f64,
    flaps: bool,
) -> Result<(rfa::RogerFit, Vec<f64>, DlmOperator), Error> {
    if !(k_max > 0.0 && k_max.is_finite()) {
        return Err(InputError::new("k_max", format!("must be > 0, got {k_max}")).into());
    }
    let ks = dlm_fit_grid(&model.dlm.reduced_frequencies, k_max)?;
    let mach = model.flight.unwrap_or_default().mach;
    let aero = DlmOperator::new(model, s, modes.shapes(), &model.dlm, mach)?;
    if !flaps {
        let fit = rfa::fit(&aero, &ks, lags)?;
        return Ok((fit, ks, aero));
    }
    // Â = A/(ρU²) = −½ Q_hh (the operator's A = −q Q_hh, q = ½ρU²), rows the modes,
    // columns the modes then the flap rotations.
    use crate::aero::AeroOperator;
    let r = modes.len();
    let samples: Vec<faer::Mat<c64>> = ks
        .iter()
        .map(|&k| {
            aero.qhh(k)
                .map(|q| faer::Mat::from_fn(r, q.ncols(), |i, j| q[(i, j)] * (-0.5)))
        })
        .collect::<Result<_, _>>()?;
    let fit = rfa::fit_samples(&samples, &ks, lags, aero.b_ref_m())?;
    Ok((fit, ks, aero))
}

/// The doublet-lattice table's nodes k ≤ `k_max`: the reduced frequencies of Roger's fit of a
/// DLM case. A `k_max` beyond the table is refused (the fit would sample an extrapolation).
pub fn dlm_fit_grid(table: &[f64], k_max: f64) -> Result<Vec<f64>, Error> {
    let top = table.last().copied().unwrap_or(0.0);
    if k_max > top * (1.0 + 1e-12) {
        return Err(InputError::new(
            "k_max",
            format!(
                "{k_max} is beyond the doublet-lattice table (aero.dlm.reduced_frequencies ends at {top})"
            ),
        )
        .hint(format!(
            "lower `k_max` to {top} or less, or extend aero.dlm.reduced_frequencies"
        ))
        .into());
    }
    Ok(table
        .iter()
        .copied()
        .filter(|&k| k <= k_max * (1.0 + 1e-12))
        .collect())
}

/// The time response of a plant ([`simulate`]): the history and how it was integrated.
#[derive(Debug, Clone)]
pub struct PlantSimulation {
    pub history: crate::time::TimeHistory,
    /// True when the case's actuator position or rate limits were active: the run is then the
    /// nonlinear one of [`crate::time::simulate_saturated`] (ZOH with saturated servo states).
    pub saturated: bool,
    /// Wall-clock seconds of the integration alone.
    pub seconds: f64,
}

/// The plant's time response to `signals` (one per plant input, sampled at t_k = k·dt_s for
/// `steps` samples), from rest: `flexwing simulate --speed`. Exact ZOH or FOH discretization
/// of the linear plant ([`crate::time::simulate`]); when the case's actuator has
/// `max_angle_rad` or `max_rate_rad_s`, each flap's angle and rate state are limited
/// ([`crate::time::StateLimit`], from the plant's typed layout) and the run is the saturated
/// ZOH one (FOH refused: the limits act between samples, which FOH's exact input interpolation
/// cannot hold). Errors name the option fields (`method`, `signals`).
pub fn simulate(
    model: &Model,
    plant: &PlantResult,
    dt_s: f64,
    hold: Hold,
    signals: &[crate::time::Signal],
    steps: usize,
) -> Result<PlantSimulation, Error> {
    use crate::time::{StateLimit, TimeHistory, sample_checked, simulate_saturated};
    let ss = &plant.state_space;
    if ss.dt > 0.0 {
        return Err(InputError::new(
            "discrete_dt_s",
            "the plant to simulate is the continuous one (it is discretized at the time step)",
        )
        .into());
    }
    if signals.len() != ss.inputs.len() {
        return Err(InputError::new(
            "signals",
            format!(
                "{} signals for the plant's {} inputs ({}): one signal per input",
                signals.len(),
                ss.inputs.len(),
                ss.inputs.join(", ")
            ),
        )
        .into());
    }
    let (t, u) = sample_checked(signals, dt_s, steps)?;
    let act = model.actuator;
    let mut limits = Vec::new();
    for f in plant.layout.flap_angles() {
        if let Some(max) = act.max_angle_rad {
            limits.push(StateLimit::Position {
                index: f.angle,
                max_abs: max,
                rate_index: f.rate,
            });
        }
        if let Some(max) = act.max_rate_rad_s {
            limits.push(StateLimit::Rate {
                index: f.rate,
                max_abs: max,
                of: f.angle,
            });
        }
    }
    if !limits.is_empty() && hold != Hold::Zoh {
        return Err(InputError::new("method", "actuator limits are simulated with zoh").into());
    }
    let started = std::time::Instant::now();
    let x0 = vec![0.0; ss.n_states()];
    let y = if limits.is_empty() {
        crate::time::simulate(ss, dt_s, hold, &u, &x0)?
    } else {
        simulate_saturated(ss, dt_s, &u, &x0, &limits)?
    };
    let seconds = started.elapsed().as_secs_f64();
    Ok(PlantSimulation {
        history: TimeHistory {
            t_s: t,
            inputs: ss.inputs.clone(),
            u,
            outputs: ss.outputs.clone(),
            y,
        },
        saturated: !limits.is_empty(),
        seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::ase::StateKind;

    fn goland() -> Model {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/goland_wing.toml"
        );
        Model::load(std::path::Path::new(path)).expect("the Goland example loads")
    }

    /// The doublet-lattice plant's flap command → tip deflection frequency response against
    /// a direct frequency-domain solve with the tabulated Q_hh at the table's own k (no Roger
    /// fit): (−ω² I + iω C + Λ − q Q_ηη(k)) η = q Q_ηβ(k) β, β = ω_a²/(ω_a² − ω² + 2iζω_aω) β_c,
    /// y = Φ_tip η, at the table's k within the fit's range (k ≤ k_max = 2). The two differ by
    /// the fit error only (2.2e-2 of max |Q| here, reported by the fit); measured: 5.7e-2 of
    /// max |H| at k = 0.5, next to the torsion resonance, which amplifies the error in Q. The
    /// bound is 3× the fit error. The layout labels the flap and its lags.
    #[test]
    fn dlm_flap_response_matches_the_tabulated_qhh() {
        use faer::linalg::solvers::Solve;
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/goland_wing_dlm.toml"
        );
        let model = Model::load(std::path::Path::new(path)).unwrap();
        let mut opts = PlantOptions::new(100.0);
        opts.modes = Some(6);
        opts.aerodynamics = PlantAero::roger();
        opts.inputs = vec!["flap1".into()];
        opts.outputs = vec!["tip.v".into(), "flap1".into()];
        let p = plant(&model, &opts).unwrap();
        let ss = &p.state_space;
        assert_eq!(p.layout.labels(), ss.states);
        assert_eq!(
            p.layout.flap_angles()[0].angle,
            ss.states.iter().position(|l| l == "flap1.angle").unwrap()
        );
        let fit_err = p.roger_fit.as_ref().unwrap().max_rel_error;
        let s = assemble(&model);
        let eq = match PlantOutput::parse("tip.v", &model, &s).unwrap() {
            PlantOutput::Dof { eq, .. } => eq,
            _ => unreachable!(),
        };
        let modes = &p.modes;
        let r = modes.len();
        let cv = damping_matrix(&s, &model.damping).unwrap();
        let cv = cv.viscous("test").unwrap();
        let cs = modes.shapes().transpose() * cv * modes.shapes();
        let op = DlmOperator::new(&model, &s, modes.shapes(), &model.dlm, 0.0).unwrap();
        use crate::aero::AeroOperator;
        let (u, rho, b) = (100.0, p.density_kg_m3, op.b_ref_m());
        let qd = 0.5 * rho * u * u;
        let (wa, za) = (model.actuator.omega_rad_s, model.actuator.zeta);
        let nx = ss.n_states();
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for &k in model
            .dlm
            .reduced_frequencies
            .iter()
            .filter(|&&k| k > 0.0 && k <= 2.0)
        {
            let w = k * u / b;
            let iw = c64::new(0.0, w);
            let q = op.qhh(k).unwrap();
            let z = faer::Mat::from_fn(r, r, |i, j| {
                let diag = if i == j {
                    modes.omega_rad_s[i].powi(2) - w * w
                } else {
                    0.0
                };
                c64::new(diag, 0.0) + iw * cs[(i, j)] - q[(i, j)] * qd
            });
            let beta = c64::new(wa * wa, 0.0) / c64::new(wa * wa - w * w, 2.0 * za * wa * w);
            let rhs = faer::Mat::from_fn(r, 1, |i, _| q[(i, r)] * qd * beta);
            let eta = z.partial_piv_lu().solve(&rhs);
            let direct: c64 = (0..r).map(|i| eta[(i, 0)] * modes.shapes()[(eq, i)]).sum();
            let sa = faer::Mat::from_fn(nx, nx, |i, j| {
                (if i == j { iw } else { c64::new(0.0, 0.0) }) - c64::new(ss.a[(i, j)], 0.0)
            });
            let bb = faer::Mat::from_fn(nx, 1, |i, _| c64::new(ss.b[(i, 0)], 0.0));
            let x = sa.partial_piv_lu().solve(&bb);
            let h = |row: usize| -> c64 {
                (0..nx).map(|j| x[(j, 0)] * ss.c[(row, j)]).sum::<c64>() + ss.d[(row, 0)]
            };
            // The flap angle is the servo alone: exact.
            assert!(
                (h(1) - beta).norm() < 1e-9 * beta.norm(),
                "k = {k}: {} vs {beta}",
                h(1)
            );
            eprintln!("k = {k}: plant {} direct {direct}", h(0));
            worst = worst.max((h(0) - direct).norm());
            scale = scale.max(direct.norm());
        }
        eprintln!(
            "fit error {fit_err:.3e}, response error {:.3e} of max |H|",
            worst / scale
        );
        assert!(
            worst / scale < 3.0 * fit_err,
            "{} vs fit {fit_err}",
            worst / scale
        );
    }

    fn dlm_goland() -> Model {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/goland_wing_dlm.toml"
        );
        Model::load(std::path::Path::new(path)).unwrap()
    }

    /// The doublet-lattice plant's gust input and load outputs against a direct frequency-domain
    /// solve with the tabulated Q_hh and Q_hg at the table's own k ≤ 2 (no fit): per input column
    /// (flap1 command β_c = 1 through the servo, gust w_g = 1 m/s)
    /// (−ω²I + iωC + Λ − qQ_ηη)η = q[Q_ηβ β + Q_ηg w_g/U], tip v = Φ_tip η, tip acceleration
    /// −ω² v, hinge moment H = q[Q_βη η + Q_ββ β + Q_βg w_g/U], root loads by mode displacement
    /// (the same rows as the plant: this checks the fit and the assembly, not the route). The
    /// plant and the direct solve differ by the fit errors only; the bound is 3× the largest fit
    /// error that enters the channel (as in `dlm_flap_response_matches_the_tabulated_qhh`).
    #[test]
    fn dlm_gust_and_load_responses_match_the_tabulated_tables() {
        use crate::aero::AeroOperator;
        use faer::linalg::solvers::Solve;
        let model = dlm_goland();
        let mut opts = PlantOptions::new(100.0);
        opts.modes = Some(6);
        opts.aerodynamics = PlantAero::roger();
        opts.inputs = vec!["flap1".into(), "gust".into()];
        let names = [
            "tip.v",
            "flap1.hinge_moment",
            "root.bending_moment",
            "root.torque",
            "tip.v.acc",
        ];
        opts.outputs = names.iter().map(|s| s.to_string()).collect();
        let p = plant(&model, &opts).unwrap();
        let ss = &p.state_space;
        assert_eq!(p.layout.labels(), ss.states);
        assert_eq!(ss.inputs, ["flap1.command", "gust"]);
        assert!(ss.states.iter().any(|l| l == "roger1:gust"));
        let fits = p.load_fits.clone().unwrap();
        let fit_err = p.roger_fit.as_ref().unwrap().max_rel_error;
        let (eg, eh) = (
            fits.gust_max_rel_error.unwrap(),
            fits.hinge_max_rel_error.unwrap(),
        );
        let s = assemble(&model);
        let eq = match PlantOutput::parse("tip.v", &model, &s).unwrap() {
            PlantOutput::Dof { eq, .. } => eq,
            _ => unreachable!(),
        };
        let modes = &p.modes;
        let r = modes.len();
        let cv = damping_matrix(&s, &model.damping).unwrap();
        let cv = cv.viscous("test").unwrap();
        let cs = modes.shapes().transpose() * cv * modes.shapes();
        let op = DlmOperator::new(&model, &s, modes.shapes(), &model.dlm, 0.0).unwrap();
        let root = crate::aero::ase::loads::root_rows(&model, &s, modes.shapes());
        let (u, rho, b) = (100.0, p.density_kg_m3, op.b_ref_m());
        let qd = 0.5 * rho * u * u;
        let (wa, za) = (model.actuator.omega_rad_s, model.actuator.zeta);
        let nx = ss.n_states();
        let zero = c64::new(0.0, 0.0);
        let mut worst = [[0.0f64; 5]; 2];
        let mut scale = [[0.0f64; 5]; 2];
        for (ik, &k) in op.table.k.iter().enumerate().filter(|(_, k)| **k <= 2.0) {
            let w = k * u / b;
            let iw = c64::new(0.0, w);
            let (q, g) = (&op.table.qhh[ik], &op.gust[ik]);
            let z = faer::Mat::from_fn(r, r, |i, j| {
                let diag = if i == j {
                    modes.omega_rad_s[i].powi(2) - w * w
                } else {
                    0.0
                };
                c64::new(diag, 0.0) + iw * cs[(i, j)] - q[(i, j)] * qd
            });
            let lu = z.partial_piv_lu();
            let servo = c64::new(wa * wa, 0.0) / c64::new(wa * wa - w * w, 2.0 * za * wa * w);
            let sa = faer::Mat::from_fn(nx, nx, |i, j| {
                (if i == j { iw } else { zero }) - c64::new(ss.a[(i, j)], 0.0)
            });
            let slu = sa.partial_piv_lu();
            for col in 0..2 {
                let (bt, wg) = if col == 0 {
                    (servo, 0.0)
                } else {
                    (zero, 1.0 / u)
                };
                let rhs = faer::Mat::from_fn(r, 1, |i, _| (q[(i, r)] * bt + g[(i, 0)] * wg) * qd);
                let eta = lu.solve(&rhs);
                let dot = |row: &dyn Fn(usize) -> f64| -> c64 {
                    (0..r).map(|i| eta[(i, 0)] * row(i)).sum()
                };
                let tip = dot(&|i| modes.shapes()[(eq, i)]);
                let hinge = ((0..r).map(|i| q[(r, i)] * eta[(i, 0)]).sum::<c64>()
                    + q[(r, r)] * bt
                    + g[(r, 0)] * wg)
                    * qd;
                let direct = [
                    tip,
                    hinge,
                    dot(&|i| root.0[i]),
                    dot(&|i| root.1[i]),
                    tip * (-w * w),
                ];
                let bb = faer::Mat::from_fn(nx, 1, |i, _| c64::new(ss.b[(i, col)], 0.0));
                let x = slu.solve(&bb);
                for (o, d) in direct.iter().enumerate() {
                    let h = (0..nx).map(|j| x[(j, 0)] * ss.c[(o, j)]).sum::<c64>() + ss.d[(o, col)];
                    worst[col][o] = worst[col][o].max((h - d).norm());
                    scale[col][o] = scale[col][o].max(d.norm());
                }
            }
        }
        let e = fit_err.max(eg);
        eprintln!(
            "fit errors: modal+flap {fit_err:.3e}, gust column {eg:.3e}, hinge rows {eh:.3e}"
        );
        for (col, input) in ["flap1", "gust"].iter().enumerate() {
            for (o, name) in names.iter().enumerate() {
                let rel = worst[col][o] / scale[col][o];
                eprintln!("{input} -> {name}: {rel:.3e} of max |H|");
                let bound = 3.0 * if o == 1 { e.max(eh) } else { e };
                assert!(rel < bound, "{input} -> {name}: {rel} vs {bound}");
            }
        }
    }

    /// The static check of the root loads: at k = 0 a steady gust (w_g/U uniform) on the
    /// flexible wing in static equilibrium, (Λ − qQ_ηη(0))η = qQ_ηg(0)/U with all 60 modes (a
    /// complete basis: the finite-element static solution), built here from the box-level
    /// Q_jj(0) and the spline. By force summation the root bending moment of the box lifts
    /// F_j = qΔc_p,j A_j (at their 1/4-chord points (x_j, y_j)) is Σ F_j y_j and the root torque
    /// about the elastic axis (nose up) −Σ F_j x_j (closed form on the rectangular wing); by mode
    /// displacement (the plant's route) EI v''(0) and GJ φ'(0) of the first element. The two
    /// differ only by the loads on the first element (its interpolant misses their fixed-end
    /// moment: at most Σ_{y_j < L₁} |F_j| L₁ for bending, Σ_{y_j < L₁} |F_j x_j| for torsion with
    /// linear φ): those bounds are the tolerance.
    #[test]
    fn dlm_root_loads_at_zero_frequency_are_the_box_lift_moments() {
        use crate::aero::dlm::{Numerator, Spline, Surface, Symmetry, aic};
        use faer::linalg::solvers::Solve;
        let model = dlm_goland();
        let s = assemble(&model);
        let modes = modal::solve(&s, Some(s.len())).unwrap();
        let r = modes.len();
        let surface = Surface::new(&model, &model.dlm).unwrap();
        let sp = Spline::new(&model, &s, &surface, modes.shapes());
        let qjj = aic(&surface.boxes, 0.0, 0.0, Symmetry::Wall, Numerator::Quartic).unwrap();
        let nb = surface.len();
        let (u, rho) = (100.0, 1.225);
        let qd = 0.5 * rho * u * u;
        // Δc_p per η (w_k/U = −∂z/∂x at k = 0) and per unit w_g (w_k/U = 1/U).
        let wm = faer::Mat::from_fn(nb, r, |j, c| -sp.slope_colloc[(j, c)]);
        let dm = faer::Mat::from_fn(nb, r, |i, j| {
            (0..nb).map(|l| qjj[(i, l)].re * wm[(l, j)]).sum::<f64>()
        });
        let dg: Vec<f64> = (0..nb)
            .map(|i| (0..nb).map(|l| qjj[(i, l)].re).sum::<f64>() / u)
            .collect();
        let z = faer::Mat::from_fn(r, r, |i, j| {
            let diag = if i == j {
                modes.omega_rad_s[i].powi(2)
            } else {
                0.0
            };
            diag - qd
                * (0..nb)
                    .map(|l| sp.z_load[(l, i)] * sp.area_m2[l] * dm[(l, j)])
                    .sum::<f64>()
        });
        let rhs = faer::Mat::from_fn(r, 1, |i, _| {
            qd * (0..nb)
                .map(|l| sp.z_load[(l, i)] * sp.area_m2[l] * dg[l])
                .sum::<f64>()
        });
        let eta = z.partial_piv_lu().solve(&rhs);
        let l1 = model.elements[0].length_m;
        let (mut m_fs, mut t_fs, mut dm_b, mut dt_b) = (0.0, 0.0, 0.0, 0.0);
        for (j, bx) in surface.boxes.iter().enumerate() {
            let dcp = dg[j] + (0..r).map(|c| dm[(j, c)] * eta[(c, 0)]).sum::<f64>();
            let f = qd * sp.area_m2[j] * dcp;
            let [x, y] = bx.load_point();
            m_fs += f * y;
            t_fs -= f * x;
            if y < l1 {
                dm_b += f.abs() * l1;
                dt_b += (f * x).abs();
            }
        }
        let root = crate::aero::ase::loads::root_rows(&model, &s, modes.shapes());
        let m_md: f64 = (0..r).map(|i| root.0[i] * eta[(i, 0)]).sum();
        let t_md: f64 = (0..r).map(|i| root.1[i] * eta[(i, 0)]).sum();
        eprintln!(
            "root bending moment: force summation {m_fs:.6e}, mode displacement {m_md:.6e} \
             (diff {:.2e}, bound {dm_b:.2e}); torque {t_fs:.6e} vs {t_md:.6e} (diff {:.2e}, \
             bound {dt_b:.2e})",
            (m_fs - m_md).abs(),
            (t_fs - t_md).abs()
        );
        assert!(m_fs > 0.0, "an upward gust bends the tip up");
        assert!((m_fs - m_md).abs() <= dm_b, "{m_fs} vs {m_md}");
        assert!((t_fs - t_md).abs() <= dt_b, "{t_fs} vs {t_md}");
    }

    /// The typed layout covers every state once, in order, with the state space's labels.
    #[test]
    fn layout_matches_the_state_space() {
        let model = goland();
        let mut opts = PlantOptions::new(123.3);
        opts.outputs = vec!["flap1.hinge_moment".into()];
        let p = plant(&model, &opts).unwrap();
        let ss = &p.state_space;
        assert_eq!(p.layout.n_states(), ss.n_states());
        assert_eq!(p.layout.labels(), ss.states);
        assert!(PlantLayout::new(p.layout.groups.clone()).is_ok());
        let n = p.modes.len();
        // 2 Wagner lags × n per segment, 2 Küssner per segment, 2 hinge lags for the flap.
        let nseg = p
            .layout
            .groups
            .iter()
            .filter(|g| matches!(g.kind, StateKind::GustLag { .. }))
            .count();
        assert_eq!(
            p.layout.aerodynamic_lag_states(),
            2 * n * nseg + 2 * nseg + 2
        );
        assert_eq!(p.layout.flap_states(), 2);
        let flaps = p.layout.flap_angles();
        assert_eq!(flaps.len(), 1);
        assert_eq!(ss.states[flaps[0].angle], "flap1.angle");
        assert_eq!(
            flaps[0].rate.map(|r| ss.states[r].as_str()),
            Some("flap1.rate")
        );
        assert!(serde_json::to_value(&p).is_ok());
    }

    /// Roger's layout: [η, η̇, x₁ … x_L], labels as the fit's plant gives them.
    #[test]
    fn roger_layout_matches_the_state_space() {
        let model = goland();
        let mut opts = PlantOptions::new(120.0);
        opts.modes = Some(4);
        opts.aerodynamics = PlantAero::roger();
        let p = plant(&model, &opts).unwrap();
        assert_eq!(p.layout.labels(), p.state_space.states);
        assert_eq!(
            p.layout.aerodynamic_lag_states(),
            4 * ROGER_DEFAULT_LAGS.len()
        );
        assert!(p.roger_fit.is_some());
    }

    /// Errors name the option fields, never flags.
    #[test]
    fn errors_name_option_fields() {
        let model = goland();
        let field = |opts: PlantOptions| match plant(&model, &opts) {
            Err(Error::Input(i)) => i.field,
            other => panic!("expected an input error, got {other:?}"),
        };
        assert_eq!(field(PlantOptions::new(0.0)), "speed_m_s");
        assert_eq!(
            field(PlantOptions {
                modes: Some(0),
                ..PlantOptions::new(100.0)
            }),
            "modes"
        );
        assert_eq!(
            field(PlantOptions {
                inputs: vec!["flap2".into()],
                ..PlantOptions::new(100.0)
            }),
            "inputs"
        );
        assert_eq!(
            field(PlantOptions {
                outputs: vec!["root.shear".into()],
                ..PlantOptions::new(100.0)
            }),
            "outputs"
        );
        assert_eq!(
            field(PlantOptions {
                discrete_dt_s: Some(-1.0),
                ..PlantOptions::new(100.0)
            }),
            "discrete_dt_s"
        );
        assert_eq!(
            field(PlantOptions {
                aerodynamics: PlantAero::Roger {
                    lags: vec![0.1, -1.0],
                    k_max: 2.0
                },
                ..PlantOptions::new(100.0)
            }),
            "lags"
        );
    }
}
