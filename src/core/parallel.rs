//! Large scenes on every core: the parallel force pass and the splitting of the integration
//! stages into fixed chunks.
//!
//! Determinism for a given thread count `T`: the grains (and the neighbour list's cell-sorted
//! keys) are split into `T` chunks whose bounds depend only on `N` and `T`; each chunk's sums
//! are formed in the serial order within it, and the chunks' results are combined in a fixed
//! order (a fixed binary tree over the chunks). Which thread runs which chunk, and when, does
//! not matter.
//!
//! The force pass: the candidate pairs come in `T` chunks (those of the grains in each chunk of
//! the cell-sorted keys, [`PairChunk`]). Each chunk accumulates its pairs' forces into a buffer
//! of its own covering the grain indices its pairs touch (about `N/T` plus a layer of cells,
//! since the grains are kept close to cell order); then every grain adds the buffers that
//! cover it, in chunk order, and its wall contacts. Memory stays linear in `N`.

use super::forces::{pair_contact, wall_terms, ForceInput, ForceSums};
use super::math::{Spin, Vector};
use super::neighbors::PairChunk;
use super::space::Space;

/// Something that can be cut into two contiguous ranges (a set of column slices).
pub(crate) trait Split: Sized + Send {
    /// Number of grains in the range.
    fn len(&self) -> usize;
    /// The first `mid` grains and the rest.
    fn split_at(self, mid: usize) -> (Self, Self);
}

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

/// A chunk's force and torque buffers (grain `g` at `g − lo` of its [`PairChunk`]) and sums.
#[derive(Debug, Clone)]
pub struct ChunkForces<S: Space> {
    force: Vec<S::Vector>,
    torque: Vec<S::Spin>,
    sums: ForceSums,
}

impl<S: Space> Default for ChunkForces<S> {
    fn default() -> Self {
        ChunkForces {
            force: Vec::new(),
            torque: Vec::new(),
            sums: ForceSums::default(),
        }
    }
}

impl<S: Space> ChunkForces<S> {
    /// Heap memory held [bytes].
    pub fn memory_bytes(&self) -> usize {
        self.force.capacity() * std::mem::size_of::<S::Vector>()
            + self.torque.capacity() * std::mem::size_of::<S::Spin>()
    }
}

/// The output columns of the force pass for a range of grains.
struct Output<'a, S: Space> {
    force: &'a mut [S::Vector],
    torque: &'a mut [S::Spin],
}

impl<S: Space> Split for Output<'_, S> {
    fn len(&self) -> usize {
        self.force.len()
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (force, force_b) = self.force.split_at_mut(mid);
        let (torque, torque_b) = self.torque.split_at_mut(mid.min(self.torque.len()));
        (
            Output { force, torque },
            Output {
                force: force_b,
                torque: torque_b,
            },
        )
    }
}

/// The force pass of [`super::forces::force_pass`] over the pair chunks, on the current rayon
/// pool: forces and torques into `force` and `torque` (overwritten), the same sums.
/// `work` holds one buffer set per chunk (resized here; no allocation once large enough).
pub fn force_pass_parallel<S: Space, const SHEAR: bool, const LID: bool>(
    input: &ForceInput<'_, S>,
    chunks: &[PairChunk],
    work: &mut Vec<ChunkForces<S>>,
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
) -> ForceSums {
    use rayon::prelude::*;
    work.resize_with(chunks.len(), ChunkForces::default);
    // 1. Each chunk's pairs into its own buffers.
    work.par_iter_mut().zip(chunks).for_each(|(w, chunk)| {
        let span = chunk.hi.saturating_sub(chunk.lo);
        w.force.clear();
        w.force.resize(span, S::Vector::zeros());
        if SHEAR {
            w.torque.clear();
            w.torque.resize(span, S::Spin::zero());
        }
        let mut sums = ForceSums::default();
        let radius = input.radius;
        for pair in &chunk.pairs {
            if let Some((f, arm)) = pair_contact::<S, SHEAR>(input, pair, &mut sums) {
                let (i, j) = (pair.i as usize, pair.j as usize);
                w.force[i - chunk.lo] += f;
                w.force[j - chunk.lo] -= f;
                if SHEAR {
                    w.torque[i - chunk.lo] += arm * radius[i];
                    w.torque[j - chunk.lo] += arm * radius[j];
                }
            }
        }
        w.sums = sums;
    });
    // 2. Every grain: the buffers covering it in chunk order, then its walls.
    let work: &[ChunkForces<S>] = work;
    let pieces = chunks.len().max(1);
    let n = input.pos.len();
    let reduce = |out: Output<'_, S>, offset: usize| {
        let mut sums = ForceSums::default();
        let mut wall_fx = 0.0;
        let mut no_torque = S::Spin::zero();
        for (k, f) in out.force.iter_mut().enumerate() {
            let g = offset + k;
            let mut total = S::Vector::zeros();
            let mut spin = S::Spin::zero();
            for (chunk, w) in chunks.iter().zip(work) {
                if chunk.lo <= g && g < chunk.hi {
                    total += w.force[g - chunk.lo];
                    if SHEAR {
                        spin += w.torque[g - chunk.lo];
                    }
                }
            }
            let t = if SHEAR {
                &mut out.torque[k]
            } else {
                &mut no_torque
            };
            *t = spin;
            wall_terms::<S, SHEAR, LID>(input, g, &mut total, t, &mut sums, &mut wall_fx);
            *f = total;
        }
        (sums, wall_fx)
    };
    let combine = |(mut a, fa): (ForceSums, f64), (b, fb): (ForceSums, f64)| {
        a.merge(&b);
        (a, fa + fb)
    };
    let out = Output {
        force: &mut force[..n],
        torque: if SHEAR { &mut torque[..n] } else { &mut [] },
    };
    let (wall, wall_fx) = split_run(out, 0, pieces, &reduce, &combine);
    // 3. The sums: the chunks' pair sums in order, then the walls'.
    let mut sums = ForceSums::default();
    for w in work {
        sums.merge(&w.sums);
    }
    sums.merge(&wall);
    sums.wall_power = wall_fx * input.walls.velocity;
    sums
}
