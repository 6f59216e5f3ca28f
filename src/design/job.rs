//! The design job behind `damper design`: from a mechanism's eigenmode to a sized damper.
//!
//! Every simulation of the job is a **seed ensemble** ([`run::run_ensemble`]): `seeds` independent
//! initial beds (seeds `s, s+1, …` from the design's `run.seed`) run in parallel; a value is the
//! ensemble mean and its error combines the spread between seeds with the runs' own errors
//! ([`crate::stats::ensemble_mean`]).
//!
//! 1. The operating point is placed on the phase diagram ([`regime::classify`]).
//! 2. Confirmatory ensemble at the operating point: `b`, the power, `c_eq`, `ζ` and the
//!    objective, each with its error, its two parts and its wall time.
//! 3. With `[tune]`, [`tune::maximize`] tunes the fill fraction, the box length or both. Every
//!    evaluation is an ensemble on the same seeds (common random numbers), logged with its x,
//!    value ± error, why the tuner spent it, wall time, stage, grain count and added-mass ratio.
//!    A run refused or stopped during tuning is logged and penalised, and the tuning goes on.
//!    The optimum comes with an interval: the x within the noise of the best.
//! 4. Confirmatory ensemble at the optimum on fresh seeds (the tuning's ensemble at the best x
//!    was picked for being high), and robustness ensembles at ±10 % of the mechanism's
//!    amplitude (frequency fixed) and ±10 % of its frequency (amplitude fixed), each classified
//!    on the phase diagram and compared with the nominal runs of the same seeds.
//!
//! The job does no I/O: it reports through the `log` and `on_run` callbacks it is given, and
//! returns a [`DesignOutcome`] that the report writer turns into files.
//!
//! # The tuned variables
//! * `fill_fraction` (closed box): the grain count follows, `N = round(fill · φ L H / ⟨π R²⟩)`
//!   ([`grains_for_fill`], the rule of the design files), at most what packs.
//! * `box_length`: in a closed box the fill fraction is held at the design's value, so the grain
//!   count grows with `L` (`N ∝ L`); in an open box the count is held fixed.
//! * both: `(fill_fraction, box_length)`, Nelder–Mead.
//!
//! # The added-mass budget (`max_added_mass_ratio`, grain mass over modal mass)
//! Points that break it are never simulated. In 1-D the grain count grows monotonically with the
//! variable, so the upper bound is **clamped** to the largest feasible value before tuning (and
//! the job is refused as bad input, before any simulation, when even the lower bound is
//! infeasible). In 2-D the feasible set is not a box, so an infeasible point is **penalised**:
//! its value is `−(m/(r M) − 1)` (negative, worse than any feasible point, rising towards the
//! budget's edge), with zero error and no simulation; the log marks it `infeasible`.

use std::sync::Mutex;
use std::time::Instant;

use crate::config::design::{settles_short, Design};
use crate::design::coupled::{self, PeakEstimate};
use crate::design::error::JobError;
use crate::design::outcome::{
    DesignOutcome, Estimate, PointResult, RegimeSummary, RerunCheck, RobustnessCase, RunRecord,
    TuneLogEntry, TuningOutcome,
};
use crate::design::tune::{self, Stage, TuneProblem, TuneResult};
use crate::design::variants::{added_mass_ratio, apply_mass_budget, design_at, shifted, variables};
use crate::format::value_error;
use crate::physics::objective::Objective;
use crate::physics::regime::Regime;
use crate::run::{self, Progress, BALANCE_WARNING, OVERLAP_WARNING};

/// Default number of confirmatory seeds.
pub const DEFAULT_SEEDS: usize = 3;
/// Default relative step of the robustness runs (±10 %).
pub const ROBUSTNESS_STEP: f64 = 0.1;

/// Settings of the job that are not in the design file.
#[derive(Debug, Clone, PartialEq)]
pub struct JobSettings {
    /// Seeds of every ensemble: the confirmatory runs, each tuning evaluation (≥ 1).
    pub seeds: usize,
    /// Seeds of each robustness ensemble (≥ 1; the comparison is paired with the nominal runs
    /// of the same seeds).
    pub robustness_seeds: usize,
    /// Relative change of amplitude and frequency in the robustness runs.
    pub robustness_step: f64,
}

impl Default for JobSettings {
    fn default() -> Self {
        JobSettings {
            seeds: DEFAULT_SEEDS,
            robustness_seeds: DEFAULT_SEEDS,
            robustness_step: ROBUSTNESS_STEP,
        }
    }
}

