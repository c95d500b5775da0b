//! Glue of the control features (issue 14): `--reduce N` of `ase` and `statespace`,
//! `flutter --method statespace --controller FILE`.

use std::path::{Path, PathBuf};

use flexwing::analysis::closed_loop::{ClosedLoopFlutter, ClosedLoopOptions, closed_loop_flutter};
use flexwing::analysis::flutter::FlutterResult;
use flexwing::control::{
    Reduction, balanced_residualization, balanced_truncation, hinf_error_on_grid,
};
use flexwing::model::Model;
use flexwing::statespace::StateSpace;
use flexwing::{Error, InputError};

use crate::common::outln;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReduceMethod {
    /// Balanced truncation (D kept; the error is largest at low frequency).
    Truncation,
    /// Balanced residualization, singular perturbation (the DC gain of the stable part exact).
    Residualization,
}

impl ReduceMethod {
    fn name(self) -> &'static str {
        match self {
            ReduceMethod::Truncation => "balanced truncation",
            ReduceMethod::Residualization => "balanced residualization",
        }
    }
}

/// The `--reduce N` flags of a command that writes a state space.
#[derive(clap::Args, Clone)]
pub struct ReduceArgs {
    /// Reduce the state space to N states by balanced reduction (unstable modes kept exactly,
    /// counted in N); prints the Hankel singular values, the bound 2·Σ(discarded σ) and the
    /// H∞ error on a frequency grid.
    #[arg(long, value_name = "N")]
    pub reduce: Option<usize>,
    /// With --reduce: the reduction method.
    #[arg(long, value_enum, default_value_t = ReduceMethod::Truncation)]
    pub reduce_method: ReduceMethod,
}

/// Points of the H∞ check grid, log-spaced.
const HINF_GRID_POINTS: usize = 2000;

/// The check grid: 2000 log-spaced points from 10⁻³ to 10³ × the largest |λ| of the full
/// system, plus every pole's |Im λ| (the lightly damped peaks, where the error is largest).
fn hinf_grid(sys: &StateSpace) -> Result<Vec<f64>, Error> {
    let poles = sys.poles()?;
    let top = poles.iter().map(|p| p.norm()).fold(1e-3, f64::max);
    let (lo, hi) = ((1e-3 * top).log10(), (1e3 * top).log10());
    let mut w: Vec<f64> = (0..HINF_GRID_POINTS)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / (HINF_GRID_POINTS - 1) as f64))
        .collect();
    w.extend(poles.iter().filter(|p| p.im > 0.0).map(|p| p.im));
    w.push(0.0);
    Ok(w)
}

/// `--reduce` takes a continuous system: refused with `--discrete` before any work.
pub fn check_reduce(args: &ReduceArgs, discrete: Option<f64>) -> Result<(), Error> {
    if args.reduce == Some(0) {
        return Err(
            InputError::new("--reduce", "0 states: nothing of the dynamics is left")
                .hint("N >= 1, and at least the number of unstable poles")
                .into(),
        );
    }
    if args.reduce.is_some() && discrete.is_some() {
        return Err(InputError::new(
            "--reduce",
            "reduces a continuous system; not with --discrete",
        )
        .hint("export the reduced continuous system, or drop --reduce")
        .into());
    }
    Ok(())
}

