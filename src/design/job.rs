//! The design job behind `damper design`: from a mechanism's eigenmode to a sized damper.
//!
//! 1. The operating point is placed on the phase diagram ([`regime::classify`]).
//! 2. Confirmatory simulations at the operating point, `seeds` of them (seeds `s, s+1, …` from
//!    the design's `run.seed`), give the mean and error of `b`, the power, `c_eq`, `ζ` and the
//!    objective ([`stats::combine_seeds`]), each run with its wall time.
//! 3. With `[tune]`, [`tune::maximize`] tunes the fill fraction, the box length or both. Every
//!    evaluation uses the design's own seed (common random numbers) and is logged with its
//!    x, value ± error, wall time, stage, grain count and added-mass ratio.
//! 4. Confirmatory runs at the optimum (same seeds as in 2.), and robustness runs at ±10 % of the
//!    mechanism's amplitude (frequency fixed) and ±10 % of its frequency (amplitude fixed), each
//!    classified on the phase diagram and compared with the nominal run of the same seed.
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

use std::time::Instant;

use serde::Serialize;

use crate::config::design::{
    fill_fraction, mean_disk_area, Design, Objective, RANDOM_CLOSE_PACKING_2D,
};
use crate::design::tune::{self, Stage, TuneProblem, Variable};
use crate::format::{value_error, with_error};
use crate::physics::regime::{classify, Classification, Regime};
use crate::run::RunError;
use crate::run::{self, Progress, RunOutput};
use crate::stats;

/// Default number of confirmatory seeds.
pub const DEFAULT_SEEDS: usize = 3;
/// Default relative step of the robustness runs (±10 %).
pub const ROBUSTNESS_STEP: f64 = 0.1;
pub use crate::run::{BALANCE_WARNING, OVERLAP_WARNING};

/// Settings of the job that are not in the design file.
#[derive(Debug, Clone, PartialEq)]
pub struct JobSettings {
    /// Confirmatory seeds at the operating point and at the optimum (≥ 1).
    pub seeds: usize,
    /// Seeds of each robustness run (≥ 1; the comparison is paired with the nominal runs of the
    /// same seeds).
    pub robustness_seeds: usize,
    /// Relative change of amplitude and frequency in the robustness runs.
    pub robustness_step: f64,
}

impl Default for JobSettings {
    fn default() -> Self {
        JobSettings {
            seeds: DEFAULT_SEEDS,
            robustness_seeds: 1,
            robustness_step: ROBUSTNESS_STEP,
        }
    }
}

/// Why the job failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The job cannot be done as asked (settings, an added-mass budget no point meets); raised
    /// before any simulation.
    #[error("{0}")]
    BadInput(String),
    /// A run was refused before it started or stopped by a guard.
    #[error("{label}: {source}")]
    Run {
        /// Which run.
        label: String,
        /// Why it was refused or stopped.
        source: RunError,
    },
    /// The tuner failed for a reason of its own.
    #[error("tuner: {0}")]
    Tune(String),
}

// ---------------------------------------------------------------------------------------------
// Results
// ---------------------------------------------------------------------------------------------

/// The margin of a point to one boundary of the phase diagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarginSummary {
    /// Machine name of the boundary.
    pub boundary: String,
    /// The boundary in words.
    pub label: String,
    /// Point's value of the controlling quantity over the boundary's value.
    pub ratio: f64,
    /// Whether the point lies within the boundary's uncertainty.
    pub within_uncertainty: bool,
    /// Whether crossing it would change the regime.
    pub borders_regime: bool,
}

/// Where a point lies on the phase diagram (a plain-data copy of a [`Classification`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegimeSummary {
    /// Machine name (`convective_fluid`, …).
    pub regime: String,
    /// Name in words.
    pub label: String,
    /// One-line verdict with margins and the predicted `b`.
    pub verdict: String,
    /// `Γ = Aω²/g` (`None` without gravity).
    pub gamma: Option<f64>,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// `A/L`.
    pub dimensionless_amplitude: f64,
    /// `ω sqrt(L/g)` (`None` without gravity).
    pub dimensionless_frequency: Option<f64>,
    /// Margins to every boundary.
    pub margins: Vec<MarginSummary>,
    /// `b` from the scaling laws [1/s], if a law applies.
    pub predicted_b: Option<f64>,
    /// Its error [1/s].
    pub predicted_b_stderr: Option<f64>,
    /// Why no law applies.
    pub no_prediction: Option<String>,
}

