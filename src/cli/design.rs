//! `damper design DESIGN.toml`: the whole sizing job (phase diagram, confirmatory runs, tuning,
//! optimum, robustness) and its report in `reports/<name>/` (or `--out`).

use std::io::IsTerminal;
use std::path::PathBuf;

use super::point::{PointArgs, RunArgs};
use super::progress::Bar;
use super::Failure;
use crate::config::load_design;
use crate::design::error::JobError;
use crate::design::job::{self, Hooks, JobSettings};
use crate::report::design_report;
use crate::run::Progress;

/// Options of `damper design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML).
    pub design: PathBuf,
    /// Report folder (default: the design's report.dir, `reports/<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Confirmatory seeds at the operating point and at the optimum.
    #[arg(long, default_value_t = job::DEFAULT_SEEDS)]
    pub seeds: usize,
    /// Print the outcome as one JSON object (SI units) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The operating point.
    #[command(flatten)]
    pub point: PointArgs,
    /// The run (applies to every simulation of the job).
    #[command(flatten)]
    pub run: RunArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let design =
        load_design(&args.design, &args.point.with_run(&args.run)).map_err(Failure::bad_input)?;
    let settings = JobSettings {
        seeds: args.seeds,
        ..JobSettings::default()
    };
    let show = !args.json && std::io::stderr().is_terminal();
    let mut lines: Vec<String> = Vec::new();
    let quiet = args.json;
    let mut log = |s: &str| {
        if !quiet {
            eprintln!("{s}");
        }
        lines.push(s.to_string());
    };
    let mut on_run = |label: &str| -> Box<dyn Progress> { Box::new(Bar::new(label, show)) };
    let outcome = job::run_job(
        &design,
        &settings,
        &mut Hooks {
            log: &mut log,
            on_run: &mut on_run,
        },
    )
    .map_err(|e| match e {
        JobError::BadInput(_) => Failure::bad_input(e),
        JobError::Run { .. } => Failure::unstable(e),
        JobError::Tune(_) => Failure::from(anyhow::Error::new(e)),
    })?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| design.report.dir.clone());
    let files = design_report::write(&outcome, &design, &dir, &lines)
        .map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    if args.json {
        let mut v =
            serde_json::to_value(&outcome).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
        v["report"] = serde_json::json!({
            "dir": files.dir,
            "markdown": files.markdown,
            "files": files.files,
        });
        out!("{v}");
    } else {
        out!("{}", design_report::summary_table(&outcome));
        for w in &outcome.warnings {
            out!("warning: {w}");
        }
        out!("report: {}", files.markdown.display());
        for c in &files.charts {
            out!("chart: {} (and .svg)", c.png.display());
        }
    }
    Ok(())
}
