//! The stepped-sine sweep: steady states per frequency, each measured over whole cycles.

use std::f64::consts::TAU;

use crate::config::design::Design;
use crate::core::measure::{drift_exceeds, error_of_mean, halves_drift_stderr};
use crate::core::mode::{Mode, ModeState};
use crate::core::scene::Scene;
use crate::core::simulation::Simulation;
use crate::core::CoreError;

use super::setup::Setup;
use super::{SteadyState, STEADY_AMPLITUDE_DRIFT};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;

/// Where the stepped sine stands: the bed, the mode's state and the force's angle `θ = ωt + φ`
/// at the scene's time (`None` before the first frequency: the force starts at phase 0), so the
/// next frequency continues the force in phase.
#[derive(Clone)]
pub(super) struct Cursor<S: RunSpace> {
    scene: Scene<S>,
    state: ModeState,
    angle: Option<f64>,
}

/// The stepped sine at one frequency: from `at`, settle `settle` cycles, measure
/// `response.measure_cycles`, and move `at` on; the state and the steps taken.
pub(super) fn step_to<S: RunSpace>(
    design: &Design,
    setup: &Setup<S>,
    at: &mut Cursor<S>,
    f: f64,
    settle: usize,
) -> Result<(SteadyState, u64), RunError> {
    let stopped = |core| RunError::Stopped { core };
    let (bare, force, dt) = (setup.bare, setup.force, setup.run_plan.timestep.dt);
    let measure = design.response.measure_cycles;
    let phase = at.angle.map_or(0.0, |a| a - TAU * f * at.scene.time);
    let mode = bare.forced(force, f, phase);
    let scene = &mut at.scene;
    let mut sim = Simulation::coupled(
        setup.model,
        dt,
        scene,
        setup.run_plan.limits,
        mode,
        at.state,
    )
    .map_err(stopped)?;
    setup.run_plan.apply_threads(&mut sim).map_err(stopped)?;
    let per_cycle = ((1.0 / f) / dt).round().max(1.0) as u64;
    sim.run(scene, per_cycle * settle as u64, &mut ())
        .map_err(stopped)?;
    let mut cycles = Vec::with_capacity(measure);
    for _ in 0..measure {
        cycles.push(measure_cycle(&mut sim, scene, &mode, per_cycle).map_err(stopped)?);
    }
    let s = sim.mode().expect("coupled").1;
    at.state = ModeState::at(s.position, s.velocity);
    at.angle = Some(TAU * f * scene.time + phase);
    Ok((
        steady_state(&bare, force, f, &cycles),
        per_cycle * (settle + measure) as u64,
    ))
}

/// What a sweep leaves: the steady states at the swept frequencies, the stepped sine's state
/// after the highest and after the one below it (where [`super::refine`] continues), and the
/// steps taken.
pub(super) struct Swept<S: RunSpace> {
    pub(super) states: Vec<SteadyState>,
    pub(super) kept: Vec<(usize, Cursor<S>)>,
    pub(super) steps: u64,
}

/// The stepped-sine sweep with the damper: the steady states at `freqs` (upwards, each frequency
/// continuing the previous state, the force keeping its phase, the first settling twice as long);
/// `progress(i)` after the `i`-th frequency.
pub(super) fn sweep<S: RunSpace>(
    design: &Design,
    setup: &Setup<S>,
    freqs: &[f64],
    mut progress: impl FnMut(usize),
) -> Result<Swept<S>, RunError> {
    let settle = design.response.sweep_settle_cycles();
    let mut at = Cursor {
        scene: setup.scene.clone(),
        state: ModeState::default(),
        angle: None,
    };
    let mut swept = Swept {
        states: Vec::with_capacity(freqs.len()),
        kept: Vec::new(),
        steps: 0,
    };
    for (i, &f) in freqs.iter().enumerate() {
        let before = at.clone();
        let (state, steps) = step_to(
            design,
            setup,
            &mut at,
            f,
            settle * if i == 0 { 2 } else { 1 },
        )?;
        swept.steps += steps;
        let best = swept.states.iter().all(|s| s.amplitude < state.amplitude);
        swept.states.push(state);
        if best {
            swept.kept = vec![(i, at.clone())];
            if i > 0 {
                swept.kept.insert(0, (i - 1, before));
            }
        }
        progress(i + 1);
    }
    Ok(swept)
}

/// What one measured cycle leaves: half the peak-to-peak of `X` [m] and the first harmonic
/// `X̂ = a + i b` of `X = a sin θ + b cos θ`, `θ` the force's phase [m].
#[derive(Debug, Clone, Copy)]
pub(super) struct Cycle {
    pub(super) amplitude: f64,
    harmonic: (f64, f64),
}

pub(super) fn measure_cycle<S: RunSpace>(
    sim: &mut Simulation<S>,
    scene: &mut Scene<S>,
    mode: &Mode,
    steps: u64,
) -> Result<Cycle, CoreError> {
    let dt = sim.dt();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut a, mut b) = (0.0, 0.0);
    for _ in 0..steps {
        sim.step(scene)?;
        let x = sim.mode().expect("coupled").1.position;
        let theta = mode.omega * scene.time + mode.phase;
        a += x * theta.sin() * dt;
        b += x * theta.cos() * dt;
        lo = lo.min(x);
        hi = hi.max(x);
    }
    let period = steps as f64 * dt;
    Ok(Cycle {
        amplitude: 0.5 * (hi - lo),
        harmonic: (2.0 * a / period, 2.0 * b / period),
    })
}

