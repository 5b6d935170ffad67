//! Physics passes: pure functions over the particle arrays and the neighbour list.
//!
//! Each model family lives in its own file and exposes (a) the pair term as a small
//! `#[inline]` function named after its source and (b) the pass that loops over neighbours.
//! The step function in [`crate::simulation`] decides which passes run, so a scene pays only
//! for the physics it switches on.
use crate::config::{ArtificialViscosity, Config, FluidProps, WallSlip};
use crate::eos::Tait;
use crate::neighbors::{Domain, NeighborList};
use crate::particles::Particles;
use crate::{Real, VecD};

pub mod continuity;
pub mod heat;
pub mod momentum;
pub mod multiphase;
pub mod packed;
pub(crate) mod pairs;
pub mod shifting;
pub mod surface_tension;
pub mod transport;
pub mod viscosity;
pub mod wetting;

/// Read-only view every pass gets.
pub struct Ctx<'a, const D: usize> {
    /// Particle arrays.
    pub p: &'a Particles<D>,
    /// CSR neighbour list over `p`.
    pub nbrs: &'a NeighborList,
    /// Domain (for the minimum image on periodic axes).
    pub domain: &'a Domain<D>,
    /// Run configuration.
    pub cfg: &'a Config<D>,
    /// One equation of state per fluid.
    pub eos: &'a [Tait],
    /// Per wall particle and phase, `[w * n_fluids + k]`: the wall pressure a fluid particle of
    /// phase k sees ([`crate::boundary::extrapolate_wall_pressure_by_phase`]); empty: `p.p`.
    pub wall_pressure: &'a [Real],
}

impl<const D: usize> Ctx<'_, D> {
    /// Material of particle i.
    #[inline]
    pub fn fluid(&self, i: usize) -> &FluidProps {
        &self.cfg.fluids[self.p.phase[i] as usize]
    }

    /// Pressure of wall particle `w` as seen from a fluid particle of `phase`.
    #[inline(always)]
    pub fn wall_pressure_for(&self, w: usize, phase: u32) -> Real {
        if self.wall_pressure.is_empty() {
            self.p.p[w]
        } else {
            self.wall_pressure[w * self.cfg.fluids.len() + phase as usize]
        }
    }

}

/// The configuration switches the two momentum passes read.
pub(crate) struct ForceSwitches<const D: usize> {
    pub av: ArtificialViscosity,
    pub use_av: bool,
    pub no_slip: bool,
    pub gravity: VecD<D>,
    /// Fluid–fluid laminar viscosity in the central pair form (`Config::viscous_central`).
    pub central: bool,
}

impl<const D: usize> ForceSwitches<D> {
    pub fn of(cfg: &Config<D>) -> Self {
        let av = cfg.artificial_viscosity;
        ForceSwitches { av, use_av: av.alpha > 0.0 || av.beta > 0.0, no_slip: cfg.wall_slip == WallSlip::NoSlip, gravity: cfg.gravity, central: cfg.viscous_central }
    }
}

/// Harmonic mean 2ab/(a + b) of a pair's property (k, μ): continuous flux or stress where it
/// jumps. Equal values (the bulk of every phase) skip the division; zero when both are zero.
#[inline(always)]
pub fn pair_harmonic_mean(a: Real, b: Real) -> Real {
    if a == b {
        a
    } else if a + b > 0.0 {
        2.0 * a * b / (a + b)
    } else {
        0.0
    }
}

/// Minimum rows per rayon task: rayon costs ~10–20 µs per region, so tasks must be fat.
pub const MIN_ROWS: usize = 512;

/// Whether `pred(j)` holds for every neighbour: the bulk tests of the interface passes, which
/// scan every row. Eight at a time without a branch each (the early exit per element cost more
/// than the test), stopping after the first block that fails.
#[inline(always)]
pub(crate) fn all_neighbours(nbrs: &[u32], pred: impl Fn(usize) -> bool) -> bool {
    let mut blocks = nbrs.chunks_exact(8);
    for b in &mut blocks {
        if !b.iter().fold(true, |ok, &j| ok & pred(j as usize)) {
            return false;
        }
    }
    blocks.remainder().iter().fold(true, |ok, &j| ok & pred(j as usize))
}

/// Σ_i f(i) over 0..n with the same bits on any thread count: fixed blocks of indices are
/// folded in order on whichever thread takes them, then the block sums in block order. (A
/// rayon `reduce` associates as work stealing splits the range, so its f64 sums, and every
/// state that reads them, differed from run to run on two threads.)
pub(crate) fn ordered_sum<T, F, A>(n: usize, zero: T, f: F, add: A) -> T
where
    T: Copy + Send + Sync,
    F: Fn(usize) -> T + Sync,
    A: Fn(T, T) -> T + Sync,
{
    use rayon::prelude::*;
    const BLOCK: usize = 1024;
    let parts: Vec<T> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| (b * BLOCK..((b + 1) * BLOCK).min(n)).fold(zero, |acc, i| add(acc, f(i))))
        .collect();
    parts.into_iter().fold(zero, &add)
}
