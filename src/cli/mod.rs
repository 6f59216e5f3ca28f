//! The `damper` command line: parse arguments, load the design (file, then command-line
//! overrides), call the layers below, print. Errors become a message and a non-zero exit code.

/// `println!` that ends the program quietly when standard output is closed (`damper … | head`)
/// instead of panicking on the broken pipe.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout().lock(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
        }
    }};
}

mod bench;
mod convergence;
mod design;
mod figures;
mod point;
mod progress;
mod regime;
mod simulate;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Size granular dampers with a validated soft-particle simulation.
#[derive(Debug, Parser)]
#[command(name = "damper", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one design point and print the measurements (b, dissipated power, balance).
    Simulate(simulate::Args),
    /// Particle-steps per second of the core on named scenes.
    Bench(bench::Args),
    /// The damping regime of an operating point, its margins to the boundaries and the b the
    /// scaling laws predict (instant, no simulation).
    Regime(regime::Args),
    /// Sweep frequency × velocity amplitude (fast or slow cooling), resumable, shardable;
    /// `sweep merge OUT IN…` merges shard files.
    Sweep(sweep::Args),
    /// Error of b against run time: statistical (cycles) and discretisation (steps per contact), with a recommendation.
    Convergence(convergence::Args),
    /// The paper's figures, fitted constants and report from sweep results files (no simulation).
    Figures(figures::Args),
    /// The whole sizing job: phase diagram, confirmatory runs, tuning, optimum, robustness, and
    /// a report with charts in reports/<name>/.
    Design(design::Args),
}

/// Exit code for input that was refused (bad design file or option).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a run that was refused as unstable or stopped by a guard.
pub const EXIT_UNSTABLE: u8 = 3;

/// A failure with the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    fn bad_input(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: EXIT_BAD_INPUT,
            error: error.into(),
        }
    }
    fn unstable(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: EXIT_UNSTABLE,
            error: error.into(),
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Failure { code: 1, error }
    }
}

/// Entry point of the `damper` binary.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_BAD_INPUT } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Regime(args) => regime::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Convergence(args) => convergence::run(args),
        Command::Figures(args) => figures::run(args),
        Command::Design(args) => design::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}
