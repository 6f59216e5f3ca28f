//! 1-D: a coarse scan over the bounds, then refinement above the noise.

use super::outcome::StopReason;
use super::tracker::{iteration_cap, Outcome, Tracker};
use super::{Stage, NOISE_SIGMAS};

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

pub(super) fn run_1d<F, E>(tracker: &Tracker<'_, F, E>) -> Outcome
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
