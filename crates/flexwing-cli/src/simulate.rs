use std::path::PathBuf;

use flexwing::analysis::structural::{self, InitialMode, SimulateOptions, Steps};
use flexwing::time::{Hold, Signal, TimeHistory};
use flexwing::{Error, InputError, plot};

use crate::common::outln;
use crate::common::{Options, check_named_outputs, locate_in_case, print_notes, structural};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Exact discretization, input held constant over a step.
    Zoh,
    /// Exact discretization, input linear between samples.
    Foh,
    /// Newmark-β average acceleration on M q̈ + C q̇ + K q = F (sparse; for large models).
    Newmark,
}

#[derive(clap::Args)]
#[command(after_help = "SIGNALS (one --signal per --input, in order):
  chirp:F0:F1:T[:A]        linear chirp from F0 to F1 Hz over T s, amplitude A (default 1), 0 after T
  logchirp:F0:F1:T[:A]     logarithmic chirp
  sine:F[:A[:PHASE_DEG]]   sine of F Hz
  step:A[:T0]              step of A from T0 s
  impulse:AREA[:WIDTH[:T0]] rectangular pulse of the given area (default width: one step)
  1-cos:DURATION:A[:T0]    1-cos pulse of peak A
  file:PATH                CSV of time_s,value (header optional), linearly interpolated
  vonkarman:SIGMA:L[:DURATION]  (with --controller) von Karman turbulence, RMS SIGMA m/s, scale
                           length L m, by spectral synthesis (exact PSD to Nyquist) from --seed

CLOSED LOOP (--speed U --controller K.mat): --signal INPUT=SIGNAL for each exogenous plant input
(gust in m/s; a 1-cos gust of length H m at U m/s lasts H/U s), actuator limits from [actuator]
max_angle/max_rate or --flap-limit/--flap-rate-limit; outputs add flapN.angle, flapN.rate and the
controller's commands, and the run's summary says when a limit was hit.

