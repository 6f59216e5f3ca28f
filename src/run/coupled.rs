//! The damper on its mode (README "damper response"): the box as the degree of freedom of the
//! design's eigenmode ([`crate::core::mode`]), driven by a harmonic force. A stepped-sine sweep
//! of steady states around `f_n` gives the frequency response with the damper; without it the
//! mode is linear and its response analytic (the empty coupled run equals it within 1 %,
//! `tests/coupled_mode.rs`). A ring-down from an initial amplitude gives the free decay, its
//! envelope and the better of a linear and an exponential fit.
//!
//! Per steady state the first harmonic of `X` against the force, `X̂` (`X = Im(X̂ e^{iθ})`,
//! `F(t) = Im(F e^{iθ})`), gives the force the grains put on the box, `D̂ = K_d X̂` with
//! `K_d = (k − M ω² + i c ω) − F/X̂`: apparent (added) mass `m_a = Re K_d / ω²` (a mass `m`
//! riding rigidly on the box gives `m`), damper damping `c_d = −Im K_d / ω` and the loss
//! factor of mode and damper `η = (c + c_d) ω / k` (`2 ζ` for viscous damping).
//! Each is computed per measured cycle; the error is the standard error over the cycles.

use std::f64::consts::TAU;
use std::time::Instant;

use crate::config::design::Design;
use crate::core::drive::{Direction, Drive};
use crate::core::mode::{Mode, ModeState};
use crate::core::scene::{Model, Scene};
use crate::core::simulation::Simulation;
use crate::core::CoreError;

use super::error::RunError;
use super::plan::{initial_scene, plan_in};

/// Relative drift of the amplitude between the halves of the measured cycles above which a
/// steady state is flagged (the run layer's 3 % rule for `Σ m v²`).
pub const STEADY_AMPLITUDE_DRIFT: f64 = 0.03;
/// Samples per natural period of the ring-down series.
pub const RINGDOWN_SAMPLES_PER_PERIOD: usize = 32;
/// Points of the analytic curve without the damper.
pub const BARE_CURVE_POINTS: usize = 201;

/// One steady state of the sweep with the damper.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SteadyState {
    /// Drive frequency [Hz].
    pub frequency: f64,
    /// Amplitude with the damper, half the peak-to-peak of `X` per cycle, mean [m].
    pub amplitude: f64,
    /// Its standard error over the measured cycles [m].
    pub amplitude_stderr: f64,
    /// Amplitude of the bare mode at this frequency (analytic) [m].
    pub amplitude_without: f64,
    /// Apparent (added) mass of the damper `m_a` [kg].
    pub added_mass: f64,
    /// Its standard error [kg].
    pub added_mass_stderr: f64,
    /// Loss factor of mode and damper `η = (c + c_d) ω / k` [-].
    pub loss_factor: f64,
    /// Its standard error [-].
    pub loss_factor_stderr: f64,
    /// Relative change of the amplitude between the halves of the measured cycles [-].
    pub amplitude_drift: f64,
    /// Whether the drift is within [`STEADY_AMPLITUDE_DRIFT`].
    pub steady: bool,
    /// Amplitude the describing function predicts here [m].
    pub amplitude_predicted: f64,
}

/// One prescribed-motion run of the describing function: the box moved as `A sin(2π f_n t)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DescribingPoint {
    /// Amplitude `A` [m].
    pub amplitude: f64,
    /// Apparent mass `m_a(A) = Re K_d / ω²` [kg].
    pub added_mass: f64,
    /// Its standard error over the measured cycles [kg].
    pub added_mass_stderr: f64,
    /// Damper damping `c_d(A) = −Im K_d / ω` [N s/m].
    pub damping: f64,
    /// Its standard error [N s/m].
    pub damping_stderr: f64,
    /// Added damping ratio `ζ(A) = c_d / (2 M ω_n)` [-].
    pub zeta: f64,
}

