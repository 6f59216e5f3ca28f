//! Tests of the tuner on stand-in objectives (no simulation involved).

use std::collections::HashSet;

use granular_damper::design::tune::{
    maximize, BoundSide, Stage, StopReason, TuneError, TuneProblem, TuneResult, Variable,
};

type Never = std::convert::Infallible;

fn fill_problem() -> TuneProblem {
    TuneProblem::one("fill_fraction", 0.1, 0.9)
}

fn box_problem() -> TuneProblem {
    TuneProblem::two(
        Variable::new("fill_fraction", 0.1, 0.9),
        Variable::new("box_length", 0.05, 0.3),
    )
}

fn assert_inside(problem: &TuneProblem, xs: &[Vec<f64>]) {
    assert!(!xs.is_empty());
    for x in xs {
        assert_eq!(x.len(), problem.variables.len());
        for (v, &xi) in problem.variables.iter().zip(x) {
            assert!(
                xi >= v.lower && xi <= v.upper,
                "{} = {xi} outside [{}, {}]",
                v.name,
                v.lower,
                v.upper
            );
        }
    }
}

fn assert_log_consistent(r: &TuneResult) {
    for (i, e) in r.evaluations.iter().enumerate() {
        assert_eq!(e.index, i);
        assert!(e.wall_seconds >= 0.0);
    }
    let top = r
        .evaluations
        .iter()
        .map(|e| e.value)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(r.best.value, top, "best must be the highest evaluation");
    assert_eq!(r.evaluations[r.best.index], r.best);
}

/// Deterministic pseudo-noise in [-1, 1] from the bits of x (splitmix64 finaliser).
fn hash_noise(x: &[f64]) -> f64 {
    let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
    for v in x {
        h ^= v.to_bits();
        h = h.wrapping_add(0x9E37_79B9_7F4A_7C15);
        h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        h ^= h >> 31;
    }
    (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

#[test]
fn parabola_1d_interior_maximum() {
    let p = fill_problem();
    let r = maximize(&p, |x: &[f64]| {
        Ok::<_, Never>((1.0 - (x[0] - 0.37).powi(2), 0.0))
    })
    .unwrap();
    let tol = p.x_tolerance * 0.8;
    assert!(
        (r.best.x[0] - 0.37).abs() <= tol,
        "best x = {} (tol {tol})",
        r.best.x[0]
    );
    assert_eq!(r.stopped, StopReason::Converged);
    assert!(r.evaluations.len() <= p.budget.max_evaluations);
    assert!(!r.is_at_bound(), "notes: {:?}", r.notes);
    // Deterministic objective: no "flat within the noise" note.
    assert!(
        r.notes.iter().all(|n| !n.contains("noise")),
        "{:?}",
        r.notes
    );
    // The scan comes first: 5 evenly spaced points with the endpoints.
    let scan: Vec<f64> = r
        .evaluations
        .iter()
        .filter(|e| e.stage == Stage::Scan)
        .map(|e| e.x[0])
        .collect();
    assert_eq!(scan.len(), 5);
    assert_eq!(scan[0], 0.1);
    assert_eq!(scan[4], 0.9);
    assert!(r.evaluations[..5].iter().all(|e| e.stage == Stage::Scan));
    assert!(r.evaluations[5..]
        .iter()
        .any(|e| e.stage == Stage::Optimizer));
    assert_log_consistent(&r);
}

#[test]
fn maximum_at_upper_bound_is_flagged() {
    let p = fill_problem();
    let r = maximize(&p, |x: &[f64]| Ok::<_, Never>((x[0] * x[0], 0.0))).unwrap();
    assert!((0.9 - r.best.x[0]) <= p.x_tolerance * 0.8);
    assert!(r.is_at_bound());
    assert_eq!(r.at_bound.len(), 1);
    assert_eq!(r.at_bound[0].variable, "fill_fraction");
    assert_eq!(r.at_bound[0].side, BoundSide::Upper);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("upper bound of fill_fraction") && n.contains("widen")),
        "{:?}",
        r.notes
    );
    assert_log_consistent(&r);
}

#[test]
fn maximum_at_lower_bound_is_flagged() {
    let p = fill_problem();
    let r = maximize(&p, |x: &[f64]| Ok::<_, Never>((-(x[0] - 0.05).abs(), 0.0))).unwrap();
    assert!((r.best.x[0] - 0.1) <= p.x_tolerance * 0.8);
    assert_eq!(r.at_bound[0].side, BoundSide::Lower);
    assert!(r
        .notes
        .iter()
        .any(|n| n.contains("lower bound of fill_fraction")));
}

