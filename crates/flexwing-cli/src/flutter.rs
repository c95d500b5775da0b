use std::path::PathBuf;

use flexwing::aero::{AeroModel, Branch, FlutterPoint, FlutterProblem, Theory, divergence_speed};
use flexwing::assembly::{DampingMatrix, assemble, damping_matrix};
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
}

fn parse_speeds(text: &str) -> Result<Vec<f64>, Error> {
    let bad = |m: &str| {
        Error::from(
            InputError::new("--speeds", format!("'{text}': {m}"))
                .hint("START:STOP:N in m/s, e.g. 50:300:126"),
        )
    };
    let p: Vec<&str> = text.split(':').collect();
    if p.len() != 3 {
        return Err(bad("expected START:STOP:N"));
    }
    let (a, b): (f64, f64) = (
        p[0].trim()
            .parse()
            .map_err(|_| bad("START is not a number"))?,
        p[1].trim()
            .parse()
            .map_err(|_| bad("STOP is not a number"))?,
    );
    let n: usize = p[2]
        .trim()
        .parse()
        .map_err(|_| bad("N is not a whole number"))?;
    if !(a > 0.0 && a.is_finite() && b.is_finite()) {
        return Err(bad("speeds must be > 0 m/s"));
    }
    if b <= a {
        return Err(bad("the range is empty or reversed"));
    }
    if !(2..=1_000_000).contains(&n) {
        return Err(bad("N must be 2..=1000000"));
    }
    Ok((0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect())
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::from_path(p)?;
    }
    check_outputs(&[&a.csv, &a.plot], opts)?;
    let model = load_model(a.case.as_deref())?;
    if model.segments.iter().all(|s| s.aero.is_none()) {
        return Err(InputError::new(
            "segment.chord",
            format!("'{}' has no aerodynamic data", model.title),
        )
        .hint("give chord and elastic_axis on the segments, e.g. examples/goland_wing.toml")
        .into());
    }
    let flight = model.flight.unwrap_or(flexwing::model::Flight {
        density_kg_m3: 1.225,
        speed_min_m_s: 10.0,
        speed_max_m_s: 300.0,
        speed_count: 100,
    });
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
    let speeds = match &a.speeds {
        Some(t) => parse_speeds(t)?,
        None => parse_speeds(&format!(
            "{}:{}:{}",
            flight.speed_min_m_s, flight.speed_max_m_s, flight.speed_count
        ))?,
    };
    let s = assemble(&model);
    let avail = modal::available(&s);
    let n = a.modes.unwrap_or(avail.min(10));
    check_mode_count(n, &s)?;
    let modes = opts.timed("modes", || modal::solve(&s, Some(n)))?;
    let theory = match a.theory {
        TheoryArg::Unsteady => Theory::Unsteady,
        TheoryArg::QuasiSteady => Theory::QuasiSteady,
        TheoryArg::Steady => Theory::Steady,
    };
    let aero = AeroModel::new(&model, &s, modes.shapes(), theory)
        .expect("checked: the case has aerodynamic segments");
    let (damping, g) = match damping_matrix(&s, &model.damping)? {
        DampingMatrix::Viscous(c) => (modes.shapes().transpose() * &c * modes.shapes(), 0.0),
        DampingMatrix::Hysteretic { g } => (flexwing::faer::Mat::zeros(n, n), g),
    };
    let problem = FlutterProblem {
        aero: &aero,
        modes: &modes,
        damping,
        g,
        rho,
    };
    let (u_lo, u_hi) = (speeds[0], *speeds.last().unwrap());
    let (branches, points): (Vec<Branch>, Vec<FlutterPoint>) = match a.method {
        MethodArg::Pk => opts.timed(
            &format!("p-k sweep, {} speeds x {n} branches", speeds.len()),
            || problem.pk(&speeds, 1e-3),
        )?,
        MethodArg::K => {
            let k_hi = 1.5 * modes.omega_rad_s[n - 1] * aero.b_ref_m / u_lo;
            let k_lo = 0.5 * modes.omega_rad_s[0] * aero.b_ref_m / u_hi;
            let (b, p) = problem.k_method(k_hi, k_lo, speeds.len().max(200), 1e-3)?;
            (
                b,
                p.into_iter()
                    .filter(|f| f.speed_m_s >= u_lo && f.speed_m_s <= u_hi)
                    .collect(),
            )
        }
    };
    let identity = flexwing::faer::Mat::<f64>::identity(s.len(), s.len());
    let phys = AeroModel::new(&model, &s, identity.as_ref(), Theory::Steady)
        .expect("aerodynamic segments");
    let divergence = divergence_speed(&phys, &s.stiffness().to_owned(), rho)?;
    let method = if a.method == MethodArg::Pk { "pk" } else { "k" };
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
        for b in &branches {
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
            &plot::flutter_diagram(&model.title, &branches, &points),
            path,
            opts.force,
        )?;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    if a.json {
        print_json(&json!({
            "method": method,
            "density_kg_m3": rho,
            "flutter": points.iter().map(|f| json!({"speed_m_s": f.speed_m_s, "omega_rad_s": f.omega_rad_s, "f_hz": f.omega_rad_s / two_pi, "k": f.k, "branch": f.branch + 1, "label": f.label})).collect::<Vec<_>>(),
            "divergence": divergence.map(|u| json!({"speed_m_s": u})),
            "branches": branches.iter().map(|b| json!({"label": b.label, "speed_m_s": b.speed_m_s, "omega_rad_s": b.omega_rad_s, "damping": b.damping, "k": b.k})).collect::<Vec<_>>(),
        }));
        return Ok(());
    }
    println!(
        "{} — {} method, ρ = {rho:.4} kg/m³, {} modes, b_ref = {} m",
        model.title, method, n, aero.b_ref_m
    );
    for b in &branches {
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
    if points.is_empty() {
        println!("  no flutter below {u_hi} m/s");
    }
    for f in &points {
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
