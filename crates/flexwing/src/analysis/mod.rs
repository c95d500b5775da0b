//! The analyses, one library call each: what the CLI, the report, the sweep and (next) the Python
//! package run. Each takes the validated [`Model`] and a typed options struct whose `Default` is
//! the documented default, and returns a typed, serde-serialisable result; warnings travel in the
//! result, never only on stderr.
//!
//! - [`aero_tables`]: the doublet-lattice boxes, Q_hh(k) and Q_jj(k) of a case (`flexwing aero`);
//! - [`flutter`]: p-k, k and state-space flutter with divergence, at one density or over a
//!   density/altitude boundary;
//! - [`closed_loop`], [`control`], [`margins`]: the closed loop with a controller, the LQG
//!   design, the stability margins at the actuator input over speed;
//! - [`gust_response`]: the closed-loop response of the plant and a controller to gusts (1-cos,
//!   von Kármán turbulence) with actuator position and rate limits;
//! - [`plant`]: the aeroservoelastic plant (state space, poles, typed state layout) at one
//!   flight condition;
//! - [`structural`]: modes, state space, frequency response and time simulation of the
//!   structure, with the automatic modal switch of large models.
//!
//! The one `START:STOP:N[:lin|:log]` range parser of every flag and sweep axis is
//! [`crate::grid`].
//!
//! Option and error vocabulary: errors name the option field (`modes`, `density_kg_m3`), never
//! a command-line flag; the CLI translates field names into its flags
//! ([`crate::error::InputError::field`]).

pub mod aero_tables;
pub mod closed_loop;
pub mod control;
pub mod fitted_plant;
pub mod flutter;
mod flutter_fit;
pub mod gust_response;
mod loop_plants;
pub mod margins;
pub mod plant;
mod stability;
pub mod structural;

use crate::assembly::Structure;
use crate::error::{Error, InputError};
use crate::model::{Model, isa_density};

/// Modes of a modal analysis (flutter, the aeroservoelastic plant) when none are asked for: the
/// lowest 10, or all when the model has fewer.
pub const DEFAULT_MODES: usize = 10;

/// Speed tolerance (m/s) to which flutter crossings are refined (bisection on the bracket).
pub const FLUTTER_TOLERANCE_M_S: f64 = 1e-3;

/// Sea-level ISA density (kg/m³), the density of a case without `[aero]`.
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.225;

/// Altitudes (m) of the ISA model [`isa_density`] covers.
pub const ISA_ALTITUDE_RANGE_M: (f64, f64) = (-500.0, 20_000.0);

/// The mode count of an analysis: `requested`, or [`DEFAULT_MODES`] (all when fewer); refused
/// when 0 or more than the model's free DoFs.
pub fn mode_count(requested: Option<usize>, s: &Structure) -> Result<usize, Error> {
    let avail = crate::modal::available(s);
    let n = requested.unwrap_or(avail.min(DEFAULT_MODES));
    if n == 0 || n > avail {
        return Err(InputError::new(
            "modes",
            format!("{n} modes requested, the model has {avail} free DoFs"),
        )
        .hint(format!("use 1..={avail}"))
        .into());
    }
    Ok(n)
}

/// Where the air density of an analysis comes from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Air {
    /// This density (kg/m³), ≥ 0.
    Density(f64),
    /// The ISA standard atmosphere at this geopotential altitude (m), −500 to 20 000 m.
    Altitude(f64),
}

impl Air {
    /// The density (kg/m³); an input error names the field (`density_kg_m3`, `altitude_m`).
    pub fn density_kg_m3(self) -> Result<f64, Error> {
        match self {
            Air::Density(r) if r >= 0.0 && r.is_finite() => Ok(r),
            Air::Density(r) => {
                Err(InputError::new("density_kg_m3", format!("must be >= 0 kg/m³, got {r}")).into())
            }
            Air::Altitude(h) if (ISA_ALTITUDE_RANGE_M.0..=ISA_ALTITUDE_RANGE_M.1).contains(&h) => {
                Ok(isa_density(h))
            }
            Air::Altitude(h) => Err(InputError::new(
                "altitude_m",
                format!(
                    "must be within {}..{} m, got {h}",
                    ISA_ALTITUDE_RANGE_M.0, ISA_ALTITUDE_RANGE_M.1
                ),
            )
            .into()),
        }
    }
}

/// The one density resolver: `air` when given, else the case's `[aero]` density, else sea level.
pub fn density_kg_m3(air: Option<Air>, model: &Model) -> Result<f64, Error> {
    match air {
        Some(a) => a.density_kg_m3(),
        None => Ok(model
            .flight
            .map_or(SEA_LEVEL_DENSITY_KG_M3, |f| f.density_kg_m3)),
    }
}

/// A flight speed (m/s) checked against the bounds every analysis uses.
pub fn check_speed(field: &str, speed_m_s: f64) -> Result<f64, Error> {
    use crate::model::{MAX_SPEED_M_S, MIN_SPEED_M_S};
    if (MIN_SPEED_M_S..=MAX_SPEED_M_S).contains(&speed_m_s) {
        return Ok(speed_m_s);
    }
    Err(InputError::new(
        field,
        format!("speed must be within {MIN_SPEED_M_S}..={MAX_SPEED_M_S} m/s, got {speed_m_s}"),
    )
    .hint("a finite flight speed, e.g. 100 m/s")
    .into())
}
