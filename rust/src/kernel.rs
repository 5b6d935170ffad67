//! SPH smoothing kernels.
//!
//! Both kernels have compact support `2h` (q = r/h ∈ [0, 2]) so that the smoothing length means
//! the same thing whichever one is chosen and `h/dx` ratios carry over.
use crate::dim::{Dim, DimOps};
use crate::{Real, VecD};

/// A radially symmetric kernel W(r, h) in D dimensions.
///
/// Functions are associated (no `self`) so that every pass is monomorphised per kernel and the
/// pair loop carries no dynamic dispatch.
pub trait Kernel<const D: usize>: Copy + Send + Sync + 'static {
    /// Support radius in units of h.
    const SUPPORT: Real;
    /// Human-readable name.
    const NAME: &'static str;
    /// W(r, h).
    fn w(r: Real, h: Real) -> Real;
    /// ∂W/∂r.
    fn dw_dr(r: Real, h: Real) -> Real;
    /// ∂W/∂h at fixed r (needed by the grad-h correction, paper eq 8).
    fn dw_dh(r: Real, h: Real) -> Real;
    /// ∇_i W(|r_ij|, h) for r_ij = x_i − x_j.
    #[inline(always)]
    fn grad(rij: &VecD<D>, r: Real, h: Real) -> VecD<D> {
        if r > 0.0 {
            rij * (Self::dw_dr(r, h) / r)
        } else {
            VecD::<D>::zeros()
        }
    }
}

/// The M4 cubic spline of Monaghan & Lattanzio (1985), the paper's kernel:
/// W = σ_D / h^D · { 1 − 3/2 q² + 3/4 q³ (q < 1); 1/4 (2 − q)³ (1 ≤ q < 2); 0 }.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

/// The Wendland (1995) C2 kernel on support 2h (Dehnen & Aly 2012, MNRAS 425, 1068):
/// W = σ_D / h^D · (1 − q/2)⁴ (2q + 1), q < 2. No pairing instability; smoother gradients.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

#[inline(always)]
fn powi_d<const D: usize>(h: Real) -> Real {
    let mut p = h;
    for _ in 1..D {
        p *= h;
    }
    p
}

impl CubicSpline {
    #[inline(always)]
    fn f(q: Real) -> Real {
        if q < 1.0 {
            1.0 - 1.5 * q * q + 0.75 * q * q * q
        } else if q < 2.0 {
            let t = 2.0 - q;
            0.25 * t * t * t
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn df(q: Real) -> Real {
        if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            0.0
        }
    }
}

impl WendlandC2 {
    #[inline(always)]
    fn f(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            t2 * t2 * (2.0 * q + 1.0)
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn df(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            -5.0 * q * t * t * t
        } else {
            0.0
        }
    }
}

macro_rules! radial_kernel {
    ($ty:ty, $name:literal, $norm:ident) => {
        impl<const D: usize> Kernel<D> for $ty
        where
            Dim<D>: DimOps,
        {
            const SUPPORT: Real = 2.0;
            const NAME: &'static str = $name;
            #[inline(always)]
            fn w(r: Real, h: Real) -> Real {
                <Dim<D> as DimOps>::$norm / powi_d::<D>(h) * Self::f(r / h)
            }
            #[inline(always)]
            fn dw_dr(r: Real, h: Real) -> Real {
                <Dim<D> as DimOps>::$norm / (powi_d::<D>(h) * h) * Self::df(r / h)
            }
            #[inline(always)]
            fn dw_dh(r: Real, h: Real) -> Real {
                // W = σ h^-D f(r/h)  ⇒  ∂W/∂h = −σ h^-(D+1) (D f + q f')
                let q = r / h;
                -<Dim<D> as DimOps>::$norm / (powi_d::<D>(h) * h) * (D as Real * Self::f(q) + q * Self::df(q))
            }
        }
    };
}

radial_kernel!(CubicSpline, "cubic_spline", CUBIC_NORM);
radial_kernel!(WendlandC2, "wendland_c2", WENDLAND_C2_NORM);