EXAMPLES:
  flexwing simulate examples/goland_wing.toml --speed 151 --controller K.mat --signal gust=1-cos:0.3:1 --flap-limit 0.26 --flap-rate-limit 2 --csv g.csv
  flexwing simulate --input 5.v --signal chirp:0:25:10 --output 5.v.acc --dt 1e-3 --plot chirp.png
  flexwing simulate --input 5.phi --signal chirp:10:30:10 --output 5.phi.acc --method newmark
  flexwing simulate --input 5.v --signal sine:59.4 --duration 1 --output 2.v.acc --output 3.v.acc")]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// Input NODE.DOF, repeatable.
    #[arg(
        long = "input",
        value_name = "NODE.DOF",
        required_unless_present = "controller"
    )]
    inputs: Vec<String>,
    /// Input signal, one per --input (grammar below); with --controller also INPUT=SIGNAL.
    #[arg(long = "signal", value_name = "SIGNAL", required = true)]
    signals: Vec<String>,
    /// Output NODE.DOF[.disp|.vel|.acc], repeatable [default: tip.v and tip.phi].
    #[arg(long = "output", value_name = "NODE.DOF.Q")]
    outputs: Vec<String>,
    /// Time step (s).
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    dt: f64,
    /// Duration (s) [default: the signals' natural end, e.g. the chirp's T].
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    #[arg(long, value_enum, default_value_t = Method::Zoh)]
    method: Method,
    /// Modal coordinates over the first N modes (zoh/foh only); with --speed the plant's basis
    /// [default 10].
    #[arg(long)]
    modes: Option<usize>,
    /// Simulate the aeroservoelastic plant at this speed (m/s); inputs then also take flapN
    /// (flap command, rad) and gust (m/s, e.g. --signal 1-cos:0.2:5), outputs flapN,
    /// root.bending_moment, root.torque. ZOH or FOH.
    #[arg(long, allow_hyphen_values = true)]
    speed: Option<f64>,
    /// With --speed: air density (kg/m³) [default: the case's].
    #[arg(long, allow_hyphen_values = true, requires = "speed")]
    density: Option<f64>,
    /// Initial displacement along a mode shape: K[:AMPLITUDE] (mass-normalised mode K, default amplitude 1).
    #[arg(long, value_name = "K[:A]")]
    initial_mode: Option<String>,
    /// With --speed: close the loop with this controller (.mat/.npz/.json; inputs plant outputs,
    /// outputs plant inputs, by label) and simulate the closed-loop response to the exogenous
    /// inputs (the gust) with the actuator limits active.
    #[arg(long, value_name = "FILE", requires = "speed")]
    controller: Option<PathBuf>,
    /// With --controller: flap position limit |β| ≤ RAD [default: [actuator] max_angle].
    #[arg(
        long,
        value_name = "RAD",
        allow_hyphen_values = true,
        requires = "controller"
    )]
    flap_limit: Option<f64>,
    /// With --controller: flap rate limit |β̇| ≤ RAD_S [default: [actuator] max_rate].
    #[arg(
        long,
        value_name = "RAD_S",
        allow_hyphen_values = true,
        requires = "controller"
    )]
    flap_rate_limit: Option<f64>,
    /// Seed of the turbulence's random line amplitudes (vonkarman signals).
    #[arg(long, default_value_t = 0, requires = "controller")]
    seed: u64,
    /// Write t_s, inputs and outputs as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Plot inputs and outputs against time (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::for_flag(p, "--plot")?;
    }
    check_named_outputs(&[("--csv", &a.csv), ("--plot", &a.plot)], opts)?;
    if let Some(path) = &a.controller {
        return simulate_closed_loop(&a, opts, path);
    }
    let mut options = SimulateOptions {
        method: match a.method {
            Method::Zoh => structural::Method::Zoh,
            Method::Foh => structural::Method::Foh,
            Method::Newmark => structural::Method::Newmark,
        },
        dt_s: a.dt,
        duration_s: a.duration,
        signals: Vec::new(),
        initial_mode: None,
        modes: a.modes,
    };
    options.signals = a
        .signals
        .iter()
        .map(|s| Signal::parse(s, "--signal"))
        .collect::<Result<_, _>>()?;
    // A signal's error names it as the user wrote it ('chirp:0:25:10'), not by its number.
    let Steps { duration_s, steps } = options.steps(a.inputs.len()).map_err(|e| match e {
        Error::Input(mut i) => {
            for (j, text) in a.signals.iter().enumerate() {
                if let Some(rest) = i.message.strip_prefix(&format!("signal {}: ", j + 1)) {
                    i.message = format!("'{text}': {rest}");
                    break;
                }
            }
            Error::Input(i)
        }
        e => e,
    })?;
    // What the run stores: t, u and y whole, and the CSV text of them.
    flexwing::limits::check_memory(
        "dt_s",
        "the time history",
        steps as f64
            * (1 + a.signals.len() + a.outputs.len().max(2)) as f64
            * (8.0 + if a.csv.is_some() { 120.0 } else { 0.0 }),
    )?;
    if let Some(speed) = a.speed {
        return simulate_plant(&a, opts, speed, &options.signals, steps, duration_s);
    }
    let st = structural(a.case.as_deref(), &a.inputs, &a.outputs)?;
    // --initial-mode K[:AMP]: q(0) = AMP·φ_K (η_K(0) = AMP in modal coordinates).
    if let Some(text) = &a.initial_mode {
        let (k, amp) = text.split_once(':').unwrap_or((text, "1"));
        let bad = || {
            Error::from(InputError::new(
                "--initial-mode",
                format!("'{text}' is not K[:AMPLITUDE]"),
            ))
        };
        options.initial_mode = Some(InitialMode {
            mode: k.parse().map_err(|_| bad())?,
            amplitude: amp.parse().map_err(|_| bad())?,
        });
    }
    // A bar for long runs, advanced every 4096 steps.
    let bar = crate::common::progress(opts, steps as u64, "of the time steps");
    let mut k = 0u64;
    let r = st.simulate(&options, &mut || {
        k += 1;
        if k.is_multiple_of(4096) {
            bar.inc(4096);
        }
    });
    bar.finish_and_clear();
    let r = r.map_err(|e| locate_in_case(a.case.as_deref(), e))?;
    print_notes(&r.notes);
    let history = &r.history;
    if let Some(path) = &a.csv {
        history.table().write_csv(path, opts.force)?;
    }
    if let Some(path) = &a.plot {
        plot::save(
            &plot::time_response(&st.model().title, history),
            path,
            opts.force,
        )?;
    }
    outln!(
        "{} — {} steps of {} s ({} s) by {}, {:.3} s",
        st.model().title,
        r.steps,
        r.dt_s,
        r.duration_s,
        r.method.label(),
        r.seconds
    )?;
    report_outputs(history)?;
    Ok(())
}

