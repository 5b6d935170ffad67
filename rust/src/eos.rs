//! Equation of state.
use crate::config::FluidProps;
use crate::Real;

/// Tait equation (Monaghan 1994; paper eq 4): p = B ((ρ/ρ0)^γ − 1) + p_b, B = ρ0 c0²/γ.
///
/// The paper's default `P0 = 100 ρ0 v_max² / γ` is the choice c0 = 10 v_max; the Python scene
/// builder picks c0 from the velocity, gravity (and later capillary) scales.
#[derive(Clone, Copy, Debug)]
pub struct Tait {
    rho0: Real,
    b: Real,
    gamma: Real,
    p_b: Real,
    c0: Real,
}

impl Tait {
    /// The law of one fluid.
    pub fn new(f: &FluidProps) -> Self {
        Tait { rho0: f.rho0, b: f.rho0 * f.c0 * f.c0 / f.gamma, gamma: f.gamma, p_b: f.p_background, c0: f.c0 }
    }
    /// p(ρ).
    #[inline]
    pub fn pressure(&self, rho: Real) -> Real {
        let x = rho / self.rho0;
        // γ = 7 (every built-in fluid) by multiplication: powf was 1–2 % of a step.
        let x_gamma = if self.gamma == 7.0 {
            let x2 = x * x;
            x2 * x2 * x2 * x
        } else {
            x.powf(self.gamma)
        };
        self.b * (x_gamma - 1.0) + self.p_b
    }
    /// ρ(p), the inverse; pressures below the cavitation limit −B + p_b are clamped just above it.
    #[inline]
    pub fn density(&self, p: Real) -> Real {
        let x = ((p - self.p_b) / self.b + 1.0).max(1e-6);
        self.rho0 * x.powf(1.0 / self.gamma)
    }
    /// Local sound speed c = c0 (ρ/ρ0)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: Real) -> Real {
        self.c0 * (rho / self.rho0).powf(0.5 * (self.gamma - 1.0))
    }
    /// Reference density.
    pub fn rho0(&self) -> Real {
        self.rho0
    }
}
