//! What every subcommand shares: the case (a file or the built-in paper wing), output options.

use std::path::{Path, PathBuf};

use flexwing::Error;
use flexwing::model::Model;
use flexwing::model::overrides::Override;

pub struct Options {
    pub force: bool,
    pub verbose: bool,
    /// No progress bars (they are drawn only when stderr is a terminal anyway).
    pub quiet: bool,
}

impl Options {
    /// Runs a stage, logging `timing: LABEL: SECONDS s` to stderr with --verbose.
    pub fn timed<T>(&self, label: &str, stage: impl FnOnce() -> T) -> T {
        let start = std::time::Instant::now();
        let out = stage();
        if self.verbose {
            eprintln!("timing: {label}: {:.6} s", start.elapsed().as_secs_f64());
        }
        out
    }
}

/// The global `--set PATH=VALUE` edits, parsed once in `main` before any subcommand runs.
static OVERRIDES: std::sync::OnceLock<Vec<Override>> = std::sync::OnceLock::new();

/// Records the `--set` edits every case load applies.
pub fn set_overrides(specs: &[String]) -> Result<(), Error> {
    let parsed = specs
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    OVERRIDES.get_or_init(|| parsed);
    Ok(())
}

pub fn overrides() -> &'static [Override] {
    OVERRIDES.get().map_or(&[], Vec::as_slice)
}

/// The case file, or the built-in paper wing when none is given, with the `--set` edits.
pub fn load_model(case: Option<&Path>) -> Result<Model, Error> {
    match (case, overrides()) {
        (Some(p), []) => Model::load(p),
        (None, []) => Ok(Model::paper_wing()),
        (case, sets) => flexwing::model::overrides::load_with(case, sets),
    }
}

/// Checks every output target before any work is done, so a bad path fails fast.
pub fn check_outputs(paths: &[&Option<PathBuf>], opts: &Options) -> Result<(), Error> {
    for p in paths.iter().filter_map(|p| p.as_ref()) {
        flexwing::io::atomic::check_target(p, opts.force)?;
    }
    Ok(())
}

pub fn print_json(value: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).unwrap_or_default()
    );
}

use flexwing::assembly::{
    DampingMatrix, InputChannel, OutputChannel, Structure, assemble, channels, damping_matrix,
};

/// The named channels of a subcommand, as one group of flags.
#[derive(clap::Args)]
pub struct ChannelArgs {
    /// Input: generalized force NODE.DOF (NODE 1-based from the root, or root/tip; DOF v, theta,
    /// phi). Repeatable [default: tip.v and tip.phi].
    #[arg(long = "input", value_name = "NODE.DOF")]
    pub inputs: Vec<String>,
    /// Output NODE.DOF[.disp|.vel|.acc] (disp when omitted). Repeatable [default: tip.v and tip.phi].
    #[arg(long = "output", value_name = "NODE.DOF.Q")]
    pub outputs: Vec<String>,
}

/// A model with its assembled matrices, damping and named channels.
pub struct Prepared {
    pub model: Model,
    pub structure: Structure,
    pub damping: DampingMatrix,
    pub inputs: Vec<InputChannel>,
    pub outputs: Vec<OutputChannel>,
}

/// Loads the case, assembles it and resolves the channels (defaults: tip force and torque to tip
/// deflection and twist, as the paper's Fig. 11).
pub fn prepare(
    case: Option<&Path>,
    inputs: &[String],
    outputs: &[String],
) -> Result<Prepared, Error> {
    let model = load_model(case)?;
    let structure = assemble(&model);
    let inputs = channels::parse_inputs(inputs, &structure.dofs)?;
    let outputs = channels::parse_outputs(outputs, &structure.dofs)?;
    let damping = damping_matrix(&structure, &model.damping)?;
    Ok(Prepared {
        model,
        structure,
        damping,
        inputs,
        outputs,
    })
}

/// Validates a `--modes N` request against the model.
pub fn check_mode_count(n: usize, s: &Structure) -> Result<(), Error> {
    let avail = flexwing::modal::available(s);
    if n == 0 || n > avail {
        return Err(flexwing::InputError::new(
            "--modes",
            format!("{n} modes requested, the model has {avail} free DoFs"),
        )
        .hint(format!("use 1..={avail}"))
        .into());
    }
    Ok(())
}

/// The aeroservoelastic plant of a case at `speed` (m/s): `modes` modes (default 10), channels by
/// name (plant defaults when empty), density from the flag or the case.
pub fn plant_for(
    case: Option<&Path>,
    speed: f64,
    density: Option<f64>,
    modes: Option<usize>,
    inputs: &[String],
    outputs: &[String],
) -> Result<
    (
        Model,
        flexwing::statespace::StateSpace,
        flexwing::modal::Modes,
    ),
    Error,
> {
    use flexwing::aero::{PlantInput, PlantOutput, default_channels, plant};
    let model = load_model(case)?;
    if !(speed > 0.0 && speed.is_finite()) {
        return Err(flexwing::InputError::new(
            "--speed",
            format!("speed must be > 0 m/s, got {speed}"),
        )
        .into());
    }
    let rho = crate::ase::density(density, None, model.flight.map(|f| f.density_kg_m3))?;
    let s = assemble(&model);
    let n = modes.unwrap_or(flexwing::modal::available(&s).min(10));
    check_mode_count(n, &s)?;
    let (mut ins, mut outs) = default_channels(&model, &s)?;
    if !inputs.is_empty() {
        ins = inputs
            .iter()
            .map(|t| PlantInput::parse(t, &model, &s))
            .collect::<Result<_, _>>()?;
    }
    if !outputs.is_empty() {
        outs = outputs
            .iter()
            .map(|t| PlantOutput::parse(t, &model, &s))
            .collect::<Result<_, _>>()?;
    }
    let c = damping_matrix(&s, &model.damping)?;
    let m = flexwing::modal::solve(&s, Some(n))?;
    let ss = plant(
        &model,
        &s,
        &m,
        c.viscous("the aeroservoelastic plant")?,
        speed,
        rho,
        &ins,
        &outs,
    )?;
    Ok((model, ss, m))
}

/// A progress bar on stderr for `len` units of work: drawn only when stderr is a terminal (the
/// indicatif default) and never with --quiet.
pub fn progress(opts: &Options, len: u64, what: &str) -> indicatif::ProgressBar {
    if opts.quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{percent}}% {what}, eta {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A spinner on stderr for work without steps (a large dense eigen solve).
pub fn spinner(opts: &Options, what: &str) -> indicatif::ProgressBar {
    if opts.quiet {
        return indicatif::ProgressBar::hidden();
    }
    let s = indicatif::ProgressBar::new_spinner();
    s.set_message(what.to_string());
    s.enable_steady_tick(std::time::Duration::from_millis(120));
    s
}
