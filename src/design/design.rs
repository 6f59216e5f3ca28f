//! The validated design: SI values only, built once from a design file (see `spec`), trusted
//! everywhere inside.

use crate::core::material::ContactLaw;

/// A validated design. Every field is in SI units and has passed validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name of the design (file stem unless given); names the report folder.
    pub name: String,
    /// The mechanism's eigenmode the damper is fixed to.
    pub mechanism: Mechanism,
    /// The damper: box, grains, material.
    pub damper: Damper,
    /// Gravitational acceleration [m/s²], pointing down (−y). 0 for dampers in space.
    pub gravity: f64,
    /// Simulation settings.
    pub run: RunSettings,
}

/// The target eigenmode: the box moves as `x(t) = A sin(ωt)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mechanism {
    /// Frequency `f` [Hz]; `ω = 2π f`.
    pub frequency: f64,
    /// Displacement amplitude `A` [m] (resolved from amplitude, velocity amplitude or Γ).
    pub amplitude: f64,
    /// Modal mass `M` [kg] of the mode, if known (for the added damping ratio).
    pub modal_mass: Option<f64>,
}

/// The damper: a rectangular box partly filled with grains.
#[derive(Debug, Clone, PartialEq)]
pub struct Damper {
    /// Inner length `L` of the box along the shaking direction [m].
    pub box_length: f64,
    /// Inner height [m]; `None` for an open top (side walls without end).
    pub box_height: Option<f64>,
    /// Number of grains (resolved from a count or a fill fraction).
    pub grains: usize,
    /// Mean grain radius [m].
    pub radius: f64,
    /// Relative half-width of the uniform radius distribution: radii in `[R(1−s), R(1+s)]`.
    pub radius_spread: f64,
    /// Grain density [kg/m³]; grains are spheres, `m = (4/3)π R³ ρ`, `I = (2/5) m R²`.
    pub density: f64,
    /// Material name (preset name or "custom"), for reports.
    pub material_name: String,
    /// Contact law grain–grain.
    pub grain_law: ContactLaw,
    /// Contact law grain–wall (wall = grain of infinite radius and mass).
    pub wall_law: ContactLaw,
}

/// Settings of a simulation run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Driving cycles discarded before measuring.
    pub cycles_skip: usize,
    /// Driving cycles averaged.
    pub cycles_avg: usize,
    /// Seed of the random initial state.
    pub seed: u64,
    /// Time steps per Hertz contact time of the lightest pair at twice the largest impact speed.
    pub steps_per_contact: f64,
    /// Explicit time step [s], if given (must be at least 20 steps per contact).
    pub dt: Option<f64>,
    /// RMS speed of the random initial velocities [m/s].
    pub initial_speed: f64,
    /// Grid (columns, rows) of the cycle-averaged velocity field, if it is to be sampled.
    pub velocity_field: Option<(usize, usize)>,
}
