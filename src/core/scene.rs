//! The scene: what is simulated (model) and its state (grains, time). `Scene` is plain state,
//! so a clone is a snapshot (the slow-cooling protocol restarts from one).

use super::container::Container;
use super::drive::Drive;
use super::material::ContactLaw;
use super::particles::Particles;

/// The fixed physics of a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Grain–grain contact law.
    pub grain_law: ContactLaw,
    /// Grain–wall contact law (the wall is a grain of infinite radius and mass).
    pub wall_law: ContactLaw,
    /// The box.
    pub container: Container,
    /// The box's prescribed motion.
    pub drive: Drive,
    /// Gravitational acceleration `g` [m/s²], acting along −y; 0 in space.
    pub gravity: f64,
}

impl Model {
    /// Whether any contact has a tangential force (else no shear pass and no rotation).
    pub fn has_shear(&self) -> bool {
        self.grain_law.has_shear() || self.wall_law.has_shear()
    }
}

/// The evolving state.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The grains.
    pub particles: Particles,
    /// Time [s].
    pub time: f64,
    /// Number of steps taken.
    pub step: u64,
}

impl Scene {
    /// A scene at `t = 0`.
    pub fn new(particles: Particles) -> Self {
        Scene {
            particles,
            time: 0.0,
            step: 0,
        }
    }
}
