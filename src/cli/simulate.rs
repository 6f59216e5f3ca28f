//! `damper simulate DESIGN.toml`: one design point, measured.

use std::io::IsTerminal;
use std::path::PathBuf;

use super::progress::Bar;
use super::Failure;
use crate::design::load::{load_design, Overrides};
use crate::design::runner;
use crate::report::tables;

/// Options of `damper simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML).
    pub design: PathBuf,
    /// Driving frequency (replaces the file's), e.g. `20` (Hz) or `"20 Hz"`.
    #[arg(long, allow_hyphen_values = true)]
    pub frequency: Option<String>,
    /// Displacement amplitude A, e.g. `0.004` (m) or `"4 mm"`.
    #[arg(
        long,
        allow_hyphen_values = true,
        conflicts_with = "velocity_amplitude"
    )]
    pub amplitude: Option<String>,
    /// Velocity amplitude Aω, e.g. `6` (m/s) or `"600 cm/s"`.
    #[arg(long, allow_hyphen_values = true)]
    pub velocity_amplitude: Option<String>,
    /// Driving cycles discarded before measuring.
    #[arg(long)]
    pub cycles_skip: Option<usize>,
    /// Driving cycles averaged.
    #[arg(long)]
    pub cycles_avg: Option<usize>,
    /// Seed of the random initial state.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of grains (replaces the file's count or fill fraction).
    #[arg(long)]
    pub grains: Option<usize>,
    /// Print one JSON object (SI units) instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl Args {
    fn overrides(&self) -> Overrides {
        Overrides {
            frequency: self.frequency.clone(),
            amplitude: self.amplitude.clone(),
            velocity_amplitude: self.velocity_amplitude.clone(),
            cycles_skip: self.cycles_skip,
            cycles_avg: self.cycles_avg,
            seed: self.seed,
            grains: self.grains,
        }
    }
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let design = load_design(&args.design, &args.overrides()).map_err(Failure::bad_input)?;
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