impl RegimeSummary {
    /// The summary of a classification.
    pub fn from_classification(c: &Classification) -> Self {
        let p = &c.point;
        RegimeSummary {
            regime: c.regime.as_str().into(),
            label: c.regime.label().into(),
            verdict: c.verdict(),
            gamma: p.gamma(),
            velocity_amplitude: p.velocity_amplitude(),
            dimensionless_amplitude: p.dimensionless_amplitude(),
            dimensionless_frequency: p.dimensionless_frequency(),
            margins: c
                .margins
                .iter()
                .map(|m| MarginSummary {
                    boundary: m.boundary.as_str().into(),
                    label: m.boundary.label().into(),
                    ratio: m.ratio,
                    within_uncertainty: m.within_uncertainty(),
                    borders_regime: m.borders_regime,
                })
                .collect(),
            predicted_b: c.predicted_b().map(|p| p.b),
            predicted_b_stderr: c.predicted_b().map(|p| p.stderr),
            no_prediction: c.prediction.as_ref().err().map(|e| e.reason.clone()),
        }
    }

    /// Classifies a design's operating point.
    pub fn of_design(design: &Design) -> Self {
        Self::from_classification(&classify(&design.operating_point()))
    }
}

/// One point of a run's error-against-run-time curve (statistical error of `b`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorPoint {
    /// Cycles averaged.
    pub cycles: usize,
    /// Relative standard error of `b`.
    pub rel_error: f64,
    /// Wall time those cycles cost (at the run's seconds per cycle, discarded cycles excluded) [s].
    pub run_seconds: f64,
}

/// One simulation and everything measured in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// What it was ("operating point, seed 1", "tuning #3", …).
    pub label: String,
    /// Seed of the initial state.
    pub seed: u64,
    /// Frequency [Hz].
    pub frequency: f64,
    /// Amplitude [m].
    pub amplitude: f64,
    /// Box length [m].
    pub box_length: f64,
    /// Grains.
    pub grains: usize,
    /// Fill fraction (closed box).
    pub fill_fraction: Option<f64>,
    /// Expected grain mass [kg].
    pub grain_mass: f64,
    /// `b` [1/s] and its error.
    pub b: f64,
    /// Error of `b` [1/s] (`None` from one averaged cycle).
    pub b_stderr: Option<f64>,
    /// Dissipated power (contacts) [W].
    pub power: f64,
    /// Its error [W].
    pub power_stderr: Option<f64>,
    /// `⟨v_box²⟩` [m²/s²].
    pub mean_vbox2: f64,
    /// `c_eq = P/⟨v_box²⟩` [kg/s].
    pub c_eq: f64,
    /// Its error [kg/s].
    pub c_eq_stderr: Option<f64>,
    /// `ζ = c_eq/(2 M ω)` with the modal mass.
    pub zeta: Option<f64>,
    /// Its error.
    pub zeta_stderr: Option<f64>,
    /// Energy-balance error of the run.
    pub energy_balance_rel_error: f64,
    /// Largest overlap over radius.
    pub max_overlap_ratio: f64,
    /// Whether the measured window looked steady.
    pub steady: bool,
    /// Warnings (overlap, unsteady, energy balance).
    pub warnings: Vec<String>,
    /// Time step [s].
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the run [s].
    pub wall_seconds: f64,
    /// Statistical error of `b` against run time, from the run's own cycles.
    pub error_curve: Vec<ErrorPoint>,
}

impl RunRecord {
    /// The value and error of an objective in this run.
    pub fn objective(&self, o: Objective) -> (f64, Option<f64>) {
        match o {
            Objective::Power => (self.power, self.power_stderr),
            Objective::B => (self.b, self.b_stderr),
            Objective::CEq => (self.c_eq, self.c_eq_stderr),
            Objective::Zeta => (self.zeta.unwrap_or(f64::NAN), self.zeta_stderr),
        }
    }
}

