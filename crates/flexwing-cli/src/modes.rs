use std::path::PathBuf;

use flexwing::assembly::assemble;
use flexwing::{Error, modal, plot};
use serde_json::json;

use crate::common::outln;
use crate::common::{Options, check_named_outputs, load_model, try_print_json};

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
    /// Eigensolver: dense (all modes), lanczos (lowest modes, sparse) or auto (dense up to 600
    /// DoFs or when more than a quarter of the modes are wanted).
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
    /// How Lanczos applies (K − σM)⁻¹: statics (exact cantilever flexibility, σ = 0), factor
    /// (sparse Cholesky/LU of K − σM) or auto (statics when σ = 0).
    #[arg(long, value_enum, default_value_t = InverseArg::Auto)]
    inverse: InverseArg,
    /// Lanczos shift as a frequency (Hz): returns the lowest modes above it (a sparse LU of K − σM),
    /// numbered and named from the shift (1B = the first bending mode above it); auto takes
    /// Lanczos, --solver dense is refused.
    #[arg(long, value_name = "HZ", default_value_t = 0.0)]
    shift_hz: f64,
    /// Lanczos convergence: relative residual of each pair in the inverse problem.
    #[arg(long, default_value_t = 1e-12)]
    tol: f64,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SolverArg {
    Auto,
    Dense,
    Lanczos,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum InverseArg {
    Auto,
    Statics,
    Factor,
}

impl Args {
    fn modal_options(&self) -> Result<modal::ModalOptions, Error> {
        if !(self.tol > 0.0 && self.tol < 1.0) {
            return Err(flexwing::InputError::new(
                "--tol",
                format!("must be in (0, 1), got {}", self.tol),
            )
            .into());
        }
        if !(self.shift_hz.is_finite() && self.shift_hz >= 0.0) {
            return Err(flexwing::InputError::new(
                "--shift-hz",
                format!("must be ≥ 0 Hz, got {}", self.shift_hz),
            )
            .into());
        }
        Ok(modal::ModalOptions {
            solver: match self.solver {
                SolverArg::Auto => modal::Solver::Auto,
                SolverArg::Dense => modal::Solver::Dense,
                SolverArg::Lanczos => modal::Solver::Lanczos,
            },
            inverse: match self.inverse {
                InverseArg::Auto => modal::InverseOperator::Auto,
                InverseArg::Statics => modal::InverseOperator::Statics,
                InverseArg::Factor => modal::InverseOperator::Factorization,
            },
            shift_rad2_s2: (2.0 * std::f64::consts::PI * self.shift_hz).powi(2),
            tol: self.tol,
            ncv: None,
        })
    }
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::for_flag(p, "--plot")?;
    }
    check_named_outputs(&[("--csv", &a.csv), ("--plot", &a.plot)], opts)?;
    let mut modal_opts = a.modal_options()?;
    let model = load_model(a.case.as_deref())?;
    let s = opts.timed("assembly", || assemble(&model));
    let avail = modal::available(&s);
    let count = a
        .count
        .unwrap_or(if avail <= 60 { avail } else { 10.min(avail) });
    // A shift is honoured by Lanczos only: the dense solver returns the lowest modes. Auto takes
    // Lanczos when a shift is given; an explicit dense solver (or a model too small for
    // Lanczos) is refused rather than the shift ignored.
    let shifted = a.shift_hz > 0.0;
    if shifted && matches!(modal_opts.path(&s, count), modal::SolverPath::Dense) {
        if matches!(a.solver, SolverArg::Auto) && s.len() >= count + 3 {
            modal_opts.solver = modal::Solver::Lanczos;
        } else {
            return Err(flexwing::InputError::new(
                "--shift-hz",
                format!(
                    "the dense solver returns the lowest modes and cannot start at {} Hz{}",
                    a.shift_hz,
                    if matches!(a.solver, SolverArg::Dense) {
                        String::new()
                    } else {
                        format!(
                            " ({count} modes of {} DoFs are too many for Lanczos)",
                            s.len()
                        )
                    }
                ),
            )
            .hint("use --solver lanczos with fewer --count, or drop --shift-hz")
            .into());
        }
    }
    if shifted {
        eprintln!(
            "note: modes above {} Hz: mode numbers and names count from the shift (1B is the first bending mode above it), not from the full spectrum",
            a.shift_hz
        );
    }
    let spin = if s.len() > 2000 {
        Some(crate::common::spinner(
            opts,
            &format!("eigen solve of {} DoFs", s.len()),
        ))
    } else {
        None
    };
    let start = std::time::Instant::now();
    let modes = opts.timed("modal analysis", || {
        modal::solve_with(&s, Some(count), &modal_opts)
    });
    let seconds = start.elapsed().as_secs_f64();
    if let Some(sp) = spin {
        sp.finish_and_clear();
    }
    let modes = modes?;
    let warning = modal::accuracy::roundoff_warning(&s, &modes);
    if let Some(w) = &warning {
        eprintln!("warning: {w}");
    }
    for w in &modes.warnings {
        eprintln!("warning: {w}");
    }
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
                    "inverse_residual": finite_or_null(modes.inverse_residuals[i]),
                    "error_estimate": {
                        "discretization": modes.accuracy[i].discretization,
                        "roundoff": modes.accuracy[i].roundoff,
                    },
                })
            })
            .collect();
        try_print_json(&json!({
            "title": model.title,
            "dof_count": avail,
            "element_count": model.elements.len(),
            "solver": modes.solver.describe(),
            "solve_seconds": seconds,
            "warning": warning,
            "penalty_warnings": modes.warnings,
            "penalty_dropped": modes.dropped.iter().map(|d| json!({
                "omega_rad_s": d.omega_rad_s,
                "root_kinetic_fraction": d.root_kinetic_fraction,
                "root_strain_fraction": d.root_strain_fraction,
            })).collect::<Vec<_>>(),
            "modes": list,
            // Mode numbers and names count from this shift (Hz), not from the full spectrum.
            "numbered_from_shift_hz": if shifted { json!(a.shift_hz) } else { serde_json::Value::Null },
        }))?;
    } else {
        outln!(
            "{} — {} DoFs, {} nodes, span {} m",
            model.title,
            avail,
            model.node_count(),
            model.span_m()
        )?;
        outln!(
            "{} modes by {} in {seconds:.3} s",
            modes.len(),
            modes.solver.describe()
        )?;
        if shifted {
            outln!(
                "numbered from the shift: mode 1 is the first mode above {} Hz, 1B the first bending mode above it",
                a.shift_hz
            )?;
        }
        outln!(
            "{:>5}  {:<5} {:<8} {:>12} {:>10} {:>8} {:>8} {:>9} {:>9}",
            "mode",
            "name",
            "label",
            "omega_rad_s",
            "f_hz",
            "bending",
            "torsion",
            "residual",
            "err_est"
        )?;
        for i in 0..modes.len() {
            outln!(
                "{:>5}  {:<5} {:<8} {:>12.4} {:>10.4} {:>8.3} {:>8.3} {:>9.1e} {:>9.1e}",
                i + 1,
                modes.names[i],
                modes.labels[i].as_str(),
                modes.omega_rad_s[i],
                f[i],
                modes.bending_fraction[i],
                modes.torsion_fraction[i],
                modes.residuals[i],
                modes.accuracy[i].total()
            )?;
        }
    }
    Ok(())
}

fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}
