use std::path::PathBuf;

use flexwing::assembly::assemble;
use flexwing::{Error, modal, plot};
use serde_json::json;

use crate::common::{Options, check_outputs, load_model, print_json};

#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// Number of modes [default: all for models up to 60 DoFs, else 10].
    #[arg(long)]
    count: Option<usize>,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the mode table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Plot the mode shapes (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::from_path(p)?;
    }
    check_outputs(&[&a.csv, &a.plot], opts)?;
    let model = load_model(a.case.as_deref())?;
    let s = assemble(&model);
    let avail = modal::available(&s);
    let count = a
        .count
        .unwrap_or(if avail <= 60 { avail } else { 10.min(avail) });
    let spin = if s.len() > 2000 {
        Some(crate::common::spinner(
            opts,
            &format!("eigen solve of {} DoFs", s.len()),
        ))
    } else {
        None
    };
    let modes = opts.timed("modal analysis", || modal::solve(&s, Some(count)));
    if let Some(sp) = spin {
        sp.finish_and_clear();
    }
    let modes = modes?;
    if let Some(p) = &a.csv {
        modes.table().write_csv(p, opts.force)?;
    }
    if let Some(p) = &a.plot {
        plot::save(&plot::mode_shapes(&model, &s.dofs, &modes), p, opts.force)?;
    }
    let f = modes.f_hz();
    if a.json {
        let list: Vec<_> = (0..modes.len())
            .map(|i| {
                json!({
                    "index": i + 1,
                    "name": modes.names[i],
                    "omega_rad_s": modes.omega_rad_s[i],
                    "f_hz": f[i],
                    "label": modes.labels[i].as_str(),
                    "bending_fraction": modes.bending_fraction[i],
                    "torsion_fraction": modes.torsion_fraction[i],
                    "residual": modes.residuals[i],
                })
            })
            .collect();
        print_json(&json!({ "title": model.title, "dof_count": avail, "modes": list }));
    } else {
        println!(
            "{} — {} DoFs, {} nodes, span {} m",
            model.title,
            avail,
            model.node_count(),
            model.span_m()
        );
        println!(
            "{:>5}  {:<5} {:<8} {:>12} {:>10} {:>8} {:>8} {:>9}",
            "mode", "name", "label", "omega_rad_s", "f_hz", "bending", "torsion", "residual"
        );
        for i in 0..modes.len() {
            println!(
                "{:>5}  {:<5} {:<8} {:>12.4} {:>10.4} {:>8.3} {:>8.3} {:>9.1e}",
                i + 1,
                modes.names[i],
                modes.labels[i].as_str(),
                modes.omega_rad_s[i],
                f[i],
                modes.bending_fraction[i],
                modes.torsion_fraction[i],
                modes.residuals[i]
            );
        }
    }
    Ok(())
}
