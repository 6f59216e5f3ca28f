//! Neighbour search: a Verlet list with a skin, built from sorted cell bins in O(N log N)
//! (a rebuild re-sorts in O(N + m log m), m the grains that changed cell), with no grid
//! array, so a domain that is unbounded upwards (open box, grains flying metres high) costs
//! nothing extra.
//! A brute-force pair search is kept as the test oracle. The cell keys and the stencil of
//! neighbouring cells come from the [`Space`] (rows in 2D, rows and layers in 3D).

use super::contact::PairConstants;
use super::material::ContactLaw;
use super::math::Vector;
use super::particles::Particles;
use super::plane::Plane;
use super::space::{Space, MAX_STENCIL_ROWS};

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

/// The candidate pairs of one chunk of the cell-sorted grains (parallel stepping).
#[derive(Debug, Clone, Default)]
pub struct PairChunk {
    /// The pairs whose two grain indices lie in `range`, in the serial order of their grains:
    /// the force pass adds their forces with no test.
    pub pairs: Vec<Pair>,
    /// The other pairs of the chunk's grains (a partner's index outside `range`), in the same
    /// order: the force pass tests which partner is its own.
    pub border: Vec<Pair>,
    /// The sorted positions of the chunk's grains (the chunks' ranges tile `0..N`; after a
    /// re-sort into cell order these are grain indices too).
    pub range: std::ops::Range<usize>,
}

impl PairChunk {
    /// Moves the pairs with a grain index outside `range` to `border`, keeping the order of
    /// both lists.
    fn split_border(&mut self) {
        let PairChunk {
            pairs,
            border,
            range,
        } = self;
        border.clear();
        let inside = |g: u32| range.contains(&(g as usize));
        pairs.retain(|p| {
            let inner = inside(p.i) && inside(p.j);
            if !inner {
                border.push(*p);
            }
            inner
        });
    }

    /// Both lists.
    fn all(&self) -> impl Iterator<Item = &Pair> {
        self.pairs.iter().chain(&self.border)
    }
}

/// Verlet neighbour list: every pair closer than `R_i + R_j + skin` at the last build.
/// Valid while no grain has moved more than `skin / 2` since then.
///
/// The skin adapts at each rebuild (deterministically, from counts only): a larger skin means
/// fewer rebuilds but more candidate pairs. With `k` steps between rebuilds, `P` candidate
/// pairs and `C` contacts, the cost per step is about `(P − C) + c N / k` pair checks (`c`:
/// [`Space::REBUILD_COST`]), and both `P − C` and `k` grow about linearly with the skin, so the
/// best skin is near `s·sqrt(c N / (k (P − C)))`. A dense bed keeps a thin skin, a gas of fast
/// grains a thick one.
#[derive(Debug, Clone)]
pub struct NeighborList<S: Space = Plane> {
    skin: f64,
    skin_min: f64,
    skin_max: f64,
    steps_since_build: u64,
    pairs: Vec<Pair>,
    /// The pairs in chunks instead (parallel stepping; empty when serial).
    chunks: Vec<PairChunk>,
    keys: Vec<(u64, u32)>,
    /// Scratch of the re-sort: the grains whose cell changed (capacity N).
    moved: Vec<(u64, u32)>,
    /// Scratch of a parallel re-sort: the new key at each sorted position (N, or empty when
    /// serial).
    fresh: Vec<u64>,
    reference: Vec<S::Vector>,
    /// Upper bound of the largest displacement since the last build [m].
    displacement_bound: f64,
    builds: u64,
}

