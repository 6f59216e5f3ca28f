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

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::time::Instant;

use argmin::core::{
    CostFunction, Error as ArgminError, Executor, IterState, Problem, Solver, State,
    TerminationReason, TerminationStatus, KV,
};
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

use crate::format::sig;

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

/// Why the tuning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// The optimizer met the x tolerance.
    Converged,
    /// The evaluation budget ran out first.
    BudgetEvaluations,
    /// The wall-time budget ran out first.
    BudgetTime,
}

/// A point of the tuner in words: `0.553`, or `(0.553, 0.12)` in 2-D.
fn xs(x: &[f64]) -> String {
    let v: Vec<String> = x.iter().map(|v| sig(*v, 4)).collect();
    if v.len() == 1 {
        v[0].clone()
    } else {
        format!("({})", v.join(", "))
    }
}

impl StopReason {
    /// Why the tuning stopped, in words, naming the setting a user would change (the report
    /// shows this, never the variant's name).
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Converged => "converged (the optimizer met its x tolerance)",
            StopReason::BudgetEvaluations => {
                "the evaluation budget (tune.max_simulations) ran out before convergence"
            }
            StopReason::BudgetTime => {
                "the wall-time budget (tune.max_wall_time) ran out before convergence"
            }
        }
    }
}

/// Which bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoundSide {
    Lower,
    Upper,
}

/// The best point lies within the x tolerance of a bound of this variable.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AtBound {
    pub variable: String,
    pub side: BoundSide,
}

/// Outcome of [`maximize`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneResult {
    /// The evaluation with the highest value.
    pub best: Evaluation,
    /// Every objective call, in order.
    pub evaluations: Vec<Evaluation>,
    pub stopped: StopReason,
    /// Variables whose best value is within the x tolerance of a bound (empty: interior optimum).
    pub at_bound: Vec<AtBound>,
    /// Points the optimizer asked for again and that were answered from the cache.
    pub cache_hits: usize,
    /// Human-readable remarks (optimum at a bound, optimum flat within the noise, budget, ...).
    pub notes: Vec<String>,
    /// Per variable, `[lo, hi]`: the x whose objective is within the noise of the best.
    pub interval: Vec<(f64, f64)>,
    /// The noise the interval is judged with: the best evaluation's error.
    pub noise: f64,
}

impl TuneResult {
    /// Whether the best point is at a bound of any variable.
    pub fn is_at_bound(&self) -> bool {
        !self.at_bound.is_empty()
    }
}

/// Why tuning failed. Running out of budget is not a failure.
#[derive(Debug, thiserror::Error)]
pub enum TuneError<E> {
    #[error("invalid tuning problem: {0}")]
    InvalidProblem(String),
    /// The objective returned an error; tuning stopped at once.
    #[error("objective failed: {0}")]
    Objective(#[source] E),
    #[error(
        "objective returned a non-finite result (value {value}, stderr {stderr}) at x = {x:?}"
    )]
    NonFinite {
        x: Vec<f64>,
        value: f64,
        stderr: f64,
    },
    /// argmin reported an error of its own.
    #[error("optimizer failed: {0}")]
    Solver(String),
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

// ---------------------------------------------------------------------------------------------
// Evaluation bookkeeping shared by both optimizers.

/// Why no further evaluation may be made.
enum Halt<E> {
    Budget(StopReason),
    Objective(E),
    NonFinite {
        x: Vec<f64>,
        value: f64,
        stderr: f64,
    },
}

/// What an optimizer run ended with, when it did not halt.
enum Outcome {
    /// Ended normally (stop reason, extra notes).
    Done(StopReason, Vec<String>),
    /// The tracker halted (budget or objective failure); see `Tracker::halt`.
    Halted,
    /// argmin failed for a reason of its own.
    SolverFailed(String),
}

/// The objective plus its log, cache and budget. Optimizers see it through shared references, so
/// everything mutable sits in cells.
struct Tracker<'p, F, E> {
    problem: &'p TuneProblem,
    objective: RefCell<F>,
    evaluations: RefCell<Vec<Evaluation>>,
    cache: RefCell<HashMap<Vec<u64>, usize>>,
    cache_hits: Cell<usize>,
    halt: RefCell<Option<Halt<E>>>,
    stage: Cell<Stage>,
    started: Instant,
    /// Unit-box points requested (cache hits included), for the Nelder-Mead x-convergence test.
    trials: RefCell<Vec<Vec<f64>>>,
    /// Why the next evaluation is made, and how far above the noise.
    reason: RefCell<(String, Option<f64>)>,
}

