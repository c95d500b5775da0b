//! The rational-function plant of a tabulated or sampled aerodynamic operator, fitted once and
//! built at any flight condition: Roger's fit (with the doublet lattice's gust column,
//! hinge-moment rows and root loads when asked) or Karpel's minimum-state fit, on the case's
//! second-order servo. The fit depends on the modes and the reduced frequencies only, not on
//! the speed or the density (Â(k) = A(ik)/(ρU²)), so a sweep over speed or density — the
//! closed-loop boundary, the margins — fits once and builds a state space per point.
//!
//! [`PlantFamily`] is the plant of a case at any (U, ρ) whatever its aerodynamics: Jones'
//! strip plant ([`PlantBuilder`]) or a fitted one, as [`PlantAero`] resolves for the case.

use faer::c64;

use super::plant::{
    DlmLoadFits, PlantAero, PlantOptions, RfaMethod, RfaSummary, RogerFitSummary, dlm_fit,
    karpel_fit, roger_fit_with,
};
use crate::aero::ase::dlm_plant::{DlmInput, DlmLoads, DlmOutput, dlm_plant, fit_gust};
use crate::aero::ase::{PlantBuilder, PlantLayout};
use crate::aero::{PlantInput, PlantOutput, rfa};
use crate::assembly::{OutputChannel, Structure};
use crate::error::{Error, InputError};
use crate::modal::Modes;
use crate::model::Model;
use crate::statespace::StateSpace;

/// The fitted aerodynamics and the channels they carry.
enum Fitted {
    Karpel {
        fit: crate::aero::rfa_ms::MinimumStateFit,
        inputs: Vec<(rfa::RogerInput, String)>,
        outputs: Vec<rfa::RogerOutput>,
    },
    Roger {
        fit: rfa::RogerFit,
        inputs: Vec<(rfa::RogerInput, String)>,
        outputs: Vec<rfa::RogerOutput>,
    },
    /// Roger's fit of the doublet lattice with its gust column and load rows.
    RogerLoads {
        fit: rfa::RogerFit,
        loads: DlmLoads,
        inputs: Vec<(DlmInput, String)>,
        outputs: Vec<(DlmOutput, String)>,
    },
}

/// A rational-function plant fitted once ([`FittedPlant::new`]) and built at any (U, ρ)
/// ([`FittedPlant::build`]).
pub struct FittedPlant {
    fitted: Fitted,
    modes: Modes,
    /// Modal viscous damping Φᵀ C Φ.
    modal_damping: faer::Mat<f64>,
    servo: Option<rfa::Servo>,
    /// Flap columns of the fit (0 without flap channels).
    flaps: usize,
    lags: usize,
    /// Roger's fit summary (absent for Karpel's).
    pub summary: Option<RogerFitSummary>,
    pub rfa: RfaSummary,
    /// The gust column's and load rows' fit errors, when the plant has them.
    pub load_fits: Option<DlmLoadFits>,
}

