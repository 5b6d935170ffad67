//! Continuum surface force (Brackbill, Kothe & Zemach 1992; in SPH Morris 2000), paper eqs 9–16.
//!
//! Three neighbour sweeps, each needing the previous one's result at the neighbours:
//! smoothed colour c̄ (eq 12), colour gradient n (eq 14), curvature κ (eq 16). The force itself,
//! F = σ κ n̂ δ with δ = |n| (eqs 9–10), i.e. σ κ n, is a per-particle term.
//!
//! Convention: c = 1 on the second fluid of the interface, so n points into it and κ > 0 when
//! that fluid is a drop; F then points into the drop, which raises its pressure by σκ.
use super::{all_neighbours, ordered_sum, Ctx, MIN_ROWS};
use super::heat::fluid_viscosity;
use crate::config::Interface;
use crate::dim::{Dim, DimOps};
use crate::kernel::Kernel;
use crate::particles::Kind;
use crate::{MatD, Real, VecD};
use rayon::prelude::*;

#[inline(always)]
fn volume<const D: usize>(ctx: &Ctx<D>, j: usize) -> Real {
    ctx.p.mass[j] / ctx.p.rho[j]
}

/// |n| of a reliable normal (paper eq 15: |n| > ξ = `threshold`/h, N = 1), else None (N = 0):
/// the one test every interface pass applies before it trusts n̂ = n/|n|.
#[inline]
pub(crate) fn reliable_normal<const D: usize>(n: &VecD<D>, h: Real, threshold: Real) -> Option<Real> {
    let m = n.norm();
    (m > threshold / h && m > 0.0).then_some(m)
}

/// Smoothed colour c̄_i = Σ_j (m_j/ρ_j) c_j W_ij / Σ_j (m_j/ρ_j) W_ij over fluid particles j
/// (self term included), with c_j = 1 on fluid `it.b` and 0 elsewhere: paper eq 12 (eq 11 read
/// as the usual CSF colour, DESIGN §3) with a Shepard denominator. In the bulk the denominator
/// is 1 to within the lattice sum (5e-3); at walls and in the outer wall layers, whose support
/// is truncated, it keeps c̄ = 1 or 0 instead of a false colour gradient, which would otherwise
/// act as a spurious interface along every wall (measured: |n| ≈ 4 % of the interface value and
/// a tangential force on the fluid beside the wall).
pub fn smoothed_colour<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, it: &Interface, colour: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let c = |j: usize| if p.phase[j] == it.b { 1.0 } else { 0.0 };
    shepard_sweep::<K, D>(ctx, &c, colour);
}

/// One Shepard sweep c̄_i = Σ_j V_j c_j W_ij / Σ_j V_j W_ij over the fluid neighbours (self term
/// for fluid particles) of every particle, wall particles included.
fn shepard_sweep<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, c: &(impl Fn(usize) -> Real + Sync), colour: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    colour.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ci)| {
        // A fluid particle whose fluid neighbours all share its colour has c̄ = c exactly
        // (Σ c w / Σ w with one c): the bulk skips the kernel sums.
        if p.kind[i] == Kind::Fluid && all_neighbours(ctx.nbrs.neighbors(i), |j| (p.kind[j] != Kind::Fluid) | (c(j) == c(i))) {
            *ci = c(i);
            return;
        }
        let hi = p.h[i];
        let (mut s, mut norm) = (0.0, 0.0);
        if p.kind[i] == Kind::Fluid {
            let w = volume(ctx, i) * K::w(0.0, hi);
            s += c(i) * w;
            norm += w;
        }
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            if p.kind[j] != Kind::Fluid {
                continue;
            }
            let r = ctx.domain.min_image(p.x[i] - p.x[j]).norm();
            let w = volume(ctx, j) * K::w(r, hi);
            s += c(j) * w;
            norm += w;
        }
        *ci = if norm > 0.0 { s / norm } else { c(i) };
    });
}

/// `passes` further Shepard sweeps of the smoothed colour (the same sum as
/// [`smoothed_colour`], applied to c̄ itself), so the normal and curvature are taken on an
/// interface smoothed over a wider band. `scratch` is a reused buffer.
///
/// Why: eq 16's curvature on moving particles carries a noise of ~10 % in κR along the band
/// (measured on a static drop's particles after 1 s at R = 10 and 20 dx); that noise, not the
/// pressure–CSF discretisation, drives most of the spurious currents (with κ = 1/R imposed,
/// Ca_s fell 11×, docs/validation.md). Two more sweeps lower the noise to ~6 % and Ca_s
/// 2.3–4.5×. This is the smoothing of the colour function before the CSF normal that
/// Brackbill, Kothe & Zemach (1992, §2.3) prescribe for VOF and Williams, Kothe & Puckett
/// (1998) measure, applied with the SPH kernel.
pub fn resmooth_colour<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, passes: usize, colour: &mut Vec<Real>, scratch: &mut Vec<Real>)
where
    Dim<D>: DimOps,
{
    for _ in 0..passes {
        scratch.resize(colour.len(), 0.0);
        let src: &[Real] = colour;
        shepard_sweep::<K, D>(ctx, &|j: usize| src[j], scratch);
        std::mem::swap(colour, scratch);
    }
}

