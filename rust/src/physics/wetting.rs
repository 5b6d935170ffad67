//! Contact angle at wetting walls: the CSF wall-adhesion condition (Brackbill, Kothe & Zemach
//! 1992, J. Comput. Phys. 100, 335, §2.3).
//!
//! At the wall the interface normal is n̂ = −n̂_f cos θ + t̂ sin θ, with n̂_f the wall normal
//! pointing into the fluid, t̂ the wall tangent pointing from the contact line into the colour-1
//! fluid, and θ measured through that fluid. It replaces the colour-gradient direction (a) on the
//! dummy wall particles, which then enter the curvature sum of the fluid beside them as
//! Brackbill's boundary value does in the cells next to the wall, and (b) blended, on the fluid
//! interface particles within a kernel support of the wall, so the force does not jump where the
//! correction stops.
use super::surface_tension::reliable_normal;
use super::{Ctx, MIN_ROWS};
use crate::dim::{Dim, DimOps};
use crate::config::Interface;
use crate::kernel::Kernel;
use crate::particles::{Kind, WallThermal};
use crate::{Real, VecD};
use rayon::prelude::*;

/// θ of wall particle `w` from its law, at the wall surface temperature (the held value of a
/// fixed wall, the fluid-side value otherwise), clamped to [0, π].
#[inline]
fn wall_angle<const D: usize>(ctx: &Ctx<D>, w: usize) -> Real {
    let p = ctx.p;
    let t = if p.wall_thermal[w] == WallThermal::Fixed { p.wall_temperature[w] } else { p.temperature[w] };
    let t = if ctx.cfg.energy && t.is_finite() { t } else { 0.0 };
    (p.contact_angle0[w] + p.contact_angle_dt[w] * t).clamp(0.0, std::f64::consts::PI as Real)
}

/// The wall-adhesion direction for an interface direction `n` near a wall with inward normal
/// `nf` and angle `theta`; `None` where `n` has no tangential part to orient t̂ (a film parallel
/// to the wall, where the condition says nothing about which way the contact line lies).
#[inline]
fn adhesion_direction<const D: usize>(n: &VecD<D>, nf: &VecD<D>, theta: Real) -> Option<VecD<D>> {
    let t = n - nf * nf.dot(n);
    let tn = t.norm();
    (tn > 1e-6 * n.norm()).then(|| -nf * theta.cos() + t * (theta.sin() / tn))
}

/// Kernel averages over the wetting wall particles in reach of fluid particle `i`:
/// (wall share Σ_w V_w W_iw, the whole support's Σ_j V_j W_ij (self included), unit wall
/// normal, mean contact angle), or None with no wetting wall in reach.
fn wall_average<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, i: usize) -> Option<(Real, Real, VecD<D>, Real)>
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let (xi, hi) = (p.x[i], p.h[i]);
    let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
    let (mut wall_w, mut all_w, mut nf, mut theta) = (0.0, p.mass[i] / p.rho[i] * K::w(0.0, hi), VecD::<D>::zeros(), 0.0);
    for &j in ctx.nbrs.neighbors(i) {
        let j = j as usize;
        let r2 = ctx.domain.min_image(xi - p.x[j]).norm_squared();
        if r2 >= support2 {
            continue;
        }
        let w = p.mass[j] / p.rho[j] * K::w(r2.sqrt(), hi);
        all_w += w;
        if p.kind[j] == Kind::Wall && p.contact_angle0[j].is_finite() {
            wall_w += w;
            nf += p.wall_normal[j] * w;
            theta += wall_angle(ctx, j) * w;
        }
    }
    (wall_w > 0.0 && nf.norm() > 0.0).then(|| (wall_w, all_w, nf.normalize(), theta / wall_w))
}

