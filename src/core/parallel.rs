//! Large scenes on every core: the parallel force pass and the splitting of the integration
//! stages into fixed chunks.
//!
//! Determinism for a given thread count `T`: the grains (and the neighbour list's cell-sorted
//! keys) are split into `T` chunks whose bounds depend only on the state and `T`; each chunk's sums
//! are formed in a fixed order within it (its inner pairs, then its border pairs, each in the
//! serial order), and the chunks' results are combined in a fixed order (a fixed binary tree
//! over the chunks). Which thread runs which chunk, and when, does not matter.
//!
//! The force pass: the candidate pairs come in `T` chunks (those of the grains in each chunk of
//! the cell-sorted keys, [`PairChunk`], balanced by the grains around each grain), and chunk
//! `k` owns the range of grain indices of its sorted positions.
//! Since the grains are kept close to cell order (re-sorted every few rebuilds), most pairs of a
//! chunk join two of its own grains: the build lists them apart ([`PairChunk::pairs`]), and
//! their forces go straight into the force column with no test. The few others (grains within
//! a layer of cells of the range's end, [`PairChunk::border`]) add to the partner they own, and
//! list the other contribution to add after, in chunk and pair order. Then every grain gets its
//! wall contacts and its stage-2 kick while its force is in cache. Memory stays linear in `N`.

use super::forces::{
    accumulate_pairs, accumulate_walls, pair_contact, ForceInput, ForceSums, PairLanes, WallLanes,
};
use super::integrator::{Kick, KickSums};
use super::math::Spin;
use super::neighbors::PairChunk;
use super::space::Space;

/// Something that can be cut into two contiguous ranges (a set of column slices).
pub(crate) trait Split: Sized + Send {
    /// Number of grains in the range.
    fn len(&self) -> usize;
    /// The first `mid` grains and the rest.
    fn split_at(self, mid: usize) -> (Self, Self);
}

/// Implements [`Split`] for a set of column slices of one range of grains: each `ref` column is
/// cut with `split_at`, each `mut` column with `split_at_mut`, each `copy` field goes to both
/// halves; the length is that of the first `mut` column.
macro_rules! split_columns {
    ($ty:ident { ref: [$($r:ident),*], mut: [$m0:ident $(, $m:ident)*] $(, copy: [$($c:ident),*])? }) => {
        impl<S: Space> $crate::core::parallel::Split for $ty<'_, S> {
            fn len(&self) -> usize {
                self.$m0.len()
            }

            fn split_at(self, mid: usize) -> (Self, Self) {
                $(let $r = self.$r.split_at(mid);)*
                let $m0 = self.$m0.split_at_mut(mid);
                $(let $m = self.$m.split_at_mut(mid);)*
                (
                    $ty { $($r: $r.0,)* $m0: $m0.0, $($m: $m.0,)* $($($c: self.$c,)*)? },
                    $ty { $($r: $r.1,)* $m0: $m0.1, $($m: $m.1,)* $($($c: self.$c,)*)? },
                )
            }
        }
    };
}
pub(crate) use split_columns;

/// Runs `f(piece, offset)` on `pieces` contiguous pieces of `p` (bounds `len · k / pieces`) in
/// parallel on the current rayon pool, and combines the results left to right in a fixed
/// binary tree: the result depends on `pieces`, never on the scheduling.
pub(crate) fn split_run<P, R, F, C>(p: P, offset: usize, pieces: usize, f: &F, combine: &C) -> R
where
    P: Split,
    R: Send,
    F: Fn(P, usize) -> R + Sync,
    C: Fn(R, R) -> R + Sync,
{
    if pieces <= 1 {
        return f(p, offset);
    }
    let left = pieces / 2;
    let mid = p.len() * left / pieces;
    let (a, b) = p.split_at(mid);
    let (ra, rb) = rayon::join(
        || split_run(a, offset, left, f, combine),
        || split_run(b, offset + mid, pieces - left, f, combine),
    );
    combine(ra, rb)
}

/// What a chunk of pairs leaves for later: contributions to grains outside its own index
/// range (grain, force, torque), in pair order, and its sums.
#[derive(Debug, Clone)]
pub struct ChunkWork<S: Space> {
    foreign: Vec<(u32, S::Vector, S::Spin)>,
    sums: ForceSums,
}

impl<S: Space> Default for ChunkWork<S> {
    fn default() -> Self {
        ChunkWork {
            foreign: Vec::new(),
            sums: ForceSums::default(),
        }
    }
}

impl<S: Space> ChunkWork<S> {
    /// Heap memory held [bytes].
    pub fn memory_bytes(&self) -> usize {
        self.foreign.capacity() * std::mem::size_of::<(u32, S::Vector, S::Spin)>()
    }
}

/// The contributions of the last parallel pass to grains outside their chunk's own range.
pub(crate) fn cross_chunk_contributions<S: Space>(work: &[ChunkWork<S>]) -> usize {
    work.iter().map(|w| w.foreign.len()).sum()
}

