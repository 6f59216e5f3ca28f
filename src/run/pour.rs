//! Pouring a dense bed into a closed box. The loose start lattice (pitch: the largest diameter
//! plus 2 %) holds beds up to a fill fraction of about 0.75–0.85; a fuller box is started by
//! scattering the grains over a taller open box, letting them fall onto the floor (under the
//! design's gravity and without friction, or under a compaction gravity towards the floor when `g = 0`, so that a bed
//! in microgravity starts compacted against a wall), and closing the lid once every grain is
//! below it and the bed has come to rest (the grains' velocities are damped while they pour, so
//! that elastic grains settle too). A rough top up to a radius above the lid is pressed down
//! by the lid, lowered in steps like a piston. The grains start the run at rest.

use crate::core::container::BoxShape;
use crate::core::drive::Drive;
use crate::core::init::random_bed;
use crate::core::limits::Limits;
use crate::core::material::ContactLaw;
use crate::core::math::{Spin, Vector};
use crate::core::scene::{Model, Scene};
use crate::core::simulation::Simulation;
use crate::core::space::Space;

use super::dimension::RunSpace;
use super::error::RunError;
use super::plan::RunPlan;

/// Gravity that compacts a bed poured at `g = 0` [m/s²] (standard gravity).
pub const COMPACTION_GRAVITY: f64 = 9.81;
/// The bed is at rest when its kinetic energy is below this fraction of `N m g R`.
const REST_FRACTION: f64 = 1e-3;
/// Longest pour, in free-fall times of the scattered region.
const MAX_FALL_TIMES: f64 = 60.0;
/// A poured top at most this many mean radii above the lid is pressed down by it.
const PISTON_RADII: f64 = 1.0;
/// After the piston, grains may press into the lid by this fraction of a radius.
const LID_PRESS: f64 = 0.02;
/// Steps in which the lid is lowered.
const PISTON_STAGES: u64 = 10;
/// Steps between the tests of the pour's end (and between the velocity damping).
const TEST_EVERY: u64 = 200;
/// Time constant of the velocity damping applied while pouring, in free-fall times: elastic
/// grains (steel, glass) would otherwise bounce for many fall times before they rest.
const DAMPING_FALL_TIMES: f64 = 3.0;

