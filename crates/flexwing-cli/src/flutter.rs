use std::path::PathBuf;

use flexwing::aero::Theory;
use flexwing::analysis::flutter::{
    FlutterAnalysis, FlutterBoundary, FlutterMethod, FlutterOptions, FlutterResult, nastran_g,
};
use flexwing::analysis::plant::RfaMethod;
use flexwing::analysis::{Air, ISA_ALTITUDE_RANGE_M};
use flexwing::grid::{Range, Spacing};
use flexwing::{Error, InputError, io::Table, plot};

use crate::common::outln;
use crate::common::{Options, check_named_outputs, check_outputs, load_model, print_json};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// p-k method (Hassig): iterated reduced frequency per branch, true damping.
    Pk,
    /// k method (V-g): the structural damping g each root needs for harmonic motion at each
    /// reduced frequency, shown as ζ = −g/2 (`damping`, `zeta`) and as g (positive = unstable)
    /// in --json, --csv and --format f06.
    K,
    /// Eigenvalues of the time-domain aeroservoelastic plant across speed: Jones' lags with
    /// strip theory, a rational-function fit (--rfa) of the doublet-lattice table.
    Statespace,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RfaArg {
    /// Roger's fit: L lag states per column of the aerodynamic matrix.
    Roger,
    /// Karpel's minimum-state fit: L lag states in all.
    Karpel,
}

