//! Frames of a run: the grains and the box at one instant, for pictures (snapshots, the
//! animation) and trajectory files. A frame holds plain 3-vectors in the lab frame (2D: `z = 0`
//! and the spin along `z`), so a 3D scene fills the same record; the box is its own record
//! ([`BoxState`]). Grains are stored in the order of their stable id, not of the core's
//! memory layout (which re-sorts them in space), so grain `k` is the same grain in every frame.
//!
//! [`FrameSampler`] is an observer plugged into [`super::run_observed`]: it keeps the frames of
//! the last whole cycles at chosen phases of the drive, reusing its buffers (no allocation in
//! the step loop once its ring is full).

use std::collections::VecDeque;

use crate::core::container::{BoxShape, Container, Cuboid};
use crate::core::math::{Vec2, Vec3};
use crate::core::observe::Observer;
use crate::core::plane::Plane;
use crate::core::record::StepRecord;
use crate::core::scene::Scene;
use crate::core::space::Space;
use crate::core::volume::Volume;
use crate::core::CoreError;

/// What a frame needs of a space beyond the core's traits: vectors and spins as 3-vectors, the
/// box's depth. Implemented for both spaces.
pub trait FrameSpace: Space {
    /// A position or velocity as `(x, y, z)` (2D: `z = 0`).
    fn xyz(v: &Self::Vector) -> [f64; 3];
    /// An angular velocity as `(ω_x, ω_y, ω_z)` [rad/s] (2D: along `z`).
    fn spin_xyz(w: &Self::Spin) -> [f64; 3];
    /// The box's depth `W` [m] (`None` in 2D).
    fn box_width(c: &Self::Container) -> Option<f64>;
}

impl FrameSpace for Plane {
    fn xyz(v: &Vec2) -> [f64; 3] {
        [v.x, v.y, 0.0]
    }
    fn spin_xyz(w: &f64) -> [f64; 3] {
        [0.0, 0.0, *w]
    }
    fn box_width(_: &Container) -> Option<f64> {
        None
    }
}

impl FrameSpace for Volume {
    fn xyz(v: &Vec3) -> [f64; 3] {
        [v.x, v.y, v.z]
    }
    fn spin_xyz(w: &Vec3) -> [f64; 3] {
        [w.x, w.y, w.z]
    }
    fn box_width(c: &Cuboid) -> Option<f64> {
        Some(c.width)
    }
}

/// The box at one instant, in the lab frame. Its inner space is
/// `[left, left + length] × [0, height] × [0, width]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxState {
    /// Position of the left wall `x_box(t)` [m].
    pub left: f64,
    /// Box velocity along `x` [m/s].
    pub velocity: f64,
    /// Inner length `L` [m].
    pub length: f64,
    /// Inner height [m]; `None` is an open top.
    pub height: Option<f64>,
    /// Inner depth `W` [m]; `None` in 2D.
    pub width: Option<f64>,
}

/// The grains and the box at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Steps taken.
    pub step: u64,
    /// Time [s].
    pub time: f64,
    /// Phase of the drive in cycles, in `[0, 1)`: `(ωt mod 2π) / 2π` (0 where the box passes
    /// its centre moving right).
    pub phase: f64,
    /// Spatial dimension of the scene (2 or 3).
    pub dimension: usize,
    /// The box.
    pub container: BoxState,
    /// Centre positions [m], lab frame, by grain id.
    pub pos: Vec<[f64; 3]>,
    /// Velocities [m/s], lab frame.
    pub vel: Vec<[f64; 3]>,
    /// Angular velocities [rad/s].
    pub spin: Vec<[f64; 3]>,
    /// Radii [m].
    pub radius: Vec<f64>,
}

