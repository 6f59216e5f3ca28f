//! Initial states: grains at random, non-overlapping positions with random velocities.

use super::container::Container;
use super::error::CoreError;
use super::math::Vec2;
use super::particles::Particles;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Random packing fraction of disks at rest, used to estimate bed heights (2D, polydisperse).
pub const RESTING_PACKING: f64 = 0.82;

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
    /// Height of the region the grains are scattered over [m] (about twice the bed).
    pub region_height: f64,
    /// RMS speed of the random velocities [m/s].
    pub speed: f64,
    /// Seed: the same seed gives the same state.
    pub seed: u64,
}

/// Bed height at rest of `grains` disks of mean radius `radius` [m] in a box of length `length`
/// [m], at [`RESTING_PACKING`] [m].
pub fn bed_height(grains: usize, radius: f64, radius_spread: f64, length: f64) -> f64 {
    let mean_area =
        std::f64::consts::PI * radius * radius * (1.0 + radius_spread * radius_spread / 3.0);
    grains as f64 * mean_area / (RESTING_PACKING * length)
}

/// Scatters the grains over random sites of a triangular lattice (pitch: the largest diameter
/// plus 2 %) in `[0, L] × [0, region_height]`, each jittered inside its site, so no two overlap.
/// The region grows to the box height (or beyond, if open) when the sites are too few.
pub fn random_bed(container: &Container, init: &InitialState) -> Result<Particles, CoreError> {
    let mut rng = Pcg64::seed_from_u64(init.seed);
    let s = init.radius_spread;
    let radii: Vec<f64> = (0..init.grains)
        .map(|_| init.radius * (1.0 + s * (2.0 * rng.random::<f64>() - 1.0)))
        .collect();
    let r_max = init.radius * (1.0 + s);
    let pitch = 2.0 * r_max * 1.02;
    let row_height = pitch * 3f64.sqrt() / 2.0;
    let length = container.length;
    let per_row_even = ((length - 2.0 * r_max) / pitch).floor() as usize + 1;
    if length < 2.0 * r_max * 1.02 {
        return Err(CoreError::BoxTooShort {
            length,
            diameter: 2.0 * r_max,
        });
    }
    let rows_for = |h: f64| (((h - 2.0 * r_max) / row_height).floor() as usize) + 1;
    let sites_in = |rows: usize| {
        (0..rows)
            .map(|k| {
                if k % 2 == 0 {
                    per_row_even
                } else {
                    per_row_odd(length, r_max, pitch)
                }
            })
            .sum::<usize>()
    };
    let mut rows = rows_for(init.region_height.max(pitch));
    while sites_in(rows) < init.grains {
        rows += 1;
    }
    if let Some(h) = container.height {
        let max_rows = if h >= 2.0 * r_max { rows_for(h) } else { 0 };
        if rows > max_rows {
            return Err(CoreError::BedDoesNotFit {
                grains: init.grains,
                r_max,
                length,
                height: h,
                room: sites_in(max_rows),
            });
        }
    }
    let mut sites = Vec::with_capacity(sites_in(rows));
    for k in 0..rows {
        let y = r_max + k as f64 * row_height;
        let (x0, count) = if k % 2 == 0 {
            (r_max, per_row_even)
        } else {
            (r_max + 0.5 * pitch, per_row_odd(length, r_max, pitch))
        };
        for c in 0..count {
            sites.push(Vec2::new(x0 + c as f64 * pitch, y));
        }
    }
    // Partial Fisher–Yates: the first `grains` sites after it are a uniform random choice.
    for k in 0..init.grains {
        let j = rng.random_range(k..sites.len());
        sites.swap(k, j);
    }
    let sigma = init.speed / 2f64.sqrt();
    let mut particles = Particles::default();
    for (k, &r) in radii.iter().enumerate() {
        // Jitter inside the disk of radius (pitch/2 − r) around the site: no overlaps.
        let slack = (0.5 * pitch - r).max(0.0);
        let (jr, ja) = (
            slack * rng.random::<f64>().sqrt(),
            std::f64::consts::TAU * rng.random::<f64>(),
        );
        let mut pos = sites[k] + Vec2::new(jr * ja.cos(), jr * ja.sin());
        pos.x = pos.x.clamp(r, length - r);
        pos.y = pos.y.max(r);
        let vel = Vec2::new(normal(&mut rng) * sigma, normal(&mut rng) * sigma);
        particles.push_sphere(pos, vel, r, init.density);
    }
    Ok(particles)
}

fn per_row_odd(length: f64, r_max: f64, pitch: f64) -> usize {
    let usable = length - 2.0 * r_max - 0.5 * pitch;
    if usable < 0.0 {
        0
    } else {
        (usable / pitch).floor() as usize + 1
    }
}

/// A standard normal deviate (Box–Muller).
fn normal(rng: &mut Pcg64) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
