//! The rigid box: flat walls as half-planes, in the box frame. 2D: `[0, L] × [0, H]`
//! ([`Container`]); 3D: `[0, L] × [0, H] × [0, W]` ([`Cuboid`]), `y` up, shaken along `x`.

use std::fmt::Debug;

use super::init::bed_height;
use super::material::ContactLaw;
use super::space::Space;
use super::{plane::Plane, volume::Volume};

/// What every box tells the core, whatever its space.
pub trait BoxShape: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// The space the box belongs to.
    type Space: Space<Container = Self>;
    /// Inner length `L` along the shaking direction [m].
    fn length(&self) -> f64;
    /// Inner height [m]; `None` is an open top.
    fn height(&self) -> Option<f64>;
    /// The front and back walls' own contact law, if they have one (3D; `None`: the wall law).
    fn front_back_law(&self) -> Option<ContactLaw> {
        None
    }
    /// Bed height at rest [m] of `grains` grains of mean radius `radius` [m] with relative
    /// half-spread `radius_spread`, at the space's resting packing fraction.
    fn bed_height(&self, grains: usize, radius: f64, radius_spread: f64) -> f64;
}

/// The inner box in 2D. In the lab frame the left wall is at `x_box(t)`, the right wall at
/// `x_box(t) + length`, the floor at `y = 0` and the lid (if any) at `y = height`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Container {
    /// Inner length `L` along the shaking direction [m].
    pub length: f64,
    /// Inner height [m]; `None` is an open top (side walls without end).
    pub height: Option<f64>,
}

impl BoxShape for Container {
    type Space = Plane;
    fn length(&self) -> f64 {
        self.length
    }
    fn height(&self) -> Option<f64> {
        self.height
    }
    fn bed_height(&self, grains: usize, radius: f64, radius_spread: f64) -> f64 {
        bed_height(grains, radius, radius_spread, self.length)
    }
}

/// The inner box in 3D: the 2D box given a depth. In the lab frame the side walls are at
/// `x_box(t)` and `x_box(t) + length`, the front wall at `z = 0`, the back wall at `z = width`,
/// the floor at `y = 0` and the lid (if any) at `y = height`. All walls move with the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    /// Inner length `L` along the shaking direction [m].
    pub length: f64,
    /// Inner width `W` (depth, along `z`) [m].
    pub width: f64,
    /// Inner height [m]; `None` is an open top.
    pub height: Option<f64>,
    /// The front and back walls' contact law; `None`: the model's wall law. A frictionless law
    /// here makes a box one grain deep behave as the 2D scene (the bridge test).
    pub front_back_law: Option<ContactLaw>,
}

impl BoxShape for Cuboid {
    type Space = Volume;
    fn length(&self) -> f64 {
        self.length
    }
    fn height(&self) -> Option<f64> {
        self.height
    }
    fn front_back_law(&self) -> Option<ContactLaw> {
        self.front_back_law
    }
    fn bed_height(&self, grains: usize, radius: f64, radius_spread: f64) -> f64 {
        // ⟨R³⟩ of radii uniform in R (1 ± s): R³ (1 + s²).
        let mean_volume = 4.0 / 3.0
            * std::f64::consts::PI
            * radius.powi(3)
            * (1.0 + radius_spread * radius_spread);
        grains as f64 * mean_volume / (Volume::RESTING_PACKING * self.length * self.width)
    }
}