#[test]
fn never_evaluates_outside_the_bounds() {
    // 1-D: optima inside, at and beyond each bound.
    for target in [-0.5, 0.1, 0.37, 0.9, 2.0] {
        let p = fill_problem();
        let mut seen = Vec::new();
        let r = maximize(&p, |x: &[f64]| {
            seen.push(x.to_vec());
            Ok::<_, Never>((-(x[0] - target).powi(2), 0.0))
        })
        .unwrap();
        assert_inside(&p, &seen);
        assert_eq!(seen.len(), r.evaluations.len());
    }
    // 2-D: the optimum beyond a corner pulls Nelder-Mead out of the box.
    for (tx, ty) in [(0.3, 0.12), (1.5, 0.5), (-1.0, 0.0), (0.5, 0.4)] {
        let p = box_problem();
        let mut seen = Vec::new();
        let r = maximize(&p, |x: &[f64]| {
            seen.push(x.to_vec());
            let v = -((x[0] - tx) / 0.8).powi(2) - ((x[1] - ty) / 0.25).powi(2);
            Ok::<_, Never>((v, 0.0))
        })
        .unwrap();
        assert_inside(&p, &seen);
        assert_eq!(seen.len(), r.evaluations.len());
    }
}

#[test]
fn evaluation_budget_stops_with_best_so_far() {
    let p = fill_problem().with_max_evaluations(6);
    let mut calls = 0;
    let r = maximize(&p, |x: &[f64]| {
        calls += 1;
        Ok::<_, Never>((1.0 - (x[0] - 0.37).powi(2), 0.0))
    })
    .unwrap();
    assert_eq!(r.stopped, StopReason::BudgetEvaluations);
    assert_eq!(r.evaluations.len(), 6);
    assert_eq!(calls, 6);
    assert!(r.notes.iter().any(|n| n.contains("budget")));
    assert_log_consistent(&r);

    // Fewer evaluations than scan points: the scan itself is cut short.
    let p = fill_problem().with_max_evaluations(3);
    let r = maximize(&p, |x: &[f64]| Ok::<_, Never>((x[0], 0.0))).unwrap();
    assert_eq!(r.stopped, StopReason::BudgetEvaluations);
    assert_eq!(r.evaluations.len(), 3);
    assert_eq!(r.best.x[0], r.evaluations[2].x[0]);
}

#[test]
fn time_budget_stops_after_the_first_evaluation() {
    let p = box_problem().with_max_wall_seconds(0.0);
    let r = maximize(&p, |x: &[f64]| Ok::<_, Never>((x[0], 0.0))).unwrap();
    assert_eq!(r.stopped, StopReason::BudgetTime);
    assert_eq!(r.evaluations.len(), 1);
}

#[test]
fn quadratic_2d_maximum() {
    let p = box_problem();
    let r = maximize(&p, |x: &[f64]| {
        // A tilted bowl (correlated variables) in scaled coordinates.
        let a = (x[0] - 0.3) / 0.8;
        let b = (x[1] - 0.12) / 0.25;
        Ok::<_, Never>((2.0 - (a * a + b * b + 0.8 * a * b), 0.0))
    })
    .unwrap();
    assert!(
        (r.best.x[0] - 0.3).abs() <= 0.03 * 0.8,
        "fill {} ({} evals)",
        r.best.x[0],
        r.evaluations.len()
    );
    assert!(
        (r.best.x[1] - 0.12).abs() <= 0.03 * 0.25,
        "length {} ({} evals)",
        r.best.x[1],
        r.evaluations.len()
    );
    assert_eq!(r.stopped, StopReason::Converged, "notes {:?}", r.notes);
    assert!(r.evaluations.len() <= p.budget.max_evaluations);
    assert!(!r.is_at_bound());
    assert_eq!(
        r.evaluations
            .iter()
            .filter(|e| e.stage == Stage::Scan)
            .count(),
        3
    );
    assert_log_consistent(&r);
}

#[test]
fn noisy_objective_lands_in_the_noise_flat_region() {
    let sigma = 0.01;
    let truth = |x: f64| 1.0 - 4.0 * (x - 0.37).powi(2);
    let p = fill_problem();
    let r = maximize(&p, |x: &[f64]| {
        Ok::<_, Never>((truth(x[0]) + sigma * hash_noise(x), sigma))
    })
    .unwrap();
    // Best true value must be within 2 sigma (observed noise is at most sigma each way) of the
    // true maximum: 4 (x - 0.37)^2 <= 2 sigma, i.e. |x - 0.37| <= 0.0707.
    let half_width = (2.0 * sigma / 4.0_f64).sqrt();
    assert!(
        (r.best.x[0] - 0.37).abs() <= half_width,
        "best x = {}",
        r.best.x[0]
    );
    assert!(r.evaluations.len() <= p.budget.max_evaluations);
    assert!(!r.is_at_bound());
    assert_log_consistent(&r);
    // The top evaluations are closer than the noise here, and the note says so.
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("flat to within the noise")),
        "{:?}",
        r.notes
    );
}