/// `simulate --speed`: the aeroservoelastic plant by exact ZOH/FOH discretization.
fn simulate_plant(
    a: &Args,
    opts: &Options,
    speed: f64,
    signals: &[Signal],
    steps: usize,
    duration: f64,
) -> Result<(), Error> {
    let hold = match a.method {
        Method::Zoh => Hold::Zoh,
        Method::Foh => Hold::Foh,
        Method::Newmark => {
            return Err(InputError::new(
                "--method",
                "the aeroservoelastic plant is simulated by zoh or foh",
            )
            .into());
        }
    };
    if a.initial_mode.is_some() {
        return Err(InputError::new("--initial-mode", "not available with --speed").into());
    }
    let options = flexwing::analysis::plant::PlantOptions {
        air: a.density.map(flexwing::analysis::Air::Density),
        modes: a.modes,
        inputs: a.inputs.clone(),
        outputs: a.outputs.clone(),
        ..flexwing::analysis::plant::PlantOptions::new(speed)
    };
    let (model, plant) = crate::common::plant_for(a.case.as_deref(), &options)?;
    let n_states = plant.state_space.n_states();
    // The run itself is the library's (actuator limits included), as the Python package's.
    let sim = flexwing::analysis::plant::simulate(&model, &plant, a.dt, hold, signals, steps)?;
    if sim.saturated {
        eprintln!("actuator limits active: nonlinear simulation (saturated flap angle and rate)");
    }
    let history = sim.history;
    if let Some(path) = &a.csv {
        history.table().write_csv(path, opts.force)?;
    }
    let title = format!("{} at {speed} m/s", model.title);
    if let Some(path) = &a.plot {
        plot::save(&plot::time_response(&title, &history), path, opts.force)?;
    }
    outln!(
        "{title} — {steps} steps of {} s ({duration} s), {} states, {:.3} s",
        a.dt,
        n_states,
        sim.seconds
    )?;
    report_outputs(&history)?;
    Ok(())
}

/// Peak and final value of every output, one line each.
fn report_outputs(history: &TimeHistory) -> Result<(), Error> {
    for (label, y) in history.outputs.iter().zip(&history.y) {
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        outln!(
            "  {label}: peak |y| = {peak:.6e}, final = {:.6e}",
            y.last().copied().unwrap_or(0.0)
        )?;
    }
    Ok(())
}

/// The exogenous inputs and their signals: `--signal INPUT=SIGNAL` each, or one `--input` per
/// `--signal`.
fn excitation_pairs(a: &Args) -> Result<Vec<(String, String)>, Error> {
    fn labelled(s: &str) -> Option<(&str, &str)> {
        s.split_once('=')
            .filter(|(l, _)| !l.contains(':') && !l.is_empty())
    }
    if a.inputs.is_empty() {
        return a
            .signals
            .iter()
            .map(|s| {
                labelled(s)
                    .map(|(l, v)| (l.trim().to_string(), v.to_string()))
                    .ok_or_else(|| {
                        InputError::new(
                            "--signal",
                            format!("'{s}' names no input: with --controller write INPUT=SIGNAL"),
                        )
                        .hint(
                            "e.g. --signal gust=1-cos:0.3:1 (or --input gust --signal 1-cos:0.3:1)",
                        )
                        .into()
                    })
            })
            .collect();
    }
    if a.inputs.len() != a.signals.len() || a.signals.iter().any(|s| labelled(s).is_some()) {
        return Err(InputError::new(
            "--signal",
            format!(
                "{} --input for {} --signal: give one --input per --signal, or every signal as INPUT=SIGNAL without --input",
                a.inputs.len(),
                a.signals.len()
            ),
        )
        .into());
    }
    Ok(a.inputs
        .iter()
        .cloned()
        .zip(a.signals.iter().cloned())
        .collect())
}

