//! The peak between the swept frequencies (README "damper response", the peak). A grid coarser
//! than the peak's half-power width `η f` misses its top, and the reduction factor comes out too
//! high. For a linear mode `1/X² = ((k − M ω²)² + (c ω)²) / F²` is a parabola in `ω²`, so the
//! parabola through the three highest states puts the peak; with the damper's amplitude-dependent
//! `m_a` and `c_d` only nearly so. The search therefore measures there: it runs the stepped sine
//! on from the state below the vertex, and repeats with the new three highest until the vertex
//! lies within [`PEAK_RESOLVED`] of the largest measured amplitude, at most
//! [`MAX_PEAK_REFINEMENTS`] times. The peak is the largest measured amplitude, never the
//! parabola's. Then the recheck: the peak's state continues at its frequency for another
//! settling and is measured again. A bed that still changes over hundreds of cycles (a slow
//! rearrangement the drift rule over the measured cycles does not see) changes it beyond its
//! errors, and the peak is then not settled.

use super::sweep::{step_to, Cursor, Swept};
use super::{PeakSearch, SteadyState};
use crate::config::design::Design;
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;

use super::setup::Setup;

/// The vertex within this share of the largest measured amplitude ends the search [-]: the peak
/// is then known to 1 %, well inside the errors of a short sweep.
pub const PEAK_RESOLVED: f64 = 0.01;
/// Combined errors within which the recheck of the peak state confirms it [-] (as the coupled
/// objective's agreement).
pub const PEAK_SETTLED_ERRORS: f64 = 2.0;
/// States the search runs at the most, per seed [-]: each halves the bracket at least, and the
/// parabola is exact for a linear mode, so three reach 1 % on every scene measured.
pub const MAX_PEAK_REFINEMENTS: usize = 3;

/// The vertex of the parabola in `f²` through `1/X²` at three frequencies `f0 < f1 < f2`
/// (amplitudes `x`), `(frequency [Hz], amplitude [m])`; `None` where it does not curve upwards
/// (no minimum of `1/X²`) or the vertex falls outside `(f0, f2)`. Exact for a linear mode.
pub fn vertex(f: [f64; 3], x: [f64; 3]) -> Option<(f64, f64)> {
    let u = f.map(|f| f * f);
    let y = x.map(|x| 1.0 / (x * x));
    let d01 = (y[1] - y[0]) / (u[1] - u[0]);
    let d12 = (y[2] - y[1]) / (u[2] - u[1]);
    let c = (d12 - d01) / (u[2] - u[0]);
    if c.is_nan() || c <= 0.0 {
        return None;
    }
    // y(u) = y0 + d01 (u − u0) + c (u − u0)(u − u1), its derivative zero at u*.
    let us = 0.5 * (u[0] + u[1]) - d01 / (2.0 * c);
    if !(us > u[0] && us < u[2]) {
        return None;
    }
    let ys = y[0] + d01 * (us - u[0]) + c * (us - u[0]) * (us - u[1]);
    let amplitude = if ys > 0.0 {
        1.0 / ys.sqrt()
    } else {
        f64::INFINITY
    };
    Some((us.sqrt(), amplitude))
}

/// One measured state and, where the search may continue from it, the stepped sine's state.
struct Point<S: RunSpace> {
    state: SteadyState,
    cursor: Option<Cursor<S>>,
}

/// Searches the peak of seed `seed`'s `swept` states ([`super::sweep`]); the search and the steps
/// it took.
pub(super) fn refine<S: RunSpace>(
    design: &Design,
    setup: &Setup<S>,
    swept: Swept<S>,
    seed: u64,
) -> Result<(PeakSearch, u64), RunError> {
    let Swept { states, kept, .. } = swept;
    let n = states.len();
    let mut points: Vec<Point<S>> = states
        .into_iter()
        .map(|state| Point {
            state,
            cursor: None,
        })
        .collect();
    for (i, c) in kept {
        points[i].cursor = Some(c);
    }
    let mut search = PeakSearch {
        seed,
        refined: Vec::new(),
        vertex: None,
        vertex_excess: None,
        resolved: false,
        recheck: None,
        recheck_change: None,
        settled: true,
        at_band_edge: false,
    };
    let mut steps = 0;
    loop {
        let k = highest(&points);
        if k == 0 || k == points.len() - 1 {
            search.at_band_edge = points.len() == n;
            break;
        }
        let s = |i: usize| &points[i].state;
        let Some(v) = vertex(
            [s(k - 1).frequency, s(k).frequency, s(k + 1).frequency],
            [s(k - 1).amplitude, s(k).amplitude, s(k + 1).amplitude],
        ) else {
            break;
        };
        search.vertex = Some(v);
        search.vertex_excess = Some(v.1 / s(k).amplitude - 1.0);
        search.resolved = v.1 <= s(k).amplitude * (1.0 + PEAK_RESOLVED);
        if search.resolved || search.refined.len() == MAX_PEAK_REFINEMENTS {
            break;
        }
        // The stepped sine continues upwards from the nearest state below the vertex it kept.
        let Some(mut at) = points
            .iter()
            .filter(|p| p.state.frequency < v.0)
            .filter_map(|p| p.cursor.clone())
            .next_back()
        else {
            break;
        };
        let (state, taken) = continue_at(design, setup, &mut at, v.0)?;
        steps += taken;
        search.refined.push(state.clone());
        let at_index = points.partition_point(|p| p.state.frequency < v.0);
        points.insert(
            at_index,
            Point {
                state,
                cursor: Some(at),
            },
        );
    }
    // The recheck: the peak's state continued at its frequency for another settling and
    // measured again; a change beyond its errors means the bed was still moving.
    let peak = highest(&points);
    if let Some(mut at) = points[peak].cursor.clone() {
        let first = &points[peak].state;
        let (again, taken) = continue_at(design, setup, &mut at, first.frequency)?;
        steps += taken;
        search.settled = settled(first, &again);
        search.recheck_change = Some(again.amplitude / first.amplitude - 1.0);
        search.recheck = Some(again);
    }
    Ok((search, steps))
}

