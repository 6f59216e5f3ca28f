//! What the design job found: the plain-data results (serialised as `result.json`) that the
//! report writer turns into files. No simulation here.

use serde::Serialize;

use crate::config::design::Design;
use crate::physics::objective::{Objective, Response};
use crate::physics::regime::{place, Calibration, Classification};
use crate::run::{Figures, RunOutput};
use crate::stats;
use crate::studies::convergence::stat_curve;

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
    /// Which law gave it (`fluid`, `gas`, `pocket_surrogate`).
    pub predicted_b_law: Option<&'static str>,
    /// Why no law applies.
    pub no_prediction: Option<String>,
    /// Collect and collide (g = 0): the inelastic-block power per kilogram of grains and its
    /// error [W/kg].
    pub predicted_power_per_mass: Option<(f64, f64)>,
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
            predicted_b_law: c.predicted_b().map(|p| p.law.as_str()),
            no_prediction: c.prediction.as_ref().err().map(|e| e.reason.clone()),
            predicted_power_per_mass: c
                .block
                .map(|e| (e.power_per_mass, e.power_per_mass * e.rel_uncertainty)),
        }
    }

    /// Classifies a design's operating point.
    pub fn of_design(design: &Design) -> Self {
        Self::from_classification(&place(
            &design.operating_point(),
            Some(&design.bed()),
            Calibration::embedded(),
        ))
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

fn is_two(d: &u8) -> bool {
    *d == 2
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
    /// Expected grain mass [kg] (2D: of the one grain layer; 3D: of the whole box).
    pub grain_mass: f64,
    /// `3` for a 3D box, whose powers and masses are those of the whole box (absent in 2D
    /// records, whose powers and masses are those of one grain layer).
    #[serde(skip_serializing_if = "is_two")]
    pub dimension: u8,
    /// What the run measured, with the keys of every run record (`b`, `b_stderr`, …).
    #[serde(flatten)]
    pub figures: Figures,
    /// Dissipated power (contacts) [W], the objective `power`.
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
    /// The response the objectives are evaluated on.
    #[serde(skip)]
    pub response: Response,
}

impl RunRecord {
    /// The record of a finished run of `design`.
    pub fn new(label: &str, design: &Design, out: &RunOutput) -> Self {
        let m = &out.measurement;
        let response = crate::run::response(design, out);
        let (c_eq, c_eq_stderr) = Objective::CEq.evaluate(&response);
        let (zeta, zeta_stderr) = match design.mechanism.modal_mass {
            Some(_) => {
                let (z, e) = Objective::Zeta.evaluate(&response);
                (Some(z), e)
            }
            None => (None, None),
        };
        let curve = stat_curve(
            &out.cycles,
            out.discarded,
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
            dimension: design.damper.dimension().number(),
            figures: Figures::of(out),
            power: m.power_contacts,
            power_stderr: m.power_contacts_stderr,
            mean_vbox2: m.mean_vbox2,
            c_eq,
            c_eq_stderr,
            zeta,
            zeta_stderr,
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
            response,
        }
    }

    /// The value and error of an objective in this run.
    pub fn objective(&self, o: Objective) -> (f64, Option<f64>) {
        o.evaluate(&self.response)
    }

    /// `b` [1/s] (NaN if it was not finite).
    pub fn b(&self) -> f64 {
        self.response.b
    }

    /// Standard error of `b` [1/s] (`None` from one averaged cycle).
    pub fn b_stderr(&self) -> Option<f64> {
        self.response.b_stderr
    }

    /// Energy-balance error of the run.
    pub fn energy_balance_rel_error(&self) -> f64 {
        self.figures.energy_balance_rel_error.unwrap_or(f64::NAN)
    }

    /// Largest overlap over radius.
    pub fn max_overlap_ratio(&self) -> f64 {
        self.figures.max_overlap_ratio.unwrap_or(f64::NAN)
    }

    /// Whether the measured window looked steady.
    pub fn steady(&self) -> bool {
        self.figures.steady == Some(true)
    }
}

/// A mean over seeds with its error ([`stats::ensemble_mean`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Plain mean over the seeds.
    pub mean: f64,
    /// The stated error: the larger of the between-seed part `seeds_err` and the within-run
    /// part `propagated_err` (`None` for one seed without an error of its own).
    pub err: Option<f64>,
    /// Plain scatter error `sqrt(s²/k)` (`None` for one seed).
    pub scatter_err: Option<f64>,
    /// Between-seed part: the scatter error t-scaled to a 68 % interval, `t(k−1) sqrt(s²/k)`.
    pub seeds_err: Option<f64>,
    /// Within-run part: `sqrt(Σσ²)/k` from the runs' own errors.
    pub propagated_err: Option<f64>,
    /// `scatter_err / propagated_err`: ≈ 1 when the runs' errors explain the spread.
    pub ratio: Option<f64>,
    /// What sets `err`: `seeds` or `run`.
    pub dominated_by: Option<&'static str>,
    /// Seeds.
    pub n: usize,
}

