//! `damper simulate DESIGN.toml`: one design point, measured.

use std::io::IsTerminal;
use std::path::PathBuf;

use super::point::{PointArgs, RunArgs};
use super::progress::Bar;
use super::Failure;
use crate::config::{load_design, Overrides};
use crate::report::tables;
use crate::run;

/// Options of `damper simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML).
    pub design: PathBuf,
    /// The operating point.
    #[command(flatten)]
    pub point: PointArgs,
    /// The run.
    #[command(flatten)]
    pub run: RunArgs,
    /// Fidelity and tolerance.
    #[command(flatten)]
    pub fidelity: FidelityArgs,
    /// Print one JSON object (SI units) instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `--fidelity` and `--tolerance` (simulate, sweep).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct FidelityArgs {
    /// Fidelity preset: draft (10 % on b, 35 steps per contact), standard (5 %, 50), final
    /// (2 %, 100); replaces the file's fidelity, tolerance and steps per contact.
    #[arg(long)]
    pub fidelity: Option<String>,
    /// Keep averaging cycles until the relative error of b is below this (`5%` or `0.05`) or
    /// the budget (run.max_cycles, run.max_wall_time, run.max_steps) is spent.
    #[arg(long)]
    pub tolerance: Option<String>,
}

impl FidelityArgs {
    /// The overrides with the flags' fidelity and tolerance added.
    pub fn add_to(&self, overrides: Overrides) -> Overrides {
        Overrides {
            fidelity: self.fidelity.clone(),
            tolerance: self.tolerance.clone(),
            ..overrides
        }
    }
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let overrides = args.fidelity.add_to(args.point.with_run(&args.run));
    let design = load_design(&args.design, &overrides).map_err(Failure::bad_input)?;
    let plan = run::plan(&design).map_err(Failure::unstable)?;
    let mut bar = Bar::new(&design.name, !args.json && std::io::stderr().is_terminal());
    let out = run::run(&plan, None, &mut bar);
    bar.finish();
    let out = out.map_err(Failure::unstable)?;
    if args.json {
        out!("{}", tables::simulation_json(&design, &out));
    } else {
        out!("{}", tables::simulation_table(&design, &out));
        for w in tables::warnings(&out) {
            out!("warning: {w}");
        }
    }
    Ok(())
}
