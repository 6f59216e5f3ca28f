//! `damper figures RESULTS.jsonl… --out reports/paper`: the paper's figures, fits and report from
//! sweep results files (no simulation); `--calibration FILE` also writes our fitted constants in
//! the format of `designs/calibration.toml`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};

use super::output::report_dir;
use super::Failure;
use crate::config::units::{parse_cli_quantity, Kind};
use crate::config::{load_design, Overrides};
use crate::format::plus_minus;
use crate::physics::regime::Calibration;
use crate::report::paper_figures::{
    self, CandidatesSummary, GlassSummary, ReadmeContext, TwinSummary,
};
use crate::report::provenance::Provenance;
use crate::studies::paper::{self, Fallback};
use crate::studies::sweep::{read_results, PointRecord, Status};
use crate::studies::{paper_checks, paper_glass, paper_scenes};

/// Options of `damper figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Results files of `damper sweep` (JSON lines), e.g. the fast, slow and fields sweeps.
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// Output directory for the figures (PNG, SVG) and README.md (default `reports/paper`,
    /// which is not overwritten without --force or an explicit --out).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into the default folder even if it already holds a report.
    #[arg(long)]
    pub force: bool,
    /// Also write a calibration file (the format of designs/calibration.toml) with our fitted
    /// C_l, C_g, k_cr and their uncertainties.
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// The machine the sweeps ran on, in words, for the README (results lines do not record it).
    #[arg(long)]
    pub machine: Option<String>,
    /// Box length L for results lines that do not record it (older files), e.g. "1 m".
    #[arg(long, allow_hyphen_values = true)]
    pub box_length: Option<String>,
    /// Mean grain radius R for results lines that do not record it, e.g. "1 cm".
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<String>,
    /// Results files of the stiffened twin (same grid keys), compared with the main results.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub twin: Vec<PathBuf>,
    /// Results files of candidate scenes (one sweep each, on a reduced grid), scored against the
    /// paper beside the main results' points on the same grid.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub candidates: Vec<PathBuf>,
    /// Results files of the glass study (fast points with several seeds, slow chains one file
    /// per seed): the seed-to-seed spread of b below and above the glass line.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub glass: Vec<PathBuf>,
}

