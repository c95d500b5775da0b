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

/// Names the flags of an input error from the library, which names its option fields
/// (`modes`, `speeds_m_s`): `map` pairs each field with this command's flag. The field and the
/// field quoted in backticks in the message and hint are replaced.
pub fn flag_names(e: Error, map: &[(&str, &str)]) -> Error {
    match e {
        // An error in a file names the file's own key or variable, not an option.
        Error::Input(i) if i.file.is_some() => Error::Input(i),
        Error::Input(mut i) => {
            for (field, flag) in map {
                if i.field == *field {
                    i.field = flag.to_string();
                }
                let quoted = format!("`{field}`");
                i.message = i.message.replace(&quoted, flag);
                i.hint = i.hint.map(|h| h.replace(&quoted, flag));
            }
            Error::Input(i)
        }
        e => e,
    }
}

/// The library's option fields and the flags that set them, for every command: library errors
/// name options (`modes`), the user typed flags (`--modes`). Applied once, in `main`, to every
/// error a command returns.
pub const OPTION_FLAGS: &[(&str, &str)] = &[
    ("modes", "--modes"),
    ("count", "--count"),
    ("speeds_m_s", "--speeds"),
    ("speed_m_s", "--speed"),
    ("density_kg_m3", "--density"),
    ("altitude_m", "--altitude"),
    ("inputs", "--input"),
    ("outputs", "--output"),
    ("override", "--set"),
    ("axis", "--set"),
    ("samples", "--samples"),
    ("shard", "--shard"),
    ("shift_hz", "--shift-hz"),
    ("solver", "--solver"),
    ("inverse", "--inverse"),
    ("journal", "--csv"),
    ("force", "--force"),
    ("path", "--out"),
    ("dt_s", "--dt"),
    ("duration_s", "--duration"),
    ("discrete_dt_s", "--discrete"),
    ("aerodynamics", "--aero"),
    ("lags", "--lags"),
    ("k_max", "--k-max"),
    ("rfa", "--rfa"),
    ("static_correction", "--static-correction"),
    ("tol", "--tol"),
    ("signals", "--signal"),
    ("method", "--method"),
    ("initial_mode", "--initial-mode"),
    ("omega_rad_s", "--omega"),
    ("theory", "--theory"),
];

/// [`flag_names`] with [`OPTION_FLAGS`].
pub fn cli_vocabulary(e: Error) -> Error {
    flag_names(e, OPTION_FLAGS)
}

/// Set when an output goes to standard output (`-`): the summaries then go to stderr.
static STDOUT_TAKEN: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Checks every output target before any work is done, so a bad path fails fast and nothing is
/// written when one of them is bad: each must be a writable regular file (or `-`, standard
/// output), absent unless --force, and no two may be the same file.
///
/// This unnamed form is for commands whose summary still prints on stdout: `-` is refused there,
/// as the output would be mixed with the summary.
pub fn check_outputs(paths: &[&Option<PathBuf>], opts: &Options) -> Result<(), Error> {
    if let Some(p) = paths
        .iter()
        .filter_map(|p| p.as_deref())
        .find(|p| flexwing::io::atomic::is_stdout(p))
    {
        return Err(flexwing::InputError::new(
            "",
            format!(
                "'{}': this command prints its summary on standard output",
                p.display()
            ),
        )
        .hint("name a file for this output")
        .into());
    }
    let named: Vec<(&str, &Option<PathBuf>)> = paths.iter().map(|p| ("", *p)).collect();
    check_named_outputs(&named, opts)
}

/// [`check_outputs`] with the flag of each output, which the messages then name.
pub fn check_named_outputs(
    paths: &[(&str, &Option<PathBuf>)],
    opts: &Options,
) -> Result<(), Error> {
    let set: Vec<(&str, &Path)> = paths
        .iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (*flag, p)))
        .collect();
    flexwing::io::atomic::check_targets(&set, opts.force)?;
    if set.iter().any(|(_, p)| flexwing::io::atomic::is_stdout(p)) {
        STDOUT_TAKEN.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    Ok(())
}

/// A failed write to standard output.
pub fn stdout_error(e: std::io::Error) -> Error {
    Error::Io {
        path: PathBuf::from("standard output"),
        source: e,
    }
}

/// One line of a command's summary: on stdout, or on stderr when an output took stdout (`-`).
/// Write errors (a full disk, a closed pipe) are returned, never a panic.
pub fn out_line(args: std::fmt::Arguments) -> Result<(), Error> {
    use std::io::Write;
    if STDOUT_TAKEN.load(std::sync::atomic::Ordering::Relaxed) {
        let _ = writeln!(std::io::stderr(), "{args}");
        return Ok(());
    }
    let mut o = std::io::stdout().lock();
    writeln!(o, "{args}").map_err(stdout_error)
}

/// `println!` that returns the write error: `outln!("…", x)?`.
macro_rules! outln {
    () => {
        $crate::common::out_line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::common::out_line(format_args!($($arg)*))
    };
}
pub(crate) use outln;

/// A result that did not serialise to JSON (a map key that is not a string: a library bug).
pub fn json_error(e: serde_json::Error) -> Error {
    Error::non_finite("JSON output", e.to_string())
}

/// Prints one JSON document on stdout, returning a write error.
pub fn try_print_json(value: &serde_json::Value) -> Result<(), Error> {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.push('\n');
    flexwing::io::atomic::write_stdout(text.as_bytes())
}

/// Prints one JSON document on stdout; a write error ends the process (exit 1, with a message).
pub fn print_json(value: &serde_json::Value) {
    if let Err(e) = try_print_json(value) {
        crate::fatal(&e);
    }
}

use flexwing::analysis::structural::{ChannelOptions, Note, Structural};

