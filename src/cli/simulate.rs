//! `damper simulate DESIGN.toml`: one design point, measured.

use std::io::IsTerminal;
use std::path::PathBuf;

use super::point::{PointArgs, RunArgs};
use super::progress::Bar;
use super::Failure;
use crate::design::load::load_design;
use crate::design::runner;
use crate::report::tables;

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
    /// Print one JSON object (SI units) instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let design =
        load_design(&args.design, &args.point.with_run(&args.run)).map_err(Failure::bad_input)?;
    let plan = runner::plan(&design).map_err(Failure::unstable)?;
    let mut bar = Bar::new(&design.name, !args.json && std::io::stderr().is_terminal());
    let out = runner::run(&plan, None, &mut bar);
    bar.finish();
    let out = out.map_err(Failure::unstable)?;
    if args.json {
        println!("{}", tables::simulation_json(&design, &out));
    } else {
        println!("{}", tables::simulation_table(&design, &out));
        for w in tables::warnings(&out) {
            println!("warning: {w}");
        }
    }
    Ok(())
}
