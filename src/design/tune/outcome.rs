//! What a tuning leaves: the best evaluation, the interval within the noise, why it stopped,
//! and the errors that end it.

use serde::{Deserialize, Serialize};

use super::{Evaluation, Variable, NOISE_SIGMAS};
use crate::format::sig;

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
pub(super) fn xs(x: &[f64]) -> String {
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

/// Outcome of [`maximize`](super::maximize).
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

// ---------------------------------------------------------------------------------------------
// The interval of x within the noise of the best.

/// Along variable `d`: the x whose objective is within the noise of the best. A point is within
/// it when `f_best − f_i ≤ NOISE_SIGMAS sqrt(σ_best² + σ_i²)`; the interval runs from the outermost such
/// point (on a line through the best, in 2-D: all points count) towards the nearest point
/// beyond the noise, to where the straight line between them falls one combined error below
/// the best by that much, or to the bound when no point beyond the noise lies that way.
pub(super) fn noise_interval(
    evals: &[Evaluation],
    best: &Evaluation,
    d: usize,
    var: &Variable,
) -> (f64, f64) {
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
