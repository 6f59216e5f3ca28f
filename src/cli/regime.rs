//! `damper regime [DESIGN.toml]`: the damping regime of an operating point, its margins to the
//! regime boundaries and the `b` the scaling laws predict. Instant: no simulation.

use std::path::PathBuf;

use anyhow::anyhow;

use super::point::PointArgs;
use super::Failure;
use crate::config::{load_design, DesignError, Overrides};
use crate::physics::domain::Bed;
use crate::physics::operating::OperatingPoint;
use crate::physics::regime::{place, Calibration};
use crate::report::regime::{table, to_json};

/// Options of `damper regime`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML). Without it, give --frequency, --amplitude (or
    /// --velocity-amplitude), --box-length and --radius.
    pub design: Option<PathBuf>,
    /// The operating point (overrides the file's, or the quick point without a file).
    #[command(flatten)]
    pub point: PointArgs,
    /// Box length L along the shaking (without a design file), e.g. `"20 cm"`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "design")]
    pub box_length: Option<String>,
    /// Mean grain radius R (without a design file), e.g. `"2 mm"`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "design")]
    pub radius: Option<String>,
    /// Gravitational acceleration (without a design file; default 9.81 m/s², 0 in space).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "design")]
    pub gravity: Option<String>,
    /// Print one JSON object (SI units) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Constants of the regime map from this file instead of the shipped calibration (e.g.
    /// `designs/calibration-paper.toml` for the paper's own); a file without a `[pocket]` table
    /// keeps the shipped pocket surrogate (designs/calibration-pocket.toml).
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let (point, bed) = operating_point(&args).map_err(Failure::bad_input)?;
    let cal = match &args.calibration {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                Failure::bad_input(anyhow!("--calibration {}: {e}", path.display()))
            })?;
            Calibration::parse(&text)
                .map_err(|e| Failure::bad_input(anyhow!("--calibration {}: {e}", path.display())))?
                .with_shipped_pocket()
        }
        None => Calibration::embedded().clone(),
    };
    let c = place(&point, bed.as_ref(), &cal);
    if let Some(why) = c.unplaceable() {
        return Err(Failure::bad_input(anyhow!(
            "this operating point cannot be placed on the regime map: {why}; give values within \
             the ranges of the design file's fields (README \"Design files\")"
        )));
    }
    let vertical = bed.is_some_and(|b| b.vertical);
    if args.json {
        let mut j = to_json(&c, &cal);
        j["direction"] = serde_json::json!(if vertical { "vertical" } else { "horizontal" });
        j["map_applies"] = serde_json::json!(!vertical);
        out!("{}", j);
    } else {
        out!("{}", table(&c));
        if vertical {
            out!("{VERTICAL_NOTE}");
        }
        out!("{}", c.verdict());
    }
    Ok(())
}

/// What `regime` says first for a vertical mode (README "Mode direction").
pub const VERTICAL_NOTE: &str = "vertical mode: the regime map is for a box shaken along its \
     length and does not apply here; its regions and margins above are those of the same point \
     shaken horizontally, and only the simulation decides (damper simulate, damper response)";

/// The point, and its bed when a design file gives one.
fn operating_point(args: &Args) -> Result<(OperatingPoint, Option<Bed>), DesignError> {
    let overrides = args.point.overrides();
    match &args.design {
        Some(path) => {
            let design = load_design(path, &overrides)?;
            Ok((design.operating_point(), Some(design.bed())))
        }
        None => Overrides {
            box_length: args.box_length.clone(),
            radius: args.radius.clone(),
            gravity: args.gravity.clone(),
            ..overrides
        }
        .quick_point()
        .map(|p| (p, None)),
    }
}