/// The objective the job reports at every point: the tuner's (`zeta` for the coupled objective,
/// whose own values are the tuning's and [`coupled::CoupledOutcome`]'s); without `[tune]`, `zeta` with a
/// modal mass, else `c_eq`.
pub fn job_objective(design: &Design) -> Objective {
    match &design.tune {
        Some(t) => t.objective.prescribed(),
        None if design.mechanism.modal_mass.is_some() => Objective::Zeta,
        None => Objective::CEq,
    }
}

/// One progress sink per seed of an ensemble.
pub type SeedSinks = Vec<Box<dyn Progress + Send>>;

/// Callbacks of the job.
pub struct Hooks<'a> {
    /// A line for the log (progress of the job in words).
    pub log: &'a mut dyn FnMut(&str),
    /// Progress sinks for the ensemble with this label, one per seed (the seeds run in
    /// parallel).
    pub on_run: &'a mut dyn FnMut(&str, usize) -> SeedSinks,
}

struct Runner<'a, 'b> {
    hooks: &'a mut Hooks<'b>,
    simulations: usize,
}

impl Runner<'_, '_> {
    fn log(&mut self, s: &str) {
        (self.hooks.log)(s);
    }

    /// An ensemble of `seeds` runs of `design` in parallel: one record per seed and the
    /// ensemble's wall time.
    fn ensemble(
        &mut self,
        label: &str,
        design: &Design,
        seeds: usize,
    ) -> Result<(Vec<RunRecord>, f64), JobError> {
        let err = |source| JobError::Run {
            label: label.to_string(),
            source,
        };
        let sinks: Vec<Option<Box<dyn Progress + Send>>> = (self.hooks.on_run)(label, seeds)
            .into_iter()
            .map(Some)
            .collect();
        let sinks = Mutex::new(sinks);
        let take = |k: usize| -> Box<dyn Progress + Send> {
            sinks
                .lock()
                .ok()
                .and_then(|mut v| v.get_mut(k).and_then(Option::take))
                .unwrap_or_else(|| Box::new(()))
        };
        let ens = run::run_ensemble(design, seeds, take).map_err(err)?;
        self.simulations += ens.runs.len();
        let recs: Vec<RunRecord> = ens
            .seeds
            .iter()
            .zip(&ens.runs)
            .map(|(&s, out)| {
                RunRecord::new(
                    &format!("{label}, seed {s}"),
                    &run::with_seed(design, s),
                    out,
                )
            })
            .collect();
        let b = ens.combine(|o| (o.measurement.b, o.measurement.b_stderr));
        let p = ens.combine(|o| {
            (
                o.measurement.power_contacts,
                o.measurement.power_contacts_stderr,
            )
        });
        let ratio = b
            .seeds_ratio
            .map_or(String::new(), |r| format!(", seed spread/run error {r:.2}"));
        self.log(&format!(
            "{label}: {} grains, {} seeds, b = {} 1/s{ratio}, P = {} W, {:.1} s",
            design.damper.grains,
            ens.runs.len(),
            value_error(b.mean.unwrap_or(f64::NAN), b.stderr),
            value_error(p.mean.unwrap_or(f64::NAN), p.stderr),
            ens.wall_seconds
        ));
        Ok((recs, ens.wall_seconds))
    }

    /// The describing function's peak over `seeds` seeds (coupled objective, search).
    fn predicted_peak(
        &mut self,
        label: &str,
        design: &Design,
        seeds: usize,
    ) -> Result<PeakEstimate, JobError> {
        self.peak(label, design, seeds, "predicted", coupled::predicted)
    }

    /// One coupled ensemble's peak (predicted or confirmed), logged.
    fn peak(
        &mut self,
        label: &str,
        design: &Design,
        seeds: usize,
        what: &str,
        f: fn(&Design, usize) -> Result<PeakEstimate, run::RunError>,
    ) -> Result<PeakEstimate, JobError> {
        let p = f(design, seeds).map_err(|source| JobError::Run {
            label: label.to_string(),
            source,
        })?;
        // A prediction is the describing function's prescribed-motion runs per seed; a
        // confirmation one coupled sweep per seed.
        self.simulations += p.seeds.len()
            * if what == "predicted" {
                crate::run::coupled::DESCRIBING_FRACTIONS.len()
            } else {
                1
            };
        self.log(&format!(
            "{label}: {} grains, {} seeds, {what} peak {} mm (peak reduction {}), {:.1} s",
            design.damper.grains,
            p.seeds.len(),
            value_error(1e3 * p.amplitude.mean, p.amplitude.err.map(|e| 1e3 * e)),
            value_error(p.reduction.mean, p.reduction.err),
            p.wall_seconds
        ));
        Ok(p)
    }

