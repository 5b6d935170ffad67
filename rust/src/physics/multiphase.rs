//! The multiphase formulation of Hu & Adams (2006, J. Comput. Phys. 213, 844).
use super::surface_tension::{gauge_of, neighbour_gauge};
use super::heat::HeatRow;
use super::viscosity::{artificial_viscosity_monaghan1992, central_pair_direction};
use super::packed::{pack_neighbours, Neighbour};
use super::pairs::{for_each_batch, PairBatch};
use super::{pair_harmonic_mean, Ctx, ForceSwitches, MIN_ROWS};
use crate::neighbors::Folder;
use crate::config::EnergyTerms;
use crate::dim::{Dim, DimOps};
use crate::kernel::{Kernel, KernelAt};
use crate::particles::Kind;
use crate::{Real, VecD};
use rayon::prelude::*;

/// Density from the particle number density, ρ_i = m_i Σ_j W_ij(h_i) (Hu & Adams 2006, eq 4;
/// wall particles count as neighbours). Each particle's density depends only on how many
/// particles surround it, not on their masses, so it stays sharp across a density jump.
/// Written for fluid particles only.
pub fn number_density<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, rho: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let fold = Folder::new(ctx.domain);
    rho.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each_init(PairBatch::new, |batch, (i, ri)| {
        if p.kind[i] != Kind::Fluid {
            return;
        }
        let (xi, hi) = (p.x[i], p.h[i]);
        let kh = KernelAt::<K, D>::new(hi);
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let mut s = kh.w(0.0);
        // The Verlet skin's candidates would add W = 0.
        for_each_batch(batch, &fold, |j| p.x[j], xi, ctx.nbrs.neighbors(i), |_, r2| r2 < support2, |b| {
            for k in 0..b.len {
                s += kh.w(b.r[k]);
            }
        });
        *ri = p.mass[i] * s;
    });
}

/// Acceleration of Hu & Adams (2006, eq 8):
/// a_i = (1/m_i) Σ_j (V_i² + V_j²) [−p̃_ij ∇_iW_ij + η̃_ij v_ij (∂W/∂r)/r_ij] + g,
/// V = m/ρ, p̃_ij = (ρ_j p_i + ρ_i p_j)/(ρ_i + ρ_j), η̃_ij = 2 μ_i μ_j/(μ_i + μ_j).
/// The density-weighted pressure and harmonic viscosity keep pressure and shear stress
/// continuous across the interface. Wall neighbours enter with their extrapolated state
/// (Adami et al. 2012) and their ghost velocity in the viscous term; Monaghan's Π_ij is added
/// in the paper's mass form when switched on. `gauge` (per phase, may be empty) is subtracted
/// from every pressure first. With `E` the same loop gathers the energy equation's pair sums
/// into `dtemp` (dT/dt of fluid particles, zero elsewhere; [`HeatRow`]).
pub fn acceleration_hu_adams<K: Kernel<D>, const D: usize, const E: bool>(ctx: &Ctx<D>, gauge: &[Real], terms: EnergyTerms, a: &mut [VecD<D>], dtemp: &mut [Real])
where
    Dim<D>: DimOps,
{
    acceleration_hu_adams_in::<K, D, E>(ctx, gauge, terms, &mut Vec::new(), a, dtemp);
}

