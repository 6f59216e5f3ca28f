//! Planning a design point: the core's model and initial state from a validated [`Design`], the
//! time step, and the pre-flight checks that refuse a run before it starts (the grains must fit
//! the box, the planned impacts must stay in the contact model, the steps within the budget).

use crate::config::design::Design;
use crate::core::container::Container;
use crate::core::drive::Drive;
use crate::core::init::{bed_height, random_bed, InitialState};
use crate::core::limits::Limits;
use crate::core::restitution::hertz_max_compression;
use crate::core::scene::{Model, Scene};
use crate::core::timestep::{plan as plan_dt, shortest_contact, TimeStep};

use super::error::{OverlapRefusal, RunError, StepBudgetRefusal};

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
pub fn plan(design: &Design) -> Result<RunPlan, RunError> {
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
    random_bed(&container, &initial).map_err(RunError::setting)?;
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
    .map_err(RunError::setting)?;
    // Pre-flight 1: the compression of the planned impacts must stay within run.max_overlap.
    let m_min = crate::core::particles::sphere_mass(r_min, d.density);
    let xi_pair = hertz_max_compression(d.grain_law.y_star, 0.5 * r_min, 0.5 * m_min, 2.0 * impact);
    let xi_wall = hertz_max_compression(d.wall_law.y_star, r_min, m_min, 2.0 * impact);
    let overlap_estimate = xi_pair.max(xi_wall) / r_min;
    let limit = design.run.max_overlap;
    if !(overlap_estimate <= limit) {
        return Err(RunError::Overlap(OverlapRefusal {
            impact_speed: 2.0 * impact,
            r_min,
            y_star: d.grain_law.y_star.min(d.wall_law.y_star),
            softening: d.softening,
            estimate: overlap_estimate,
            limit,
        }));
    }
    // Pre-flight 2: the step count must stay within run.max_steps.
    let cycles = (design.run.cycles_skip + design.run.cycles_avg) as u64;
    let planned = timestep.steps_per_cycle.unwrap_or(1).saturating_mul(cycles);
    if planned > design.run.max_steps {
        return Err(RunError::StepBudget(StepBudgetRefusal {
            dt: timestep.dt,
            steps_per_contact: timestep.steps_per_contact,
            contact_time: timestep.contact_time,
            impact_speed: timestep.impact_speed,
            y_star: d.grain_law.y_star.min(d.wall_law.y_star),
            cycles,
            steps_per_cycle: timestep.steps_per_cycle.unwrap_or(1),
            planned,
            grains: d.grains,
            limit: design.run.max_steps,
            softening: d.softening,
        }));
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

/// The initial state of a plan.
pub fn initial_scene(plan: &RunPlan) -> Result<Scene, RunError> {
    random_bed(&plan.model.container, &plan.initial)
        .map(Scene::new)
        .map_err(RunError::setting)
}
