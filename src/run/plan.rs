//! Planning a design point: the core's model and initial state from a validated [`Design`], the
//! time step, and the pre-flight checks that refuse a run before it starts (the memory within
//! its budget, the planned impacts in the contact model, the steps within their budget, the
//! grains in the box), in that order: nothing is allocated before the memory is checked.

use crate::config::design::Design;
use crate::core::container::BoxShape;
use crate::core::drive::Drive;
use crate::core::error::CoreError;
use crate::core::init::{random_bed, InitialState};
use crate::core::limits::Limits;
use crate::core::plane::Plane;
use crate::core::restitution::hertz_max_compression;
use crate::core::scene::{Model, Scene};
use crate::core::simulation::Simulation;
use crate::core::space::Space;
use crate::core::timestep::{plan as plan_dt, shortest_contact, TimeStep};

use super::dimension::RunSpace;
use super::error::{MemoryRefusal, OverlapRefusal, RunError, StepBudgetRefusal};
use crate::core::observe::CycleRecord;

/// Most grains of a run: the core numbers its grains with 32 bits.
pub const MAX_GRAINS: usize = u32::MAX as usize;

/// Samples of the velocity field per driving cycle.
pub const FIELD_SAMPLES_PER_CYCLE: u64 = 32;
/// Speed of the core assumed in run-time estimates (README "Benchmark": 2.7–4.4e7 on one core
/// in 2D, 1.05e7 for 10⁴ spheres in 3D, on the processor of 2026-12-25).
pub const NOMINAL_PARTICLE_STEPS_PER_SECOND: f64 = 3e7;
/// Memory per grain a run is planned with [bytes], about 1.8 times what was measured: the peak
/// resident size of `damper simulate` grows by about 290 bytes per grain (11.1 MB at 2e4 grains,
/// 33.3 MB at 1e5, the paper's design in a 20 m box, `--cycles-skip 0 --cycles-avg 1`, measured
/// with `/usr/bin/time -f %M`), and since then by the neighbour re-sort's scratch columns, 16
/// bytes (24 on several threads); the margin covers larger neighbour lists in denser beds.
pub const BYTES_PER_GRAIN: f64 = 512.0;
/// Memory of a run that does not grow with its size [bytes] (the program, the fonts, buffers).
pub const BYTES_BASE: f64 = 16.0 * 1024.0 * 1024.0;
/// Memory per cell of the velocity field [bytes]: mass and momentum.
const BYTES_PER_FIELD_CELL: f64 = 24.0;

/// What a run will take, estimated from the design before anything is allocated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResourceEstimate {
    /// Grains.
    pub grains: usize,
    /// Peak memory [bytes]: grains, the record of every cycle, the velocity field.
    pub bytes: f64,
    /// Cycles the run may record (discarded, averaged, and the tolerance's budget).
    pub cycles: f64,
}

impl ResourceEstimate {
    /// The estimate of a validated design.
    pub fn of(design: &Design) -> Self {
        let r = &design.run;
        let grains = design.damper.grains;
        let cycles = (r.cycles_skip as f64) + (r.max_cycles.max(r.cycles_avg) as f64);
        let cells = r
            .velocity_field
            .map_or(0.0, |(c, rows)| c as f64 * rows as f64);
        let bytes = BYTES_BASE
            + grains as f64 * BYTES_PER_GRAIN
            + cycles * std::mem::size_of::<CycleRecord>() as f64
            + cells * BYTES_PER_FIELD_CELL;
        ResourceEstimate {
            grains,
            bytes,
            cycles,
        }
    }
}

/// Everything needed to run one design point in the space `S` (2D by default), derived from
/// the design; [`super::Plan`] holds the plan of a design in its own dimension.
#[derive(Debug, Clone)]
pub struct RunPlan<S: Space = Plane> {
    /// The physics.
    pub model: Model<S>,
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
    /// Threads the run steps on (`run.threads`; parallel from 10⁴ grains on).
    pub threads: usize,
    /// Pre-flight estimate of the largest compression over the smallest radius: elastic Hertz
    /// head-on impact at the planned impact speed, grain pair and grain on wall.
    pub overlap_estimate: f64,
}

impl<S: Space> RunPlan<S> {
    /// Steps `sim` on the plan's threads. One thread leaves the serial path as constructed, so
    /// its bits stay as they were.
    pub fn apply_threads(&self, sim: &mut Simulation<S>) -> Result<(), CoreError> {
        if self.threads > 1 {
            sim.set_threads(self.threads)?;
        }
        Ok(())
    }

    /// Total steps of the run.
    pub fn total_steps(&self) -> u64 {
        self.steps_per_cycle * (self.cycles_skip + self.cycles_avg) as u64
    }

