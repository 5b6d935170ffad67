//! The fused momentum pass (paper eq 6): pressure, artificial and laminar viscosity, body force.
use super::heat::HeatRow;
use super::viscosity::{artificial_viscosity_monaghan1992, central_pair_direction, viscosity_morris1997};
use super::packed::{pack_neighbours, Neighbour};
use super::pairs::{for_each_batch, PairBatch};
use super::{Ctx, ForceSwitches, MIN_ROWS};
use crate::neighbors::Folder;
use crate::config::EnergyTerms;
use crate::dim::{Dim, DimOps};
use crate::kernel::{Kernel, KernelAt};
use crate::particles::Kind;
use super::surface_tension::{gauge_of, neighbour_gauge};
use crate::{Real, VecD};
use rayon::prelude::*;

/// Acceleration of every fluid particle (walls get zero), gathered over the
/// CSR neighbour list so each particle writes only itself: race-free and bit-identical for any
/// thread count.
///
/// a_i = −Σ_j m_j (f_i p_i/ρ_i² ∇_iW(h_i) + f_j p_j/ρ_j² ∇_iW(h_j) + Π_ij ∇_iW̄) + viscous + g
/// (paper eq 6; with grad-h the two gradients are evaluated at each particle's own h, as in
/// Price 2012, eq 37, which conserves momentum exactly; with fixed h both are the same).
/// Wall neighbours enter with their extrapolated pressure and density (Adami et al. 2012),
/// their prescribed velocity in the Π term and their ghost velocity in the viscous term.
/// `gauge` (per phase, may be empty) is subtracted from every pressure first. With `E` the
/// same loop gathers the energy equation's pair sums into `dtemp` (dT/dt of fluid particles,
/// zero elsewhere; [`HeatRow`], at h_i).
pub fn acceleration<K: Kernel<D>, const D: usize, const E: bool>(ctx: &Ctx<D>, grad_h: bool, gauge: &[Real], terms: EnergyTerms, a: &mut [VecD<D>], dtemp: &mut [Real])
where
    Dim<D>: DimOps,
{
    acceleration_in::<K, D, E>(ctx, grad_h, gauge, terms, &mut Vec::new(), a, dtemp);
}

/// [`acceleration`] with the neighbour records packed into `scratch` (reused by the time
/// loop, [`pack_neighbours`]) and the pairs taken in batches ([`for_each_batch`]).
#[allow(clippy::too_many_arguments)]
pub fn acceleration_in<K: Kernel<D>, const D: usize, const E: bool>(ctx: &Ctx<D>, grad_h: bool, gauge: &[Real], terms: EnergyTerms, scratch: &mut Vec<Neighbour<D>>, a: &mut [VecD<D>], dtemp: &mut [Real])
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
        let (xi, vi, rhoi, hi, fi) = (p.x[i], p.v[i], p.rho[i], p.h[i], p.f_gradh[i]);
        let mui = p.mu[i];
        let gi = gauge_of(gauge, p.phase[i]);
        let pri = fi * (p.p[i] - gi) / (rhoi * rhoi);
        let ci = if use_av { ctx.eos[p.phase[i] as usize].sound_speed(rhoi) } else { 0.0 };
        let kh = KernelAt::<K, D>::new(hi);
        let mut acc = VecD::<D>::zeros();
        // The list carries a Verlet skin: skip candidates beyond both supports.
        for_each_batch(batch, &fold, |j| nb[j].x, xi, ctx.nbrs.neighbors(i), |j, r2| {
            let reach = K::SUPPORT * hi.max(nb[j].h);
            // Negated as the old skip was, so a NaN distance still reaches the sums.
            !(r2 >= reach * reach)
        }, |b| {
            // kh.grad's division of every kept pair first (independent), then the sums.
            b.fill_dw_dr_over_r(&kh);
            let b = &*b;
            for k in 0..b.len {
                let j = b.j[k] as usize;
                let o = &nb[j];
                let (rij, r2, r) = (b.rij[k], b.r2[k], b.r[k]);
                let hj = o.h;
                // kh.grad(&rij, r), its division taken above
                let gwi = if r > 0.0 { rij * b.s[0][k] } else { VecD::<D>::zeros() };
                let (gwj, gw, hbar) = if grad_h {
                    let gwj = K::grad(&rij, r, hj);
                    (gwj, (gwi + gwj) * 0.5, 0.5 * (hi + hj))
                } else {
                    (gwi, gwi, hi)
                };
                let mj = o.mass;
                let rhoj = o.rho;
                let vij = vi - o.v;
                let is_wall = o.kind == Kind::Wall;
                if E {
                    heat.add_state(terms, is_wall, o.k, o.t, o.mu, o.vol, &vij, &gwi, rij.dot(&gwi), r2);
                }
                // A wall's pressure takes the row's gauge ([`neighbour_gauge`]).
                let prj = if is_wall { p.f_gradh[j] * (ctx.wall_pressure_for(j, p.phase[i]) - neighbour_gauge(gauge, gi, Kind::Wall, o.phase)) / (rhoj * rhoj) } else { o.pr };
                acc -= (gwi * pri + gwj * prj) * mj;
                if use_av {
                    let cj = ctx.eos[o.phase as usize].sound_speed(rhoj);
                    let pi_ij = artificial_viscosity_monaghan1992(av.alpha, av.beta, vij.dot(&rij), r2, hbar, 0.5 * (ci + cj), 0.5 * (rhoi + rhoj));
                    acc -= gw * (mj * pi_ij);
                }
                if is_wall {
                    if no_slip && mui > 0.0 {
                        let vij_ghost = vi - p.v_ghost[j];
                        acc += viscosity_morris1997(mj, 2.0 * mui, rhoi, rhoj, &rij, r2, hbar, &gw, &vij_ghost);
                    }
                } else {
                    let mu_sum = mui + o.mu;
                    if mu_sum > 0.0 {
                        let vv = if central { central_pair_direction(&vij, &rij, r2) } else { vij };
                        acc += viscosity_morris1997(mj, mu_sum, rhoi, rhoj, &rij, r2, hbar, &gw, &vv);
                    }
                }
            }
        });
        *ai = acc + g;
        if E {
            *dti = if p.kind[i] == Kind::Fluid { heat.rate(ctx, terms, i) } else { 0.0 };
        }
    });
}
