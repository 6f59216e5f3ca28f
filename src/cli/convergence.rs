//! `damper convergence DESIGN.toml`: error of `b` against run time (statistical and
//! discretisation), a table for each, a log–log chart, and the cheapest settings that reach a
//! tolerance.

use std::io::IsTerminal;
use std::path::PathBuf;

use super::point::{PointArgs, RunArgs};
use super::progress::Bar;
use super::Failure;
use crate::config::units::parse_fraction;
use crate::config::{load_design, Overrides};
use crate::report::convergence as report;
use crate::run::Progress;
use crate::studies::convergence::{self, ConvergenceSettings};
use crate::studies::softening;

/// Options of `damper convergence`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML).
    pub design: PathBuf,
    /// Largest acceptable relative error of b, each of statistical and discretisation
    /// (`5%` or `0.05`).
    #[arg(long, default_value = "5%")]
    pub tolerance: String,
    /// Folder for the chart (default `<report dir of the design>/convergence`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object (SI units) instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Steps per contact of the discretisation curve, comma-separated (the largest is the
    /// reference).
    #[arg(long, value_delimiter = ',', default_values_t = convergence::DEFAULT_STEPS_PER_CONTACT.to_vec())]
    pub steps_per_contact: Vec<f64>,
    /// Measured cycles of the long run, in multiples of the design's cycles_avg.
    #[arg(long, default_value_t = convergence::DEFAULT_LENGTH_FACTOR)]
    pub length_factor: usize,
    /// Cycles averaged in each short run of the discretisation curve (default: cycles_avg).
    #[arg(long)]
    pub short_cycles: Option<usize>,
    /// Instead of the two curves: run the design at each softening factor of Y*
    /// (comma-separated, e.g. `1,10,100`) and show b ± error, dt and run time per factor.
    #[arg(long, value_delimiter = ',')]
    pub softening: Vec<f64>,
    /// The operating point.
    #[command(flatten)]
    pub point: PointArgs,
    /// The run (the long run measures length-factor times cycles_avg).
    #[command(flatten)]
    pub run: RunArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let tolerance = parse_fraction(&args.tolerance).map_err(|e| {
        Failure::bad_input(anyhow::anyhow!("--tolerance {:?}: {e}", args.tolerance))
    })?;
    let overrides = args.point.with_run(&args.run);
    if !args.softening.is_empty() {
        return softening_check(&args, &overrides);
    }
    let design = load_design(&args.design, &overrides).map_err(Failure::bad_input)?;
    let settings = ConvergenceSettings {
        tolerance,
        length_factor: args.length_factor,
        steps_per_contact: args.steps_per_contact.clone(),
        short_cycles: args.short_cycles,
    };
    let show = !args.json && std::io::stderr().is_terminal();
    let mut on_run = |label: &str| -> Box<dyn Progress> { Box::new(Bar::new(label, show)) };
    let result = convergence::measure(&design, &settings, &mut on_run).map_err(|e| match e {
        convergence::ConvergenceError::Settings(_) => Failure::bad_input(e),
        convergence::ConvergenceError::Run { .. } => Failure::unstable(e),
    })?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| design.report.dir.join("convergence"));
    let files =
        report::write_chart(&result, &dir).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    if args.json {
        let mut v =
            serde_json::to_value(&result).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
        v["chart"] = serde_json::json!({ "png": files.png, "svg": files.svg });
        out!("{v}");
    } else {
        print!("{}", report::text_report(&result));
        out!("chart: {} (and .svg)", files.png.display());
    }
    Ok(())
}

/// `--softening k1,k2,…`: b ± error, dt, steps and run time per softening factor, each factor's
/// design loaded through the overrides (`damper.softening (from --softening)`).
fn softening_check(args: &Args, overrides: &Overrides) -> Result<(), Failure> {
    let designs = softening::distinct_factors(&args.softening)
        .into_iter()
        .map(|k| load_design(&args.design, &overrides.with_softening(k)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(Failure::bad_input)?;
    let show = !args.json && std::io::stderr().is_terminal();
    let mut on_run = |label: &str| -> Box<dyn Progress> { Box::new(Bar::new(label, show)) };
    let points = softening::compare(&designs, &mut on_run);
    let name = designs.first().map_or("", |d| d.name.as_str());
    if args.json {
        let v = serde_json::json!({ "design": name, "softening": points });
        out!("{v}");
        return Ok(());
    }
    out!(
        "Softening check for design \"{name}\": Y* ÷ k with a·k^(2/5) (restitution unchanged); \
         the smallest factor that ran is the reference\n{}",
        report::softening_table(&points)
    );
    out!(
        "A change within twice its noise is not resolved: the softening then costs less than that in b."
    );
    Ok(())
}
