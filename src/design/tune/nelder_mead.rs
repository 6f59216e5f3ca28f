//! 2-D: argmin's Nelder–Mead in the unit square, clamped and penalised.

use argmin::core::{
    CostFunction, Error as ArgminError, Executor, IterState, Problem, Solver, State,
    TerminationReason, TerminationStatus, KV,
};
use argmin::solver::neldermead::NelderMead;

use super::outcome::StopReason;
use super::tracker::{iteration_cap, Outcome, Tracker};
use super::Stage;

fn halted_error() -> ArgminError {
    ArgminError::msg("tuning halted (budget or objective failure)")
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

pub(super) fn run_2d<F, E>(tracker: &Tracker<'_, F, E>) -> Outcome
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