/// `simulate --speed U --controller K`: the closed-loop gust response with actuator limits
/// ([`flexwing::analysis::gust_response::simulate_closed_loop`]).
fn simulate_closed_loop(a: &Args, opts: &Options, path: &std::path::Path) -> Result<(), Error> {
    use flexwing::analysis::gust_response::{
        Excitation, FlapLimits, GustResponseOptions, simulate_closed_loop,
    };
    let Some(speed) = a.speed else {
        return Err(InputError::new("--controller", "needs --speed U (m/s)").into());
    };
    if a.method != Method::Zoh {
        return Err(InputError::new(
            "--method",
            "the closed loop is integrated by exact ZOH steps with the actuator limits between them (zoh only)",
        )
        .into());
    }
    if a.initial_mode.is_some() {
        return Err(InputError::new("--initial-mode", "not available with --controller").into());
    }
    let excitation = excitation_pairs(a)?
        .into_iter()
        .map(|(l, s)| Ok((l, Excitation::parse(&s, "--signal")?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let model = crate::common::load_model(a.case.as_deref())?;
    let k = crate::control::read_controller(path)?;
    crate::control::check_controller(&model, &k, path)?;
    let options = GustResponseOptions {
        speed_m_s: speed,
        air: a.density.map(flexwing::analysis::Air::Density),
        modes: a.modes,
        excitation,
        outputs: a.outputs.clone(),
        dt_s: a.dt,
        duration_s: a.duration,
        limits: FlapLimits {
            angle_rad: a.flap_limit,
            rate_rad_s: a.flap_rate_limit,
        },
        seed: a.seed,
    };
    let started = std::time::Instant::now();
    let r = simulate_closed_loop(&model, &k, &options).map_err(|e| {
        let e = match e {
            Error::Input(mut ie) if ie.field.starts_with("controller") => {
                ie.file.get_or_insert_with(|| path.to_path_buf());
                Error::Input(ie)
            }
            e => e,
        };
        let e = crate::common::flag_names(
            e,
            &[
                ("excitation", "--signal"),
                ("limits.angle_rad", "--flap-limit"),
                ("limits.rate_rad_s", "--flap-rate-limit"),
            ],
        );
        locate_in_case(a.case.as_deref(), crate::common::cli_vocabulary(e))
    })?;
    let elapsed = started.elapsed();
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let history = &r.history;
    if let Some(p) = &a.csv {
        history.table().write_csv(p, opts.force)?;
    }
    let title = format!(
        "{} at {speed} m/s, closed loop ({})",
        model.title,
        path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned()
        )
    );
    if let Some(p) = &a.plot {
        plot::save(&plot::time_response(&title, history), p, opts.force)?;
    }
    outln!(
        "{title} — {} steps of {} s ({} s), controller {} states ({}), linear loop rightmost Re λ = {:.4} 1/s, {:.3} s",
        r.steps,
        r.dt_s,
        r.duration_s,
        r.controller_states,
        if r.controller_dt_s > 0.0 {
            format!("sampled every {} s", r.controller_dt_s)
        } else {
            "continuous".to_string()
        },
        r.closed_loop_rate_1_s,
        elapsed.as_secs_f64()
    )?;
    let lim = |v: Option<f64>, unit: &str| v.map_or("none".to_string(), |v| format!("±{v} {unit}"));
    for f in &r.flaps {
        outln!(
            "  {}: peak |angle| = {:.6e} rad (limit {}), peak |rate| = {:.6e} rad/s (limit {}); on the position limit {:.2} %, on the rate limit {:.2} % of the run{}",
            f.flap,
            f.peak_angle_rad,
            lim(f.angle_limit_rad, "rad"),
            f.peak_rate_rad_s,
            lim(f.rate_limit_rad_s, "rad/s"),
            100.0 * f.time_on_angle_limit,
            100.0 * f.time_on_rate_limit,
            match f.first_limit_s {
                Some(t) => format!(" — LIMIT HIT first at {t:.4} s"),
                None => " — within its limits".to_string(),
            }
        )?;
    }
    report_outputs(history)?;
    Ok(())
}