/// The index of the point of largest amplitude.
fn highest<S: RunSpace>(points: &[Point<S>]) -> usize {
    (0..points.len())
        .max_by(|&a, &b| {
            points[a]
                .state
                .amplitude
                .total_cmp(&points[b].state.amplitude)
        })
        .expect("a sweep has at least 3 frequencies")
}

/// The stepped sine continued from `at` at `f`, settling as at a swept frequency.
fn continue_at<S: RunSpace>(
    design: &Design,
    setup: &Setup<S>,
    at: &mut Cursor<S>,
    f: f64,
) -> Result<(SteadyState, u64), RunError> {
    step_to(design, setup, at, f, design.response.sweep_settle_cycles())
}

/// Whether the recheck `again` of the peak state `first` confirms it: within
/// [`PEAK_SETTLED_ERRORS`] combined errors, or within [`PEAK_RESOLVED`] of it.
pub fn settled(first: &SteadyState, again: &SteadyState) -> bool {
    let change = again.amplitude - first.amplitude;
    let err = first.amplitude_stderr.hypot(again.amplitude_stderr);
    change.abs() <= PEAK_SETTLED_ERRORS * err || change.abs() <= PEAK_RESOLVED * first.amplitude
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::drive::Direction;
    use crate::core::mode::Mode;

    #[test]
    fn a_recheck_confirms_the_peak_within_two_errors_or_one_percent() {
        let state = |amplitude: f64, amplitude_stderr: f64| SteadyState {
            frequency: 10.0,
            amplitude,
            amplitude_stderr,
            amplitude_without: 1.0,
            added_mass: 0.0,
            added_mass_stderr: 0.0,
            loss_factor: 0.04,
            loss_factor_stderr: 0.0,
            amplitude_drift: 0.0,
            amplitude_drift_stderr: None,
            steady: true,
            amplitude_predicted: f64::NAN,
            amplitude_predicted_stderr: f64::NAN,
        };
        // 2 mm ± 0.01 mm each: combined error 0.0141 mm, 2 errors 0.0283 mm; 1 % is 0.02 mm.
        assert!(settled(&state(2.0, 0.01), &state(2.028, 0.01)));
        assert!(!settled(&state(2.0, 0.01), &state(2.029, 0.01)));
        // With tiny errors the 1 % still passes; beyond it not.
        assert!(settled(&state(2.0, 1e-6), &state(1.981, 1e-6)));
        assert!(!settled(&state(2.0, 1e-6), &state(1.979, 1e-6)));
    }

    #[test]
    fn the_vertex_of_a_linear_mode_is_its_resonance_peak() {
        // A linear mode sampled 3 Hz apart around a 0.4 Hz wide peak: the grid's largest is far
        // below the peak, the vertex is the analytic peak to rounding.
        let mode = Mode::new(2.0, 10.0, 0.02, Direction::Horizontal).unwrap();
        let force = 1.0;
        let x = |f: f64| mode.forced(force, f, 0.0).linear_steady_state().0;
        let z = mode.damping_ratio();
        let f_peak = 10.0 * (1.0 - 2.0 * z * z).sqrt();
        let f = [7.5, 10.5, 13.5];
        let (fv, xv) = vertex(f, f.map(x)).unwrap();
        assert!((fv / f_peak - 1.0).abs() < 1e-9, "{fv} vs {f_peak}");
        assert!((xv / x(f_peak) - 1.0).abs() < 1e-9, "{xv} vs {}", x(f_peak));
        assert!(x(10.5) < 0.5 * xv);
        // No vertex where 1/X² does not curve upwards (1/X² = 0.1, 0.5, 1 at f² = 1, 4, 9),
        // nor outside the bracket.
        let concave = [0.1f64, 0.5, 1.0].map(|y| 1.0 / y.sqrt());
        assert!(vertex([1.0, 2.0, 3.0], concave).is_none());
        assert!(vertex([1.0, 2.0, 3.0], [3.0, 2.0, 1.0]).is_none());
    }
}