impl<'p, F, E> Tracker<'p, F, E>
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    fn new(problem: &'p TuneProblem, objective: F) -> Self {
        Tracker {
            problem,
            objective: RefCell::new(objective),
            evaluations: RefCell::new(Vec::new()),
            cache: RefCell::new(HashMap::new()),
            cache_hits: Cell::new(0),
            halt: RefCell::new(None),
            stage: Cell::new(Stage::Scan),
            started: Instant::now(),
            trials: RefCell::new(Vec::new()),
            reason: RefCell::new(("scan".into(), None)),
        }
    }

    fn halted(&self) -> bool {
        self.halt.borrow().is_some()
    }

    fn set_halt(&self, h: Halt<E>) {
        *self.halt.borrow_mut() = Some(h);
    }

    /// Evaluate at the unit-box point `u` (clamped onto the box first). `None`: halted.
    fn evaluate_unit(&self, u: &[f64]) -> Option<(f64, f64)> {
        if self.halted() {
            return None;
        }
        let uc: Vec<f64> = u.iter().map(|&v| clamp_unit(v)).collect();
        let x: Vec<f64> = self
            .problem
            .variables
            .iter()
            .zip(&uc)
            .map(|(var, &ui)| var.at_unit(ui))
            .collect();
        self.trials.borrow_mut().push(uc);

        // `+ 0.0` maps -0.0 onto 0.0 so both share a cache entry.
        let key: Vec<u64> = x.iter().map(|v| (v + 0.0).to_bits()).collect();
        if let Some(&i) = self.cache.borrow().get(&key) {
            self.cache_hits.set(self.cache_hits.get() + 1);
            let e = &self.evaluations.borrow()[i];
            return Some((e.value, e.stderr));
        }

        let n = self.evaluations.borrow().len();
        if n >= self.problem.budget.max_evaluations {
            self.set_halt(Halt::Budget(StopReason::BudgetEvaluations));
            return None;
        }
        if let Some(limit) = self.problem.budget.max_wall_seconds {
            if n > 0 && self.started.elapsed().as_secs_f64() >= limit {
                self.set_halt(Halt::Budget(StopReason::BudgetTime));
                return None;
            }
        }

        let t0 = Instant::now();
        let result = (self.objective.borrow_mut())(&x);
        let wall_seconds = t0.elapsed().as_secs_f64();
        let (value, stderr) = match result {
            Ok(r) => r,
            Err(e) => {
                self.set_halt(Halt::Objective(e));
                return None;
            }
        };
        let failed = value == f64::NEG_INFINITY;
        if !(value.is_finite() || failed) || stderr.is_nan() || stderr.is_infinite() {
            self.set_halt(Halt::NonFinite { x, value, stderr });
            return None;
        }
        let stderr = if failed { 0.0 } else { stderr.abs() };
        let (reason, above_noise) = self.reason.borrow().clone();
        self.evaluations.borrow_mut().push(Evaluation {
            x,
            value,
            stderr,
            wall_seconds,
            index: n,
            stage: self.stage.get(),
            reason,
            above_noise,
            failed,
        });
        self.cache.borrow_mut().insert(key, n);
        Some((value, stderr))
    }

    /// Largest per-coordinate spread of the last `window` requested points (infinite if fewer).
    fn recent_spread(&self, window: usize) -> f64 {
        let trials = self.trials.borrow();
        if trials.len() < window || window == 0 {
            return f64::INFINITY;
        }
        let tail = &trials[trials.len() - window..];
        (0..tail[0].len())
            .map(|d| {
                let (lo, hi) = tail
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        (lo.min(p[d]), hi.max(p[d]))
                    });
                hi - lo
            })
            .fold(0.0, f64::max)
    }

    /// After the optimizer: evaluate its reported optimum if it is new and budget remains.
    fn final_check(&self, u: &[f64]) {
        if self.halted() {
            return;
        }
        self.stage.set(Stage::Final);
        let hits = self.cache_hits.get();
        let before = self.trials.borrow().len();
        let _ = self.evaluate_unit(u);
        // The final look-up is bookkeeping, not an optimizer request: do not count it.
        self.cache_hits.set(hits);
        self.trials.borrow_mut().truncate(before);
        // A budget halt here only means the point was not evaluated; the run had ended already.
        let budget_halt = matches!(*self.halt.borrow(), Some(Halt::Budget(_)));
        if budget_halt {
            *self.halt.borrow_mut() = None;
        }
    }

    fn finish(self, outcome: Outcome) -> Result<TuneResult, TuneError<E>> {
        let (stopped, mut notes) = match (outcome, self.halt.into_inner()) {
            (_, Some(Halt::Objective(e))) => return Err(TuneError::Objective(e)),
            (_, Some(Halt::NonFinite { x, value, stderr })) => {
                return Err(TuneError::NonFinite { x, value, stderr })
            }
            (_, Some(Halt::Budget(reason))) => (reason, Vec::new()),
            (Outcome::SolverFailed(msg), None) => return Err(TuneError::Solver(msg)),
            (Outcome::Done(reason, notes), None) => (reason, notes),
            (Outcome::Halted, None) => {
                return Err(TuneError::Solver(
                    "optimizer stopped without a reason (internal error)".into(),
                ))
            }
        };
        let evaluations = self.evaluations.into_inner();
        let problem = self.problem;
        // The best of the evaluations that did not fail.
        let best = evaluations
            .iter()
            .filter(|e| !e.failed)
            .fold(None::<&Evaluation>, |acc, e| match acc {
                Some(b) if b.value >= e.value => Some(b),
                _ => Some(e),
            })
            .cloned()
            .ok_or_else(|| {
                TuneError::Solver(format!(
                    "no evaluation succeeded ({} made, all failed)",
                    evaluations.len()
                ))
            })?;
        let failed = evaluations.iter().filter(|e| e.failed).count();
        if failed > 0 {
            notes.push(format!(
                "{failed} of {} evaluations failed (logged and penalised; the tuning went on)",
                evaluations.len()
            ));
        }

        match stopped {
            StopReason::BudgetEvaluations => notes.push(format!(
                "stopped by the evaluation budget ({} evaluations) before converging; \
                 the best point so far is reported",
                problem.budget.max_evaluations
            )),
            StopReason::BudgetTime => notes.push(format!(
                "stopped by the wall-time budget ({} s) after {} evaluations before converging; \
                 the best point so far is reported",
                problem.budget.max_wall_seconds.unwrap_or(0.0),
                evaluations.len()
            )),
            StopReason::Converged => {}
        }

        let mut at_bound = Vec::new();
        for (var, &x) in problem.variables.iter().zip(&best.x) {
            let tol = problem.x_tolerance * var.range();
            let side = if x - var.lower <= tol {
                Some(BoundSide::Lower)
            } else if var.upper - x <= tol {
                Some(BoundSide::Upper)
            } else {
                None
            };
            if let Some(side) = side {
                let which = match side {
                    BoundSide::Lower => "lower",
                    BoundSide::Upper => "upper",
                };
                notes.push(format!(
                    "optimum at the {which} bound of {}: widen the bounds",
                    var.name
                ));
                at_bound.push(AtBound {
                    variable: var.name.clone(),
                    side,
                });
            }
        }

        if let Some(runner_up) = evaluations
            .iter()
            .filter(|e| e.index != best.index && !e.failed)
            .fold(None::<&Evaluation>, |acc, e| match acc {
                Some(b) if b.value >= e.value => Some(b),
                _ => Some(e),
            })
        {
            let gap = best.value - runner_up.value;
            let err = NOISE_SIGMAS * (best.stderr.powi(2) + runner_up.stderr.powi(2)).sqrt();
            if err > 0.0 && gap <= err {
                notes.push(format!(
                    "the top two evaluations (x = {}: {} ± {}; x = {}: {} ± {}) agree within \
                     the noise ({NOISE_SIGMAS} combined errors): the optimum is flat to within the noise",
                    xs(&best.x),
                    sig(best.value, 4),
                    sig(best.stderr, 2),
                    xs(&runner_up.x),
                    sig(runner_up.value, 4),
                    sig(runner_up.stderr, 2)
                ));
            }
        }

        let interval = problem
            .variables
            .iter()
            .enumerate()
            .map(|(d, var)| noise_interval(&evaluations, &best, d, var))
            .collect();
        Ok(TuneResult {
            noise: best.stderr,
            best,
            evaluations,
            stopped,
            at_bound,
            cache_hits: self.cache_hits.get(),
            notes,
            interval,
        })
    }
}

