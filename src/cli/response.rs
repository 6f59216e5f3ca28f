//! `damper response DESIGN.toml`: the damper on its mode (README "damper response"): a
//! stepped-sine sweep around f_n with and without the damper, peak reduction, loss factor,
//! added mass and a ring-down, as a report (charts, `report.md`, `response.json`) or `--json`.

use std::path::PathBuf;

use super::Failure;
use crate::config::overrides::count_flag;
use crate::config::{flags, load_design, Overrides};
use crate::report::response;
use crate::run::coupled::coupled_response_seeds;

/// Options of `damper response`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design file (TOML); needs mechanism.modal_mass.
    pub design: PathBuf,
    /// Report folder (default `/tmp/damper-response-<name>`; the committed reports are never
    /// written by default).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object (SI units) instead of the summary (the report is still written).
    #[arg(long)]
    pub json: bool,
    /// Independent initial beds (seeds run.seed, run.seed + 1, …, in parallel): the errors are
    /// the larger of the seeds' spread and the errors over the measured cycles.
    #[arg(long, default_value_t = DEFAULT_SEEDS)]
    pub seeds: usize,
    /// Threads each seed's runs step on (replaces run.threads, default 1): from 10⁴ grains on
    /// they step in parallel, the same bits for the same count; the seeds share the cores too.
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<String>,
}

/// Seeds of `damper response` unless `--seeds` says (two: on two cores as quick as one).
pub const DEFAULT_SEEDS: usize = 2;

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let threads = args
        .threads
        .as_deref()
        .map(|t| count_flag("run.threads", flags::THREADS, t))
        .transpose()
        .map_err(Failure::bad_input)?;
    let overrides = Overrides {
        threads,
        ..Overrides::default()
    };
    let design = load_design(&args.design, &overrides).map_err(Failure::bad_input)?;
    crate::run::coupled::bare_mode(&design).map_err(Failure::bad_input)?;
    crate::run::plan(&design).map_err(Failure::unstable)?;
    if args.seeds == 0 {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--seeds 0: give at least 1 seed"
        )));
    }
    let quiet = args.json;
    let r = coupled_response_seeds(&design, args.seeds, |done, total| {
        if !quiet {
            eprintln!("response: {done}/{total} stages");
        }
    })
    .map_err(Failure::unstable)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("damper-response-{}", design.name)));
    let command = format!("damper response {}", args.design.display());
    let files = response::write(&r, &design, &command, &dir)
        .map_err(|e| Failure::from(anyhow::anyhow!(e)))?;
    if args.json {
        out!("{}", response::to_json(&r));
    } else {
        let p = &r.peak;
        out!(
            "peak reduction {:.3} ± {:.3} (peak {:.4} mm without, {:.4} ± {:.4} mm with at {:.3} Hz)",
            r.peak_reduction,
            r.peak_reduction_stderr,
            r.peak_without * 1e3,
            r.peak.amplitude * 1e3,
            r.peak.amplitude_stderr * 1e3,
            r.peak.frequency
        );
        let refined: Vec<String> = r
            .peak_search
            .iter()
            .map(|s| s.refined.len().to_string())
            .collect();
        out!(
            "peak search: {} states between the swept frequencies ({}); {}",
            refined.join(" + "),
            if r.peak_search.len() > 1 {
                "by seed"
            } else {
                "one seed"
            },
            match (
                r.peak_search.iter().all(|s| s.resolved && !s.at_band_edge),
                r.peak_search.iter().all(|s| s.settled),
            ) {
                (true, true) => "resolved, and settled on its recheck",
                (false, true) => "NOT resolved (see the report)",
                (true, false) => "NOT settled on its recheck (see the report)",
                (false, false) => "NOT resolved, NOT settled (see the report)",
            }
        );
        out!(
            "loss factor at the peak {:.4} ± {:.4}; added mass {:.4} ± {:.4} kg (grains {:.4} kg)",
            p.loss_factor,
            p.loss_factor_stderr,
            p.added_mass,
            p.added_mass_stderr,
            r.grain_mass
        );
        out!(
            "ring-down: {} decay fits better (linear rate {:.4} mm/s, rms {:.4} mm; exponential σ = {:.4} 1/s, rms {:.4} mm)",
            r.ringdown.better_fit,
            r.ringdown.linear_fit.1 * 1e3,
            r.ringdown.linear_fit.2 * 1e3,
            r.ringdown.exponential_fit.1,
            r.ringdown.exponential_fit.2 * 1e3
        );
        let steady = r.steady_states.iter().filter(|s| s.steady).count();
        out!(
            "steady: {steady} of {} frequencies; describing function against them: {}",
            r.steady_states.len(),
            match (
                r.prediction_max_rel_error,
                r.prediction_max_difference_in_errors
            ) {
                (Some(e), Some(z)) => format!(
                    "at most {:.1} % apart, at most {:.2} combined errors",
                    100.0 * e,
                    z
                ),
                // Both errors nil (an exact prediction of an exact state): no ratio.
                (Some(e), None) => format!("at most {:.1} % apart", 100.0 * e),
                _ => "no steady state inside its amplitudes".to_string(),
            }
        );
        out!(
            "report: {} ({} s wall)",
            files.markdown.display(),
            format!("{:.1}", r.wall_time)
        );
    }
    Ok(())
}