/// The plan's bed poured into its closed box (see the module docs). Errors: the bed does not fit
/// under the lid even poured (with the height it reached), or the pour goes unstable.
pub fn poured_scene<S: RunSpace>(plan: &RunPlan<S>) -> Result<Scene<S>, RunError> {
    let box_ = plan.model.container;
    let Some(lid) = box_.height() else {
        // An open box always has room: the lattice grows upwards.
        return random_bed(&box_, &plan.initial)
            .map(Scene::new)
            .map_err(RunError::setting);
    };
    let open = S::with_height(&box_, None);
    let mut particles = random_bed(&open, &plan.initial).map_err(RunError::setting)?;
    particles
        .vel
        .iter_mut()
        .for_each(|v| *v = S::Vector::zeros());
    let top = top_of(&particles.pos, &particles.radius);
    // The fall from the top of the scattered region must stay within the impact speed the time
    // step was planned for: at g = 0 the compaction gravity is lowered to keep it so.
    let base = if plan.model.gravity > 0.0 {
        plan.model.gravity
    } else {
        COMPACTION_GRAVITY
    };
    let v_max = 0.5 * plan.timestep.impact_speed;
    let gravity = base.min(v_max * v_max / (2.0 * top.max(f64::MIN_POSITIVE)));
    // Frictionless while poured: the grains slide into a denser bed (towards random close
    // packing) than friction lets them, as shaking a real box while filling it does.
    let frictionless = |law: ContactLaw| ContactLaw { mu: 0.0, ..law };
    let model = Model {
        grain_law: frictionless(plan.model.grain_law),
        wall_law: frictionless(plan.model.wall_law),
        container: open,
        drive: Drive::Fixed,
        gravity,
    };
    let mut scene = Scene::new(particles);
    let limits = Limits {
        max_overlap_ratio: plan.limits.max_overlap_ratio,
        ..Limits::default()
    };
    let dt = plan.timestep.dt;
    let p = &scene.particles;
    let n = p.len() as f64;
    let mean_mass = p.mass.iter().sum::<f64>() / n;
    let mean_radius = p.radius.iter().sum::<f64>() / n;
    let fall_time = (2.0 * top / gravity).sqrt();
    let pour = Settling {
        dt,
        rest: REST_FRACTION * n * mean_mass * gravity * mean_radius,
        min_steps: (fall_time / dt).ceil() as u64,
        max_steps: ((MAX_FALL_TIMES * fall_time / dt).ceil() as u64).max(TEST_EVERY),
        keep: (-(TEST_EVERY as f64) * dt / (DAMPING_FALL_TIMES * fall_time)).exp(),
    };
    let mut reached = pour.settle(model, limits, &mut scene)?;
    // A rough top a little above the lid: close it there and lower it like a piston, in
    // steps, each settled, until it is at the box height.
    let grains = scene.particles.len();
    let too_high = |reached: f64| RunError::BedTooHigh {
        grains,
        length: box_.length(),
        height: lid,
        reached,
    };
    if reached > lid + PISTON_RADII * mean_radius {
        return Err(too_high(reached));
    }
    if reached > lid {
        let start = reached;
        let press = Settling {
            min_steps: 0,
            max_steps: pour.max_steps / PISTON_STAGES,
            ..pour
        };
        for k in 1..=PISTON_STAGES {
            let height = start + (lid - start) * k as f64 / PISTON_STAGES as f64;
            let closed = Model {
                container: S::with_height(&open, Some(height)),
                ..model
            };
            press.settle(closed, limits, &mut scene)?;
        }
        reached = top_of(&scene.particles.pos, &scene.particles.radius);
        if reached > lid + LID_PRESS * mean_radius {
            return Err(too_high(reached));
        }
    }
    let mut particles = scene.particles;
    particles
        .vel
        .iter_mut()
        .for_each(|v| *v = S::Vector::zeros());
    particles
        .omega
        .iter_mut()
        .for_each(|w| *w = S::Spin::zero());
    Ok(Scene::new(particles))
}

/// How a stage of the pour settles: steps, damping of the velocities, the rest criterion.
#[derive(Clone, Copy)]
struct Settling {
    dt: f64,
    /// Kinetic energy of a bed at rest [J].
    rest: f64,
    /// Steps before the rest test counts (the grains start at rest before they fall).
    min_steps: u64,
    max_steps: u64,
    /// Factor on the velocities every `TEST_EVERY` steps.
    keep: f64,
}

impl Settling {
    /// Steps `scene` in `model` until it is at rest or the steps are spent; the highest grain
    /// top [m] at the end.
    fn settle<S: Space>(
        &self,
        model: Model<S>,
        limits: Limits,
        scene: &mut Scene<S>,
    ) -> Result<f64, RunError> {
        let mut sim = Simulation::new(model, self.dt, scene, limits).map_err(RunError::setting)?;
        let mut steps = 0;
        loop {
            sim.run(scene, TEST_EVERY, &mut ())
                .map_err(RunError::setting)?;
            steps += TEST_EVERY;
            let p = &mut scene.particles;
            p.vel.iter_mut().for_each(|v| *v = *v * self.keep);
            p.omega.iter_mut().for_each(|w| *w = *w * self.keep);
            let record = sim.last_record();
            let at_rest = steps >= self.min_steps && record.kinetic + record.rotational < self.rest;
            if at_rest || steps >= self.max_steps {
                return Ok(top_of(&scene.particles.pos, &scene.particles.radius));
            }
        }
    }
}

/// Highest grain top `max(y + r)` [m].
fn top_of<V: Vector>(pos: &[V], radius: &[f64]) -> f64 {
    pos.iter()
        .zip(radius)
        .map(|(x, r)| x.height() + r)
        .fold(0.0, f64::max)
}
