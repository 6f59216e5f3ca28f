//! Runs a design point: builds the core's model and initial state from a validated [`Design`],
//! plans the time step, discards the transient, measures, and times it all.

use std::time::Instant;

use crate::core::container::Container;
use crate::core::drive::Drive;
use crate::core::init::{bed_height, random_bed, InitialState};
use crate::core::limits::Limits;
use crate::core::measure::Measurement;
use crate::core::observe::{CycleRecord, CycleRecorder, Observer, VelocityField};
use crate::core::record::StepRecord;
use crate::core::restitution::hertz_max_compression;
use crate::core::scene::{Model, Scene};
use crate::core::simulation::Simulation;
use crate::core::timestep::{plan as plan_dt, shortest_contact, TimeStep};
use crate::core::CoreError;
use crate::format::duration;

use crate::config::design::Design;
use serde::{Deserialize, Serialize};

/// Samples of the velocity field per driving cycle.
pub const FIELD_SAMPLES_PER_CYCLE: u64 = 32;
/// Speed of the core assumed in run-time estimates (README "Benchmark": 3–6e7 on one core).
pub const NOMINAL_PARTICLE_STEPS_PER_SECOND: f64 = 3e7;

/// Everything needed to run one design point, derived from the design.
#[derive(Debug, Clone)]
pub struct RunPlan {
    /// The physics.
    pub model: Model,
    /// The random initial state.
    pub initial: InitialState,
    /// The time step and how it was chosen.
    pub timestep: TimeStep,
    /// Steps per driving cycle.
    pub steps_per_cycle: u64,
    /// Cycles discarded.
    pub cycles_skip: usize,
    /// Cycles measured.
    pub cycles_avg: usize,
    /// Velocity field grid (columns, rows, height [m]), if sampled.
    pub field: Option<(usize, usize, f64)>,
    /// Limits that stop the run.
    pub limits: Limits,
    /// Relative error of `b` to reach by averaging more cycles, if any.
    pub tolerance: Option<f64>,
    /// With a tolerance: most averaged cycles.
    pub max_cycles: usize,
    /// With a tolerance: wall-clock budget of the averaging [s].
    pub max_wall_time: Option<f64>,
    /// Most time steps the run may take.
    pub max_steps: u64,
    /// Pre-flight estimate of the largest compression over the smallest radius: elastic Hertz
    /// head-on impact at the planned impact speed, grain pair and grain on wall.
    pub overlap_estimate: f64,
}

impl RunPlan {
    /// Total steps of the run.
    pub fn total_steps(&self) -> u64 {
        self.steps_per_cycle * (self.cycles_skip + self.cycles_avg) as u64
    }
}