impl Estimate {
    /// Combines per-seed values and errors; the errors are used only if every run has one.
    pub fn combine(values: &[f64], errors: &[Option<f64>]) -> Option<Estimate> {
        let errs: Option<Vec<f64>> = errors.iter().copied().collect();
        let e = stats::ensemble_mean(values, errs.as_deref()).ok()?;
        let scatter = stats::combine_seeds(values, errs.as_deref())
            .ok()
            .and_then(|s| s.scatter_err);
        Some(Estimate {
            mean: e.mean,
            err: e.stderr,
            scatter_err: scatter,
            seeds_err: e.stderr_seeds,
            propagated_err: e.stderr_within,
            ratio: e.ratio,
            dominated_by: e.dominated_by(),
            n: e.n,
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
    /// The runs, one per seed (run in parallel).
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
    /// Wall time of the ensemble (its runs in parallel) [s].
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
    /// Its error (the ensemble's stated error).
    pub stderr: f64,
    /// Wall time of the evaluation (its ensemble) [s].
    pub wall_seconds: f64,
    /// `scan` (coarse scan or initial simplex), `optimizer` or `final`.
    pub stage: String,
    /// Why the tuner spent it (scan; or what it expected to resolve above the noise).
    pub reason: String,
    /// Grains at the point.
    pub grains: usize,
    /// Grain mass over modal mass at the point.
    pub added_mass_ratio: Option<f64>,
    /// Whether it meets the added-mass budget (infeasible points are not simulated).
    pub feasible: bool,
    /// Why its ensemble failed (a run refused or stopped): penalised, the tuning went on.
    pub failed: Option<String>,
    /// The objective over the seeds, with its parts.
    pub objective: Option<Estimate>,
    /// The ensemble's runs, one per seed, for feasible points that ran.
    pub runs: Vec<RunRecord>,
    /// The earlier evaluation whose design (grain count and box) this one repeats: its run is
    /// reused, not simulated again (x differs, the grain count does not).
    pub reused_from: Option<usize>,
    /// How far above the noise the difference that justified this evaluation was, in units of
    /// the noise it was compared with (`None` for the scan and the 2-D search).
    #[serde(default)]
    pub above_noise: Option<f64>,
    /// The point on the phase diagram, with the `b` the map predicts there (instant), to set
    /// beside the simulated `b`.
    pub regime: RegimeSummary,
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
    /// The objective.
    pub objective: Objective,
    /// The added-mass budget, if any.
    pub constraint: Option<MassConstraint>,
    /// First seed of every evaluation (common random numbers).
    pub seed: u64,
    /// Seeds of every evaluation (`seed`, `seed + 1`, …).
    pub seeds: usize,
    /// Every evaluation, in order.
    pub log: Vec<TuneLogEntry>,
    /// Best point.
    pub best_x: Vec<f64>,
    /// Its value and error (one seed).
    pub best_value: f64,
    /// Its error.
    pub best_stderr: f64,
    /// Per variable `[lo, hi]`: the x whose objective is within the noise of the best.
    pub interval: Vec<(f64, f64)>,
    /// The noise the interval is judged with (the best evaluation's stated error).
    pub noise: f64,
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
    /// The runs (one per robustness seed, in parallel).
    pub runs: Vec<RunRecord>,
    /// The objective over those seeds.
    pub objective: Estimate,
    /// Relative change of the objective against the nominal runs of the same seeds.
    pub objective_change: f64,
    /// Its stated error: the paired changes' spread between seeds (t-scaled) or their runs'
    /// own errors, the larger.
    pub objective_change_err: Option<f64>,
    /// The paired change over the seeds with both parts of its error.
    pub objective_change_estimate: Estimate,
}

/// The objective at the optimum from two independent ensembles: the tuning's (on the job's
/// seeds) and the confirmation's (on fresh seeds). Both errors honest means the difference is
/// about one combined error or less (about two times in three); the tuning's value was picked
/// for being the highest, so it tends to lie above.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RerunCheck {
    /// The tuning's ensemble at the best x.
    pub tuning: Estimate,
    /// The confirmatory ensemble on fresh seeds.
    pub fresh: Estimate,
    /// `(tuning − fresh) / sqrt(err_tuning² + err_fresh²)`.
    pub difference_in_errors: Option<f64>,
    /// The fresh ensemble's plain seed spread `s/√N` over its stated error (≤ 1: the stated
    /// error covers the spread; it is `1/t(N−1)` when the spread sets it).
    pub spread_over_stated: Option<f64>,
}

impl RerunCheck {
    /// From the tuning's and the fresh ensemble's estimates.
    pub fn of(tuning: Estimate, fresh: Estimate) -> RerunCheck {
        let difference_in_errors = match (tuning.err, fresh.err) {
            (Some(a), Some(b)) if a.hypot(b) > 0.0 => Some((tuning.mean - fresh.mean) / a.hypot(b)),
            _ => None,
        };
        let spread_over_stated = match (fresh.scatter_err, fresh.err) {
            (Some(s), Some(e)) if e > 0.0 => Some(s / e),
            _ => None,
        };
        RerunCheck {
            tuning,
            fresh,
            difference_in_errors,
            spread_over_stated,
        }
    }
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
    pub objective: Objective,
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
    /// The optimum's objective on fresh seeds against the tuning's ensemble at the same x: the
    /// check that a rerun with other beds lands within the stated errors.
    pub rerun: Option<RerunCheck>,
    /// Which point the robustness runs shift (`optimum` or `operating point`).
    pub robustness_of: String,
    /// Robustness runs.
    pub robustness: Vec<RobustnessCase>,
    /// With the coupled objective: the predicted and the confirmed peak at the optimum.
    pub coupled: Option<crate::design::coupled::CoupledOutcome>,
    /// Warnings for the report (run warnings with the run's label, and the job's own).
    pub warnings: Vec<String>,
    /// Simulations run in all.
    pub simulations: usize,
    /// Wall time of the job [s].
    pub wall_seconds: f64,
}

impl DesignOutcome {
    /// The dimension of the design's runs (README "3D boxes"): 2 or 3.
    pub fn dimension(&self) -> u8 {
        self.operating.runs.first().map_or(2, |r| r.dimension)
    }

    /// The recommended design point: the optimum if tuned, else the operating point.
    pub fn recommended(&self) -> &PointResult {
        self.optimum.as_ref().unwrap_or(&self.operating)
    }
}
