//! Initial states: grains at random, non-overlapping positions with random velocities. The
//! lattice, the jitter and the velocities are the [`Space`]'s; the draw order is fixed.

use super::container::BoxShape;
use super::error::CoreError;
use super::particles::{GrainShape, Particles};
use super::space::Space;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

pub use super::plane::RESTING_PACKING;

/// What the initial state should look like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Number of grains.
    pub grains: usize,
    /// Mean radius [m].
    pub radius: f64,
    /// Relative half-width of the uniform radius distribution.
    pub radius_spread: f64,
    /// Density [kg/m³].
    pub density: f64,
    /// Spheres or disks (their mass and inertia from radius and density).
    pub shape: GrainShape,
    /// Height of the region the grains are scattered over [m] (about twice the bed).
    pub region_height: f64,
    /// RMS speed of the random velocities [m/s].
    pub speed: f64,
    /// Seed: the same seed gives the same state.
    pub seed: u64,
}

/// Bed height at rest of `grains` disks of mean radius `radius` [m] in a 2D box of length
/// `length` [m], at [`RESTING_PACKING`] [m] ([`BoxShape::bed_height`] for any box).
pub fn bed_height(grains: usize, radius: f64, radius_spread: f64, length: f64) -> f64 {
    let mean_area =
        std::f64::consts::PI * radius * radius * (1.0 + radius_spread * radius_spread / 3.0);
    grains as f64 * mean_area / (RESTING_PACKING * length)
}

/// Scatters the grains over random sites of the space's lattice (2D: triangular; 3D: close
/// packed layers; pitch: the largest diameter plus 2 %) in the box up to `region_height`, each
/// jittered inside its site, so no two overlap. The region grows to the box height (or beyond,
/// if open) when the sites are too few.
pub fn random_bed<C: BoxShape>(
    container: &C,
    init: &InitialState,
) -> Result<Particles<C::Space>, CoreError> {
    let mut rng = Pcg64::seed_from_u64(init.seed);
    let s = init.radius_spread;
    let radii: Vec<f64> = (0..init.grains)
        .map(|_| init.radius * (1.0 + s * (2.0 * rng.random::<f64>() - 1.0)))
        .collect();
    let r_max = init.radius * (1.0 + s);
    let (mut sites, pitch) =
        C::Space::bed_sites(container, r_max, init.region_height, init.grains)?;
    // Partial Fisher–Yates: the first `grains` sites after it are a uniform random choice.
    for k in 0..init.grains {
        let j = rng.random_range(k..sites.len());
        sites.swap(k, j);
    }
    let mut particles = Particles::of_shape(init.shape);
    for (k, &r) in radii.iter().enumerate() {
        // Jitter inside the ball of radius (pitch/2 − r) around the site: no overlaps.
        let slack = (0.5 * pitch - r).max(0.0);
        let pos = C::Space::jitter(&mut rng, sites[k], slack, r, container);
        let vel = C::Space::random_velocity(&mut rng, init.speed);
        particles.push_sphere(pos, vel, r, init.density);
    }
    Ok(particles)
}

/// A standard normal deviate (Box–Muller).
pub(crate) fn normal(rng: &mut Pcg64) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