/// Colour-gradient vectors with the contact-angle condition applied, written to `out`.
///
/// - Wetting wall particle w (finite `contact_angle0`): its own colour gradient is a one-sided
///   estimate, so the direction comes from the condition with t̂ taken from the Shepard average
///   s_w of the fluid's colour gradients around it, and the magnitude |s_w|; no interface
///   within reach leaves it zero.
/// - Fluid particle i carrying a normal (|n_i| > ξ) with wetting walls in reach: direction
///   normalise((1 − b) n̂_i + b n̂_θ) with b = min(1, 2 β_i) · `blend`, β_i = Σ_w V_w W_iw /
///   Σ_j V_j W_ij the wall share of its support (≈ ½ on the wall surface, 0 one support away),
///   n̂_θ from the kernel-averaged wall normal and angle; the magnitude |n_i| (the δ of the
///   force) is kept.
/// - Everything else is copied.
///
/// With `walls` false the wall particles get no normal at all (the contact-line force model,
/// whose curvature is the fluid's own).
pub fn contact_angle_normals<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, blend: Real, walls: bool, out: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let wetting = |j: usize| p.kind[j] == Kind::Wall && p.contact_angle0[j].is_finite();
    out.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, oi)| {
        let ni = normal[i];
        *oi = ni;
        let (xi, hi) = (p.x[i], p.h[i]);
        let support2 = (K::SUPPORT * hi) * (K::SUPPORT * hi);
        if wetting(i) && !walls {
            *oi = VecD::<D>::zeros();
            return;
        }
        if wetting(i) {
            let (mut s, mut wsum) = (VecD::<D>::zeros(), 0.0);
            for &j in ctx.nbrs.neighbors(i) {
                let j = j as usize;
                if p.kind[j] != Kind::Fluid {
                    continue;
                }
                let r2 = ctx.domain.min_image(xi - p.x[j]).norm_squared();
                if r2 >= support2 {
                    continue;
                }
                let w = p.mass[j] / p.rho[j] * K::w(r2.sqrt(), hi);
                s += normal[j] * w;
                wsum += w;
            }
            *oi = VecD::<D>::zeros();
            if wsum > 0.0 {
                let s = s / wsum;
                if let Some(m) = reliable_normal(&s, hi, threshold) {
                    if let Some(d) = adhesion_direction(&s, &p.wall_normal[i], wall_angle(ctx, i)) {
                        *oi = d * m;
                    }
                }
            }
            return;
        }
        if p.kind[i] != Kind::Fluid || blend <= 0.0 {
            return;
        }
        let Some(mag) = reliable_normal(&ni, hi, threshold) else { return };
        let Some((wall_w, all_w, nf, theta)) = wall_average::<K, D>(ctx, i) else { return };
        let b = (2.0 * wall_w / all_w).min(1.0) * blend;
        let nh = ni / mag;
        if let Some(d) = adhesion_direction(&nh, &nf, theta) {
            let m = nh * (1.0 - b) + d * b;
            if m.norm() > 0.0 {
                *oi = m.normalize() * mag;
            }
        }
    });
}

/// ∫_0^∞ φ(d) dd for the kernel at smoothing length h, φ(d) = the kernel's share beyond a plane
/// at distance d, i.e. ½ ∫ W |y| dV = 2 ∫ W r² dr (2D) or π ∫ W r³ dr (3D), by Simpson's rule.
pub fn half_space_moment<K: Kernel<D>, const D: usize>(h: Real) -> Real
where
    Dim<D>: DimOps,
{
    let n = 400;
    let rmax = K::SUPPORT * h;
    let f = |r: Real| K::w(r, h) * if D == 2 { 2.0 * r * r } else { std::f64::consts::PI as Real * r * r * r };
    let dr = rmax / n as Real;
    let mut s = f(0.0) + f(rmax);
    for k in 1..n {
        s += f(k as Real * dr) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * dr / 3.0
}

/// Contact-line force of Huber, Keller, Säckel, Hirschler, Kunz, Hassanizadeh & Nieken (2016,
/// J. Comput. Phys. 310, 459): f = σ (cos θ_eq − cos θ) ν̂ δ_CL, the unbalanced Young force,
/// added as an acceleration to `a`.
///
/// For a fluid interface particle with wetting walls in reach: θ from its colour-gradient
/// direction n̂ (cos θ = −n̂·n̂_f), ν̂ the wall tangent pointing out of the colour-1 fluid,
/// θ_eq and n̂_f kernel averages over the wall particles, and the line delta
/// δ_CL = |n| φ sin θ / C with φ = Σ_w V_w W_iw the wall share of the support and
/// C = [`half_space_moment`]: along an interface meeting the wall at θ, ∫ δ_CL dA = 1 per
/// contact point (per unit contact-line length in 3D), so the force totals σ (cos θ_eq − cos θ).
/// The acceleration is f / ρ̂ with ρ̂ as in the CSF force.
#[allow(clippy::too_many_arguments)]
pub fn contact_line_acceleration<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real, density_scaled: bool, a: &mut [VecD<D>], a_surface: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let phases = (it.a, it.b);
    let rho_mean = density_scaled.then(|| 0.5 * (ctx.cfg.fluids[it.a as usize].rho0 + ctx.cfg.fluids[it.b as usize].rho0));
    let thermal = ctx.cfg.energy;
    let c_phi = half_space_moment::<K, D>(1.0);
    a.par_iter_mut().zip(a_surface.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (ai, si))| {
        if p.kind[i] != Kind::Fluid || (p.phase[i] != phases.0 && p.phase[i] != phases.1) {
            return;
        }
        let (ni, hi) = (p.normal[i], p.h[i]);
        let Some(mag) = reliable_normal(&ni, hi, threshold) else { return };
        let Some((phi, _, nf, theta)) = wall_average::<K, D>(ctx, i) else { return };
        let nh = ni / mag;
        let t = nh - nf * nf.dot(&nh);
        let tn = t.norm();
        if tn <= 1e-6 {
            return;
        }
        // sin θ = |t|, ν̂ = −t̂.
        let cos_theta = -nh.dot(&nf);
        let delta_cl = mag * phi.min(1.0) * tn / (c_phi * hi);
        let sigma = if thermal { it.sigma_at(p.temperature[i]) } else { it.sigma };
        let rho = rho_mean.unwrap_or(p.rho[i]);
        let acc = t * (-(sigma * (theta.cos() - cos_theta) * delta_cl / (rho * tn)));
        *ai += acc;
        *si += acc;
    });
}