impl Frame {
    /// An empty frame (buffers to be filled by [`Frame::capture`]).
    pub fn empty() -> Self {
        Frame {
            step: 0,
            time: 0.0,
            phase: 0.0,
            dimension: 2,
            container: BoxState {
                left: 0.0,
                velocity: 0.0,
                length: 0.0,
                height: None,
                width: None,
            },
            pos: vec![],
            vel: vec![],
            spin: vec![],
            radius: vec![],
        }
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the frame has no grains.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Fills this frame from `scene` (box from `record` and `container`), reusing its buffers.
    /// `steps_per_cycle` (0: unknown) gives the phase.
    pub fn capture<S: FrameSpace>(
        &mut self,
        scene: &Scene<S>,
        box_left: f64,
        box_velocity: f64,
        container: &S::Container,
        steps_per_cycle: u64,
    ) {
        let p = &scene.particles;
        let n = p.len();
        self.step = scene.step;
        self.time = scene.time;
        self.phase = if steps_per_cycle > 0 {
            (scene.step % steps_per_cycle) as f64 / steps_per_cycle as f64
        } else {
            0.0
        };
        self.dimension = S::DIMENSION;
        self.container = BoxState {
            left: box_left,
            velocity: box_velocity,
            length: container.length(),
            height: container.height(),
            width: S::box_width(container),
        };
        self.pos.resize(n, [0.0; 3]);
        self.vel.resize(n, [0.0; 3]);
        self.spin.resize(n, [0.0; 3]);
        self.radius.resize(n, 0.0);
        for i in 0..n {
            // Ids are the grains' indices when they were added: a permutation of 0..n.
            let k = (p.id[i] as usize).min(n - 1);
            self.pos[k] = S::xyz(&p.pos[i]);
            self.vel[k] = S::xyz(&p.vel[i]);
            self.spin[k] = S::spin_xyz(&p.omega[i]);
            self.radius[k] = p.radius[i];
        }
    }

    /// Speed of grain `k` relative to the box [m/s] (the box moves along `x`).
    pub fn box_frame_speed(&self, k: usize) -> f64 {
        let v = self.vel[k];
        let dx = v[0] - self.container.velocity;
        (dx * dx + v[1] * v[1] + v[2] * v[2]).sqrt()
    }

    /// Top of the picture [m]: the lid, or the highest grain top of an open box.
    pub fn top(&self) -> f64 {
        self.container.height.unwrap_or_else(|| {
            self.pos
                .iter()
                .zip(&self.radius)
                .map(|(p, r)| p[1] + r)
                .fold(0.0, f64::max)
        })
    }
}

/// Keeps the frames of the last `cycles` whole driving cycles at chosen phases: an observer for
/// [`super::run_observed`]. Phases are fractions of a cycle in `[0, 1)`, taken at the nearest
/// step (`round(phase × steps_per_cycle)`).
#[derive(Debug, Clone)]
pub struct FrameSampler<S: FrameSpace = Plane> {
    steps_per_cycle: u64,
    /// Step offsets within a cycle, sorted, distinct.
    offsets: Vec<u64>,
    /// Most frames kept.
    keep: usize,
    container: S::Container,
    frames: VecDeque<Frame>,
}

impl<S: FrameSpace> FrameSampler<S> {
    /// A sampler at `phases` (fractions of a cycle, each in `[0, 1)`) that keeps the last
    /// `cycles` cycles' frames. The run must start at phase 0 (every run of [`super::run`]
    /// does: the drive is `A sin ωt` from `t = 0`).
    pub fn new(
        steps_per_cycle: u64,
        phases: &[f64],
        cycles: usize,
        container: S::Container,
    ) -> Self {
        let spc = steps_per_cycle.max(1);
        let mut offsets: Vec<u64> = phases
            .iter()
            .map(|p| ((p.rem_euclid(1.0) * spc as f64).round() as u64) % spc)
            .collect();
        offsets.sort_unstable();
        offsets.dedup();
        let keep = offsets.len() * cycles.max(1);
        FrameSampler {
            steps_per_cycle: spc,
            offsets,
            keep,
            container,
            frames: VecDeque::with_capacity(keep),
        }
    }

