//! `flexwing`: the command-line front end. Glue only: parse flags, call the library, print.
//!
//! Exit codes: 0 ok, 1 analysis failed, 2 bad input or usage.

mod aero;
mod ase;
mod check;
mod common;
mod control;
mod correlate;
mod flutter;
mod frf;
mod matrices;
mod modes;
mod progress;
mod report;
mod simulate;
mod statespace;
mod sweep;
mod update;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "flexwing", version, about = "Flexible-wing FEM: modes, state space, frequency and time response", long_about = None)]
struct Cli {
    /// Overwrite output files that already exist.
    #[arg(long, global = true, help_heading = "Global options")]
    force: bool,
    /// Log the time each stage takes to stderr.
    #[arg(long, global = true, help_heading = "Global options")]
    verbose: bool,
    /// No progress bars.
    #[arg(long, global = true, help_heading = "Global options")]
    quiet: bool,
    /// Edit a numeric case-file value before the analysis, e.g. --set segment.1.elements=1000
    /// (lists numbered from 1). Repeatable.
    #[arg(
        long = "set",
        global = true,
        value_name = "PATH=VALUE",
        help_heading = "Global options"
    )]
    set: Vec<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Natural frequencies, mode shapes and labels.
    ///
    /// Example: flexwing modes examples/goland_wing.toml --count 6 --plot modes.svg
    Modes(modes::Args),
    /// Validate a case file and print a summary (exit 2 on bad input).
    ///
    /// Example: flexwing check examples/paper_wing.toml
    Check(check::Args),
    /// Export the state-space model (A, B, C, D) with labels to .json, .npz or .mat.
    ///
    /// Example: flexwing statespace --input 5.v --input 5.phi --output 5.v.acc --out wing.mat
    Statespace(statespace::Args),
    /// Frequency response and Bode plot between named inputs and outputs.
    ///
    /// Example: flexwing frf --input tip.v --output tip.v --omega 1:1000:2000:log --plot bode.png
    Frf(frf::Args),
    /// Time simulation (ZOH, FOH or Newmark) with chirp, sine, step, impulse, 1-cos or file inputs.
    ///
    /// Example: flexwing simulate --input 5.v --signal chirp:0:25:10 --output 5.v.acc --plot chirp.png
    Simulate(simulate::Args),
    /// Flutter (p-k or k method) and divergence with Theodorsen strip theory or the doublet lattice (aero.theory).
    ///
    /// Example: flexwing flutter examples/goland_wing.toml --json
    Flutter(flutter::Args),
    /// Aeroservoelastic plant (structure + unsteady aerodynamics + flap actuator) as a state space.
    ///
    /// Example: flexwing ase examples/goland_wing.toml --speed 123 --out plant.mat
    Ase(ase::Args),
    /// LQG flutter-suppression compensator on the (optionally reduced) plant at one speed.
    ///
    /// Example: flexwing control examples/goland_wing.toml --speed 150 --sensors tip.phi,root.bending_moment --out K.mat
    Control(control::DesignArgs),
    /// Doublet-lattice boxes, Q_hh(k) with mode labels and (--aic) Q_jj(k) as .npz/.mat/.json.
    ///
    /// Example: flexwing aero examples/goland_wing_dlm.toml --out goland_aero.npz
    Aero(aero::Args),
    /// The assembled sparse mass and stiffness matrices as .npz (scipy.sparse CSC arrays).
    ///
    /// Example: flexwing matrices --set segment.1.elements=100000 --out wing.npz
    Matrices(matrices::Args),
    /// Self-contained HTML report (case, modes, Bode, chirp response, flutter) with SVG/PNG/CSV.
    ///
    /// Example: flexwing report examples/goland_wing.toml --out goland_report
    Report(report::Args),
    /// One analysis (modes or flutter) over a grid or sample of case-file values, in parallel,
    /// appended to a resumable CSV; --shard I/N splits it across machines.
    ///
    /// Example: flexwing sweep examples/goland_wing.toml --set segment.1.EI=8e6:12e6:11 --analysis flutter --csv sweep.csv
    Sweep(sweep::Args),
    /// Test-analysis correlation: measured modes (UFF or CSV) against the model's: MAC matrix,
    /// pairs, frequency errors, COMAC.
    ///
    /// Example: flexwing correlate examples/gvt_wing.toml --test examples/gvt_wing_test.uff --plot mac.svg
    Correlate(correlate::Args),
    /// Model updating: case-file values fitted to measured modes (Levenberg-Marquardt, analytic
    /// eigen-sensitivities); writes the updated case file, comments kept.
    ///
    /// Example: flexwing update examples/gvt_wing.toml --test examples/gvt_wing_test.uff --parameter segment.1.EI --parameter segment.2.GJ --out updated.toml
    Update(update::Args),
    /// Shell completions on stdout.
    ///
    /// Example: flexwing completions bash > /etc/bash_completion.d/flexwing
    Completions {
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// A closed pipe (`flexwing modes --json | head`) ends the process quietly, as for any Unix
/// tool, instead of a panic from println!.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: resetting a signal disposition to its default before any other thread runs.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Interrupts (SIGINT, SIGTERM, SIGHUP) remove the temporary files and directories being written
/// before the process dies of the signal: they are blocked in every thread and taken by one
/// thread that waits for them (no code runs in a signal handler). A file-size limit (SIGXFSZ) is
/// ignored, so the write fails with EFBIG and is reported like a full disk.
fn handle_signals() {
    #[cfg(unix)]
    // SAFETY: plain libc calls on a signal set we own, before any other thread is started (the
    // threads started later inherit the mask).
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, sig);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        let spawned = std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                let mut sig: libc::c_int = 0;
                if libc::sigwait(&set, &mut sig) != 0 {
                    return;
                }
                flexwing::io::atomic::remove_temps();
                flexwing::io::atomic::remove_created();
                // Die of the signal itself, so the parent sees how the process ended.
                libc::signal(sig, libc::SIG_DFL);
                let mut one: libc::sigset_t = std::mem::zeroed();
                libc::sigemptyset(&mut one);
                libc::sigaddset(&mut one, sig);
                libc::pthread_sigmask(libc::SIG_UNBLOCK, &one, std::ptr::null_mut());
                libc::raise(sig);
                std::process::exit(128 + sig);
            });
        if spawned.is_err() {
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

/// Ends the process after an error: temporary files and the outputs this run already created
/// removed (a command leaves all its outputs or none), one line on stderr, the error's exit
/// code. A closed standard output (EPIPE with SIGPIPE ignored by the parent) ends quietly with 0,
/// as `head` expects of a producer.
pub fn fatal(e: &flexwing::Error) -> ! {
    flexwing::io::atomic::remove_temps();
    if let flexwing::Error::Io { source, .. } = e
        && source.kind() == std::io::ErrorKind::BrokenPipe
    {
        std::process::exit(0);
    }
    flexwing::io::atomic::remove_created();
    eprintln!("error: {e}");
    std::process::exit(e.exit_code());
}

/// A write to standard output that still panics (a `println!` somewhere) is reported as the
/// write error it is (exit 1), not as a crash (exit 101).
fn stdout_panics_are_errors() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(rest) = msg.strip_prefix("failed printing to stdout: ") {
            flexwing::io::atomic::remove_temps();
            if rest.contains("Broken pipe") {
                std::process::exit(0);
            }
            flexwing::io::atomic::remove_created();
            eprintln!("error: standard output: {rest}");
            std::process::exit(1);
        }
        if msg.starts_with("failed printing to stderr") {
            // Nowhere left to say it: fail quietly.
            flexwing::io::atomic::remove_temps();
            flexwing::io::atomic::remove_created();
            std::process::exit(1);
        }
        flexwing::io::atomic::remove_temps();
        default(info);
    }));
}

