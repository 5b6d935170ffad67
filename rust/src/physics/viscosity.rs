//! Laminar and artificial viscosity pair terms, and the viscous-stress part that varies with μ.
use super::{Ctx, ForceSwitches, MIN_ROWS};
use crate::dim::{Dim, DimOps};
use crate::kernel::Kernel;
use crate::particles::Kind;
use crate::{MatD, Real, VecD};
use rayon::prelude::*;

/// Laminar viscosity of Morris, Fox & Zhu (1997, J. Comput. Phys. 136, 214, eq 8):
/// a_i += Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) · (r_ij·∇_i W_ij)/(r_ij² + η²) · v_ij, η² = 0.01 h².
///
/// Returns the contribution of one neighbour. `mu_sum` is the pair viscosity, μ_i + μ_j in
/// Morris et al. (twice the mean viscosity of the pair).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a pure pair term: every argument is one physical input
pub fn viscosity_morris1997<const D: usize>(
    m_j: Real,
    mu_sum: Real,
    rho_i: Real,
    rho_j: Real,
    rij: &VecD<D>,
    r2: Real,
    h: Real,
    grad: &VecD<D>,
    vij: &VecD<D>,
) -> VecD<D> {
    vij * (m_j * mu_sum / (rho_i * rho_j) * rij.dot(grad) / (r2 + 0.01 * h * h))
}

/// The velocity difference of a pair as the central form of laminar viscosity takes it:
/// (D + 2) (v_ij·r̂) r̂, put in place of v_ij in the Laplacian pair terms (Morris et al. 1997;
/// Hu & Adams 2006).
///
/// Pair forces of the general form α v_ij + γ (D + 2)(v_ij·r̂) r̂ are the friction forces of
/// Español & Revenga (2003, Phys. Rev. E 67, 026705), whose two coefficients set the shear and
/// the bulk viscosity.
/// Expanding v_j and μ_j about x_i with the kernel's isotropic moments, α = 1, γ = 0 gives
/// ∇·(μ∇v), while γ = 1, α = 0 (this form) gives ∇·(μ(∇v + ∇vᵀ)) + ∇(μ ∇·v): the
/// Newtonian stress with a bulk viscosity (1 + 2/D) μ, which only acts on compression. Only
/// the central form carries the (∇v)ᵀ∇μ part across an interface where μ jumps, whose
/// tangential component there is −[μ] κ u_t: without it a 2D drop of viscosity ratio λ
/// migrates 4(1 + λ)/(2 + 6λ) times the Young–Goldstein–Block speed (a Laplacian jump
/// condition in the stream-function solution; docs/physics.md). The pair force is central, so
/// angular momentum is conserved as well as linear momentum.
#[inline(always)]
pub fn central_pair_direction<const D: usize>(vij: &VecD<D>, rij: &VecD<D>, r2: Real) -> VecD<D> {
    if r2 > 0.0 {
        rij * ((D as Real + 2.0) * vij.dot(rij) / r2)
    } else {
        VecD::<D>::zeros()
    }
}

/// Artificial viscosity Π_ij of Monaghan (1992, Annu. Rev. Astron. Astrophys. 30, 543, eq 4.1),
/// the Π_ij of paper eq 6: Π = (−α c̄ μ_ij + β μ_ij²)/ρ̄ for approaching pairs, with
/// μ_ij = h̄ v_ij·r_ij/(r_ij² + 0.01 h̄²); zero for receding pairs.
#[inline(always)]
pub fn artificial_viscosity_monaghan1992(alpha: Real, beta: Real, vr: Real, r2: Real, h: Real, c_mean: Real, rho_mean: Real) -> Real {
    if vr >= 0.0 {
        return 0.0;
    }
    let mu = h * vr / (r2 + 0.01 * h * h);
    (-alpha * c_mean * mu + beta * mu * mu) / rho_mean
}

/// Adds (1/ρ_i) (∇v)_iᵀ ∇μ_i to the acceleration of every fluid particle where μ varies among
/// its neighbours (elsewhere the term is zero and is skipped).
///
/// The divergence of the Newtonian stress μ(∇v + ∇vᵀ) is ∇·(μ∇v) + (∇v)ᵀ∇μ + μ∇(∇·v). The
/// Laplacian pair terms (Morris et al. 1997; Hu & Adams 2006) give the first; the last vanishes
/// as ∇·v → 0. The middle one is what carries the normal viscous stress 2μ ∂v_n/∂n across an
/// interface where μ jumps (the Laplacian form carries only half of it), so without it a flat
/// interface between fluids of different viscosity is pushed by an unbalanced normal stress.
/// Both gradients take the kernel-gradient correction of Bonet & Lok (1999),
/// ∇f_i = (M_iᵀ)⁻¹ Σ_j V_j (f_j − f_i) ∇_iW_ij, M_i = Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij, kept
/// uncorrected where M_i is near-singular. Wall neighbours enter ∇v with their ghost velocity
/// (no-slip) or their own, and ∇μ with μ_i (no jump at a wall). Not pairwise antisymmetric:
/// its net force on a closed interface vanishes only to the discretisation error.
pub fn viscous_transpose<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, a: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let no_slip = ForceSwitches::of(ctx.cfg).no_slip;
    a.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ai)| {
        if p.kind[i] != Kind::Fluid {
            return;
        }
        let (xi, vi, hi, mui) = (p.x[i], p.v[i], p.h[i], p.mu[i]);
        let nbrs = ctx.nbrs.neighbors(i);
        if nbrs.iter().all(|&j| p.kind[j as usize] == Kind::Wall || p.mu[j as usize] == mui) {
            return;
        }
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let mut gv = MatD::<D>::zeros();
        let mut gmu = VecD::<D>::zeros();
        let mut m = MatD::<D>::zeros();
        for &j in nbrs {
            let j = j as usize;
            let rij = ctx.domain.min_image(xi - p.x[j]);
            let r2 = rij.norm_squared();
            if r2 >= support2 {
                continue;
            }
            let vol = p.mass[j] / p.rho[j];
            let gw = K::grad(&rij, r2.sqrt(), hi) * vol;
            let (vj, muj) = if p.kind[j] == Kind::Wall { (if no_slip { p.v_ghost[j] } else { p.v[j] }, mui) } else { (p.v[j], p.mu[j]) };
            gv += (vj - vi) * gw.transpose();
            gmu += gw * (muj - mui);
            m -= rij * gw.transpose();
        }
        // gv[(k, l)] = Σ (v_j − v_i)_k ∂_l W: the corrected Jacobian is gv M⁻¹, ∇μ is (Mᵀ)⁻¹ gmu
        if let Some(inv) = m.try_inverse().filter(|inv| inv.abs().max() < 10.0) {
            gv *= inv;
            gmu = inv.transpose() * gmu;
        }
        *ai += gv.transpose() * gmu / p.rho[i];
    });
}
