//! The ring-down: the free decay of the mode with the damper, its envelope and its fits.

use std::f64::consts::TAU;

use crate::config::design::Design;
use crate::core::mode::{Mode, ModeState};
use crate::core::scene::Model;
use crate::core::simulation::Simulation;
use crate::core::CoreError;

use super::{RingDown, RINGDOWN_SAMPLES_PER_PERIOD};
use crate::run::dimension::RunSpace;
use crate::run::error::RunError;
use crate::run::plan::{initial_scene, RunPlan};

/// The ring-down: the bed settles in the fixed box for the bed's settling cycles
/// ([`crate::config::design::ResponseSettings::bed_settle_cycles`]) of natural periods, then
/// the mode is released with the velocity `2π f_n A` at `X = 0` (no wall jumps into the bed).
pub(super) fn ring_down<S: RunSpace>(
    design: &Design,
    run_plan: &RunPlan<S>,
    model: Model<S>,
    bare: Mode,
) -> Result<(RingDown, u64), CoreError> {
    let dt = run_plan.timestep.dt;
    let f_n = design.mechanism.frequency;
    let per_period = ((1.0 / f_n) / dt).round().max(1.0) as u64;
    let mut scene = initial_scene(run_plan).map_err(|e| match e {
        RunError::Setting { core, .. } | RunError::Stopped { core } => core,
        other => CoreError::InvalidMode {
            reason: other.to_string(),
        },
    })?;
    let settle = per_period * design.response.bed_settle_cycles() as u64;
    let mut fixed = Simulation::new(model, dt, &scene, run_plan.limits)?;
    run_plan.apply_threads(&mut fixed)?;
    fixed.run(&mut scene, settle, &mut ())?;
    let a0 = design.mechanism.amplitude;
    let v0 = TAU * f_n * a0;
    let mut sim = Simulation::coupled(
        model,
        dt,
        &scene,
        run_plan.limits,
        bare,
        ModeState::at(0.0, v0),
    )?;
    run_plan.apply_threads(&mut sim)?;
    let cycles = design.response.ringdown_cycles as u64;
    let every = (per_period / RINGDOWN_SAMPLES_PER_PERIOD as u64).max(1);
    let t0 = scene.time;
    let (mut time, mut displacement) = (vec![0.0], vec![0.0]);
    let (mut env_t, mut env) = (vec![], vec![]);
    let (mut prev_v, mut prev_x): (f64, f64) = (v0, 0.0);
    for k in 1..=per_period * cycles {
        sim.step(&mut scene)?;
        let s = sim.mode().expect("coupled").1;
        let t = scene.time - t0;
        if prev_v > 0.0 && s.velocity <= 0.0 && prev_x.max(s.position) > 0.0 {
            env_t.push(t);
            env.push(prev_x.max(s.position));
        }
        if k % every == 0 {
            time.push(t);
            displacement.push(s.position);
        }
        prev_v = s.velocity;
        prev_x = s.position;
    }
    // Both fits over the same window, the decay itself: the peaks until the envelope first falls
    // below `DECAY_FLOOR` of its largest value (the tail beyond, at the bare mode's slow rate or
    // in the noise, would pull a straight line off the decay and favour neither fairly).
    let top = env.iter().copied().fold(0.0, f64::max);
    let n = env
        .iter()
        .position(|&v| v < DECAY_FLOOR * top)
        .unwrap_or(env.len())
        .max(3.min(env.len()));
    let linear_fit = fit_linear(&env_t[..n], &env[..n]);
    let exponential_fit = fit_exponential(&env_t[..n], &env[..n]);
    let better_fit = if linear_fit.2 <= exponential_fit.2 {
        "linear"
    } else {
        "exponential"
    };
    Ok((
        RingDown {
            initial_amplitude: a0,
            time,
            displacement,
            envelope_time: env_t,
            envelope: env,
            linear_fit,
            exponential_fit,
            better_fit,
        },
        settle + per_period * cycles,
    ))
}

/// Weighted least squares `y = a + s t` with weights `w`: `(a, s)`.
fn least_squares(t: &[f64], y: &[f64], w: &[f64]) -> (f64, f64) {
    let n: f64 = w.iter().sum();
    if t.len() < 2 || n <= 0.0 {
        return (y.first().copied().unwrap_or(0.0), 0.0);
    }
    let mt = t.iter().zip(w).map(|(a, w)| a * w).sum::<f64>() / n;
    let my = y.iter().zip(w).map(|(a, w)| a * w).sum::<f64>() / n;
    let sxy: f64 = (0..t.len()).map(|i| w[i] * (t[i] - mt) * (y[i] - my)).sum();
    let sxx: f64 = (0..t.len()).map(|i| w[i] * (t[i] - mt).powi(2)).sum();
    let s = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (my - s * mt, s)
}

fn rms(t: &[f64], y: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    if t.is_empty() {
        return 0.0;
    }
    (t.iter()
        .zip(y)
        .map(|(a, b)| (b - f(*a)).powi(2))
        .sum::<f64>()
        / t.len() as f64)
        .sqrt()
}

/// Fraction of the envelope's largest peak below which the ring-down's fits stop.
pub const DECAY_FLOOR: f64 = 0.05;

/// The envelope's linear fit `A₀ − r t`: `(A₀, r, RMS residual)`, over the peaks given (the
/// caller gives the decaying part only; a linear decay stops at zero).
pub fn fit_linear(t: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (a, s) = least_squares(t, y, &vec![1.0; t.len()]);
    (a, -s, rms(t, y, |x| (a + s * x).max(0.0)))
}

/// The envelope's exponential fit `A₀ e^{−σ t}` (least squares on `ln y` weighted by `y²`, which
/// is least squares on `y` to first order, so the small tail does not rule the fit):
/// `(A₀, σ, RMS residual in y)`.
pub fn fit_exponential(t: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let ln: Vec<f64> = y.iter().map(|v| v.max(1e-300).ln()).collect();
    let w: Vec<f64> = y.iter().map(|v| v * v).collect();
    let (a, s) = least_squares(t, &ln, &w);
    let a0 = a.exp();
    (a0, -s, rms(t, y, |x| a0 * (s * x).exp()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_tell_a_linear_from_an_exponential_decay() {
        let t: Vec<f64> = (0..30).map(|k| 0.1 * k as f64).collect();
        let lin: Vec<f64> = t.iter().map(|x| 0.01 - 0.003 * x).collect();
        let exp: Vec<f64> = t.iter().map(|x| 0.01 * (-0.8 * x).exp()).collect();
        let (a, r, res) = fit_linear(&t, &lin);
        assert!((a - 0.01).abs() < 1e-12 && (r - 0.003).abs() < 1e-12 && res < 1e-12);
        assert!(fit_exponential(&t, &lin).2 > 10.0 * res.max(1e-9));
        let (a, s, res) = fit_exponential(&t, &exp);
        assert!((a - 0.01).abs() < 1e-12 && (s - 0.8).abs() < 1e-9 && res < 1e-12);
        assert!(fit_linear(&t, &exp).2 > 1e-5);
    }
}