fn clamp_unit(u: f64) -> f64 {
    if u.is_nan() {
        0.5
    } else {
        u.clamp(0.0, 1.0)
    }
}

fn halted_error() -> ArgminError {
    ArgminError::msg("tuning halted (budget or objective failure)")
}

/// Upper bound on optimizer iterations, a safety net against spinning on cached points.
fn iteration_cap(problem: &TuneProblem) -> u64 {
    4 * problem.budget.max_evaluations as u64 + 20
}

/// Map an argmin termination reason onto ours.
fn map_termination(status: &TerminationStatus, cap: u64) -> (StopReason, Vec<String>) {
    match status {
        TerminationStatus::Terminated(TerminationReason::MaxItersReached) => (
            StopReason::Converged,
            vec![format!(
                "the optimizer reached its iteration cap ({cap}) while revisiting cached points"
            )],
        ),
        TerminationStatus::Terminated(TerminationReason::SolverExit(msg)) => (
            StopReason::Converged,
            vec![format!("optimizer exit: {msg}")],
        ),
        _ => (StopReason::Converged, Vec::new()),
    }
}

// ---------------------------------------------------------------------------------------------
// The interval of x within the noise of the best.

/// Along variable `d`: the x whose objective is within the noise of the best. A point is within
/// it when `f_best − f_i ≤ NOISE_SIGMAS sqrt(σ_best² + σ_i²)`; the interval runs from the outermost such
/// point (on a line through the best, in 2-D: all points count) towards the nearest point
/// beyond the noise, to where the straight line between them falls one combined error below
/// the best by that much, or to the bound when no point beyond the noise lies that way.
fn noise_interval(evals: &[Evaluation], best: &Evaluation, d: usize, var: &Variable) -> (f64, f64) {
    let within = |e: &Evaluation| {
        !e.failed
            && best.value - e.value
                <= NOISE_SIGMAS * (best.stderr.powi(2) + e.stderr.powi(2)).sqrt()
    };
    let inside: Vec<&Evaluation> = evals.iter().filter(|e| within(e)).collect();
    let lo_in = inside.iter().map(|e| e.x[d]).fold(best.x[d], f64::min);
    let hi_in = inside.iter().map(|e| e.x[d]).fold(best.x[d], f64::max);
    // The nearest point beyond the noise on each side, and the crossing towards it.
    let crossing = |edge: f64, beyond: Option<&Evaluation>, bound: f64| -> f64 {
        let Some(o) = beyond else { return bound };
        if o.failed {
            return 0.5 * (edge + o.x[d]);
        }
        let e_edge = inside
            .iter()
            .find(|e| e.x[d] == edge)
            .copied()
            .unwrap_or(best);
        let level = best.value - NOISE_SIGMAS * (best.stderr.powi(2) + o.stderr.powi(2)).sqrt();
        let (f0, f1) = (e_edge.value, o.value);
        if f0 - f1 <= 0.0 {
            return edge;
        }
        let t = ((f0 - level) / (f0 - f1)).clamp(0.0, 1.0);
        edge + t * (o.x[d] - edge)
    };
    let below = evals
        .iter()
        .filter(|e| !within(e) && e.x[d] < lo_in)
        .max_by(|a, b| a.x[d].total_cmp(&b.x[d]));
    let above = evals
        .iter()
        .filter(|e| !within(e) && e.x[d] > hi_in)
        .min_by(|a, b| a.x[d].total_cmp(&b.x[d]));
    (
        crossing(lo_in, below, var.lower),
        crossing(hi_in, above, var.upper),
    )
}