/// The free decay with the damper.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RingDown {
    /// Initial amplitude `A₀` [m] (given as the velocity `2π f_n A₀` at `X = 0`).
    pub initial_amplitude: f64,
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Box offset `X` at those times [m].
    pub displacement: Vec<f64>,
    /// Times of the positive peaks [s].
    pub envelope_time: Vec<f64>,
    /// The positive peaks of `X` [m].
    pub envelope: Vec<f64>,
    /// Linear fit `A₀ − r t` of the envelope: `(A₀ [m], r [m/s], RMS residual [m])`.
    pub linear_fit: (f64, f64, f64),
    /// Exponential fit `A₀ e^{−σ t}`: `(A₀ [m], σ [1/s], RMS residual [m])`.
    pub exponential_fit: (f64, f64, f64),
    /// "linear" or "exponential": the fit with the smaller RMS residual.
    pub better_fit: &'static str,
}

/// The coupled response of a design.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CoupledResponse {
    /// The mode's axis.
    pub direction: Direction,
    /// Natural frequency `f_n` of the bare mode [Hz].
    pub natural_frequency: f64,
    /// Modal mass `M` [kg].
    pub modal_mass: f64,
    /// Modal damping ratio `ζ_s` of the bare mode [-].
    pub modal_damping: f64,
    /// Force amplitude `F` [N].
    pub force: f64,
    /// Mass of the grains [kg].
    pub grain_mass: f64,
    /// The steady states, in sweep order (upwards).
    pub steady_states: Vec<SteadyState>,
    /// The bare mode's analytic response on a fine grid: (frequency [Hz], amplitude [m]).
    pub bare_curve: Vec<(f64, f64)>,
    /// Peak of the bare mode (analytic) [m].
    pub peak_without: f64,
    /// Largest swept amplitude with the damper [m] and its frequency [Hz].
    pub peak_with: (f64, f64),
    /// `peak_without / peak_with` [-] (over several seeds: the mean of each seed's).
    pub peak_reduction: f64,
    /// Its stated error [-]: one seed, from the peak amplitude's error over the measured cycles;
    /// several, the larger of the seeds' spread (t-scaled) and the within-seed errors.
    pub peak_reduction_stderr: f64,
    /// Each seed's peak reduction, in seed order [-].
    pub peak_reduction_per_seed: Vec<f64>,
    /// The between-seed part of its error (`None` for one seed) [-].
    pub peak_reduction_stderr_seeds: Option<f64>,
    /// The seeds (`run.seed`, `run.seed + 1`, …); the ring-down is the first seed's.
    pub seeds: Vec<u64>,
    /// The free decay.
    pub ringdown: RingDown,
    /// The describing function: prescribed-motion runs at `f_n`, by amplitude.
    pub describing: Vec<DescribingPoint>,
    /// Its prediction of the response with the damper on the fine grid: (frequency [Hz],
    /// amplitude [m]).
    pub predicted_curve: Vec<(f64, f64)>,
    /// Largest relative difference between predicted and simulated amplitude over the steady
    /// states whose amplitude lies within the describing function's amplitudes [-].
    pub prediction_max_rel_error: Option<f64>,
    /// Time step [s].
    pub dt: f64,
    /// Steps taken, sweep and ring-down [-].
    pub steps: u64,
    /// Wall time [s].
    pub wall_time: f64,
}

impl CoupledResponse {
    /// The steady state at the peak with the damper.
    pub fn at_peak(&self) -> &SteadyState {
        self.steady_states
            .iter()
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .expect("a sweep has at least 3 frequencies")
    }
}