/// The CSF force of the wetting wall particles, handed to the fluid beside them.
///
/// Under the adhesion condition the normal turns from the interface's direction to the
/// contact-angle direction between the first fluid row and the wall particles, so part of the
/// curvature that this turn carries (the unbalanced Young force, σ (cos θ_eq − cos θ) per
/// contact point) sits on wall particles, which do not move. Measured on a sessile drop, the
/// fluid alone received 17–43 % of it and the contact line stopped 4–12° short of θ_eq. Each
/// wall particle's force F_w = σ κ_w n_w V_w is therefore spread over the interface band of
/// the fluid beside it with the weights δ_i V_i W_iw / Σ_f δ_f V_f W_fw (δ = |n| where the
/// normal is reliable, else 0), which keeps the total: a_i += δ_i Σ_w F_w W_iw / (S_w ρ̂).
/// The force belongs to the contact line, so the band takes it rather than every fluid
/// neighbour alike (until the thirtieth stop): the 120° sessile drop (R/dx = 10 and 20)
/// settles 0.2–0.8° closer to θ_eq. What stays: the wall particles inside and outside the
/// line carry opposite forces (−0.025 σ and +0.007 σ at 90°, where the total should be 0), and
/// handed out they drive a vortex pair in the corner (docs/paper-cases.md, case B).
/// `share` is a reused buffer (F_w / S_w per particle).
#[allow(clippy::too_many_arguments)]
pub fn wall_force_to_fluid<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, it: &Interface, threshold: Real, density_scaled: bool, share: &mut Vec<VecD<D>>, a: &mut [VecD<D>], a_surface: &mut [VecD<D>])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let rho_mean = 0.5 * (ctx.cfg.fluids[it.a as usize].rho0 + ctx.cfg.fluids[it.b as usize].rho0);
    let thermal = ctx.cfg.energy;
    let wetting = |j: usize| p.kind[j] == Kind::Wall && p.contact_angle0[j].is_finite();
    let band_delta = |f: usize| reliable_normal(&p.normal[f], p.h[f], threshold).unwrap_or(0.0);
    // Per wall particle: F_w / S_w (zero where the wall carries no normal).
    let wall_share = |w: usize| -> VecD<D> {
        let nw = p.normal[w];
        if !wetting(w) || reliable_normal(&nw, p.h[w], threshold).is_none() {
            return VecD::<D>::zeros();
        }
        let (xw, hw) = (p.x[w], p.h[w]);
        let support2 = (K::SUPPORT * hw) * (K::SUPPORT * hw);
        let mut s = 0.0;
        for &f in ctx.nbrs.neighbors(w) {
            let f = f as usize;
            if p.kind[f] != Kind::Fluid || (p.phase[f] != it.a && p.phase[f] != it.b) {
                continue;
            }
            let r2 = ctx.domain.min_image(xw - p.x[f]).norm_squared();
            if r2 < support2 {
                s += band_delta(f) * p.mass[f] / p.rho[f] * K::w(r2.sqrt(), hw);
            }
        }
        if s <= 0.0 {
            return VecD::<D>::zeros();
        }
        let sigma = if thermal { it.sigma_at(p.temperature[w]) } else { it.sigma };
        nw * (sigma * p.curvature[w] * p.mass[w] / p.rho[w] / s)
    };
    share.resize(p.len(), VecD::<D>::zeros());
    share.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(w, out)| *out = wall_share(w));
    let share: &[VecD<D>] = share;
    a.par_iter_mut().zip(a_surface.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (ai, si))| {
        if p.kind[i] != Kind::Fluid || (p.phase[i] != it.a && p.phase[i] != it.b) {
            return;
        }
        let xi = p.x[i];
        let di = band_delta(i);
        if di == 0.0 {
            return;
        }
        let mut acc = VecD::<D>::zeros();
        for &w in ctx.nbrs.neighbors(i) {
            let w = w as usize;
            if !wetting(w) || share[w] == VecD::<D>::zeros() {
                continue;
            }
            // The wall's own h fixed S_w, so its kernel weights the hand-out.
            let r = ctx.domain.min_image(xi - p.x[w]).norm();
            if r < K::SUPPORT * p.h[w] {
                acc += share[w] * K::w(r, p.h[w]);
            }
        }
        let rho = if density_scaled { rho_mean } else { p.rho[i] };
        let acc = acc * (di / rho);
        *ai += acc;
        *si += acc;
    });
}