impl<S: Space> NeighborList<S> {
    /// An empty list with the given initial `skin` [m], adapted within `[skin/6, 6 skin]`;
    /// storage for `n` grains is reserved.
    pub fn new(skin: f64, n: usize) -> Self {
        NeighborList {
            skin,
            skin_min: skin / 6.0,
            skin_max: 6.0 * skin,
            steps_since_build: 0,
            pairs: Vec::with_capacity(4 * n + 16),
            chunks: Vec::new(),
            keys: Vec::with_capacity(n),
            moved: Vec::with_capacity(n),
            fresh: Vec::new(),
            reference: Vec::with_capacity(n),
            displacement_bound: f64::INFINITY,
            builds: 0,
        }
    }

    /// The candidate pairs of a serial list (empty when the pairs come in chunks).
    #[inline]
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The candidate pairs in chunks (parallel stepping; empty when serial).
    #[inline]
    pub fn pair_chunks(&self) -> &[PairChunk] {
        &self.chunks
    }

    /// Every candidate pair, serial or chunked.
    pub fn all_pairs(&self) -> impl Iterator<Item = &Pair> {
        self.pairs
            .iter()
            .chain(self.chunks.iter().flat_map(PairChunk::all))
    }

    /// Number of candidate pairs.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
            + self
                .chunks
                .iter()
                .map(|c| c.pairs.len() + c.border.len())
                .sum::<usize>()
    }

    /// Builds the pairs in `chunks` chunks of the cell-sorted grains (`chunks ≤ 1`: one serial
    /// list); a change empties the list, so the next [`update`](Self::update) rebuilds it. A
    /// chunked list is built on the current rayon pool.
    pub fn set_chunks(&mut self, chunks: usize) {
        let chunks = if chunks > 1 { chunks } else { 0 };
        if chunks == self.chunks.len() {
            return;
        }
        self.chunks = vec![PairChunk::default(); chunks];
        self.pairs = Vec::with_capacity(if chunks == 0 {
            self.keys.len() * 4 + 16
        } else {
            0
        });
        self.reference.clear();
        self.displacement_bound = f64::INFINITY;
    }

    /// The grains in cell order after the last build (a permutation of `0..N`): row by row,
    /// left to right (in 3D slabs left to right, columns bottom up within a slab, cells front to
    /// back). Re-sorting the grains in this order keeps neighbours close in memory.
    pub fn cell_order(&self, out: &mut Vec<u32>) {
        out.clear();
        out.extend(self.keys.iter().map(|k| k.1));
    }

    /// After the grains were re-sorted into [`cell_order`](Self::cell_order): renumbers the
    /// stored order to match and rebuilds the pairs with the new indices.
    pub fn rebuild_after_reorder(&mut self, particles: &Particles<S>, law: &ContactLaw) {
        for (k, slot) in self.keys.iter_mut().enumerate() {
            slot.1 = k as u32;
        }
        self.builds -= 1;
        self.build(particles, law);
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
        (self.pairs.capacity()
            + self
                .chunks
                .iter()
                .map(|c| c.pairs.capacity() + c.border.capacity())
                .sum::<usize>())
            * std::mem::size_of::<Pair>()
            + (self.keys.capacity() + self.moved.capacity()) * 16
            + self.fresh.capacity() * 8
            + self.reference.capacity() * std::mem::size_of::<S::Vector>()
    }

    /// Records that no grain moved farther than `max_step` [m] in the last step, and
    /// rebuilds the list if grains may have moved more than half the skin since the last
    /// build. The bound is cheap; when it trips, the exact displacements decide. `contacts` is
    /// the number of grain–grain contacts of the last force pass (it steers the skin).
    #[inline]
    pub fn update(
        &mut self,
        particles: &Particles<S>,
        law: &ContactLaw,
        max_step: f64,
        contacts: u32,
    ) -> bool {
        self.steps_since_build += 1;
        self.displacement_bound += max_step;
        if self.displacement_bound <= 0.5 * self.skin {
            return false;
        }
        if self.reference.len() == particles.len() {
            let moved = |(p, r): (&S::Vector, &S::Vector)| (*p - *r).norm_squared();
            let exact = if self.chunks.is_empty() {
                particles
                    .pos
                    .iter()
                    .zip(&self.reference)
                    .map(moved)
                    .fold(0.0, f64::max)
            } else {
                // The largest of exact values: the same whatever the order.
                use rayon::prelude::*;
                particles
                    .pos
                    .par_iter()
                    .zip(&self.reference)
                    .map(moved)
                    .reduce(|| 0.0, f64::max)
            }
            .sqrt();
            if exact <= 0.5 * self.skin {
                self.displacement_bound = exact;
                return false;
            }
        }
        self.adapt_skin(particles.len(), contacts);
        self.build(particles, law);
        true
    }

    fn adapt_skin(&mut self, n: usize, contacts: u32) {
        let k = self.steps_since_build.max(1) as f64;
        let spare = (self.pair_count() as f64 - contacts as f64).max(1.0);
        let factor = (S::REBUILD_COST * n as f64 / (k * spare))
            .sqrt()
            .clamp(0.7, 1.4);
        self.skin = (self.skin * factor).clamp(self.skin_min, self.skin_max);
    }

    /// Rebuilds the list from the current positions.
    pub fn build(&mut self, particles: &Particles<S>, law: &ContactLaw) {
        self.builds += 1;
        self.steps_since_build = 0;
        self.pairs.clear();
        self.reference.clear();
        self.reference.extend_from_slice(&particles.pos);
        self.displacement_bound = 0.0;
        let n = particles.len();
        if n < 2 {
            return;
        }
        let grid = self.sort_keys(particles);
        let stencil = S::stencil(&grid);
        if self.chunks.is_empty() {
            collect_pairs(
                &self.keys,
                0..n,
                &stencil,
                self.skin,
                particles,
                law,
                &mut self.pairs,
            );
            return;
        }
        // Chunk k: a contiguous run of sorted positions with about 1/T of the work.
        balance_chunks(&self.keys, &mut self.chunks);
        use rayon::prelude::*;
        let (keys, skin) = (&self.keys, self.skin);
        self.chunks.par_iter_mut().for_each(|chunk| {
            chunk.pairs.clear();
            let range = chunk.range.clone();
            collect_pairs(
                keys,
                range,
                &stencil,
                skin,
                particles,
                law,
                &mut chunk.pairs,
            );
            chunk.split_border();
        });
    }

    /// Sorts the grains by cell key (the keys of the current positions); returns the grid.
    fn sort_keys(&mut self, particles: &Particles<S>) -> S::Grid {
        let n = particles.len();
        let r_max = particles.radius.iter().copied().fold(0.0, f64::max);
        let cell = 2.0 * r_max + self.skin;
        let grid = S::grid(&particles.pos, cell);
        let key = |p: &S::Vector| S::cell_key(&grid, p);
        if self.keys.len() == n {
            let parallel = !self.chunks.is_empty();
            if parallel {
                // The keys on the pool, by sorted position; the re-sort then only compares.
                use rayon::prelude::*;
                self.fresh.resize(n, 0);
                self.fresh
                    .par_iter_mut()
                    .zip(&self.keys)
                    .for_each(|(k, slot)| *k = key(&particles.pos[slot.1 as usize]));
                let fresh = &self.fresh;
                resort_keys(&mut self.keys, &mut self.moved, parallel, |r, _| fresh[r]);
            } else {
                resort_keys(&mut self.keys, &mut self.moved, parallel, |_, g| {
                    key(&particles.pos[g as usize])
                });
            }
        } else {
            self.keys.clear();
            self.keys.extend(
                particles
                    .pos
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (key(p), i as u32)),
            );
            self.keys.sort_unstable();
        }
        grid
    }
}

