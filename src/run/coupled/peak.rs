//! The peaks `damper design`'s coupled objective asks for: predicted, swept, untreated.

use std::f64::consts::TAU;
use std::time::Instant;

use crate::config::design::Design;
use crate::core::drive::Drive;
use crate::core::mode::{Mode, ModeState};
use crate::core::scene::{Model, Scene};
use crate::core::simulation::Simulation;

use super::describing::{describing_function, predict, propagated_error};
use super::refine::refine;
use super::setup::{bare_mode, bare_peak, fine_frequencies, sweep_frequencies, Setup};
use super::sweep::{mean_stderr, measure_cycle, sweep};
use super::{DescribingPoint, PeakSearch, SteadyState};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;
use crate::run::plan::plan_in;

/// A peak of the mode with the damper under the design's force, within the swept band: the
/// describing function's prediction (over the fine grid, [`fine_frequencies`]) or the coupled
/// sweep's (its swept and refined states, [`PeakSearch`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Largest amplitude [m].
    pub amplitude: f64,
    /// Its standard error [m]: for a prediction from the describing points' errors (each of
    /// `m_a`, `c_d` shifted by its error, in quadrature); for a sweep over the measured cycles, with
    /// the recheck's change in quadrature ([`PeakSearch::peak`]).
    pub amplitude_stderr: f64,
    /// The frequency of the largest amplitude [Hz].
    pub frequency: f64,
    /// The bare mode's analytic resonance peak under the same force [m].
    pub amplitude_without: f64,
    /// Whether every swept and refined state is steady (a prediction is).
    pub steady: bool,
    /// Whether the peak is known between the frequencies ([`PeakSearch`] resolved, not at a
    /// band edge; a prediction's, over the fine grid, is).
    pub resolved: bool,
    /// Whether the recheck of the peak state confirms it ([`PeakSearch::settled`]; a
    /// prediction's is).
    pub settled: bool,
    /// Wall time [s].
    pub wall_time: f64,
}

impl Peak {
    /// `amplitude_without / amplitude` and its standard error [-].
    pub fn reduction(&self) -> (f64, f64) {
        let q = self.amplitude_without / self.amplitude;
        (q, q * self.amplitude_stderr / self.amplitude)
    }
}

/// The largest predicted amplitude over `freqs`: `(amplitude [m], frequency [Hz])`.
fn predicted_peak(bare: &Mode, force: f64, df: &[DescribingPoint], freqs: &[f64]) -> (f64, f64) {
    freqs
        .iter()
        .map(|&f| (predict(bare, force, df, f), f))
        .fold((f64::NAN, f64::NAN), |m, p| {
            if m.0.is_nan() || p.0 > m.0 {
                p
            } else {
                m
            }
        })
}

/// The describing function's prediction of the peak of `design` (one bed: the design's seed),
/// over the fine grid of the swept band: the search of `damper design`'s coupled objective. Costs the
/// six prescribed-motion runs of [`describing_function`], no coupled run.
pub fn predict_peak(design: &Design) -> Result<(Peak, Vec<DescribingPoint>), RunError> {
    in_design_space!(design, predict_peak_in(design))
}

fn predict_peak_in<S: RunSpace>(design: &Design) -> Result<(Peak, Vec<DescribingPoint>), RunError> {
    let start = Instant::now();
    let setup = Setup::<S>::of(design)?;
    let (bare, force) = (setup.bare, setup.force);
    let (df, _) = describing_function(design, &setup.run_plan, &bare)
        .map_err(|core| RunError::Stopped { core })?;
    let freqs: Vec<f64> = fine_frequencies(design).collect();
    let (amplitude, frequency) = predicted_peak(&bare, force, &df, &freqs);
    let amplitude_stderr = propagated_error(&df, |d| predicted_peak(&bare, force, d, &freqs).0);
    Ok((
        Peak {
            amplitude,
            amplitude_stderr,
            frequency,
            amplitude_without: bare_peak(&bare, force),
            steady: true,
            resolved: true,
            settled: true,
            wall_time: start.elapsed().as_secs_f64(),
        },
        df,
    ))
}

