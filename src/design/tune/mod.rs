//! The tuner: maximise an expensive, possibly noisy objective over one or two bounded variables.
//!
//! The tuner knows nothing about the simulation. It is handed a closure `x -> (value, stderr)` and
//! spends a budget of evaluations (and optionally of wall time) on it:
//!
//! * **1-D**: a coarse scan over the bounds (evenly spaced, endpoints included), then a
//!   refinement that only spends an evaluation where it can resolve something above the noise
//!   (each evaluation's `stderr`): the vertex of the parabola through the best point and its two
//!   neighbours, when concave and predicted to beat the best by more than the best's error; else
//!   the middle of the gap between the best and a neighbour, when the two differ beyond the
//!   noise ([`NOISE_SIGMAS`] combined errors: the edge of the optimum lies between). It stops
//!   when neither applies ("resolved to the noise") or the gaps are below the x tolerance. A
//!   line search (Brent) on a noisy objective chases noise: with single-seed noise it spent its
//!   budget on differences smaller than their errors.
//! * **2-D**: argmin's [`NelderMead`] from a simplex spread over the box. The optimizer works in
//!   the unit square; points it proposes outside are clamped onto the box before being evaluated
//!   and penalised by their distance to the box, so the objective is never evaluated outside the
//!   bounds. It stops when its recent trial points all lie within the x tolerance of each other.
//!
//! Every evaluation goes through a cache keyed on the exact (clamped) x, so the same point is
//! never simulated twice. Budget exhaustion is not an error: the best evaluation so far is
//! returned with [`StopReason::BudgetEvaluations`] or [`StopReason::BudgetTime`].
//!
//! Because the objective may be noisy, the reported best is the evaluation with the highest value
//! (not necessarily the optimizer's last point), and a note is added when the top two evaluations
//! agree within their standard errors. The optimum is reported as an **interval** per variable:
//! the x whose objective is within the noise of the best (points within [`NOISE_SIGMAS`]
//! combined errors of the best, extended by linear interpolation to where the objective falls
//! that far below it, or to the bound).
//!
//! An objective may report a **failed** evaluation (a run refused or stopped) as the value
//! `f64::NEG_INFINITY` with error 0: it is logged, never the best, counts as worse than anything
//! beyond the noise, and the tuning goes on.
//!
//! [`NelderMead`]: argmin::solver::neldermead::NelderMead
//!
//! One file a job: this one the problem and [`maximize`]; `tracker` the evaluations (log,
//! cache, budget) and the result they make; `scan` the bounded 1-D search; `nelder_mead` the
//! argmin wiring of the 2-D search; `outcome` the result's types, its interval within the noise
//! and the errors.

mod nelder_mead;
mod outcome;
mod scan;
mod tracker;

pub use outcome::{AtBound, BoundSide, StopReason, TuneError, TuneResult};

use nelder_mead::run_2d;
use scan::run_1d;
use tracker::Tracker;

use serde::{Deserialize, Serialize};

/// Default number of points of the 1-D coarse scan.
pub const DEFAULT_SCAN_POINTS: usize = 5;
/// Default tolerance on x, as a fraction of each variable's range.
pub const DEFAULT_X_TOLERANCE: f64 = 0.02;
/// Default evaluation budget for one variable.
pub const DEFAULT_MAX_EVALUATIONS_1D: usize = 30;
/// Default evaluation budget for two variables.
pub const DEFAULT_MAX_EVALUATIONS_2D: usize = 60;
/// Two values differ beyond the noise when they are more than this many combined standard
/// errors apart (≈ 95 % for Gaussian errors); within it they cannot be told apart.
pub const NOISE_SIGMAS: f64 = 2.0;

/// Which phase of the tuning produced an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stage {
    /// The coarse scan (1-D) or the initial simplex (2-D).
    Scan,
    /// A point requested by the optimizer.
    Optimizer,
    /// The optimizer's reported optimum, evaluated afterwards because it had not been evaluated
    /// yet (rare: Brent and Nelder-Mead normally report a point they have already evaluated).
    Final,
}

/// One call of the objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The point, in the variables' own units, one entry per variable.
    pub x: Vec<f64>,
    /// The objective's value (the tuner maximises it).
    pub value: f64,
    /// The standard error the objective reported for `value` (0 for a deterministic objective).
    pub stderr: f64,
    /// Wall time of this objective call.
    pub wall_seconds: f64,
    /// Position in [`TuneResult::evaluations`] (0-based).
    pub index: usize,
    /// Phase that asked for this evaluation.
    pub stage: Stage,
    /// Why the tuner spent it (the scan, or what the refinement expected to resolve).
    #[serde(default)]
    pub reason: String,
    /// How far above the noise the expected difference that justified it was, in units of the
    /// noise it was compared with (`None` for the scan and the 2-D search; ≥ 1 otherwise).
    #[serde(default)]
    pub above_noise: Option<f64>,
    /// The objective reported a failure (value −∞): logged, penalised, never the best.
    #[serde(default)]
    pub failed: bool,
}

