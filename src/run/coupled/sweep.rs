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
