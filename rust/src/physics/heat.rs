//! Energy equation (paper eq 3) and temperature-dependent properties.
use super::{pair_harmonic_mean, Ctx, MIN_ROWS};
use crate::config::{Config, EnergyTerms, FluidProps};
use crate::particles::{Kind, Particles};
use crate::{Real, VecD};
use rayon::prelude::*;

/// Re-evaluate μ, k and c_p of every particle from its temperature (walls use their own
/// phase's laws at the wall temperature). Without the energy equation μ is the fluid constant.
pub fn update_properties<const D: usize>(p: &mut Particles<D>, cfg: &Config<D>) {
    let fluids = &cfg.fluids;
    let energy = cfg.energy;
    p.mu.par_iter_mut()
        .zip(p.conductivity.par_iter_mut())
        .zip(p.heat_capacity.par_iter_mut())
        .zip(p.temperature.par_iter())
        .zip(p.phase.par_iter())
        .with_min_len(MIN_ROWS)
        .for_each(|((((mu, k), cp), t), ph)| {
            let f = &fluids[*ph as usize];
            *mu = fluid_viscosity(f, energy, *t);
            if let (Some(th), true) = (&f.thermal, energy) {
                *k = th.conductivity.eval(*t);
                *cp = th.heat_capacity.eval(*t);
            }
        });
}

/// μ of fluid `f` at temperature `t`: its viscosity law with the energy equation on, else its
/// constant μ.
#[inline]
pub fn fluid_viscosity(f: &FluidProps, energy: bool, t: Real) -> Real {
    match (&f.thermal, energy) {
        (Some(th), true) => th.viscosity.eval(t),
        _ => f.mu,
    }
}

/// Conduction pair term of Cleary & Monaghan (1999, J. Comput. Phys. 148, 227, eq 8), as a
/// heat flux per unit volume (ρ_i c_p,i dT_i/dt += this):
/// V_j · 4 k_i k_j/(k_i + k_j) · (T_i − T_j) · r_ij·∇_iW_ij/(r² + η²), V_j = m_j/ρ_j,
/// η² = 0.01 h². The harmonic mean keeps the flux continuous where k jumps; the arithmetic
/// mean leaves flux errors of order the jump (physics-references §7.1).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn conduction_cleary_monaghan1999(vol_j: Real, k_i: Real, k_j: Real, dt_ij: Real, r_dot_grad: Real, r2: Real, h: Real) -> Real {
    vol_j * 2.0 * pair_harmonic_mean(k_i, k_j) * dt_ij * r_dot_grad / (r2 + 0.01 * h * h)
}

/// The energy equation's pair sums of one fluid particle, gathered inside the momentum pass
/// (which already has the pair's geometry and the neighbour's state in hand: a pass of its
/// own cost a third of the thermocapillary step). The terms: conduction (wall neighbours at
/// their wall temperature, with the fluid's own k), and when switched on the pressure work
/// −(p/ρ c_p) ∇·v with ∇·v_i = Σ_j V_j (v_j − v_i)·∇_iW_ij, the viscous dissipation
/// Φ_i = −½ Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) r·∇W/(r² + η²) |v_ij|² (the heat the Morris viscous
/// term takes out of the kinetic energy; with the central viscous form |v_ij|² becomes
/// (D + 2)(v_ij·r̂)², the power of its pair force), and the source Q/(ρ c_p).
#[derive(Clone, Copy)]
pub struct HeatRow {
    rho: Real,
    t: Real,
    k: Real,
    mu: Real,
    h: Real,
    cond: Real,
    div_v: Real,
    phi: Real,
    central: bool,
}

impl HeatRow {
    /// Start the sums of particle i; `central`: the momentum pass's viscous form is the central
    /// one (`Config::viscous_central`), whose dissipation Φ sums.
    #[inline(always)]
    pub fn new<const D: usize>(p: &Particles<D>, i: usize, central: bool) -> Self {
        HeatRow { rho: p.rho[i], t: p.temperature[i], k: p.conductivity[i], mu: p.mu[i], h: p.h[i], cond: 0.0, div_v: 0.0, phi: 0.0, central }
    }

    /// Add neighbour j (volume V_j = m_j/ρ_j) at r_ij (|r_ij|² = `r2`), with v_ij = v_i − v_j,
    /// ∇_iW_ij = `grad` and r·∇_iW_ij = `r_dot_grad`, all at h_i. The conduction and dissipation
    /// sums are kept as heat per unit volume; [`Self::rate`] divides by ρ_i c_p,i once.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add<const D: usize>(&mut self, p: &Particles<D>, terms: EnergyTerms, j: usize, vol_j: Real, vij: &VecD<D>, grad: &VecD<D>, r_dot_grad: Real, r2: Real) {
        self.add_state(terms, p.kind[j] == Kind::Wall, p.conductivity[j], p.temperature[j], p.mu[j], vol_j, vij, grad, r_dot_grad, r2);
    }

    /// [`Self::add`] with the neighbour's state given: whether it is a wall, its k, T and μ.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_state<const D: usize>(&mut self, terms: EnergyTerms, is_wall: bool, k_j: Real, t_j: Real, mu_j: Real, vol_j: Real, vij: &VecD<D>, grad: &VecD<D>, r_dot_grad: Real, r2: Real) {
        let kj = if is_wall { self.k } else { k_j };
        self.cond += conduction_cleary_monaghan1999(vol_j, self.k, kj, self.t - t_j, r_dot_grad, r2, self.h);
        if terms.pressure_work {
            self.div_v -= vol_j * vij.dot(grad);
        }
        if terms.viscous_dissipation && !is_wall {
            // grad ∥ r_ij, so (v_ij·r̂)² = (v_ij·grad)² r²/(r·grad)²
            let v2 = if !self.central {
                vij.norm_squared()
            } else if r_dot_grad != 0.0 {
                (D as Real + 2.0) * vij.dot(grad).powi(2) * r2 / (r_dot_grad * r_dot_grad)
            } else {
                0.0
            };
            self.phi -= 0.5 * vol_j * (self.mu + mu_j) * r_dot_grad / (r2 + 0.01 * self.h * self.h) * v2;
        }
    }

    /// dT/dt of fluid particle i from its sums.
    #[inline(always)]
    pub fn rate<const D: usize>(self, ctx: &Ctx<D>, terms: EnergyTerms, i: usize) -> Real {
        let cp = ctx.p.heat_capacity[i];
        let q = ctx.fluid(i).thermal.as_ref().map_or(0.0, |t| t.heat_source);
        let mut rate = (self.cond + self.phi + q) / (self.rho * cp);
        if terms.pressure_work {
            rate -= ctx.p.p[i] / (self.rho * cp) * self.div_v;
        }
        rate
    }
}
