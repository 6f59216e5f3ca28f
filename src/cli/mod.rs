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
mod output;
mod pictures;
mod pockets;
mod point;
mod progress;
mod regime;
mod response;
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
    /// The pocket study's fit, held-out test and report from its sweeps' results (no simulation).
    Pockets(pockets::Args),
    /// The whole sizing job: phase diagram, confirmatory runs, tuning, optimum, robustness, and
    /// a report with charts in reports/<name>/.
    Design(design::Args),
    /// The damper on its mode: frequency response with and without it, peak reduction, loss
    /// factor, added mass and a ring-down (needs mechanism.modal_mass).
    Response(response::Args),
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
        Command::Pockets(args) => pockets::run(args),
        Command::Design(args) => design::run(args),
        Command::Response(args) => response::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", shortened(&said_once(&f.error)));
            ExitCode::from(f.code)
        }
    }
}

/// The error and its causes, each said once: a cause whose text the message before it already
/// holds (an I/O error a wrapper quotes, "No such file or directory (os error 2)") is left out.
fn said_once(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Longest line of an error message on the console: a message that quotes a long input line
/// (a TOML error shows the line and a caret under it) is cut, not echoed whole.
const MAX_MESSAGE_LINE: usize = 1000;

/// `message` with every line cut to [`MAX_MESSAGE_LINE`] characters; a long caret line (only
/// spaces, `|` and `^`) becomes a pointer to the column the message gives.
fn shortened(message: &str) -> String {
    message
        .lines()
        .map(|line| {
            let line = line.trim_end();
            if line.chars().count() > MAX_MESSAGE_LINE
                && line.chars().all(|c| matches!(c, ' ' | '|' | '^'))
            {
                "  | (the column the message gives)".to_string()
            } else {
                crate::config::units::cut(line, MAX_MESSAGE_LINE)
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_said_once_and_cut_short() {
        // A wrapper that quotes its cause (as the design and sweep errors do).
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file (os error 2)");
        let e = anyhow::Error::new(io).context("cannot read x.toml: No such file (os error 2)");
        assert_eq!(
            said_once(&e),
            "cannot read x.toml: No such file (os error 2)"
        );
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = anyhow::Error::new(io).context("cannot read x.toml");
        assert_eq!(said_once(&e), "cannot read x.toml: gone");
        let long = format!(
            "1 | {}\n  | {}^\nkey with no value",
            "x".repeat(5000),
            " ".repeat(4990)
        );
        let short = shortened(&long);
        assert!(short.len() < 1200, "{}", short.len());
        assert!(short.contains("4004 more characters") && short.ends_with("key with no value"));
    }
}