/// The candidate pairs of the grains at sorted positions `range` of `keys` (the cell-sorted
/// `(key, grain)` list of all grains), appended to `pairs` in a fixed order: for each grain,
/// the rest of its cell and the next cell of its row, then each stencil row ahead.
fn collect_pairs<S: Space>(
    keys: &[(u64, u32)],
    range: std::ops::Range<usize>,
    stencil: &S::Stencil,
    skin: f64,
    particles: &Particles<S>,
    law: &ContactLaw,
    pairs: &mut Vec<Pair>,
) {
    let n = keys.len();
    // Where each stencil row's run starts in `keys`: monotone in the grain's key.
    let mut cursor = [0usize; MAX_STENCIL_ROWS];
    if let Some(&(first, _)) = keys.get(range.start) {
        for (c, &offset) in cursor.iter_mut().zip(stencil.as_ref()) {
            *c = keys.partition_point(|k| k.0 < first + offset);
        }
    }
    for a in range {
        let (key, i) = keys[a];
        // Same row: the rest of this cell and the cell to the right.
        let mut b = a + 1;
        while b < n && keys[b].0 <= key + 1 {
            consider(pairs, skin, particles, law, i, keys[b].1);
            b += 1;
        }
        // Other rows: three contiguous cells each (keys are contiguous along a row).
        for (upper, &offset) in cursor.iter_mut().zip(stencil.as_ref()) {
            let lo = key + offset;
            while *upper < n && keys[*upper].0 < lo {
                *upper += 1;
            }
            let mut b = *upper;
            while b < n && keys[b].0 <= lo + 2 {
                consider(pairs, skin, particles, law, i, keys[b].1);
                b += 1;
            }
        }
    }
}