impl RunRecord {
    /// The record of a finished run of `design`.
    pub fn new(label: &str, design: &Design, out: &RunOutput) -> Self {
        let m = &out.measurement;
        let omega = design.mechanism.omega();
        let c_eq = m.power_contacts / m.mean_vbox2;
        let c_eq_stderr = m.power_contacts_stderr.map(|e| e / m.mean_vbox2);
        let zeta = design
            .mechanism
            .modal_mass
            .map(|mm| c_eq / (2.0 * mm * omega));
        let zeta_stderr = match (design.mechanism.modal_mass, c_eq_stderr) {
            (Some(mm), Some(e)) => Some(e / (2.0 * mm * omega)),
            _ => None,
        };
        let curve = crate::studies::convergence::stat_curve(
            &out.cycles,
            design.run.cycles_skip,
            design.run.steps_per_contact,
            out.wall_seconds,
        );
        RunRecord {
            label: label.to_string(),
            seed: design.run.seed,
            frequency: design.mechanism.frequency,
            amplitude: design.mechanism.amplitude,
            box_length: design.damper.box_length,
            grains: design.damper.grains,
            fill_fraction: design.damper.fill_fraction(),
            grain_mass: design.damper.total_grain_mass(),
            b: m.b,
            b_stderr: m.b_stderr,
            power: m.power_contacts,
            power_stderr: m.power_contacts_stderr,
            mean_vbox2: m.mean_vbox2,
            c_eq,
            c_eq_stderr,
            zeta,
            zeta_stderr,
            energy_balance_rel_error: m.energy_balance_rel_error,
            max_overlap_ratio: m.max_overlap_ratio,
            steady: m.steady,
            warnings: out.warnings(),
            dt: out.timestep.dt,
            steps: out.steps,
            wall_seconds: out.wall_seconds,
            error_curve: curve
                .points
                .iter()
                .map(|p| ErrorPoint {
                    cycles: p.cycles,
                    rel_error: p.rel_error,
                    run_seconds: p.run_seconds,
                })
                .collect(),
        }
    }
}

/// A mean over seeds with its error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Plain mean over the seeds.
    pub mean: f64,
    /// The more conservative of the scatter and the propagated error (`None` for one seed
    /// without an error of its own).
    pub err: Option<f64>,
    /// Scatter-based error `sqrt(s²/k)`.
    pub scatter_err: Option<f64>,
    /// Propagated error `sqrt(Σσ²)/k`.
    pub propagated_err: Option<f64>,
    /// Seeds.
    pub n: usize,
}

impl Estimate {
    /// Combines per-seed values and errors; the errors are used only if every run has one.
    pub fn combine(values: &[f64], errors: &[Option<f64>]) -> Option<Estimate> {
        let errs: Option<Vec<f64>> = errors.iter().copied().collect();
        let s = stats::combine_seeds(values, errs.as_deref()).ok()?;
        Some(Estimate {
            mean: s.mean,
            err: s.err(),
            scatter_err: s.scatter_err,
            propagated_err: s.propagated_err,
            n: s.n,
        })
    }
}

/// Confirmatory runs at one design point, several seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Which point ("operating point", "optimum").
    pub label: String,
    /// Grains.
    pub grains: usize,
    /// Box length [m].
    pub box_length: f64,
    /// Fill fraction (closed box).
    pub fill_fraction: Option<f64>,
    /// Expected grain mass [kg].
    pub grain_mass: f64,
    /// Grain mass over modal mass.
    pub added_mass_ratio: Option<f64>,
    /// Where the point lies on the phase diagram.
    pub regime: RegimeSummary,
    /// The runs, one per seed.
    pub runs: Vec<RunRecord>,
    /// `b` over the seeds [1/s].
    pub b: Estimate,
    /// Power over the seeds [W].
    pub power: Estimate,
    /// `c_eq` over the seeds [kg/s].
    pub c_eq: Estimate,
    /// `ζ` over the seeds (with a modal mass).
    pub zeta: Option<Estimate>,
    /// The job's objective over the seeds.
    pub objective: Estimate,
    /// Wall time of all runs [s].
    pub wall_seconds: f64,
}

impl PointResult {
    /// Scatter of the objective over the seeds relative to the propagated run errors (≫ 1: the
    /// runs' own errors understate the seed-to-seed spread).
    pub fn objective_consistency(&self) -> Option<f64> {
        match (self.objective.scatter_err, self.objective.propagated_err) {
            (Some(a), Some(b)) if b > 0.0 => Some(a / b),
            _ => None,
        }
    }
}

/// One evaluation of the tuner.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneLogEntry {
    /// Position in the tuner's order (0-based).
    pub index: usize,
    /// The point (fill fraction, and/or box length in m).
    pub x: Vec<f64>,
    /// The objective's value (penalised, negative, for an infeasible point).
    pub value: f64,
    /// Its error.
    pub stderr: f64,
    /// Wall time of the evaluation [s].
    pub wall_seconds: f64,
    /// `scan` (coarse scan or initial simplex), `optimizer` or `final`.
    pub stage: String,
    /// Grains at the point.
    pub grains: usize,
    /// Grain mass over modal mass at the point.
    pub added_mass_ratio: Option<f64>,
    /// Whether it meets the added-mass budget (infeasible points are not simulated).
    pub feasible: bool,
    /// The run, for feasible points.
    pub run: Option<RunRecord>,
    /// The earlier evaluation whose design (grain count and box) this one repeats: its run is
    /// reused, not simulated again (x differs, the grain count does not).
    pub reused_from: Option<usize>,
}

