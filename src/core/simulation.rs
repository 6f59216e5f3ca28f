//! The simulation: the law, the integrator and its workspace, stepping a [`Scene`].
//!
//! Integrator (velocity Verlet, second order): half kick, drift, force pass, half kick. The
//! forces depend on velocity (damping, shear), so they are evaluated at the predicted velocity
//! `v(t) + dt·a(t)`, which is second-order accurate, rather than at the lagging half-step one.
//! Each step also advances the energy ledger (trapezoid rule), which guards the run: energy may
//! only change by what the walls inject minus what the contacts dissipate. One implementation
//! for both dimensions (`Simulation` is 2D, `Simulation<Volume>` 3D; see [`super::space`]).

use super::contact::PairConstants;
use super::container::BoxShape;
use super::drive::Direction;
use super::error::{CoreError, Instability};
use super::forces::{accumulate_forces, force_pass, ForceInput, ForceLanes, ForceSums, WallState};
use super::integrator::{Drift, Kick, KickSums};
use super::limits::Limits;
use super::material::ContactLaw;
use super::math::{Spin, Vector};
use super::mode::{Mode, ModeState};
use super::neighbors::NeighborList;
use super::observe::Observer;
use super::parallel::{cross_chunk_contributions, force_pass_and_kick, split_run, ChunkWork};
use super::particles::{permute_column, PermuteScratch};
use super::plane::Plane;
use super::record::StepRecord;
use super::scene::{Model, Scene};
use super::space::Space;
use super::step_parts::{PartClock, StepPartSeconds};
use rayon::ThreadPool;
use std::sync::Arc;

/// Grains from which the columns are re-sorted into cell order now and then: below it the whole
/// state sits in the cache anyway (and small test scenes keep their grain indices).
pub const REORDER_MIN_GRAINS: usize = 4096;
/// Grains from which a simulation with more than one thread steps in parallel; below it the
/// serial path runs (small scenes stay bit-identical whatever the thread count).
pub const PARALLEL_MIN_GRAINS: usize = 10_000;
/// Re-sort every this many neighbour rebuilds.
pub const REORDER_EVERY_BUILDS: u64 = 16;

/// Work and energy since the ledger window opened [J].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Ledger {
    steps: u64,
    energy_start: f64,
    work_walls: f64,
    work_dissipated: f64,
}

/// Which terms this scene needs: fixed at construction, where they choose the compiled step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Features {
    /// Tangential force and rotation.
    pub shear: bool,
    /// Lid test.
    pub lid: bool,
    /// Gravity term.
    pub gravity: bool,
}

