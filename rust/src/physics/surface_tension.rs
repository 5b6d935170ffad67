//! Continuum surface force (Brackbill, Kothe & Zemach 1992; in SPH Morris 2000), paper eqs 9–16.
//!
//! Three neighbour sweeps, each needing the previous one's result at the neighbours:
//! smoothed colour c̄ (eq 12), colour gradient n (eq 14), curvature κ (eq 16). The force itself,
//! F = σ κ n̂ δ with δ = |n| (eqs 9–10), i.e. σ κ n, is a per-particle term.
//!
//! Convention: c = 1 on the second fluid of the interface, so n points into it and κ > 0 when
//! that fluid is a drop; F then points into the drop, which raises its pressure by σκ.
use super::{Ctx, MIN_ROWS};
use crate::config::Interface;
use crate::dim::{Dim, DimOps};
use crate::kernel::Kernel;
use crate::particles::Kind;
use crate::{Real, VecD};
use rayon::prelude::*;

#[inline(always)]
fn volume<const D: usize>(ctx: &Ctx<D>, j: usize) -> Real {
    ctx.p.mass[j] / ctx.p.rho[j]
}

/// Smoothed colour c̄_i = Σ_j (m_j/ρ_j) c_j W_ij (paper eq 12, self term included), with
/// c_j = 1 on fluid `it.b` and 0 elsewhere (eq 11 read as the usual CSF colour, DESIGN §3).
pub fn smoothed_colour<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, it: &Interface, colour: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let c = |j: usize| if p.phase[j] == it.b { 1.0 } else { 0.0 };
    colour.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ci)| {
        let hi = p.h[i];
        let mut s = volume(ctx, i) * c(i) * K::w(0.0, hi);
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            if c(j) != 0.0 {
                let r = ctx.domain.min_image(p.x[i] - p.x[j]).norm();
                s += volume(ctx, j) * K::w(r, hi);
            }
        }
        *ci = s;
    });
}

/// Colour gradient n_i = Σ_j (m_j/ρ_j)(c̄_j − c̄_i) ∇_iW_ij (paper eq 14); the difference form
/// vanishes exactly in uniform regions whatever the particle disorder.
pub fn colour_gradient<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, colour: &[Real], normal: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    normal.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ni)| {
        let (xi, hi, ci) = (p.x[i], p.h[i], colour[i]);
        let mut n = VecD::<D>::zeros();
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            let dc = colour[j] - ci;
            if dc != 0.0 {
                let rij = ctx.domain.min_image(xi - p.x[j]);
                n += K::grad(&rij, rij.norm(), hi) * (volume(ctx, j) * dc);
            }
        }
        *ni = n;
    });
}

/// Curvature κ_i = −(∇·n̂)_i = Σ_j min(N_i, N_j) (m_j/ρ_j)(n̂_i − n̂_j)·∇_iW_ij (paper eq 16),
/// divided by Σ_j min(N_i, N_j)(m_j/ρ_j) W_ij so that particles near the interface, most of
/// whose neighbours carry no reliable normal, are not biased low (Morris 2000, §3).
/// N_i = 1 where |n_i| > ξ = `threshold`/h_i (eq 15), else 0 and κ_i = 0.
pub fn curvature<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, kappa: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let unit = |j: usize| -> Option<VecD<D>> {
        let n = normal[j];
        let m = n.norm();
        (m > threshold / p.h[j] && m > 0.0).then(|| n / m)
    };
    kappa.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ki)| {
        let Some(ni) = unit(i) else {
            *ki = 0.0;
            return;
        };
        let (xi, hi) = (p.x[i], p.h[i]);
        let mut num = 0.0;
        let mut den = volume(ctx, i) * K::w(0.0, hi);
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            if let Some(nj) = unit(j) {
                let rij = ctx.domain.min_image(xi - p.x[j]);
                let r = rij.norm();
                let vj = volume(ctx, j);
                num += vj * (ni - nj).dot(&K::grad(&rij, r, hi));
                den += vj * K::w(r, hi);
            }
        }
        *ki = if den > 0.0 { num / den } else { 0.0 };
    });
}

/// Adds the CSF acceleration σ κ_i n_i / ρ̂ (paper eqs 9–10 with δ = |n|) to fluid particles
/// of the interface's two fluids that carry a reliable normal. ρ̂ is the particle's density,
/// or with `density_scaled` the mean reference density of the two fluids (Brackbill et al.
/// 1992's density-scaled δ), so that the light phase is not over-accelerated.
pub fn add_csf_acceleration<const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real, density_scaled: bool, a: &mut [VecD<D>]) {
    let p = ctx.p;
    let rho_mean = 0.5 * (ctx.cfg.fluids[it.a as usize].rho0 + ctx.cfg.fluids[it.b as usize].rho0);
    a.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ai)| {
        if p.kind[i] != Kind::Fluid || (p.phase[i] != it.a && p.phase[i] != it.b) {
            return;
        }
        let n = p.normal[i];
        if n.norm() <= threshold / p.h[i] {
            return;
        }
        let rho = if density_scaled { rho_mean } else { p.rho[i] };
        *ai += n * (it.sigma * p.curvature[i] / rho);
    });
}