/// [`acceleration_hu_adams`] with the neighbour records packed into `scratch` (reused by the
/// time loop, [`pack_neighbours`]).
pub fn acceleration_hu_adams_in<K: Kernel<D>, const D: usize, const E: bool>(ctx: &Ctx<D>, gauge: &[Real], terms: EnergyTerms, scratch: &mut Vec<Neighbour<D>>, a: &mut [VecD<D>], dtemp: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    pack_neighbours(p, gauge, scratch);
    let nb: &[Neighbour<D>] = scratch;
    let fold = Folder::new(ctx.domain);
    let ForceSwitches { av, use_av, no_slip, gravity: g, central } = ForceSwitches::of(ctx.cfg);
    a.par_iter_mut().zip(dtemp.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each_init(PairBatch::new, |batch, (i, (ai, dti))| {
        // Inlet particles get theirs too (never applied): the first kick after one joins
        // the fluid then uses a real acceleration.
        if p.kind[i] != Kind::Fluid && p.kind[i] != Kind::Inlet {
            *ai = VecD::<D>::zeros();
            if E {
                *dti = 0.0;
            }
            return;
        }
        let mut heat = HeatRow::new(p, i, central);
        let gi = gauge_of(gauge, p.phase[i]);
        let (xi, vi, rhoi, pi, hi, mi) = (p.x[i], p.v[i], p.rho[i], p.p[i] - gi, p.h[i], p.mass[i]);
        let vol_i = mi / rhoi;
        // Divisions are most of a pair's cost: 1/m_i per row, 1/r once per pair.
        let inv_mi = 1.0 / mi;
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let kh = KernelAt::<K, D>::new(hi);
        let mui = p.mu[i];
        let ci = if use_av { ctx.eos[p.phase[i] as usize].sound_speed(rhoi) } else { 0.0 };
        let mut acc = VecD::<D>::zeros();
        // Skip the Verlet skin (and coincident particles).
        for_each_batch(batch, &fold, |j| nb[j].x, xi, ctx.nbrs.neighbors(i), |_, r2| !((r2 >= support2) | (r2 == 0.0)), |b| {
            // The kernel and its division of every kept pair first (independent), then the sums.
            let [dwdr, dwdr_r] = &mut b.s;
            for k in 0..b.len {
                dwdr[k] = kh.dw_dr(b.r[k]);
                dwdr_r[k] = dwdr[k] / b.r[k];
            }
            for k in 0..b.len {
                let j = b.j[k] as usize;
                let o = &nb[j];
                let (rij, r2, r, dwdr_r) = (b.rij[k], b.r2[k], b.r[k], b.s[1][k]);
                let gw = rij * dwdr_r;
                let rhoj = o.rho;
                let vol_j = o.vol;
                let is_wall = o.kind == Kind::Wall;
                if E {
                    heat.add_state(terms, is_wall, o.k, o.t, o.mu, vol_j, &(vi - o.v), &gw, r * b.s[0][k], r2);
                }
                let w2 = vol_i * vol_i + vol_j * vol_j;
                let pj = if is_wall { ctx.wall_pressure_for(j, p.phase[i]) } else { o.p } - neighbour_gauge(gauge, gi, o.kind, o.phase);
                let p_ij = (rhoj * pi + rhoi * pj) / (rhoi + rhoj);
                acc -= gw * (w2 * p_ij * inv_mi);
                if is_wall {
                    if no_slip && mui > 0.0 {
                        acc += (vi - p.v_ghost[j]) * (w2 * mui * dwdr_r * inv_mi);
                    }
                } else {
                    let eta = pair_harmonic_mean(mui, o.mu);
                    if eta > 0.0 {
                        let vij = vi - o.v;
                        let vij = if central { central_pair_direction(&vij, &rij, r2) } else { vij };
                        acc += vij * (w2 * eta * dwdr_r * inv_mi);
                    }
                }
                if use_av {
                    let vij = vi - o.v;
                    let cj = ctx.eos[o.phase as usize].sound_speed(rhoj);
                    let pi_ij = artificial_viscosity_monaghan1992(av.alpha, av.beta, vij.dot(&rij), r2, hi, 0.5 * (ci + cj), 0.5 * (rhoi + rhoj));
                    acc -= gw * (p.mass[j] * pi_ij);
                }
            }
        });
        *ai = acc + g;
        if E {
            *dti = if p.kind[i] == Kind::Fluid { heat.rate(ctx, terms, i) } else { 0.0 };
        }
    });
}
