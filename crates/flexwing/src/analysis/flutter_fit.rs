//! The rational-function fit the state-space flutter method builds its plant on: Roger's
//! (default) or Karpel's of the doublet-lattice table, or of the unsteady strip operator when
//! asked for (Jones' lags otherwise), with its options checked.

use super::flutter::{FlutterMethod, FlutterOptions};
use crate::aero::AeroOperator;
use crate::error::{Error, InputError};
use crate::model::{AeroTheory, Model};

/// Roger's fit, Karpel's fit and the summary of the one used.
pub(super) type Fits = (
    Option<(crate::aero::rfa::RogerFit, super::plant::RogerFitSummary)>,
    Option<crate::aero::rfa_ms::MinimumStateFit>,
    Option<super::plant::RfaSummary>,
);

/// The rational-function fit of the state-space method: Roger's (default) or Karpel's of the
/// doublet-lattice table, or of the unsteady strip operator when `rfa` asks for one (Jones' lags
/// otherwise). `rfa`, `lags` and `k_max` are refused where they would not be used.
pub(super) fn fit_for(
    options: &FlutterOptions,
    theory: AeroTheory,
    model: &Model,
    aero: &dyn AeroOperator,
) -> Result<Fits, Error> {
    use super::plant::{
        ROGER_DEFAULT_K_MAX, ROGER_DEFAULT_LAGS, ROGER_K_POINTS, RfaMethod, RfaSummary,
        RogerFitSummary, dlm_fit_grid,
    };
    let given = [
        ("rfa", options.rfa.is_some()),
        ("lags", options.lags.is_some()),
        ("k_max", options.k_max.is_some()),
    ];
    if options.method != FlutterMethod::Statespace {
        if let Some((field, _)) = given.iter().find(|g| g.1) {
            return Err(InputError::new(
                *field,
                "applies to the state-space method only (its rational-function fit)",
            )
            .hint("use the state-space method (`method` statespace), or drop it")
            .into());
        }
        return Ok((None, None, None));
    }
    let method = match theory {
        AeroTheory::Dlm => options.rfa.unwrap_or(RfaMethod::Roger),
        AeroTheory::Strip => match options.rfa {
            Some(m) => m,
            None => {
                if let Some((field, _)) = given.iter().find(|g| g.1) {
                    return Err(InputError::new(
                        *field,
                        "applies to a rational-function fit; strip theory's plant uses Jones' lags",
                    )
                    .hint("ask for a fit of the strip operator (`rfa` roger or karpel), or drop it")
                    .into());
                }
                return Ok((None, None, None));
            }
        },
    };
    let lags = options
        .lags
        .clone()
        .unwrap_or_else(|| ROGER_DEFAULT_LAGS.to_vec());
    let (ks, k_max) = match theory {
        AeroTheory::Dlm => {
            let table = &model.dlm.reduced_frequencies;
            let k_max = options
                .k_max
                .unwrap_or(ROGER_DEFAULT_K_MAX.min(table[table.len() - 1]));
            if !(k_max > 0.0 && k_max.is_finite()) {
                return Err(InputError::new("k_max", format!("must be > 0, got {k_max}")).into());
            }
            (dlm_fit_grid(table, k_max)?, k_max)
        }
        AeroTheory::Strip => {
            let k_max = options.k_max.unwrap_or(ROGER_DEFAULT_K_MAX);
            if !(k_max > 0.0 && k_max.is_finite()) {
                return Err(InputError::new("k_max", format!("must be > 0, got {k_max}")).into());
            }
            let last = (ROGER_K_POINTS - 1) as f64;
            let ks = (0..ROGER_K_POINTS)
                .map(|i| k_max * i as f64 / last)
                .collect();
            (ks, k_max)
        }
    };
    let n = aero.dim();
    match method {
        RfaMethod::Roger => {
            let fit = crate::aero::rfa::fit(aero, &ks, &lags)?;
            let summary = RfaSummary {
                method,
                states: lags.len() * n,
                max_rel_error: fit.max_rel_error,
                iterations: 1,
                converged: true,
                lags: lags.clone(),
                k_max,
                k_fitted: ks.clone(),
                roger_states: None,
                roger_max_rel_error: None,
            };
            let roger = RogerFitSummary {
                lags,
                k_max,
                k_fitted: ks,
                max_rel_error: fit.max_rel_error,
            };
            Ok((Some((fit, roger)), None, Some(summary)))
        }
        RfaMethod::Karpel => {
            use crate::aero::rfa_ms;
            let fit = rfa_ms::fit(aero, &ks, &lags, rfa_ms::MinimumStateOptions::default())?;
            let summary = RfaSummary {
                method,
                states: fit.lag_states(),
                max_rel_error: fit.max_rel_error,
                iterations: fit.iterations,
                converged: fit.converged,
                lags,
                k_max,
                k_fitted: ks,
                roger_states: Some(fit.roger_lag_states(0)),
                roger_max_rel_error: Some(fit.roger_max_rel_error),
            };
            Ok((None, Some(fit), Some(summary)))
        }
    }
}