/// Colour gradient n_i = Σ_j (m_j/ρ_j)(c̄_j − c̄_i) ∇_iW_ij (paper eq 14); the difference form
/// vanishes exactly in uniform regions whatever the particle disorder.
///
/// With `grad_t`, the same sweep also gives the temperature gradient with the kernel-gradient
/// correction of Bonet & Lok (1999): ∇T_i = (M_iᵀ)⁻¹ Σ_j V_j (T_j − T_i) ∇_iW_ij with
/// M_i = Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij, exact for linear T on any particle arrangement (the
/// Marangoni stress hangs on small tangential gradients, so first-order consistency matters).
/// Where M_i is near-singular the uncorrected sum is kept. ∇T is computed in the interface
/// band only (n_i ≠ 0) and is zero elsewhere.
///
/// With `one_sided_at_wetting_walls`, a fluid particle leaves wetting wall particles (finite
/// `contact_angle0`) out of its sum and takes the corrected gradient of the fluid alone: the
/// walls' Shepard colour copies the fluid beside them, a zero normal derivative that would
/// pull every contact line toward 90°; the contact angle is imposed on the normals instead
/// ([`super::wetting`]).
pub fn colour_gradient<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, colour: &[Real], normal: &mut [VecD<D>], grad_t: Option<&mut [VecD<D>]>, one_sided_at_wetting_walls: bool)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let skip = |i: usize, j: usize| one_sided_at_wetting_walls && p.kind[i] == Kind::Fluid && p.kind[j] == Kind::Wall && p.contact_angle0[j].is_finite();
    // Returns (n, ∇T, whether a wetting wall was left out).
    let sweep = |i: usize, with_t: bool, correct_n: bool| -> (VecD<D>, VecD<D>, bool) {
        let (xi, hi, ci, ti) = (p.x[i], p.h[i], colour[i], p.temperature[i]);
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        let with_m = with_t || correct_n;
        let mut n = VecD::<D>::zeros();
        let mut gt = VecD::<D>::zeros();
        let mut m = MatD::<D>::zeros();
        let mut skipped = false;
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            let dc = colour[j] - ci;
            if dc == 0.0 && !with_m && !one_sided_at_wetting_walls {
                continue;
            }
            let rij = ctx.domain.min_image(xi - p.x[j]);
            let r2 = rij.norm_squared();
            if r2 >= support2 {
                continue;
            }
            if skip(i, j) {
                skipped = true;
                continue;
            }
            let vj = volume(ctx, j);
            let gw = K::grad(&rij, r2.sqrt(), hi);
            n += gw * (vj * dc);
            if with_t {
                gt += gw * (vj * (p.temperature[j] - ti));
            }
            if with_m {
                m -= (rij * vj) * gw.transpose();
            }
        }
        if with_m {
            if let Some(inv) = m.transpose().try_inverse().filter(|inv| inv.abs().max() < 10.0) {
                if with_t {
                    gt = inv * gt;
                }
                if correct_n {
                    n = inv * n;
                }
            }
        }
        (n, gt, skipped)
    };
    // The colour alone tells the band (some neighbour's c̄ differs); outside it n = 0 exactly,
    // and ∇T, which feeds only the Marangoni stress (acting where n ≠ 0), is left at zero.
    // That holds beside a wetting wall too (every term of n is zero, and the correction only
    // multiplies n), so the bulk skips its sweeps in wetting scenes as well.
    // Band particles take one sweep, corrected when ∇T is wanted. Particles beside a wetting
    // wall learn that a wall was left out only from the sweep itself: the few that are redo
    // it with the correction.
    let row = |i: usize, with_t: bool| -> (VecD<D>, VecD<D>) {
        if all_neighbours(ctx.nbrs.neighbors(i), |j| colour[j] == colour[i]) {
            return (VecD::<D>::zeros(), VecD::<D>::zeros());
        }
        let first_with_t = with_t && !one_sided_at_wetting_walls;
        let (n, gt, skipped) = sweep(i, first_with_t, false);
        let band = with_t && n != VecD::<D>::zeros();
        if skipped || (band && !first_with_t) {
            let (n, gt, _) = sweep(i, band, skipped);
            return (n, gt);
        }
        (n, if band { gt } else { VecD::<D>::zeros() })
    };
    match grad_t {
        Some(gt) => normal.par_iter_mut().zip(gt.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (ni, gi))| {
            (*ni, *gi) = row(i, true);
        }),
        None => normal.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ni)| {
            *ni = row(i, false).0;
        }),
    }
}

