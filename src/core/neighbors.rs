//! Neighbour search: a Verlet list with a skin, built from sorted cell bins in O(N log N)
//! (nearly sorted input sorts in about O(N)), with no grid array, so a domain that is
//! unbounded upwards (open box, grains flying metres high) costs nothing extra.
//! A brute-force pair search is kept as the test oracle.

use super::contact::PairConstants;
use super::material::ContactLaw;
use super::math::Vec2;
use super::particles::Particles;

/// A candidate pair with its constants, fixed between rebuilds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// First grain.
    pub i: u32,
    /// Second grain.
    pub j: u32,
    /// `R_i + R_j` [m].
    pub r_sum: f64,
    /// Pair constants of the contact law.
    pub constants: PairConstants,
}

/// Verlet neighbour list: every pair closer than `R_i + R_j + skin` at the last build.
/// Valid while no grain has moved more than `skin / 2` since then.
#[derive(Debug, Clone)]
pub struct NeighborList {
    skin: f64,
    pairs: Vec<Pair>,
    keys: Vec<(u64, u32)>,
    reference: Vec<Vec2>,
    /// Upper bound of the largest displacement since the last build [m].
    displacement_bound: f64,
    builds: u64,
}

impl NeighborList {
    /// An empty list with the given `skin` [m]; storage for `n` grains is reserved.
    pub fn new(skin: f64, n: usize) -> Self {
        NeighborList {
            skin,
            pairs: Vec::with_capacity(4 * n + 16),
            keys: Vec::with_capacity(n),
            reference: Vec::with_capacity(n),
            displacement_bound: f64::INFINITY,
            builds: 0,
        }
    }

    /// The candidate pairs.
    #[inline]
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// Number of rebuilds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The skin [m].
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Heap memory held [bytes].
    pub fn memory_bytes(&self) -> usize {
        self.pairs.capacity() * std::mem::size_of::<Pair>()
            + self.keys.capacity() * 16
            + self.reference.capacity() * 16
    }

    /// Records that no grain moved farther than `max_step` [m] in the last step, and
    /// rebuilds the list if grains may have moved more than half the skin since the last
    /// build. The bound is cheap; when it trips, the exact displacements decide.
    #[inline]
    pub fn update(&mut self, particles: &Particles, law: &ContactLaw, max_step: f64) -> bool {
        self.displacement_bound += max_step;
        if self.displacement_bound <= 0.5 * self.skin {
            return false;
        }
        if self.reference.len() == particles.len() {
            let exact = particles
                .pos
                .iter()
                .zip(&self.reference)
                .map(|(p, r)| (p - r).norm_squared())
                .fold(0.0, f64::max)
                .sqrt();
            if exact <= 0.5 * self.skin {
                self.displacement_bound = exact;
                return false;
            }
        }
        self.build(particles, law);
        true
    }

    /// Rebuilds the list from the current positions.
    pub fn build(&mut self, particles: &Particles, law: &ContactLaw) {
        self.builds += 1;
        self.pairs.clear();
        self.reference.clear();
        self.reference.extend_from_slice(&particles.pos);
        self.displacement_bound = 0.0;
        let n = particles.len();
        if n < 2 {
            return;
        }
        let r_max = particles.radius.iter().copied().fold(0.0, f64::max);
        let cell = 2.0 * r_max + self.skin;
        let (mut x_min, mut x_max, mut y_min) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
        for p in &particles.pos {
            x_min = x_min.min(p.x);
            x_max = x_max.max(p.x);
            y_min = y_min.min(p.y);
        }
        // One padding column on each side: the stencil below never wraps into another row.
        let nx = ((x_max - x_min) / cell) as u64 + 3;
        self.keys.clear();
        self.keys
            .extend(particles.pos.iter().enumerate().map(|(i, p)| {
                let cx = ((p.x - x_min) / cell) as u64 + 1;
                let cy = ((p.y - y_min) / cell) as u64;
                (cy * nx + cx, i as u32)
            }));
        self.keys.sort_unstable();
        let (keys, pairs, skin) = (&self.keys, &mut self.pairs, self.skin);
        let mut upper = 0;
        for a in 0..n {
            let (key, i) = keys[a];
            // Same row: the rest of this cell and the cell to the right.
            let mut b = a + 1;
            while b < n && keys[b].0 <= key + 1 {
                consider(pairs, skin, particles, law, i, keys[b].1);
                b += 1;
            }
            // Row above: the three cells over this one (keys are contiguous).
            let lo = key + nx - 1;
            while upper < n && keys[upper].0 < lo {
                upper += 1;
            }
            let mut b = upper;
            while b < n && keys[b].0 <= key + nx + 1 {
                consider(pairs, skin, particles, law, i, keys[b].1);
                b += 1;
            }
        }
    }
}

/// Adds `(i, j)` to `pairs` if they are within `R_i + R_j + skin`.
#[inline]
fn consider(
    pairs: &mut Vec<Pair>,
    skin: f64,
    particles: &Particles,
    law: &ContactLaw,
    i: u32,
    j: u32,
) {
    {
        let (iu, ju) = (i as usize, j as usize);
        let r_sum = particles.radius[iu] + particles.radius[ju];
        let reach = r_sum + skin;
        if (particles.pos[iu] - particles.pos[ju]).norm_squared() < reach * reach {
            let constants = PairConstants::grains(
                law,
                particles.radius[iu],
                particles.radius[ju],
                particles.mass[iu],
                particles.mass[ju],
            );
            pairs.push(Pair {
                i,
                j,
                r_sum,
                constants,
            });
        }
    }
}

/// All pairs in contact (`|r_i − r_j| < R_i + R_j`), by checking every pair: the oracle the
/// cell list is tested against. Pairs come as `(min, max)` indices, sorted.
pub fn brute_force_contacts(particles: &Particles) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..particles.len() {
        for j in i + 1..particles.len() {
            let r_sum = particles.radius[i] + particles.radius[j];
            if (particles.pos[i] - particles.pos[j]).norm_squared() < r_sum * r_sum {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

/// The pairs of `list` actually in contact now, as sorted `(min, max)` indices.
pub fn list_contacts(list: &NeighborList, particles: &Particles) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = list
        .pairs()
        .iter()
        .filter(|p| {
            (particles.pos[p.i as usize] - particles.pos[p.j as usize]).norm_squared()
                < p.r_sum * p.r_sum
        })
        .map(|p| (p.i.min(p.j), p.i.max(p.j)))
        .collect();
    out.sort_unstable();
    out
}