/// One time step compiled for one set of [`Features`].
type StepFn<S> = fn(&mut Simulation<S>, &mut Scene<S>) -> Result<(), CoreError>;
/// The force pass compiled for one set of [`Features`].
type ForceFn<S> =
    fn(&ForceInput<'_, S>, &mut [<S as Space>::Vector], &mut [<S as Space>::Spin]) -> ForceSums;

/// The step and force pass compiled for a scene's [`Features`] (lean scenes: only the terms a
/// scene needs are in its loops). Chosen once, in [`Simulation::new`], one feature at a time.
#[derive(Debug)]
struct Kernels<S: Space> {
    step: StepFn<S>,
    forces: ForceFn<S>,
}

impl<S: Space> Clone for Kernels<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: Space> Copy for Kernels<S> {}

impl<S: Space> Kernels<S> {
    fn new(f: Features, parallel: bool) -> Self {
        if f.shear {
            Self::with_shear::<true>(f, parallel)
        } else {
            Self::with_shear::<false>(f, parallel)
        }
    }

    fn with_shear<const SHEAR: bool>(f: Features, parallel: bool) -> Self {
        if f.lid {
            Self::with_lid::<SHEAR, true>(f, parallel)
        } else {
            Self::with_lid::<SHEAR, false>(f, parallel)
        }
    }

    fn with_lid<const SHEAR: bool, const LID: bool>(f: Features, parallel: bool) -> Self {
        if f.gravity {
            Self::with_gravity::<SHEAR, LID, true>(parallel)
        } else {
            Self::with_gravity::<SHEAR, LID, false>(parallel)
        }
    }

    fn with_gravity<const SHEAR: bool, const LID: bool, const GRAVITY: bool>(
        parallel: bool,
    ) -> Self {
        Kernels {
            step: if parallel {
                Simulation::<S>::step_with::<SHEAR, LID, GRAVITY, true>
            } else {
                Simulation::<S>::step_with::<SHEAR, LID, GRAVITY, false>
            },
            forces: force_pass::<S, SHEAR, LID>,
        }
    }
}

/// The force pass's inputs from a simulation `sim`'s fields, the grains `p` and the walls: a
/// macro, not a method, so that the borrows stay per field and the caller keeps the force and
/// torque columns to write.
macro_rules! force_input {
    ($sim:expr, $p:expr, $walls:expr) => {
        ForceInput {
            grain_law: &$sim.model.grain_law,
            wall_law: &$sim.model.wall_law,
            front_back_law: &$sim.front_back_law,
            pos: &$p.pos,
            vel: &$sim.vel_pred,
            omega: &$sim.omega_pred,
            radius: &$p.radius,
            wall_constants: &$sim.wall_constants,
            pairs: $sim.neighbors.pairs(),
            walls: $walls,
        }
    };
}

/// Steps a scene: the model, the time step, and scratch space reused by every step.
#[derive(Debug, Clone)]
pub struct Simulation<S: Space = Plane> {
    model: Model<S>,
    front_back_law: ContactLaw,
    dt: f64,
    features: Features,
    kernels: Kernels<S>,
    limits: Limits,
    force: Vec<S::Vector>,
    torque: Vec<S::Spin>,
    vel_pred: Vec<S::Vector>,
    omega_pred: Vec<S::Spin>,
    wall_constants: Vec<PairConstants>,
    neighbors: NeighborList<S>,
    order: Vec<u32>,
    scratch: PermuteScratch<S>,
    wall_scratch: Vec<PairConstants>,
    total_mass: f64,
    last: StepRecord,
    ledger: Ledger,
    threads: usize,
    pool: Option<Arc<ThreadPool>>,
    chunk_work: Vec<ChunkWork<S>>,
    /// The serial force pass's scratch lanes, kept between steps.
    lanes: Box<ForceLanes<S>>,
    /// The last parallel force pass found the grains far from cell order (many contributions
    /// across the chunks' ranges): re-sort at the next rebuild.
    scattered: bool,
    /// Seconds per part of the step since [`Self::time_step_parts`] switched the timer on.
    step_parts: Option<StepPartSeconds>,
    /// The coupled mode and its state, if the box is a degree of freedom (else the drive
    /// prescribes its motion).
    mode: Option<(Mode, ModeState)>,
}

impl<S: Space> Simulation<S> {
    /// Prepares to step `scene` with time step `dt` [s]; evaluates the forces at its time.
    pub fn new(
        model: Model<S>,
        dt: f64,
        scene: &Scene<S>,
        limits: Limits,
    ) -> Result<Self, CoreError> {
        Self::with_mode(model, dt, scene, limits, None)
    }

    /// Prepares to step `scene` with the box as the degree of freedom of `mode`, starting from
    /// `state` (README "Coupled mode"); the model's drive is the motion of the mode's base
    /// (`Drive::Fixed`: a fixed base) and must move along the mode's direction.
    pub fn coupled(
        model: Model<S>,
        dt: f64,
        scene: &Scene<S>,
        limits: Limits,
        mode: Mode,
        state: ModeState,
    ) -> Result<Self, CoreError> {
        if model.drive != super::drive::Drive::Fixed && model.drive.direction() != mode.direction {
            return Err(CoreError::InvalidMode {
                reason: format!(
                    "the base moves {} but the mode is {}",
                    model.drive.direction().as_str(),
                    mode.direction.as_str()
                ),
            });
        }
        if !(state.position.is_finite() && state.velocity.is_finite()) {
            return Err(CoreError::InvalidMode {
                reason: format!(
                    "the initial state (X = {} m, v = {} m/s) must be finite",
                    state.position, state.velocity
                ),
            });
        }
        Self::with_mode(model, dt, scene, limits, Some((mode, state)))
    }

    fn with_mode(
        model: Model<S>,
        dt: f64,
        scene: &Scene<S>,
        limits: Limits,
        mode: Option<(Mode, ModeState)>,
    ) -> Result<Self, CoreError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CoreError::InvalidTimeStep { dt });
        }
        let p = &scene.particles;
        let n = p.len();
        let r_min = p.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let features = Features {
            shear: model.has_shear(),
            lid: model.container.height().is_some(),
            gravity: model.gravity != 0.0,
        };
        let wall_constants = (0..n)
            .map(|i| PairConstants::wall(&model.wall_law, p.radius[i], p.mass[i]))
            .collect();
        let skin = if n > 0 { 0.3 * r_min } else { 0.0 };
        let mut sim = Simulation {
            model,
            front_back_law: model.front_back_law(),
            dt,
            features,
            kernels: Kernels::new(features, false),
            limits,
            force: vec![S::Vector::zeros(); n],
            torque: vec![S::Spin::zero(); n],
            vel_pred: p.vel.clone(),
            omega_pred: p.omega.clone(),
            wall_constants,
            neighbors: NeighborList::new(skin, n),
            order: Vec::with_capacity(if n >= REORDER_MIN_GRAINS { n } else { 0 }),
            scratch: PermuteScratch::with_capacity(if n >= REORDER_MIN_GRAINS { n } else { 0 }),
            wall_scratch: Vec::with_capacity(if n >= REORDER_MIN_GRAINS { n } else { 0 }),
            total_mass: p.total_mass(),
            last: StepRecord::default(),
            ledger: Ledger::default(),
            threads: 1,
            pool: None,
            chunk_work: Vec::new(),
            lanes: ForceLanes::boxed(),
            scattered: false,
            step_parts: None,
            mode: mode.map(|(m, s)| {
                (
                    m,
                    ModeState {
                        predicted: s.velocity,
                        ..s
                    },
                )
            }),
        };
        sim.neighbors.build(p, &model.grain_law);
        let sums = sim.forces(scene);
        let t0 = scene.time;
        let base = sim.base(t0);
        if let Some((m, s)) = &mut sim.mode {
            s.acceleration = m.acceleration(t0, s.position, s.velocity, base, sums.wall_force);
        }
        let (box_position, box_velocity, _) = sim.box_motion(t0);
        let (kinetic, rotational, sum_mv2_box) = sim.kinetic(scene, box_velocity);
        sim.last = StepRecord {
            time: scene.time,
            sums,
            kinetic,
            rotational,
            potential: p
                .pos
                .iter()
                .zip(&p.mass)
                .map(|(x, m)| m * model.gravity * x.height())
                .sum(),
            sum_mv2_box,
            box_velocity,
            box_position,
            ..StepRecord::default()
        };
        sim.last = sim.with_mode_terms(sim.last);
        sim.check(scene, &sim.last.clone())?;
        sim.ledger.energy_start = sim.last.system_energy();
        Ok(sim)
    }

    /// Runs the large-scene parts of each step on `threads` threads (a rayon pool the simulation
    /// owns; 1: serial, the default). From [`PARALLEL_MIN_GRAINS`] grains on the force pass and
    /// the integration are split into `threads` fixed chunks whose sums are added in a fixed
    /// order, so a run is reproducible for a given thread count.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), CoreError> {
        if threads == 0 {
            return Err(CoreError::InvalidThreads { threads });
        }
        let pool = if threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| CoreError::ThreadPool {
                    reason: e.to_string(),
                })?;
            Some(Arc::new(pool))
        } else {
            None
        };
        self.use_pool(pool);
        Ok(())
    }

    /// Runs the large-scene parts of each step on `pool`, a rayon pool the caller owns and may
    /// share between simulations (one chunk per pool thread; see [`set_threads`](Self::set_threads)).
    pub fn set_pool(&mut self, pool: Arc<ThreadPool>) {
        self.use_pool(Some(pool));
    }

    fn use_pool(&mut self, pool: Option<Arc<ThreadPool>>) {
        self.threads = pool.as_ref().map_or(1, |p| p.current_num_threads().max(1));
        let parallel = self.threads > 1 && self.force.len() >= PARALLEL_MIN_GRAINS;
        self.pool = pool.filter(|_| parallel);
        self.kernels = Kernels::new(self.features, parallel);
        // The pairs are rebuilt, serial or in one chunk per thread, at the next step.
        self.neighbors
            .set_chunks(if parallel { self.threads } else { 1 });
    }

    /// Threads the large-scene parts of each step use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The time step [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The model.
    pub fn model(&self) -> &Model<S> {
        &self.model
    }

    /// The terms this scene assembles.
    pub fn features(&self) -> Features {
        self.features
    }

    /// The record of the last step (or of the initial state).
    pub fn last_record(&self) -> &StepRecord {
        &self.last
    }

    /// Times the parts of every step from now on (`true`) or no longer (`false`), starting
    /// from zero: a few clock reads per step, no change to the numbers.
    pub fn time_step_parts(&mut self, on: bool) {
        self.step_parts = on.then(StepPartSeconds::default);
    }

    /// The seconds per part of the step since the timer was switched on or last taken, and
    /// zero from there on; `None` with the timer off.
    pub fn take_step_part_seconds(&mut self) -> Option<StepPartSeconds> {
        self.step_parts.as_mut().map(std::mem::take)
    }

    /// Neighbour-list rebuilds so far.
    pub fn neighbor_builds(&self) -> u64 {
        self.neighbors.builds()
    }

    /// Contributions the last parallel force pass made to grains outside the index range of
    /// their pair's chunk (0 when serial): how far the grains are from cell order, since each
    /// is added after the chunks, on one thread.
    pub fn cross_chunk_contributions(&self) -> usize {
        cross_chunk_contributions(&self.chunk_work)
    }

    /// The neighbour list (for tests and diagnostics).
    pub fn neighbors(&self) -> &NeighborList<S> {
        &self.neighbors
    }

    /// Heap memory of the workspace [bytes] (the scene's own columns not included).
    pub fn memory_bytes(&self) -> usize {
        (self.force.capacity() + self.vel_pred.capacity()) * std::mem::size_of::<S::Vector>()
            + (self.torque.capacity() + self.omega_pred.capacity()) * std::mem::size_of::<S::Spin>()
            + self.wall_constants.capacity() * std::mem::size_of::<PairConstants>()
            + self.neighbors.memory_bytes()
            + self
                .chunk_work
                .iter()
                .map(ChunkWork::memory_bytes)
                .sum::<usize>()
    }

    /// Advances `scene` by `steps` steps, handing each record to `observer`.
    pub fn run<O: Observer<S> + ?Sized>(
        &mut self,
        scene: &mut Scene<S>,
        steps: u64,
        observer: &mut O,
    ) -> Result<(), CoreError> {
        for _ in 0..steps {
            self.step(scene)?;
            observer.observe(scene, &self.last)?;
        }
        Ok(())
    }

    /// One time step.
    pub fn step(&mut self, scene: &mut Scene<S>) -> Result<&StepRecord, CoreError> {
        match self.pool.clone() {
            Some(pool) => pool.install(|| (self.kernels.step)(self, scene))?,
            None => (self.kernels.step)(self, scene)?,
        }
        Ok(&self.last)
    }

    /// One step with only the terms named: `SHEAR` (tangential force and rotation), `LID` (the
    /// lid test), `GRAVITY` (the gravity term); `PARALLEL`: in fixed chunks on the current rayon
    /// pool ([`super::parallel`]).
    fn step_with<const SHEAR: bool, const LID: bool, const GRAVITY: bool, const PARALLEL: bool>(
        &mut self,
        scene: &mut Scene<S>,
    ) -> Result<(), CoreError> {
        let mut clock = PartClock::start(self.step_parts.is_some());
        let dt = self.dt;
        let g = self.model.gravity;
        let p = &mut scene.particles;
        let n = p.len();
        let drift = Drift::<S> {
            force: &mut self.force[..n],
            torque: &mut self.torque[..n],
            inv_mass: &p.inv_mass[..n],
            mass: &p.mass[..n],
            inv_inertia: &p.inv_inertia[..n],
            vel: &mut p.vel[..n],
            pos: &mut p.pos[..n],
            vel_pred: &mut self.vel_pred[..n],
            omega: &mut p.omega[..n],
            omega_pred: &mut self.omega_pred[..n],
        };
        let (max_v2, potential) = if PARALLEL {
            let run = |d: Drift<'_, S>, _| d.run::<SHEAR, GRAVITY>(dt, g);
            let combine = |(va, pa): (f64, f64), (vb, pb): (f64, f64)| (va.max(vb), pa + pb);
            split_run(drift, 0, self.threads, &run, &combine)
        } else {
            drift.run::<SHEAR, GRAVITY>(dt, g)
        };
        if let Some((_, s)) = &mut self.mode {
            let vh = s.velocity + 0.5 * dt * s.acceleration;
            s.predicted = s.velocity + dt * s.acceleration;
            s.velocity = vh;
            s.position += vh * dt;
        }
        scene.time += dt;
        scene.step += 1;
        let drift_seconds = clock.lap();
        let rebuilt = self.neighbors.update(
            p,
            &self.model.grain_law,
            max_v2.sqrt() * dt,
            self.last.sums.grain_contacts,
        );
        if rebuilt {
            self.check_inside(scene)?;
            // A parallel pass re-sorts early when the order is scattered (at the start of a
            // run, grains in the order they were made: nearly every pair crosses the chunks).
            if n >= REORDER_MIN_GRAINS
                && (self.neighbors.builds().is_multiple_of(REORDER_EVERY_BUILDS)
                    || (PARALLEL && self.scattered))
            {
                self.scattered = false;
                self.reorder(scene);
            }
        }
        let neighbours_seconds = clock.lap();
        let t = scene.time;
        let walls = self.walls(t);
        let p = &mut scene.particles;
        let input = force_input!(self, p, walls);
        let mut kick = Kick::<S> {
            force: &mut self.force[..n],
            torque: &mut self.torque[..n],
            inv_mass: &p.inv_mass[..n],
            mass: &p.mass[..n],
            inv_inertia: &p.inv_inertia[..n],
            radius: &p.radius[..n],
            vel: &mut p.vel[..n],
            omega: &mut p.omega[..n],
            inertia_factor: p.shape.inertia_factor(),
        };
        let (sums, kicked) = if PARALLEL {
            let chunks = self.neighbors.pair_chunks();
            let done = force_pass_and_kick::<S, SHEAR, LID, GRAVITY>(
                &input,
                chunks,
                &mut self.chunk_work,
                kick,
                dt,
                g,
            );
            // Scattered: more than one contact in eight crossed the chunks' ranges.
            self.scattered =
                8 * cross_chunk_contributions(&self.chunk_work) > done.0.grain_contacts as usize;
            done
        } else {
            // The drift zeroed the forces and torques.
            let lanes = &mut self.lanes;
            let sums = accumulate_forces::<S, SHEAR, LID>(&input, lanes, kick.force, kick.torque);
            // Through `range`: cut here to one length, the kick's loop loses its bounds
            // checks (cachegrind, when the kick was two loops: 2 % fewer instructions in
            // `dense-100` than `kick.run`).
            (sums, kick.range(0..n).run::<SHEAR, GRAVITY>(dt, g))
        };
        let forces_seconds = clock.lap();
        let KickSums {
            sum_mv2,
            sum_mvx,
            sum_mvy,
            sum_iw2,
        } = kicked;
        let base = self.base(t);
        if let Some((m, s)) = &mut self.mode {
            s.acceleration = m.acceleration(t, s.position, s.predicted, base, sums.wall_force);
            s.velocity += 0.5 * dt * s.acceleration;
        }
        let (box_position, vb, direction) = self.box_motion(t);
        let sum_mv_axis = match direction {
            Direction::Horizontal => sum_mvx,
            Direction::Vertical => sum_mvy,
        };
        let record = StepRecord {
            time: t,
            sums,
            kinetic: 0.5 * sum_mv2,
            rotational: if SHEAR {
                0.5 * sum_iw2
            } else {
                self.last.rotational
            },
            potential,
            sum_mv2_box: sum_mv2 - 2.0 * vb * sum_mv_axis + vb * vb * self.total_mass,
            box_velocity: vb,
            box_position,
            ..StepRecord::default()
        };
        let record = self.with_mode_terms(record);
        self.advance_ledger(&record);
        self.check(scene, &record)?;
        self.last = record;
        if let Some(parts) = &mut self.step_parts {
            parts.drift += drift_seconds;
            parts.neighbours += neighbours_seconds;
            parts.forces_and_kick += forces_seconds;
            parts.record += clock.lap();
        }
        Ok(())
    }

    /// Re-sorts the grains (and the per-grain workspace) into cell order for memory locality.
    /// It runs between the drift and the force pass, so the predicted velocities and spins the
    /// force pass reads are re-sorted with the grains.
    fn reorder(&mut self, scene: &mut Scene<S>) {
        self.neighbors.cell_order(&mut self.order);
        let p = &mut scene.particles;
        p.permute(&self.order, &mut self.scratch);
        permute_column(&mut self.force, &self.order, &mut self.scratch.vectors);
        permute_column(&mut self.torque, &self.order, &mut self.scratch.spins);
        permute_column(&mut self.vel_pred, &self.order, &mut self.scratch.vectors);
        permute_column(&mut self.omega_pred, &self.order, &mut self.scratch.spins);
        permute_column(
            &mut self.wall_constants,
            &self.order,
            &mut self.wall_scratch,
        );
        self.neighbors
            .rebuild_after_reorder(p, &self.model.grain_law);
    }

    /// The walls at time `t`: at the drive's position, or at the coupled mode's offset with the
    /// velocity the force pass evaluates at (the predicted one).
    fn walls(&self, t: f64) -> WallState {
        let (offset, velocity, direction) = match &self.mode {
            Some((m, s)) => (s.position, s.predicted, m.direction),
            None => self.box_motion(t),
        };
        S::walls(&self.model.container, offset, velocity, direction)
    }

    /// The box's offset [m], velocity [m/s] and direction at time `t` (a coupled mode's state
    /// after its kick).
    fn box_motion(&self, t: f64) -> (f64, f64, Direction) {
        match &self.mode {
            Some((m, s)) => (s.position, s.velocity, m.direction),
            None => (
                self.model.drive.position(t),
                self.model.drive.velocity(t),
                self.model.drive.direction(),
            ),
        }
    }

    /// The base's position and velocity at `t` (the drive's motion; a coupled mode's base).
    fn base(&self, t: f64) -> (f64, f64) {
        (self.model.drive.position(t), self.model.drive.velocity(t))
    }

    /// `record` with the coupled mode's energy, drive power and dissipation at its time.
    fn with_mode_terms(&self, mut record: StepRecord) -> StepRecord {
        if let Some((m, s)) = &self.mode {
            let t = record.time;
            let base = self.base(t);
            record.mode_energy = m.energy(s.position, s.velocity, base);
            record.drive_power = m.drive_power(t, s.position, s.velocity, base);
            record.mode_dissipation = m.dissipation(s.velocity, base);
        }
        record
    }

    /// The coupled mode and its state, if the box is a degree of freedom.
    pub fn mode(&self) -> Option<(&Mode, &ModeState)> {
        self.mode.as_ref().map(|(m, s)| (m, s))
    }

    /// Force pass at the scene's current state with `vel_pred = vel` (initialisation).
    fn forces(&mut self, scene: &Scene<S>) -> ForceSums {
        let p = &scene.particles;
        self.vel_pred.copy_from_slice(&p.vel);
        self.omega_pred.copy_from_slice(&p.omega);
        let input = force_input!(self, p, self.walls(scene.time));
        (self.kernels.forces)(&input, &mut self.force, &mut self.torque)
    }

    fn kinetic(&self, scene: &Scene<S>, vb: f64) -> (f64, f64, f64) {
        let p = &scene.particles;
        let mut k = 0.0;
        let mut r = 0.0;
        let mut kb = 0.0;
        for i in 0..p.len() {
            k += 0.5 * p.mass[i] * p.vel[i].norm_squared();
            r += 0.5
                * p.shape.inertia_factor()
                * p.mass[i]
                * p.radius[i].powi(2)
                * p.omega[i].dot(&p.omega[i]);
            kb += p.mass[i]
                * (p.vel[i] - self.box_motion(scene.time).2.vector::<S::Vector>(vb)).norm_squared();
        }
        (k, r, kb)
    }

    /// Trapezoid rule over the step; checks the balance at the end of each window. With a
    /// coupled mode the system is grains and mode: the walls' power is internal, the drive's
    /// power comes in and the modal damping dissipates too.
    fn advance_ledger(&mut self, record: &StepRecord) {
        let half_dt = 0.5 * self.dt;
        let last = &self.last;
        if self.mode.is_some() {
            self.ledger.work_walls += half_dt * (last.drive_power + record.drive_power);
            self.ledger.work_dissipated +=
                half_dt * (last.mode_dissipation + record.mode_dissipation);
        } else {
            self.ledger.work_walls += half_dt * (last.sums.wall_power + record.sums.wall_power);
        }
        self.ledger.work_dissipated +=
            half_dt * (self.last.sums.dissipated() + record.sums.dissipated());
        self.ledger.steps += 1;
    }

    fn check(&mut self, scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        let energy = record.system_energy();
        if !energy.is_finite() {
            let p = &scene.particles;
            let grain = (0..p.len())
                .find(|&i| {
                    !(Vector::is_finite(&p.pos[i])
                        && Vector::is_finite(&p.vel[i])
                        && Spin::is_finite(&p.omega[i]))
                })
                .unwrap_or(0);
            return Err(self.unstable(scene, grain, Instability::NotFinite));
        }
        if record.sums.max_overlap_ratio > self.limits.max_overlap_ratio {
            return Err(self.unstable(
                scene,
                record.sums.max_overlap_grain as usize,
                Instability::Overlap {
                    ratio: record.sums.max_overlap_ratio,
                    limit: self.limits.max_overlap_ratio,
                },
            ));
        }
        if self.ledger.steps >= self.limits.ledger_window {
            let l = self.ledger;
            let change = energy - l.energy_start;
            let budget = l.work_walls - l.work_dissipated;
            // Energies are differences of totals of order m g y: allow their roundoff.
            let roundoff = 1e-10
                * (record.potential.abs()
                    + record.mode_energy.abs()
                    + record.sums.elastic_energy
                    + record.kinetic
                    + record.rotational);
            let scale = l.work_walls.abs()
                + l.work_dissipated
                + 0.01 * (record.kinetic + record.rotational);
            if change - budget > 0.1 * scale + roundoff + 1e-300 {
                return Err(self.unstable(
                    scene,
                    record.sums.max_overlap_grain as usize,
                    Instability::EnergyGain {
                        gained: change,
                        steps: l.steps,
                        budget,
                    },
                ));
            }
            self.ledger = Ledger {
                steps: 0,
                energy_start: energy,
                work_walls: 0.0,
                work_dissipated: 0.0,
            };
        }
        Ok(())
    }

    /// After a neighbour rebuild: every grain is still inside the box.
    fn check_inside(&self, scene: &Scene<S>) -> Result<(), CoreError> {
        let w = self.walls(scene.time);
        let p = &scene.particles;
        for i in 0..p.len() {
            let (x, r) = (p.pos[i], p.radius[i]);
            if S::outside(&w, x, r, self.features.lid) {
                let cause = Instability::LeftBox {
                    x: x.x(),
                    y: x.height(),
                    z: x.depth(),
                };
                return Err(self.unstable(scene, i, cause));
            }
        }
        Ok(())
    }

    /// The error for grain at column `index` (named by its stable id).
    fn unstable(&self, scene: &Scene<S>, index: usize, cause: Instability) -> CoreError {
        let grain = scene
            .particles
            .id
            .get(index)
            .map_or(index, |&id| id as usize);
        CoreError::Unstable {
            step: scene.step,
            time: scene.time,
            grain,
            cause,
            dt: self.dt,
            max_overlap_ratio: self.limits.max_overlap_ratio,
        }
    }
}
