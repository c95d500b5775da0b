//! `flexwing`: the command-line front end. Glue only: parse flags, call the library, print.
//!
//! Exit codes: 0 ok, 1 analysis failed, 2 bad input or usage.

mod ase;
mod check;
mod common;
mod flutter;
mod frf;
mod matrices;
mod modes;
mod report;
mod simulate;
mod statespace;
mod sweep;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "flexwing", version, about = "Flexible-wing FEM: modes, state space, frequency and time response", long_about = None)]
struct Cli {
    /// Overwrite output files that already exist.
    #[arg(long, global = true)]
    force: bool,
    /// Log the time each stage takes to stderr.
    #[arg(long, global = true)]
    verbose: bool,
    /// No progress bars.
    #[arg(long, global = true)]
    quiet: bool,
    /// Edit a numeric case-file value before the analysis, e.g. --set segment.1.elements=1000
    /// (lists numbered from 1). Repeatable.
    #[arg(long = "set", global = true, value_name = "PATH=VALUE")]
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
    /// Flutter (p-k or k method) and divergence with Theodorsen strip theory.
    ///
    /// Example: flexwing flutter examples/goland_wing.toml --json
    Flutter(flutter::Args),
    /// Aeroservoelastic plant (structure + unsteady aerodynamics + flap actuator) as a state space.
    ///
    /// Example: flexwing ase examples/goland_wing.toml --speed 123 --out plant.mat
    Ase(ase::Args),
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

fn main() {
    restore_sigpipe();
    let cli = Cli::parse();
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
        Command::Report(a) => report::run(a, &opts),
        Command::Matrices(a) => matrices::run(a, &opts),
        Command::Sweep(a) => sweep::run(a, &cli.set, &opts),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(
                shell,
                &mut Cli::command(),
                "flexwing",
                &mut std::io::stdout(),
            );
            Ok(())
        }
    });
    if opts.verbose {
        eprintln!("timing: peak resident memory: {:.1} MiB", peak_rss_mib());
    }
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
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