/// A tuned variable and its bounds (inclusive).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
}

impl Variable {
    pub fn new(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Variable {
            name: name.into(),
            lower,
            upper,
        }
    }

    /// `upper - lower`.
    pub fn range(&self) -> f64 {
        self.upper - self.lower
    }

    /// Map a unit coordinate onto the bounds; the result always lies inside `[lower, upper]`.
    fn at_unit(&self, u: f64) -> f64 {
        if u <= 0.0 {
            self.lower
        } else if u >= 1.0 {
            self.upper
        } else {
            (self.lower + u * self.range()).clamp(self.lower, self.upper)
        }
    }
}

/// How much the tuner may spend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Budget {
    /// Maximum number of objective calls (cache hits are free).
    pub max_evaluations: usize,
    /// Maximum wall time in seconds: no new evaluation is started once it has elapsed (the first
    /// evaluation is always made, and a running evaluation is never interrupted).
    pub max_wall_seconds: Option<f64>,
}

/// What to tune and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneProblem {
    /// One or two variables.
    pub variables: Vec<Variable>,
    pub budget: Budget,
    /// Points of the 1-D coarse scan, endpoints included (at least 2; ignored in 2-D).
    pub scan_points: usize,
    /// Tolerance on x, as a fraction of each variable's range (in (0, 1)).
    pub x_tolerance: f64,
}

impl TuneProblem {
    /// A problem over the given variables with the default budget, scan and tolerance.
    pub fn new(variables: Vec<Variable>) -> Self {
        let max_evaluations = if variables.len() >= 2 {
            DEFAULT_MAX_EVALUATIONS_2D
        } else {
            DEFAULT_MAX_EVALUATIONS_1D
        };
        TuneProblem {
            variables,
            budget: Budget {
                max_evaluations,
                max_wall_seconds: None,
            },
            scan_points: DEFAULT_SCAN_POINTS,
            x_tolerance: DEFAULT_X_TOLERANCE,
        }
    }

    /// One variable with the defaults.
    pub fn one(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Self::new(vec![Variable::new(name, lower, upper)])
    }

    /// Two variables with the defaults.
    pub fn two(first: Variable, second: Variable) -> Self {
        Self::new(vec![first, second])
    }

    pub fn with_max_evaluations(mut self, n: usize) -> Self {
        self.budget.max_evaluations = n;
        self
    }

    pub fn with_max_wall_seconds(mut self, seconds: f64) -> Self {
        self.budget.max_wall_seconds = Some(seconds);
        self
    }

    pub fn with_scan_points(mut self, n: usize) -> Self {
        self.scan_points = n;
        self
    }

    pub fn with_x_tolerance(mut self, fraction_of_range: f64) -> Self {
        self.x_tolerance = fraction_of_range;
        self
    }

    /// Check the problem; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.variables.len();
        if !(1..=2).contains(&n) {
            return Err(format!("the tuner takes one or two variables, got {n}"));
        }
        for v in &self.variables {
            if !v.lower.is_finite() || !v.upper.is_finite() || v.lower >= v.upper {
                return Err(format!(
                    "variable {}: bounds must be finite with lower < upper (got [{}, {}])",
                    v.name, v.lower, v.upper
                ));
            }
        }
        if self.budget.max_evaluations == 0 {
            return Err("the budget must allow at least one evaluation".into());
        }
        if let Some(t) = self.budget.max_wall_seconds {
            if t.is_nan() || t < 0.0 {
                return Err(format!("max wall time must be >= 0 s (got {t})"));
            }
        }
        if n == 1 && self.scan_points < 2 {
            return Err(format!(
                "the coarse scan needs at least 2 points (got {})",
                self.scan_points
            ));
        }
        if !(self.x_tolerance > 0.0 && self.x_tolerance < 1.0) {
            return Err(format!(
                "the x tolerance is a fraction of the range in (0, 1) (got {})",
                self.x_tolerance
            ));
        }
        Ok(())
    }
}

/// Maximise `objective` over the box of `problem`.
///
/// `objective(x)` gets one entry per variable, in the variables' units and always inside the
/// bounds, and returns `(value, standard error of value)`.
pub fn maximize<F, E>(problem: &TuneProblem, objective: F) -> Result<TuneResult, TuneError<E>>
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    problem.validate().map_err(TuneError::InvalidProblem)?;
    let tracker = Tracker::new(problem, objective);
    let outcome = if problem.variables.len() == 1 {
        run_1d(&tracker)
    } else {
        run_2d(&tracker)
    };
    tracker.finish(outcome)
}