    fn point(
        &mut self,
        label: &str,
        design: &Design,
        seeds: usize,
        objective: Objective,
    ) -> Result<PointResult, JobError> {
        let (runs, wall) = self.ensemble(label, design, seeds)?;
        point_result(label, design, runs, wall, objective)
    }
}

fn point_result(
    label: &str,
    design: &Design,
    runs: Vec<RunRecord>,
    wall_seconds: f64,
    objective: Objective,
) -> Result<PointResult, JobError> {
    let combine = |o: Objective| {
        let (v, e): (Vec<f64>, Vec<Option<f64>>) = runs.iter().map(|r| r.objective(o)).unzip();
        Estimate::combine(&v, &e)
    };
    let bad = || JobError::BadInput(format!("{label}: no runs to combine"));
    let zeta = design
        .mechanism
        .modal_mass
        .and_then(|_| combine(Objective::Zeta));
    Ok(PointResult {
        label: label.to_string(),
        grains: design.damper.grains,
        box_length: design.damper.box_length,
        fill_fraction: design.damper.fill_fraction(),
        grain_mass: design.damper.total_grain_mass(),
        added_mass_ratio: added_mass_ratio(design),
        regime: RegimeSummary::of_design(design),
        b: combine(Objective::B).ok_or_else(bad)?,
        power: combine(Objective::Power).ok_or_else(bad)?,
        c_eq: combine(Objective::CEq).ok_or_else(bad)?,
        zeta,
        objective: combine(objective).ok_or_else(bad)?,
        wall_seconds,
        runs,
    })
}

/// Checks what can be checked before any simulation: settings, the budget, and that every point
/// known in advance (the operating point, its robustness shifts, the tuner's bounds' corners)
/// gets a valid run plan.
pub fn preflight(design: &Design, settings: &JobSettings) -> Result<(), JobError> {
    if settings.seeds == 0 || settings.robustness_seeds == 0 {
        return Err(JobError::BadInput("--seeds must be at least 1".to_string()));
    }
    if !(settings.robustness_step > 0.0 && settings.robustness_step < 1.0) {
        return Err(JobError::BadInput(format!(
            "robustness step {} must lie in (0, 1)",
            settings.robustness_step
        )));
    }
    // A plan and the random start (cheap) for each point known in advance.
    let plan = |label: &str, d: &Design| {
        run::plan(d)
            .and_then(|p| p.initial_scene())
            .map(|_| ())
            .map_err(|source| JobError::Run {
                label: label.to_string(),
                source,
            })
    };
    plan("operating point", design)?;
    for p in ["amplitude", "frequency"] {
        for s in [-1.0, 1.0] {
            plan(
                &format!("{p} {:+.0} %", 100.0 * s * settings.robustness_step),
                &shifted(design, p, s * settings.robustness_step),
            )?;
        }
    }
    let (vars, _) = apply_mass_budget(design)?;
    if !vars.is_empty() {
        let corners: Vec<Vec<f64>> = if vars.len() == 1 {
            vec![vec![vars[0].lower], vec![vars[0].upper]]
        } else {
            let mut c = vec![];
            for a in [vars[0].lower, vars[0].upper] {
                for b in [vars[1].lower, vars[1].upper] {
                    c.push(vec![a, b]);
                }
            }
            c
        };
        for x in corners {
            plan(&format!("tuning bound {x:?}"), &design_at(design, &x))?;
        }
    }
    Ok(())
}