impl FittedPlant {
    /// The fit over k = 0..k_max with the lag roots `lags` (`method`), with the plant channels
    /// `inputs` and `outputs`: force inputs and DoF outputs always; a doublet-lattice case adds
    /// its flap columns (flap commands, flap angles) on the case's second-order servo, its gust
    /// column (`gust`), its hinge-moment rows (`flapN.hinge_moment`) and the root loads (mode
    /// displacement, as strip theory's plant) ([`crate::aero::ase::dlm_plant`]). Default
    /// channels it cannot carry (strip Roger: gust, root loads, hinge moments, flaps; DLM:
    /// flaps on a hinge spring or a first-order servo) are dropped (`named` false); named ones
    /// are an error with the reason. With [`RfaMethod::Karpel`] the structural and flap
    /// channels on Karpel's minimum-state fit (its gust column and load rows are not fitted
    /// yet: named ones are refused, default ones dropped).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &Model,
        s: &Structure,
        modes: &Modes,
        cv: &faer::Mat<f64>,
        (lags, k_max, method): (&[f64], f64, RfaMethod),
        named: (bool, bool),
        inputs: &[PlantInput],
        outputs: &[PlantOutput],
    ) -> Result<FittedPlant, Error> {
        let (named_inputs, named_outputs) = named;
        // The lattice's table carries flap columns, a gust column and load rows: Roger's fit of
        // them extends the plant's channels.
        let dlm = model.aero_theory.tabulated();
        let unavailable = |ch: &dyn Fn() -> String, field: &str, hint: &str| {
            Error::from(
                InputError::new(
                    field,
                    format!("'{}' is not available with `aerodynamics` roger", ch()),
                )
                .hint(hint),
            )
        };
        let strip_hint = "Roger's fit covers the structural modes; use NODE.DOF channels or `aerodynamics` jones";
        // A flap on a hinge spring makes β a DoF with its own aerodynamic hinge moment in its
        // equation of motion, which Roger's plant does not carry; a first-order servo gives no
        // β̈ for the A₂ term.
        let flap_refusal = |f: usize| -> Option<String> {
            if model.flaps[f].hinge_stiffness_n_m_rad.is_some() {
                Some(format!(
                    "flap {} has a hinge_stiffness: its angle is a degree of freedom, whose hinge-moment equation the doublet-lattice plant does not carry yet",
                    f + 1
                ))
            } else if model.actuator.order != 2 {
                Some("the doublet-lattice flap plant needs a second-order actuator (order = 2): Roger's A₂ term needs the flap acceleration".into())
            } else {
                None
            }
        };
        let mut rin = Vec::new();
        for i in inputs {
            match i {
                PlantInput::Force { eq, label, sign } if *sign == 1.0 => {
                    rin.push((DlmInput::Roger(rfa::RogerInput::Force(*eq)), label.clone()))
                }
                PlantInput::Force { label, .. } => {
                    return Err(unavailable(
                        &|| label.clone(),
                        "inputs",
                        "a force positive down (section.h) is not in the doublet-lattice plant: use 1.v (positive up, = −F_h)",
                    ));
                }
                PlantInput::FlapCommand(f) if dlm => match flap_refusal(*f) {
                    None => {
                        rin.push((DlmInput::Roger(rfa::RogerInput::FlapCommand(*f)), i.label()))
                    }
                    Some(_) if !named_inputs => {}
                    Some(why) => return Err(unavailable(&|| i.label(), "inputs", &why)),
                },
                PlantInput::Gust if dlm => rin.push((DlmInput::Gust, i.label())),
                _ if !named_inputs => {}
                other => return Err(unavailable(&|| other.label(), "inputs", strip_hint)),
            }
        }
        let mut outs = Vec::new();
        for o in outputs {
            match o {
                PlantOutput::Dof {
                    eq,
                    quantity,
                    label,
                    sign,
                } => outs.push((
                    DlmOutput::Roger(rfa::RogerOutput::Dof(OutputChannel {
                        label: label.clone(),
                        eq: *eq,
                        quantity: *quantity,
                        sign: *sign,
                    })),
                    label.clone(),
                )),
                PlantOutput::FlapAngle(f) | PlantOutput::HingeMoment(f) if dlm => {
                    match flap_refusal(*f) {
                        None => outs.push((
                            match o {
                                PlantOutput::FlapAngle(_) => {
                                    DlmOutput::Roger(rfa::RogerOutput::FlapAngle {
                                        flap: *f,
                                        label: o.label(),
                                    })
                                }
                                _ => DlmOutput::HingeMoment(*f),
                            },
                            o.label(),
                        )),
                        Some(_) if !named_outputs => {}
                        Some(why) => return Err(unavailable(&|| o.label(), "outputs", &why)),
                    }
                }
                PlantOutput::RootBendingMoment if dlm => {
                    outs.push((DlmOutput::RootBendingMoment, o.label()))
                }
                PlantOutput::RootTorque if dlm => outs.push((DlmOutput::RootTorque, o.label())),
                _ if !named_outputs => {}
                other => return Err(unavailable(&|| other.label(), "outputs", strip_hint)),
            }
        }
        let gust = rin.iter().any(|(i, _)| *i == DlmInput::Gust);
        let hinge = outs
            .iter()
            .any(|(o, _)| matches!(o, DlmOutput::HingeMoment(_)));
        let loads_asked = gust
            || outs.iter().any(|(o, _)| {
                matches!(
                    o,
                    DlmOutput::HingeMoment(_)
                        | DlmOutput::RootBendingMoment
                        | DlmOutput::RootTorque
                )
            });
        let with_flaps = dlm
            && (hinge
                || rin
                    .iter()
                    .any(|(i, _)| matches!(i, DlmInput::Roger(rfa::RogerInput::FlapCommand(_))))
                || outs.iter().any(|(o, _)| {
                    matches!(o, DlmOutput::Roger(rfa::RogerOutput::FlapAngle { .. }))
                }));
        let modal_damping = modes.shapes().transpose() * cv * modes.shapes();
        let servo = with_flaps.then_some(rfa::Servo {
            omega_rad_s: model.actuator.omega_rad_s,
            zeta: model.actuator.zeta,
        });
        // The structural and flap channels alone (Roger's or Karpel's plant); the gust column
        // and the load rows only for Roger's fit of the doublet lattice.
        let roger_only = |rin: Vec<(DlmInput, String)>, outs: Vec<(DlmOutput, String)>| {
            let r_in: Vec<_> = rin
                .into_iter()
                .filter_map(|(i, l)| match i {
                    DlmInput::Roger(r) => Some((r, l)),
                    DlmInput::Gust => None,
                })
                .collect();
            let r_out: Vec<_> = outs
                .into_iter()
                .filter_map(|(o, _)| match o {
                    DlmOutput::Roger(r) => Some(r),
                    _ => None,
                })
                .collect();
            (r_in, r_out)
        };
        let common = |fitted: Fitted, flaps: usize, summary, rfa, load_fits| FittedPlant {
            fitted,
            modes: modes.clone(),
            modal_damping: modal_damping.clone(),
            servo,
            flaps,
            lags: lags.len(),
            summary,
            rfa,
            load_fits,
        };
        if method == RfaMethod::Karpel {
            if loads_asked && (named_inputs || named_outputs) {
                let named: Vec<String> = rin
                    .iter()
                    .filter(|(i, _)| *i == DlmInput::Gust)
                    .map(|(_, l)| l.clone())
                    .chain(
                        outs.iter()
                            .filter(|(o, _)| !matches!(o, DlmOutput::Roger(_)))
                            .map(|(_, l)| l.clone()),
                    )
                    .collect();
                if !named.is_empty() {
                    return Err(InputError::new(
                        if gust { "inputs" } else { "outputs" },
                        format!(
                            "'{}' is not available with Karpel's minimum-state fit: its gust column and load rows are fitted by Roger's method only",
                            named.join("', '")
                        ),
                    )
                    .hint("use `aerodynamics` roger (ase --aero roger) for gust inputs, hinge moments and root loads")
                    .into());
                }
            }
            let (inputs, outputs) = roger_only(rin, outs);
            let (fit, summary) = karpel_fit(model, s, modes, lags, k_max, with_flaps)?;
            let nf = if with_flaps { fit.flaps() } else { 0 };
            return Ok(common(
                Fitted::Karpel {
                    fit,
                    inputs,
                    outputs,
                },
                nf,
                None,
                summary,
                None,
            ));
        }
        let (fit, ks, op) = if dlm {
            let (fit, ks, op) = dlm_fit(model, s, modes, lags, k_max, with_flaps)?;
            (fit, ks, Some(op))
        } else {
            let (fit, ks) = roger_fit_with(model, s, modes, lags, k_max, with_flaps)?;
            (fit, ks, None)
        };
        let nf = if with_flaps { fit.flaps() } else { 0 };
        let summary = RogerFitSummary {
            lags: lags.to_vec(),
            k_max,
            k_fitted: ks.clone(),
            max_rel_error: fit.max_rel_error,
        };
        let mut rfa_summary = RfaSummary {
            method: RfaMethod::Roger,
            states: lags.len() * (modes.len() + nf),
            max_rel_error: fit.max_rel_error,
            iterations: 1,
            converged: true,
            lags: lags.to_vec(),
            k_max,
            k_fitted: ks.clone(),
            roger_states: None,
            roger_max_rel_error: None,
        };
        if !loads_asked {
            let (inputs, outputs) = roger_only(rin, outs);
            return Ok(common(
                Fitted::Roger {
                    fit,
                    inputs,
                    outputs,
                },
                nf,
                Some(summary),
                rfa_summary,
                None,
            ));
        }
        let op = op.expect("only a doublet-lattice case has load channels");
        // Â = −½ Q at the fitted k (the table's own nodes).
        let nodes: Vec<usize> = ks
            .iter()
            .map(|k| {
                op.table
                    .k
                    .iter()
                    .position(|t| t == k)
                    .expect("a table node")
            })
            .collect();
        let n = modes.len();
        let half = |m: &faer::Mat<c64>, rows: std::ops::Range<usize>, cols: usize| {
            faer::Mat::from_fn(rows.len(), cols, |i, j| m[(rows.start + i, j)] * (-0.5))
        };
        let mut loads = DlmLoads {
            root: crate::aero::ase::loads::root_rows(model, s, modes.shapes()),
            ..DlmLoads::default()
        };
        let mut report = DlmLoadFits::default();
        if gust {
            let samples: Vec<_> = nodes.iter().map(|&i| half(&op.gust[i], 0..n, 1)).collect();
            let g = fit_gust(&samples, &ks, lags)?;
            report.gust_max_rel_error = Some(g.max_rel_error);
            loads.gust = Some(g);
            // The gust column's own lag states.
            rfa_summary.states += lags.len();
        }
        if hinge {
            let rows = n..n + nf;
            let samples: Vec<_> = nodes
                .iter()
                .map(|&i| half(&op.table.qhh[i], rows.clone(), n + nf))
                .collect();
            let h = rfa::fit_samples(&samples, &ks, lags, fit.b_ref_m)?;
            let mut worst = h.max_rel_error;
            if gust {
                let samples: Vec<_> = nodes
                    .iter()
                    .map(|&i| half(&op.gust[i], rows.clone(), 1))
                    .collect();
                let hg = fit_gust(&samples, &ks, lags)?;
                worst = worst.max(hg.max_rel_error);
                loads.hinge_gust = Some(hg);
            }
            report.hinge_max_rel_error = Some(worst);
            loads.hinge = Some(h);
        }
        Ok(common(
            Fitted::RogerLoads {
                fit,
                loads,
                inputs: rin,
                outputs: outs,
            },
            nf,
            Some(summary),
            rfa_summary,
            Some(report),
        ))
    }

    /// The plant at speed `u` (m/s) and density `rho` (kg/m³), with its state layout.
    pub fn build(&self, u: f64, rho: f64) -> Result<(StateSpace, PlantLayout), Error> {
        let (modes, cs, servo, nf) = (&self.modes, &self.modal_damping, self.servo, self.flaps);
        match &self.fitted {
            Fitted::Karpel {
                fit,
                inputs,
                outputs,
            } => Ok((
                fit.plant_with_flaps(modes, cs, u, rho, servo, inputs, outputs)?,
                PlantLayout::karpel(modes, self.lags, nf),
            )),
            Fitted::Roger {
                fit,
                inputs,
                outputs,
            } => Ok((
                fit.plant_with_flaps(modes, cs, u, rho, servo, inputs, outputs)?,
                PlantLayout::roger_flaps(modes, self.lags, nf),
            )),
            Fitted::RogerLoads {
                fit,
                loads,
                inputs,
                outputs,
            } => dlm_plant(fit, loads, modes, cs, u, rho, servo, inputs, outputs),
        }
    }
}

