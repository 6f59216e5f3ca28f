//! Observers see every step and may stop the run with an error. Measurements are observers; a
//! scene that asks for none pays for none. The observers here serve both dimensions.

use super::error::CoreError;
use super::math::{Vec2, Vector};
use super::plane::Plane;
use super::record::StepRecord;
use super::scene::Scene;
use super::space::Space;

/// Sees each step's state and record (of a 2D scene unless `S` says otherwise).
pub trait Observer<S: Space = Plane> {
    /// Called after every step.
    fn observe(&mut self, _scene: &Scene<S>, _record: &StepRecord) -> Result<(), CoreError> {
        Ok(())
    }
}

impl<S: Space> Observer<S> for () {}

/// Two observers in turn.
impl<S: Space, A: Observer<S>, B: Observer<S>> Observer<S> for (A, B) {
    fn observe(&mut self, scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        self.0.observe(scene, record)?;
        self.1.observe(scene, record)
    }
}

/// Work and energy of one driving cycle (or any window), integrated with the trapezoid rule.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CycleRecord {
    /// Duration [s].
    pub duration: f64,
    /// Energy dissipated by normal damping, grain–grain [J].
    pub normal_grain: f64,
    /// Energy dissipated by shear, grain–grain [J].
    pub shear_grain: f64,
    /// Energy dissipated by normal damping, grain–wall [J].
    pub normal_wall: f64,
    /// Energy dissipated by shear, grain–wall [J].
    pub shear_wall: f64,
    /// Work done by the walls on the grains [J].
    pub work_walls: f64,
    /// Mechanical energy of the grains at the start [J].
    pub energy_start: f64,
    /// Mechanical energy of the grains at the end [J].
    pub energy_end: f64,
    /// `∫ Σ m v² dt` (lab frame) [J s].
    pub int_mv2: f64,
    /// `∫ Σ m (v − v_box)² dt` (box frame) [J s].
    pub int_mv2_box: f64,
    /// `∫ v_box² dt` [m² / s].
    pub int_vbox2: f64,
    /// Energy dissipated in contacts beyond the [`super::forces::DEEP_COMPRESSIONS`] [J].
    pub deep: [f64; 2],
    /// Largest overlap ratio seen.
    pub max_overlap_ratio: f64,
    /// Steps in the window.
    pub steps: u64,
}

impl CycleRecord {
    /// Energy dissipated in all contacts [J].
    pub fn dissipated(&self) -> f64 {
        self.normal_grain + self.shear_grain + self.normal_wall + self.shear_wall
    }

    /// The dissipated energy two ways apart: walls' work − energy change − contacts [J].
    pub fn balance_residual(&self) -> f64 {
        self.work_walls - (self.energy_end - self.energy_start) - self.dissipated()
    }

    fn add_half_step(&mut self, r: &StepRecord, half_dt: f64) {
        let s = &r.sums;
        self.normal_grain += half_dt * s.normal_grain;
        self.shear_grain += half_dt * s.shear_grain;
        self.normal_wall += half_dt * s.normal_wall;
        self.shear_wall += half_dt * s.shear_wall;
        self.deep[0] += half_dt * s.deep[0];
        self.deep[1] += half_dt * s.deep[1];
        self.work_walls += half_dt * s.wall_power;
        self.int_mv2 += half_dt * r.sum_mv2();
        self.int_mv2_box += half_dt * r.sum_mv2_box;
        self.int_vbox2 += half_dt * r.box_velocity * r.box_velocity;
    }
}

/// Splits the run into windows of `steps_per_cycle` steps and integrates each (trapezoid).
#[derive(Debug, Clone)]
pub struct CycleRecorder {
    steps_per_cycle: u64,
    dt: f64,
    previous: StepRecord,
    current: CycleRecord,
    /// The finished cycles, in order.
    pub cycles: Vec<CycleRecord>,
}

impl CycleRecorder {
    /// Starts recording from `initial` (the record of the state the run starts from).
    pub fn new(steps_per_cycle: u64, dt: f64, initial: StepRecord, capacity: usize) -> Self {
        CycleRecorder {
            steps_per_cycle,
            dt,
            previous: initial,
            current: CycleRecord {
                energy_start: initial.energy(),
                ..Default::default()
            },
            cycles: Vec::with_capacity(capacity),
        }
    }
}

impl<S: Space> Observer<S> for CycleRecorder {
    fn observe(&mut self, _scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        let half = 0.5 * self.dt;
        let c = &mut self.current;
        c.add_half_step(&self.previous, half);
        c.add_half_step(record, half);
        c.steps += 1;
        c.duration += self.dt;
        c.max_overlap_ratio = c.max_overlap_ratio.max(record.sums.max_overlap_ratio);
        self.previous = *record;
        if c.steps == self.steps_per_cycle {
            c.energy_end = record.energy();
            let done = *c;
            self.cycles.push(done);
            self.current = CycleRecord {
                energy_start: done.energy_end,
                ..Default::default()
            };
        }
        Ok(())
    }
}