/// Runs the whole job, in the four steps of the module docs. Nothing is simulated before
/// [`preflight`] has passed.
pub fn run_job(
    design: &Design,
    settings: &JobSettings,
    hooks: &mut Hooks<'_>,
) -> Result<DesignOutcome, JobError> {
    preflight(design, settings)?;
    let started = Instant::now();
    let objective = job_objective(design);
    let mut r = Runner {
        hooks,
        simulations: 0,
    };
    let mut warnings = Vec::new();

    // 1. The phase diagram.
    place(&mut r, design, &mut warnings);
    // 2. Confirmatory runs at the operating point.
    let operating = r.point("operating point", design, settings.seeds, objective)?;
    // 3. Tuning.
    let (tuning, optimum_design, predicted) =
        match tune_design(&mut r, design, settings.seeds, &mut warnings)? {
            Some((t, d, p)) => (Some(t), Some(d), p),
            None => (None, None, None),
        };
    // 4. Confirmatory runs at the optimum, robustness.
    let optimum = match &optimum_design {
        Some(d) => Some(r.point("optimum", d, settings.seeds, objective)?),
        None => None,
    };
    let rerun = rerun_check(&mut r, tuning.as_ref(), optimum.as_ref());
    // 4'. The coupled objective: the prediction at the optimum confirmed by coupled sweeps on
    // the optimum's fresh seeds, and the untreated mode simulated.
    let coupled = match (predicted, &optimum_design) {
        (Some(p), Some(d)) => {
            let c = r.peak(
                "optimum, coupled",
                d,
                settings.seeds,
                "confirmed",
                coupled::confirmed,
            )?;
            let out = coupled::outcome(d, p, c).map_err(|source| JobError::Run {
                label: "untreated mode".into(),
                source,
            })?;
            r.log(&format!(
                "coupled objective at the optimum: {}",
                out.verdict
            ));
            r.log(&format!(
                "untreated mode simulated (empty box) at {:.3} Hz: {:.4} mm against {:.4} mm analytic ({:+.2} %)",
                out.untreated.frequency,
                1e3 * out.untreated.simulated,
                1e3 * out.untreated.analytic,
                100.0 * out.untreated.rel_error
            ));
            if !out.agree || !out.confirmed.resolved || !out.confirmed.settled {
                warnings.push(format!("coupled objective: {}", out.verdict));
            }
            let settle = &d.response;
            if settles_short(settle.sweep_transient_left()) {
                warnings.push(format!(
                    "coupled objective: the confirming sweeps settle {} cycles a frequency, which \
                     leave {:.2} % of each step's transient in the bare mode: the confirmed peak \
                     may be low; leave response.settle_cycles out or raise it",
                    settle.sweep_settle_cycles(),
                    100.0 * settle.sweep_transient_left()
                ));
            }
            Some(out)
        }
        _ => None,
    };
    let (nominal_design, nominal) = match (&optimum_design, &optimum) {
        (Some(d), Some(p)) => (d, p),
        _ => (design, &operating),
    };
    let robustness = robustness(
        &mut r,
        nominal_design,
        nominal,
        settings,
        objective,
        &mut warnings,
    )?;

    warnings.extend(run_warnings(
        &operating,
        tuning.as_ref(),
        optimum.as_ref(),
        &robustness,
    ));
    let simulations = r.simulations;
    Ok(DesignOutcome {
        name: design.name.clone(),
        resolved_toml: design.to_resolved_toml(),
        optimum_toml: optimum_design.as_ref().map(|d| {
            let mut d = d.clone();
            d.tune = None;
            d.name = format!("{}-optimum", design.name);
            d.to_resolved_toml()
        }),
        objective,
        objective_unit: objective.unit().into(),
        modal_mass: design.mechanism.modal_mass,
        seeds: settings.seeds,
        operating,
        tuning,
        optimum,
        rerun,
        robustness_of: if optimum_design.is_some() {
            "optimum".into()
        } else {
            "operating point".into()
        },
        robustness,
        coupled,
        warnings,
        simulations,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

/// Step 1: the operating point on the phase diagram, and whether the design as written breaks
/// its own added-mass budget.
fn place(r: &mut Runner<'_, '_>, design: &Design, warnings: &mut Vec<String>) {
    let regime = RegimeSummary::of_design(design);
    r.log(&format!("phase diagram: {}", regime.verdict));
    if let Some(x) = added_mass_ratio(design) {
        if let Some(max) = design.tune.as_ref().and_then(|t| t.max_added_mass_ratio) {
            if x > max {
                warnings.push(format!(
                    "the design as written carries {:.2} % of the modal mass in grains, above the budget of {:.2} %",
                    100.0 * x,
                    100.0 * max
                ));
            }
        }
    }
}

/// The tuner's view of the added-mass budget: with two variables, points above it are
/// penalised, not simulated.
struct Tuning<'d> {
    design: &'d Design,
    objective: Objective,
    names: Vec<String>,
    /// `(max grains, max ratio)` when infeasible points are penalised.
    penalised: Option<(usize, f64)>,
    /// Seeds of every evaluation (the same for all: common random numbers).
    seeds: usize,
    log: Vec<TuneLogEntry>,
    /// The coupled objective's predictions, by log index.
    predictions: Vec<(usize, PeakEstimate)>,
}

impl Tuning<'_> {
    /// One evaluation of the tuner at `x`: a penalty for an infeasible point, an earlier
    /// ensemble reused for a point with the same grains and box, else a new ensemble on the
    /// job's seeds. A run refused or stopped is logged and reported to the tuner as failed
    /// (−∞, penalised). Logged either way.
    /// With the coupled objective the describing function's peak is predicted instead
    /// (no reuse: the prescribed runs are not kept).
    fn evaluate(&mut self, r: &mut Runner<'_, '_>, x: &[f64]) -> Result<(f64, f64), JobError> {
        let (design, objective, names, max_grains, seeds, log) = (
            self.design,
            self.objective,
            &self.names,
            self.penalised,
            self.seeds,
            &mut self.log,
        );
        let d = design_at(design, x);
        let index = log.len();
        let ratio = added_mass_ratio(&d);
        if let (Some((max_n, max_r)), Some(ratio)) = (max_grains, ratio) {
            if d.damper.grains > max_n {
                let value = -(ratio / max_r - 1.0);
                r.log(&format!(
                    "tuning #{index}: x = {x:?}, {} grains, added mass {:.2} % > {:.2} %: infeasible, penalised {value:.3}, not simulated",
                    d.damper.grains,
                    100.0 * ratio,
                    100.0 * max_r
                ));
                log.push(TuneLogEntry {
                    index,
                    x: x.to_vec(),
                    value,
                    stderr: 0.0,
                    wall_seconds: 0.0,
                    stage: String::new(),
                    reason: String::new(),
                    grains: d.damper.grains,
                    added_mass_ratio: Some(ratio),
                    feasible: false,
                    failed: None,
                    objective: None,
                    runs: Vec::new(),
                    reused_from: None,
                    above_noise: None,
                    regime: RegimeSummary::of_design(&d),
                });
                return Ok((value, 0.0));
            }
        }
        let key = (d.damper.grains, d.damper.box_length.to_bits());
        let earlier = log
            .iter()
            .find(|e| {
                !e.runs.is_empty()
                    && e.reused_from.is_none()
                    && (e.grains, e.runs[0].box_length.to_bits()) == key
            })
            .map(|e| (e.index, e.runs.clone()));
        let label = format!("tuning #{index} at {}", fmt_x(names, x));
        let combine = |runs: &[RunRecord]| {
            let (v, e): (Vec<f64>, Vec<Option<f64>>) =
                runs.iter().map(|rec| rec.objective(objective)).unzip();
            Estimate::combine(&v, &e)
                .ok_or_else(|| JobError::BadInput(format!("{label}: no runs to combine")))
        };
        let measured = if objective.is_coupled() {
            r.predicted_peak(&label, &d, seeds).map(|p| {
                let (est, wall) = (p.reduction, p.wall_seconds);
                self.predictions.push((index, p));
                (Vec::new(), Ok(est), wall, None)
            })
        } else {
            match earlier {
                Some((i, runs)) => {
                    r.log(&format!(
                        "tuning #{index}: x = {}, {} grains as in #{i}: its ensemble is reused",
                        fmt_x(names, x),
                        d.damper.grains
                    ));
                    let est = combine(&runs);
                    Ok((runs, est, 0.0, Some(i)))
                }
                None => r.ensemble(&label, &d, seeds).map(|(runs, wall)| {
                    let est = combine(&runs);
                    (runs, est, wall, None)
                }),
            }
        };
        let (runs, est, wall, reused_from) = match measured {
            Ok(m) => m,
            Err(JobError::Run { label, source }) => {
                let why = format!("{source}");
                r.log(&format!(
                    "{label}: failed ({why}): logged, penalised, the tuning goes on"
                ));
                log.push(TuneLogEntry {
                    index,
                    x: x.to_vec(),
                    value: f64::NAN,
                    stderr: 0.0,
                    wall_seconds: 0.0,
                    stage: String::new(),
                    reason: String::new(),
                    grains: d.damper.grains,
                    added_mass_ratio: ratio,
                    feasible: true,
                    failed: Some(why),
                    objective: None,
                    runs: Vec::new(),
                    reused_from: None,
                    above_noise: None,
                    regime: RegimeSummary::of_design(&d),
                });
                return Ok((f64::NEG_INFINITY, 0.0));
            }
            Err(e) => return Err(e),
        };
        let est = est?;
        let err = est.err.unwrap_or(0.0);
        log.push(TuneLogEntry {
            index,
            x: x.to_vec(),
            value: est.mean,
            stderr: err,
            wall_seconds: wall,
            stage: String::new(),
            reason: String::new(),
            grains: d.damper.grains,
            added_mass_ratio: ratio,
            feasible: true,
            failed: None,
            objective: Some(est),
            runs,
            reused_from,
            above_noise: None,
            regime: RegimeSummary::of_design(&d),
        });
        Ok((est.mean, err))
    }
}

/// What the tuning leaves: the outcome, the optimum's design and, with the coupled objective,
/// the prediction at the best x.
type Tuned = (TuningOutcome, Design, Option<PeakEstimate>);

/// Step 3: tunes the design (with `[tune]`) for the tuner's objective.
fn tune_design(
    r: &mut Runner<'_, '_>,
    design: &Design,
    seeds: usize,
    warnings: &mut Vec<String>,
) -> Result<Option<Tuned>, JobError> {
    let Some(t) = &design.tune else {
        return Ok(None);
    };
    let objective = t.objective;
    let (vars, constraint) = apply_mass_budget(design)?;
    if let Some(c) = &constraint {
        r.log(&format!("added mass: {}", c.note));
    }
    let bounds_given: Vec<(f64, f64)> = variables(design)
        .iter()
        .map(|v| (v.lower, v.upper))
        .collect();
    let bounds_used: Vec<(f64, f64)> = vars.iter().map(|v| (v.lower, v.upper)).collect();
    let mut problem = TuneProblem::new(vars.clone()).with_max_evaluations(t.max_simulations);
    if vars.len() == 1 {
        problem = problem.with_scan_points(tune::DEFAULT_SCAN_POINTS.min(t.max_simulations).max(2));
    }
    if let Some(w) = t.max_wall_time {
        problem = problem.with_max_wall_seconds(w);
    }
    let mut tuning = Tuning {
        design,
        objective,
        names: vars.iter().map(|v| v.name.clone()).collect(),
        penalised: constraint
            .as_ref()
            .filter(|c| c.handling == "penalised")
            .map(|c| (c.max_grains, c.max_ratio)),
        seeds,
        log: Vec::new(),
        predictions: Vec::new(),
    };
    let tune_started = Instant::now();
    let result =
        tune::maximize(&problem, |x: &[f64]| tuning.evaluate(r, x)).map_err(|e| match e {
            tune::TuneError::Objective(j) => j,
            other => JobError::Tune(other.to_string()),
        })?;
    let Tuning {
        names,
        mut log,
        predictions,
        ..
    } = tuning;
    let clamped = constraint.as_ref().is_some_and(|c| c.handling == "clamped");
    let notes = tuner_notes(&mut log, &result, clamped);
    for n in &notes {
        warnings.push(format!("tuner: {n}"));
    }
    let best_x = result.best.x.clone();
    let interval: Vec<String> = names
        .iter()
        .zip(&result.interval)
        .map(|(n, (lo, hi))| format!("{n} in [{lo:.4}, {hi:.4}]"))
        .collect();
    r.log(&format!(
        "tuned: best {} → {} = {}; within the noise of the best: {} ({} evaluations, {} seeds each, stopped: {})",
        fmt_x(&names, &best_x),
        objective.as_str(),
        value_error(result.best.value, Some(result.best.stderr)),
        interval.join(", "),
        result.evaluations.len(),
        seeds,
        result.stopped.describe()
    ));
    // The optimum is confirmed on fresh seeds (the next ones after the tuning's): the tuning's
    // own ensemble at the best x was chosen for being high, a fresh one is not.
    let mut optimum = design_at(design, &best_x);
    optimum.run.seed = design.run.seed + seeds as u64;
    let predicted = predictions
        .into_iter()
        .find(|(i, _)| log.get(*i).is_some_and(|e| e.x == best_x))
        .map(|(_, p)| p);
    Ok(Some((
        TuningOutcome {
            variables: names,
            bounds_given,
            bounds_used,
            objective,
            constraint,
            seed: design.run.seed,
            seeds,
            // A coupled evaluation runs the describing function's prescribed-motion runs per
            // seed and keeps none of them.
            simulations: log
                .iter()
                .filter(|e| e.feasible && e.reused_from.is_none() && e.failed.is_none())
                .map(|e| {
                    if objective.is_coupled() {
                        seeds * crate::run::coupled::DESCRIBING_FRACTIONS.len()
                    } else {
                        e.runs.len()
                    }
                })
                .sum(),
            best_x,
            best_value: result.best.value,
            best_stderr: result.best.stderr,
            interval: result.interval.clone(),
            noise: result.noise,
            stopped: result.stopped.describe().to_string(),
            notes,
            log,
            wall_seconds: tune_started.elapsed().as_secs_f64(),
        },
        optimum,
        predicted,
    )))
}

/// Stamps each log entry with the tuner's stage of it and returns the tuner's notes (at a
/// clamped upper bound, the budget rather than the bounds decides: the note says so).
fn tuner_notes(log: &mut [TuneLogEntry], result: &TuneResult, clamped: bool) -> Vec<String> {
    // The tuner's own log gives the stage of each evaluation.
    for (entry, ev) in log.iter_mut().zip(&result.evaluations) {
        entry.stage = match ev.stage {
            Stage::Scan => "scan",
            Stage::Optimizer => "optimizer",
            Stage::Final => "final",
        }
        .into();
        entry.reason = ev.reason.clone();
        entry.above_noise = ev.above_noise;
    }
    let mut notes = result.notes.clone();
    if clamped {
        // At a clamped upper bound the budget, not the bounds, decides: say so.
        for n in notes.iter_mut() {
            if n.contains("upper bound") {
                *n = "optimum at the added-mass limit (the clamped upper bound): the budget, \
                      not the bounds, decides; more grains would damp more"
                    .into();
            }
        }
    }
    notes
}

/// Step 4a: the optimum's fresh ensemble against the tuning's at the same x, logged.
fn rerun_check(
    r: &mut Runner<'_, '_>,
    tuning: Option<&TuningOutcome>,
    optimum: Option<&PointResult>,
) -> Option<RerunCheck> {
    let (t, p) = (tuning?, optimum?);
    if t.objective.is_coupled() {
        // The tuning's values are peak reductions, the optimum's point ζ: the coupled outcome
        // compares the prediction with its confirmation instead.
        return None;
    }
    let best = t
        .log
        .iter()
        .filter(|e| e.x == t.best_x)
        .find_map(|e| e.objective)?;
    let c = RerunCheck::of(best, p.objective);
    let f = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.2}"));
    r.log(&format!(
        "optimum on fresh seeds: {} = {} against the tuning's {}: they differ by {} combined errors; \
         the fresh seeds' spread s/√N is {} of the stated error ({} of the runs' own errors)",
        t.objective.as_str(),
        value_error(c.fresh.mean, c.fresh.err),
        value_error(c.tuning.mean, c.tuning.err),
        f(c.difference_in_errors),
        f(c.spread_over_stated),
        f(c.fresh.ratio)
    ));
    Some(c)
}