/// The runs of equal keys in the sorted `keys`: one cell each.
fn cell_runs(keys: &[(u64, u32)]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    let mut a = 0;
    std::iter::from_fn(move || {
        let &(key, _) = keys.get(a)?;
        let start = a;
        while a < keys.len() && keys[a].0 == key {
            a += 1;
        }
        Some(start..a)
    })
}

/// Sets the chunks' ranges of sorted positions so that each holds about the same share of the
/// force pass's work. A grain's candidate pairs grow with the grains around it, so its weight
/// is one plus the grains in its cell: dense and dilute parts of the box (in 2D the cell keys
/// run row by row, bottom up) then get about the same work, not the same grains. Depends on the
/// keys only, so a run stays reproducible for a given thread count.
fn balance_chunks(keys: &[(u64, u32)], chunks: &mut [PairChunk]) {
    let count = chunks.len();
    if count == 0 {
        return;
    }
    let total: usize = cell_runs(keys).map(|c| c.len() * (1 + c.len())).sum();
    let (mut k, mut start, mut done) = (0, 0, 0usize);
    for cell in cell_runs(keys) {
        let weight = 1 + cell.len();
        for g in cell {
            done += weight;
            while k + 1 < count && done * count >= total * (k + 1) {
                chunks[k].range = start..g + 1;
                start = g + 1;
                k += 1;
            }
        }
    }
    for c in &mut chunks[k..] {
        c.range = start..start;
    }
    chunks[count - 1].range = start..keys.len();
}

/// Re-sorts the cell-sorted `(key, grain)` list `keys` for the new keys `key(position, grain)` in
/// O(N + m log m), `m` the grains whose cell changed. The grains that kept their key are still
/// in order (a subsequence of a sorted list): they are compacted to the front in place; the
/// others are sorted apart in `moved` (scratch, capacity N) and merged in from the back. The
/// pairs are distinct, so the order is the one any sort gives. (Insertion sort, used before,
/// is O(N) only while keys move a few places: in a 3D box a grain that changes slab moves by a
/// slab's cells, and at 10⁵ spheres it gave up at every rebuild.) `parallel`: sort a long
/// `moved` on the rayon pool.
fn resort_keys(
    keys: &mut [(u64, u32)],
    moved: &mut Vec<(u64, u32)>,
    parallel: bool,
    key: impl Fn(usize, u32) -> u64,
) {
    moved.clear();
    let mut kept = 0;
    for r in 0..keys.len() {
        let (old, g) = keys[r];
        let new = key(r, g);
        if new == old {
            keys[kept] = (old, g);
            kept += 1;
        } else {
            moved.push((new, g));
        }
    }
    if parallel && moved.len() > 4096 {
        use rayon::prelude::*;
        moved.par_sort_unstable();
    } else {
        moved.sort_unstable();
    }
    // From the back: the write position never passes an unread kept entry.
    let (mut i, mut w) = (kept, keys.len());
    while let Some(&m) = moved.last() {
        w -= 1;
        if i > 0 && keys[i - 1] > m {
            i -= 1;
            keys[w] = keys[i];
        } else {
            keys[w] = m;
            moved.pop();
        }
    }
}

