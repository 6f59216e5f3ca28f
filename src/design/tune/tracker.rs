//! Evaluation bookkeeping shared by both searches: the objective, its log, cache and budget,
//! and the result they make ([`Tracker::finish`]).

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::time::Instant;

use super::outcome::{noise_interval, xs, AtBound, BoundSide, StopReason, TuneError, TuneResult};
use super::{Evaluation, Stage, TuneProblem, NOISE_SIGMAS};
use crate::format::sig;

/// Why no further evaluation may be made.
pub(super) enum Halt<E> {
    Budget(StopReason),
    Objective(E),
    NonFinite {
        x: Vec<f64>,
        value: f64,
        stderr: f64,
    },
}

/// What an optimizer run ended with, when it did not halt.
pub(super) enum Outcome {
    /// Ended normally (stop reason, extra notes).
    Done(StopReason, Vec<String>),
    /// The tracker halted (budget or objective failure); see `Tracker::halt`.
    Halted,
    /// argmin failed for a reason of its own.
    SolverFailed(String),
}

/// The objective plus its log, cache and budget. Optimizers see it through shared references, so
/// everything mutable sits in cells.
pub(super) struct Tracker<'p, F, E> {
    pub(super) problem: &'p TuneProblem,
    pub(super) objective: RefCell<F>,
    pub(super) evaluations: RefCell<Vec<Evaluation>>,
    pub(super) cache: RefCell<HashMap<Vec<u64>, usize>>,
    pub(super) cache_hits: Cell<usize>,
    pub(super) halt: RefCell<Option<Halt<E>>>,
    pub(super) stage: Cell<Stage>,
    pub(super) started: Instant,
    /// Unit-box points requested (cache hits included), for the Nelder-Mead x-convergence test.
    pub(super) trials: RefCell<Vec<Vec<f64>>>,
    /// Why the next evaluation is made, and how far above the noise.
    pub(super) reason: RefCell<(String, Option<f64>)>,
}

impl<'p, F, E> Tracker<'p, F, E>
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    pub(super) fn new(problem: &'p TuneProblem, objective: F) -> Self {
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

    pub(super) fn halted(&self) -> bool {
        self.halt.borrow().is_some()
    }

    pub(super) fn set_halt(&self, h: Halt<E>) {
        *self.halt.borrow_mut() = Some(h);
    }

    /// Evaluate at the unit-box point `u` (clamped onto the box first). `None`: halted.
    pub(super) fn evaluate_unit(&self, u: &[f64]) -> Option<(f64, f64)> {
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
    pub(super) fn recent_spread(&self, window: usize) -> f64 {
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
    pub(super) fn final_check(&self, u: &[f64]) {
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
}

impl<'p, F, E> Tracker<'p, F, E>
where
    F: FnMut(&[f64]) -> Result<(f64, f64), E>,
{
    pub(super) fn finish(self, outcome: Outcome) -> Result<TuneResult, TuneError<E>> {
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

pub(super) fn clamp_unit(u: f64) -> f64 {
    if u.is_nan() {
        0.5
    } else {
        u.clamp(0.0, 1.0)
    }
}

/// Upper bound on optimizer iterations, a safety net against spinning on cached points.
pub(super) fn iteration_cap(problem: &TuneProblem) -> u64 {
    4 * problem.budget.max_evaluations as u64 + 20
}
