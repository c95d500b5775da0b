use std::path::PathBuf;

use flexwing::statespace::{self, Coordinates};
use flexwing::time::{self, Hold};
use flexwing::{Error, InputError, io};

use crate::common::outln;
use crate::common::{ChannelArgs, Options, check_named_outputs, prepare};

#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    #[command(flatten)]
    channels: ChannelArgs,
    /// Modal coordinates over the first N modes (physical coordinates when omitted).
    #[arg(long)]
    modes: Option<usize>,
    /// With --modes: add the truncated modes' static flexibility to D (displacement outputs).
    #[arg(long)]
    static_correction: bool,
    /// Discretize with this sample time (s) by zero-order hold.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    discrete: Option<f64>,
    /// Output file: .json, .npz or .mat.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    io::export::ExportFormat::from_path(&a.out)?;
    check_named_outputs(&[("--out", &Some(a.out.clone()))], opts)?;
    if let Some(dt) = a.discrete
        && !(dt > 0.0 && dt.is_finite())
    {
        return Err(
            InputError::new("--discrete", format!("sample time must be > 0 s, got {dt}")).into(),
        );
    }
    let p = prepare(a.case.as_deref(), &a.channels.inputs, &a.channels.outputs)?;
    let modes = p.superposition_modes(a.modes)?;
    if a.static_correction && modes.is_none() {
        return Err(InputError::new(
            "--static-correction",
            "needs modal coordinates: a physical-coordinate model has no truncated modes to correct",
        )
        .hint("add --modes N, or drop --static-correction")
        .into());
    }
    let ss = match a.discrete {
        // Exact mode by mode at any mesh and sample time (time::decoupled).
        Some(dt) => {
            let d = p.decoupled(modes, a.static_correction, "a state-space model")?;
            time::discretize_decoupled(&d, dt, Hold::Zoh)?
        }
        None => match modes {
            Some(n) => {
                p.modal_state_space(n, a.static_correction, "a state-space model")?
                    .0
            }
            None => {
                let c = p.viscous("a state-space model")?;
                statespace::build(
                    &p.structure,
                    c,
                    &p.inputs,
                    &p.outputs,
                    Coordinates::Physical,
                )?
            }
        },
    };
    io::write_state_space(&ss, &a.out, opts.force)?;
    outln!(
        "{}: {} states, {} -> {}",
        p.model.title,
        ss.n_states(),
        ss.channel_summary(),
        a.out.display()
    )?;
    Ok(())
}