/// Derives the run plan: the model, the initial state, and `dt` from the Hertz time of the
/// lightest pair at twice the largest expected impact speed (the drive's `Aω`, three times the
/// initial rms speed, or the fall from the top of the initial region, whichever is largest).
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x <= y)` also refuses NaN
pub fn plan(design: &Design) -> Result<RunPlan, CoreError> {
    let d = &design.damper;
    let m = &design.mechanism;
    let drive =
        Drive::sinusoidal(m.frequency, m.amplitude).with_ramp(design.run.ramp_cycles / m.frequency);
    let container = Container {
        length: d.box_length,
        height: d.box_height,
    };
    let bed = bed_height(d.grains, d.radius, d.radius_spread, d.box_length);
    let region = match d.box_height {
        Some(h) => (2.0 * bed).min(h),
        None => 2.0 * bed,
    };
    let initial = InitialState {
        grains: d.grains,
        radius: d.radius,
        radius_spread: d.radius_spread,
        density: d.density,
        region_height: region,
        speed: design.run.initial_speed,
        seed: design.run.seed,
    };
    // Pre-flight 0: the grains must fit the box when scattered for the start.
    random_bed(&container, &initial).map_err(with_keys)?;
    let fall = (2.0 * design.gravity * region).sqrt();
    let impact = drive
        .velocity_amplitude()
        .max(3.0 * design.run.initial_speed)
        .max(fall);
    let r_min = d.radius * (1.0 - d.radius_spread);
    let contact = shortest_contact(&d.grain_law, &d.wall_law, r_min, d.density, 2.0 * impact);
    let timestep = plan_dt(
        contact,
        2.0 * impact,
        design.run.steps_per_contact,
        design.run.dt,
        drive.period(),
    )
    .map_err(with_keys)?;
    // Pre-flight 1: the compression of the planned impacts must stay within run.max_overlap.
    let m_min = crate::core::particles::sphere_mass(r_min, d.density);
    let xi_pair = hertz_max_compression(d.grain_law.y_star, 0.5 * r_min, 0.5 * m_min, 2.0 * impact);
    let xi_wall = hertz_max_compression(d.wall_law.y_star, r_min, m_min, 2.0 * impact);
    let overlap_estimate = xi_pair.max(xi_wall) / r_min;
    let limit = design.run.max_overlap;
    if !(overlap_estimate <= limit) {
        let k_ok = limit / overlap_estimate; // ξ ∝ (v²/Y*)^{2/5}
        return Err(CoreError::Refused(format!(
            "the grains would leave the contact model: at the planned impact speed of {:.3} m/s (twice the largest of Aω, \
             3 × the initial rms speed and the fall speed) a head-on Hertz collision of the smallest grains (radius {r_min:.3e} m, \
             Y* = {:.3e} Pa{}) compresses them by about {overlap_estimate:.2} of their radius, above run.max_overlap = {limit}. \
             Lower Aω (and run.initial_speed) so that the impact speed is at most about {:.3} m/s, use stiffer grains{}, \
             or (outside the Hertz range, at your risk) raise run.max_overlap (at most {})",
            2.0 * impact,
            d.grain_law.y_star.min(d.wall_law.y_star),
            if d.softening != 1.0 { format!(", softened by {}", d.softening) } else { String::new() },
            2.0 * impact * k_ok.powf(1.25),
            if d.softening > 1.0 { " or less softening" } else { "" },
            crate::core::limits::MAX_OVERLAP_GEOMETRIC
        )));
    }
    // Pre-flight 2: the step count must stay within run.max_steps.
    let cycles = (design.run.cycles_skip + design.run.cycles_avg) as u64;
    let planned = timestep.steps_per_cycle.unwrap_or(1).saturating_mul(cycles);
    if planned > design.run.max_steps {
        let particle_steps = planned as f64 * d.grains as f64;
        let k_more = (planned as f64 / design.run.max_steps as f64).powf(2.5);
        return Err(CoreError::Refused(format!(
            "too long for the step budget: this run needs dt <= {:.3e} s ({:.0} steps per contact of {:.3e} s at {:.3} m/s, \
             Y* = {:.3e} Pa); at {:.0} steps per contact its {cycles} cycles of {} steps take about {planned:.3e} steps \
             ({particle_steps:.2e} particle-steps, {} at ~{:.0e} particle-steps/s), above run.max_steps = {:.3e}. \
             Soften the grains ([damper] softening = {}: dt grows as k^(2/5)), run fewer cycles, use fewer steps per \
             contact (at least 20), or raise run.max_steps",
            timestep.dt,
            timestep.steps_per_contact,
            timestep.contact_time,
            timestep.impact_speed,
            d.grain_law.y_star.min(d.wall_law.y_star),
            timestep.steps_per_contact,
            timestep.steps_per_cycle.unwrap_or(1),
            duration(particle_steps / NOMINAL_PARTICLE_STEPS_PER_SECOND),
            NOMINAL_PARTICLE_STEPS_PER_SECOND,
            design.run.max_steps as f64,
            nice_up(d.softening * k_more),
        )));
    }
    let model = Model {
        grain_law: d.grain_law,
        wall_law: d.wall_law,
        container,
        drive,
        gravity: design.gravity,
    };
    let field = design
        .run
        .velocity_field
        .map(|(c, r)| (c, r, d.box_height.unwrap_or(2.0 * bed)));
    Ok(RunPlan {
        model,
        initial,
        timestep,
        steps_per_cycle: timestep.steps_per_cycle.unwrap_or(1),
        cycles_skip: design.run.cycles_skip,
        cycles_avg: design.run.cycles_avg,
        field,
        limits: Limits {
            max_overlap_ratio: design.run.max_overlap,
            ..Limits::default()
        },
        tolerance: design.run.tolerance,
        max_cycles: design.run.max_cycles.max(design.run.cycles_avg),
        max_wall_time: design.run.max_wall_time,
        max_steps: design.run.max_steps,
        overlap_estimate,
    })
}

/// A refusal of the core with the design key that sets what it names.
fn with_keys(e: CoreError) -> CoreError {
    let key = match &e {
        CoreError::TooFewStepsPerContact { .. } => "run.steps_per_contact",
        CoreError::TimeStepTooCoarse { .. } => "run.dt",
        CoreError::BoxTooShort { .. } => "damper.box_length",
        CoreError::BedDoesNotFit { .. } => "damper.grains",
        _ => return e,
    };
    CoreError::Refused(format!("{key}: {e}"))
}

/// The next of 1, 2, 5, 10, 20, 50, … at or above `x`.
fn nice_up(x: f64) -> f64 {
    let mut k = 1.0;
    loop {
        for m in [1.0, 2.0, 5.0] {
            if k * m >= x {
                return k * m;
            }
        }
        k *= 10.0;
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The figures over the measured cycles.
    pub measurement: Measurement,
    /// Every cycle, discarded ones first.
    pub cycles: Vec<CycleRecord>,
    /// The time step used.
    pub timestep: TimeStep,
    /// Steps taken.
    pub steps: u64,
    /// Grains simulated.
    pub grains: usize,
    /// Wall-clock time of the stepping [s].
    pub wall_seconds: f64,
    /// `grains × steps / wall_seconds`.
    pub particle_steps_per_second: f64,
    /// Neighbour-list rebuilds.
    pub neighbor_builds: u64,
    /// The velocity field, if sampled.
    pub field: Option<VelocityField>,
    /// The final state (the start of the next point in slow cooling).
    pub final_scene: Scene,
    /// The tolerance on the relative error of `b` the run averaged towards, if any.
    pub tolerance: Option<f64>,
    /// With a tolerance: whether `b_stderr / b` fell below it.
    pub tolerance_met: Option<bool>,
    /// Why the averaging stopped.
    pub stopped_because: StopReason,
}

/// Why the averaging of a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No tolerance: exactly `cycles_avg` cycles were averaged.
    CyclesAvg,
    /// The relative error of `b` fell below the tolerance.
    ToleranceMet,
    /// The budget of averaged cycles (`run.max_cycles`) was spent first.
    MaxCycles,
    /// The wall-clock budget (`run.max_wall_time`) was spent first.
    MaxWallTime,
    /// Another cycle would exceed the step budget (`run.max_steps`).
    MaxSteps,
}

impl StopReason {
    /// The name used in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "cycles_avg",
            StopReason::ToleranceMet => "tolerance_met",
            StopReason::MaxCycles => "max_cycles",
            StopReason::MaxWallTime => "max_wall_time",
            StopReason::MaxSteps => "max_steps",
        }
    }

    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "averaged the cycles_avg cycles (no tolerance set)",
            StopReason::ToleranceMet => "the relative error of b fell below the tolerance",
            StopReason::MaxCycles => {
                "budget of averaged cycles (run.max_cycles) spent before the tolerance was met"
            }
            StopReason::MaxWallTime => {
                "wall-time budget (run.max_wall_time) spent before the tolerance was met"
            }
            StopReason::MaxSteps => {
                "step budget (run.max_steps) spent before the tolerance was met"
            }
        }
    }
}

/// How many more cycles to average: the `1/sqrt(n)` law predicts `n (r/tol)²` in all; at least
/// one more, at most doubling what is there (the error estimate itself is noisy), within `room`.
pub fn next_batch(measured: usize, rel_error: f64, tolerance: f64, room: usize) -> usize {
    let n = measured.max(1) as f64;
    let predicted = if rel_error.is_finite() {
        (1.1 * n * (rel_error / tolerance).powi(2)).ceil() - n
    } else {
        n
    };
    (predicted.max(1.0).min(n) as usize).clamp(1, room.max(1))
}

/// Progress of a run, for a progress bar.
pub trait Progress {
    /// `done` of `total` steps are finished.
    fn advance(&mut self, done: u64, total: u64);
}

impl Progress for () {
    fn advance(&mut self, _: u64, _: u64) {}
}

/// Calls `progress` every `every` steps.
struct Ticker<'a, P: Progress + ?Sized> {
    progress: &'a mut P,
    every: u64,
    done: u64,
    total: u64,
}

impl<P: Progress + ?Sized> Observer for Ticker<'_, P> {
    fn observe(&mut self, _: &Scene, _: &StepRecord) -> Result<(), CoreError> {
        self.done += 1;
        if self.done.is_multiple_of(self.every) || self.done == self.total {
            self.progress.advance(self.done, self.total);
        }
        Ok(())
    }
}

/// The initial state of a plan.
pub fn initial_scene(plan: &RunPlan) -> Result<Scene, CoreError> {
    Ok(Scene::new(random_bed(
        &plan.model.container,
        &plan.initial,
    )?))
}

/// Runs `plan` from `start` (or its random initial state): discards, then measures.
pub fn run<P: Progress + ?Sized>(
    plan: &RunPlan,
    start: Option<Scene>,
    progress: &mut P,
) -> Result<RunOutput, CoreError> {
    // A run that continues from a previous state (slow cooling) starts at full amplitude.
    let mut model = plan.model;
    if start.is_some() {
        model.drive = model.drive.with_ramp(0.0);
    }
    let mut scene = match start {
        Some(s) => Scene {
            time: 0.0,
            step: 0,
            ..s
        },
        None => initial_scene(plan)?,
    };
    let grains = scene.particles.len();
    let dt = plan.timestep.dt;
    let mut sim = Simulation::new(model, dt, &scene, plan.limits)?;
    let total = plan.total_steps();
    let cycles_total = plan.cycles_skip + plan.cycles_avg;
    let mut recorder =
        CycleRecorder::new(plan.steps_per_cycle, dt, *sim.last_record(), cycles_total);
    let mut ticker = Ticker {
        progress,
        every: (total / 200).max(1),
        done: 0,
        total,
    };
    let started = Instant::now();
    let skip_steps = plan.steps_per_cycle * plan.cycles_skip as u64;
    sim.run(&mut scene, skip_steps, &mut (&mut recorder, &mut ticker))?;
    let mut field = plan.field.map(|(c, r, h)| {
        let every = (plan.steps_per_cycle / FIELD_SAMPLES_PER_CYCLE).max(1);
        VelocityField::new(c, r, plan.model.container.length, h, every)
    });
    // Averages `cycles` more cycles, continuing the same simulation.
    let mut average = |sim: &mut Simulation,
                       scene: &mut Scene,
                       recorder: &mut CycleRecorder,
                       ticker: &mut Ticker<'_, P>,
                       cycles: usize|
     -> Result<(), CoreError> {
        let steps = plan.steps_per_cycle * cycles as u64;
        match field.as_mut() {
            Some(f) => sim.run(scene, steps, &mut (&mut *recorder, (&mut *ticker, f))),
            None => sim.run(scene, steps, &mut (&mut *recorder, &mut *ticker)),
        }
    };
    average(
        &mut sim,
        &mut scene,
        &mut recorder,
        &mut ticker,
        plan.cycles_avg,
    )?;
    let mut steps = total;
    let mut measured = plan.cycles_avg;
    let measure = |cycles: &[CycleRecord]| {
        Measurement::from_cycles(&cycles[plan.cycles_skip.min(cycles.len())..])
    };
    let (stopped_because, tolerance_met) = match plan.tolerance {
        None => (StopReason::CyclesAvg, None),
        Some(tol) => loop {
            let rel = measure(&recorder.cycles)
                .and_then(|m| m.b_stderr.map(|e| e / m.b.abs()))
                .unwrap_or(f64::INFINITY);
            if rel < tol {
                break (StopReason::ToleranceMet, Some(true));
            }
            if measured >= plan.max_cycles {
                break (StopReason::MaxCycles, Some(false));
            }
            if plan
                .max_wall_time
                .is_some_and(|w| started.elapsed().as_secs_f64() >= w)
            {
                break (StopReason::MaxWallTime, Some(false));
            }
            let room_steps = plan.max_steps.saturating_sub(steps) / plan.steps_per_cycle.max(1);
            if room_steps == 0 {
                break (StopReason::MaxSteps, Some(false));
            }
            let room = (plan.max_cycles - measured).min(room_steps as usize);
            let more = next_batch(measured, rel, tol, room);
            ticker.total += plan.steps_per_cycle * more as u64;
            average(&mut sim, &mut scene, &mut recorder, &mut ticker, more)?;
            measured += more;
            steps += plan.steps_per_cycle * more as u64;
        },
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    let cycles = recorder.cycles;
    let measurement = measure(&cycles).ok_or_else(|| {
        CoreError::Refused("no energy was dissipated in the measured cycles: nothing to measure (is the box shaken?)".into())
    })?;
    Ok(RunOutput {
        measurement,
        cycles,
        timestep: plan.timestep,
        steps,
        grains,
        wall_seconds,
        particle_steps_per_second: grains as f64 * steps as f64 / wall_seconds.max(1e-9),
        neighbor_builds: sim.neighbor_builds(),
        field,
        final_scene: scene,
        tolerance: plan.tolerance,
        tolerance_met,
        stopped_because,
    })
}

/// Overlap (fraction of the radius) above which the Hertz law is outside its range.
pub const OVERLAP_WARNING: f64 = 0.1;
/// Energy-balance error above which a run is flagged.
pub const BALANCE_WARNING: f64 = 0.01;

impl RunOutput {
    /// Warnings a run's numbers deserve, in words: unsteady, overlaps outside the Hertz range,
    /// a missed tolerance, a poor energy balance. Shown wherever the numbers are.
    pub fn warnings(&self) -> Vec<String> {
        let out = self;
        let m = &out.measurement;
        let mut w: Vec<String> = m
            .unsteady_reasons
            .iter()
            .map(|r| format!("not steady: {r}"))
            .collect();
        if m.max_overlap_ratio > OVERLAP_WARNING {
            w.push(format!(
                "grains were compressed by up to {:.0} % of their radius: the Hertz contact model is meant for small overlaps (< {:.0} %); \
                 the numbers at this drive are outside its range",
                100.0 * m.max_overlap_ratio,
                100.0 * OVERLAP_WARNING
            ));
        }
        if out.tolerance_met == Some(false) {
            w.push(format!(
                "b has a relative error of {:.1} %, above the tolerance {:.1} %: {}",
                100.0 * m.b_stderr.map_or(f64::NAN, |e| e / m.b.abs()),
                100.0 * out.tolerance.unwrap_or(f64::NAN),
                out.stopped_because.describe()
            ));
        }
        if m.energy_balance_rel_error > BALANCE_WARNING {
            w.push(format!(
                "the two measurements of the dissipated power disagree by {:.2} %: raise steps_per_contact",
                100.0 * m.energy_balance_rel_error
            ));
        }
        w
    }
}