/// How the added-mass budget was applied.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassConstraint {
    /// The budget, grain mass over modal mass.
    pub max_ratio: f64,
    /// Largest grain count within it.
    pub max_grains: usize,
    /// `clamped` (1-D: upper bound lowered), `penalised` (2-D), or `inactive`.
    pub handling: String,
    /// In words, for the report and the log.
    pub note: String,
}

/// The tuning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuningOutcome {
    /// Variables tuned (`fill_fraction`, `box_length`).
    pub variables: Vec<String>,
    /// Bounds as written in the design.
    pub bounds_given: Vec<(f64, f64)>,
    /// Bounds the tuner used (after clamping to the added-mass budget).
    pub bounds_used: Vec<(f64, f64)>,
    /// Objective name.
    pub objective: String,
    /// The added-mass budget, if any.
    pub constraint: Option<MassConstraint>,
    /// Seed of every evaluation (common random numbers).
    pub seed: u64,
    /// Every evaluation, in order.
    pub log: Vec<TuneLogEntry>,
    /// Best point.
    pub best_x: Vec<f64>,
    /// Its value and error (one seed).
    pub best_value: f64,
    /// Its error.
    pub best_stderr: f64,
    /// Why the tuner stopped.
    pub stopped: String,
    /// The tuner's notes (bound, flat optimum, budget).
    pub notes: Vec<String>,
    /// Simulations run (infeasible points excluded).
    pub simulations: usize,
    /// Wall time of the tuning [s].
    pub wall_seconds: f64,
}

/// A robustness run: the design at a shifted amplitude or frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustnessCase {
    /// `amplitude` or `frequency`.
    pub parameter: String,
    /// Relative change (−0.1 or +0.1).
    pub rel_change: f64,
    /// Where the shifted point lies.
    pub regime: RegimeSummary,
    /// Whether it stays in the nominal regime.
    pub same_regime: bool,
    /// The runs (one per robustness seed).
    pub runs: Vec<RunRecord>,
    /// The objective over those seeds.
    pub objective: Estimate,
    /// Relative change of the objective against the nominal runs of the same seeds.
    pub objective_change: f64,
    /// Its error (from both runs' errors; the seeds are paired).
    pub objective_change_err: Option<f64>,
}

/// Everything the job found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignOutcome {
    /// Design name.
    pub name: String,
    /// The design as resolved (a design file that repeats the job).
    pub resolved_toml: String,
    /// The optimum as a resolved design file, when tuned.
    pub optimum_toml: Option<String>,
    /// The objective the job reports (the tuner's; without `[tune]`: `zeta` with a modal mass,
    /// else `c_eq`).
    pub objective: String,
    /// Its unit.
    pub objective_unit: String,
    /// Modal mass [kg].
    pub modal_mass: Option<f64>,
    /// Confirmatory seeds.
    pub seeds: usize,
    /// The operating point as designed.
    pub operating: PointResult,
    /// The tuning, with `[tune]`.
    pub tuning: Option<TuningOutcome>,
    /// Confirmatory runs at the optimum, when tuned.
    pub optimum: Option<PointResult>,
    /// Which point the robustness runs shift (`optimum` or `operating point`).
    pub robustness_of: String,
    /// Robustness runs.
    pub robustness: Vec<RobustnessCase>,
    /// Warnings for the report (run warnings with the run's label, and the job's own).
    pub warnings: Vec<String>,
    /// Simulations run in all.
    pub simulations: usize,
    /// Wall time of the job [s].
    pub wall_seconds: f64,
}

impl DesignOutcome {
    /// The recommended design point: the optimum if tuned, else the operating point.
    pub fn recommended(&self) -> &PointResult {
        self.optimum.as_ref().unwrap_or(&self.operating)
    }
}

/// The objective the job reports.
pub fn job_objective(design: &Design) -> Objective {
    match &design.tune {
        Some(t) => t.objective,
        None if design.mechanism.modal_mass.is_some() => Objective::Zeta,
        None => Objective::CEq,
    }
}

/// Unit of an objective.
pub fn objective_unit(o: Objective) -> &'static str {
    match o {
        Objective::Power => "W",
        Objective::B => "1/s",
        Objective::CEq => "kg/s",
        Objective::Zeta => "-",
    }
}

// ---------------------------------------------------------------------------------------------
// Design variants
// ---------------------------------------------------------------------------------------------

