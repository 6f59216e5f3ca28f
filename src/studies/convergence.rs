//! Error against run time for one design (`damper convergence`): (a) the statistical error of
//! `b` against the number of averaged cycles, from one long run; (b) the discretisation error of
//! `b` against the time steps per contact, from short runs with the finest as the reference; and
//! the cheapest settings whose two errors both fall below a tolerance.

use serde::Serialize;

use crate::core::measure::Measurement;
use crate::run::RunError;

use crate::config::design::Design;
use crate::run::{self, Progress};

/// Steps per contact tested by default (the finest is the reference).
pub const DEFAULT_STEPS_PER_CONTACT: [f64; 5] = [20.0, 35.0, 50.0, 100.0, 200.0];
/// Default tolerance on each relative error of `b`.
pub const DEFAULT_TOLERANCE: f64 = 0.05;
/// Default length of the long run, in multiples of the design's `cycles_avg`.
pub const DEFAULT_LENGTH_FACTOR: usize = 4;
/// Fewest averaged cycles of the statistical curve (the correlation-corrected error needs 4).
pub const MIN_CYCLES: usize = 4;

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceSettings {
    /// Relative tolerance on each error of `b` (0.05 = 5 %).
    pub tolerance: f64,
    /// Measured cycles of the long run = `length_factor × cycles_avg`.
    pub length_factor: usize,
    /// Steps per contact of the discretisation curve (any order; the largest is the reference).
    pub steps_per_contact: Vec<f64>,
    /// Cycles averaged in each short run (default: the design's `cycles_avg`).
    pub short_cycles: Option<usize>,
}

impl Default for ConvergenceSettings {
    fn default() -> Self {
        ConvergenceSettings {
            tolerance: DEFAULT_TOLERANCE,
            length_factor: DEFAULT_LENGTH_FACTOR,
            steps_per_contact: DEFAULT_STEPS_PER_CONTACT.to_vec(),
            short_cycles: None,
        }
    }
}

/// One point of the statistical curve: `b` from the first `cycles` measured cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatPoint {
    /// Measured cycles averaged.
    pub cycles: usize,
    /// `b` over them [1/s].
    pub b: f64,
    /// Its correlation-corrected standard error [1/s].
    pub b_stderr: f64,
    /// `b_stderr / b`.
    pub rel_error: f64,
    /// Wall time of the averaged cycles [s] (their share of the run's wall time).
    pub run_seconds: f64,
}

/// The statistical curve, from one long run at the design's steps per contact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatCurve {
    /// Steps per contact of the long run.
    pub steps_per_contact: f64,
    /// Cycles discarded before measuring.
    pub cycles_skip: usize,
    /// Cycles measured in the long run.
    pub cycles_measured: usize,
    /// Wall time of the whole long run [s].
    pub wall_seconds: f64,
    /// Wall time per driving cycle [s].
    pub seconds_per_cycle: f64,
    /// Points at 4, 8, 16, … cycles (and the full length).
    pub points: Vec<StatPoint>,
    /// Why the long run does not look steady (empty if it does): the curve is then less
    /// trustworthy.
    pub unsteady_reasons: Vec<String>,
    /// Slope of log(rel_error) against log(cycles) (−0.5 for uncorrelated cycles), if ≥ 2 points.
    pub slope: Option<f64>,
}

/// One point of the discretisation curve: a short run at one steps-per-contact setting.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiscPoint {
    /// Steps per contact.
    pub steps_per_contact: f64,
    /// The time step [s].
    pub dt: f64,
    /// `b` [1/s].
    pub b: f64,
    /// Its statistical error [1/s] (`None` with fewer than 2 cycles).
    pub b_stderr: Option<f64>,
    /// `|b − b_ref| / b_ref` (0 for the reference).
    pub rel_diff: f64,
    /// The statistical error of the difference relative to `b_ref`
    /// (`sqrt(σ² + σ_ref²)/b_ref`; 0 for the reference).
    pub rel_noise: f64,
    /// Whether the difference is within twice its statistical error (not resolved).
    pub within_noise: bool,
    /// What the runs can vouch for: `max(rel_diff, 2 rel_noise)` (0 for the reference). An
    /// unresolved difference only says the discretisation error is below twice the noise.
    pub error_bound: f64,
    /// Energy-balance error of the run.
    pub energy_balance_rel_error: f64,
    /// Wall time of the run (skip + average) [s].
    pub wall_seconds: f64,
    /// Wall time per driving cycle [s].
    pub seconds_per_cycle: f64,
    /// Whether this is the reference (the finest) run.
    pub reference: bool,
}

