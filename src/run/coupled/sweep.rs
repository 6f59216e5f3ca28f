//! The stepped-sine sweep: steady states per frequency, each measured over whole cycles.

use std::f64::consts::TAU;

use crate::config::design::Design;
use crate::core::mode::{Mode, ModeState};
use crate::core::scene::Scene;
use crate::core::simulation::Simulation;
use crate::core::CoreError;

use super::setup::Setup;
use super::{SteadyState, STEADY_AMPLITUDE_DRIFT};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;

/// The stepped-sine sweep with the damper: the steady states at `freqs` (upwards, each frequency
/// continuing the previous state, the force keeping its phase), and the steps taken;
/// `progress(i)` after the `i`-th frequency.
pub(super) fn sweep<S: RunSpace>(
    design: &Design,
    setup: &mut Setup<S>,
    freqs: &[f64],
    mut progress: impl FnMut(usize),
) -> Result<(Vec<SteadyState>, u64), RunError> {
    let stopped = |core| RunError::Stopped { core };
    let (bare, force, dt) = (setup.bare, setup.force, setup.run_plan.timestep.dt);
    let r = &design.response;
    let scene = &mut setup.scene;
    let mut state = ModeState::default();
    let mut phase = 0.0;
    let mut steps = 0u64;
    let mut states = Vec::with_capacity(freqs.len());
    for (i, &f) in freqs.iter().enumerate() {
        let mode = bare.forced(force, f, phase);
        let mut sim =
            Simulation::coupled(setup.model, dt, scene, setup.run_plan.limits, mode, state)
                .map_err(stopped)?;
        setup.run_plan.apply_threads(&mut sim).map_err(stopped)?;
        let per_cycle = ((1.0 / f) / dt).round().max(1.0) as u64;
        let settle = r.sweep_settle_cycles() * if i == 0 { 2 } else { 1 };
        sim.run(scene, per_cycle * settle as u64, &mut ())
            .map_err(stopped)?;
        let mut cycles = Vec::with_capacity(r.measure_cycles);
        for _ in 0..r.measure_cycles {
            cycles.push(measure_cycle(&mut sim, scene, &mode, per_cycle).map_err(stopped)?);
        }
        steps += per_cycle * (settle + r.measure_cycles) as u64;
        states.push(steady_state(&bare, force, f, &cycles));
        let s = sim.mode().expect("coupled").1;
        state = ModeState::at(s.position, s.velocity);
        // The force continues its phase at the next frequency.
        let t = scene.time;
        phase = (TAU * f * t + phase) - TAU * freqs.get(i + 1).copied().unwrap_or(f) * t;
        progress(i + 1);
    }
    Ok((states, steps))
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

/// Mean and standard error of the mean [-].
pub(super) fn mean_stderr(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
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
    let drift = if half >= 1 {
        let first = amps[..half].iter().sum::<f64>() / half as f64;
        let second = amps[amps.len() - half..].iter().sum::<f64>() / half as f64;
        (second - first) / amplitude
    } else {
        0.0
    };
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
        steady: drift.abs() <= STEADY_AMPLITUDE_DRIFT,
        amplitude_predicted: f64::NAN,
    }
}