/// Grain count of a closed `length × height` box at `fill` (the design files' rule):
/// `round(fill · φ L H/⟨πR²⟩)`, lowered until it packs, at least 1.
pub fn grains_for_fill(fill: f64, radius: f64, spread: f64, length: f64, height: f64) -> usize {
    let cap = RANDOM_CLOSE_PACKING_2D * length * height / mean_disk_area(radius, spread);
    let mut n = (fill * cap).round().max(1.0) as usize;
    while n > 1 && fill_fraction(n, radius, spread, length, height) > 1.0 {
        n -= 1;
    }
    n
}

/// The design with the tuned variables set to `x` (in the order fill fraction, box length).
/// See the module docs for how the grain count follows.
pub fn design_at(base: &Design, x: &[f64]) -> Design {
    let mut d = base.clone();
    let Some(t) = &base.tune else { return d };
    let (fill, length) = match (t.variable.tunes_fill(), t.variable.tunes_length()) {
        (true, true) => (Some(x[0]), Some(x[1])),
        (true, false) => (Some(x[0]), None),
        _ => (None, Some(x[0])),
    };
    let g = &base.damper;
    if let Some(l) = length {
        d.damper.box_length = l;
    }
    if let Some(h) = g.box_height {
        let f = fill.or_else(|| g.fill_fraction()).unwrap_or(1.0);
        d.damper.grains = grains_for_fill(f, g.radius, g.radius_spread, d.damper.box_length, h);
    }
    d
}

/// The design shifted in amplitude or frequency by the factor `1 + rel`.
fn shifted(base: &Design, parameter: &str, rel: f64) -> Design {
    let mut d = base.clone();
    match parameter {
        "amplitude" => d.mechanism.amplitude *= 1.0 + rel,
        _ => d.mechanism.frequency *= 1.0 + rel,
    }
    d
}

fn added_mass_ratio(d: &Design) -> Option<f64> {
    d.mechanism
        .modal_mass
        .map(|mm| d.damper.total_grain_mass() / mm)
}

// ---------------------------------------------------------------------------------------------
// The job
// ---------------------------------------------------------------------------------------------

/// Callbacks of the job.
pub struct Hooks<'a> {
    /// A line for the log (progress of the job in words).
    pub log: &'a mut dyn FnMut(&str),
    /// A progress sink for the run with this label.
    pub on_run: &'a mut dyn FnMut(&str) -> Box<dyn Progress>,
}

struct Runner<'a, 'b> {
    hooks: &'a mut Hooks<'b>,
    simulations: usize,
}

impl Runner<'_, '_> {
    fn log(&mut self, s: &str) {
        (self.hooks.log)(s);
    }

    fn run(&mut self, label: &str, design: &Design) -> Result<RunRecord, JobError> {
        let err = |source| JobError::Run {
            label: label.to_string(),
            source,
        };
        let plan = run::plan(design).map_err(err)?;
        let mut progress = (self.hooks.on_run)(label);
        let out = run::run(&plan, None, progress.as_mut()).map_err(err)?;
        drop(progress);
        self.simulations += 1;
        let rec = RunRecord::new(label, design, &out);
        let (v, e) = (rec.b, rec.b_stderr);
        self.log(&format!(
            "{label}: {} grains, b = {} 1/s, P = {} W, {:.1} s",
            rec.grains,
            value_error(v, e),
            value_error(rec.power, rec.power_stderr),
            rec.wall_seconds
        ));
        Ok(rec)
    }

    fn point(
        &mut self,
        label: &str,
        design: &Design,
        seeds: usize,
        objective: Objective,
    ) -> Result<PointResult, JobError> {
        let mut runs = Vec::with_capacity(seeds);
        for k in 0..seeds {
            let mut d = design.clone();
            d.run.seed = design.run.seed + k as u64;
            runs.push(self.run(&format!("{label}, seed {}", d.run.seed), &d)?);
        }
        point_result(label, design, runs, objective)
    }
}

fn point_result(
    label: &str,
    design: &Design,
    runs: Vec<RunRecord>,
    objective: Objective,
) -> Result<PointResult, JobError> {
    let combine = |f: &dyn Fn(&RunRecord) -> (f64, Option<f64>)| {
        let (v, e): (Vec<f64>, Vec<Option<f64>>) = runs.iter().map(f).unzip();
        Estimate::combine(&v, &e)
    };
    let bad = || JobError::BadInput(format!("{label}: no runs to combine"));
    let zeta = design
        .mechanism
        .modal_mass
        .and_then(|_| combine(&|r| (r.zeta.unwrap_or(f64::NAN), r.zeta_stderr)));
    Ok(PointResult {
        label: label.to_string(),
        grains: design.damper.grains,
        box_length: design.damper.box_length,
        fill_fraction: design.damper.fill_fraction(),
        grain_mass: design.damper.total_grain_mass(),
        added_mass_ratio: added_mass_ratio(design),
        regime: RegimeSummary::of_design(design),
        b: combine(&|r| (r.b, r.b_stderr)).ok_or_else(bad)?,
        power: combine(&|r| (r.power, r.power_stderr)).ok_or_else(bad)?,
        c_eq: combine(&|r| (r.c_eq, r.c_eq_stderr)).ok_or_else(bad)?,
        zeta,
        objective: combine(&|r| r.objective(objective)).ok_or_else(bad)?,
        wall_seconds: runs.iter().map(|r| r.wall_seconds).sum(),
        runs,
    })
}