/// Curvature κ_i = −(∇·n̂)_i = Σ_j min(N_i, N_j) (m_j/ρ_j)(n̂_i − n̂_j)·∇_iW_ij (paper eq 16),
/// divided by Σ_j min(N_i, N_j)(m_j/ρ_j) W_ij so that particles near the interface, most of
/// whose neighbours carry no reliable normal, are not biased low (Morris 2000, §3).
/// N_i = 1 where |n_i| > ξ = `threshold`/h_i (eq 15), else 0 and κ_i = 0.
pub fn curvature<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, kappa: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let unit = |j: usize| -> Option<VecD<D>> { reliable_normal(&normal[j], p.h[j], threshold).map(|m| normal[j] / m) };
    kappa.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ki)| {
        let Some(ni) = unit(i) else {
            *ki = 0.0;
            return;
        };
        let (xi, hi) = (p.x[i], p.h[i]);
        let mut num = 0.0;
        let mut den = volume(ctx, i) * K::w(0.0, hi);
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            if let Some(nj) = unit(j) {
                let rij = ctx.domain.min_image(xi - p.x[j]);
                let r = rij.norm();
                let vj = volume(ctx, j);
                num += vj * (ni - nj).dot(&K::grad(&rij, r, hi));
                den += vj * K::w(r, hi);
            }
        }
        *ki = if den > 0.0 { num / den } else { 0.0 };
    });
}

/// |n_j| V_j where particle j carries a reliable normal (|n_j| > ξ, eq 15), else 0: the
/// δ-weight of the band that the curvature average and the gauge's κ̄ are taken with.
#[inline]
fn band_weight<const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, j: usize) -> Real {
    reliable_normal(&normal[j], ctx.p.h[j], threshold).map_or(0.0, |m| m * volume(ctx, j))
}

/// Across-band average of the curvature: `passes` Shepard sweeps
/// κ_i ← Σ_j N_j κ_j |n_j| V_j W_ij / Σ_j N_j |n_j| V_j W_ij (self term included) over the
/// particles with a reliable normal (N = 1, eq 15), others left at 0. `scratch` and `weights`
/// are reused buffers; the weights are computed once for all sweeps.
///
/// Why: eq 16's κ varies across the band far more than 1/r does (measured on a lattice
/// circle at R = 10–20 dx: κR = 1.16–1.20 on the drop's side, 0.82–0.89 on the other),
/// because the filtered stencil is one-sided at both band edges. Weighted equally the two
/// sides cancel, but the density-scaled CSF puts ρ_i/ρ̄ of the force on each particle, all of
/// it on the heavy side at a large density ratio: the drop then feels 12–20 % more than
/// 2πσ and its Laplace jump is that much too high. Each sweep averages over the band width,
/// the way VOF codes smooth κ before the CSF force (Williams, Kothe & Puckett 1998); three
/// sweeps bring the force within 1 % of 2πσ.
pub fn band_curvature<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, passes: usize, kappa: &mut Vec<Real>, scratch: &mut Vec<Real>, weights: &mut Vec<Real>)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    weights.resize(kappa.len(), 0.0);
    weights.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(j, w)| *w = band_weight(ctx, normal, threshold, j));
    let weight: &[Real] = weights;
    for _ in 0..passes {
        scratch.resize(kappa.len(), 0.0);
        let src: &[Real] = kappa;
        scratch.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, out)| {
            let wi = weight[i];
            if wi == 0.0 {
                *out = 0.0;
                return;
            }
            let (xi, hi) = (p.x[i], p.h[i]);
            let w0 = wi * K::w(0.0, hi);
            let (mut num, mut den) = (w0 * src[i], w0);
            for &j in ctx.nbrs.neighbors(i) {
                let j = j as usize;
                let wj = weight[j];
                if wj > 0.0 {
                    let r = ctx.domain.min_image(xi - p.x[j]).norm();
                    let w = wj * K::w(r, hi);
                    num += w * src[j];
                    den += w;
                }
            }
            *out = num / den;
        });
        std::mem::swap(kappa, scratch);
    }
}