fn main() {
    restore_sigpipe();
    handle_signals();
    stdout_panics_are_errors();
    // Help and version text go to stdout: a failed write (a full disk) is exit 1, not 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use std::io::Write;
            let printed = e.print().and_then(|()| {
                if e.use_stderr() {
                    std::io::stderr().flush()
                } else {
                    std::io::stdout().flush()
                }
            });
            if let Err(w) = printed {
                if !e.use_stderr() && w.kind() != std::io::ErrorKind::BrokenPipe {
                    eprintln!("error: standard output: {w}");
                }
                std::process::exit(1);
            }
            std::process::exit(e.exit_code());
        }
    };
    let opts = common::Options {
        force: cli.force,
        verbose: cli.verbose,
        quiet: cli.quiet,
    };
    // A sweep reads --set as axes (PATH=A:B:N); every other command as single edits.
    let sets = if matches!(cli.command, Command::Sweep(_)) {
        &[][..]
    } else {
        &cli.set[..]
    };
    let result = common::set_overrides(sets).and_then(|()| match cli.command {
        Command::Modes(a) => modes::run(a, &opts),
        Command::Check(a) => check::run(a, &opts),
        Command::Statespace(a) => statespace::run(a, &opts),
        Command::Frf(a) => frf::run(a, &opts),
        Command::Simulate(a) => simulate::run(a, &opts),
        Command::Flutter(a) => flutter::run(a, &opts),
        Command::Ase(a) => ase::run(a, &opts),
        Command::Control(a) => control::run_design(a, &opts),
        Command::Report(a) => report::run(a, &opts),
        Command::Matrices(a) => matrices::run(a, &opts),
        Command::Aero(a) => aero::run(a, &opts),
        Command::Sweep(a) => sweep::run(a, &cli.set, &opts),
        Command::Correlate(a) => correlate::run(a, &opts),
        Command::Update(a) => update::run(a, &opts),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "flexwing", &mut script);
            flexwing::io::atomic::write_stdout(&script)
        }
    });
    // What is still buffered (a last line without a newline) must reach stdout too.
    let result = result.and_then(|()| {
        use std::io::Write;
        std::io::stdout().flush().map_err(common::stdout_error)
    });
    if opts.verbose {
        eprintln!("timing: peak resident memory: {:.1} MiB", peak_rss_mib());
    }
    if let Err(e) = result.map_err(common::cli_vocabulary) {
        fatal(&e);
    }
}

/// Peak resident set size of this process (getrusage; Linux reports kilobytes).
fn peak_rss_mib() -> f64 {
    #[cfg(unix)]
    {
        // SAFETY: getrusage writes into the zeroed struct we own.
        let mut u: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0 {
            return u.ru_maxrss as f64 / 1024.0;
        }
    }
    f64::NAN
}
