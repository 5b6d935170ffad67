//! Material property laws of temperature (DESIGN §2 "materials"; paper §III).
use crate::error::{Result, SphError};
use crate::Real;

/// A property as a function of temperature T [K].
#[derive(Clone, Debug, PartialEq)]
pub enum PropertyLaw {
    /// v.
    Constant(Real),
    /// v0 + slope (T − T_ref).
    Linear {
        /// Value at T_ref.
        value: Real,
        /// dv/dT.
        slope: Real,
        /// Reference temperature [K].
        t_ref: Real,
    },
    /// Linear interpolation in a table (the paper's Table 1 style), clamped at the ends.
    Table {
        /// Temperatures [K], strictly increasing.
        t: Vec<Real>,
        /// Values at those temperatures.
        v: Vec<Real>,
    },
    /// The paper's viscosity law μ0 / (1 + 0.0337 t + 0.000221 t²), t = T − 273.15 in °C
    /// (Poiseuille's empirical water-viscosity formula; paper §III.B).
    PaperViscosity {
        /// μ at 0 °C [Pa s].
        mu0: Real,
    },
    /// c0 + c1 T + c2 T² with T in K (the paper's water-conductivity law, as printed).
    Quadratic {
        /// Constant term.
        c0: Real,
        /// Linear coefficient.
        c1: Real,
        /// Quadratic coefficient.
        c2: Real,
    },
}

impl PropertyLaw {
    /// The value at temperature `t` [K].
    #[inline]
    pub fn eval(&self, t: Real) -> Real {
        match self {
            PropertyLaw::Constant(v) => *v,
            PropertyLaw::Linear { value, slope, t_ref } => value + slope * (t - t_ref),
            PropertyLaw::Table { t: ts, v } => {
                if t <= ts[0] {
                    return v[0];
                }
                let n = ts.len();
                if t >= ts[n - 1] {
                    return v[n - 1];
                }
                let k = ts.partition_point(|&x| x <= t) - 1;
                let f = (t - ts[k]) / (ts[k + 1] - ts[k]);
                v[k] + f * (v[k + 1] - v[k])
            }
            PropertyLaw::PaperViscosity { mu0 } => {
                let c = t - 273.15;
                mu0 / (1.0 + 0.0337 * c + 0.000221 * c * c)
            }
            PropertyLaw::Quadratic { c0, c1, c2 } => c0 + c1 * t + c2 * t * t,
        }
    }

    /// A law that never depends on T.
    pub fn is_constant(&self) -> bool {
        matches!(self, PropertyLaw::Constant(_))
    }

    /// Check the law's parameters; `field` names it in the error.
    pub fn validate(&self, field: &str) -> Result<()> {
        let finite = |name: &str, v: Real| if v.is_finite() { Ok(()) } else { Err(SphError::config(format!("{field}.{name}"), v, "a finite number")) };
        match self {
            PropertyLaw::Constant(v) => finite("value", *v),
            PropertyLaw::Linear { value, slope, t_ref } => {
                finite("value", *value)?;
                finite("slope", *slope)?;
                finite("T_ref", *t_ref)
            }
            PropertyLaw::Table { t, v } => {
                if t.len() < 2 || t.len() != v.len() {
                    return Err(SphError::config(format!("{field}.T"), format!("{} temperatures, {} values", t.len(), v.len()), "at least 2 temperatures and as many values"));
                }
                if !t.windows(2).all(|w| w[1] > w[0]) || !t.iter().chain(v.iter()).all(|x| x.is_finite()) {
                    return Err(SphError::config(format!("{field}.T"), format!("{t:?}"), "finite, strictly increasing temperatures and finite values"));
                }
                Ok(())
            }
            PropertyLaw::PaperViscosity { mu0 } => {
                if mu0.is_finite() && *mu0 > 0.0 {
                    Ok(())
                } else {
                    Err(SphError::config(format!("{field}.mu0"), mu0, "a finite viscosity > 0 [Pa s]"))
                }
            }
            PropertyLaw::Quadratic { c0, c1, c2 } => {
                finite("c0", *c0)?;
                finite("c1", *c1)?;
                finite("c2", *c2)
            }
        }
    }
}

/// Temperature-dependent properties of one fluid, used only when the energy equation is on.
#[derive(Clone, Debug, PartialEq)]
pub struct ThermalProps {
    /// Dynamic viscosity μ(T) [Pa s].
    pub viscosity: PropertyLaw,
    /// Conductivity k(T) [W/(m K)].
    pub conductivity: PropertyLaw,
    /// Heat capacity c_p(T) [J/(kg K)].
    pub heat_capacity: PropertyLaw,
    /// Volumetric heat source Q [W/m^D].
    pub heat_source: Real,
}