/// The tuner's variables with their bounds as given, in the order fill fraction, box length.
fn variables(design: &Design) -> Vec<Variable> {
    let Some(t) = &design.tune else {
        return vec![];
    };
    let mut v = Vec::new();
    if let Some((lo, hi)) = t.fill_fraction_bounds {
        v.push(Variable::new("fill_fraction", lo, hi));
    }
    if let Some((lo, hi)) = t.box_length_bounds {
        v.push(Variable::new("box_length", lo, hi));
    }
    v
}

/// Applies the added-mass budget to the bounds: clamps the upper bound in 1-D (refusing the job
/// when no point is feasible), marks 2-D as penalised. Returns the bounds to use.
pub fn apply_mass_budget(
    design: &Design,
) -> Result<(Vec<Variable>, Option<MassConstraint>), JobError> {
    let mut vars = variables(design);
    let Some(t) = &design.tune else {
        return Ok((vars, None));
    };
    let (Some(r), Some(mm)) = (t.max_added_mass_ratio, design.mechanism.modal_mass) else {
        return Ok((vars, None));
    };
    let d = &design.damper;
    let m = d.mean_grain_mass();
    let max_grains = (r * mm / m).floor() as usize;
    let budget = format!(
        "the added-mass budget {r} × {mm} kg = {:.4} kg allows {max_grains} grains of {:.3e} kg",
        r * mm,
        m
    );
    if max_grains == 0 {
        return Err(JobError::BadInput(format!(
            "tune.max_added_mass_ratio: {budget}: not even one grain fits the budget; raise it or use lighter grains"
        )));
    }
    if vars.len() == 2 {
        return Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "penalised".into(),
                note: format!(
                    "{budget}; with two variables the feasible set is not a box, so points above it \
                     are not simulated and get the value −(m/(r M) − 1) (penalised)"
                ),
            }),
        ));
    }
    let v = &mut vars[0];
    // Largest feasible value of the variable (the grain count grows with it).
    let limit = match (v.name.as_str(), d.box_height) {
        ("fill_fraction", Some(h)) => {
            fill_fraction(max_grains, d.radius, d.radius_spread, d.box_length, h)
        }
        ("box_length", Some(h)) => {
            let fill = d.fill_fraction().unwrap_or(1.0);
            // N = round(fill φ L H / a) ≤ max_grains ⇔ L ≤ (max_grains + 0.5) a/(fill φ H).
            (max_grains as f64 + 0.49) * mean_disk_area(d.radius, d.radius_spread)
                / (fill * RANDOM_CLOSE_PACKING_2D * h)
        }
        _ => {
            // Open box, box_length: the count does not change with L.
            if d.grains > max_grains {
                return Err(JobError::BadInput(format!(
                    "tune.max_added_mass_ratio: {budget}, but the design has {} grains and tuning \
                     the length of an open box does not change the count; lower damper.grains.count",
                    d.grains
                )));
            }
            return Ok((
                vars,
                Some(MassConstraint {
                    max_ratio: r,
                    max_grains,
                    handling: "inactive".into(),
                    note: format!(
                        "{budget}; the open box's count ({}) does not change with L and meets it",
                        d.grains
                    ),
                }),
            ));
        }
    };
    if limit <= v.lower {
        return Err(JobError::BadInput(format!(
            "tune.max_added_mass_ratio: {budget}, which caps {} at {limit:.4}, at or below the lower \
             bound {}: no point of tune.{}_bounds is feasible; raise the budget or lower the bounds",
            v.name, v.lower, v.name
        )));
    }
    if limit < v.upper {
        let note = format!(
            "{budget}: the upper bound of {} is clamped from {} to {limit:.4} before tuning \
             (no infeasible point is simulated)",
            v.name, v.upper
        );
        v.upper = limit;
        Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "clamped".into(),
                note,
            }),
        ))
    } else {
        Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "inactive".into(),
                note: format!("{budget}: every point within the bounds meets it"),
            }),
        ))
    }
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
            .and_then(|p| run::initial_scene(&p))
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