/// The Laplace-pressure gauge of a closed interface: g = σ0 κ̄, κ̄ = Σ κ_i |n_i| V_i / Σ |n_i| V_i
/// over the interface band, returned as a pressure offset per fluid, G_k = g (C_k − C_ref),
/// with C_k the colour of fluid k (1 on `it.b`) and C_ref that of the more numerous of the two
/// (the ambient, which keeps the walls' pressure level).
///
/// For any constant κ̄, −∇p + σκ∇C = −∇(p − σ0κ̄C) + (σκ − σ0κ̄)∇C exactly, so the uniform
/// part of the capillary force can be moved into the pressure. Discretely this is the
/// balanced-force principle of Francois et al. (2006, J. Comput. Phys. 213, 141): the part of
/// the capillary force that a pressure jump balances is expressed through the pressure
/// operator itself, so the two cancel on any particle arrangement. Without it the symmetric
/// pressure term acts on the full Laplace pressure p ≈ σ/R inside a drop, whose zeroth-order
/// kernel-moment error on a deforming arrangement resists the flow inside the drop and biases
/// the static jump (docs/physics.md). Returns the per-fluid offsets and g.
pub fn laplace_gauge<const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real) -> (Vec<Real>, Real) {
    let p = ctx.p;
    let (sk, sw, na, nb) = ordered_sum(
        p.len(),
        (0.0, 0.0, 0usize, 0usize),
        |i| {
            if !(p.kind[i] == Kind::Fluid && (p.phase[i] == it.a || p.phase[i] == it.b)) {
                return (0.0, 0.0, 0, 0);
            }
            let w = band_weight(ctx, &p.normal, threshold, i);
            let (a, b) = if p.phase[i] == it.b { (0usize, 1usize) } else { (1, 0) };
            (w * p.curvature[i], w, a, b)
        },
        |x, y| (x.0 + y.0, x.1 + y.1, x.2 + y.2, x.3 + y.3),
    );
    let mut out = vec![0.0; ctx.cfg.fluids.len()];
    if sw <= 0.0 {
        return (out, 0.0);
    }
    let g = it.sigma * sk / sw;
    let c_ref = if nb > na { 1.0 } else { 0.0 };
    out[it.a as usize] = -g * c_ref;
    out[it.b as usize] = g * (1.0 - c_ref);
    (out, g)
}

/// Gauge of a phase in the per-fluid offsets of [`laplace_gauge`] (0 when there are none).
#[inline]
pub(crate) fn gauge_of(gauge: &[Real], phase: u32) -> Real {
    gauge.get(phase as usize).copied().unwrap_or(0.0)
}

/// Gauge of neighbour j seen from particle i (whose own gauge is `gi`): a wall's pressure is
/// extrapolated from the fluid beside it, so it takes that fluid's gauge.
#[inline]
pub(crate) fn neighbour_gauge(gauge: &[Real], gi: Real, kind: Kind, phase: u32) -> Real {
    if gauge.is_empty() {
        0.0
    } else if kind == Kind::Wall {
        gi
    } else {
        gauge_of(gauge, phase)
    }
}

/// Points of the [`planar_colour_profile`] table per kernel support.
const PROFILE_POINTS: usize = 64;

/// Φ(z) at z = k dz, k = 0..=M, dz = S/`PROFILE_POINTS` (S = `K::SUPPORT`), M = (1 + passes)
/// `PROFILE_POINTS`: the smoothed colour of a particle a distance z h inside a planar
/// interface, after the colour's own smoothing and `passes` further Shepard sweeps
/// (`Config::colour_passes`). One smoothing is the share of the kernel's mass beyond a plane at
/// distance z h from its centre; each sweep convolves the profile once more with the kernel
/// integrated over the plane.
fn planar_colour_profile<K: Kernel<D>, const D: usize>(passes: usize) -> Vec<Real> {
    const Q: usize = 128;
    let s = K::SUPPORT;
    // the kernel integrated over the plane at distance z (trapezoid rule across the plane)
    let slab = |z: Real| -> Real {
        let z = z.abs();
        let top = (s * s - z * z).max(0.0).sqrt();
        if D == 1 || top == 0.0 {
            return if D == 1 { K::w(z, 1.0) } else { 0.0 };
        }
        let dt = top / Q as Real;
        (0..=Q).map(|q| {
            let t = q as Real * dt;
            let f = K::w((z * z + t * t).sqrt(), 1.0) * if D == 3 { 2.0 * std::f64::consts::PI * t } else { 2.0 };
            if q == 0 || q == Q { 0.5 * f } else { f }
        }).sum::<Real>() * dt
    };
    let m = PROFILE_POINTS;
    let dz = s / m as Real;
    let kernel: Vec<Real> = (0..=2 * m).map(|k| slab((k as Real - m as Real) * dz)).collect();
    let norm: Real = kernel.iter().sum::<Real>() * dz;
    // the colour across the whole line z in [−(1 + passes) S, (1 + passes) S]: a step, smoothed
    // 1 + passes times
    let half = (1 + passes) * m;
    let mut c: Vec<Real> = (0..=2 * half).map(|k| if k > half { 1.0 } else if k == half { 0.5 } else { 0.0 }).collect();
    for _ in 0..=passes {
        c = (0..c.len()).map(|k| {
            (0..=2 * m).map(|q| {
                let src = k as isize + q as isize - m as isize;
                let v = if src < 0 { 0.0 } else if src as usize >= c.len() { 1.0 } else { c[src as usize] };
                v * kernel[2 * m - q]
            }).sum::<Real>() * dz / norm
        }).collect();
    }
    let mut phi: Vec<Real> = c[half..].to_vec();
    phi[0] = 0.5;
    for k in 1..phi.len() {
        phi[k] = phi[k].max(phi[k - 1]).min(1.0);
    }
    phi
}