/// Cycle-averaged velocity field in the box frame on a `columns × rows` grid over
/// `[0, L] × [0, height]`: mass-weighted mean velocity of the grains relative to the box. In 3D
/// each cell spans the box's depth: the field is the depth average of `(v_x, v_y)`.
#[derive(Debug, Clone)]
pub struct VelocityField {
    /// Columns of the grid.
    pub columns: usize,
    /// Rows of the grid.
    pub rows: usize,
    /// Box length [m].
    pub length: f64,
    /// Height covered [m].
    pub height: f64,
    every: u64,
    mass: Vec<f64>,
    momentum: Vec<Vec2>,
    samples: u64,
    /// After this many samples the sums are copied to `first_*`: the window's first half, so
    /// that the two halves' difference measures the field's noise.
    split_after: u64,
    first_mass: Vec<f64>,
    first_momentum: Vec<Vec2>,
}

/// Which part of the sampling window a field is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldPart {
    /// The whole window.
    Whole,
    /// The samples up to the split.
    FirstHalf,
    /// The samples after the split.
    SecondHalf,
}

impl VelocityField {
    /// A field sampled every `every` steps.
    pub fn new(columns: usize, rows: usize, length: f64, height: f64, every: u64) -> Self {
        VelocityField {
            columns,
            rows,
            length,
            height,
            every: every.max(1),
            mass: vec![0.0; columns * rows],
            momentum: vec![Vec2::zeros(); columns * rows],
            samples: 0,
            split_after: u64::MAX,
            first_mass: vec![0.0; columns * rows],
            first_momentum: vec![Vec2::zeros(); columns * rows],
        }
    }

    /// The same field, whose first half ends after `samples` samples (the planned window's
    /// half).
    pub fn split_after(mut self, samples: u64) -> Self {
        self.split_after = samples.max(1);
        self
    }

    /// Whether the window was split (the first half is recorded).
    pub fn is_split(&self) -> bool {
        self.samples > self.split_after
    }

    /// Mean velocity of a cell in one part of the window [m/s] (see [`Self::velocity`]);
    /// `None` for a half of a window that was not split.
    pub fn velocity_of(&self, part: FieldPart, column: usize, row: usize) -> Option<Vec2> {
        let k = row * self.columns + column;
        let (m, p) = match part {
            FieldPart::Whole => return self.velocity(column, row),
            FieldPart::FirstHalf if self.is_split() => (self.first_mass[k], self.first_momentum[k]),
            FieldPart::SecondHalf if self.is_split() => (
                self.mass[k] - self.first_mass[k],
                self.momentum[k] - self.first_momentum[k],
            ),
            _ => return None,
        };
        // A half holds about half the typical mass.
        (m > 0.0 && m >= 0.5 * Self::MIN_OCCUPANCY * self.typical_mass()).then(|| p / m)
    }

    /// Fraction of a typical bed cell's time-summed mass below which a cell is left out: its
    /// mean comes from a few fast visits (grains flying over the bed surface) and is not flow.
    pub const MIN_OCCUPANCY: f64 = 0.25;

    /// Mean velocity of cell `(column, row)` [m/s]; `None` where grains were less than
    /// [`MIN_OCCUPANCY`](Self::MIN_OCCUPANCY) of the time (by mass) than in a typical occupied cell.
    pub fn velocity(&self, column: usize, row: usize) -> Option<Vec2> {
        let k = row * self.columns + column;
        (self.mass[k] > 0.0 && self.mass[k] >= Self::MIN_OCCUPANCY * self.typical_mass())
            .then(|| self.momentum[k] / self.mass[k])
    }

    /// Mean time-summed mass of the cells grains visited at all [kg].
    fn typical_mass(&self) -> f64 {
        let (sum, n) = self
            .mass
            .iter()
            .filter(|&&m| m > 0.0)
            .fold((0.0, 0usize), |(s, n), &m| (s + m, n + 1));
        if n == 0 {
            0.0
        } else {
            sum / n as f64
        }
    }

    /// Largest cell speed `V` [m/s] (paper Fig. 2).
    pub fn max_speed(&self) -> f64 {
        let mut v: f64 = 0.0;
        for r in 0..self.rows {
            for c in 0..self.columns {
                if let Some(u) = self.velocity(c, r) {
                    v = v.max(u.norm());
                }
            }
        }
        v
    }

    /// Number of samples taken.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

impl<S: Space> Observer<S> for VelocityField {
    fn observe(&mut self, scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        if !scene.step.is_multiple_of(self.every) {
            return Ok(());
        }
        self.samples += 1;
        let p = &scene.particles;
        let vb = S::Vector::along_x(record.box_velocity);
        for i in 0..p.len() {
            let xb = p.pos[i].x() - record.box_position;
            let y = p.pos[i].height();
            if !(0.0..self.length).contains(&xb) || !(0.0..self.height).contains(&y) {
                continue;
            }
            let c = ((xb / self.length * self.columns as f64) as usize).min(self.columns - 1);
            let r = ((y / self.height * self.rows as f64) as usize).min(self.rows - 1);
            let k = r * self.columns + c;
            self.mass[k] += p.mass[i];
            self.momentum[k] += (p.vel[i] - vb).in_plane() * p.mass[i];
        }
        if self.samples == self.split_after {
            self.first_mass.copy_from_slice(&self.mass);
            self.first_momentum.copy_from_slice(&self.momentum);
        }
        Ok(())
    }
}

/// An observer borrowed mutably is an observer.
impl<S: Space, O: Observer<S> + ?Sized> Observer<S> for &mut O {
    fn observe(&mut self, scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        (**self).observe(scene, record)
    }
}
