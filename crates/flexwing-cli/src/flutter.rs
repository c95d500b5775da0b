use std::path::PathBuf;

use flexwing::aero::{
    AeroModel, Divergence, Finding, FlutterPoint, FlutterProblem, FlutterSweep, Theory,
    modal_structural_damping,
};
use flexwing::assembly::{assemble, damping_matrix};
use flexwing::model::isa_density;
use flexwing::{Error, InputError, io::Table, modal, plot};
use serde_json::json;

use crate::common::{Options, check_mode_count, check_outputs, load_model, print_json};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// p-k method (Hassig): iterated reduced frequency per branch, true damping.
    Pk,
    /// k method (V-g): required structural damping at each reduced frequency.
    K,
    /// Eigenvalues of the time-domain aeroservoelastic plant (Jones lags) across speed.
    Statespace,
}

impl MethodArg {
    fn name(self) -> &'static str {
        match self {
            MethodArg::Pk => "pk",
            MethodArg::K => "k",
            MethodArg::Statespace => "statespace",
        }
    }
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
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
    /// Write every branch (speed, frequency, damping, k) as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// V-g and V-f diagram (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// With --method statespace: root locus of the plant's poles over the speeds (.svg or .png).
    #[arg(long, value_name = "FILE")]
    root_locus: Option<PathBuf>,
}

/// `START:STOP:N` (linear) within [min, max]; START < STOP, N >= 2.
fn parse_range(text: &str, flag: &str, min: f64, max: f64) -> Result<Vec<f64>, Error> {
    let bad = |m: &str| {
        Error::from(
            InputError::new(flag, format!("'{text}': {m}"))
                .hint(format!("START:STOP:N within {min}..{max}")),
        )
    };
    let p: Vec<&str> = text.split(':').collect();
    if p.len() != 3 {
        return Err(bad("expected START:STOP:N"));
    }
    let lo: f64 = p[0]
        .trim()
        .parse()
        .map_err(|_| bad("START is not a number"))?;
    let hi: f64 = p[1]
        .trim()
        .parse()
        .map_err(|_| bad("STOP is not a number"))?;
    let n: usize = p[2]
        .trim()
        .parse()
        .map_err(|_| bad("N is not a whole number"))?;
    if !(lo.is_finite() && hi.is_finite()) || lo < min || hi > max {
        return Err(bad(&format!("values must lie within {min}..{max}")));
    }
    if hi <= lo {
        return Err(bad("the range is empty or reversed"));
    }
    if !(2..=1_000_000).contains(&n) {
        return Err(bad("N must be 2..=1000000"));
    }
    Ok((0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect())
}

fn parse_speeds(text: &str) -> Result<Vec<f64>, Error> {
    let v = parse_range(text, "--speeds", 0.0, flexwing::model::MAX_SPEED_M_S)?;
    if v[0] < flexwing::model::MIN_SPEED_M_S {
        return Err(InputError::new(
            "--speeds",
            format!(
                "'{text}': speeds must be >= {} m/s",
                flexwing::model::MIN_SPEED_M_S
            ),
        )
        .into());
    }
    Ok(v)
}

/// The result of one analysis at one density.
struct Analysis {
    rho: f64,
    /// The plant's poles at each speed (state-space method).
    poles: Option<Vec<Vec<flexwing::faer::c64>>>,
    sweep: FlutterSweep,
    divergence: Option<f64>,
}

/// Runs `analyse` at every (density, altitude) in parallel, with a progress bar on stderr when it
/// is a terminal; prints the flutter boundary as a table or one JSON document.
fn run_sweep(
    a: &Args,
    opts: &Options,
    title: &str,
    conditions: &[(f64, Option<f64>)],
    (u_lo, u_hi): (f64, f64),
    analyse: &(dyn Fn(f64) -> Result<Analysis, Error> + Sync),
) -> Result<(), Error> {
    use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
    use rayon::prelude::*;
    let bar = if opts.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(conditions.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} conditions, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results: Vec<Analysis> = opts.timed(
        &format!("flutter boundary, {} conditions", conditions.len()),
        || {
            conditions
                .par_iter()
                .progress_with(bar)
                .map(|(rho, _)| analyse(*rho))
                .collect::<Result<Vec<_>, _>>()
        },
    )?;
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
    for r in &results {
        for w in r.sweep.warnings() {
            eprintln!("warning: ρ = {} kg/m³: {w}", r.rho);
        }
    }
    for (r, (_, alt)) in results.iter().zip(conditions) {
        let f = r
            .sweep
            .points
            .first()
            .filter(|_| r.sweep.status() == "flutter");
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
        t.push(vec![
            r.rho.to_string(),
            opt(*alt),
            opt(f.map(|f| f.speed_m_s)),
            opt(f.map(|f| f.omega_rad_s)),
            opt(f.map(|f| f.omega_rad_s / (2.0 * std::f64::consts::PI))),
            opt(f.map(|f| f.k)),
            opt(r.divergence),
            r.sweep.status().to_string(),
        ]);
    }
    if let Some(path) = &a.csv {
        t.write_csv(path, opts.force)?;
    }
    if a.json {
        let method = a.method.name();
        print_json(&json!({
            "method": method,
            "sweep": results.iter().zip(conditions).map(|(r, (_, alt))| json!({
                "density_kg_m3": r.rho,
                "altitude_m": alt,
                "flutter": r.sweep.points.iter().map(flutter_json).collect::<Vec<_>>(),
                "divergence": r.divergence.map(|u| json!({"speed_m_s": u})),
                "status": r.sweep.status(),
                "findings": r.sweep.findings.iter().map(finding_json).collect::<Vec<_>>(),
                "warnings": r.sweep.warnings(),
            })).collect::<Vec<_>>(),
        }));
        return Ok(());
    }
    println!("{title} — flutter boundary ({} conditions)", results.len());
    println!(
        "  {:>12} {:>10} {:>12} {:>12} {:>12}  status",
        "density", "altitude", "flutter_m_s", "f_hz", "diverg_m_s"
    );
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
        println!(
            "  {:>12} {:>10} {:>12} {:>12} {:>12}  {}",
            cell(0, "-"),
            cell(1, "-"),
            cell(2, &none),
            cell(4, "-"),
            cell(6, "none"),
            row[7]
        );
    }
    Ok(())
}