// ---------------------------------------------------------------------------------------------
// 1-D: coarse scan, then refinement above the noise.

/// An evaluated point on the unit interval: `(u, value, stderr)`; failed points have value −∞.
type Pt = (f64, f64, f64);

/// The next point of the 1-D refinement and why, or `None` when nothing above the noise is
/// left to resolve. `pts` sorted by `u`; `tol` the x tolerance on the unit interval.
fn propose_1d(pts: &[Pt], tol: f64) -> Option<(f64, String, f64)> {
    let b = pts
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1.is_finite())
        .max_by(|a, c| a.1 .1.total_cmp(&c.1 .1))?
        .0;
    let (ub, fb, sb) = pts[b];
    let far = |u: f64| pts.iter().all(|p| (p.0 - u).abs() >= tol);
    // (a) The vertex of the parabola through the best and its two neighbours.
    if b > 0 && b + 1 < pts.len() && pts[b - 1].1.is_finite() && pts[b + 1].1.is_finite() {
        let (u0, f0, _) = pts[b - 1];
        let (u2, f2, _) = pts[b + 1];
        let s01 = (fb - f0) / (ub - u0);
        let s12 = (f2 - fb) / (u2 - ub);
        let curvature = 2.0 * (s12 - s01) / (u2 - u0);
        if curvature < 0.0 {
            // f(u) = fb + s (u − ub) + ½ c (u − ub)², with s the slope at ub.
            let slope = s01 + 0.5 * curvature * (ub - u0);
            let du = -slope / curvature;
            let uv = (ub + du).clamp(u0, u2);
            let gain = slope * (uv - ub) + 0.5 * curvature * (uv - ub).powi(2);
            let ratio = if sb > 0.0 { gain / sb } else { f64::INFINITY };
            if gain > 0.0 && ratio > 1.0 && far(uv) {
                return Some((
                    uv,
                    format!("vertex of the parabola through the best and its neighbours: predicted gain {gain:.3e} over the best's error {sb:.3e}"),
                    ratio,
                ));
            }
        }
    }
    // (b) The widest gap beside the best whose ends differ beyond the noise.
    let mut pick: Option<(f64, f64, String, f64)> = None;
    for j in [b.checked_sub(1), Some(b + 1)].into_iter().flatten() {
        let Some(&(uj, fj, sj)) = pts.get(j) else {
            continue;
        };
        let sigma = (sb * sb + sj * sj).sqrt();
        let diff = fb - fj;
        let ratio = if sigma > 0.0 {
            diff / (NOISE_SIGMAS * sigma)
        } else {
            f64::INFINITY
        };
        let gap = (uj - ub).abs();
        let mid = 0.5 * (uj + ub);
        if ratio > 1.0 && gap >= 2.0 * tol && far(mid) && pick.as_ref().is_none_or(|p| gap > p.0) {
            let why = if fj.is_finite() {
                format!("the best and its neighbour differ by {diff:.3e}, beyond the noise ({NOISE_SIGMAS} × {sigma:.3e}): the edge of the optimum lies between")
            } else {
                "the neighbour of the best failed: where it starts lies between".to_string()
            };
            pick = Some((gap, mid, why, ratio));
        }
    }
    pick.map(|(_, u, why, r)| (u, why, r))
}