/// The plant of a case at any flight condition, whatever its aerodynamics: Jones' strip plant
/// or a fitted one ([`PlantAero::resolved`] for the case), with fixed channels.
pub enum PlantFamily {
    Jones {
        builder: Box<PlantBuilder>,
        inputs: Vec<PlantInput>,
        outputs: Vec<PlantOutput>,
    },
    Fitted(Box<FittedPlant>),
}

impl PlantFamily {
    /// The family of `model` with the aerodynamics `aero` (resolved for the case) and the
    /// channels `inputs`/`outputs`, all named (a channel the plant cannot carry is an error).
    pub fn new(
        model: &Model,
        s: &Structure,
        modes: &Modes,
        cv: &faer::Mat<f64>,
        aero: &PlantAero,
        inputs: Vec<PlantInput>,
        outputs: Vec<PlantOutput>,
    ) -> Result<PlantFamily, Error> {
        match aero.resolved(model) {
            PlantAero::Jones | PlantAero::Default => Ok(PlantFamily::Jones {
                builder: Box::new(PlantBuilder::new(model, s, modes, cv)?),
                inputs,
                outputs,
            }),
            PlantAero::Roger { lags, k_max } | PlantAero::Karpel { lags, k_max } => {
                // A flap on a hinge spring is a degree of freedom with its own hinge-moment
                // equation, which the fitted plant does not carry: held by a servo, or left
                // out, it would be another wing than the case's.
                if let Some(f) = model
                    .flaps
                    .iter()
                    .position(|f| f.hinge_stiffness_n_m_rad.is_some())
                {
                    return Err(InputError::new(
                        "flap.hinge_stiffness",
                        format!(
                            "flap {} has a hinge_stiffness: its angle is a degree of freedom whose hinge-moment equation the rational-function plant does not carry yet (the closed loop and the gust response build that plant for this case)",
                            f + 1
                        ),
                    )
                    .hint("p-k and k carry the hinge-spring flap (flutter --method pk) in open loop; or hold the flap on its servo (drop hinge_stiffness)")
                    .into());
                }
                let method = match aero.resolved(model) {
                    PlantAero::Karpel { .. } => RfaMethod::Karpel,
                    _ => RfaMethod::Roger,
                };
                Ok(PlantFamily::Fitted(Box::new(FittedPlant::new(
                    model,
                    s,
                    modes,
                    cv,
                    (&lags, k_max, method),
                    (true, true),
                    &inputs,
                    &outputs,
                )?)))
            }
        }
    }

