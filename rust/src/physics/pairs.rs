//! A row's neighbour candidates in batches: filter and geometry first, sums second.
//!
//! A gather loop that tests, takes the square root and divides inside its accumulation keeps
//! every pair's sqrt → division chain (~40 cycles) in flight behind the accumulators, and the
//! many per-pair values spill. Split in two, the first loop's iterations are independent (the
//! latencies overlap) and the second reads the kept pairs' geometry from a small stack array.
//! Kept pairs come in list order, so every sum adds in the same order as a single loop.
use crate::dim::{Dim, DimOps};
use crate::kernel::{Kernel, KernelAt};
use crate::neighbors::Folder;
use crate::{Real, VecD};

/// Candidates per batch (2D rows hold ~30 with the Verlet skin, 3D ~100).
pub(crate) const BATCH: usize = 64;

/// The kept candidates of one batch: `j`, r_ij = min_image(x_i − x_j), |r_ij|² and |r_ij|,
/// and two per-pair columns for the pass's own kernel values. One per rayon task
/// (`for_each_init`): zeroing one per row would cost more than the row's pairs.
pub(crate) struct PairBatch<const D: usize> {
    pub j: [u32; BATCH],
    pub rij: [VecD<D>; BATCH],
    pub r2: [Real; BATCH],
    pub r: [Real; BATCH],
    pub s: [[Real; BATCH]; 2],
    pub len: usize,
}

impl<const D: usize> PairBatch<D> {
    pub(crate) fn new() -> Self {
        PairBatch { j: [0; BATCH], rij: [VecD::<D>::zeros(); BATCH], r2: [0.0; BATCH], r: [0.0; BATCH], s: [[0.0; BATCH]; 2], len: 0 }
    }

    /// `s[0]` = (∂W/∂r)/r of every kept pair (what ∇W = r_ij (∂W/∂r)/r needs), in one loop
    /// of independent iterations before the sums.
    #[inline(always)]
    pub(crate) fn fill_dw_dr_over_r<K: Kernel<D>>(&mut self, kh: &KernelAt<K, D>)
    where
        Dim<D>: DimOps,
    {
        for k in 0..self.len {
            self.s[0][k] = kh.dw_dr(self.r[k]) / self.r[k];
        }
    }
}

/// Call `f` on the batches of `nbrs` (neighbours of the particle at `xi`; `x(j)` is j's
/// position) whose candidates pass `keep(r2)`, in list order.
#[inline(always)]
pub(crate) fn for_each_batch<const D: usize>(b: &mut PairBatch<D>, fold: &Folder<D>, x: impl Fn(usize) -> VecD<D>, xi: VecD<D>, nbrs: &[u32], keep: impl Fn(usize, Real) -> bool, mut f: impl FnMut(&mut PairBatch<D>)) {
    for chunk in nbrs.chunks(BATCH) {
        // Branch-free append: every candidate is written, the end advances over kept ones.
        let mut m = 0;
        for &j in chunk {
            let rij = fold.fold(xi - x(j as usize));
            let r2 = rij.norm_squared();
            b.j[m] = j;
            b.rij[m] = rij;
            b.r2[m] = r2;
            m += usize::from(keep(j as usize, r2));
        }
        for k in 0..m {
            b.r[k] = b.r2[k].sqrt();
        }
        b.len = m;
        if m > 0 {
            f(b);
        }
    }
}
