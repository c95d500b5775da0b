//! The plant a controller closes the loop on: the one the case's theory builds
//! ([`super::plant::PlantAero::Default`]: Jones' strip plant, or the fit of a tabulated
//! operator), with exactly the controller's channels — its outputs as plant inputs, its inputs
//! as plant outputs, by canonical label — prepared once (structure, modes, damping, the fit) and
//! built at any speed and density for the closed-loop sweep, the margins and the gust response.

use faer::Mat;

use super::closed_loop::{ClosedLoopOptions, controller_error};
use super::fitted_plant::PlantFamily;
use super::{check_speed, density_kg_m3, mode_count};
use crate::aero::ase::{PlantInput, PlantOutput};
use crate::assembly::assemble;
use crate::assembly::channels::canonical_label;
use crate::damping::damping_matrix;
use crate::error::{Error, InputError};
use crate::modal;
use crate::model::Model;
use crate::statespace::StateSpace;

/// The plant a controller closes the loop on, at any (U, ρ): the one the case's theory builds,
/// with the controller's channels (all named: a channel the plant cannot carry is refused, as
/// the closed loop's user sees it).
pub(super) fn controller_plant(
    model: &Model,
    s: &crate::assembly::Structure,
    modes: &modal::Modes,
    cv: &Mat<f64>,
    inputs: Vec<PlantInput>,
    outputs: Vec<PlantOutput>,
) -> Result<PlantFamily, Error> {
    PlantFamily::new(
        model,
        s,
        modes,
        cv,
        &super::plant::PlantAero::Default,
        inputs,
        outputs,
    )
    .map_err(controller_channel_error)
}

/// A plant's refusal of a channel, named as the closed loop's user sees it: the plant's inputs
/// are the controller's outputs, its outputs the controller's inputs.
fn controller_channel_error(e: Error) -> Error {
    match e {
        Error::Input(mut i) if i.field == "inputs" || i.field == "outputs" => {
            i.field = if i.field == "inputs" {
                "controller.outputs"
            } else {
                "controller.inputs"
            }
            .into();
            i.message = i
                .message
                .replace(" with `aerodynamics` roger", " in this case's plant");
            Error::Input(i)
        }
        e => e,
    }
}

/// The plant of a closed-loop sweep at any speed, with exactly the controller's channels (its
/// outputs as plant inputs, its inputs as plant outputs, by canonical label): the structure,
/// modes and damping prepared once.
pub(super) struct LoopPlants {
    /// The case's plant at any (U, ρ): Jones' strip plant or the fit of a tabulated operator,
    /// as the theory builds it ([`super::plant::PlantAero::Default`]).
    pub(super) family: PlantFamily,
    pub(super) controller_inputs: Vec<String>,
    pub(super) controller_outputs: Vec<String>,
    pub(super) rho: f64,
    pub(super) speeds: Vec<f64>,
    /// The plant's structural modes (the branches start from them).
    pub(super) modes: modal::Modes,
    /// Reference semichord (m) of the branches' reduced frequencies.
    pub(super) b_ref_m: f64,
    /// The flap-mode branches (flaps on a hinge spring).
    pub(super) flap_branches: Vec<crate::aero::ase::BranchStart>,
    /// The modal basis's warnings.
    pub(super) warnings: Vec<String>,
}

impl LoopPlants {
    pub(super) fn new(
        model: &Model,
        controller: &StateSpace,
        options: &ClosedLoopOptions,
    ) -> Result<LoopPlants, Error> {
        let flight = model.flight.unwrap_or_default();
        let speeds = match &options.speeds_m_s {
            Some(v) => v.clone(),
            None => flight.speeds_m_s(),
        };
        if speeds.len() < 2 || speeds.windows(2).any(|w| w[1] <= w[0]) {
            return Err(InputError::new("speeds_m_s", "at least two ascending speeds").into());
        }
        for &u in &speeds {
            check_speed("speeds_m_s", u)?;
        }
        let rho = density_kg_m3(options.air, model)?;
        let s = assemble(model);
        let n = mode_count(options.modes, &s)?;
        let (inputs, outputs) = channels(model, &s, controller)?;
        let c = damping_matrix(&s, &model.damping)?;
        let modes = modal::solve(&s, Some(n))?;
        let cv = c.viscous("the closed loop")?;
        let family = controller_plant(model, &s, &modes, cv, inputs, outputs)?;
        let mut warnings = modes.warnings.clone();
        warnings.extend(family.rfa().and_then(super::plant::RfaSummary::warning));
        Ok(LoopPlants {
            family,
            controller_inputs: controller.inputs.clone(),
            controller_outputs: controller.outputs.clone(),
            rho,
            speeds,
            warnings,
            modes,
            flap_branches: crate::aero::ase::flap_branch_starts(model),
            b_ref_m: model
                .segments
                .iter()
                .find_map(|s| s.aero)
                .map_or(1.0, |a| a.semichord_m()),
        })
    }

    /// The plant at `u` (m/s), labelled as the controller spells its channels.
    pub(super) fn at(&self, u: f64) -> Result<StateSpace, Error> {
        self.at_density(u, self.rho)
    }

    /// The plant at `u` (m/s) and density `rho` (kg/m³): the branch start sweeps the density.
    pub(super) fn at_density(&self, u: f64, rho: f64) -> Result<StateSpace, Error> {
        let mut p = self.family.at(u, rho)?;
        // Built in the controller's order; the plant's own labels may differ from the
        // controller's spelling (`tip.phi` is the plant's `21.phi.disp`).
        p.inputs = self.controller_outputs.clone();
        p.outputs = self.controller_inputs.clone();
        Ok(p)
    }
}

pub(super) fn channels(
    model: &Model,
    s: &crate::assembly::Structure,
    controller: &StateSpace,
) -> Result<(Vec<PlantInput>, Vec<PlantOutput>), Error> {
    let inputs: Vec<PlantInput> = controller
        .outputs
        .iter()
        .map(|l| {
            PlantInput::parse(&canonical_label(l), model, s).map_err(|e| {
                controller_error(
                    "controller.outputs",
                    format!("`{l}` is not a plant input: {}", e.message),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let outputs: Vec<PlantOutput> = controller
        .inputs
        .iter()
        .map(|l| {
            PlantOutput::parse(&canonical_label(l), model, s).map_err(|e| {
                controller_error(
                    "controller.inputs",
                    format!("`{l}` is not a plant output: {}", e.message),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((inputs, outputs))
}