/// Step 4b: the nominal design at ±`robustness_step` of the mode's amplitude and frequency, each
/// compared with the nominal runs of the same seeds.
fn robustness(
    r: &mut Runner<'_, '_>,
    nominal_design: &Design,
    nominal: &PointResult,
    settings: &JobSettings,
    objective: Objective,
    warnings: &mut Vec<String>,
) -> Result<Vec<RobustnessCase>, JobError> {
    let mut robustness = Vec::new();
    for parameter in ["amplitude", "frequency"] {
        for sign in [-1.0, 1.0] {
            let rel = sign * settings.robustness_step;
            let d = shifted(nominal_design, parameter, rel);
            let reg = RegimeSummary::of_design(&d);
            let (runs, _) = r.ensemble(
                &format!("{parameter} {:+.0} %", 100.0 * rel),
                &d,
                settings.robustness_seeds,
            )?;
            let (v, e): (Vec<f64>, Vec<Option<f64>>) =
                runs.iter().map(|x| x.objective(objective)).unzip();
            let est = Estimate::combine(&v, &e)
                .ok_or_else(|| JobError::BadInput("robustness: no runs".into()))?;
            // Paired with the nominal runs of the same seeds (common random numbers): each
            // seed's relative change, combined over the seeds as any ensemble (the spread of the
            // paired changes, t-scaled, against their runs' own errors), so that a change that
            // depends on the bed is not stated with the runs' errors alone.
            let (dv, de): (Vec<f64>, Vec<Option<f64>>) = runs
                .iter()
                .zip(&nominal.runs)
                .map(|(x, x0)| {
                    let ((v, e), (v0, e0)) = (x.objective(objective), x0.objective(objective));
                    let q = v / v0;
                    let err = match (e, e0) {
                        (Some(e), Some(e0)) => {
                            Some(q.abs() * ((e / v).powi(2) + (e0 / v0).powi(2)).sqrt())
                        }
                        _ => None,
                    };
                    (q - 1.0, err)
                })
                .unzip();
            let change = Estimate::combine(&dv, &de)
                .ok_or_else(|| JobError::BadInput("robustness: no paired runs".into()))?;
            let same = reg.regime == nominal.regime.regime;
            if !same {
                warnings.push(format!(
                    "robustness: at {parameter} {:+.0} % the design leaves its regime ({} → {})",
                    100.0 * rel,
                    nominal.regime.label,
                    reg.label
                ));
            }
            robustness.push(RobustnessCase {
                parameter: parameter.into(),
                rel_change: rel,
                same_regime: same,
                regime: reg,
                runs,
                objective: est,
                objective_change: change.mean,
                objective_change_err: change.err,
                objective_change_estimate: change,
            });
        }
    }
    Ok(robustness)
}