/// The distance z (in h) inside a planar interface at which the smoothed colour is `c`
/// (c ≥ ½), by linear interpolation in the [`planar_colour_profile`] table; the table's end
/// where c reaches it.
fn planar_offset(profile: &[Real], dz: Real, c: Real) -> Real {
    let k = profile.partition_point(|&f| f <= c).max(1);
    if k >= profile.len() {
        return dz * (profile.len() - 1) as Real;
    }
    let (lo, hi) = (profile[k - 1], profile[k]);
    dz * ((k - 1) as Real + if hi > lo { (c - lo) / (hi - lo) } else { 0.0 })
}

/// The interface's tangential temperature gradient at every band particle that carries a
/// reliable normal, written to `out` (a copy of `grad_t` elsewhere; the normal part of `grad_t`
/// is kept): P_i ∇T(x_s), P_i = I − n̂_i n̂_i, at the point of the interface nearest to i,
/// x_s = x_i − ε_i n̂_i, from a quadratic fitted to the temperatures of i's own fluid.
///
/// - The fit: T_j ≈ T_s + g·Δx_j + ½ Δx_jᵀ H Δx_j, Δx_j = x_j − x_s, over i's fluid neighbours
///   of its own phase, weighted by V_j W(|Δx_j|, h_i) so that the particles nearest the
///   interface point count most (weighted least squares of the second-order Taylor expansion:
///   the moving-least-squares idea of Lancaster & Salkauskas 1981, Math. Comp. 37, 141; in SPH
///   the second-order corrections of Zhang & Batra 2004, Comput. Mech. 34, 137). It is
///   one-sided and ∇_sT(x_s) = g_s; it is exact for T quadratic but for ∂_n²T (below), which
///   enters g_s only where the neighbours are not symmetric about the normal. Where too few
///   neighbours or an ill-conditioned fit leave it undetermined (the band's far tail), or
///   where the particle is on the other side of the c̄ = ½ level from its fluid, `grad_t` is
///   kept.
/// - ε_i, the distance from the c̄ = ½ level along n̂_i, is read from c̄_i through the kernel's
///   planar colour profile c̄ = Φ(ε/h) ([`planar_colour_profile`], with the colour's extra
///   sweeps); the linear (c̄ − ½)/|n|
///   overestimates it 1.5× one spacing from the interface, and ever more in the band's tails.
///
/// Why: the CSF spreads the Marangoni traction σ_T ∇_sT over a band of half-width w, and each
/// band particle takes it with the gradient where it sits. The tangential gradient is
/// continuous at the interface, but off it it varies on each side with that side's field: outside
/// a 2D drop in a uniform gradient G it is G(1 + B R²/r²) with B = (k_o − k_d)/(k_o + k_d),
/// inside uniform, so the band's traction misses the interface's by about
/// −(outer share) B (w/R) G/G_in (+15 % for a drop of viscosity ratio 0.3 and conductivity
/// ratio 3 at R = 10 dx). Beside a heated wall (the Pendse–Esmaeeli channel at 10 across) it
/// changes by 18 % per spacing. A two-sided gradient also smears one side's variation into the
/// other where the normal derivative jumps with k.
pub fn interface_tangential_gradient<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real, grad_t: &[VecD<D>], out: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    // In the frame of the normal and D − 1 tangents t_k: unknowns T_s, ∂_nT, ∂_kT, the
    // tangential second derivatives ∂_k∂_lT (k ≤ l) and the mixed ∂_k∂_nT. The ∂_n²T term is
    // left out: the band's one-sided neighbours near x_s often span two layers only, and on a
    // set symmetric about the normal it does not enter ∂_kT. The system is padded to 9 (3D's
    // size) with identity rows.
    const NB: usize = 9;
    let nt = D - 1;
    let nb = 2 + nt + nt * (nt + 1) / 2 + nt;
    let p = ctx.p;
    let profile = planar_colour_profile::<K, D>(ctx.cfg.colour_passes);
    let dz = K::SUPPORT / PROFILE_POINTS as Real;
    let colour_one = it.b;
    out.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, oi)| {
        *oi = grad_t[i];
        if p.kind[i] != Kind::Fluid || (p.phase[i] != it.a && p.phase[i] != it.b) {
            return;
        }
        let Some(delta) = reliable_normal(&p.normal[i], p.h[i], threshold) else { return };
        let nh = p.normal[i] / delta;
        let tangents = tangent_basis(&nh);
        let hi = p.h[i];
        let support = K::SUPPORT * hi;
        let col = p.colour[i];
        // a particle on the wrong side of the c̄ = ½ level for its phase (a stray one, a thin
        // film) has no interface point of its own fluid to fit at
        if (col > 0.5) != (p.phase[i] == colour_one) && col != 0.5 {
            return;
        }
        let eps = hi * planar_offset(&profile, dz, 0.5 + (col - 0.5).abs()) * (col - 0.5).signum();
        let xs = p.x[i] - nh * eps;
        let mut a = nalgebra::SMatrix::<Real, NB, NB>::zeros();
        let mut rhs = nalgebra::SVector::<Real, NB>::zeros();
        let mut count = 0usize;
        let ti = p.temperature[i];
        // the neighbour list leaves i out; it is one of the points nearest x_s
        for j in std::iter::once(i).chain(ctx.nbrs.neighbors(i).iter().map(|&j| j as usize)) {
            if p.kind[j] != Kind::Fluid || p.phase[j] != p.phase[i] {
                continue;
            }
            let dx = ctx.domain.min_image(p.x[j] - xs);
            let r = dx.norm();
            if r >= support {
                continue;
            }
            // scaled by h so that the system is O(1)
            let sn = dx.dot(&nh) / hi;
            let st: [Real; 2] = [dx.dot(&tangents[0]) / hi, if nt > 1 { dx.dot(&tangents[1]) / hi } else { 0.0 }];
            let mut phi = nalgebra::SVector::<Real, NB>::zeros();
            phi[0] = 1.0;
            phi[1] = sn;
            let mut k = 2;
            for t in st.iter().take(nt) {
                phi[k] = *t;
                phi[k + nt] = t * sn;
                k += 1;
            }
            k += nt;
            for u in 0..nt {
                for v in u..nt {
                    phi[k] = if u == v { 0.5 * st[u] * st[u] } else { st[u] * st[v] };
                    k += 1;
                }
            }
            let w = volume(ctx, j) * K::w(r, hi);
            // the upper triangle of the nb × nb block only (5 × 5 in 2D)
            for k in 0..nb {
                let wk = w * phi[k];
                for l in k..nb {
                    a[(k, l)] += wk * phi[l];
                }
                rhs[k] += wk * (p.temperature[j] - ti);
            }
            count += 1;
        }
        if count < nb + 2 {
            return;
        }
        for k in 0..nb {
            for l in 0..k {
                a[(k, l)] = a[(l, k)];
            }
        }
        for k in nb..NB {
            a[(k, k)] = 1.0;
        }
        let Some(chol) = a.cholesky() else { return };
        // a fit whose Cholesky pivots span more than 1e8 (a lower bound on its condition number)
        // is left alone: the band's far tail, where the neighbours near x_s are nearly collinear
        let pivots = chol.l_dirty().diagonal();
        let (smallest, largest) = pivots.iter().take(nb).fold((Real::INFINITY, 0.0 as Real), |(lo, hi), &v| (lo.min(v * v), hi.max(v * v)));
        if !(smallest > 1e-8 * largest) {
            return;
        }
        let c = chol.solve(&rhs);
        let mut g = VecD::<D>::zeros();
        for k in 0..nt {
            g += tangents[k] * (c[2 + k] / hi);
        }
        if !g.iter().all(|v| v.is_finite()) {
            return;
        }
        *oi = g + nh * nh.dot(&grad_t[i]);
    });
}

