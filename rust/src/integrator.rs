//! Leapfrog (kick–drift–kick) updates, each one parallel loop over the particles.
//!
//! Position x and density ρ are the "coordinates" and v the "momentum" of the scheme:
//!
//! 1. v ← v + ½dt a(x, ρ)                      (kick)
//! 2. x ← x + dt v                             (drift)
//! 3. ρ ← ρ + dt ρ̇(x, v)                       (drift of ρ, with the half-step v)
//! 4. a ← a(x, ρ, v); v ← v + ½dt a            (kick)
//!
//! Kicking ρ like v instead (with a lagged ρ̇) turns the acoustic part into forward Euler,
//! whose amplification sqrt(1 + (ω dt)²) > 1 makes every run grow noise exponentially; the
//! order above is Störmer–Verlet for the acoustic system and is stable for ω dt < 2.
use crate::config::SmoothingMode;
use crate::neighbors::Domain;
use crate::particles::{Kind, Particles};
use crate::physics::MIN_ROWS;
use crate::Real;
use rayon::prelude::*;

/// Half kick: v += ½dt a for fluid particles.
pub fn kick<const D: usize>(p: &mut Particles<D>, half_dt: Real) {
    p.v.par_iter_mut().zip(p.a.par_iter()).zip(p.kind.par_iter()).with_min_len(MIN_ROWS).for_each(|((v, a), kind)| {
        if *kind == Kind::Fluid {
            *v += a * half_dt;
        }
    });
}

/// Drift: x += dt v for fluid and buffer particles (these at their prescribed or frozen
/// velocity), folded back into the box on periodic axes.
pub fn drift<const D: usize>(p: &mut Particles<D>, dt: Real, domain: &Domain<D>) {
    p.x.par_iter_mut().zip(p.v.par_iter()).zip(p.kind.par_iter()).with_min_len(MIN_ROWS).for_each(|((x, v), kind)| {
        if kind.is_flowing() {
            *x = domain.wrap(*x + v * dt);
        }
    });
}

/// Density drift: ρ += dt ρ̇ for fluid particles; with grad-h, h follows ρ
/// (h ρ^(1/D) = const, the exact integral of paper eq 7).
pub fn drift_density<const D: usize>(p: &mut Particles<D>, dt: Real, smoothing: SmoothingMode) {
    let inv_d = 1.0 / D as Real;
    let grad_h = smoothing == SmoothingMode::GradH;
    p.rho
        .par_iter_mut()
        .zip(p.h.par_iter_mut())
        .zip(p.drho.par_iter())
        .zip(p.kind.par_iter())
        .zip(p.h_rho.par_iter())
        .with_min_len(MIN_ROWS)
        .for_each(|((((rho, h), drho), kind), h_rho)| {
            if *kind == Kind::Fluid {
                *rho += drho * dt;
                if grad_h {
                    *h = h_rho / rho.powf(inv_d);
                }
            }
        });
}

/// Drift with the transport velocity ([`crate::physics::transport`]): first
/// dv = ½dt a_b on fluid particles (zero elsewhere), ṽ = v + dv, then x += dt ṽ for fluid
/// particles and dt v for buffer particles; v itself is unchanged.
pub fn drift_transport<const D: usize>(p: &mut Particles<D>, dt: Real, domain: &Domain<D>) {
    let half = 0.5 * dt;
    p.dv_tvf.par_iter_mut().zip(p.a_tvf.par_iter()).zip(p.kind.par_iter()).with_min_len(MIN_ROWS).for_each(|((dv, ab), kind)| {
        *dv = if *kind == Kind::Fluid { ab * half } else { crate::VecD::<D>::zeros() };
    });
    p.x.par_iter_mut().zip(p.v.par_iter()).zip(p.dv_tvf.par_iter()).zip(p.kind.par_iter()).with_min_len(MIN_ROWS).for_each(|(((x, v), dv), kind)| {
        if kind.is_flowing() {
            *x = domain.wrap(*x + (v + dv) * dt);
        }
    });
}
