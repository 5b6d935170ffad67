//! Laminar and artificial viscosity pair terms.
use crate::{Real, VecD};

/// Laminar viscosity of Morris, Fox & Zhu (1997, J. Comput. Phys. 136, 214, eq 8):
/// a_i += Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) · (r_ij·∇_i W_ij)/(r_ij² + η²) · v_ij, η² = 0.01 h².
///
/// Returns the contribution of one neighbour. `mu_sum` is μ_i + μ_j.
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
