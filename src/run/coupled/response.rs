//! The response of a design: one seed or an ensemble, assembled into curves and a peak.

use std::time::Instant;

use crate::config::design::Design;
use crate::core::mode::Mode;

use super::describing::{describing_function, predict, propagated_error};
use super::refine::refine;
use super::ringdown::ring_down;
use super::setup::{bare_peak, fine_frequencies, sweep_frequencies, Setup};
use super::sweep::sweep;
use super::{CoupledResponse, DescribingPoint, PeakSearch, RingDown, SteadyState};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;

/// What one seed's response leaves before the curves and the peak are drawn from it.
struct Raw {
    states: Vec<SteadyState>,
    search: PeakSearch,
    ringdown: RingDown,
    describing: Vec<DescribingPoint>,
    bare: Mode,
    force: f64,
    grain_mass: f64,
    dt: f64,
    steps: u64,
}

impl Raw {
    /// This seed's peak, swept or refined ([`PeakSearch::peak`]).
    fn peak(&self) -> SteadyState {
        self.search.peak(&self.states)
    }

    /// The peak reduction of this seed, `bare peak / its peak amplitude`, and its standard
    /// error from that amplitude's [-].
    fn peak_reduction(&self) -> (f64, f64) {
        let peak = self.peak();
        let q = bare_peak(&self.bare, self.force) / peak.amplitude;
        (q, q * peak.amplitude_stderr / peak.amplitude)
    }
}

/// The ensemble mean of per-seed `(value, error)` pairs: `(mean, stated error, between-seed
/// part)` ([`crate::run::SeedMean`]).
fn seed_mean(pairs: impl Iterator<Item = (f64, f64)>) -> (f64, f64, Option<f64>) {
    let (v, e): (Vec<f64>, Vec<Option<f64>>) = pairs.map(|(v, e)| (v, Some(e))).unzip();
    let m = crate::run::SeedMean::of(&v, &e);
    (
        m.mean.unwrap_or(f64::NAN),
        m.stderr.unwrap_or(0.0),
        m.stderr_seeds,
    )
}

/// Runs the sweep, the ring-down and the describing function of `design` on its seed, in its
/// dimension; `progress(done, total)` after each stage.
fn raw_response(design: &Design, progress: impl FnMut(usize, usize)) -> Result<Raw, RunError> {
    in_design_space!(design, raw_response_in(design, progress))
}

/// [`raw_response`] in space `S`.
fn raw_response_in<S: RunSpace>(
    design: &Design,
    mut progress: impl FnMut(usize, usize),
) -> Result<Raw, RunError> {
    let setup = Setup::<S>::of(design)?;
    let grain_mass = setup.scene.particles.total_mass();
    let stopped = |core| RunError::Stopped { core };
    let freqs = sweep_frequencies(design);
    let total = freqs.len() + 2;
    let swept = sweep(design, &setup, &freqs, |i| progress(i, total))?;
    let (states, mut steps) = (swept.states.clone(), swept.steps);
    let (search, refine_steps) = refine(design, &setup, swept, design.run.seed)?;
    steps += refine_steps;
    let Setup {
        run_plan,
        model,
        bare,
        force,
        ..
    } = setup;
    let (ringdown, ring_steps) = ring_down(design, &run_plan, model, bare).map_err(stopped)?;
    steps += ring_steps;
    let (describing, df_steps) = describing_function(design, &run_plan, &bare).map_err(stopped)?;
    steps += df_steps;
    progress(total, total);
    Ok(Raw {
        states,
        search,
        ringdown,
        describing,
        bare,
        force,
        grain_mass,
        dt: run_plan.timestep.dt,
        steps,
    })
}

/// Runs the sweep, the ring-down and the describing function of `design` (one seed, the
/// design's); `progress(done, total)` after each stage.
pub fn coupled_response(
    design: &Design,
    progress: impl FnMut(usize, usize),
) -> Result<CoupledResponse, RunError> {
    let start = Instant::now();
    let raw = raw_response(design, progress)?;
    let peaks = Peaks::of(std::slice::from_ref(&raw));
    Ok(assemble(
        design,
        raw,
        peaks,
        vec![design.run.seed],
        start.elapsed().as_secs_f64(),
    ))
}