/// D − 1 unit vectors spanning the plane normal to the unit vector `n` (the second is zero
/// below 3D).
fn tangent_basis<const D: usize>(n: &VecD<D>) -> [VecD<D>; 2] {
    let mut t = [VecD::<D>::zeros(), VecD::<D>::zeros()];
    if D == 2 {
        t[0][0] = -n[1];
        t[0][1] = n[0];
    } else if D == 3 {
        // the axis least aligned with n, made normal to it
        let k = (0..3).min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(0);
        let mut e = VecD::<D>::zeros();
        e[k] = 1.0;
        let t0 = (e - n * n.dot(&e)).normalize();
        let t1 = VecD::<D>::from_fn(|d, _| n[(d + 1) % 3] * t0[(d + 2) % 3] - n[(d + 2) % 3] * t0[(d + 1) % 3]);
        t[0] = t0;
        t[1] = t1;
    }
    t
}

/// The surface-tension acceleration of every fluid particle of the interface's two fluids that
/// carries a reliable normal, written to `a_surface` (zero elsewhere) and the tangential
/// stress to `marangoni`:
///
/// a_s = [σ(T_i) κ_i n̂_i + (I − n̂_i n̂_i) σ_T ∇T_i] |n_i| / ρ̂   (paper eqs 9–10 with δ = |n|,
/// plus the Marangoni part of Brackbill et al. 1992, DESIGN §3).
///
/// ρ̂ is the particle's density, or with `density_scaled` the mean reference density of the two
/// fluids (Brackbill et al. 1992's density-scaled δ), so that the light phase is not
/// over-accelerated. `gauge` = σ0 κ̄ of [`laplace_gauge`] (0 without it): that uniform part
/// σ0 κ̄ ∇C, distributed as the CSF force itself is, is carried by the pressure instead.
/// With σ varying both parts are needed: the normal part alone puts a net force of order
/// π|σ_T| G R on a drop; the closed interface is force-free only with both. With
/// `Config::marangoni_viscosity_split` the tangential part is instead split between the fluids
/// by viscosity: (I − n̂n̂) σ_T ∇T |n| s_i / ρ̃_i, s_i = [`marangoni_share`], ρ̃_i the particle's
/// reference density (density-scaled) or its density. ∇T is `p.grad_t`: with
/// `Config::marangoni_interface_gradient` the interface's ([`interface_tangential_gradient`]).
pub fn surface_acceleration<const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real, density_scaled: bool, gauge: Real, a_surface: &mut [VecD<D>], marangoni: &mut [VecD<D>]) {
    let p = ctx.p;
    let rho_mean = 0.5 * (ctx.cfg.fluids[it.a as usize].rho0 + ctx.cfg.fluids[it.b as usize].rho0);
    let thermal = ctx.cfg.energy;
    let split = ctx.cfg.marangoni_viscosity_split;
    a_surface.par_iter_mut().zip(marangoni.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (ai, mi))| {
        *ai = VecD::<D>::zeros();
        *mi = VecD::<D>::zeros();
        if p.kind[i] != Kind::Fluid || (p.phase[i] != it.a && p.phase[i] != it.b) {
            return;
        }
        let n = p.normal[i];
        let Some(delta) = reliable_normal(&n, p.h[i], threshold) else { return };
        let rho = if density_scaled { rho_mean } else { p.rho[i] };
        let sigma = if thermal { it.sigma_at(p.temperature[i]) } else { it.sigma };
        *ai = n * ((sigma * p.curvature[i] - gauge) / rho);
        if it.dsigma_dt != 0.0 {
            let nh = n / delta;
            let grad_sigma = p.grad_t[i] * it.dsigma_dt;
            *mi = grad_sigma - nh * nh.dot(&grad_sigma);
            *ai += *mi * if split {
                // the share is of the force: per unit mass it divides by the particle's own density
                let rho_own = if density_scaled { ctx.cfg.fluids[p.phase[i] as usize].rho0 } else { rho };
                delta * marangoni_share(ctx, it, i) / rho_own
            } else {
                delta / rho
            };
        }
    });
}