/// One finding as JSON: `kind`, 1-based `branch`, `label`, `message` and the finding's numbers.
fn finding_json(f: &Finding) -> serde_json::Value {
    let mut v = json!({"kind": f.kind(), "branch": f.branch() + 1, "label": f.label(), "message": f.message(), "warning": f.is_warning()});
    let extra = match f {
        Finding::UnstableAtLowest {
            speed_m_s,
            damping,
            omega_rad_s,
            crossing_m_s,
            ..
        } => {
            json!({"speed_m_s": speed_m_s, "damping": damping.is_finite().then_some(*damping), "omega_rad_s": omega_rad_s, "crossing_m_s": crossing_m_s})
        }
        Finding::RealRootCrossing { speed_m_s, .. } => json!({"speed_m_s": speed_m_s}),
        Finding::Restabilises {
            speed_m_s,
            omega_rad_s,
            ..
        } => json!({"speed_m_s": speed_m_s, "omega_rad_s": omega_rad_s}),
        Finding::Unresolved {
            stable_m_s,
            unstable_m_s,
            reason,
            ..
        } => json!({"stable_m_s": stable_m_s, "unstable_m_s": unstable_m_s, "reason": reason}),
        Finding::TrackingLost {
            speed_m_s, reason, ..
        } => json!({"speed_m_s": speed_m_s, "reason": reason}),
    };
    if let (Some(o), Some(e)) = (v.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    v
}

fn flutter_json(f: &FlutterPoint) -> serde_json::Value {
    json!({"speed_m_s": f.speed_m_s, "omega_rad_s": f.omega_rad_s, "f_hz": f.omega_rad_s / (2.0 * std::f64::consts::PI), "k": f.k, "branch": f.branch + 1, "label": f.label})
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::from_path(p)?;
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
        for (flag, given) in [
            ("--plot", a.plot.is_some()),
            ("--root-locus", a.root_locus.is_some()),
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
    check_outputs(&[&a.csv, &a.plot, &a.root_locus], opts)?;
    let model = load_model(a.case.as_deref())?;
    if model.segments.iter().all(|s| s.aero.is_none()) {
        return Err(InputError::new(
            "segment.chord",
            format!("'{}' has no aerodynamic data", model.title),
        )
        .hint("give chord and elastic_axis on the segments, e.g. examples/goland_wing.toml")
        .into());
    }
    let flight = model.flight.unwrap_or_default();
    let rho = match (a.density, a.altitude) {
        (Some(r), _) if r >= 0.0 && r.is_finite() => r,
        (Some(r), _) => {
            return Err(
                InputError::new("--density", format!("must be >= 0 kg/m³, got {r}")).into(),
            );
        }
        (None, Some(h)) if (-500.0..=20_000.0).contains(&h) => isa_density(h),
        (None, Some(h)) => {
            return Err(InputError::new(
                "--altitude",
                format!("must be within -500..20000 m, got {h}"),
            )
            .into());
        }
        (None, None) => flight.density_kg_m3,
    };
    let sweep: Option<Vec<(f64, Option<f64>)>> = match (&a.densities, &a.altitudes) {
        (Some(t), _) => Some(
            parse_range(t, "--densities", 0.0, 10.0)?
                .into_iter()
                .map(|r| (r, None))
                .collect(),
        ),
        (None, Some(t)) => Some(
            parse_range(t, "--altitudes", -500.0, 20_000.0)?
                .into_iter()
                .map(|h| (isa_density(h), Some(h)))
                .collect(),
        ),
        (None, None) => None,
    };
    // The case's range is validated by the model builder (aero.speed_min/max/count).
    let speeds = match &a.speeds {
        Some(t) => parse_speeds(t)?,
        None => flight.speeds_m_s(),
    };
    let s = assemble(&model);
    let avail = modal::available(&s);
    let n = a.modes.unwrap_or(avail.min(10));
    check_mode_count(n, &s)?;
    let modes = opts.timed("modes", || modal::solve(&s, Some(n)))?;
    for w in &modes.warnings {
        eprintln!("warning: {w}");
    }
    let theory = match a.theory {
        TheoryArg::Unsteady => Theory::Unsteady,
        TheoryArg::QuasiSteady => Theory::QuasiSteady,
        TheoryArg::Steady => Theory::Steady,
    };
    let aero = AeroModel::new(&model, &s, modes.shapes(), theory)
        .expect("checked: the case has aerodynamic segments");
    let damping_phys = damping_matrix(&s, &model.damping)?;
    let (damping, g) = modal_structural_damping(&damping_phys, &modes);
    if a.method == MethodArg::Statespace {
        damping_phys.viscous("the state-space flutter method")?;
    }
    let statics = Divergence::new(&model, &s).expect("aerodynamic segments");
    let (u_lo, u_hi) = (speeds[0], *speeds.last().unwrap());
    // One flutter and divergence analysis at density ρ.
    let analyse = |rho: f64| -> Result<Analysis, Error> {
        let problem = FlutterProblem {
            aero: &aero,
            modes: &modes,
            damping: damping.clone(),
            g,
            rho,
        };
        let mut poles = None;
        let sweep = match a.method {
            MethodArg::Pk => problem.pk(&speeds, 1e-3)?,
            MethodArg::Statespace => {
                let c = damping_phys.viscous("the state-space flutter method")?;
                let sweep =
                    flexwing::aero::statespace_flutter(&model, &s, &modes, c, rho, &speeds, 1e-3)?;
                let result = sweep.flutter();
                poles = Some(sweep.poles);
                result
            }
            MethodArg::K => {
                let k_hi = 1.5 * modes.omega_rad_s[n - 1] * aero.b_ref_m / u_lo;
                let k_lo = 0.5 * modes.omega_rad_s[0] * aero.b_ref_m / u_hi;
                problem
                    .k_method(k_hi, k_lo, speeds.len().max(200), 1e-3)?
                    .within(u_lo, u_hi)
            }
        };
        let divergence = statics.speed(rho)?;
        Ok(Analysis {
            rho,
            poles,
            sweep,
            divergence,
        })
    };
    if let Some(conditions) = sweep {
        return run_sweep(&a, opts, &model.title, &conditions, (u_lo, u_hi), &analyse);
    }
    let Analysis {
        sweep,
        divergence,
        poles,
        ..
    } = opts.timed(
        &format!(
            "{} sweep, {} speeds x {n} branches",
            a.method.name(),
            speeds.len()
        ),
        || analyse(rho),
    )?;
    let (branches, points) = (&sweep.branches, &sweep.points);
    let warnings = sweep.warnings();
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let warnings: Vec<String> = modes.warnings.iter().cloned().chain(warnings).collect();
    if let (Some(path), Some(poles)) = (&a.root_locus, &poles) {
        let top = 1.2 * modes.omega_rad_s[n.min(4) - 1];
        plot::save(
            &plot::root_locus(&model.title, &speeds, poles, points, top),
            path,
            opts.force,
        )?;
    }
    let method = a.method.name();
    if let Some(path) = &a.csv {
        let mut t = Table::new(&[
            "branch",
            "label",
            "speed_m_s",
            "omega_rad_s",
            "f_hz",
            "damping",
            "k",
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
                ]);
            }
        }
        t.write_csv(path, opts.force)?;
    }
    if let Some(path) = &a.plot {
        plot::save(
            &plot::flutter_diagram(&model.title, branches, points),
            path,
            opts.force,
        )?;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    if a.json {
        print_json(&json!({
            "method": method,
            "density_kg_m3": rho,
            "flutter": points.iter().map(flutter_json).collect::<Vec<_>>(),
            "divergence": divergence.map(|u| json!({"speed_m_s": u})),
            "status": sweep.status(),
            "stable_everywhere": sweep.stable_everywhere(),
            "findings": sweep.findings.iter().map(finding_json).collect::<Vec<_>>(),
            "warnings": warnings,
            "branches": branches.iter().map(|b| json!({"label": b.label, "speed_m_s": b.speed_m_s, "omega_rad_s": b.omega_rad_s, "damping": b.damping, "k": b.k})).collect::<Vec<_>>(),
        }));
        return Ok(());
    }
    println!(
        "{} — {} method, ρ = {rho:.4} kg/m³, {} modes, b_ref = {} m",
        model.title, method, n, aero.b_ref_m
    );
    for b in branches {
        println!("\n  BRANCH {} ({})", b.mode + 1, b.label);
        println!(
            "  {:>10} {:>10} {:>12} {:>10} {:>10}",
            "speed_m_s", "k", "damping", "f_hz", "omega_rad_s"
        );
        let stride = (b.speed_m_s.len() / 25).max(1);
        for i in (0..b.speed_m_s.len()).step_by(stride) {
            println!(
                "  {:>10.3} {:>10.4} {:>12.5} {:>10.4} {:>10.3}",
                b.speed_m_s[i],
                b.k[i],
                b.damping[i],
                b.omega_rad_s[i] / two_pi,
                b.omega_rad_s[i]
            );
        }
    }
    println!("\n  FLUTTER SUMMARY");
    if sweep.stable_everywhere() {
        println!(
            "  no flutter below {u_hi} m/s: every branch stable at every speed from {u_lo} m/s"
        );
    } else if points.is_empty() && sweep.findings.iter().all(|f| !f.is_warning()) {
        println!(
            "  every oscillatory root stable from {u_lo} to {u_hi} m/s; a real root crosses zero (below)"
        );
    }
    for f in &sweep.findings {
        println!("  {}", f.message());
    }
    for f in points {
        println!(
            "  flutter at {:.3} m/s, {:.3} rad/s ({:.4} Hz), k = {:.4}, branch {} ({})",
            f.speed_m_s,
            f.omega_rad_s,
            f.omega_rad_s / two_pi,
            f.k,
            f.branch + 1,
            f.label
        );
    }
    match divergence {
        Some(u) => println!("  divergence at {u:.3} m/s"),
        None => println!("  no divergence"),
    }
    Ok(())
}
