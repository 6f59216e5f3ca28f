//! Runs a design point: builds the core's model and initial state from a validated [`Design`],
//! plans the time step, discards the transient, measures, and times it all.

use std::time::Instant;

use crate::core::container::Container;
use crate::core::drive::Drive;
use crate::core::init::{bed_height, random_bed, InitialState};
use crate::core::measure::Measurement;
use crate::core::observe::{CycleRecord, CycleRecorder, Observer, VelocityField};
use crate::core::scene::{Model, Scene};
use crate::core::simulation::{Limits, Simulation, StepRecord};
use crate::core::timestep::{plan as plan_dt, shortest_contact, TimeStep};
use crate::core::CoreError;

use super::design::Design;

/// Samples of the velocity field per driving cycle.
pub const FIELD_SAMPLES_PER_CYCLE: u64 = 32;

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
    )?;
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
    })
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
    let avg_steps = plan.steps_per_cycle * plan.cycles_avg as u64;
    let field = match plan.field {
        Some((c, r, h)) => {
            let every = (plan.steps_per_cycle / FIELD_SAMPLES_PER_CYCLE).max(1);
            let mut field = VelocityField::new(c, r, plan.model.container.length, h, every);
            sim.run(
                &mut scene,
                avg_steps,
                &mut (&mut recorder, (&mut ticker, &mut field)),
            )?;
            Some(field)
        }
        None => {
            sim.run(&mut scene, avg_steps, &mut (&mut recorder, &mut ticker))?;
            None
        }
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    let cycles = recorder.cycles;
    let measurement = Measurement::from_cycles(&cycles[plan.cycles_skip.min(cycles.len())..]).ok_or_else(|| {
        CoreError::Refused("no energy was dissipated in the measured cycles: nothing to measure (is the box shaken?)".into())
    })?;
    Ok(RunOutput {
        measurement,
        cycles,
        timestep: plan.timestep,
        steps: total,
        grains,
        wall_seconds,
        particle_steps_per_second: grains as f64 * total as f64 / wall_seconds.max(1e-9),
        neighbor_builds: sim.neighbor_builds(),
        field,
        final_scene: scene,
    })
}