/// The bare mode of the design: `M` from `mechanism.modal_mass`, `f_n` the mechanism's
/// frequency, `ζ_s` and `F` from `[response]` (`F = 2 ζ_s k A` unless given).
pub fn bare_mode(design: &Design) -> Result<(Mode, f64), RunError> {
    let m = &design.mechanism;
    let setting = |core| RunError::Setting {
        key: "mechanism.modal_mass",
        core,
    };
    let mass = m.modal_mass.ok_or_else(|| {
        setting(CoreError::InvalidMode {
            reason: "damper response needs mechanism.modal_mass (kg), the mass of the mode"
                .to_string(),
        })
    })?;
    let r = &design.response;
    let mode = Mode::new(mass, m.frequency, r.modal_damping, m.direction).map_err(setting)?;
    let force = r
        .force
        .unwrap_or(2.0 * r.modal_damping.max(1e-3) * mode.stiffness * m.amplitude);
    Ok((mode, force))
}

/// The swept frequencies: `frequencies` evenly from `(1 − band) f_n` to `(1 + band) f_n`.
pub fn sweep_frequencies(design: &Design) -> Vec<f64> {
    let r = &design.response;
    let f_n = design.mechanism.frequency;
    let n = r.frequencies;
    (0..n)
        .map(|i| f_n * (1.0 - r.band + 2.0 * r.band * i as f64 / (n - 1) as f64))
        .collect()
}

/// What the sweep needs of a design: its plan, the model with the box held by the mode, the
/// initial bed, the bare mode loaded with the grains' weight (vertical) and the force.
struct Setup {
    run_plan: super::RunPlan,
    model: Model,
    scene: Scene,
    bare: Mode,
    force: f64,
}

impl Setup {
    fn of(design: &Design) -> Result<Setup, RunError> {
        let (bare, force) = bare_mode(design)?;
        let run_plan = plan_in::<crate::core::plane::Plane>(design)?;
        let model = Model {
            drive: Drive::Fixed,
            ..run_plan.model
        };
        let scene = initial_scene(&run_plan)?;
        let preload = match bare.direction {
            Direction::Vertical => scene.particles.total_mass() * design.gravity,
            Direction::Horizontal => 0.0,
        };
        Ok(Setup {
            bare: bare.with_preload(preload),
            run_plan,
            model,
            scene,
            force,
        })
    }
}