/// Phase 1 of the parallel force pass: chunk `k` of the pairs on its own contiguous range of
/// grain indices ([`PairChunk::range`], split in a fixed binary tree). Forces on grains
/// of its own range go straight into `force` and `torque`; the others into its `foreign` list.
fn pair_phase<S: Space, const SHEAR: bool>(
    input: &ForceInput<'_, S>,
    chunks: &[PairChunk],
    work: &mut [ChunkWork<S>],
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
    offset: usize,
) {
    if chunks.len() > 1 {
        let left = chunks.len() / 2;
        let mid = chunks[left]
            .range
            .start
            .saturating_sub(offset)
            .min(force.len());
        let (force_a, force_b) = force.split_at_mut(mid);
        let (torque_a, torque_b) = torque.split_at_mut(mid);
        let (chunks_a, chunks_b) = chunks.split_at(left);
        let (work_a, work_b) = work.split_at_mut(left);
        rayon::join(
            || pair_phase::<S, SHEAR>(input, chunks_a, work_a, force_a, torque_a, offset),
            || pair_phase::<S, SHEAR>(input, chunks_b, work_b, force_b, torque_b, offset + mid),
        );
        return;
    }
    let (Some(chunk), Some(w)) = (chunks.first(), work.first_mut()) else {
        return;
    };
    // `force` and `torque` come zeroed from the drift.
    w.foreign.clear();
    let mut sums = ForceSums::default();
    let (radius, own) = (input.radius, force.len());
    // Both grains of an inner pair are the chunk's own: the serial pass's loop.
    let lanes = &mut PairLanes::new();
    accumulate_pairs::<S, SHEAR>(input, lanes, &chunk.pairs, force, torque, offset, &mut sums);
    for pair in &chunk.border {
        if let Some((f, arm)) = pair_contact::<S, SHEAR>(input, pair, &mut sums) {
            for (g, f) in [(pair.i as usize, f), (pair.j as usize, -f)] {
                let t = if SHEAR {
                    arm * radius[g]
                } else {
                    S::Spin::zero()
                };
                // Its position in this chunk's range (wrapping: a grain below it lands far
                // above).
                let k = g.wrapping_sub(offset);
                if k < own {
                    force[k] += f;
                    if SHEAR {
                        torque[k] += t;
                    }
                } else {
                    w.foreign.push((g as u32, f, t));
                }
            }
        }
    }
    w.sums = sums;
}

/// Grains per block of the fused wall pass and kick (their forces are still in cache when the
/// kick reads them).
const BLOCK: usize = 512;

/// The force pass of [`super::forces::force_pass`] over the pair chunks, fused with stage 2 of
/// the step ([`Kick`]), on the current rayon pool. `kick` holds every grain's columns, its
/// `force` and `torque` (all `N` long) are overwritten with the new forces and torques.
/// `work` holds each chunk's leftovers (resized here; no allocation once large enough).
/// Returns the force pass's sums and the kick's.
pub(crate) fn force_pass_and_kick<
    S: Space,
    const SHEAR: bool,
    const LID: bool,
    const GRAVITY: bool,
>(
    input: &ForceInput<'_, S>,
    chunks: &[PairChunk],
    work: &mut Vec<ChunkWork<S>>,
    kick: Kick<'_, S>,
    dt: f64,
    g: f64,
) -> (ForceSums, KickSums) {
    let n = input.pos.len();
    work.resize_with(chunks.len(), ChunkWork::default);
    // 1. The pairs, chunk by chunk in parallel.
    pair_phase::<S, SHEAR>(
        input,
        chunks,
        work,
        &mut kick.force[..n],
        &mut kick.torque[..n],
        0,
    );
    // The contributions across ranges, in chunk and pair order.
    for w in work.iter() {
        for &(g, f, t) in &w.foreign {
            kick.force[g as usize] += f;
            if SHEAR {
                kick.torque[g as usize] += t;
            }
        }
    }
    // 2. Every grain, block by block: its walls, then the block's kick.
    let reduce = |mut piece: Kick<'_, S>, offset: usize| {
        let mut sums = ForceSums::default();
        let mut wall_fx = 0.0;
        let mut kicked = KickSums::default();
        let n = piece.force.len();
        let mut lanes = WallLanes::<S>::new();
        let mut start = 0;
        while start < n {
            let end = (start + BLOCK).min(n);
            let columns = (&mut piece.force[start..end], &mut piece.torque[start..end]);
            accumulate_walls::<S, SHEAR, LID>(
                input,
                &mut lanes,
                offset + start,
                columns,
                &mut sums,
                &mut wall_fx,
            );
            let block = piece.range(start..end);
            kicked = kicked.add(block.run::<SHEAR, GRAVITY>(dt, g));
            start = end;
        }
        (sums, wall_fx, kicked)
    };
    let combine = |(mut a, fa, ka): (ForceSums, f64, KickSums),
                   (b, fb, kb): (ForceSums, f64, KickSums)| {
        a.merge(&b);
        (a, fa + fb, ka.add(kb))
    };
    let (wall, wall_fx, kicked) = split_run(kick, 0, chunks.len().max(1), &reduce, &combine);
    // 3. The sums: the chunks' pair sums in order, then the walls'.
    let work: &[ChunkWork<S>] = work;
    let mut sums = ForceSums::default();
    for w in work {
        sums.merge(&w.sums);
    }
    sums.merge(&wall);
    sums.wall_power = wall_fx * input.walls.velocity;
    sums.wall_force = wall_fx;
    (sums, kicked)
}
