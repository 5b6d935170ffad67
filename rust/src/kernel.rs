//! SPH smoothing kernels.
//!
//! Both kernels have compact support `2h` (q = r/h ∈ [0, 2]) so that the smoothing length means
//! the same thing whichever one is chosen and `h/dx` ratios carry over.
use crate::dim::{Dim, DimOps};
use crate::{Real, VecD};
use std::marker::PhantomData;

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
    #[inline(always)]
    fn w(r: Real, h: Real) -> Real {
        Self::NORM / powi_d::<D>(h) * Self::shape(r / h)
    }
    /// ∂W/∂r.
    #[inline(always)]
    fn dw_dr(r: Real, h: Real) -> Real {
        Self::NORM / (powi_d::<D>(h) * h) * Self::shape_dq(r / h)
    }
    /// ∂W/∂h at fixed r (needed by the grad-h correction, paper eq 8).
    #[inline(always)]
    fn dw_dh(r: Real, h: Real) -> Real {
        // W = σ h^-D f(r/h)  ⇒  ∂W/∂h = −σ h^-(D+1) (D f + q f')
        let q = r / h;
        -Self::NORM / (powi_d::<D>(h) * h) * (D as Real * Self::shape(q) + q * Self::shape_dq(q))
    }
    /// ∇_i W(|r_ij|, h) for r_ij = x_i − x_j.
    #[inline(always)]
    fn grad(rij: &VecD<D>, r: Real, h: Real) -> VecD<D> {
        if r > 0.0 {
            rij * (Self::dw_dr(r, h) / r)
        } else {
            VecD::<D>::zeros()
        }
    }
    /// σ_D of W = σ_D h^−D f(r/h).
    const NORM: Real;
    /// The shape f(q).
    fn shape(q: Real) -> Real;
    /// df/dq.
    fn shape_dq(q: Real) -> Real;
}

/// A kernel at one smoothing length, for the pair loop of one particle: the factors of h are
/// taken once per row, where `w(r, h)` and `dw_dr(r, h)` pay two divisions per pair.
#[derive(Clone, Copy, Debug)]
pub struct KernelAt<K, const D: usize> {
    inv_h: Real,
    w_norm: Real,
    dw_norm: Real,
    _kernel: PhantomData<K>,
}

impl<K: Kernel<D>, const D: usize> KernelAt<K, D> {
    /// The kernel at h.
    #[inline(always)]
    pub fn new(h: Real) -> Self {
        let hd = powi_d::<D>(h);
        KernelAt { inv_h: 1.0 / h, w_norm: K::NORM / hd, dw_norm: K::NORM / (hd * h), _kernel: PhantomData }
    }
    /// W(r).
    #[inline(always)]
    pub fn w(&self, r: Real) -> Real {
        self.w_norm * K::shape(r * self.inv_h)
    }
    /// ∂W/∂r.
    #[inline(always)]
    pub fn dw_dr(&self, r: Real) -> Real {
        self.dw_norm * K::shape_dq(r * self.inv_h)
    }
    /// ∇_i W for r_ij = x_i − x_j at distance r.
    #[inline(always)]
    pub fn grad(&self, rij: &VecD<D>, r: Real) -> VecD<D> {
        if r > 0.0 {
            rij * (self.dw_dr(r) / r)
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
            const NORM: Real = <Dim<D> as DimOps>::$norm;
            #[inline(always)]
            fn shape(q: Real) -> Real {
                Self::f(q)
            }
            #[inline(always)]
            fn shape_dq(q: Real) -> Real {
                Self::df(q)
            }
        }
    };
}

radial_kernel!(CubicSpline, "cubic_spline", CUBIC_NORM);
radial_kernel!(WendlandC2, "wendland_c2", WENDLAND_C2_NORM);