/// The runs' warnings grouped by kind, and the job's own about seeds and the glassy regime.
fn run_warnings(
    operating: &PointResult,
    tuning: Option<&TuningOutcome>,
    optimum: Option<&PointResult>,
    robustness: &[RobustnessCase],
) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut all_runs: Vec<&RunRecord> = operating.runs.iter().collect();
    if let Some(t) = &tuning {
        all_runs.extend(
            t.log
                .iter()
                .filter(|e| e.reused_from.is_none())
                .flat_map(|e| e.runs.iter()),
        );
    }
    if let Some(p) = &optimum {
        all_runs.extend(p.runs.iter());
    }
    all_runs.extend(robustness.iter().flat_map(|c| c.runs.iter()));
    warnings.extend(grouped_warnings(&all_runs));
    for p in std::iter::once(&operating).chain(optimum.iter()) {
        if let Some(c) = p.objective_consistency() {
            if c > 2.0 {
                warnings.push(format!(
                    "{}: the seeds scatter {c:.1}× more than their runs' own errors: the state depends \
                     on the initial bed; the stated errors are set by the spread between seeds",
                    p.label
                ));
            }
        }
    }
    if operating.regime.regime == Regime::SolidGlassy.as_str() {
        warnings.push(
            "glassy solid (Γ < 1): the bed barely moves against the box and b depends on its history; \
             the seeds' spread is the honest error here"
                .into(),
        );
    }
    warnings
}