/// The stepped-sine sweep with the damper: the steady states at `freqs` (upwards, each frequency
/// continuing the previous state, the force keeping its phase), and the steps taken;
/// `progress(i)` after the `i`-th frequency.
fn sweep(
    design: &Design,
    setup: &mut Setup,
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
        let per_cycle = ((1.0 / f) / dt).round().max(1.0) as u64;
        let settle = r.settle_cycles * if i == 0 { 2 } else { 1 };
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

/// Runs the sweep, the ring-down and the describing function of `design` on its seed;
/// `progress(done, total)` after each stage.
fn raw_response(design: &Design, mut progress: impl FnMut(usize, usize)) -> Result<Raw, RunError> {
    let mut setup = Setup::of(design)?;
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
    let peak = raw
        .states
        .iter()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .expect("at least 3 frequencies");
    let q = bare_peak(&raw.bare, raw.force) / peak.amplitude;
    let q_err = q * peak.amplitude_stderr / peak.amplitude;
    Ok(assemble(
        design,
        raw,
        (q, q_err, vec![q], None),
        vec![design.run.seed],
        start.elapsed().as_secs_f64(),
    ))
}

/// The response over `seeds ≥ 1` seeds (README "damper response", seed ensembles), in parallel
/// ([`super::par_seeds`]): per frequency the amplitude, added mass and loss factor are the mean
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
    let (seed_list, raws, _) = super::par_seeds(design, seeds, |k, d| {
        raw_response(d, |a, b| {
            if k == 0 {
                progress(a, b)
            }
        })
    })?;
    let combine = |f: &dyn Fn(&Raw) -> (f64, f64)| -> (f64, f64, Option<f64>) {
        let (v, e): (Vec<f64>, Vec<Option<f64>>) = raws
            .iter()
            .map(|r| {
                let (v, e) = f(r);
                (v, Some(e))
            })
            .unzip();
        let m = super::SeedMean::of(&v, &e);
        (
            m.mean.unwrap_or(f64::NAN),
            m.stderr.unwrap_or(0.0),
            m.stderr_seeds,
        )
    };
    let per_seed_q: Vec<(f64, f64)> = raws
        .iter()
        .map(|r| {
            let p = r
                .states
                .iter()
                .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
                .expect("at least 3 frequencies");
            let q = bare_peak(&r.bare, r.force) / p.amplitude;
            (q, q * p.amplitude_stderr / p.amplitude)
        })
        .collect();
    let (q, q_err, q_seeds) = {
        let (v, e): (Vec<f64>, Vec<Option<f64>>) =
            per_seed_q.iter().map(|&(q, e)| (q, Some(e))).unzip();
        let m = super::SeedMean::of(&v, &e);
        (
            m.mean.unwrap_or(f64::NAN),
            m.stderr.unwrap_or(0.0),
            m.stderr_seeds,
        )
    };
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
    let peak = states
        .iter()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .expect("at least 3 frequencies");
    CoupledResponse {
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

/// A peak of the mode with the damper under the design's force, over the swept frequencies
/// (`sweep_frequencies`): the describing function's prediction or the coupled sweep's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Largest amplitude over the swept frequencies [m].
    pub amplitude: f64,
    /// Its standard error [m]: for a prediction from the describing points' errors (each of
    /// `m_a`, `c_d` shifted by its error, in quadrature); for a sweep over the measured cycles.
    pub amplitude_stderr: f64,
    /// The frequency of the largest amplitude [Hz].
    pub frequency: f64,
    /// The bare mode's analytic resonance peak under the same force [m].
    pub amplitude_without: f64,
    /// Whether every swept state is steady (a prediction is).
    pub steady: bool,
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
/// over the sweep's frequencies: the search of `damper design`'s coupled objective. Costs the
/// six prescribed-motion runs of [`describing_function`], no coupled run.
pub fn predict_peak(design: &Design) -> Result<(Peak, Vec<DescribingPoint>), RunError> {
    let start = Instant::now();
    let setup = Setup::of(design)?;
    let (bare, force) = (setup.bare, setup.force);
    let (df, _) = describing_function(design, &setup.run_plan, &bare)
        .map_err(|core| RunError::Stopped { core })?;
    let freqs = sweep_frequencies(design);
    let (amplitude, frequency) = predicted_peak(&bare, force, &df, &freqs);
    // Each of m_a(A) and c_d(A) shifted by ± its error at every amplitude: half the change of
    // the peak, in quadrature.
    let shifted = |dm: f64, dc: f64| -> Vec<DescribingPoint> {
        df.iter()
            .map(|p| DescribingPoint {
                added_mass: p.added_mass + dm * p.added_mass_stderr,
                damping: p.damping + dc * p.damping_stderr,
                ..*p
            })
            .collect()
    };
    let half = |a: &[DescribingPoint], b: &[DescribingPoint]| {
        0.5 * (predicted_peak(&bare, force, a, &freqs).0
            - predicted_peak(&bare, force, b, &freqs).0)
    };
    let e_m = half(&shifted(1.0, 0.0), &shifted(-1.0, 0.0));
    let e_c = half(&shifted(0.0, 1.0), &shifted(0.0, -1.0));
    Ok((
        Peak {
            amplitude,
            amplitude_stderr: e_m.hypot(e_c),
            frequency,
            amplitude_without: bare_peak(&bare, force),
            steady: true,
            wall_time: start.elapsed().as_secs_f64(),
        },
        df,
    ))
}

/// The coupled sweep's peak of `design` (one bed: the design's seed), without the ring-down and
/// the describing function: the confirmation of `damper design`'s coupled objective.
pub fn sweep_peak(design: &Design) -> Result<(Peak, Vec<SteadyState>), RunError> {
    let start = Instant::now();
    let mut setup = Setup::of(design)?;
    let (states, _) = sweep(design, &mut setup, &sweep_frequencies(design), |_| {})?;
    let peak = states
        .iter()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .expect("a sweep has at least 3 frequencies");
    Ok((
        Peak {
            amplitude: peak.amplitude,
            amplitude_stderr: peak.amplitude_stderr,
            frequency: peak.frequency,
            amplitude_without: bare_peak(&setup.bare, setup.force),
            steady: states.iter().all(|s| s.steady),
            wall_time: start.elapsed().as_secs_f64(),
        },
        states,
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
    let (bare, force) = bare_mode(design)?;
    let run_plan = plan_in::<crate::core::plane::Plane>(design)?;
    let dt = run_plan.timestep.dt;
    let z = bare.damping_ratio();
    let f = bare.natural_omega() * (1.0 - 2.0 * z * z).max(0.0).sqrt() / TAU;
    let mode = bare.forced(force, f, 0.0);
    let model = Model {
        drive: Drive::Fixed,
        ..run_plan.model
    };
    let mut scene = Scene::new(crate::core::particles::Particles::new());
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

/// The bare mode's resonance peak `F / (c ω_d')` at `ω = ω_n √(1 − 2ζ²)` [m] (analytic).
pub fn bare_peak(bare: &Mode, force: f64) -> f64 {
    let z = bare.damping_ratio();
    let w = bare.natural_omega() * (1.0 - 2.0 * z * z).max(0.0).sqrt();
    bare.forced(force, w / TAU, 0.0).linear_steady_state().0
}

/// What one measured cycle leaves: half the peak-to-peak of `X` [m] and the first harmonic
/// `X̂ = a + i b` of `X = a sin θ + b cos θ`, `θ` the force's phase [m].
#[derive(Debug, Clone, Copy)]
struct Cycle {
    amplitude: f64,
    harmonic: (f64, f64),
}

fn measure_cycle(
    sim: &mut Simulation,
    scene: &mut Scene,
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
fn mean_stderr(v: &[f64]) -> (f64, f64) {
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

/// Fractions of the describing function's top amplitude ([`describing_top`]) of its runs.
pub const DESCRIBING_FRACTIONS: [f64; 6] = [0.05, 0.15, 0.3, 0.5, 0.75, 1.0];

/// The describing function's largest amplitude [m]: the mechanism's amplitude `A`, or the bare
/// mode's resonance peak under the force when that is larger (a force given in `[response]` may
/// drive the mode beyond `A`; with the default force the two are equal to `O(ζ_s²)`).
pub fn describing_top(design: &Design, bare: &Mode) -> f64 {
    let force = bare_mode(design).map_or(0.0, |(_, f)| f);
    design.mechanism.amplitude.max(bare_peak(bare, force))
}

/// The describing function of the damper at `f_n`: for each amplitude the box is moved as
/// `A sin(ω_n t)` (the drive of `damper simulate`, ramped in over the first cycles), and per
/// measured cycle the first harmonic of the grains' force on the box, `D̂ = K_d X̂`, gives
/// `m_a(A)` and `c_d(A)` (module docs).
pub fn describing_function(
    design: &Design,
    run_plan: &super::RunPlan,
    bare: &Mode,
) -> Result<(Vec<DescribingPoint>, u64), CoreError> {
    let f = design.mechanism.frequency;
    let w = TAU * f;
    let dt = run_plan.timestep.dt;
    let per = ((1.0 / f) / dt).round().max(1.0) as u64;
    let r = &design.response;
    let (settle, measure) = (r.settle_cycles as u64, r.measure_cycles);
    let mut out = vec![];
    let mut steps = 0;
    for frac in DESCRIBING_FRACTIONS {
        let a = frac * describing_top(design, bare);
        let model = Model {
            drive: Drive::sinusoidal(f, a)
                .with_ramp(2.0 / f)
                .along(bare.direction),
            ..run_plan.model
        };
        let mut scene = initial_scene(run_plan).map_err(|e| CoreError::InvalidMode {
            reason: e.to_string(),
        })?;
        let mut sim = Simulation::new(model, dt, &scene, run_plan.limits)?;
        sim.run(&mut scene, per * settle, &mut ())?;
        let (mut masses, mut dampings) = (vec![], vec![]);
        for _ in 0..measure {
            // D = −wall_force; X = a sin θ; D̂ = p + i q with D = p sin θ + q cos θ.
            let (mut p, mut q) = (0.0, 0.0);
            for _ in 0..per {
                let rec = *sim.step(&mut scene)?;
                let theta = w * scene.time;
                p -= rec.sums.wall_force * theta.sin() * dt;
                q -= rec.sums.wall_force * theta.cos() * dt;
            }
            let period = per as f64 * dt;
            let (p, q) = (2.0 * p / period, 2.0 * q / period);
            // K_d = D̂ / X̂ with X̂ = a (real).
            masses.push(p / a / (w * w));
            dampings.push(-(q / a) / w);
        }
        steps += per * (settle + measure as u64);
        let (added_mass, added_mass_stderr) = mean_stderr(&masses);
        let (damping, damping_stderr) = mean_stderr(&dampings);
        out.push(DescribingPoint {
            amplitude: a,
            added_mass,
            added_mass_stderr,
            damping,
            damping_stderr,
            zeta: damping / (2.0 * bare.mass * bare.natural_omega()),
        });
    }
    Ok((out, steps))
}

/// `(m_a, c_d)` at amplitude `x`, interpolated linearly between the describing points and held
/// at the end values outside them.
fn describing_at(df: &[DescribingPoint], x: f64) -> (f64, f64) {
    let first = df[0];
    let last = df[df.len() - 1];
    if x <= first.amplitude {
        return (first.added_mass, first.damping);
    }
    if x >= last.amplitude {
        return (last.added_mass, last.damping);
    }
    let k = df
        .iter()
        .position(|d| d.amplitude >= x)
        .unwrap_or(df.len() - 1);
    let (lo, hi) = (df[k - 1], df[k]);
    let s = (x - lo.amplitude) / (hi.amplitude - lo.amplitude);
    (
        lo.added_mass + s * (hi.added_mass - lo.added_mass),
        lo.damping + s * (hi.damping - lo.damping),
    )
}

/// The amplitude the describing function predicts at `f` [Hz]: the largest `X` with
/// `X |k − (M + m_a(X)) ω² + i (c + c_d(X)) ω| = F` (the upper branch where several solve it).
pub fn predict(bare: &Mode, force: f64, df: &[DescribingPoint], f: f64) -> f64 {
    if df.is_empty() {
        return f64::NAN;
    }
    let w = TAU * f;
    let residual = |x: f64| {
        let (ma, cd) = describing_at(df, x);
        let re = bare.stiffness - (bare.mass + ma) * w * w;
        let im = (bare.damping + cd) * w;
        x * re.hypot(im) - force
    };
    let top = 10.0 * force / bare.stiffness.max(1e-300) / bare.damping_ratio().max(1e-3);
    let n = 2000;
    let grid = |k: usize| top * (1e-6f64).powf(1.0 - k as f64 / n as f64);
    let mut root = f64::NAN;
    for k in (0..n).rev() {
        let (a, b) = (grid(k), grid(k + 1));
        if residual(a) <= 0.0 && residual(b) > 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if residual(mid) <= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            root = 0.5 * (lo + hi);
            break;
        }
    }
    root
}

/// The ring-down: the bed settles in the fixed box for `settle_cycles` natural periods, then
/// the mode is released with the velocity `2π f_n A` at `X = 0` (no wall jumps into the bed).
fn ring_down(
    design: &Design,
    run_plan: &super::RunPlan,
    model: Model,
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
    let settle = per_period * design.response.settle_cycles as u64;
    let mut fixed = Simulation::new(model, dt, &scene, run_plan.limits)?;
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
