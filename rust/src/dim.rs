//! What differs between 2D and 3D, in one place.
use crate::Real;
use std::f64::consts::PI;

/// Marker type for a dimension; only `Dim<2>` and `Dim<3>` implement [`DimOps`].
pub struct Dim<const D: usize>;

/// Dimension-dependent constants. Formulas stay free of `cfg` branches and `if D == 2`.
pub trait DimOps {
    /// Normalisation of the cubic spline, σ_D in W = σ_D / h^D f(q) (Monaghan & Lattanzio 1985).
    const CUBIC_NORM: Real;
    /// Normalisation of the Wendland C2 kernel on support 2h (Dehnen & Aly 2012, table 1, scaled).
    const WENDLAND_C2_NORM: Real;
    /// Number of cells in the neighbour stencil (3^D).
    const STENCIL: usize;
}

impl DimOps for Dim<2> {
    const CUBIC_NORM: Real = 10.0 / (7.0 * PI);
    const WENDLAND_C2_NORM: Real = 7.0 / (4.0 * PI);
    const STENCIL: usize = 9;
}

impl DimOps for Dim<3> {
    const CUBIC_NORM: Real = 1.0 / PI;
    const WENDLAND_C2_NORM: Real = 21.0 / (16.0 * PI);
    const STENCIL: usize = 27;
}
