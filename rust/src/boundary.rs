//! Dummy wall particles (Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057).
use crate::dim::{Dim, DimOps};
use crate::kernel::Kernel;
use crate::particles::{Kind, WallThermal};
use crate::physics::{Ctx, MIN_ROWS};
use crate::{Real, VecD};
use rayon::prelude::*;

/// Wall temperatures: a fixed wall particle takes 2 T_w − T̃_f, T_w its prescribed (surface)
/// temperature and T̃_f the Shepard average of the fluid around it, the mirror that puts T_w at
/// the wall surface (as Adami et al. 2012 do for the no-slip velocity; holding the dummy
/// particles at T_w instead puts the effective wall ≈ 0.56 dx inside them); adiabatic walls
/// take T̃_f, so no heat crosses them; flux walls take Σ_f W (T_f + q d_wf / k_f) / Σ_f W
/// with d_wf = (x_f − x_w)·n̂_w, the linear profile that carries the flux q into the fluid
/// (the thermal analogue of Adami et al.'s pressure extrapolation).
pub fn extrapolate_wall_temperature<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, t_out: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    t_out.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(w, tw)| {
        if p.kind[w] != Kind::Wall {
            *tw = p.temperature[w];
            return;
        }
        let flux = p.wall_thermal[w] == WallThermal::Flux;
        let fixed = p.wall_thermal[w] == WallThermal::Fixed;
        let (xw, hw) = (p.x[w], p.h[w]);
        let (mut sw, mut st) = (0.0, 0.0);
        for &f in ctx.nbrs.neighbors(w) {
            let f = f as usize;
            if !p.kind[f].is_flowing() {
                continue;
            }
            let d = ctx.domain.min_image(p.x[f] - xw);
            let wgt = K::w(d.norm(), hw);
            let mut tf = p.temperature[f];
            if flux && p.conductivity[f] > 0.0 {
                tf += p.wall_flux[w] * d.dot(&p.wall_normal[w]) / p.conductivity[f];
            }
            sw += wgt;
            st += tf * wgt;
        }
        *tw = match (sw > 0.0, fixed) {
            (true, true) => 2.0 * p.wall_temperature[w] - st / sw,
            (true, false) => st / sw,
            (false, true) => p.wall_temperature[w],
            (false, false) => p.temperature[w],
        };
    });
}

/// Kernel sums over the flowing neighbours of wall particle `w` (of one phase, or all):
/// (Σ W, Σ p W + g·Σ ρ r W, Σ v W), the numerators of Adami et al.'s extrapolation.
fn fluid_sums<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, w: usize, phase: Option<u32>) -> (Real, Real, VecD<D>)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let (xw, hw) = (p.x[w], p.h[w]);
    let (mut sw, mut sp) = (0.0, 0.0);
    let mut srr = VecD::<D>::zeros();
    let mut sv = VecD::<D>::zeros();
    for &f in ctx.nbrs.neighbors(w) {
        let f = f as usize;
        if !p.kind[f].is_flowing() || phase.is_some_and(|k| p.phase[f] != k) {
            continue;
        }
        let rwf = ctx.domain.min_image(xw - p.x[f]);
        let wgt = K::w(rwf.norm(), hw);
        sw += wgt;
        sp += p.p[f] * wgt;
        srr += rwf * (p.rho[f] * wgt);
        sv += p.v[f] * wgt;
    }
    (sw, sp + ctx.cfg.gravity.dot(&srr), sv)
}

/// Wall state extrapolated from the fluid, written for wall particles only.
///
/// p_w = (Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f r_wf W_wf) / Σ_f W_wf (Adami et al. 2012, eq 27,
/// walls at rest so a_w = 0), ρ_w from the wall phase's EOS inverse (eq 28), and the ghost
/// velocity 2 v_w − ṽ_f with ṽ_f = Σ_f v_f W_wf / Σ_f W_wf (eq 22–23) for the no-slip viscous
/// term. A wall particle with no fluid in reach keeps ρ0, p_b and its own velocity.
/// Buffer particles ([`crate::buffers`]) count as fluid here, so walls along an inlet or
/// outlet see the flow there.
pub fn extrapolate_walls<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, p_out: &mut [Real], rho_out: &mut [Real], v_ghost: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    p_out.par_iter_mut().zip(rho_out.par_iter_mut()).zip(v_ghost.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(
        |(w, ((pw, rw), vg))| {
            if p.kind[w] != Kind::Wall {
                return;
            }
            let (sw, sp, sv) = fluid_sums::<K, D>(ctx, w, None);
            let eos = &ctx.eos[p.phase[w] as usize];
            if sw > 0.0 {
                *pw = sp / sw;
                *rw = eos.density(*pw);
                *vg = p.v[w] * 2.0 - sv / sw;
            } else {
                *pw = ctx.cfg.fluids[p.phase[w] as usize].p_background;
                *rw = eos.rho0();
                *vg = p.v[w];
            }
        },
    );
}

/// The wall pressure each phase sees, `out[w * n_fluids + k]` for wall particle w and phase k:
/// the extrapolation of [`extrapolate_walls`] over the fluid of phase k alone, or the mixed
/// value `p.p[w]` (already extrapolated) where no fluid of phase k is in reach.
///
/// Why: where an interface meets a wall, the mixed average puts part of the Laplace jump σκ
/// into the wall under the contact line, below the pressure of the phase inside the drop and
/// above that of the phase outside, so the pressure term pulls the inner phase into the wall
/// beside the line and pushes the outer phase off it. A dummy particle stands for the mirror
/// image of the fluid beside it, and a mirror image has the phase of its original, so each
/// phase is extrapolated from its own particles and the jump stays at the interface. Measured
/// on the 120° sessile drop (density ratio 1): θ = 116.0° → 117.8° at R/dx = 10, 117.3° → 117.8°
/// at 20 (60° and 90° within 0.3°).
pub fn extrapolate_wall_pressure_by_phase<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, out: &mut Vec<Real>)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let nph = ctx.cfg.fluids.len();
    out.resize(p.len() * nph, 0.0);
    out.par_chunks_mut(nph).enumerate().with_min_len(MIN_ROWS).for_each(|(w, pw)| {
        if p.kind[w] != Kind::Wall {
            return;
        }
        // With one phase in reach (every wall particle away from a contact line) each phase
        // sees the mixed value: the one phase's own sums are the mixed ones.
        let mut flowing = ctx.nbrs.neighbors(w).iter().map(|&f| f as usize).filter(|&f| p.kind[f].is_flowing());
        if let Some(first) = flowing.next() {
            let ph = p.phase[first];
            if flowing.all(|f| p.phase[f] == ph) {
                pw.fill(p.p[w]);
                return;
            }
        }
        for (k, pk) in pw.iter_mut().enumerate() {
            let (sw, sp, _) = fluid_sums::<K, D>(ctx, w, Some(k as u32));
            *pk = if sw > 0.0 { sp / sw } else { p.p[w] };
        }
    });
}
