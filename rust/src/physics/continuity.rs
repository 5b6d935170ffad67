//! Continuity equation and the grad-h correction (paper eqs 5, 7, 8).
use super::pairs::{for_each_batch, PairBatch};
use super::{Ctx, MIN_ROWS};
use crate::neighbors::Folder;
use crate::dim::{Dim, DimOps};
use crate::kernel::{Kernel, KernelAt};
use crate::particles::Kind;
use crate::{Real, VecD};
use rayon::prelude::*;

/// Pair term of the continuity equation, m_j v_ij · ∇_i W_ij(h_i).
///
/// Paper eq 5 with eq 7 for dh/dt. Taking ḣ_j ≈ ḣ_i in its symmetric ½(ḣ_i + ḣ_j) term and
/// solving for ρ̇_i gives exactly ρ̇_i = f_i Σ_j m_j v_ij·∇_i W_ij, with f_i of eq 8 — the
/// grad-h continuity equation of Price (2012, J. Comput. Phys. 231, 759, eq 32). With fixed h,
/// f_i = 1.
#[inline(always)]
pub fn continuity_pair<const D: usize>(m_j: Real, vij: &VecD<D>, grad_i: &VecD<D>) -> Real {
    m_j * vij.dot(grad_i)
}

/// Density diffusion of Molteni & Colagrossi (2009, Comput. Phys. Commun. 180, 861) with the
/// hydrostatic correction of Fourtakas et al. (2019, Comput. Fluids 190, 209): the pair term
/// 2 δ h c0 [(ρ_j − ρ_i) − (ρ_j − ρ_i)_H] (x_j − x_i)·∇_iW_ij / (r² + η²) · m_j/ρ_j, with the
/// hydrostatic density difference linearised, (ρ_j − ρ_i)_H = −ρ0 g·(x_i − x_j)/c0², so a fluid at
/// rest under gravity feels none. Applied between particles of the same fluid only.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a pure pair term: every argument is one physical input
pub fn density_diffusion_fourtakas2019<const D: usize>(delta_h_c0: Real, rho_i: Real, rho_j: Real, hydro: Real, m_j: Real, rij: &VecD<D>, r2: Real, h: Real, grad_i: &VecD<D>) -> Real {
    // (x_j − x_i)·∇_iW = −r_ij·∇_iW ≥ 0
    -2.0 * delta_h_c0 * ((rho_j - rho_i) - hydro) * rij.dot(grad_i) / (r2 + 0.01 * h * h) * m_j / rho_j
}

/// Density rate of every fluid particle (walls: zero), and with grad-h also the correction
/// f_i = (1 + h_i/(D ρ_i) Σ_j m_j ∂W_ij/∂h_i)⁻¹ of paper eq 8 (the sum includes j = i;
/// Springel & Hernquist 2002), both in one sweep.
///
/// Wall neighbours enter with their prescribed velocity (Adami et al. 2012). The pass runs after
/// the drift with the half-step velocity, so the density is advanced like a position in the
/// leapfrog (see [`crate::integrator`]).
pub fn density_rate<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, grad_h: bool, f: &mut [Real], drho: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let delta = ctx.cfg.density_diffusion;
    let g = ctx.cfg.gravity;
    let fold = Folder::new(ctx.domain);
    f.par_iter_mut().zip(drho.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each_init(PairBatch::new, |batch, (i, (fi, di))| {
        if p.kind[i] != Kind::Fluid {
            *fi = 1.0;
            *di = 0.0;
            return;
        }
        let (xi, vi, hi, rhoi, phase) = (p.x[i], p.v[i], p.h[i], p.rho[i], p.phase[i]);
        let fluid = &ctx.cfg.fluids[phase as usize];
        let delta_h_c0 = delta * hi * fluid.c0;
        let hydro_scale = fluid.rho0 / (fluid.c0 * fluid.c0);
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let kh = KernelAt::<K, D>::new(hi);
        let mut s_dh = p.mass[i] * K::dw_dh(0.0, hi);
        let mut dr = 0.0;
        let mut diff = 0.0;
        // The list carries a Verlet skin: skip candidates beyond this kernel's support
        // (negated as the old skip was, so a NaN distance still reaches the sums).
        for_each_batch(batch, &fold, |j| p.x[j], xi, ctx.nbrs.neighbors(i), |_, r2| !(r2 >= support2), |b| {
            // kh.grad's division of every kept pair first (independent), then the sums.
            b.fill_dw_dr_over_r(&kh);
            let b = &*b;
            for k in 0..b.len {
                let j = b.j[k] as usize;
                let (rij, r2, r) = (b.rij[k], b.r2[k], b.r[k]);
                let gw = if r > 0.0 { rij * b.s[0][k] } else { VecD::<D>::zeros() };
                dr += continuity_pair(p.mass[j], &(vi - p.v[j]), &gw);
                if grad_h {
                    s_dh += p.mass[j] * K::dw_dh(r, hi);
                }
                if delta > 0.0 && p.kind[j] == Kind::Fluid && p.phase[j] == phase {
                    let hydro = -hydro_scale * g.dot(&rij);
                    diff += density_diffusion_fourtakas2019(delta_h_c0, rhoi, p.rho[j], hydro, p.mass[j], &rij, r2, hi, &gw);
                }
            }
        });
        if grad_h {
            let omega = 1.0 + hi / (D as Real * p.rho[i]) * s_dh;
            // Ω → 0 only in pathological clumps; keep the correction bounded there.
            *fi = 1.0 / omega.max(0.2);
        } else {
            *fi = 1.0;
        }
        *di = *fi * dr + diff;
    });
}