/// Share of the Marangoni traction that particle i carries per unit δ-volume,
/// 2μ_i / (μ_i + μ_o(T_i)), μ_o the other fluid's viscosity at i's temperature; the two sides
/// of the band, each holding about half its δ-volume, then carry μ_a/(μ_a + μ_b) and
/// μ_b/(μ_a + μ_b) of the traction.
///
/// Why: a tangential force F per unit area spread over a band of half-width w across a
/// viscosity jump gives the shear stress a ramp instead of a step, and the velocity jump across
/// the band, ∫ τ/μ dy, then differs from the sharp interface's by (F w / 4)(1/μ_a − 1/μ_b) when
/// each side carries half. Carrying μ_k/(μ_a + μ_b) on side k makes that difference zero. In the
/// 2D migrating drop of viscosity ratio λ, the equal split's slip moves the drop at
/// 1 + (w/2R)(λ − 1) times its speed (measured w ≈ 2 dx: +20 % at λ = 3, −6 % at λ = 0.3,
/// R = 10 dx; docs/validation.md). The CSF's density-scaled split of the normal part is kept:
/// that force is balanced by the pressure jump, not by viscous stress.
#[inline]
pub fn marangoni_share<const D: usize>(ctx: &Ctx<D>, it: &Interface, i: usize) -> Real {
    let p = ctx.p;
    let other = if p.phase[i] == it.a { it.b } else { it.a };
    let mu_o = fluid_viscosity(&ctx.cfg.fluids[other as usize], ctx.cfg.energy, p.temperature[i]);
    let mu_i = p.mu[i];
    if mu_i + mu_o > 0.0 {
        2.0 * mu_i / (mu_i + mu_o)
    } else {
        1.0
    }
}