/// Reduces `sys` as `args` asks (or returns it unchanged) and prints the reduction's numbers.
pub fn reduce(
    sys: StateSpace,
    args: &ReduceArgs,
) -> Result<(StateSpace, Option<Reduction>), Error> {
    let Some(order) = args.reduce else {
        return Ok((sys, None));
    };
    if sys.dt != 0.0 {
        return Err(InputError::new("--reduce", "reduces a continuous system")
            .hint("reduce first and discretize the reduced system, or drop --discrete")
            .into());
    }
    let map = |e: Error| match e {
        Error::Input(mut ie) if ie.field == "order" => {
            ie.field = "--reduce".into();
            Error::Input(ie)
        }
        e => e,
    };
    let r = match args.reduce_method {
        ReduceMethod::Truncation => balanced_truncation(&sys, order),
        ReduceMethod::Residualization => balanced_residualization(&sys, order),
    }
    .map_err(map)?;
    let grid = hinf_grid(&sys)?;
    let (err, at) = hinf_error_on_grid(&sys, &r.system, &grid)?;
    let hsv = &r.hankel;
    let kept = r.system.n_states() - r.unstable;
    outln!(
        "{}: {} → {} states ({} unstable kept exactly, {} of {} stable kept)",
        args.reduce_method.name(),
        sys.n_states(),
        r.system.n_states(),
        r.unstable,
        kept,
        hsv.len()
    )?;
    let show: Vec<String> = hsv
        .iter()
        .take(kept + 5)
        .map(|s| format!("{s:.4e}"))
        .collect();
    outln!(
        "  Hankel singular values: {}{}",
        show.join(" "),
        if hsv.len() > kept + 5 { " …" } else { "" }
    )?;
    outln!(
        "  a-priori bound 2·Σ(discarded σ) = {:.4e}; H∞ error on {} frequencies = {:.4e} at {:.4} rad/s",
        r.bound,
        grid.len(),
        err,
        at
    )?;
    // The bound is a theorem (Glover 1984); a grid error above it (beyond round-off) is a
    // failed reduction, never a number printed in silence.
    if err > r.bound * (1.0 + 1e-6) + 1e-12 * hsv.first().copied().unwrap_or(0.0) {
        return Err(Error::Singular {
            stage: "balanced reduction".into(),
            detail: format!(
                "the H∞ error on the grid {err:.4e} exceeds the bound {:.4e}",
                r.bound
            ),
        });
    }
    let system = r.system.clone();
    Ok((system, Some(r)))
}

/// Reads `--controller FILE`; errors keep the file's name.
pub fn read_controller(path: &Path) -> Result<StateSpace, Error> {
    flexwing::io::read_state_space(path)
}

/// A library error about the controller's channels, located in the controller file.
fn in_controller(e: Error, path: &Path) -> Error {
    match e {
        Error::Input(mut ie) if ie.field.starts_with("controller") => {
            ie.file.get_or_insert_with(|| path.to_path_buf());
            Error::Input(ie)
        }
        e => e,
    }
}

/// Every controller channel is a plant channel (before the sweeps).
pub fn check_controller(model: &Model, controller: &StateSpace, path: &Path) -> Result<(), Error> {
    flexwing::analysis::closed_loop::check_controller(model, controller)
        .map_err(|e| in_controller(e, path))
}

/// The closed-loop sweep of `flutter --controller`.
pub fn closed_loop(
    model: &Model,
    controller: &StateSpace,
    path: &Path,
    options: ClosedLoopOptions,
) -> Result<ClosedLoopFlutter, Error> {
    closed_loop_flutter(model, controller, &options).map_err(|e| in_controller(e, path))
}

/// The margins over the sweep of `flutter --controller --margins`.
pub fn margins(
    model: &Model,
    controller: &StateSpace,
    path: &Path,
    options: ClosedLoopOptions,
) -> Result<flexwing::analysis::margins::MarginSweep, Error> {
    flexwing::analysis::margins::margins_over_speeds(model, controller, &options)
        .map_err(|e| in_controller(e, path))
}

/// The JSON of `flutter --controller`: the closed loop and the open-loop result.
pub fn closed_loop_json(cl: &ClosedLoopFlutter, open: &FlutterResult) -> serde_json::Value {
    serde_json::json!({
        "method": "statespace",
        "closed_loop": cl,
        "open_loop": open,
    })
}