/// Adds `(i, j)` to `pairs` if they are within `R_i + R_j + skin`. Inlined into the stencil
/// loops: most candidates fail the distance test, so the test must cost only itself.
#[inline(always)]
fn consider<S: Space>(
    pairs: &mut Vec<Pair>,
    skin: f64,
    particles: &Particles<S>,
    law: &ContactLaw,
    i: u32,
    j: u32,
) {
    let (iu, ju) = (i as usize, j as usize);
    // Both columns cut to one length: one bounds check per index.
    let n = particles.pos.len();
    let (pos, radius) = (&particles.pos[..n], &particles.radius[..n]);
    let r_sum = radius[iu] + radius[ju];
    let reach = r_sum + skin;
    if (pos[iu] - pos[ju]).norm_squared() < reach * reach {
        push_pair(pairs, particles, law, i, j, r_sum);
    }
}

/// Appends the pair `(i, j)` with its constants (out of line: few candidates get here).
#[inline(never)]
fn push_pair<S: Space>(
    pairs: &mut Vec<Pair>,
    particles: &Particles<S>,
    law: &ContactLaw,
    i: u32,
    j: u32,
    r_sum: f64,
) {
    let (iu, ju) = (i as usize, j as usize);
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

/// All pairs in contact (`|r_i − r_j| < R_i + R_j`), by checking every pair: the oracle the
/// cell list is tested against. Pairs come as `(min, max)` indices, sorted.
pub fn brute_force_contacts<S: Space>(particles: &Particles<S>) -> Vec<(u32, u32)> {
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
pub fn list_contacts<S: Space>(
    list: &NeighborList<S>,
    particles: &Particles<S>,
) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = list
        .all_pairs()
        .filter(|p| {
            (particles.pos[p.i as usize] - particles.pos[p.j as usize]).norm_squared()
                < p.r_sum * p.r_sum
        })
        .map(|p| (p.i.min(p.j), p.i.max(p.j)))
        .collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::resort_keys;

    /// The re-sort gives the order of a full sort, whichever keys change and by how much.
    #[test]
    fn resort_equals_a_full_sort() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for (n, share) in [(0, 0), (1, 1), (50, 0), (500, 3), (2000, 50), (20000, 60)] {
            let old: Vec<u64> = (0..n).map(|_| next() % 97).collect();
            let mut keys: Vec<(u64, u32)> = (0..n as u32).map(|g| (old[g as usize], g)).collect();
            keys.sort_unstable();
            // New keys: `share` % of the grains jump anywhere, the rest keep theirs.
            let new: Vec<u64> = old
                .iter()
                .map(|&k| if next() % 100 < share { next() % 97 } else { k })
                .collect();
            let mut expected: Vec<(u64, u32)> =
                (0..n as u32).map(|g| (new[g as usize], g)).collect();
            expected.sort_unstable();
            let mut moved = Vec::with_capacity(n);
            // The last case sorts its moved grains on the pool (more than 4096).
            resort_keys(&mut keys, &mut moved, n > 1000, |_, g| new[g as usize]);
            assert_eq!(keys, expected, "n = {n}, {share} % moved");
        }
    }
}