/// The discretisation curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiscCurve {
    /// Cycles discarded in each run.
    pub cycles_skip: usize,
    /// Cycles averaged in each run.
    pub cycles_avg: usize,
    /// Points in increasing steps per contact; the last is the reference.
    pub points: Vec<DiscPoint>,
}

/// The cheapest tested settings whose errors both fall below the tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recommendation {
    /// Cycles to average.
    pub cycles_avg: usize,
    /// Steps per contact.
    pub steps_per_contact: f64,
    /// Relative statistical error of `b` at `cycles_avg`.
    pub stat_error: f64,
    /// Relative discretisation error of `b` at `steps_per_contact`.
    pub disc_error: f64,
    /// Predicted wall time of a run (`cycles_skip + cycles_avg` cycles) [s].
    pub predicted_seconds: f64,
}

/// The outcome of the selection: a recommendation, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Verdict {
    /// Both errors below the tolerance at the tested settings.
    Found(Recommendation),
    /// No tested setting reaches the tolerance.
    NoneTested {
        /// Why, in words (with an extrapolation where one is possible).
        reason: String,
    },
}

/// Everything `damper convergence` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Convergence {
    /// Design name.
    pub design: String,
    /// Grains.
    pub grains: usize,
    /// Relative tolerance.
    pub tolerance: f64,
    /// (a) Statistical error against averaged cycles.
    pub statistical: StatCurve,
    /// (b) Discretisation error against steps per contact.
    pub discretisation: DiscCurve,
    /// The cheapest passing settings.
    pub recommendation: Verdict,
}

/// Why the measurement could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ConvergenceError {
    /// Bad settings.
    #[error("{0}")]
    Settings(String),
    /// A run was refused or stopped.
    #[error("run at {steps_per_contact} steps per contact")]
    Run {
        /// The setting.
        steps_per_contact: f64,
        /// Why it was refused or stopped.
        source: RunError,
    },
}

/// The averaged-cycle counts of the statistical curve: 4, 8, 16, … up to `total`, plus `total`.
pub fn cycle_counts(total: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut n = MIN_CYCLES;
    while n <= total {
        out.push(n);
        n *= 2;
    }
    if total >= MIN_CYCLES && out.last() != Some(&total) {
        out.push(total);
    }
    out
}

/// Least-squares slope of `ln y` against `ln x` over positive points; `None` below 2 points.
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The statistical curve from the per-cycle records of one run (discarded cycles first) that
/// took `wall_seconds`.
pub fn stat_curve(
    cycles: &[crate::core::observe::CycleRecord],
    cycles_skip: usize,
    steps_per_contact: f64,
    wall_seconds: f64,
) -> StatCurve {
    let measured = &cycles[cycles_skip.min(cycles.len())..];
    let seconds_per_cycle = wall_seconds / cycles.len().max(1) as f64;
    let points: Vec<StatPoint> = cycle_counts(measured.len())
        .into_iter()
        .filter_map(|n| {
            let m = Measurement::from_cycles(&measured[..n])?;
            let se = m.b_stderr?;
            Some(StatPoint {
                cycles: n,
                b: m.b,
                b_stderr: se,
                rel_error: se / m.b.abs(),
                run_seconds: n as f64 * seconds_per_cycle,
            })
        })
        .collect();
    let slope = log_log_slope(
        &points
            .iter()
            .map(|p| (p.cycles as f64, p.rel_error))
            .collect::<Vec<_>>(),
    );
    let unsteady_reasons = Measurement::from_cycles(measured)
        .map(|m| m.unsteady_reasons)
        .unwrap_or_default();
    StatCurve {
        unsteady_reasons,
        steps_per_contact,
        cycles_skip,
        cycles_measured: measured.len(),
        wall_seconds,
        seconds_per_cycle,
        points,
        slope,
    }
}

/// One short run's raw figures, before comparison with the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortRun {
    /// Steps per contact.
    pub steps_per_contact: f64,
    /// Time step [s].
    pub dt: f64,
    /// The measurement.
    pub b: f64,
    /// Its error [1/s].
    pub b_stderr: Option<f64>,
    /// Energy-balance error.
    pub energy_balance_rel_error: f64,
    /// Wall time [s].
    pub wall_seconds: f64,
    /// Cycles run (skip + avg).
    pub cycles: usize,
}

