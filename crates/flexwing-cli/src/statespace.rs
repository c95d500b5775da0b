use std::path::PathBuf;

use flexwing::statespace::{self, Coordinates};
use flexwing::time::{Hold, discretize};
use flexwing::{Error, InputError, io};

use crate::common::{ChannelArgs, Options, check_mode_count, check_outputs, prepare};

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
    check_outputs(&[&Some(a.out.clone())], opts)?;
    if let Some(dt) = a.discrete
        && !(dt > 0.0 && dt.is_finite())
    {
        return Err(
            InputError::new("--discrete", format!("sample time must be > 0 s, got {dt}")).into(),
        );
    }
    let p = prepare(a.case.as_deref(), &a.channels.inputs, &a.channels.outputs)?;
    let coords = match a.modes {
        Some(n) => {
            check_mode_count(n, &p.structure)?;
            Coordinates::Modal {
                modes: n,
                static_correction: a.static_correction,
            }
        }
        None => Coordinates::Physical,
    };
    let c = p.damping.viscous("a state-space model")?;
    let mut ss = statespace::build(&p.structure, c, &p.inputs, &p.outputs, coords)?;
    if let Some(dt) = a.discrete {
        ss = discretize(&ss, dt, Hold::Zoh);
    }
    io::write_state_space(&ss, &a.out, opts.force)?;
    println!(
        "{}: {} states, {} inputs ({}), {} outputs ({}){} -> {}",
        p.model.title,
        ss.n_states(),
        ss.inputs.len(),
        ss.inputs.join(", "),
        ss.outputs.len(),
        ss.outputs.join(", "),
        if ss.dt > 0.0 {
            format!(", discrete dt = {} s", ss.dt)
        } else {
            String::new()
        },
        a.out.display()
    );
    Ok(())
}