/// The response over `seeds ≥ 1` seeds (README "damper response", seed ensembles), in parallel
/// ([`crate::run::par_seeds`]): per frequency the amplitude, added mass and loss factor are the mean
/// over the seeds with the ensemble's error (the larger of the seeds' spread, t-scaled, and the
/// within-seed errors over the measured cycles); the peak reduction is the mean of each seed's;
/// the describing function is averaged the same way and predicts anew; the ring-down is the
/// first seed's. `progress` reports the first seed's stages.
pub fn coupled_response_seeds(
    design: &Design,
    seeds: usize,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<CoupledResponse, RunError> {
    if seeds <= 1 {
        return coupled_response(design, progress);
    }
    let start = Instant::now();
    let (seed_list, raws, _) = crate::run::par_seeds(design, seeds, |k, d| {
        raw_response(d, |a, b| {
            if k == 0 {
                progress(a, b)
            }
        })
    })?;
    let combine = |f: &dyn Fn(&Raw) -> (f64, f64)| seed_mean(raws.iter().map(f));
    let peaks = Peaks::of(&raws);
    let first = &raws[0];
    let states: Vec<SteadyState> = (0..first.states.len())
        .map(|i| mean_state(raws.iter().map(|r| &r.states[i])))
        .collect();
    let describing: Vec<DescribingPoint> = (0..first.describing.len())
        .map(|j| {
            let at = |r: &Raw| r.describing[j];
            let (added_mass, added_mass_stderr, _) =
                combine(&|r| (at(r).added_mass, at(r).added_mass_stderr));
            let (damping, damping_stderr, _) = combine(&|r| (at(r).damping, at(r).damping_stderr));
            DescribingPoint {
                added_mass,
                added_mass_stderr,
                damping,
                damping_stderr,
                zeta: damping / (2.0 * first.bare.mass * first.bare.natural_omega()),
                ..first.describing[j]
            }
        })
        .collect();
    let steps = raws.iter().map(|r| r.steps).sum();
    let mut raws = raws;
    let first = raws.swap_remove(0);
    let raw = Raw {
        states,
        describing,
        steps,
        ..first
    };
    Ok(assemble(
        design,
        raw,
        peaks,
        seed_list,
        start.elapsed().as_secs_f64(),
    ))
}

/// The peaks of the seeds' responses: each seed's, swept or refined, combined as the ensemble's
/// other figures are.
struct Peaks {
    /// The peak reduction: (mean, stated error, per seed, between-seed part) [-].
    reduction: (f64, f64, Vec<f64>, Option<f64>),
    /// The peak state: one seed's as measured, over several the mean of each seed's
    /// ([`mean_state`]).
    state: SteadyState,
    /// Each seed's search, in seed order.
    searches: Vec<PeakSearch>,
}

impl Peaks {
    /// The peaks of `raws` (at least one).
    fn of(raws: &[Raw]) -> Peaks {
        let searches = raws.iter().map(|r| r.search.clone()).collect();
        if let [one] = raws {
            let (q, e) = one.peak_reduction();
            return Peaks {
                reduction: (q, e, vec![q], None),
                state: one.peak(),
                searches,
            };
        }
        let per_seed: Vec<(f64, f64)> = raws.iter().map(Raw::peak_reduction).collect();
        let (q, e, q_seeds) = seed_mean(per_seed.iter().copied());
        Peaks {
            reduction: (q, e, per_seed.iter().map(|p| p.0).collect(), q_seeds),
            state: mean_state(raws.iter().map(Raw::peak).collect::<Vec<_>>().iter()),
            searches,
        }
    }
}

/// The seeds' states (at least one) as one: amplitude, apparent mass and loss factor the
/// ensemble's mean and error ([`seed_mean`]), the frequency and the bare amplitude the mean,
/// the drift the largest (with that seed's error), steady where every seed's is.
fn mean_state<'a>(states: impl Iterator<Item = &'a SteadyState>) -> SteadyState {
    let states: Vec<&SteadyState> = states.collect();
    let combine = |f: &dyn Fn(&SteadyState) -> (f64, f64)| seed_mean(states.iter().map(|s| f(s)));
    let mean = |f: &dyn Fn(&SteadyState) -> f64| {
        states.iter().map(|s| f(s)).sum::<f64>() / states.len() as f64
    };
    let (amplitude, amplitude_stderr, _) = combine(&|s| (s.amplitude, s.amplitude_stderr));
    let (added_mass, added_mass_stderr, _) = combine(&|s| (s.added_mass, s.added_mass_stderr));
    let (loss_factor, loss_factor_stderr, _) = combine(&|s| (s.loss_factor, s.loss_factor_stderr));
    // The largest drift, with its seed's error.
    let largest = states
        .iter()
        .max_by(|a, b| a.amplitude_drift.abs().total_cmp(&b.amplitude_drift.abs()))
        .expect("at least one state");
    SteadyState {
        frequency: mean(&|s| s.frequency),
        amplitude,
        amplitude_stderr,
        amplitude_without: mean(&|s| s.amplitude_without),
        added_mass,
        added_mass_stderr,
        loss_factor,
        loss_factor_stderr,
        amplitude_drift: largest.amplitude_drift,
        amplitude_drift_stderr: largest.amplitude_drift_stderr,
        steady: states.iter().all(|s| s.steady),
        amplitude_predicted: f64::NAN,
        amplitude_predicted_stderr: f64::NAN,
    }
}