/// The discretisation curve from short runs (any order); the finest is the reference.
pub fn disc_curve(mut runs: Vec<ShortRun>, cycles_skip: usize, cycles_avg: usize) -> DiscCurve {
    runs.sort_by(|a, b| a.steps_per_contact.total_cmp(&b.steps_per_contact));
    let Some(reference) = runs.last().cloned() else {
        return DiscCurve {
            cycles_skip,
            cycles_avg,
            points: vec![],
        };
    };
    let last = runs.len() - 1;
    let points = runs
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            let is_ref = i == last;
            let b_ref = reference.b.abs();
            let (rel_diff, rel_noise) = if is_ref {
                (0.0, 0.0)
            } else {
                let s = r.b_stderr.unwrap_or(f64::NAN);
                let s_ref = reference.b_stderr.unwrap_or(f64::NAN);
                (
                    (r.b - reference.b).abs() / b_ref,
                    (s * s + s_ref * s_ref).sqrt() / b_ref,
                )
            };
            DiscPoint {
                steps_per_contact: r.steps_per_contact,
                dt: r.dt,
                b: r.b,
                b_stderr: r.b_stderr,
                rel_diff,
                rel_noise,
                within_noise: !is_ref && rel_diff <= 2.0 * rel_noise,
                error_bound: if is_ref {
                    0.0
                } else {
                    rel_diff.max(2.0 * rel_noise)
                },
                energy_balance_rel_error: r.energy_balance_rel_error,
                wall_seconds: r.wall_seconds,
                seconds_per_cycle: r.wall_seconds / r.cycles.max(1) as f64,
                reference: is_ref,
            }
        })
        .collect();
    DiscCurve {
        cycles_skip,
        cycles_avg,
        points,
    }
}

/// The cheapest tested settings whose errors both fall below `tolerance`: the smallest averaged
/// cycle count from which on every tested count passes, combined with every steps-per-contact
/// setting whose `error_bound` passes (the reference excluded: its own error is unknown); the pair with the least predicted wall time
/// `(cycles_skip + n) × seconds_per_cycle(setting)` wins. The statistical error is taken as
/// independent of the steps per contact.
pub fn recommend(stat: &StatCurve, disc: &DiscCurve, tolerance: f64) -> Verdict {
    let passing_n = stat
        .points
        .iter()
        .enumerate()
        .find(|(i, _)| stat.points[*i..].iter().all(|p| p.rel_error < tolerance))
        .map(|(_, p)| p);
    // The reference's own error is not measured (it is zero by construction): it is no candidate.
    let passing_disc: Vec<&DiscPoint> = disc
        .points
        .iter()
        .filter(|p| !p.reference && p.error_bound < tolerance)
        .collect();
    let Some(n) = passing_n else {
        let reason = match stat.points.last() {
            Some(last) => {
                let need = (last.cycles as f64 * (last.rel_error / tolerance).powi(2)).ceil();
                format!(
                    "the statistical error of b is {:.1} % at the most cycles tested ({}), above the tolerance {:.1} %; \
                     falling as 1/sqrt(n), it would need about {need:.0} averaged cycles",
                    100.0 * last.rel_error,
                    last.cycles,
                    100.0 * tolerance
                )
            }
            None => {
                "the statistical error of b could not be estimated (fewer than 4 measured cycles)"
                    .into()
            }
        };
        return Verdict::NoneTested { reason };
    };
    let best = passing_disc
        .iter()
        .map(|d| {
            (
                d,
                (stat.cycles_skip + n.cycles) as f64 * d.seconds_per_cycle,
            )
        })
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match best {
        Some((d, t)) => Verdict::Found(Recommendation {
            cycles_avg: n.cycles,
            steps_per_contact: d.steps_per_contact,
            stat_error: n.rel_error,
            disc_error: d.error_bound,
            predicted_seconds: t,
        }),
        None => {
            let min_noise = disc
                .points
                .iter()
                .filter(|p| !p.reference)
                .map(|p| 2.0 * p.rel_noise)
                .fold(f64::INFINITY, f64::min);
            let reason = if min_noise >= tolerance {
                format!(
                    "the short runs are too noisy to resolve the discretisation error (twice their noise is at least {:.1} %, \
                     above the tolerance {:.1} %); average more cycles in them (--short-cycles)",
                    100.0 * min_noise,
                    100.0 * tolerance
                )
            } else {
                format!(
                    "no tested steps per contact other than the reference gives b within {:.1} % of the reference",
                    100.0 * tolerance
                )
            };
            Verdict::NoneTested { reason }
        }
    }
}