/// The text summary: closed-loop crossings beside the open-loop flutter and divergence speeds.
pub fn print_closed_loop(
    title: &str,
    controller: &Path,
    cl: &ClosedLoopFlutter,
    open: &FlutterResult,
) {
    let speeds = &cl.speeds_m_s;
    let (u_lo, u_hi) = (speeds[0], speeds[speeds.len() - 1]);
    println!(
        "{title} — closed loop with {} ({} states, {}, {} -> {}), ρ = {:.4} kg/m³, {} speeds {u_lo}–{u_hi} m/s",
        controller.display(),
        cl.controller_states,
        if cl.dt > 0.0 {
            format!("sampled at {} s, plant by ZOH", cl.dt)
        } else {
            "continuous".to_string()
        },
        cl.controller_inputs.join(", "),
        cl.controller_outputs.join(", "),
        cl.density_kg_m3,
        speeds.len()
    );
    println!("\n  CLOSED-LOOP SUMMARY");
    match cl.status {
        "stable" => println!("  closed loop stable at every speed from {u_lo} to {u_hi} m/s"),
        "unstable_at_lowest" => println!(
            "  closed loop UNSTABLE at the lowest speed {u_lo} m/s (rate {:.4e} 1/s)",
            cl.growth_rate_1_s[0]
        ),
        _ => {}
    }
    for c in &cl.crossings {
        if c.kind == "flutter" {
            println!(
                "  closed-loop flutter {} at {:.3} m/s, {:.4} Hz",
                c.direction, c.speed_m_s, c.frequency_hz
            );
        } else {
            println!(
                "  closed-loop divergence (real pole) {} at {:.3} m/s",
                c.direction, c.speed_m_s
            );
        }
    }
    // The closed loop's structural branches (its V-g): where each goes unstable.
    for f in &cl.sweep.points {
        println!(
            "  closed-loop branch {} ({}) flutter at {:.3} m/s, {:.4} Hz",
            f.branch + 1,
            f.label,
            f.speed_m_s,
            f.omega_rad_s / (2.0 * std::f64::consts::PI)
        );
    }
    for f in &cl.sweep.findings {
        println!("  closed-loop branch {}: {}", f.branch() + 1, f.message());
    }
    println!("\n  OPEN LOOP (same plant, no controller)");
    let pts = &open.sweep.points;
    if pts.is_empty() {
        println!("  no open-loop flutter point within the sweep");
    }
    for f in pts {
        println!(
            "  flutter at {:.3} m/s, {:.4} Hz, branch {} ({})",
            f.speed_m_s,
            f.omega_rad_s / (2.0 * std::f64::consts::PI),
            f.branch + 1,
            f.label
        );
    }
    match open.divergence_m_s {
        Some(u) => println!("  divergence at {u:.3} m/s"),
        None => println!("  no divergence"),
    }
    if let (Some(c), Some(o)) = (cl.flutter_speed_m_s, pts.first()) {
        println!(
            "\n  flutter speed {:.3} → {:.3} m/s ({:+.1} %)",
            o.speed_m_s,
            c,
            100.0 * (c / o.speed_m_s - 1.0)
        );
    }
    for w in &cl.warnings {
        eprintln!("warning: {w}");
    }
}

/// `flexwing control`: the LQG compensator.
#[derive(clap::Args)]
#[command(after_help = "WEIGHTS AND NOISE:
  --weights LABEL=W,...: performance outputs (plant output labels, each divided by its
            steady-state gain from the commands, or its peak gain when it has none) and the key
            `command` for the flap-command weight r
            [default: root.bending_moment=1,tip.phi=1,command=1]
  --noise gust=Q,sensor=S: gust process-noise intensity ((m/s)^2 s) and sensor noise relative to
            each sensor's gain as above [default: gust=1,sensor=0.01]
  No state weight: the design depends only on the plant's transfer functions (a lossless
  --reduce gives the same compensator). --reduce N must be below the plant's order.

EXAMPLE:
  flexwing control examples/goland_wing.toml --speed 150 --sensors tip.phi,root.bending_moment --out K.mat")]
