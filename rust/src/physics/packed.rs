//! The neighbour-side state of the momentum pass, one record per particle.
//!
//! The pair loop reads ten fields of every neighbour j; from ten arrays that is ten base
//! pointers held in registers (or spilled) and ten cache lines, from one record one or two.
//! Filled once per pass, in parallel; the values are the arrays' own (the volume m/ρ is
//! computed the same way the loop did), so the sums are bit-identical.
use super::surface_tension::neighbour_gauge;
use super::MIN_ROWS;
use crate::particles::{Kind, Particles};
use crate::{Real, VecD};
use rayon::prelude::*;

/// What the momentum and energy pair terms read of a neighbour.
#[derive(Clone, Copy, Debug)]
pub struct Neighbour<const D: usize> {
    /// Position.
    pub x: VecD<D>,
    /// Velocity.
    pub v: VecD<D>,
    /// Density.
    pub rho: Real,
    /// Pressure (before any gauge).
    pub p: Real,
    /// Volume m/ρ.
    pub vol: Real,
    /// Mass.
    pub mass: Real,
    /// Smoothing length.
    pub h: Real,
    /// f (p − G)/ρ² of the paper's pressure term, with G the phase's gauge (walls: unused,
    /// their gauge is the row's).
    pub pr: Real,
    /// Viscosity.
    pub mu: Real,
    /// Conductivity.
    pub k: Real,
    /// Temperature.
    pub t: Real,
    /// Phase.
    pub phase: u32,
    /// Kind.
    pub kind: Kind,
}

/// Fill `out` (resized to the particle count) from the particle arrays and the per-phase
/// pressure gauge (may be empty).
pub fn pack_neighbours<const D: usize>(p: &Particles<D>, gauge: &[Real], out: &mut Vec<Neighbour<D>>) {
    let zero = Neighbour { x: VecD::<D>::zeros(), v: VecD::<D>::zeros(), rho: 0.0, p: 0.0, vol: 0.0, mass: 0.0, h: 0.0, pr: 0.0, mu: 0.0, k: 0.0, t: 0.0, phase: 0, kind: Kind::Fluid };
    out.resize(p.len(), zero);
    out.par_iter_mut().enumerate().with_min_len(4 * MIN_ROWS).for_each(|(j, o)| {
        let rho = p.rho[j];
        let pr = p.f_gradh[j] * (p.p[j] - neighbour_gauge(gauge, 0.0, Kind::Fluid, p.phase[j])) / (rho * rho);
        *o = Neighbour { x: p.x[j], v: p.v[j], rho, p: p.p[j], vol: p.mass[j] / rho, mass: p.mass[j], h: p.h[j], pr, mu: p.mu[j], k: p.conductivity[j], t: p.temperature[j], phase: p.phase[j], kind: p.kind[j] };
    });
}