/// Runs both measurements for `design`. `progress` is told about each run in turn
/// (`label`, run plan's total steps) through `on_run`.
pub fn measure(
    design: &Design,
    settings: &ConvergenceSettings,
    on_run: &mut dyn FnMut(&str) -> Box<dyn Progress>,
) -> Result<Convergence, ConvergenceError> {
    if !(settings.tolerance > 0.0 && settings.tolerance < 1.0) {
        return Err(ConvergenceError::Settings(format!(
            "tolerance {} must lie between 0 and 1 (e.g. 5%)",
            settings.tolerance
        )));
    }
    if settings.length_factor == 0 {
        return Err(ConvergenceError::Settings(
            "length factor must be at least 1".into(),
        ));
    }
    let mut spcs = settings.steps_per_contact.clone();
    spcs.sort_by(f64::total_cmp);
    spcs.dedup();
    if spcs.len() < 2
        || spcs
            .iter()
            .any(|s| s.is_nan() || *s < crate::core::limits::MIN_STEPS_PER_CONTACT)
    {
        return Err(ConvergenceError::Settings(format!(
            "give at least two steps-per-contact settings, each ≥ {} (got {:?})",
            crate::core::limits::MIN_STEPS_PER_CONTACT,
            settings.steps_per_contact
        )));
    }
    let short_avg = settings.short_cycles.unwrap_or(design.run.cycles_avg);
    if short_avg < MIN_CYCLES {
        return Err(ConvergenceError::Settings(format!(
            "the short runs need at least {MIN_CYCLES} averaged cycles for a statistical error (got {short_avg})"
        )));
    }
    let skip = design.run.cycles_skip;
    let run_one = |spc: f64, avg: usize, on_run: &mut dyn FnMut(&str) -> Box<dyn Progress>| {
        let mut d = design.clone();
        d.run.steps_per_contact = spc;
        d.run.dt = None;
        d.run.cycles_avg = avg;
        d.run.velocity_field = None;
        let err = |source| ConvergenceError::Run {
            steps_per_contact: spc,
            source,
        };
        let plan = run::plan(&d).map_err(err)?;
        let mut p = on_run(&format!("{spc} steps/contact, {} cycles", skip + avg));
        plan.run(None, &mut *p).map_err(err)
    };

    // (a) One long run at the design's setting.
    let design_spc = design.run.steps_per_contact;
    let long_avg = settings.length_factor * design.run.cycles_avg.max(MIN_CYCLES);
    let long = run_one(design_spc, long_avg, on_run)?;
    let statistical = stat_curve(
        &long.cycles,
        skip,
        long.timestep.steps_per_contact,
        long.wall_seconds,
    );

    // (b) Short runs; the one at the design's setting is the start of the long run (same seed,
    // same dt: the same trajectory), so it is taken from there.
    let mut runs = Vec::with_capacity(spcs.len());
    for &spc in &spcs {
        if spc == design_spc && design.run.dt.is_none() && short_avg <= long_avg {
            let cycles = &long.cycles[..skip + short_avg];
            if let Some(m) = Measurement::from_cycles(&cycles[skip..]) {
                runs.push(ShortRun {
                    steps_per_contact: spc,
                    dt: long.timestep.dt,
                    b: m.b,
                    b_stderr: m.b_stderr,
                    energy_balance_rel_error: m.energy_balance_rel_error,
                    wall_seconds: statistical.seconds_per_cycle * (skip + short_avg) as f64,
                    cycles: skip + short_avg,
                });
                continue;
            }
        }
        let out = run_one(spc, short_avg, on_run)?;
        let m = &out.measurement;
        runs.push(ShortRun {
            steps_per_contact: spc,
            dt: out.timestep.dt,
            b: m.b,
            b_stderr: m.b_stderr,
            energy_balance_rel_error: m.energy_balance_rel_error,
            wall_seconds: out.wall_seconds,
            cycles: skip + short_avg,
        });
    }
    let discretisation = disc_curve(runs, skip, short_avg);
    let recommendation = recommend(&statistical, &discretisation, settings.tolerance);
    Ok(Convergence {
        design: design.name.clone(),
        grains: long.grains,
        tolerance: settings.tolerance,
        statistical,
        discretisation,
        recommendation,
    })
}