#[test]
fn noisy_2d_objective_stays_near_the_optimum() {
    let sigma = 0.005;
    let p = box_problem();
    let r = maximize(&p, |x: &[f64]| {
        let a = (x[0] - 0.3) / 0.8;
        let b = (x[1] - 0.12) / 0.25;
        Ok::<_, Never>((1.0 - (a * a + b * b) + sigma * hash_noise(x), sigma))
    })
    .unwrap();
    // a^2 + b^2 <= 2 sigma around the optimum, in scaled coordinates.
    let a = (r.best.x[0] - 0.3) / 0.8;
    let b = (r.best.x[1] - 0.12) / 0.25;
    assert!(a * a + b * b <= 2.0 * sigma, "best {:?}", r.best.x);
    assert!(r.evaluations.len() <= p.budget.max_evaluations);
}

#[derive(Debug, PartialEq)]
struct SimFailed(usize);

impl std::fmt::Display for SimFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "simulation {} diverged", self.0)
    }
}

impl std::error::Error for SimFailed {}

#[test]
fn objective_errors_propagate() {
    // 1-D, during the scan and during Brent; 2-D during the simplex and during Nelder-Mead.
    for (p, fail_at) in [
        (fill_problem(), 2),
        (fill_problem(), 7),
        (box_problem(), 1),
        (box_problem(), 5),
    ] {
        let mut calls = 0;
        let r = maximize(&p, |x: &[f64]| {
            calls += 1;
            if calls == fail_at {
                Err(SimFailed(calls))
            } else {
                Ok((-(x[0] - 0.37).powi(2), 0.0))
            }
        });
        match r {
            Err(TuneError::Objective(e)) => assert_eq!(e, SimFailed(fail_at)),
            other => panic!("expected an objective error, got {other:?}"),
        }
        assert_eq!(calls, fail_at, "no call after the failure");
    }
    // Non-finite values are reported, not optimised on.
    let r = maximize(&fill_problem(), |x: &[f64]| {
        Ok::<_, Never>((if x[0] > 0.6 { f64::NAN } else { x[0] }, 0.0))
    });
    assert!(matches!(r, Err(TuneError::NonFinite { .. })), "{r:?}");
    // The error type displays and chains its source.
    let e: TuneError<SimFailed> = TuneError::Objective(SimFailed(3));
    assert!(e.to_string().contains("simulation 3 diverged"));
    assert!(std::error::Error::source(&e).is_some());
}

#[test]
fn cache_prevents_re_evaluation() {
    // The maximum beyond the corner makes Nelder-Mead propose outside points that clamp onto
    // the same corner, which must be answered from the cache.
    let p = box_problem();
    let mut calls = 0;
    let r = maximize(&p, |x: &[f64]| {
        calls += 1;
        Ok::<_, Never>((x[0] + 4.0 * x[1], 0.0))
    })
    .unwrap();
    assert_eq!(calls, r.evaluations.len());
    let distinct: HashSet<Vec<u64>> = r
        .evaluations
        .iter()
        .map(|e| e.x.iter().map(|v| v.to_bits()).collect())
        .collect();
    assert_eq!(
        distinct.len(),
        r.evaluations.len(),
        "an x was simulated twice"
    );
    assert!(r.cache_hits > 0, "the cache was never exercised");
    assert_eq!(r.best.x, vec![0.9, 0.3]);
    assert_eq!(r.at_bound.len(), 2);
    // Nelder-Mead's init re-requests the three simplex points: all from the cache.
    assert!(r.cache_hits >= 3);
}

#[test]
fn invalid_problems_are_rejected() {
    let f = |x: &[f64]| Ok::<_, Never>((x[0], 0.0));
    for p in [
        TuneProblem::one("a", 0.5, 0.5),
        TuneProblem::one("a", 0.9, 0.1),
        TuneProblem::one("a", 0.0, f64::INFINITY),
        fill_problem().with_max_evaluations(0),
        fill_problem().with_scan_points(1),
        fill_problem().with_x_tolerance(0.0),
        fill_problem().with_max_wall_seconds(-1.0),
        TuneProblem::new(vec![]),
        TuneProblem::new(vec![Variable::new("a", 0.0, 1.0); 3]),
    ] {
        assert!(
            matches!(maximize(&p, f), Err(TuneError::InvalidProblem(_))),
            "{p:?}"
        );
    }
}
