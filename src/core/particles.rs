//! Grain state as columns (struct of arrays): the force pass reads `pos` while it writes forces.

use super::math::Spin;
use super::plane::Plane;
use super::space::Space;

/// What the grains are, for their mass and moment of inertia (one shape for all grains).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum GrainShape {
    /// Solid spheres: `m = (4/3) π R³ ρ`, `I = (2/5) m R²`.
    #[default]
    Sphere,
    /// Disks of `thickness` [m] (2D grains with mass per unit thickness, `m ∝ R²`):
    /// `m = π R² t ρ`, `I = (1/2) m R²`.
    Disk {
        /// Thickness [m].
        thickness: f64,
    },
}

impl GrainShape {
    /// Mass of a grain of `radius` [m] and `density` [kg/m³] [kg].
    pub fn mass(&self, radius: f64, density: f64) -> f64 {
        match *self {
            GrainShape::Sphere => sphere_mass(radius, density),
            GrainShape::Disk { thickness } => {
                std::f64::consts::PI * radius * radius * thickness * density
            }
        }
    }

    /// `k` in `I = k m R²` [-].
    pub fn inertia_factor(&self) -> f64 {
        match self {
            GrainShape::Sphere => 0.4,
            GrainShape::Disk { .. } => 0.5,
        }
    }
}

/// The grains: spheres (or disks), moving in the plane (2D, the default) or in space (3D).
/// Index `i` is the same grain in every column.
#[derive(Debug, Clone, PartialEq)]
pub struct Particles<S: Space = Plane> {
    /// Centre positions in the lab frame [m].
    pub pos: Vec<S::Vector>,
    /// Velocities in the lab frame [m/s].
    pub vel: Vec<S::Vector>,
    /// Angular velocities [rad/s]: counter-clockwise about `z` in 2D, vectors in 3D.
    pub omega: Vec<S::Spin>,
    /// Radii [m].
    pub radius: Vec<f64>,
    /// Masses [kg].
    pub mass: Vec<f64>,
    /// `1/m` [1/kg].
    pub inv_mass: Vec<f64>,
    /// `1/I` with `I = k m R²` (`k` of [`Particles::shape`]) [1/(kg m²)].
    pub inv_inertia: Vec<f64>,
    /// Stable identity of each grain (its index when it was added): the columns may be
    /// re-sorted in space for memory locality, and errors name grains by this id.
    pub id: Vec<u32>,
    /// The grains' shape (spheres unless set before the first grain is added).
    pub shape: GrainShape,
}

/// `Particles::default()` is the empty 2D set (written without a type, as before the core
/// became generic); [`Particles::new`] is the empty set of any space.
impl Default for Particles<Plane> {
    fn default() -> Self {
        Particles::new()
    }
}

impl<S: Space> Particles<S> {
    /// No grains.
    pub fn new() -> Self {
        Particles {
            pos: Vec::new(),
            vel: Vec::new(),
            omega: Vec::new(),
            radius: Vec::new(),
            mass: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            id: Vec::new(),
            shape: GrainShape::Sphere,
        }
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// No grains yet, of `shape`.
    pub fn of_shape(shape: GrainShape) -> Self {
        Particles {
            shape,
            ..Particles::new()
        }
    }

    /// Adds a grain of [`Particles::shape`] (a solid sphere by default) of `radius` [m] and
    /// `density` [kg/m³].
    pub fn push_sphere(&mut self, pos: S::Vector, vel: S::Vector, radius: f64, density: f64) {
        let mass = self.shape.mass(radius, density);
        let k = self.shape.inertia_factor();
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push(S::Spin::zero());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / (k * mass * radius * radius));
        self.id.push(self.id.len() as u32);
    }

    /// Reorders every column so that grain `k` becomes the former grain `order[k]`.
    /// `order` must be a permutation of `0..len`; `scratch` buffers avoid allocation.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch<S>) {
        permute_column(&mut self.pos, order, &mut scratch.vectors);
        permute_column(&mut self.vel, order, &mut scratch.vectors);
        permute_column(&mut self.omega, order, &mut scratch.spins);
        permute_column(&mut self.radius, order, &mut scratch.scalars);
        permute_column(&mut self.mass, order, &mut scratch.scalars);
        permute_column(&mut self.inv_mass, order, &mut scratch.scalars);
        permute_column(&mut self.inv_inertia, order, &mut scratch.scalars);
        permute_column(&mut self.id, order, &mut scratch.ids);
    }

    /// Total mass [kg].
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Heap memory held by the columns [bytes].
    pub fn memory_bytes(&self) -> usize {
        (self.pos.capacity() + self.vel.capacity()) * std::mem::size_of::<S::Vector>()
            + self.omega.capacity() * std::mem::size_of::<S::Spin>()
            + (self.radius.capacity()
                + self.mass.capacity()
                + self.inv_mass.capacity()
                + self.inv_inertia.capacity())
                * 8
            + self.id.capacity() * 4
    }
}

/// Mass of a solid sphere `(4/3) π R³ ρ` [kg].
pub fn sphere_mass(radius: f64, density: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * density
}

/// Scratch buffers for [`Particles::permute`] and the workspace columns permuted with it.
#[derive(Debug, Clone)]
pub struct PermuteScratch<S: Space = Plane> {
    /// For vector columns.
    pub vectors: Vec<S::Vector>,
    /// For spin columns.
    pub spins: Vec<S::Spin>,
    /// For scalar columns.
    pub scalars: Vec<f64>,
    /// For id columns.
    pub ids: Vec<u32>,
}

impl<S: Space> PermuteScratch<S> {
    /// Buffers for `n` grains.
    pub fn with_capacity(n: usize) -> Self {
        PermuteScratch {
            vectors: Vec::with_capacity(n),
            spins: Vec::with_capacity(n),
            scalars: Vec::with_capacity(n),
            ids: Vec::with_capacity(n),
        }
    }
}

impl<S: Space> Default for PermuteScratch<S> {
    fn default() -> Self {
        Self::with_capacity(0)
    }
}

/// `column[k] = old column[order[k]]`, through `scratch` (no allocation once it has capacity).
pub fn permute_column<T: Copy>(column: &mut [T], order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&k| column[k as usize]));
    column.copy_from_slice(scratch);
}
