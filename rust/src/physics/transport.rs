//! Transport-velocity formulation (TVF) of Adami, Hu & Adams (2013, J. Comput. Phys. 241, 292):
//! particles are advected with a transport velocity ṽ = v + ½dt a_b instead of v, where
//!
//! a_b,i = −(p_b,i/m_i) Σ_j (V_i² + V_j²) ∇_iW_ij,   p_b,i = β ρ0,i c0,i²,
//!
//! is the acceleration a uniform background pressure p_b would give. On an ordered arrangement
//! the sum vanishes; on a disordered one it points away from crowded neighbourhoods, so the
//! particles relax towards an even spacing without the background pressure entering the
//! momentum equation, which carries the real pressure. The momentum equation gains the
//! divergence of the extra stress A = ρ v ⊗ (ṽ − v), the difference between the mass flux ρṽ
//! and the momentum flux ρv:
//!
//! a_A,i = (1/m_i) Σ_j (V_i² + V_j²) ½(A_i + A_j)·∇_iW_ij.
//!
//! Multiphase: the sum runs over the neighbours of both fluids, walls and buffers (Zhang, Hu &
//! Adams 2017; Rezavand et al. 2020 use one background term across the phases). Measured
//! (docs/validation.md, seventeenth session): counting only the particle's own phase pushes the
//! phases into each other, and keeping only the interface-tangential part gains nothing.
use super::{Ctx, MIN_ROWS};
use crate::dim::{Dim, DimOps};
use crate::kernel::Kernel;
use crate::particles::Kind;
use crate::{Real, VecD};
use rayon::prelude::*;

/// q = r/h of the largest |∂W/∂r| (at h = 1), found by sampling the kernel.
fn peak_gradient_q<K: Kernel<D>, const D: usize>() -> Real
where
    Dim<D>: DimOps,
{
    (1..2000).map(|k| k as Real * K::SUPPORT / 2000.0).fold((0.0, 0.0), |(qb, gb): (Real, Real), q| {
        let g = K::dw_dr(q, 1.0).abs();
        if g > gb { (q, g) } else { (qb, gb) }
    }).0
}

/// The background-pressure acceleration a_b of every fluid particle (zero elsewhere) into
/// `a_b`, and the extra-stress acceleration a_A added into `a`, in one pass over the
/// neighbours (Adami, Hu & Adams 2013, eqs 13–14 and the A term of their momentum equation).
///
/// * a_b,i = −(β ρ0,i c0,i² / m_i) Σ_j (V_i² + V_j²) ∇_iW_ij(h_i) over fluid, wall and buffer
///   neighbours (V = m/ρ, walls with their extrapolated density). In a_b only, |∂W/∂r| is held
///   at its peak inside the peak radius (the gradient of Thomas & Couchman 1992, MNRAS 257, 11):
///   the cubic spline's gradient falls to zero as r → 0, and a background push then pairs
///   particles up (measured: nearest neighbours at 0.37 dx, 0.65 dx with the hold);
/// * a_A,i = (1/m_i) Σ_j (V_i² + V_j²) ½(A_i + A_j)·∇_iW_ij with A = ρ v ⊗ dv, dv = ṽ − v of the
///   last drift (`dv`, zero on walls and buffers), (A·∇W) = ρ v (dv·∇W), over the same
///   neighbours (A_j = 0 on walls and buffers).
///
/// a_A is antisymmetric in the pair at equal h, so it conserves momentum between fluid
/// particles; wall pairs break that, as the pressure's do.
pub fn transport_terms<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, beta: Real, dv: &[VecD<D>], a_b: &mut [VecD<D>], a: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let q_peak = peak_gradient_q::<K, D>();
    a_b.par_iter_mut().zip(a.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (abi, ai))| {
        *abi = VecD::<D>::zeros();
        if p.kind[i] != Kind::Fluid {
            return;
        }
        let (xi, hi, mi) = (p.x[i], p.h[i], p.mass[i]);
        let fluid = ctx.fluid(i);
        let pb = beta * fluid.rho0 * fluid.c0 * fluid.c0;
        let vol_i = mi / p.rho[i];
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let (r_peak, dw_peak) = (q_peak * hi, K::dw_dr(q_peak * hi, hi));
        let (rv_i, dv_i) = (p.v[i] * p.rho[i], dv[i]);
        let mut sb = VecD::<D>::zeros();
        let mut sa = VecD::<D>::zeros();
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            let kj = p.kind[j];
            if !matches!(kj, Kind::Fluid | Kind::Wall | Kind::Inlet | Kind::Outlet) {
                continue;
            }
            let rij = ctx.domain.min_image(xi - p.x[j]);
            let r2 = rij.norm_squared();
            if r2 >= support2 || r2 == 0.0 {
                continue;
            }
            let r = r2.sqrt();
            let gw = K::grad(&rij, r, hi);
            let vol_j = p.mass[j] / p.rho[j];
            let w2 = vol_i * vol_i + vol_j * vol_j;
            sb += if r < r_peak { rij * (w2 * dw_peak / r) } else { gw * w2 };
            let mut ag = rv_i * dv_i.dot(&gw);
            if kj == Kind::Fluid {
                ag += p.v[j] * (p.rho[j] * dv[j].dot(&gw));
            }
            sa += ag * (0.5 * w2);
        }
        *abi = sb * (-pb / mi);
        *ai += sa / mi;
    });
}