/// Mean and standard error of the mean of per-cycle values [-]: the error corrected for the
/// cycles' autocorrelation from 4 values on ([`error_of_mean`], the rule of the
/// prescribed-motion runs: the mode rings for `1/(ζ ω)`, several cycles, so neighbouring cycles
/// are not independent), 0 for one value.
pub(super) fn mean_stderr(v: &[f64]) -> (f64, f64) {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (mean, error_of_mean(v).unwrap_or(0.0))
}

fn steady_state(bare: &Mode, force: f64, f: f64, cycles: &[Cycle]) -> SteadyState {
    let w = TAU * f;
    let amps: Vec<f64> = cycles.iter().map(|c| c.amplitude).collect();
    let (amplitude, amplitude_stderr) = mean_stderr(&amps);
    let (mut masses, mut etas) = (vec![], vec![]);
    for c in cycles {
        let (a, b) = c.harmonic;
        // F / X̂ = F (a − i b) / (a² + b²).
        let d = a * a + b * b;
        let (fx_re, fx_im) = (force * a / d, -force * b / d);
        let kd_re = bare.stiffness - bare.mass * w * w - fx_re;
        let kd_im = bare.damping * w - fx_im;
        masses.push(kd_re / (w * w));
        etas.push((bare.damping * w - kd_im) / bare.stiffness);
    }
    let (added_mass, added_mass_stderr) = mean_stderr(&masses);
    let (loss_factor, loss_factor_stderr) = mean_stderr(&etas);
    let half = amps.len() / 2;
    let (first, second) = (&amps[..half], &amps[amps.len() - half..]);
    let drift = if half >= 1 {
        let mean = |x: &[f64]| x.iter().sum::<f64>() / half as f64;
        (mean(second) - mean(first)) / amplitude
    } else {
        0.0
    };
    let drift_stderr = halves_drift_stderr(first, second, amplitude);
    SteadyState {
        frequency: f,
        amplitude,
        amplitude_stderr,
        amplitude_without: bare.forced(force, f, 0.0).linear_steady_state().0,
        added_mass,
        added_mass_stderr,
        loss_factor,
        loss_factor_stderr,
        amplitude_drift: drift,
        amplitude_drift_stderr: drift_stderr,
        steady: !drift_exceeds(drift, drift_stderr, STEADY_AMPLITUDE_DRIFT),
        amplitude_predicted: f64::NAN,
        amplitude_predicted_stderr: f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::drive::Direction;

    fn state(amplitudes: &[f64]) -> SteadyState {
        let bare = Mode::new(2.0, 10.0, 0.02, Direction::Horizontal).unwrap();
        let cycles: Vec<Cycle> = amplitudes
            .iter()
            .map(|&amplitude| Cycle {
                amplitude,
                harmonic: (amplitude, 0.0),
            })
            .collect();
        steady_state(&bare, 1.0, 10.0, &cycles)
    }

    #[test]
    fn a_drift_counts_beyond_three_percent_and_two_of_its_errors() {
        // Two flat halves 5 % apart: no scatter, so the 3 % alone decides.
        let jump = state(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.05, 1.05, 1.05, 1.05, 1.05]);
        assert!((jump.amplitude_drift - 0.05 / 1.025).abs() < 1e-12);
        assert_eq!(jump.amplitude_drift_stderr, Some(0.0));
        assert!(!jump.steady);
        // The same 5 % step with ±10 % cycle-to-cycle scatter in each half: within 2 errors.
        let noisy = state(&[0.9, 1.1, 0.9, 1.1, 1.0, 0.95, 1.15, 0.95, 1.15, 1.05]);
        let e = noisy.amplitude_drift_stderr.unwrap();
        assert!(noisy.amplitude_drift > 0.03 && noisy.amplitude_drift < 2.0 * e);
        assert!(noisy.steady, "{noisy:?}");
        // Below 3 % is steady whatever the error.
        assert!(state(&[1.0, 1.0, 1.0, 1.02, 1.02, 1.02]).steady);
    }

    #[test]
    fn the_cycles_error_is_corrected_for_their_correlation() {
        // Amplitudes as an AR(1) series `x_i = ρ x_{i−1} + ε_i` with ρ = 0.8 (a mode that rings
        // for several cycles): τ_int = (1 + ρ) / (2 (1 − ρ)) = 4.5, so the error of the mean is
        // √(2 τ_int) = 3 times the independent-samples one (measured: 2.64, the estimator's window
        // bias). Tolerance ±35 % on 400 cycles; with the errors as if independent it is 1.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x = 0.0;
        let amps: Vec<f64> = (0..400)
            .map(|_| {
                x = 0.8 * x + 0.01 * uniform();
                1.0 + x
            })
            .collect();
        let n = amps.len() as f64;
        let mean = amps.iter().sum::<f64>() / n;
        let iid = (amps.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        let ratio = state(&amps).amplitude_stderr / iid;
        assert!((ratio / 3.0 - 1.0).abs() < 0.35, "ratio {ratio}");
    }
}