/// The runs' warnings, one line per kind (overlap, unsteady, energy balance) with how many runs
/// it concerns and the worst of them.
pub fn grouped_warnings(runs: &[&RunRecord]) -> Vec<String> {
    let n = runs.len();
    let mut out = Vec::new();
    let worst = |f: &dyn Fn(&RunRecord) -> f64, flagged: &dyn Fn(&RunRecord) -> bool| {
        let hit: Vec<&&RunRecord> = runs.iter().filter(|r| flagged(r)).collect();
        let w = hit
            .iter()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .map(|r| (r.label.clone(), f(r)));
        (hit.len(), w)
    };
    let (k, w) = worst(&|r| r.max_overlap_ratio(), &|r| {
        r.max_overlap_ratio() > OVERLAP_WARNING
    });
    if let Some((label, v)) = w {
        out.push(format!(
            "overlap above {:.0} % of the radius in {k} of {n} runs (largest {:.0} %, {label}): the Hertz \
             law is outside its range there; a stiffer grain material or a gentler drive lowers it",
            100.0 * OVERLAP_WARNING,
            100.0 * v
        ));
    }
    let (k, w) = worst(&|r| r.energy_balance_rel_error(), &|r| {
        r.energy_balance_rel_error() > BALANCE_WARNING
    });
    if let Some((label, v)) = w {
        out.push(format!(
            "energy balance off by more than {:.0} % in {k} of {n} runs (worst {:.2} %, {label}): raise run.steps_per_contact",
            100.0 * BALANCE_WARNING,
            100.0 * v
        ));
    }
    let unsteady: Vec<&&RunRecord> = runs.iter().filter(|r| !r.steady()).collect();
    if let Some(r) = unsteady.first() {
        let why = r
            .warnings
            .iter()
            .find(|w| w.starts_with("not steady"))
            .cloned()
            .unwrap_or_else(|| "not steady".into());
        out.push(format!(
            "not steady in {} of {n} runs (e.g. {}: {}): raise run.cycles_skip",
            unsteady.len(),
            r.label,
            why.trim_start_matches("not steady: ")
        ));
    }
    out
}

/// `fill_fraction = 0.52, box_length = 0.1 m`.
pub fn fmt_x(names: &[String], x: &[f64]) -> String {
    names
        .iter()
        .zip(x)
        .map(|(n, v)| {
            if n == "box_length" {
                format!("{n} = {:.4} m", v)
            } else {
                format!("{n} = {:.4}", v)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}