    /// The plant's state space at (U, ρ).
    pub fn at(&self, u: f64, rho: f64) -> Result<StateSpace, Error> {
        match self {
            PlantFamily::Jones {
                builder,
                inputs,
                outputs,
            } => builder.build(u, rho, inputs, outputs),
            PlantFamily::Fitted(f) => Ok(f.build(u, rho)?.0),
        }
    }

    /// The plant's state space at (U, ρ) with its state layout (the flap angle and rate
    /// states a limited actuator clips).
    pub fn at_with_layout(&self, u: f64, rho: f64) -> Result<(StateSpace, PlantLayout), Error> {
        match self {
            PlantFamily::Jones {
                builder,
                inputs,
                outputs,
            } => {
                let built = builder.build_plant(u, rho, inputs, outputs)?;
                Ok((built.state_space, built.layout))
            }
            PlantFamily::Fitted(f) => f.build(u, rho),
        }
    }

    /// The fit's summary, for a fitted plant.
    pub fn rfa(&self) -> Option<&RfaSummary> {
        match self {
            PlantFamily::Jones { .. } => None,
            PlantFamily::Fitted(f) => Some(&f.rfa),
        }
    }
}

/// [`PlantOptions`]' named-channel flags: whether the inputs and outputs were named (else the
/// defaults, of which a fitted plant drops what it cannot carry).
pub(super) fn named(opts: &PlantOptions) -> (bool, bool) {
    (!opts.inputs.is_empty(), !opts.outputs.is_empty())
}