/// The coupled sweep's peak of `design` (one bed: the design's seed), searched between the
/// swept frequencies as `damper response` does, without the ring-down and the describing
/// function: the confirmation of `damper design`'s coupled objective. Also the swept states
/// and the search.
pub fn sweep_peak(design: &Design) -> Result<(Peak, Vec<SteadyState>, PeakSearch), RunError> {
    in_design_space!(design, sweep_peak_in(design))
}

fn sweep_peak_in<S: RunSpace>(
    design: &Design,
) -> Result<(Peak, Vec<SteadyState>, PeakSearch), RunError> {
    let start = Instant::now();
    let setup = Setup::<S>::of(design)?;
    let swept = sweep(design, &setup, &sweep_frequencies(design), |_| {})?;
    let states = swept.states.clone();
    let (search, _) = refine(design, &setup, swept, design.run.seed)?;
    let peak = search.peak(&states);
    let steady = states.iter().chain(&search.refined).all(|s| s.steady);
    Ok((
        Peak {
            amplitude: peak.amplitude,
            amplitude_stderr: peak.amplitude_stderr,
            frequency: peak.frequency,
            amplitude_without: bare_peak(&setup.bare, setup.force),
            steady,
            resolved: search.resolved && !search.at_band_edge,
            settled: search.settled,
            wall_time: start.elapsed().as_secs_f64(),
        },
        states,
        search,
    ))
}

/// The untreated mode simulated: the empty box on the mode, forced at the bare resonance
/// `ω_n √(1 − 2ζ_s²)` until the transient has decayed to 1e-4 (`ln 10⁴ / (2π ζ_s)` cycles),
/// then measured over `measure_cycles`, against the analytic peak.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct UntreatedCheck {
    /// The frequency [Hz].
    pub frequency: f64,
    /// Analytic peak `F / |k − Mω² + icω|` [m].
    pub analytic: f64,
    /// Simulated amplitude [m].
    pub simulated: f64,
    /// `simulated / analytic − 1` [-].
    pub rel_error: f64,
}

/// Runs the [`UntreatedCheck`] of `design` (no grains: fast).
pub fn untreated_peak(design: &Design) -> Result<UntreatedCheck, RunError> {
    in_design_space!(design, untreated_peak_in(design))
}

fn untreated_peak_in<S: RunSpace>(design: &Design) -> Result<UntreatedCheck, RunError> {
    let (bare, force) = bare_mode(design)?;
    let run_plan = plan_in::<S>(design)?;
    let dt = run_plan.timestep.dt;
    let z = bare.damping_ratio();
    let f = bare.natural_omega() * (1.0 - 2.0 * z * z).max(0.0).sqrt() / TAU;
    let mode = bare.forced(force, f, 0.0);
    let model = Model {
        drive: Drive::Fixed,
        ..run_plan.model
    };
    let mut scene = Scene::<S>::new(crate::core::particles::Particles::new());
    let stopped = |core| RunError::Stopped { core };
    let mut sim = Simulation::coupled(
        model,
        dt,
        &scene,
        run_plan.limits,
        mode,
        ModeState::default(),
    )
    .map_err(stopped)?;
    let per_cycle = ((1.0 / f) / dt).round().max(1.0) as u64;
    let settle = (1e4f64.ln() / (TAU * z.max(1e-3))).ceil() as u64;
    sim.run(&mut scene, per_cycle * settle, &mut ())
        .map_err(stopped)?;
    let mut amps = Vec::with_capacity(design.response.measure_cycles);
    for _ in 0..design.response.measure_cycles.max(1) {
        amps.push(
            measure_cycle(&mut sim, &mut scene, &mode, per_cycle)
                .map_err(stopped)?
                .amplitude,
        );
    }
    let simulated = mean_stderr(&amps).0;
    let analytic = mode.linear_steady_state().0;
    Ok(UntreatedCheck {
        frequency: f,
        analytic,
        simulated,
        rel_error: simulated / analytic - 1.0,
    })
}