pub struct DesignArgs {
    /// Case file (TOML) with aerodynamic segments, [[flap]] and [actuator].
    case: Option<PathBuf>,
    /// Design speed U (m/s).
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
    /// Measured plant outputs, comma-separated (NODE.DOF[.disp|.vel|.acc], root.bending_moment, …).
    #[arg(long, value_delimiter = ',', required = true)]
    sensors: Vec<String>,
    /// Commanded plant inputs [default: every flap command].
    #[arg(long, value_delimiter = ',')]
    commands: Vec<String>,
    /// Regulator weights LABEL=W (see below).
    #[arg(long, value_delimiter = ',')]
    weights: Vec<String>,
    /// Noise intensities gust=Q,sensor=S (see below).
    #[arg(long, value_delimiter = ',')]
    noise: Vec<String>,
    #[command(flatten)]
    reduce: ReduceArgs,
    /// Discretize the compensator by zero-order hold with this sample time (s).
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    discrete: Option<f64>,
    /// Loop transfer recovery at the plant input: add fictitious process noise q²·B_u B_uᵀ on
    /// the commands to the Kalman filter (Doyle–Stein; larger q recovers more of the LQR
    /// loop's margins, ≥ 6 dB and ≥ 60°, at the cost of a faster filter).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    ltr: Option<f64>,
    /// Output file: .json, .npz or .mat.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

fn pairs(items: &[String], flag: &str) -> Result<Vec<(String, f64)>, Error> {
    items
        .iter()
        .map(|t| {
            let (k, v) = t.split_once('=').ok_or_else(|| {
                Error::from(
                    InputError::new(flag, format!("'{t}' is not KEY=VALUE"))
                        .hint("e.g. root.bending_moment=1,command=0.1"),
                )
            })?;
            let x: f64 = v.trim().parse().map_err(|_| {
                Error::from(InputError::new(
                    flag,
                    format!("'{v}' in '{t}' is not a number"),
                ))
            })?;
            Ok((k.trim().to_string(), x))
        })
        .collect()
}

pub fn run_design(a: DesignArgs, opts: &crate::common::Options) -> Result<(), Error> {
    use flexwing::analysis::Air;
    use flexwing::analysis::control::{LqgOptions, design_lqg};
    flexwing::io::export::ExportFormat::from_path(&a.out)?;
    crate::common::check_named_outputs(&[("--out", &Some(a.out.clone()))], opts)?;
    let mut o = LqgOptions::new(a.speed, a.sensors.clone());
    o.air = match (a.density, a.altitude) {
        (Some(r), _) => Some(Air::Density(r)),
        (None, Some(h)) => Some(Air::Altitude(h)),
        (None, None) => None,
    };
    o.modes = a.modes;
    o.commands = a.commands.clone();
    for (k, w) in pairs(&a.weights, "--weights")? {
        if k == "command" {
            o.command_weight = w;
        } else {
            o.weights.push((k, w));
        }
    }
    for (k, v) in pairs(&a.noise, "--noise")? {
        match k.as_str() {
            "gust" => o.gust_intensity = v,
            "sensor" => o.sensor_noise = v,
            other => {
                return Err(InputError::new("--noise", format!("unknown key '{other}'"))
                    .hint("gust=Q,sensor=S")
                    .into());
            }
        }
    }
    o.reduce = a.reduce.reduce;
    o.residualize = a.reduce.reduce_method == ReduceMethod::Residualization;
    o.discrete_dt_s = a.discrete;
    o.ltr = a.ltr;
    let model = crate::common::load_model(a.case.as_deref())?;
    let d = opts
        .timed("LQG design", || design_lqg(&model, &o))
        .map_err(|e| {
            crate::common::flag_names(
                e,
                &[
                    ("sensors", "--sensors"),
                    ("commands", "--commands"),
                    ("weights", "--weights"),
                    ("command_weight", "--weights"),
                    ("gust_intensity", "--noise"),
                    ("sensor_noise", "--noise"),
                    ("reduce", "--reduce"),
                    ("ltr", "--ltr"),
                ],
            )
        })?;
    flexwing::io::write_state_space(&d.controller, &a.out, opts.force)?;
    let k = &d.controller;
    outln!(
        "{} at U = {} m/s, ρ = {:.4} kg/m³: LQG compensator {} states ({} -> {}){} -> {}",
        model.title,
        d.speed_m_s,
        d.density_kg_m3,
        k.n_states(),
        k.inputs.join(", "),
        k.outputs.join(", "),
        if k.dt > 0.0 {
            format!(", ZOH at {} s", k.dt)
        } else {
            String::new()
        },
        a.out.display()
    )?;
    if let (Some(h), Some(b)) = (&d.hankel, d.reduction_bound) {
        outln!(
            "  design plant reduced {} → {} states (bound 2·Σ discarded σ = {b:.4e}; largest σ {:.4e})",
            d.plant_states,
            d.design_states,
            h.first().copied().unwrap_or(0.0)
        )?;
    }
    let scales = |v: &[flexwing::control::OutputScale]| {
        v.iter()
            .map(|s| {
                format!(
                    "{} {:.4e}{}",
                    s.output,
                    s.scale,
                    if s.basis == "peak" { " (peak)" } else { "" }
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    outln!(
        "  output scales (steady-state gain from the commands): weights {}; sensors {}",
        scales(&d.weight_scales),
        scales(&d.sensor_scales)
    )?;
    outln!(
        "  Riccati relative residuals: regulator {:.2e}, Kalman filter {:.2e}",
        d.regulator_residual,
        d.estimator_residual
    )?;
    outln!(
        "  full plant ({} states): open-loop rightmost Re λ = {:.4} 1/s, closed loop {:.4} 1/s",
        d.plant_states,
        d.open_loop_rate_1_s,
        d.closed_loop_rate_1_s
    )?;
    outln!(
        "  margins at the command (loop broken at {}): {}",
        k.outputs.join(", "),
        margin_line(&d.margins, k.outputs.len())
    )?;
    for w in &d.margins.warnings {
        eprintln!("warning: margins: {w}");
    }
    for w in &d.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// One line of margins: GM⁺/GM⁻, PM, the disk margin and min σ(I + L).
pub fn margin_line(m: &flexwing::analysis::margins::Margins, commands: usize) -> String {
    if !m.closed_loop_stable {
        return format!(
            "none: the closed loop is unstable (min σ(I + L) = {:.4})",
            m.min_singular_value
        );
    }
    let opt = |v: Option<f64>, f: Option<f64>, unit: &str| match (v, f) {
        (Some(v), Some(f)) => format!("{v:+.2} {unit} at {f:.3} Hz"),
        _ if commands > 1 => "n/a (several commands)".to_string(),
        _ => "none on the grid".to_string(),
    };
    format!(
        "gain {} / {}, phase {}, disk α = {} (±{} dB, ±{}°), min σ(I + L) = {:.4} at {:.3} Hz; P = {} open-loop unstable pole(s)",
        opt(
            m.gain_margin_db_upper,
            m.gain_margin_upper_frequency_hz,
            "dB"
        ),
        opt(
            m.gain_margin_db_lower,
            m.gain_margin_lower_frequency_hz,
            "dB"
        ),
        match (m.phase_margin_deg, m.phase_margin_frequency_hz) {
            (Some(v), Some(f)) => format!("{v:.2}° at {f:.3} Hz"),
            _ if commands > 1 => "n/a (several commands)".to_string(),
            _ => "none on the grid".to_string(),
        },
        m.disk_margin.map_or("-".into(), |a| format!("{a:.4}")),
        m.disk_gain_margin_db
            .map_or("∞".into(), |g| format!("{g:.2}")),
        m.disk_phase_margin_deg
            .map_or("-".into(), |p| format!("{p:.2}")),
        m.min_singular_value,
        m.min_singular_value_frequency_hz,
        m.open_loop_unstable_poles
    )
}

/// The margins' table of `flutter --controller --margins`.
pub fn print_margins(sweep: &flexwing::analysis::margins::MarginSweep) {
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    println!(
        "\n  MARGINS AT THE ACTUATOR INPUT (loop broken at {}; GM+/GM- from the Nyquist crossings, P open-loop unstable poles)",
        sweep.loop_broken_at.join(", ")
    );
    println!(
        "  {:>10} {:>6} {:>3} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>8}",
        "speed_m_s",
        "stable",
        "P",
        "GM+_dB",
        "GM-_dB",
        "PM_deg",
        "disk_a",
        "diskGM_dB",
        "diskPM_deg",
        "min_sv"
    );
    for s in &sweep.margins {
        let m = &s.margins;
        println!(
            "  {:>10.3} {:>6} {:>3} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>8.4}",
            s.speed_m_s,
            if m.closed_loop_stable { "yes" } else { "NO" },
            m.open_loop_unstable_poles,
            f(m.gain_margin_db_upper),
            f(m.gain_margin_db_lower),
            f(m.phase_margin_deg),
            m.disk_margin.map_or("-".to_string(), |a| format!("{a:.4}")),
            f(m.disk_gain_margin_db),
            f(m.disk_phase_margin_deg),
            m.min_singular_value
        );
    }
}