/// The named channels of a subcommand, as one group of flags.
#[derive(clap::Args)]
pub struct ChannelArgs {
    /// Input: generalized force NODE.DOF (NODE 1-based from the root, or root/tip; DOF v, theta,
    /// phi); on a [section] case also section.h (plunge force, down) and section.alpha (pitch
    /// moment, nose up). Repeatable [default: tip.v and tip.phi, a section's section.h and
    /// section.alpha; with frf --speed, the plant's (see ase)].
    #[arg(long = "input", value_name = "NODE.DOF")]
    pub inputs: Vec<String>,
    /// Output NODE.DOF[.disp|.vel|.acc] (disp when omitted), or a section's section.h (plunge,
    /// down) / section.alpha (pitch, nose up). Repeatable [default: tip.v and tip.phi, a
    /// section's section.h and section.alpha; with frf --speed, the plant's (see ase)].
    #[arg(long = "output", value_name = "NODE.DOF.Q")]
    pub outputs: Vec<String>,
}

/// The plant's channels (`ase`): the same flags as [`ChannelArgs`], with the plant's vocabulary
/// and defaults (one statement of them: [`flexwing::aero::ase::default_channels`]).
#[derive(clap::Args)]
pub struct PlantChannelArgs {
    /// Input: flapN (flap N command, rad), gust (vertical gust velocity, m/s) or a generalized
    /// force NODE.DOF. Repeatable [default: every flap command and the gust].
    #[arg(long = "input", value_name = "CHANNEL")]
    pub inputs: Vec<String>,
    /// Output: NODE.DOF[.disp|.vel|.acc], flapN (angle, rad), flapN.hinge_moment,
    /// root.bending_moment, root.torque (N·m). Repeatable [default: tip.v.acc, tip.phi, every flap
    /// angle, root.bending_moment and root.torque].
    #[arg(long = "output", value_name = "CHANNEL")]
    pub outputs: Vec<String>,
}

/// Gives a case-field error found after loading (`damping.kind` refused by an analysis) the
/// case file and the line:column of the field, as the case reader does.
pub fn locate_in_case(case: Option<&Path>, e: Error) -> Error {
    match (e, case) {
        (Error::Input(mut i), Some(path))
            if i.file.is_none() && (i.field.contains('.') || i.field.contains('[')) =>
        {
            if let Ok(text) = std::fs::read_to_string(path) {
                i.location = flexwing::model::case::locate(&text, &i.field);
                i.file = Some(path.to_path_buf());
            }
            Error::Input(i)
        }
        (e, _) => e,
    }
}

/// Loads the case and prepares its structural analyses on the named channels (defaults: tip
/// force and torque to tip deflection and twist, as the paper's Fig. 11).
pub fn structural(
    case: Option<&Path>,
    inputs: &[String],
    outputs: &[String],
) -> Result<Structural, Error> {
    let model = load_model(case)?;
    let channels = ChannelOptions {
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
    };
    Structural::new(model, &channels)
}

/// The text of a library note on stderr, in the CLI's vocabulary (its flags).
pub fn note_text(n: &Note) -> String {
    match n {
        Note::AutoSuperposition { dofs, modes } => format!(
            "{dofs} DoFs: modal superposition on the lowest {modes} modes (--modes N to choose)"
        ),
        Note::NumberedFromShift { shift_hz } => format!(
            "modes above {shift_hz} Hz: mode numbers and names count from the shift (1B is the first bending mode above it), not from the full spectrum"
        ),
        Note::ZohAccelerationSteps => "ZOH holds the input as a staircase: acceleration outputs include the response to its steps (larger on finer meshes); --method foh holds it piecewise linear".into(),
        // A note added to the library later: its own text, fields named as the library names them.
        n => n.message(),
    }
}

/// Prints the notes of a result on stderr, `note: ` first.
pub fn print_notes(notes: &[Note]) {
    for n in notes {
        eprintln!("note: {}", note_text(n));
    }
}

/// The aeroservoelastic plant of a case ([`flexwing::analysis::plant::plant`]), with the errors
/// in flag vocabulary and case-field errors located in the case file.
pub fn plant_for(
    case: Option<&Path>,
    options: &flexwing::analysis::plant::PlantOptions,
) -> Result<(Model, flexwing::analysis::plant::PlantResult), Error> {
    let model = load_model(case)?;
    let plant = flexwing::analysis::plant::plant(&model, options)
        .map_err(|e| locate_in_case(case, cli_vocabulary(e)))?;
    Ok((model, plant))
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

/// A progress bar of `len` items (`what`: "conditions") with an eta.
pub fn progress_bar(opts: &Options, len: u64, what: &str) -> indicatif::ProgressBar {
    if opts.quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, eta {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// `n` and the noun, singular for one: "1 mode", "6 modes".
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Option fields and backticked option names become this CLI's flags; other text stays.
    #[test]
    fn option_names_become_flags() {
        let e: Error = flexwing::InputError::new("lags", "bad `lags`, see `k_max` and lags")
            .hint("e.g. `lags` 0.1,0.3")
            .into();
        let Error::Input(i) = flag_names(e, OPTION_FLAGS) else {
            panic!("an input error stays one");
        };
        assert_eq!(i.field, "--lags");
        assert_eq!(i.message, "bad --lags, see --k-max and lags");
        assert_eq!(i.hint.as_deref(), Some("e.g. --lags 0.1,0.3"));
        let e: Error = flexwing::InputError::new("damping.kind", "`modes`").into();
        let Error::Input(i) = flag_names(e, OPTION_FLAGS) else {
            panic!("an input error stays one");
        };
        assert_eq!(
            (i.field.as_str(), i.message.as_str()),
            ("damping.kind", "--modes")
        );
    }
}