    /// The plan for a run that continues the final state of a run at `previous_amplitude` [m]
    /// (slow cooling): the ramp starts from that amplitude, so the box velocity at `t = 0`
    /// equals the previous run's last one (both runs end and start at whole cycles). Without a
    /// ramp (`run.ramp_cycles = 0`) the drive jumps to its own amplitude.
    pub fn continuing(&self, previous_amplitude: f64) -> RunPlan<S> {
        let mut p = self.clone();
        if let Drive::Sinusoidal {
            amplitude, ramp, ..
        } = p.model.drive
        {
            if amplitude > 0.0 {
                p.model.drive = p
                    .model
                    .drive
                    .with_ramp_from(ramp, previous_amplitude / amplitude);
            }
        }
        p
    }
}

/// Derives the run plan in the space `S`: the model, the initial state, and `dt` from the Hertz
/// time of the lightest pair at twice the largest expected impact speed (the drive's `Aω`, three
/// times the initial rms speed, or the fall from the top of the initial region, whichever is
/// largest). A design of another dimension than `S`'s is refused ([`super::plan`] picks `S`).
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x <= y)` also refuses NaN
pub fn plan_in<S: RunSpace>(design: &Design) -> Result<RunPlan<S>, RunError> {
    let d = &design.damper;
    let container = S::container(d).ok_or(RunError::Dimension {
        design: d.dimension().number(),
        runs: S::DESIGN_DIMENSION.number(),
    })?;
    let m = &design.mechanism;
    let drive = Drive::sinusoidal(m.frequency, m.amplitude)
        .with_ramp(design.run.ramp_cycles / m.frequency)
        .along(m.direction);
    let bed = container.bed_height(d.grains, d.radius, d.radius_spread);
    let region = match d.box_height {
        Some(h) => (2.0 * bed).min(h),
        None => 2.0 * bed,
    };
    let initial = InitialState {
        grains: d.grains,
        radius: d.radius,
        radius_spread: d.radius_spread,
        density: d.density,
        shape: d.shape,
        region_height: region,
        speed: design.run.initial_speed,
        seed: design.run.seed,
    };
    // Pre-flight 0: the memory and the grain ids, before anything is allocated.
    let estimate = ResourceEstimate::of(design);
    if !(estimate.bytes <= design.run.max_memory) || d.grains > MAX_GRAINS {
        return Err(RunError::Memory(MemoryRefusal {
            estimate,
            limit: design.run.max_memory,
        }));
    }
    let fall = (2.0 * design.gravity * region).sqrt();
    let impact = drive
        .velocity_amplitude()
        .max(3.0 * design.run.initial_speed)
        .max(fall);
    let r_min = d.radius * (1.0 - d.radius_spread);
    let contact = shortest_contact(
        &d.grain_law,
        &d.wall_law,
        r_min,
        d.density,
        d.shape,
        2.0 * impact,
    );
    let timestep = plan_dt(
        contact,
        2.0 * impact,
        design.run.steps_per_contact,
        design.run.dt,
        drive.period(),
    )
    .map_err(RunError::setting)?;
    // Pre-flight 1: the compression of the planned impacts must stay within run.max_overlap.
    let m_min = d.shape.mass(r_min, d.density);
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
    // Pre-flight 2: the step count must stay within run.max_steps (counted in f64: no overflow).
    let cycles = (design.run.cycles_skip + design.run.cycles_avg) as u64;
    let planned = timestep.steps_per_cycle.unwrap_or(1) as f64 * cycles as f64;
    if planned > design.run.max_steps as f64 {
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
    // Pre-flight 3 (the first allocation): the grains must fit the box when scattered, or be
    // poured into it at the start (a closed box fuller than the loose lattice, `super::pour`).
    match random_bed(&container, &initial) {
        Ok(_) => {}
        Err(CoreError::BedDoesNotFit { .. }) if container.height().is_some() => {}
        Err(e) => return Err(RunError::setting(e)),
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
        threads: design.run.threads,
        overlap_estimate,
    })
}

/// The initial state of a plan: the grains scattered over the loose lattice, or poured into a
/// closed box the lattice has too little room in ([`super::pour`]).
pub fn initial_scene<S: RunSpace>(plan: &RunPlan<S>) -> Result<Scene<S>, RunError> {
    match random_bed(&plan.model.container, &plan.initial) {
        Ok(p) => Ok(Scene::new(p)),
        Err(CoreError::BedDoesNotFit { .. }) => super::pour::poured_scene(plan),
        Err(e) => Err(RunError::setting(e)),
    }
}