fn run_1d<F, E>(tracker: &Tracker<'_, F, E>) -> Outcome
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    let problem = tracker.problem;
    let n = problem.scan_points;
    let grid: Vec<f64> = (0..n)
        .map(|i| {
            if i + 1 == n {
                1.0
            } else {
                i as f64 / (n - 1) as f64
            }
        })
        .collect();

    tracker.stage.set(Stage::Scan);
    *tracker.reason.borrow_mut() = ("scan".into(), None);
    for &u in &grid {
        if tracker.evaluate_unit(&[u]).is_none() {
            return Outcome::Halted;
        }
    }

    tracker.stage.set(Stage::Optimizer);
    let var = &problem.variables[0];
    for _ in 0..iteration_cap(problem) {
        let mut pts: Vec<Pt> = tracker
            .evaluations
            .borrow()
            .iter()
            .map(|e| ((e.x[0] - var.lower) / var.range(), e.value, e.stderr))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        match propose_1d(&pts, problem.x_tolerance) {
            None => {
                return Outcome::Done(
                    StopReason::Converged,
                    vec!["refined until nothing beside the best was left to resolve: the remaining differences lie within their errors, or the gaps within the x tolerance".into()],
                )
            }
            Some((u, why, ratio)) => {
                *tracker.reason.borrow_mut() = (why, Some(ratio));
                if tracker.evaluate_unit(&[u]).is_none() {
                    return Outcome::Halted;
                }
            }
        }
    }
    Outcome::Done(
        StopReason::Converged,
        vec![format!(
            "the refinement reached its iteration cap ({})",
            iteration_cap(problem)
        )],
    )
}

// ---------------------------------------------------------------------------------------------
// 2-D: Nelder-Mead in the unit square, clamped and penalised.

/// `-objective` on the unit square plus a penalty for leaving it, for NelderMead.
struct Plane<'t, 'p, F, E> {
    tracker: &'t Tracker<'p, F, E>,
    /// Penalty per unit of distance outside the square (same units as the objective).
    penalty: f64,
}

