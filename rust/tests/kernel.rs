//! Kernel properties in 2D and 3D: normalisation, lattice consistency, ∂W/∂h.
use marangoni::dim::{Dim, DimOps};
use marangoni::kernel::{CubicSpline, Kernel, WendlandC2};
use marangoni::{MatD, Real, VecD};

/// Lattice sums around the origin on a regular lattice of spacing dx (origin a lattice point).
fn lattice_sums<K: Kernel<D>, const D: usize>(h_over_dx: Real) -> (Real, VecD<D>, MatD<D>)
where
    Dim<D>: DimOps,
{
    let dx = 1.0;
    let h = h_over_dx * dx;
    let vol = dx.powi(D as i32);
    let n = (K::SUPPORT * h / dx).ceil() as i64 + 1;
    let mut w_sum = 0.0;
    let mut g_sum = VecD::<D>::zeros();
    let mut m_sum = MatD::<D>::zeros();
    let total = (2 * n + 1).pow(D as u32);
    for k in 0..total {
        let mut xj = VecD::<D>::zeros();
        let mut rem = k;
        for a in 0..D {
            xj[a] = (rem % (2 * n + 1) - n) as Real * dx;
            rem /= 2 * n + 1;
        }
        let rij = -xj; // x_i = 0
        let r = rij.norm();
        w_sum += vol * K::w(r, h);
        let g = K::grad(&rij, r, h);
        g_sum += g * vol;
        m_sum += (xj) * g.transpose() * vol;
    }
    (w_sum, g_sum, m_sum)
}

fn check_lattice<K: Kernel<D>, const D: usize>(ratios: &[Real])
where
    Dim<D>: DimOps,
{
    for &hr in ratios {
        let (w, g, m) = lattice_sums::<K, D>(hr);
        assert!((w - 1.0).abs() < 5e-3, "{} D={D} h/dx={hr}: Σ V W = {w}", K::NAME);
        assert!(g.norm() < 1e-12, "{} D={D} h/dx={hr}: Σ V ∇W = {g:?}", K::NAME);
        // Σ V (x_j − x_i) ⊗ ∇_i W = +I (first-order consistency), within 2 %.
        let err = (m - MatD::<D>::identity()).abs().max();
        assert!(err < 0.02, "{} D={D} h/dx={hr}: Σ V r⊗∇W deviates from I by {err}", K::NAME);
    }
}

const CUBIC_RATIOS: [Real; 4] = [1.2, 1.3, 1.4, 1.5];
// Wendland C2 on a lattice over-estimates Σ V W by 1.8 % (h = 1.2 dx) to 0.5 % (1.5 dx): the
// known density bias of Wendland kernels at low neighbour numbers (Dehnen & Aly 2012, §2.3).
// It meets the 5e-3 bound from h = 1.6 dx on, which is where it is meant to be used.
const WENDLAND_RATIOS: [Real; 4] = [1.6, 1.7, 1.8, 2.0];

#[test]
fn lattice_consistency_cubic_2d() {
    check_lattice::<CubicSpline, 2>(&CUBIC_RATIOS);
}
#[test]
fn lattice_consistency_cubic_3d() {
    check_lattice::<CubicSpline, 3>(&CUBIC_RATIOS);
}
#[test]
fn lattice_consistency_wendland_2d() {
    check_lattice::<WendlandC2, 2>(&WENDLAND_RATIOS);
}
#[test]
fn lattice_consistency_wendland_3d() {
    check_lattice::<WendlandC2, 3>(&WENDLAND_RATIOS);
}

#[test]
fn wendland_density_bias_at_low_h_is_bounded_and_shrinks() {
    // Documented, not hidden: the bias falls monotonically as h/dx grows.
    let mut last = Real::INFINITY;
    for hr in [1.2, 1.3, 1.4, 1.5] {
        let (w, _, _) = lattice_sums::<WendlandC2, 2>(hr);
        let bias = w - 1.0;
        assert!(bias > 0.0 && bias < 0.02 && bias < last, "h/dx={hr}: bias {bias}");
        last = bias;
    }
}

/// ∫ W dV = 1 by radial quadrature (composite Simpson, 20 000 intervals).
fn integral<K: Kernel<D>, const D: usize>(h: Real) -> Real
where
    Dim<D>: DimOps,
{
    let rmax = K::SUPPORT * h;
    let n = 20_000;
    let dr = rmax / n as Real;
    let shell = |r: Real| if D == 2 { 2.0 * std::f64::consts::PI * r } else { 4.0 * std::f64::consts::PI * r * r };
    let mut s = 0.0;
    for k in 0..=n {
        let r = k as Real * dr;
        let wgt = if k == 0 || k == n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
        s += wgt * shell(r) * K::w(r, h);
    }
    s * dr / 3.0
}

#[test]
fn kernels_integrate_to_one() {
    for h in [0.7, 1.0, 2.3e-5] {
        for (name, v) in [
            ("cubic 2D", integral::<CubicSpline, 2>(h)),
            ("cubic 3D", integral::<CubicSpline, 3>(h)),
            ("wendland 2D", integral::<WendlandC2, 2>(h)),
            ("wendland 3D", integral::<WendlandC2, 3>(h)),
        ] {
            assert!((v - 1.0).abs() < 1e-6, "{name} h={h}: ∫W = {v}");
        }
    }
}

fn check_derivatives<K: Kernel<D>, const D: usize>()
where
    Dim<D>: DimOps,
{
    let h = 1.3;
    for k in 1..60 {
        let r = k as Real * K::SUPPORT * h / 60.0;
        let eps = 1e-6;
        let fd_h = (K::w(r, h + eps) - K::w(r, h - eps)) / (2.0 * eps);
        let fd_r = (K::w(r + eps, h) - K::w(r - eps, h)) / (2.0 * eps);
        let scale = K::w(0.0, h) / h;
        assert!((K::dw_dh(r, h) - fd_h).abs() < 1e-6 * scale, "{} D={D} r={r}: dW/dh {} vs FD {fd_h}", K::NAME, K::dw_dh(r, h));
        assert!((K::dw_dr(r, h) - fd_r).abs() < 1e-6 * scale, "{} D={D} r={r}: dW/dr {} vs FD {fd_r}", K::NAME, K::dw_dr(r, h));
    }
    assert_eq!(K::w(K::SUPPORT * h * 1.0001, h), 0.0);
    assert_eq!(K::grad(&VecD::<D>::zeros(), 0.0, h), VecD::<D>::zeros());
}

#[test]
fn derivatives_match_finite_differences() {
    check_derivatives::<CubicSpline, 2>();
    check_derivatives::<CubicSpline, 3>();
    check_derivatives::<WendlandC2, 2>();
    check_derivatives::<WendlandC2, 3>();
}