/// Remove the net surface force F = Σ_k m_k a_s,k of a closed interface over the particles that
/// carry a surface force (δ = |n|), as a normal or a uniform traction (below). Returns F, or
/// `None` (nothing changed) when a particle of the interface band has a wall neighbour, i.e.
/// when the interface may end on a wall and the wall can take a net force.
///
/// Why: on a closed interface ∮ (σκn̂ + ∇_sσ) ds = 0 exactly (surface tension is an internal
/// force), but the CSF sum Σ σ κ_i n_i V_i is not antisymmetric in pairs, and curvature errors
/// that differ between the two poles of a moving drop (one stagnation point gathers particles,
/// the other spreads them) leave a net force of order σ δκ R. With σ ≫ |σ_T| G R (Ca small) it
/// dwarfs the Marangoni propulsion: measured on the Ma & Bothe (2011) drop, the σ0 κ n part
/// alone summed to 0.31 π|σ_T|GR and swung the drop velocity by ±50 % (docs/validation.md). The
/// correction restores the identity for the interface as a whole (not per drop) and leaves the
/// local force distribution otherwise as it was.
///
/// With `Config::csf_balance_normal` it is a traction along the normals,
/// Δf_i = −δ_i V_i n̂_i n̂_iᵀ N⁻¹ F with N = Σ_k δ_k V_k n̂_k n̂_kᵀ, so that Σ Δf_i = −F exactly.
/// The net force being removed comes from the normal part (curvature errors), and a normal
/// correction adds no tangential traction. A uniform traction −F δ_i V_i / Σ δ_k V_k (the
/// fallback where N is singular, as on flat layers, and the `uniform` option) has a tangential
/// part, (F·t̂) t̂, of the same angular mode as a Marangoni stress on a drop, and it drives the drop
/// like one. Measured on a 2D drop of viscosity ratio 3 (10 dx, with the gauge): the cos mode of
/// the tangential surface force grew from 1.01 to 1.13 of π|σ_T|GR over 8 R²/ν, and the drop from
/// 1.02 to 1.10 U_2D between 4 and 8 R²/ν. With the normal traction the mode stays at 0.99 and the drop at
/// 0.94–0.97.
pub fn balance_closed_interface<const D: usize>(ctx: &Ctx<D>, a_surface: &mut [VecD<D>]) -> Option<VecD<D>> {
    let p = ctx.p;
    let carries = |i: usize| p.kind[i] == Kind::Fluid && a_surface[i] != VecD::<D>::zeros();
    let touches_wall = (0..p.len()).into_par_iter().with_min_len(MIN_ROWS).any(|i| carries(i) && ctx.nbrs.neighbors(i).iter().any(|&j| p.kind[j as usize] == Kind::Wall));
    if touches_wall {
        return None;
    }
    // F, Σ δV and (for the normal traction) N = Σ δV n̂n̂ᵀ in one pass over the band
    let normal = ctx.cfg.csf_balance_normal;
    let (f, w, nn) = ordered_sum(
        p.len(),
        (VecD::<D>::zeros(), 0.0, MatD::<D>::zeros()),
        |i| {
            let n = p.normal[i];
            let d = n.norm();
            if !carries(i) {
                return (VecD::<D>::zeros(), 0.0, MatD::<D>::zeros());
            }
            let vol = volume(ctx, i);
            let nn = if normal && d > 0.0 { n * n.transpose() * (vol / d) } else { MatD::<D>::zeros() };
            (a_surface[i] * p.mass[i], d * vol, nn)
        },
        |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2),
    );
    if w <= 0.0 {
        return Some(VecD::<D>::zeros());
    }
    if normal {
        // a flat band's normals are all parallel: N is (near-)singular and cannot take a
        // tangential net force along them
        if let Some(g) = nn.try_inverse().filter(|m| m.norm() * w < 20.0).map(|m| m * f) {
            a_surface.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ai)| {
                if p.kind[i] == Kind::Fluid && *ai != VecD::<D>::zeros() {
                    let n = p.normal[i];
                    let d = n.norm();
                    if d > 0.0 {
                        *ai -= n * (n.dot(&g) / (d * p.rho[i]));
                    }
                }
            });
            return Some(f);
        }
    }
    let shift = f / w;
    a_surface.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, ai)| {
        if p.kind[i] == Kind::Fluid && *ai != VecD::<D>::zeros() {
            *ai -= shift * (p.normal[i].norm() / p.rho[i]);
        }
    });
    Some(f)
}
