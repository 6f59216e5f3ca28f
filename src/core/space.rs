//! One core, two dimensions: the [`Space`] trait holds everything that differs between the 2D
//! scene (discs' centres in the plane, [`Plane`](super::plane::Plane)) and the 3D one (spheres in
//! a cuboid box, [`Volume`](super::volume::Volume)); every other part of the core (contact law,
//! force pass, integrator, ledger, guards, observers, neighbour list, initial bed) is written
//! once, generic over `S: Space`, with `S = Plane` as the default type, so `Particles`, `Scene`,
//! `Model`, `Simulation` and `Observer` written without a parameter are the 2D types.
//!
//! What a space decides:
//! * the vector type (positions, velocities, forces) and the spin type (angular velocity and
//!   torque: `f64` about `z` in 2D, a 3-vector in 3D), see [`super::math`];
//! * the tangential kinematics of a contact: the slip of the contact points, the shear force
//!   along it, and the torque it exerts (README "The model"; physics.md §2 in 2D, §7 in 3D);
//! * the walls: which walls a grain touches, with compression and inward normal (2D: left,
//!   right, floor, lid; 3D also the front wall `z = 0` and the back wall `z = W`, which may have
//!   their own contact law), and whether a grain has left the box;
//! * the cell key of the neighbour search and the stencil of neighbouring cells;
//! * the lattice, jitter and random velocities of the initial bed.
//!
//! Both spaces move spheres, `I = (2/5) m R²`, and shake the box along `x` with gravity along
//! `−y`. The code in 2D is the code it was before the core became generic: each method of the
//! 2D space performs the same floating-point operations in the same order (bit identity).

use std::fmt::Debug;

use rand_pcg::Pcg64;

use super::container::BoxShape;
use super::drive::Direction;
use super::error::CoreError;
use super::forces::WallState;
use super::math::{Spin, Vector};

/// Most stencil rows ahead of a cell in any space (3D: one in the same slab, three in the next).
pub const MAX_STENCIL_ROWS: usize = 4;

/// A wall a grain touches: compression `ξ` [m], unit normal into the box, and whether it is
/// a front or back wall (3D), which may have its own contact law.
pub type WallTouch<V> = (f64, V, bool);

/// The dimension-specific part of the core (module docs).
pub trait Space: Copy + Debug + Default + PartialEq + Send + Sync + 'static {
    /// Number of dimensions (2 or 3).
    const DIMENSION: usize;
    /// Packing fraction of a random bed of these grains at rest (2D: discs' centres in a layer;
    /// 3D: random close packing of spheres), used to estimate bed heights.
    const RESTING_PACKING: f64;
    /// The cost of a neighbour rebuild per grain (sort, cells, stencil) in candidate-pair checks
    /// of the force pass: it sets the adaptive skin ([`super::neighbors::NeighborList`]).
    const REBUILD_COST: f64;

    /// Positions [m], velocities [m/s], forces [N].
    type Vector: Vector;
    /// Angular velocities [rad/s] and torques [N m].
    type Spin: Spin;
    /// The tangential slip of a contact, as the law needs it (2D: the tangent and the signed
    /// slip along it; 3D: the tangential slip vector).
    type Slip: Copy;
    /// The shear force of a contact as reported (2D: signed `F_S` along `t̂` [N]; 3D: the
    /// tangential force vector on grain `i` [N]).
    type Shear: Copy + Debug + PartialEq + Send + Sync;
    /// The box.
    type Container: BoxShape<Space = Self>;
    /// The walls a grain touches (an array of [`WallTouch`]).
    type Walls: IntoIterator<Item = WallTouch<Self::Vector>>;
    /// The cell grid of one neighbour build.
    type Grid: Copy + Debug + Send + Sync;
    /// Key offsets of the first of each three-cell run of neighbouring cells ahead of a cell in
    /// other rows (at most [`MAX_STENCIL_ROWS`]); the next cell in the same row is implied.
    type Stencil: Copy + AsRef<[u64]> + Send + Sync;

    // --- Tangential kinematics (README "The model", physics.md §2 and §7). ---

    /// The slip of the contact points. `n` is the unit normal from the partner to grain `i`,
    /// `dv = v_i − v_j`, `spin = R_i ω_i + R_j ω_j` (no partner term for a wall).
    fn slip(n: Self::Vector, dv: Self::Vector, spin: Self::Spin) -> Self::Slip;
    /// `|v_t|` [m/s].
    fn slip_speed(slip: &Self::Slip) -> f64;
    /// The shear force of `magnitude` [N] on grain `i`, opposing the slip: its vector and its
    /// reported value (zero when the slip is zero).
    fn shear(slip: &Self::Slip, magnitude: f64) -> (Self::Vector, Self::Shear);
    /// The reported shear of a contact without tangential force.
    fn no_shear() -> Self::Shear;
    /// The torque on either partner per unit of its radius, `−n̂ × F_t` [N] (2D: `F_S`).
    fn torque_per_radius(n: Self::Vector, shear: Self::Shear) -> Self::Spin;

    // --- Walls. ---

    /// The walls at one instant, from the box and the box's offset [m] and velocity [m/s]
    /// along `direction`.
    fn walls(
        container: &Self::Container,
        offset: f64,
        velocity: f64,
        direction: Direction,
    ) -> WallState;
    /// The walls grain at `p` with radius `r` touches or may touch (entries with `ξ ≤ 0` are
    /// skipped by the caller); `None` when it is clear of every wall, the common case.
    fn touching_walls<const LID: bool>(
        walls: &WallState,
        p: Self::Vector,
        r: f64,
    ) -> Option<Self::Walls>;
    /// Whether the grain at `p` (radius `r`) is outside the box (a guard).
    fn outside(walls: &WallState, p: Self::Vector, r: f64, lid: bool) -> bool;

    // --- Neighbour cells. ---

    /// The grid of cubic cells of side `cell` [m] over the grains at `pos` (non-empty).
    fn grid(pos: &[Self::Vector], cell: f64) -> Self::Grid;
    /// The cell key of position `p`: keys of cells one apart along `x` differ by one, and the
    /// grid is padded so that the stencil never wraps into another row.
    fn cell_key(grid: &Self::Grid, p: &Self::Vector) -> u64;
    /// The stencil of the grid (see [`Space::Stencil`]).
    fn stencil(grid: &Self::Grid) -> Self::Stencil;

    // --- Initial bed. ---

    /// Lattice sites for at least `grains` grains of radius up to `r_max` [m] in the box, over
    /// `region_height` [m] or higher if needed; a refusal when they do not fit the lid.
    fn bed_sites(
        container: &Self::Container,
        r_max: f64,
        region_height: f64,
        grains: usize,
    ) -> Result<(Vec<Self::Vector>, f64), CoreError>;
    /// A random point within `slack` [m] of `site`, kept a radius `r` inside the box.
    fn jitter(
        rng: &mut Pcg64,
        site: Self::Vector,
        slack: f64,
        r: f64,
        container: &Self::Container,
    ) -> Self::Vector;
    /// A random velocity with Gaussian components, RMS speed `speed` [m/s].
    fn random_velocity(rng: &mut Pcg64, speed: f64) -> Self::Vector;
}