impl MethodArg {
    fn method(self) -> FlutterMethod {
        match self {
            MethodArg::Pk => FlutterMethod::Pk,
            MethodArg::K => FlutterMethod::K,
            MethodArg::Statespace => FlutterMethod::Statespace,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    Text,
    Json,
    F06,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TheoryArg {
    Unsteady,
    QuasiSteady,
    Steady,
}

#[derive(clap::Args)]
#[command(
    after_help = "EXAMPLE:\n  flexwing flutter examples/goland_wing.toml --speeds 50:300:126 --plot vg.png"
)]
pub struct Args {
    /// Case file (TOML) with chord/elastic_axis on its segments and an [aero] table.
    case: Option<PathBuf>,
    /// Speed sweep START:STOP:N in m/s (linear) [default: the case's aero.speed_min/max/count].
    #[arg(long, value_name = "START:STOP:N", allow_hyphen_values = true)]
    speeds: Option<String>,
    /// Air density (kg/m³) [default: the case's].
    #[arg(long, conflicts_with = "altitude", allow_hyphen_values = true)]
    density: Option<f64>,
    /// ISA standard-atmosphere altitude (m), instead of --density.
    #[arg(long, allow_hyphen_values = true)]
    altitude: Option<f64>,
    #[arg(long, value_enum, default_value_t = MethodArg::Pk)]
    method: MethodArg,
    /// With --method statespace: the rational-function fit of the aerodynamics [default: roger
    /// with theory = "dlm"; Jones' lags (no fit) with strip theory, where roger or karpel fit the
    /// unsteady strip operator instead].
    #[arg(long, value_enum)]
    rfa: Option<RfaArg>,
    /// With --rfa: the lag roots (reduced, comma-separated) [default: 0.1,0.3,0.6,1.0].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    lags: Option<Vec<f64>>,
    /// With --rfa: the highest reduced frequency of the fit [default: 2, or the table's end].
    #[arg(long, allow_hyphen_values = true)]
    k_max: Option<f64>,
    /// Density sweep START:STOP:N (kg/m³): the flutter and divergence speeds at each density.
    #[arg(long, value_name = "START:STOP:N", conflicts_with_all = ["density", "altitude", "altitudes"], allow_hyphen_values = true)]
    densities: Option<String>,
    /// Altitude sweep START:STOP:N (m, ISA standard atmosphere).
    #[arg(long, value_name = "START:STOP:N", conflicts_with_all = ["density", "altitude"], allow_hyphen_values = true)]
    altitudes: Option<String>,
    /// Number of modes in the modal basis [default: 10, or all if fewer].
    #[arg(long)]
    modes: Option<usize>,
    /// Strip-theory model.
    #[arg(long, value_enum, default_value_t = TheoryArg::Unsteady)]
    theory: TheoryArg,
    /// Print one JSON document on stdout (the same as --format json).
    #[arg(long, conflicts_with = "format")]
    json: bool,
    /// What stdout gets: text (summary), json, or f06 (a NASTRAN FLUTTER SUMMARY per branch,
    /// for pyNastran's F06 reader; velocities in m/s, damping g positive = unstable).
    #[arg(long, value_enum, default_value_t = FormatArg::Text)]
    format: FormatArg,
    /// Also print each branch's table (speed, k, damping, frequency) after the summary.
    #[arg(long)]
    table: bool,
    /// Write every branch (speed, frequency, damping, k) as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// V-g and V-f diagram (.svg or .png); with --controller, of the closed loop's structural
    /// branches.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// With --method statespace: root locus of the plant's poles over the speeds (.svg or .png).
    #[arg(long, value_name = "FILE")]
    root_locus: Option<PathBuf>,
    /// With --method statespace: close the loop with this controller (.mat/.npz/.json, inputs
    /// and outputs named after plant channels; continuous, or sampled-data when dt > 0) and
    /// report the closed-loop flutter and divergence speeds beside the open loop's.
    #[arg(long, value_name = "FILE")]
    controller: Option<PathBuf>,
    /// With --controller: stability margins at the actuator input (loop broken at the
    /// controller's commands) at each speed: gain margins up and down, phase margin, disk
    /// margin, min σ(I + L); a table, or `margins` in --json.
    #[arg(long)]
    margins: bool,
    /// With --controller: the margin-vs-speed plot (.svg or .png); implies --margins.
    #[arg(long, value_name = "FILE")]
    margins_plot: Option<PathBuf>,
}

/// `START:STOP:N` (linear) within [min, max]; START < STOP, 2 <= N <= 10⁶.
fn parse_range(text: &str, flag: &str, min: f64, max: f64, unit: &str) -> Result<Vec<f64>, Error> {
    let hint = format!("START:STOP:N within {min}..{max}");
    let r = Range::parse(text, flag, Spacing::Linear, false, &hint)?
        .within(flag, text, min, max, unit)?
        .ascending(flag, text, 2)?;
    if r.points > 1_000_000 {
        return Err(
            InputError::new(flag, format!("'{text}': N must be 2..=1000000"))
                .hint(hint)
                .into(),
        );
    }
    Ok(r.values())
}

/// Prints the flutter boundary as a table or one JSON document, and writes its CSV.
fn print_boundary(
    a: &Args,
    opts: &Options,
    title: &str,
    boundary: &FlutterBoundary,
    (u_lo, u_hi): (f64, f64),
) -> Result<(), Error> {
    let mut t = Table::new(&[
        "density_kg_m3",
        "altitude_m",
        "flutter_speed_m_s",
        "flutter_omega_rad_s",
        "flutter_f_hz",
        "flutter_k",
        "divergence_speed_m_s",
        "flutter_status",
    ]);
    for r in &boundary.conditions {
        for w in r.sweep.warnings() {
            eprintln!("warning: ρ = {} kg/m³: {w}", r.density_kg_m3);
        }
    }
    for r in &boundary.conditions {
        let f = r.flutter_onset();
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
        t.push(vec![
            r.density_kg_m3.to_string(),
            opt(r.altitude_m),
            opt(f.map(|f| f.speed_m_s)),
            opt(f.map(|f| f.omega_rad_s)),
            opt(f.map(|f| f.omega_rad_s / (2.0 * std::f64::consts::PI))),
            opt(f.map(|f| f.k)),
            opt(r.divergence_m_s),
            r.sweep.status().to_string(),
        ]);
    }
    if let Some(path) = &a.csv {
        t.write_csv(path, opts.force)?;
    }
    if a.json {
        print_json(&serde_json::to_value(boundary).unwrap_or_default());
        return Ok(());
    }
    outln!(
        "{title} — flutter boundary ({} conditions)",
        boundary.conditions.len()
    )?;
    outln!(
        "  {:>12} {:>10} {:>12} {:>12} {:>12}  status",
        "density",
        "altitude",
        "flutter_m_s",
        "f_hz",
        "diverg_m_s"
    )?;
    for row in &t.rows {
        let cell = |i: usize, none: &str| {
            if row[i].is_empty() {
                none.to_string()
            } else {
                format!("{:.4}", row[i].parse::<f64>().unwrap_or(f64::NAN))
            }
        };
        let none = match row[7].as_str() {
            "stable" | "real_root_crossing" => format!("> {u_hi}"),
            "unstable_at_lowest_speed" => format!("< {u_lo}"),
            _ => "?".to_string(),
        };
        outln!(
            "  {:>12} {:>10} {:>12} {:>12} {:>12}  {}",
            cell(0, "-"),
            cell(1, "-"),
            cell(2, &none),
            cell(4, "-"),
            cell(6, "none"),
            row[7]
        )?;
    }
    Ok(())
}

/// The flags as the library's options (the density of one analysis; the sweep is separate).
fn options(a: &Args) -> Result<FlutterOptions, Error> {
    let air = match (a.density, a.altitude) {
        (Some(r), _) => Some(Air::Density(r)),
        (None, Some(h)) => Some(Air::Altitude(h)),
        (None, None) => None,
    };
    let speeds_m_s = match &a.speeds {
        Some(t) => Some(parse_range(
            t,
            "--speeds",
            flexwing::model::MIN_SPEED_M_S,
            flexwing::model::MAX_SPEED_M_S,
            "m/s",
        )?),
        None => None,
    };
    Ok(FlutterOptions {
        method: a.method.method(),
        theory: match a.theory {
            TheoryArg::Unsteady => Theory::Unsteady,
            TheoryArg::QuasiSteady => Theory::QuasiSteady,
            TheoryArg::Steady => Theory::Steady,
        },
        modes: a.modes,
        speeds_m_s,
        air,
        rfa: a.rfa.map(|r| match r {
            RfaArg::Roger => RfaMethod::Roger,
            RfaArg::Karpel => RfaMethod::Karpel,
        }),
        lags: a.lags.clone(),
        k_max: a.k_max,
        ..FlutterOptions::default()
    })
}

/// The density or altitude sweep of the flags, if any.
fn conditions(a: &Args) -> Result<Option<Vec<Air>>, Error> {
    Ok(match (&a.densities, &a.altitudes) {
        (Some(t), _) => Some(
            parse_range(t, "--densities", 0.0, 10.0, "kg/m³")?
                .into_iter()
                .map(Air::Density)
                .collect(),
        ),
        (None, Some(t)) => Some(
            parse_range(
                t,
                "--altitudes",
                ISA_ALTITUDE_RANGE_M.0,
                ISA_ALTITUDE_RANGE_M.1,
                "m",
            )?
            .into_iter()
            .map(Air::Altitude)
            .collect(),
        ),
        (None, None) => None,
    })
}

pub fn run(mut a: Args, opts: &Options) -> Result<(), Error> {
    a.json |= a.format == FormatArg::Json;
    if let Some(p) = &a.plot {
        plot::Format::from_path(p)?;
    }
    if let Some(p) = &a.margins_plot {
        plot::Format::for_flag(p, "--margins-plot")?;
        a.margins = true;
    }
    if a.margins && a.controller.is_none() {
        let flag = if a.margins_plot.is_some() {
            "--margins-plot"
        } else {
            "--margins"
        };
        return Err(
            InputError::new(flag, "needs --controller (the loop to break)")
                .hint("add --method statespace --controller K.mat")
                .into(),
        );
    }
    if let Some(p) = &a.root_locus {
        plot::Format::from_path(p)?;
        if a.method != MethodArg::Statespace {
            return Err(InputError::new("--root-locus", "needs --method statespace").into());
        }
    }
    // A density or altitude sweep writes the flutter boundary (text, --json, --csv); the V-g
    // diagram and the root locus are of one density, so they are refused rather than skipped.
    if a.densities.is_some() || a.altitudes.is_some() {
        let sweep_flag = if a.densities.is_some() {
            "--densities"
        } else {
            "--altitudes"
        };
        if a.format == FormatArg::F06 {
            return Err(InputError::new(
                "--format",
                format!("f06: a FLUTTER SUMMARY is of one density, not of a {sweep_flag} sweep"),
            )
            .hint("use --density RHO (or --altitude H) with --format f06, or --csv/--json for the boundary")
            .into());
        }
        for (flag, given) in [
            ("--plot", a.plot.is_some()),
            ("--root-locus", a.root_locus.is_some()),
            ("--margins-plot", a.margins_plot.is_some()),
        ] {
            if given {
                return Err(InputError::new(
                    flag,
                    format!("not drawn for a {sweep_flag} sweep (one diagram per density)"),
                )
                .hint("use --csv for the flutter boundary, or --density RHO for one diagram")
                .into());
            }
        }
    }
    let controller = match &a.controller {
        Some(path) => {
            check_controller_flags(&a)?;
            Some(crate::control::read_controller(path)?)
        }
        None => None,
    };
    // `--csv -` is the CSV on stdout (the summary then goes to stderr); the diagrams are files.
    check_outputs(&[&a.plot, &a.root_locus, &a.margins_plot], opts)?;
    if a.csv
        .as_deref()
        .is_some_and(flexwing::io::atomic::is_stdout)
        && (a.json || a.format == FormatArg::F06)
    {
        return Err(InputError::new(
            "--csv",
            "'-': standard output already carries the --json or --format f06 document",
        )
        .hint("name a file for --csv")
        .into());
    }
    check_named_outputs(
        &[
            ("--csv", &a.csv),
            ("--plot", &a.plot),
            ("--root-locus", &a.root_locus),
            ("--margins-plot", &a.margins_plot),
        ],
        opts,
    )?;
    let model = load_model(a.case.as_deref())?;
    let options = options(&a)?;
    // The density is checked before the (slow) preparation, as the flags are.
    if let Some(air) = options.air {
        air.density_kg_m3()?;
    }
    if let (Some(k), Some(path)) = (&controller, &a.controller) {
        crate::control::check_controller(&model, k, path)?;
    }
    let conditions = conditions(&a)?;
    let analysis = opts.timed("modes and aerodynamic operator", || {
        FlutterAnalysis::new(&model, &options)
    })?;
    let speeds = analysis.speeds_m_s();
    let (u_lo, u_hi) = (speeds[0], speeds[speeds.len() - 1]);
    for w in analysis.warnings() {
        eprintln!("warning: {w}");
    }
    if let Some(conditions) = conditions {
        let progress = crate::progress::Progress::new(
            opts,
            conditions.len() as u64,
            "flutter boundary",
            "conditions",
        );
        let boundary = opts.timed(
            &format!("flutter boundary, {} conditions", conditions.len()),
            || analysis.boundary(&conditions, &|| progress.inc()),
        );
        progress.finish();
        let flag = if a.densities.is_some() {
            "--densities"
        } else {
            "--altitudes"
        };
        let boundary =
            boundary.map_err(|e| crate::common::flag_names(e, &[("conditions", flag)]))?;
        return print_boundary(&a, opts, &model.title, &boundary, (u_lo, u_hi));
    }
    let n = analysis.basis().len();
    let work = flexwing::aero::pk::work();
    let result = opts.timed(
        &format!(
            "{} sweep, {} speeds x {n} branches",
            analysis.options().method.name(),
            speeds.len()
        ),
        || analysis.run(),
    )?;
    let work = flexwing::aero::pk::work() - work;
    if opts.verbose && work.solves > 0 {
        eprintln!(
            "timing: pk work: {} root solves, {} Newton iterations ({:.2} per solve), {} eigen fallbacks, {} eigen solves",
            work.solves,
            work.newton_iterations,
            work.newton_iterations as f64 / work.solves as f64,
            work.eigen_fallbacks,
            work.eigen_solves
        );
    }
    for w in result.sweep.warnings() {
        eprintln!("warning: {w}");
    }
    // The F06 text before any file: a summary it cannot write leaves no output behind.
    let f06 = (a.format == FormatArg::F06)
        .then(|| flexwing::io::f06::flutter_summary(&result, analysis.mach()))
        .transpose()?;
    if let (Some(k), Some(path)) = (&controller, &a.controller) {
        // The closed loop's sweep and margins over the open loop's speeds, density and modes.
        let loop_options = flexwing::analysis::closed_loop::ClosedLoopOptions {
            speeds_m_s: Some(speeds.to_vec()),
            air: options.air,
            modes: options.modes,
            tolerance_m_s: options.tolerance_m_s,
        };
        let cl = opts.timed("closed-loop sweep", || {
            crate::control::closed_loop(&model, k, path, loop_options.clone())
        })?;
        // Every analysis first, then the files: a failed margin sweep leaves no figure behind.
        let margins = if a.margins {
            let m = opts.timed("margins over speed", || {
                crate::control::margins(&model, k, path, loop_options.clone())
            })?;
            Some(m)
        } else {
            None
        };
        if let Some(rl) = &a.root_locus {
            let w = &analysis.modes().omega_rad_s;
            let top = 1.2 * w[w.len().min(4) - 1];
            plot::save(
                &plot::root_locus(
                    &format!("{} (closed loop)", model.title),
                    &cl.speeds_m_s,
                    &cl.poles,
                    &[],
                    top,
                ),
                rl,
                opts.force,
            )?;
        }
        if let Some(path) = &a.plot {
            plot::save(
                &plot::flutter_diagram(
                    &format!("{} (closed loop)", model.title),
                    &cl.sweep.branches,
                    &cl.sweep.points,
                )
                .with_divergence(cl.divergence_speed_m_s),
                path,
                opts.force,
            )?;
        }
        if let (Some(file), Some(m)) = (&a.margins_plot, &margins) {
            plot::save(
                &plot::margins_plot(&model.title, m, cl.flutter_speed_m_s),
                file,
                opts.force,
            )?;
        }
        if a.json {
            let mut doc = crate::control::closed_loop_json(&cl, &result);
            if let Some(m) = &margins {
                doc["margins"] = serde_json::to_value(&m.margins).unwrap_or_default();
                doc["margins_loop_broken_at"] =
                    serde_json::to_value(&m.loop_broken_at).unwrap_or_default();
            }
            print_json(&doc);
        } else {
            crate::control::print_closed_loop(&model.title, path, &cl, &result);
            if let Some(m) = &margins {
                crate::control::print_margins(m);
            }
        }
        if let Some(m) = &margins {
            for w in &m.warnings {
                eprintln!("warning: margins: {w}");
            }
        }
        return Ok(());
    }
    write_outputs(&a, opts, &model.title, &analysis, &result)?;
    if let Some(text) = f06 {
        return flexwing::io::atomic::write_stdout(text.as_bytes());
    }
    if a.json {
        print_json(&serde_json::to_value(&result).unwrap_or_default());
        return Ok(());
    }
    print_text(&model.title, &analysis, &result, a.table)
}

/// `--controller` needs the state-space method and one density; the open-loop branch outputs
/// (--csv, --table, --format f06) are refused with it rather than written for the wrong loop
/// (`--plot` draws the closed loop's branches).
fn check_controller_flags(a: &Args) -> Result<(), Error> {
    if a.method != MethodArg::Statespace {
        return Err(InputError::new("--controller", "needs --method statespace")
            .hint("add --method statespace")
            .into());
    }
    for (flag, given) in [
        ("--densities", a.densities.is_some()),
        ("--altitudes", a.altitudes.is_some()),
        ("--csv", a.csv.is_some()),
        ("--table", a.table),
        ("--format", a.format == FormatArg::F06),
    ] {
        if given {
            return Err(InputError::new(
                flag,
                "is not available with --controller (it describes the open-loop branches)",
            )
            .hint("--json holds both loops; --root-locus and --plot draw the closed loop")
            .into());
        }
    }
    // The closed loop is built on the plant the case's theory builds by default; a fit chosen
    // here would give the open loop another plant than the closed one, and their comparison
    // would mean nothing.
    for (flag, given) in [
        ("--rfa", a.rfa.is_some()),
        ("--lags", a.lags.is_some()),
        ("--k-max", a.k_max.is_some()),
    ] {
        if given {
            return Err(InputError::new(
                flag,
                "is not available with --controller: both loops use the plant the case's theory builds by default",
            )
            .hint(format!("drop {flag}"))
            .into());
        }
    }
    Ok(())
}

/// The --root-locus, --csv and --plot files of one analysis.
fn write_outputs(
    a: &Args,
    opts: &Options,
    title: &str,
    analysis: &FlutterAnalysis,
    result: &FlutterResult,
) -> Result<(), Error> {
    let (branches, points) = (&result.sweep.branches, &result.sweep.points);
    if let (Some(path), Some(poles)) = (&a.root_locus, &result.poles) {
        let w = &analysis.modes().omega_rad_s;
        let top = 1.2 * w[w.len().min(4) - 1];
        plot::save(
            &plot::root_locus(title, analysis.speeds_m_s(), poles, points, top),
            path,
            opts.force,
        )?;
    }
    if let Some(path) = &a.csv {
        let mut t = Table::new(&[
            "branch",
            "label",
            "speed_m_s",
            "omega_rad_s",
            "f_hz",
            "damping",
            "k",
            "zeta",
            "g",
        ]);
        for b in branches {
            for i in 0..b.speed_m_s.len() {
                t.push(vec![
                    (b.mode + 1).to_string(),
                    b.label.clone(),
                    b.speed_m_s[i].to_string(),
                    b.omega_rad_s[i].to_string(),
                    (b.omega_rad_s[i] / (2.0 * std::f64::consts::PI)).to_string(),
                    b.damping[i].to_string(),
                    b.k[i].to_string(),
                    b.damping[i].to_string(),
                    nastran_g(result.method, b.damping[i]).map_or(String::new(), |g| g.to_string()),
                ]);
            }
        }
        t.write_csv(path, opts.force)?;
    }
    if let Some(path) = &a.plot {
        plot::save(
            &plot::flutter_diagram(title, branches, points).with_divergence(result.divergence_m_s),
            path,
            opts.force,
        )?;
    }
    Ok(())
}

/// The branch tables and the flutter summary on stdout.
fn print_text(
    title: &str,
    analysis: &FlutterAnalysis,
    result: &FlutterResult,
    tables: bool,
) -> Result<(), Error> {
    // ζ > 0 is stable (g = −2ζ/√(1−ζ²) for p-k, −2ζ for the k method: positive = unstable).
    let two_pi = 2.0 * std::f64::consts::PI;
    let sweep = &result.sweep;
    let speeds = analysis.speeds_m_s();
    let (u_lo, u_hi) = (speeds[0], speeds[speeds.len() - 1]);
    outln!(
        "{title} — {} method, ρ = {:.4} kg/m³, {}, b_ref = {} m, {} speeds {u_lo}–{u_hi} m/s",
        result.method.name(),
        result.density_kg_m3,
        basis_text(analysis),
        analysis.b_ref_m(),
        speeds.len()
    )?;
    if let Some(t) = result.dlm_table.as_ref().filter(|t| t.automatic) {
        outln!(
            "  doublet-lattice table: automatic, {} reduced frequencies k = 0..{:.4} (needed {:.4}), spline within {:.1e} of the kernel at every midpoint (each entry on its row's and column's scale; aimed at {:.0e})",
            t.size,
            t.k_max,
            t.k_needed.unwrap_or(t.k_max),
            t.max_midpoint_error.unwrap_or(f64::NAN),
            t.tolerance.unwrap_or(f64::NAN)
        )?;
    }
    if let Some(fit) = result.rfa.as_ref().filter(|f| f.roger_states.is_some()) {
        outln!(
            "  plant: Karpel minimum-state fit over k = 0..{} ({} reduced frequencies, lags {:?}): {} lag states (Roger: {}), max error {:.3e} of max |Q| (Roger: {:.3e}), {} iterations{}",
            fit.k_max,
            fit.k_fitted.len(),
            fit.lags,
            fit.states,
            fit.roger_states.unwrap_or(0),
            fit.max_rel_error,
            fit.roger_max_rel_error.unwrap_or(f64::NAN),
            fit.iterations,
            if fit.converged { "" } else { ", NOT converged" }
        )?;
    }
    if let Some(fit) = &result.roger_fit {
        outln!(
            "  plant: Roger fit of the {} over k = 0..{} ({} reduced frequencies, lags {:?}): max error {:.3e} of max |Q|",
            if analysis.is_dlm() {
                "doublet-lattice table"
            } else {
                "unsteady strip operator"
            },
            fit.k_max,
            fit.k_fitted.len(),
            fit.lags,
            fit.max_rel_error
        )?;
    }
    // What the user came for first: the flutter and divergence speeds; the per-speed branch
    // tables only with --table (they are all in --csv and --json).
    outln!("\n  FLUTTER SUMMARY")?;
    if sweep.status() == "unresolved" {
        outln!(
            "  flutter boundary NOT KNOWN: an instability below is unresolved and lies before any resolved flutter point (its remedy is given with it)"
        )?;
    }
    if sweep.stable_everywhere() {
        outln!(
            "  no flutter below {u_hi} m/s: every branch stable at every speed from {u_lo} m/s"
        )?;
    } else if sweep.points.is_empty() && sweep.findings.iter().all(|f| !f.is_warning()) {
        outln!(
            "  every oscillatory root stable from {u_lo} to {u_hi} m/s; a real root crosses zero (below)"
        )?;
    }
    for f in &sweep.points {
        outln!(
            "  flutter at {:.3} m/s, {:.3} rad/s ({:.4} Hz), k = {:.4}, branch {} ({})",
            f.speed_m_s,
            f.omega_rad_s,
            f.omega_rad_s / two_pi,
            f.k,
            f.branch + 1,
            f.label
        )?;
    }
    for f in &sweep.findings {
        outln!("  {}", f.message())?;
    }
    match result.divergence_m_s {
        Some(u) => outln!("  divergence at {u:.3} m/s")?,
        None => outln!("  no divergence")?,
    }
    if !tables {
        outln!(
            "\n  {} branches: {} (--table prints each branch's every speed, k, zeta, g and frequency)",
            sweep.branches.len(),
            sweep
                .branches
                .iter()
                .map(|b| format!("{} {}", b.mode + 1, b.label))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        return Ok(());
    }
    for b in &sweep.branches {
        outln!("\n  BRANCH {} ({})", b.mode + 1, b.label)?;
        // Every speed of the sweep (the table is asked for; --csv has the same rows).
        outln!(
            "  {:>10} {:>10} {:>12} {:>12} {:>10} {:>10}",
            "speed_m_s",
            "k",
            "zeta",
            "g",
            "f_hz",
            "omega_rad_s"
        )?;
        for i in 0..b.speed_m_s.len() {
            let g = nastran_g(result.method, b.damping[i])
                .map_or("-".to_string(), |g| format!("{g:.5}"));
            outln!(
                "  {:>10.3} {:>10.4} {:>12.5} {:>12} {:>10.4} {:>10.3}",
                b.speed_m_s[i],
                b.k[i],
                b.damping[i],
                g,
                b.omega_rad_s[i] / two_pi,
                b.omega_rad_s[i]
            )?;
        }
    }
    Ok(())
}

/// "6 modes", or "6 modes + 1 flap DoF" when flaps on hinge springs are degrees of freedom of the
/// flutter basis.
pub(crate) fn basis_text(analysis: &FlutterAnalysis) -> String {
    let modes = analysis.modes().len();
    let text = crate::common::count(modes, "mode");
    match analysis.basis().len().saturating_sub(modes) {
        0 => text,
        flaps => format!("{text} + {}", crate::common::count(flaps, "flap DoF")),
    }
}
