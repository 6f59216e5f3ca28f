//! `damper pockets SWEEP.toml… --check SWEEP.toml --out reports/pockets --table FILE`: the pocket
//! study's fit, held-out test and report from the sweeps' committed results (no simulation).

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::Failure;
use crate::physics::pocket::{PocketGroups, PocketLaw};
use crate::physics::regime::{place, Calibration};
use crate::report::pockets::{self, CheckRow, Condition, PocketReport};
use crate::studies::paper::{quality, Quality};
use crate::studies::pockets::{self as study, PocketPoint};
use crate::studies::sweep::{load_sweep, read_results, PointRecord, Status};

/// Options of `damper pockets`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The study's sweep files (their `output` results are read), e.g.
    /// designs/sweeps/pocket-steel-*.toml.
    #[arg(required = true)]
    pub sweeps: Vec<PathBuf>,
    /// A sweep held out of the fit entirely and placed by the map with the new table (the
    /// issue's pocket: designs/sweeps/pocket-issue.toml).
    #[arg(long)]
    pub check: Option<PathBuf>,
    /// Output directory for README.md and the charts.
    #[arg(long, default_value = "reports/pockets")]
    pub out: PathBuf,
    /// Where to write the fitted `[pocket]` table (default OUT/pocket.toml).
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,
}

/// A sweep's records with their designs' groups, material in words, and box groups.
type Read = (String, Vec<(PointRecord, Option<PocketGroups>)>, String);

fn read(path: &Path) -> Result<Read, Failure> {
    let sweep = load_sweep(path).map_err(|e| Failure::bad_input(anyhow!("{e}")))?;
    let results = read_results(&sweep.output).map_err(|e| Failure::bad_input(anyhow!("{e}")))?;
    if results.records.is_empty() {
        return Err(Failure::bad_input(anyhow!(
            "{}: no results in {} (run it first: damper sweep {})",
            path.display(),
            sweep.output.display(),
            path.display()
        )));
    }
    let mut out = Vec::new();
    for r in results.records {
        let point = sweep.points.iter().find(|p| {
            (p.frequency - r.frequency).abs() < 1e-9
                && (p.velocity_amplitude - r.velocity_amplitude).abs() < 1e-12
        });
        let groups =
            point.and_then(|p| PocketGroups::of(&p.design.operating_point(), &p.design.bed()));
        out.push((r, groups));
    }
    let d = &sweep.points[0].design.damper;
    let material = format!("{}, softening {}", d.material_name, d.softening);
    Ok((sweep.name, out, material))
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let mut conditions = Vec::new();
    let mut points: Vec<PocketPoint> = Vec::new();
    let mut cost = (0usize, 0.0f64, 0.0f64);
    let mut add_cost = |recs: &[(PointRecord, Option<PocketGroups>)]| {
        for (r, _) in recs {
            cost.0 += 1;
            cost.1 += r.wall_seconds;
            cost.2 += r.grains as f64 * r.steps.unwrap_or(0) as f64;
        }
    };
    for path in &args.sweeps {
        let (name, recs, material) = read(path)?;
        add_cost(&recs);
        let (pts, counts) = study::select(&name, &recs);
        let box_groups = recs
            .iter()
            .find_map(|(_, g)| g.map(|g| (g.length_over_radius, g.height_over_length, g.fill)));
        points.extend(pts);
        conditions.push(Condition {
            name,
            material,
            box_groups,
            counts,
        });
    }
    let fit = study::fit(&points).map_err(|e| Failure::bad_input(anyhow!("pocket fit: {e}")))?;
    let domain = study::domain(&points).expect("a fit has points");
    let held_by_condition = study::leave_one_condition_out(&points);
    let held = study::leave_one_box_out(&points);
    // The recorded coverage is the stricter test's: kriging would read a held-out condition
    // off its softening twin.
    let coverage = study::coverage(&held).unwrap_or(f64::NAN);
    let source = format!(
        "our pocket study (reports/pockets): {} steady points of {} closed 2D pockets, steel and \
         lead, R = 2 mm, 25 and 50 Hz, trend and kriging; leave-one-box-out coverage of the 68 % \
         interval {:.0} %",
        fit.n,
        conditions.len(),
        100.0 * coverage
    );
    let table = study::calibration_toml(&fit, &domain, coverage, &source);
    let law: PocketLaw = crate::physics::regime::parse_pocket(&table)
        .map_err(|e| Failure::bad_input(anyhow!("the fitted table does not parse back: {e}")))?;
    let mut cal = Calibration::embedded().clone();
    cal.pocket = Some(law);

    let (mut check, mut check_name) = (Vec::new(), String::new());
    if let Some(path) = &args.check {
        let sweep = load_sweep(path).map_err(|e| Failure::bad_input(anyhow!("{e}")))?;
        let (name, recs, _) = read(path)?;
        add_cost(&recs);
        check_name = name;
        for p in &sweep.points {
            let rec = recs.iter().find(|(r, _)| {
                (p.frequency - r.frequency).abs() < 1e-9
                    && (p.velocity_amplitude - r.velocity_amplitude).abs() < 1e-12
            });
            let c = place(&p.design.operating_point(), Some(&p.design.bed()), &cal);
            check.push(CheckRow {
                velocity_amplitude: p.velocity_amplitude,
                simulated: rec.and_then(|(r, _)| {
                    (r.status == Status::Ok)
                        .then(|| r.figures.b.zip(r.figures.b_stderr))
                        .flatten()
                }),
                good: rec.is_some_and(|(r, _)| quality(r) == Quality::Good),
                groups: PocketGroups::of(&p.design.operating_point(), &p.design.bed()),
                gravity: p.design.gravity,
                predicted: match &c.prediction {
                    Ok(b) => Ok((
                        b.b,
                        b.interval.map_or(b.b - b.stderr, |i| i.0),
                        b.interval.map_or(b.b + b.stderr, |i| i.1),
                    )),
                    Err(e) => Err(e.reason.clone()),
                },
            });
        }
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::bad_input(anyhow!("{}: {e}", args.out.display())))?;
    let table_path = args
        .table
        .clone()
        .unwrap_or_else(|| args.out.join("pocket.toml"));
    std::fs::write(&table_path, &table)
        .map_err(|e| Failure::bad_input(anyhow!("{}: {e}", table_path.display())))?;
    let report = PocketReport {
        inputs: args
            .sweeps
            .iter()
            .chain(&args.check)
            .map(|p| p.display().to_string())
            .collect(),
        conditions,
        points,
        fit,
        domain,
        held,
        held_by_condition,
        check,
        check_name,
        cost,
        calibration_table: table,
        calibration_path: table_path.display().to_string(),
    };
    pockets::write(&report, &args.out).map_err(|e| Failure::bad_input(anyhow!("{e}")))?;
    out!(
        "pocket fit: {} points, s = {:.3}; held-out coverage {:.1} % ({} points); table {}; report {}",
        report.fit.n,
        report.fit.residual_sigma,
        100.0 * coverage,
        report.held.len(),
        table_path.display(),
        args.out.join("README.md").display()
    );
    Ok(())
}