/// The response from its steady states, ring-down and describing function: the prediction at
/// each state, the curves, the peaks.
fn assemble(
    design: &Design,
    raw: Raw,
    peaks: Peaks,
    seeds: Vec<u64>,
    wall_time: f64,
) -> CoupledResponse {
    let Peaks {
        reduction: q,
        state: mut peak,
        mut searches,
    } = peaks;
    let Raw {
        mut states,
        search: _,
        ringdown,
        describing,
        bare,
        force,
        grain_mass,
        dt,
        steps,
    } = raw;
    let r = &design.response;
    let refined = searches
        .iter_mut()
        .flat_map(|s| s.refined.iter_mut().chain(s.recheck.iter_mut()));
    for s in states.iter_mut().chain(refined).chain([&mut peak]) {
        s.amplitude_predicted = predict(&bare, force, &describing, s.frequency);
        s.amplitude_predicted_stderr =
            propagated_error(&describing, |d| predict(&bare, force, d, s.frequency));
    }
    let a_range = (
        describing.first().map_or(0.0, |d| d.amplitude),
        describing.last().map_or(0.0, |d| d.amplitude),
    );
    let compared = || {
        states
            .iter()
            .filter(|s| s.steady && s.amplitude >= a_range.0 && s.amplitude <= a_range.1)
    };
    let largest = |v: &mut dyn Iterator<Item = f64>| v.filter(|e| e.is_finite()).reduce(f64::max);
    let prediction_max_rel_error =
        largest(&mut compared().map(|s| (s.amplitude_predicted / s.amplitude - 1.0).abs()));
    let prediction_max_difference_in_errors = largest(&mut compared().map(|s| {
        (s.amplitude_predicted - s.amplitude).abs()
            / s.amplitude_predicted_stderr.hypot(s.amplitude_stderr)
    }));
    let f_n = design.mechanism.frequency;
    let bare_curve: Vec<(f64, f64)> = fine_frequencies(design)
        .map(|f| (f, bare.forced(force, f, 0.0).linear_steady_state().0))
        .collect();
    let predicted_curve = bare_curve
        .iter()
        .map(|(f, _)| (*f, predict(&bare, force, &describing, *f)))
        .collect();
    let peak_without = bare_peak(&bare, force);
    CoupledResponse {
        dimension: design.damper.dimension(),
        direction: bare.direction,
        natural_frequency: f_n,
        modal_mass: bare.mass,
        modal_damping: bare.damping_ratio(),
        force,
        grain_mass,
        peak,
        peak_search: searches,
        peak_reduction: q.0,
        peak_reduction_stderr: q.1,
        peak_reduction_per_seed: q.2,
        peak_reduction_stderr_seeds: q.3,
        seeds,
        peak_without,
        steady_states: states,
        settle_cycles: r.sweep_settle_cycles(),
        transient_left: r.sweep_transient_left(),
        bare_curve,
        ringdown,
        describing,
        predicted_curve,
        prediction_max_rel_error,
        prediction_max_difference_in_errors,
        dt,
        steps,
        wall_time,
    }
}
