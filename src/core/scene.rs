//! The scene: what is simulated (model) and its state (grains, time). `Scene` is plain state,
//! so a clone is a snapshot (the slow-cooling protocol restarts from one).

use super::container::BoxShape;
use super::drive::Drive;
use super::material::ContactLaw;
use super::particles::Particles;
use super::plane::Plane;
use super::space::Space;

/// The fixed physics of a scene (2D by default; `Model<Volume>` in a [`Cuboid`] box).
///
/// [`Cuboid`]: super::container::Cuboid
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model<S: Space = Plane> {
    /// Grain–grain contact law.
    pub grain_law: ContactLaw,
    /// Grain–wall contact law (the wall is a grain of infinite radius and mass).
    pub wall_law: ContactLaw,
    /// The box.
    pub container: S::Container,
    /// The box's prescribed motion.
    pub drive: Drive,
    /// Gravitational acceleration `g` [m/s²], acting along −y; 0 in space.
    pub gravity: f64,
}

impl<S: Space> Model<S> {
    /// Whether any contact has a tangential force (else no shear pass and no rotation).
    pub fn has_shear(&self) -> bool {
        self.grain_law.has_shear() || self.wall_law.has_shear() || self.front_back_law().has_shear()
    }

    /// The law of the front and back walls (3D): the box's own, or the wall law.
    pub fn front_back_law(&self) -> ContactLaw {
        self.container.front_back_law().unwrap_or(self.wall_law)
    }
}

/// The evolving state.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene<S: Space = Plane> {
    /// The grains.
    pub particles: Particles<S>,
    /// Time [s].
    pub time: f64,
    /// Number of steps taken.
    pub step: u64,
}

impl<S: Space> Scene<S> {
    /// A scene at `t = 0`.
    pub fn new(particles: Particles<S>) -> Self {
        Scene {
            particles,
            time: 0.0,
            step: 0,
        }
    }
}
