use std::path::PathBuf;

use flexwing::analysis::Air;
use flexwing::analysis::plant::{PlantAero, PlantOptions};
use flexwing::{Error, InputError, io};

use crate::common::outln;
use crate::common::{
    Options, PlantChannelArgs, check_named_outputs, cli_vocabulary, load_model, locate_in_case,
};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AeroArg {
    Jones,
    Roger,
    /// Karpel's minimum-state fit: the same channels as roger with L lag states in all.
    Karpel,
}

#[derive(clap::Args)]
#[command(after_help = "CHANNELS:
  inputs:  flapN (flap N command, rad), gust (vertical gust velocity, m/s, up), NODE.DOF (force)
  outputs: NODE.DOF[.disp|.vel|.acc], flapN (flap angle, rad), root.bending_moment, root.torque (N*m)
  defaults: every flap command and the gust in; tip.v.acc, tip.phi, every flap angle,
            root.bending_moment and root.torque out (as --input/--output say)

EXAMPLE:
  flexwing ase examples/goland_wing.toml --speed 123 --modes 8 --out plant.mat")]
pub struct Args {
    /// Case file (TOML) with aerodynamic segments, [[flap]] and [actuator].
    case: Option<PathBuf>,
    /// Flight speed U (m/s).
    #[arg(long, allow_hyphen_values = true)]
    speed: f64,
    /// Air density (kg/m³) [default: the case's].
    #[arg(long, conflicts_with = "altitude", allow_hyphen_values = true)]
    density: Option<f64>,
    /// ISA geopotential altitude (m), instead of --density.
    #[arg(long, allow_hyphen_values = true)]
    altitude: Option<f64>,
    /// Modes in the structural basis [default: 10, or all if fewer].
    #[arg(long)]
    modes: Option<usize>,
    #[command(flatten)]
    channels: PlantChannelArgs,
    /// Time-domain aerodynamics: Jones' two-lag C(k) per strip (with flaps and gust), or Roger's
    /// rational-function fit of the modal aerodynamic matrix (structure and force inputs only),
    /// or Karpel's minimum-state fit of the same matrix (L lag states in all, not L per column)
    /// [default: jones; roger with theory = "dlm", the fit of the doublet-lattice table].
    #[arg(long, value_enum)]
    aero: Option<AeroArg>,
    /// With --aero roger or karpel: the lag roots (reduced, comma-separated)
    /// [default: 0.1,0.3,0.6,1.0].
    #[arg(long, value_delimiter = ',')]
    lags: Option<Vec<f64>>,
    /// With --aero roger or karpel: the highest reduced frequency of the fit's k grid (41 points
    /// from 0; the table's nodes with theory = "dlm") [default: 2].
    #[arg(long)]
    k_max: Option<f64>,
    /// Discretize with this sample time (s) by zero-order hold.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    discrete: Option<f64>,
    #[command(flatten)]
    reduce: crate::control::ReduceArgs,
    /// Output file: .json, .npz or .mat.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    io::export::ExportFormat::from_path(&a.out)?;
    check_named_outputs(&[("--out", &Some(a.out.clone()))], opts)?;
    let model = load_model(a.case.as_deref())?;
    // Without --aero, the plant the case's theory builds (the library decides: Jones' lags for
    // strip theory, Roger's fit of a tabulated operator).
    let aero = a.aero.unwrap_or(match PlantAero::Default.resolved(&model) {
        PlantAero::Jones | PlantAero::Default => AeroArg::Jones,
        PlantAero::Roger { .. } => AeroArg::Roger,
        PlantAero::Karpel { .. } => AeroArg::Karpel,
    });
    // Roger's settings are refused with Jones' lags rather than ignored in silence.
    if aero == AeroArg::Jones {
        for (flag, given) in [("--lags", a.lags.is_some()), ("--k-max", a.k_max.is_some())] {
            if given {
                return Err(
                    InputError::new(flag, "applies to --aero roger or karpel only")
                        .hint(format!("add --aero roger (or karpel), or drop {flag}"))
                        .into(),
                );
            }
        }
    }
    crate::control::check_reduce(&a.reduce, a.discrete)?;
    let options = PlantOptions {
        speed_m_s: a.speed,
        air: match (a.density, a.altitude) {
            (Some(r), _) => Some(Air::Density(r)),
            (None, Some(h)) => Some(Air::Altitude(h)),
            (None, None) => None,
        },
        modes: a.modes,
        inputs: a.channels.inputs.clone(),
        outputs: a.channels.outputs.clone(),
        aerodynamics: {
            let lags = a
                .lags
                .clone()
                .unwrap_or_else(|| flexwing::analysis::plant::ROGER_DEFAULT_LAGS.to_vec());
            let k_max = a
                .k_max
                .unwrap_or(flexwing::analysis::plant::ROGER_DEFAULT_K_MAX);
            match aero {
                AeroArg::Jones => PlantAero::Jones,
                AeroArg::Roger => PlantAero::Roger { lags, k_max },
                AeroArg::Karpel => PlantAero::Karpel { lags, k_max },
            }
        },
        discrete_dt_s: a.discrete,
    };
    let p = opts.timed("plant", || {
        flexwing::analysis::plant::plant(&model, &options)
            .map_err(|e| locate_in_case(a.case.as_deref(), cli_vocabulary(e)))
    })?;
    if let Some(fit) = &p.roger_fit {
        outln!(
            "Roger fit over k = 0..{}: {} lags, max error {:.3e} of max |Q| ({} reduced frequencies{})",
            fit.k_max,
            fit.lags.len(),
            fit.max_rel_error,
            fit.k_fitted.len(),
            if model.aero_theory.tabulated() {
                " of the doublet-lattice table"
            } else {
                ""
            }
        )?;
    }
    if let Some(l) = &p.load_fits {
        let part = |name: &str, e: Option<f64>| e.map(|e| format!("{name} {e:.3e}"));
        let parts: Vec<String> = [
            part("gust column", l.gust_max_rel_error),
            part("hinge-moment rows", l.hinge_max_rel_error),
        ]
        .into_iter()
        .flatten()
        .collect();
        if !parts.is_empty() {
            outln!(
                "Roger fit of the load channels (max error of their own max |Q|): {}",
                parts.join(", ")
            )?;
        }
    }
    if let Some(fit) = p.rfa.as_ref().filter(|f| f.roger_states.is_some()) {
        outln!(
            "Karpel minimum-state fit over k = 0..{}: {} lags, {} lag states (Roger: {}), max error {:.3e} of max |Q| (Roger with the same lags: {:.3e}), {} iterations{} ({} reduced frequencies{})",
            fit.k_max,
            fit.lags.len(),
            fit.states,
            fit.roger_states.unwrap_or(0),
            fit.max_rel_error,
            fit.roger_max_rel_error.unwrap_or(f64::NAN),
            fit.iterations,
            if fit.converged { "" } else { ", NOT converged" },
            fit.k_fitted.len(),
            if model.aero_theory.tabulated() {
                " of the doublet-lattice table"
            } else {
                ""
            }
        )?;
    }
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    let (reduced, _) = crate::control::reduce(p.state_space.clone(), &a.reduce)?;
    let ss = &reduced;
    io::write_state_space(ss, &a.out, opts.force)?;
    outln!(
        "{} at U = {} m/s, ρ = {:.4} kg/m³: {} states ({}{} modes, {} aerodynamic lags, {} flap and actuator), {} -> {}",
        model.title,
        a.speed,
        p.density_kg_m3,
        ss.n_states(),
        if a.reduce.reduce.is_some() {
            format!("reduced from {}: ", p.state_space.n_states())
        } else {
            String::new()
        },
        p.modes.len(),
        p.layout.aerodynamic_lag_states(),
        p.layout.flap_states(),
        ss.channel_summary(),
        a.out.display()
    )?;
    let show = |p: flexwing::faer::c64| {
        format!(
            "{:.4} {:+.4}i (ζ = {:.5}, {:.3} Hz)",
            p.re,
            p.im,
            -p.re / p.norm(),
            p.im / (2.0 * std::f64::consts::PI)
        )
    };
    let unstable = p.unstable_poles;
    match (p.least_damped, p.rightmost) {
        (Some(l), Some(r)) => {
            let (l, r) = (l.value(), r.value());
            outln!(
                "  {unstable} unstable poles; least-damped oscillatory pole (smallest ζ = −Re λ/|λ|, Im λ > 0) {}",
                show(l)
            )?;
            if r != l {
                outln!(
                    "  rightmost oscillatory pole (largest Re λ, slowest decay) {}",
                    show(r)
                )?;
            }
        }
        _ => outln!("  {unstable} unstable poles")?,
    }
    Ok(())
}
