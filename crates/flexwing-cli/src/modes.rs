use std::path::PathBuf;

use flexwing::analysis::structural::{ChannelOptions, ModesOptions, Structural};
use flexwing::{Error, modal, plot};

use crate::common::outln;
use crate::common::{
    Options, check_named_outputs, json_error, load_model, print_notes, try_print_json,
};

#[derive(clap::Args)]
#[command(after_help = "ENERGY FRACTIONS:
  bending = T_b / (T_b + T_t), torsion = T_t / (T_b + T_t), with T_b = phi_b' M_bb phi_b the
  kinetic energy of the (v, theta) DoFs alone and T_t = phi_t' M_tt phi_t that of the phi DoFs
  alone: the bending-torsion cross terms 2 phi_b' M_bt phi_t (a CG offset, point-mass offsets)
  are left out of both. A mode is bending (torsion) from 0.9 of it, else coupled; names (1B, 1T)
  go by the larger. --json also gives the definition with the coupling term,
  bending_fraction_coupled = phi_b' (M phi)_b / phi' M phi (torsion likewise): the two sum to 1
  but either can leave [0, 1] for a strongly coupled mode. See docs/case-file.md, \"Mode
  families\".")]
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
    /// Write the mode shapes as CSV: mode, name, node, x_m, v_m, theta_rad, phi_rad (mass-
    /// normalised, one row per mode and node; --json has them per mode as `shape`).
    #[arg(long, value_name = "FILE")]
    shapes_csv: Option<PathBuf>,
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
    #[arg(long, default_value = "1e-12")]
    tol: f64,
    /// Write the modes at test points as UFF (2411 nodes + one 55 real normal mode a mode, f in
    /// Hz; z = v - x*phi): a pretest model for a ground-vibration test (docs/correlation.md).
    #[arg(long, value_name = "FILE")]
    uff: Option<PathBuf>,
    /// The test points for --uff: a CSV of y_m,x_m rows (header first) or a UFF file's nodes
    /// (x aft of the elastic axis, y spanwise) [default: leading and trailing edge at every node
    /// of a segment with a chord, the elastic axis elsewhere].
    #[arg(long, value_name = "FILE", requires = "uff")]
    points: Option<PathBuf>,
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
    fn options(&self) -> ModesOptions {
        ModesOptions {
            count: self.count,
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
            shift_hz: self.shift_hz,
            tol: self.tol,
        }
    }
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::for_flag(p, "--plot")?;
    }
    check_named_outputs(
        &[
            ("--csv", &a.csv),
            ("--shapes-csv", &a.shapes_csv),
            ("--plot", &a.plot),
            ("--uff", &a.uff),
        ],
        opts,
    )?;
    let model = load_model(a.case.as_deref())?;
    let points = match (&a.uff, &a.points) {
        (None, _) => None,
        (Some(_), Some(p)) => Some(flexwing::io::test_modes::read_points(p)?),
        (Some(_), None) => Some(flexwing::correlation::default_points(&model)),
    };
    if a.plot.is_some() && model.section.is_some() {
        // Before any output is written: a section's span is rigid, its shapes are 2 numbers.
        return Err(flexwing::error::InputError::new(
            "--plot",
            "mode shapes along the span: a typical section has no span-wise shape",
        )
        .hint("its modes are plunge and pitch amplitudes: --shapes-csv or --json gives them")
        .into());
    }
    let st = opts.timed("assembly", || {
        Structural::new(model, &ChannelOptions::default())
    })?;
    let n = st.structure().len();
    let spin =
        (n > 2000).then(|| crate::common::spinner(opts, &format!("eigen solve of {n} DoFs")));
    let r = opts.timed("modal analysis", || st.modes(&a.options()));
    if let Some(sp) = spin {
        sp.finish_and_clear();
    }
    let r = r?;
    print_notes(&r.notes);
    let modes = &r.modes;
    if let Some(w) = &r.warning {
        eprintln!("warning: {w}");
    }
    for w in &modes.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(p) = &a.csv {
        modes.table().write_csv(p, opts.force)?;
    }
    if let Some(p) = &a.shapes_csv {
        modes
            .shapes_table(&r.dofs, &r.node_x_m)
            .write_csv(p, opts.force)?;
    }
    if let (Some(path), Some(points)) = (&a.uff, &points) {
        use flexwing::correlation::{observation, shapes_at};
        let t = observation(st.model(), &st.structure().dofs, points)
            .map_err(|e| crate::common::flag_names(e, &[("points", "--points")]))?;
        let text = flexwing::io::test_modes::model_modes_uff(
            &r.title,
            points,
            &modes.f_hz(),
            &modes.names,
            &shapes_at(&t, modes),
        );
        flexwing::io::write_atomic(path, text.as_bytes(), opts.force)?;
    }
    if let Some(p) = &a.plot {
        plot::save(
            &plot::mode_shapes(st.model(), &st.structure().dofs, modes),
            p,
            opts.force,
        )?;
    }
    if a.json {
        return try_print_json(&serde_json::to_value(&r).map_err(json_error)?);
    }
    let f = modes.f_hz();
    if let Some(sec) = st.model().section {
        let m = st.model();
        outln!(
            "{} — {}",
            r.title,
            sec.describe(m.flight.map(|f| f.density_kg_m3))
        )?;
    } else {
        outln!(
            "{} — {} DoFs, {} nodes, span {} m",
            r.title,
            r.dof_count,
            r.node_count,
            r.span_m
        )?;
    }
    outln!(
        "{} by {} in {:.3} s",
        crate::common::count(modes.len(), "mode"),
        modes.solver.describe(),
        r.solve_seconds
    )?;
    if let Some(shift) = r.numbered_from_shift_hz {
        outln!(
            "numbered from the shift: mode 1 is the first mode above {shift} Hz, 1B the first bending mode above it"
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
        "omega_err"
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
    outln!(
        "residual: ‖Kφ − ω²Mφ‖/(‖K‖‖φ‖); omega_err: estimated relative error of ω, mesh + round-off (JSON: error_estimate.discretization + .roundoff)"
    )?;
    Ok(())
}