fn display(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// The candidate scenes scored, the main results' points on their grid as the chosen scene.
fn candidates_summary(
    paths: &[PathBuf],
    main: &[PointRecord],
) -> Result<Option<CandidatesSummary>, Failure> {
    if paths.is_empty() {
        return Ok(None);
    }
    let records = read_all(paths)?;
    let g = paper_points_gravity(main);
    Ok(Some(CandidatesSummary {
        inputs: display(paths),
        candidates: paper_scenes::candidates(&records, main, "designs/paper.toml (chosen)", g),
        records,
    }))
}

/// Gravity of the main results [m/s²] (`A ω²/Γ` of their first point with a `Γ`).
fn paper_points_gravity(main: &[PointRecord]) -> f64 {
    main.iter()
        .find_map(|r| {
            let w = 2.0 * std::f64::consts::PI * r.frequency;
            r.gamma
                .filter(|g| *g > 0.0)
                .map(|g| r.amplitude * w * w / g)
        })
        .unwrap_or(9.81)
}

/// The glass study's seed spreads.
fn glass_summary(paths: &[PathBuf], glass_gamma: f64) -> Result<Option<GlassSummary>, Failure> {
    if paths.is_empty() {
        return Ok(None);
    }
    let records = read_all(paths)?;
    let spreads = paper_glass::seed_spreads(&records);
    Ok(Some(GlassSummary {
        inputs: display(paths),
        glass_gamma,
        sides: paper_glass::sides(&spreads, glass_gamma),
        spreads,
        records,
    }))
}

/// Reads results files, in their order; refuses a missing file or no points at all.
fn read_all(paths: &[PathBuf]) -> Result<Vec<PointRecord>, Failure> {
    let mut records: Vec<PointRecord> = Vec::new();
    for path in paths {
        if !path.exists() {
            return Err(Failure::bad_input(anyhow!(
                "{}: no such results file (run the sweep first: damper sweep SWEEP.toml)",
                path.display()
            )));
        }
        let f = read_results(path).map_err(Failure::bad_input)?;
        if f.partial_bytes > 0 {
            eprintln!(
                "warning: {} ends in a partial line (a killed run's); it was left out",
                path.display()
            );
        }
        records.extend(f.records);
    }
    if records.is_empty() {
        return Err(Failure::bad_input(anyhow!(
            "the results files hold no points"
        )));
    }
    records.sort_by(|a, b| a.order(b));
    Ok(records)
}

fn sweep_command(name: &str, inputs: &[String]) -> String {
    let candidate = Path::new("designs/sweeps").join(format!("{name}.toml"));
    // The results file this sweep was read from, when it is not the sweep's default output.
    let output = inputs
        .iter()
        .find(|i| Path::new(i).file_stem().and_then(|s| s.to_str()) == Some(name))
        .filter(|i| Path::new(i) != Path::new("designs/sweeps").join(format!("{name}.jsonl")));
    if candidate.exists() {
        match output {
            Some(o) => format!("damper sweep {} --output {o}", candidate.display()),
            None => format!("damper sweep {}", candidate.display()),
        }
    } else {
        format!("damper sweep {name}.toml   # the sweep file named {name}")
    }
}

/// The base design of the paper's sweeps, as the README's provenance names it.
const PAPER_DESIGN: &str = "designs/paper.toml";

/// The provenance of the paper's README: this build, the base design (when it can be read from
/// the working directory) and the calibration.
fn paper_provenance() -> Option<Provenance> {
    let design = load_design(Path::new(PAPER_DESIGN), &Overrides::default()).ok()?;
    Some(Provenance::of(PAPER_DESIGN, &design))
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let out = report_dir(
        args.out.as_deref(),
        PathBuf::from("reports/paper"),
        args.force,
    )?;
    let length = |flag: &str, text: &Option<String>| {
        text.as_deref()
            .map(|t| parse_cli_quantity(flag, t, Kind::Length))
            .transpose()
            .map_err(Failure::bad_input)
    };
    let fallback = Fallback {
        box_length: length("--box-length", &args.box_length)?,
        radius: length("--radius", &args.radius)?,
    };
    let records = read_all(&args.results)?;
    let points = paper::paper_points(&records, fallback).map_err(Failure::bad_input)?;
    let prior = Calibration::embedded();
    let numbers = paper::derive(&records, &points, prior);
    let checks = paper_checks::checks(&records, &points, &numbers.laws);
    let twin = if args.twin.is_empty() {
        None
    } else {
        let t = read_all(&args.twin)?;
        let tp = paper::paper_points(&t, fallback).map_err(Failure::bad_input)?;
        let tn = paper::derive(&t, &tp, prior);
        let ran = t.iter().filter(|r| r.status == Status::Ok);
        Some(TwinSummary {
            inputs: args.twin.iter().map(|p| p.display().to_string()).collect(),
            checks: paper_checks::checks(&t, &tp, &tn.laws),
            paired: paper_checks::paired(&records, &t),
            max_overlap: ran
                .clone()
                .filter_map(|r| r.figures.max_overlap_ratio)
                .fold(0.0, f64::max),
            top_speed: ran.map(|r| r.velocity_amplitude).fold(0.0, f64::max),
            numbers: tn,
            records: t,
        })
    };
    let files = paper_figures::write_figures(&out, &records, &points, &numbers, prior)
        .context("writing the figures")?;
    let inputs: Vec<String> = args
        .results
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let candidates = candidates_summary(&args.candidates, &records)?;
    let glass = glass_summary(&args.glass, prior.glass_gamma.value)?;
    // Every sweep read, for the README's commands (main results first, then the others').
    let mut all_inputs = inputs.clone();
    for paths in [&args.twin, &args.candidates, &args.glass] {
        all_inputs.extend(display(paths));
    }
    let others = twin.iter().flat_map(|t| &t.records);
    let others = others
        .chain(candidates.iter().flat_map(|c| &c.records))
        .chain(glass.iter().flat_map(|g| &g.records));
    let mut names: Vec<String> = records.iter().map(|r| r.sweep.clone()).collect();
    names.sort();
    names.dedup();
    let mut more: Vec<String> = others
        .map(|r| r.sweep.clone())
        .filter(|n| !names.contains(n))
        .collect();
    more.sort();
    more.dedup();
    names.extend(more);
    let mut cmd = format!(
        "damper figures {} --out {}",
        inputs.join(" "),
        out.display()
    );
    if let Some(c) = &args.calibration {
        cmd.push_str(&format!(" --calibration {}", c.display()));
    }
    for (flag, paths) in [
        ("--twin", &args.twin),
        ("--candidates", &args.candidates),
        ("--glass", &args.glass),
    ] {
        if !paths.is_empty() {
            cmd.push_str(&format!(" {flag} {}", display(paths).join(" ")));
        }
    }
    if let Some(m) = &args.machine {
        cmd.push_str(&format!(" --machine {m:?}"));
    }
    let ctx = ReadmeContext {
        inputs: inputs.clone(),
        figures_command: cmd,
        sweep_commands: names
            .iter()
            .map(|n| sweep_command(n, &all_inputs))
            .collect(),
        machine: args.machine.clone(),
        discussion: std::fs::read_to_string(out.join("discussion.md")).ok(),
        provenance: paper_provenance(),
        snapshots: snapshot_stems(&out),
        checks: Some(checks),
        twin,
        candidates,
        glass,
    };
    let sources = paper_figures::field_sources(&records);
    let text = paper_figures::readme(&ctx, &records, &numbers, &sources);
    let readme = out.join("README.md");
    std::fs::write(&readme, text).with_context(|| format!("writing {}", readme.display()))?;
    if let Some(path) = &args.calibration {
        let c = ctx.checks.as_ref();
        let pooled = [
            c.and_then(|c| c.c_l.as_ref()?.constant()),
            c.and_then(|c| c.c_g.as_ref()?.constant()),
        ];
        let text = paper::calibration_toml(&numbers, pooled, prior, &inputs);
        // Refuse to write what the tool could not read back.
        Calibration::parse(&text)
            .map_err(|e| anyhow!("the calibration written would not parse: {e}"))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("calibration written to {}", path.display());
    }
    let c = &numbers.counts;
    out!(
        "{} points ({} good, {} flagged, {} failed) from {} file(s) → {} figures and {}",
        c.total,
        c.good,
        c.flagged,
        c.failed,
        args.results.len(),
        files.len(),
        readme.display()
    );
    let l = &numbers.laws;
    let show = |f: Option<paper::Fitted>| {
        f.map_or("not measured".to_string(), |f| {
            format!("{} ({} points)", plus_minus(f.value, f.stderr), f.n)
        })
    };
    out!("C_l = {}   (paper 0.45)", show(l.c_l));
    out!("C_g = {}   (paper 0.1)", show(l.c_g));
    match &numbers.onset {
        Some(o) => out!(
            "(Aω)_cr = {} cm/s, k_cr = {}   (paper ≈ 60 cm/s)",
            plus_minus(100.0 * o.value, Some(100.0 * o.stderr)),
            plus_minus(o.k_cr, Some(o.k_cr_stderr))
        ),
        None => out!(
            "(Aω)_cr not measured (no V bracketing V = {} Aω)",
            paper::ONSET_FRACTION
        ),
    }
    Ok(())
}

/// The snapshots `regenerate.sh` made beside the README (`snapshots/20hz-600cms/snapshots.png`),
/// in the order of Fig. 1's panels (Aω falling), with their point in words.
fn snapshot_stems(out: &std::path::Path) -> Vec<(String, String)> {
    let Ok(entries) = std::fs::read_dir(out.join("snapshots")) else {
        return vec![];
    };
    let mut found: Vec<(f64, String, String)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().join("snapshots.png").is_file())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            // `20hz-600cms`: the frequency [Hz] and Aω [cm/s] of the point.
            let (f, v) = name.strip_suffix("cms")?.split_once("hz-")?;
            let (f, v) = (f.parse::<f64>().ok()?, v.parse::<f64>().ok()?);
            Some((
                v,
                format!("snapshots/{name}/snapshots"),
                format!("{f} Hz, Aω = {v} cm/s"),
            ))
        })
        .collect();
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    found
        .into_iter()
        .map(|(_, stem, point)| (stem, point))
        .collect()
}
