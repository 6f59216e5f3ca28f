//! The response of a design: one seed or an ensemble, assembled into curves and a peak.

use std::time::Instant;

use crate::config::design::Design;
use crate::core::mode::Mode;

use super::describing::{describing_function, predict};
use super::ringdown::ring_down;
use super::setup::{bare_peak, sweep_frequencies, Setup};
use super::sweep::sweep;
use super::{highest, CoupledResponse, DescribingPoint, RingDown, SteadyState, BARE_CURVE_POINTS};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;

/// What one seed's response leaves before the curves and the peak are drawn from it.
struct Raw {
    states: Vec<SteadyState>,
    ringdown: RingDown,
    describing: Vec<DescribingPoint>,
    bare: Mode,
    force: f64,
    grain_mass: f64,
    dt: f64,
    steps: u64,
}

impl Raw {
    /// The peak reduction of this seed's sweep, `bare peak / largest amplitude`, and its
    /// standard error from that amplitude's [-].
    fn peak_reduction(&self) -> (f64, f64) {
        let peak = highest(&self.states);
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
    let mut setup = Setup::<S>::of(design)?;
    let grain_mass = setup.scene.particles.total_mass();
    let stopped = |core| RunError::Stopped { core };
    let freqs = sweep_frequencies(design);
    let total = freqs.len() + 2;
    let (states, mut steps) = sweep(design, &mut setup, &freqs, |i| progress(i, total))?;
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
    let (q, q_err) = raw.peak_reduction();
    Ok(assemble(
        design,
        raw,
        (q, q_err, vec![q], None),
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
    let per_seed_q: Vec<(f64, f64)> = raws.iter().map(Raw::peak_reduction).collect();
    let (q, q_err, q_seeds) = seed_mean(per_seed_q.iter().copied());
    let first = &raws[0];
    let states: Vec<SteadyState> = (0..first.states.len())
        .map(|i| {
            fn at(r: &Raw, i: usize) -> &SteadyState {
                &r.states[i]
            }
            let (amplitude, amplitude_stderr, _) =
                combine(&|r| (at(r, i).amplitude, at(r, i).amplitude_stderr));
            let (added_mass, added_mass_stderr, _) =
                combine(&|r| (at(r, i).added_mass, at(r, i).added_mass_stderr));
            let (loss_factor, loss_factor_stderr, _) =
                combine(&|r| (at(r, i).loss_factor, at(r, i).loss_factor_stderr));
            let drift = raws
                .iter()
                .map(|r| at(r, i).amplitude_drift)
                .fold(0.0, |m: f64, d| if d.abs() > m.abs() { d } else { m });
            SteadyState {
                amplitude,
                amplitude_stderr,
                added_mass,
                added_mass_stderr,
                loss_factor,
                loss_factor_stderr,
                amplitude_drift: drift,
                steady: raws.iter().all(|r| at(r, i).steady),
                ..first.states[i].clone()
            }
        })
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
        (q, q_err, per_seed_q.iter().map(|p| p.0).collect(), q_seeds),
        seed_list,
        start.elapsed().as_secs_f64(),
    ))
}

/// The response from its steady states, ring-down and describing function: the prediction at
/// each state, the curves, the peak; `q` is the peak reduction `(value, stated error, per seed,
/// between-seed part)`.
fn assemble(
    design: &Design,
    raw: Raw,
    q: (f64, f64, Vec<f64>, Option<f64>),
    seeds: Vec<u64>,
    wall_time: f64,
) -> CoupledResponse {
    let Raw {
        mut states,
        ringdown,
        describing,
        bare,
        force,
        grain_mass,
        dt,
        steps,
    } = raw;
    let r = &design.response;
    for s in &mut states {
        s.amplitude_predicted = predict(&bare, force, &describing, s.frequency);
    }
    let a_range = (
        describing.first().map_or(0.0, |d| d.amplitude),
        describing.last().map_or(0.0, |d| d.amplitude),
    );
    let prediction_max_rel_error = states
        .iter()
        .filter(|s| s.steady && s.amplitude >= a_range.0 && s.amplitude <= a_range.1)
        .map(|s| (s.amplitude_predicted / s.amplitude - 1.0).abs())
        .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
    let f_n = design.mechanism.frequency;
    let bare_curve: Vec<(f64, f64)> = (0..BARE_CURVE_POINTS)
        .map(|k| {
            let f = f_n * (1.0 - r.band + 2.0 * r.band * k as f64 / (BARE_CURVE_POINTS - 1) as f64);
            (f, bare.forced(force, f, 0.0).linear_steady_state().0)
        })
        .collect();
    let predicted_curve = bare_curve
        .iter()
        .map(|(f, _)| (*f, predict(&bare, force, &describing, *f)))
        .collect();
    let peak_without = bare_peak(&bare, force);
    let peak = highest(&states);
    CoupledResponse {
        dimension: design.damper.dimension(),
        direction: bare.direction,
        natural_frequency: f_n,
        modal_mass: bare.mass,
        modal_damping: bare.damping_ratio(),
        force,
        grain_mass,
        peak_with: (peak.amplitude, peak.frequency),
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
        dt,
        steps,
        wall_time,
    }
}