impl<F, E> CostFunction for Plane<'_, '_, F, E>
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        let outside = u
            .iter()
            .map(|&v| {
                if v.is_nan() {
                    1.0
                } else {
                    (v - v.clamp(0.0, 1.0)).powi(2)
                }
            })
            .sum::<f64>()
            .sqrt();
        self.tracker
            .evaluate_unit(u)
            .map(|(v, _)| {
                // A failed point (−∞) is worse than anything the search will see.
                let v = if v.is_finite() {
                    v
                } else {
                    -1e3 * self.penalty
                };
                -v + self.penalty * outside
            })
            .ok_or_else(halted_error)
    }
}

type NmState = IterState<Vec<f64>, (), (), (), (), f64>;

/// argmin's NelderMead with an added stop on the spread of its recent trial points.
struct BoxedNelderMead {
    inner: NelderMead<Vec<f64>, f64>,
    /// Number of recent trial points looked at.
    window: usize,
    /// Spread (unit-box coordinates) under which the search counts as converged.
    tolerance: f64,
}

impl<'t, 'p, F, E> Solver<Plane<'t, 'p, F, E>, NmState> for BoxedNelderMead
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    fn name(&self) -> &str {
        "Nelder-Mead in the unit box"
    }

    fn init(
        &mut self,
        problem: &mut Problem<Plane<'t, 'p, F, E>>,
        state: NmState,
    ) -> Result<(NmState, Option<KV>), ArgminError> {
        Solver::<Plane<'t, 'p, F, E>, NmState>::init(&mut self.inner, problem, state)
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<Plane<'t, 'p, F, E>>,
        state: NmState,
    ) -> Result<(NmState, Option<KV>), ArgminError> {
        let (state, kv) =
            Solver::<Plane<'t, 'p, F, E>, NmState>::next_iter(&mut self.inner, problem, state)?;
        let converged = problem
            .problem
            .as_ref()
            .is_some_and(|p| p.tracker.recent_spread(self.window) <= self.tolerance);
        if converged {
            Ok((state.terminate_with(TerminationReason::SolverConverged), kv))
        } else {
            Ok((state, kv))
        }
    }

    fn terminate(&mut self, state: &NmState) -> TerminationStatus {
        Solver::<Plane<'t, 'p, F, E>, NmState>::terminate(&mut self.inner, state)
    }
}

/// Initial simplex in the unit square: a large, well-shaped triangle inside the box.
const SIMPLEX: [[f64; 2]; 3] = [[0.2, 0.2], [0.8, 0.3], [0.3, 0.8]];

fn run_2d<F, E>(tracker: &Tracker<'_, F, E>) -> Outcome
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    let problem = tracker.problem;

    // Evaluate the simplex here rather than in NelderMead's init, which cannot report a failed
    // cost (it unwraps); NelderMead then finds these points in the cache.
    tracker.stage.set(Stage::Scan);
    let mut values = Vec::with_capacity(SIMPLEX.len());
    *tracker.reason.borrow_mut() = ("initial simplex".into(), None);
    for p in SIMPLEX {
        match tracker.evaluate_unit(&p) {
            Some((v, _)) if v.is_finite() => values.push(v),
            Some(_) => {}
            None => return Outcome::Halted,
        }
    }
    let max_abs = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let scale = max_abs.max(hi - lo);
    let penalty = if scale > 0.0 { scale } else { 1.0 };

    tracker.stage.set(Stage::Optimizer);
    *tracker.reason.borrow_mut() = ("Nelder–Mead step".into(), None);
    let solver = BoxedNelderMead {
        inner: NelderMead::new(SIMPLEX.iter().map(|p| p.to_vec()).collect()),
        window: 2 * (SIMPLEX.len()),
        tolerance: problem.x_tolerance,
    };
    let cap = iteration_cap(problem);
    let run = Executor::new(Plane { tracker, penalty }, solver)
        .configure(|s| s.max_iters(cap))
        .run();
    match run {
        Ok(res) => {
            let (reason, notes) = map_termination(&res.state.termination_status, cap);
            if let Some(u) = res.state.best_param.as_ref() {
                tracker.final_check(u);
            }
            if tracker.halted() {
                Outcome::Halted
            } else {
                Outcome::Done(reason, notes)
            }
        }
        Err(_) if tracker.halted() => Outcome::Halted,
        Err(e) => Outcome::SolverFailed(e.to_string()),
    }
}
