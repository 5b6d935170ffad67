//! Neighbour search: the split cell-linked list and the loops over particle pairs.
//!
//! The domain is covered by cells whose edge is at least the cutoff (the largest kernel
//! support when h varies). Particles are counting-sorted by cell, so a cell's particles are
//! contiguous and two `u32` arrays, `cell_start` and `cell_end`, describe every cell: the split
//! cell-linked list of Zhang et al. (paper §II.D). Reordering the particle arrays by that sort
//! keeps neighbour data close in memory (Domínguez et al. 2011, "Neighbour lists in
//! smoothed particle hydrodynamics", IJNMF 67:2026, who measure that reordering pays and
//! compare cell-linked with Verlet lists).
//!
//! Two pair patterns are offered, and benchmarks decide per pass:
//!
//! - [`NeighborList`], a CSR gather list built in parallel over rows: each particle reads its
//!   neighbours and writes only itself.
//! - [`for_each_pair_symmetric`], which visits each unordered pair once and updates both sides.
//!   It runs colour by colour over the paper's "nine blocks" (27 in 3D, see
//!   [`CellList::colours`]): cells of one colour share no stencil cell, so their writes are
//!   disjoint and need neither locks nor atomics.
//!
//! Both give bit-identical results for any number of threads. Periodic axes are part of the
//! search: the stencil wraps, and distances use the minimum image ([`Domain::min_image`]),
//! which is unique because a periodic axis must be at least three cells long.
//!
//! A pair (i, j) is kept when `|d|^2 < radius(i, j)^2`, d being the minimum-image
//! displacement; [`brute_force_neighbors`] applies the same test in O(N^2) and is the oracle
//! of the tests.

mod brute;
mod cell_list;
mod pair_loop;

pub use brute::brute_force_neighbors;
pub use cell_list::CellList;
pub use pair_loop::{for_each_pair_symmetric, NeighborList};

use crate::error::{Result, SphError};
use crate::{Real, VecD};

/// An axis-aligned box with optionally periodic axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    /// Lower corner.
    pub min: VecD<D>,
    /// Upper corner; on a periodic axis `max` is identified with `min`.
    pub max: VecD<D>,
    /// Which axes are periodic.
    pub periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    /// A checked domain. Errors (`InvalidConfig`) name `domain.min` if a lower corner
    /// coordinate is not finite, and `domain.max` if an upper one is not finite or not
    /// greater than the lower one.
    pub fn new(min: VecD<D>, max: VecD<D>, periodic: [bool; D]) -> Result<Self> {
        for k in 0..D {
            if !min[k].is_finite() {
                return Err(SphError::config(
                    "domain.min",
                    fmt_vec(&min),
                    "finite on every axis",
                ));
            }
            if !max[k].is_finite() || max[k] <= min[k] {
                return Err(SphError::config(
                    "domain.max",
                    fmt_vec(&max),
                    format!("finite and > domain.min = {} on every axis", fmt_vec(&min)),
                ));
            }
        }
        Ok(Self { min, max, periodic })
    }

    /// Edge lengths, `max - min`.
    pub fn length(&self) -> VecD<D> {
        self.max - self.min
    }

    /// Fold a displacement into `[-L/2, L/2]` on periodic axes (the minimum image); other
    /// axes are left alone.
    #[inline]
    pub fn min_image(&self, d: VecD<D>) -> VecD<D> {
        Folder::new(self).fold(d)
    }

    /// Fold a position into `[min, max)` on periodic axes; other axes are left alone.
    #[inline]
    pub fn wrap(&self, mut x: VecD<D>) -> VecD<D> {
        for k in 0..D {
            if self.periodic[k] {
                x[k] = wrap_coord(x[k], self.min[k], self.max[k]);
            }
        }
        x
    }

    /// Whether `x` is inside `[min, max]` on every non-periodic axis (periodic axes always
    /// pass; NaN never does on a non-periodic axis).
    #[inline]
    pub fn contains(&self, x: &VecD<D>) -> bool {
        (0..D).all(|k| self.periodic[k] || (x[k] >= self.min[k] && x[k] <= self.max[k]))
    }
}

/// Fold one coordinate into `[lo, hi)`. The fast path covers positions that drifted less than
/// one period out, measured from the face they crossed (exact near it, so `hi` maps to `lo`
/// exactly); the final guard absorbs rounding onto the wrong side.
#[inline]
fn wrap_coord(t: Real, lo: Real, hi: Real) -> Real {
    if t >= lo && t < hi {
        return t;
    }
    let l = hi - lo;
    let w = if t >= hi && t < hi + l {
        lo + (t - hi)
    } else if t < lo && t >= lo - l {
        hi + (t - lo)
    } else {
        t - l * ((t - lo) / l).floor()
    };
    if (w >= lo && w < hi) || w.is_nan() {
        w
    } else {
        // w rounded onto hi (or just below lo): both are the image of lo.
        lo
    }
}

/// The minimum-image map with `L`, `L/2` and `1/L` precomputed for the hot loops.
/// [`Domain::min_image`] goes through the same code, so both agree to the bit.
#[derive(Clone, Copy)]
pub(crate) struct Folder<const D: usize> {
    len: VecD<D>,
    half: VecD<D>,
    inv: VecD<D>,
    periodic: [bool; D],
}

impl<const D: usize> Folder<D> {
    #[inline]
    pub(crate) fn new(domain: &Domain<D>) -> Self {
        let len = domain.length();
        Self {
            len,
            half: len * 0.5,
            inv: len.map(|l| 1.0 / l),
            periodic: domain.periodic,
        }
    }

    #[inline(always)]
    pub(crate) fn fold(&self, mut d: VecD<D>) -> VecD<D> {
        for k in 0..D {
            // Neighbour candidates are almost never more than L/2 apart, so the branch is
            // well predicted and the (libm) round is rarely reached.
            if self.periodic[k] && d[k].abs() > self.half[k] {
                d[k] -= self.len[k] * round_inline(d[k] * self.inv[k]);
            }
        }
        d
    }
}

/// `t.round()` (half away from zero) without the libm call that baseline x86-64 makes of it:
/// a call in a pair loop forces every live SSE register to the stack around it, and the
/// register allocator then keeps the loop's accumulators there for the whole loop (measured:
/// the density sum went through memory on every pair). Exact: below 2^52 the truncation and
/// the fraction are exact; at or above it (and for NaN and ±∞) `t` is returned as it is, as
/// `round` does.
#[inline(always)]
fn round_inline(t: Real) -> Real {
    if !(t.abs() < 4503599627370496.0) {
        return t;
    }
    let whole = t as i64 as Real;
    let frac = t - whole;
    if frac.abs() >= 0.5 {
        whole + 1.0f64.copysign(t)
    } else {
        // copysign keeps round(−0.4) = −0.0
        whole.copysign(t)
    }
}

/// The pair test shared by every search, so that all of them keep exactly the same pairs.
#[inline(always)]
pub(crate) fn within<const D: usize>(d: &VecD<D>, radius: Real) -> bool {
    d.norm_squared() < radius * radius
}

fn fmt_vec<const D: usize>(v: &VecD<D>) -> String {
    format!("{:?}", v.as_slice())
}