/// Runs the whole job. Nothing is simulated before [`preflight`] has passed.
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

    // 2. Confirmatory runs at the operating point.
    let operating = r.point("operating point", design, settings.seeds, objective)?;

    // 3. Tuning.
    let mut tuning = None;
    let mut optimum_design = None;
    if let Some(t) = &design.tune {
        let (vars, constraint) = apply_mass_budget(design)?;
        if let Some(c) = &constraint {
            r.log(&format!("added mass: {}", c.note));
        }
        let bounds_given: Vec<(f64, f64)> = variables(design)
            .iter()
            .map(|v| (v.lower, v.upper))
            .collect();
        let bounds_used: Vec<(f64, f64)> = vars.iter().map(|v| (v.lower, v.upper)).collect();
        let names: Vec<String> = vars.iter().map(|v| v.name.clone()).collect();
        let mut problem = TuneProblem::new(vars.clone()).with_max_evaluations(t.max_simulations);
        if vars.len() == 1 {
            problem =
                problem.with_scan_points(tune::DEFAULT_SCAN_POINTS.min(t.max_simulations).max(2));
        }
        if let Some(w) = t.max_wall_time {
            problem = problem.with_max_wall_seconds(w);
        }
        let max_grains = constraint
            .as_ref()
            .filter(|c| c.handling == "penalised")
            .map(|c| (c.max_grains, c.max_ratio));
        let tune_started = Instant::now();
        let mut log: Vec<TuneLogEntry> = Vec::new();
        let result = {
            let log = &mut log;
            let r = &mut r;
            tune::maximize(&problem, |x: &[f64]| -> Result<(f64, f64), JobError> {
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
                            grains: d.damper.grains,
                            added_mass_ratio: Some(ratio),
                            feasible: false,
                            run: None,
                            reused_from: None,
                        });
                        return Ok((value, 0.0));
                    }
                }
                let key = (d.damper.grains, d.damper.box_length.to_bits());
                let earlier = log
                    .iter()
                    .find(|e| {
                        e.run.is_some()
                            && e.reused_from.is_none()
                            && (
                                e.grains,
                                e.run.as_ref().map(|r| r.box_length.to_bits()).unwrap_or(0),
                            ) == key
                    })
                    .map(|e| (e.index, e.run.clone()));
                let (rec, reused_from) = match earlier {
                    Some((i, Some(mut rec))) => {
                        r.log(&format!(
                            "tuning #{index}: x = {}, {} grains as in #{i}: its run is reused",
                            fmt_x(&names, x),
                            d.damper.grains
                        ));
                        rec.wall_seconds = 0.0;
                        (rec, Some(i))
                    }
                    _ => (
                        r.run(&format!("tuning #{index} at {}", fmt_x(&names, x)), &d)?,
                        None,
                    ),
                };
                let (v, e) = rec.objective(objective);
                log.push(TuneLogEntry {
                    index,
                    x: x.to_vec(),
                    value: v,
                    stderr: e.unwrap_or(0.0),
                    wall_seconds: rec.wall_seconds,
                    stage: String::new(),
                    grains: d.damper.grains,
                    added_mass_ratio: ratio,
                    feasible: true,
                    run: Some(rec),
                    reused_from,
                });
                Ok((v, e.unwrap_or(0.0)))
            })
        };
        let result = result.map_err(|e| match e {
            tune::TuneError::Objective(j) => j,
            other => JobError::Tune(other.to_string()),
        })?;
        // The tuner's own log gives the stage of each evaluation.
        for (entry, ev) in log.iter_mut().zip(&result.evaluations) {
            entry.stage = match ev.stage {
                Stage::Scan => "scan",
                Stage::Optimizer => "optimizer",
                Stage::Final => "final",
            }
            .into();
        }
        let clamped = constraint.as_ref().is_some_and(|c| c.handling == "clamped");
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
        for n in &notes {
            warnings.push(format!("tuner: {n}"));
        }
        let best_x = result.best.x.clone();
        r.log(&format!(
            "tuned: best {} → {} = {} ({} evaluations, stopped: {:?})",
            fmt_x(&names, &best_x),
            objective.as_str(),
            with_error(result.best.value, result.best.stderr),
            result.evaluations.len(),
            result.stopped
        ));
        optimum_design = Some(design_at(design, &best_x));
        tuning = Some(TuningOutcome {
            variables: names,
            bounds_given,
            bounds_used,
            objective: objective.as_str().into(),
            constraint,
            seed: design.run.seed,
            simulations: log
                .iter()
                .filter(|e| e.feasible && e.reused_from.is_none())
                .count(),
            best_x,
            best_value: result.best.value,
            best_stderr: result.best.stderr,
            stopped: format!("{:?}", result.stopped),
            notes,
            log,
            wall_seconds: tune_started.elapsed().as_secs_f64(),
        });
    }

    // 4. Confirmatory runs at the optimum, robustness.
    let optimum = match &optimum_design {
        Some(d) => Some(r.point("optimum", d, settings.seeds, objective)?),
        None => None,
    };
    let (nominal_design, nominal) = match (&optimum_design, &optimum) {
        (Some(d), Some(p)) => (d, p),
        _ => (design, &operating),
    };
    let mut robustness = Vec::new();
    for parameter in ["amplitude", "frequency"] {
        for sign in [-1.0, 1.0] {
            let rel = sign * settings.robustness_step;
            let d = shifted(nominal_design, parameter, rel);
            let reg = RegimeSummary::of_design(&d);
            let mut runs = Vec::new();
            for k in 0..settings.robustness_seeds {
                let mut dk = d.clone();
                dk.run.seed = d.run.seed + k as u64;
                runs.push(r.run(
                    &format!("{parameter} {:+.0} %, seed {}", 100.0 * rel, dk.run.seed),
                    &dk,
                )?);
            }
            let (v, e): (Vec<f64>, Vec<Option<f64>>) =
                runs.iter().map(|x| x.objective(objective)).unzip();
            let est = Estimate::combine(&v, &e)
                .ok_or_else(|| JobError::BadInput("robustness: no runs".into()))?;
            // Paired with the nominal runs of the same seeds (common random numbers).
            let base: Vec<(f64, Option<f64>)> = nominal
                .runs
                .iter()
                .take(runs.len())
                .map(|x| x.objective(objective))
                .collect();
            let n = base.len().min(runs.len()).max(1) as f64;
            let b0 = base.iter().map(|x| x.0).sum::<f64>() / n;
            let v0 = v.iter().take(base.len()).sum::<f64>() / n;
            let change = v0 / b0 - 1.0;
            let var = |xs: &[Option<f64>]| -> Option<f64> {
                xs.iter().map(|e| e.map(|e| e * e)).sum::<Option<f64>>()
            };
            let be: Vec<Option<f64>> = base.iter().map(|x| x.1).collect();
            let change_err = match (var(&e[..base.len().min(e.len())]), var(&be)) {
                (Some(a), Some(b)) => {
                    let (sa, sb) = (a.sqrt() / n, b.sqrt() / n);
                    Some((v0 / b0) * ((sa / v0).powi(2) + (sb / b0).powi(2)).sqrt())
                }
                _ => None,
            };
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
                objective_change: change,
                objective_change_err: change_err,
            });
        }
    }

    // Run warnings, labelled.
    let mut all_runs: Vec<&RunRecord> = operating.runs.iter().collect();
    if let Some(t) = &tuning {
        all_runs.extend(
            t.log
                .iter()
                .filter(|e| e.reused_from.is_none())
                .filter_map(|e| e.run.as_ref()),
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
                     on the initial bed; trust the seed means, and read single-seed tuning values as \
                     noisier than their error bars",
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
        objective: objective.as_str().into(),
        objective_unit: objective_unit(objective).into(),
        modal_mass: design.mechanism.modal_mass,
        seeds: settings.seeds,
        operating,
        tuning,
        optimum,
        robustness_of: if optimum_design.is_some() {
            "optimum".into()
        } else {
            "operating point".into()
        },
        robustness,
        warnings,
        simulations,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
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
    let (k, w) = worst(&|r| r.max_overlap_ratio, &|r| {
        r.max_overlap_ratio > OVERLAP_WARNING
    });
    if let Some((label, v)) = w {
        out.push(format!(
            "overlap above {:.0} % of the radius in {k} of {n} runs (largest {:.0} %, {label}): the Hertz \
             law is outside its range there; a stiffer grain material or a gentler drive lowers it",
            100.0 * OVERLAP_WARNING,
            100.0 * v
        ));
    }
    let (k, w) = worst(&|r| r.energy_balance_rel_error, &|r| {
        r.energy_balance_rel_error > BALANCE_WARNING
    });
    if let Some((label, v)) = w {
        out.push(format!(
            "energy balance off by more than {:.0} % in {k} of {n} runs (worst {:.2} %, {label}): raise run.steps_per_contact",
            100.0 * BALANCE_WARNING,
            100.0 * v
        ));
    }
    let unsteady: Vec<&&RunRecord> = runs.iter().filter(|r| !r.steady).collect();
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