    /// `count` evenly spaced phases per cycle (an animation), over the last `cycles` cycles.
    pub fn evenly(
        steps_per_cycle: u64,
        count: usize,
        cycles: usize,
        container: S::Container,
    ) -> Self {
        let phases: Vec<f64> = (0..count.max(1))
            .map(|k| k as f64 / count.max(1) as f64)
            .collect();
        Self::new(steps_per_cycle, &phases, cycles, container)
    }

    /// The frames kept, oldest first (time order).
    pub fn frames(&self) -> impl Iterator<Item = &Frame> {
        self.frames.iter()
    }

    /// The frames kept, oldest first.
    pub fn into_frames(self) -> Vec<Frame> {
        self.frames.into()
    }
}

impl<S: FrameSpace> Observer<S> for FrameSampler<S> {
    fn observe(&mut self, scene: &Scene<S>, record: &StepRecord) -> Result<(), CoreError> {
        let offset = scene.step % self.steps_per_cycle;
        if self.offsets.binary_search(&offset).is_err() {
            return Ok(());
        }
        let mut frame = if self.frames.len() >= self.keep {
            self.frames.pop_front().unwrap_or_else(Frame::empty)
        } else {
            Frame::empty()
        };
        frame.capture(
            scene,
            record.box_position,
            record.box_velocity,
            &self.container,
            self.steps_per_cycle,
        );
        self.frames.push_back(frame);
        Ok(())
    }
}

/// Which frames a run keeps for pictures: snapshots at `phases` of the last cycle, and an
/// animation of `animation_frames` evenly spaced frames per cycle over the last
/// `animation_cycles` cycles (none when 0).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameRequest {
    /// Phases of the snapshots, fractions of a cycle in `[0, 1)`.
    pub phases: Vec<f64>,
    /// Frames per cycle of the animation (0: no animation).
    pub animation_frames: usize,
    /// Cycles the animation covers.
    pub animation_cycles: usize,
}

impl FrameRequest {
    /// Phases of the snapshots by default: the box at its centre moving right (0), at its right
    /// turning point (¼), at its centre moving left (½), at its left turning point (¾).
    pub const DEFAULT_PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];
    /// Frames per cycle of the animation by default.
    pub const DEFAULT_ANIMATION_FRAMES: usize = 24;

    /// The default snapshots and an animation of `cycles` cycles.
    pub fn standard(cycles: usize) -> Self {
        FrameRequest {
            phases: Self::DEFAULT_PHASES.to_vec(),
            animation_frames: if cycles > 0 {
                Self::DEFAULT_ANIMATION_FRAMES
            } else {
                0
            },
            animation_cycles: cycles,
        }
    }
}

/// The frames a run kept.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frames {
    /// The snapshots, in time order (one cycle).
    pub snapshots: Vec<Frame>,
    /// The animation's frames, in time order.
    pub animation: Vec<Frame>,
}

/// [`super::run_observed`] with the frame samplers of `request` (and the caller's `observer`,
/// e.g. a trajectory writer, after them): the run and its frames.
pub fn run_with_frames<S, P, O>(
    plan: &super::RunPlan<S>,
    start: Option<Scene<S>>,
    progress: &mut P,
    request: &FrameRequest,
    observer: &mut O,
) -> Result<(super::RunOutput, Frames), super::RunError>
where
    S: super::RunSpace,
    P: super::Progress + ?Sized,
    O: Observer<S> + ?Sized,
{
    let container = plan.model.container;
    let spc = plan.steps_per_cycle;
    let mut snapshots = FrameSampler::<S>::new(spc, &request.phases, 1, container);
    let mut animation = (request.animation_frames > 0).then(|| {
        FrameSampler::<S>::evenly(
            spc,
            request.animation_frames,
            request.animation_cycles,
            container,
        )
    });
    let out = match animation.as_mut() {
        Some(a) => {
            super::run_observed(plan, start, progress, &mut (&mut snapshots, (a, observer)))?
        }
        None => super::run_observed(plan, start, progress, &mut (&mut snapshots, observer))?,
    };
    let frames = Frames {
        snapshots: snapshots.into_frames(),
        animation: animation.map(FrameSampler::into_frames).unwrap_or_default(),
    };
    Ok((out, frames))
}
