//! Contact angle at wetting walls.
//!
//! Adhesion model (the default): the CSF wall-adhesion condition of Brackbill, Kothe & Zemach
//! (1992, J. Comput. Phys. 100, 335, §2.3). At the wall the interface normal is
//! n̂ = −n̂_f cos θ + t̂ sin θ, with n̂_f the wall normal pointing into the fluid, t̂ the wall
//! tangent pointing from the contact line into the colour-1 fluid, and θ measured through that
//! fluid. It is the direction (a) of the dummy wall particles' normals, which then enter the
//! curvature sum of the fluid beside them as Brackbill's boundary value does in the cells next
//! to the wall, and (b) blended, of the fluid interface particles within a kernel support of
//! the wall ([`contact_angle_normals`]). The walls' colour is the interface continued into the
//! wall at θ ([`ghost_wall_colour`]), so the fluid's colour gradient beside the wall runs over
//! the whole support, and the wall particles' CSF force goes to the fluid
//! ([`wall_force_to_fluid`]).
//!
//! Continuation model (experimental): the walls' colour and normals both from the continued
//! interface, nothing handed out.
//!
//! Contact-line force model (Huber et al. 2016): the fluid's one-sided normals and the
//! unbalanced Young force added explicitly ([`contact_line_acceleration`]).
use super::surface_tension::reliable_normal;
use super::{Ctx, MIN_ROWS};
use crate::dim::{Dim, DimOps};
use crate::config::Interface;
use crate::kernel::Kernel;
use crate::particles::{Kind, WallThermal};
use crate::neighbors::CellList;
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

/// Quadratic moving-least-squares value at `x` of the fluid field `c` (fluid particles within
/// the kernel support of `x` at smoothing length `h`, weights V_f W): a and g of the fit
/// c ≈ a + g·d + ½ dᵀH d, d = x_f − x. Exact for a quadratic field on any arrangement. A
/// linear fit, like a Shepard average, returns the field smoothed over the support
/// (a = c + ½ c″⟨d²⟩), the same second order as the one-sided error it is meant to remove.
/// Falls back to the linear fit, then to the Shepard average, where the matrix is
/// near-singular; None without fluid in reach.
fn fluid_fit_at<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, cells: &CellList<D>, x: &VecD<D>, h: Real, c: &[Real]) -> Option<(Real, VecD<D>)>
where
    Dim<D>: DimOps,
{
    // 1 + D + D(D + 1)/2 unknowns: 6 in 2D, 10 in 3D.
    if D == 2 {
        quadratic_fit::<K, D, 6>(ctx, cells, x, h, c)
    } else {
        quadratic_fit::<K, D, 10>(ctx, cells, x, h, c)
    }
}

/// [`fluid_fit_at`] with N = 1 + D + D(D + 1)/2 unknowns.
fn quadratic_fit<K: Kernel<D>, const D: usize, const N: usize>(ctx: &Ctx<D>, cells: &CellList<D>, x: &VecD<D>, h: Real, c: &[Real]) -> Option<(Real, VecD<D>)>
where
    Dim<D>: DimOps,
{
    debug_assert_eq!(N, 1 + D + D * (D + 1) / 2);
    let p = ctx.p;
    let support2 = (K::SUPPORT * h) * (K::SUPPORT * h);
    let (mut a, mut b, mut s0) = (nalgebra::SMatrix::<Real, N, N>::zeros(), nalgebra::SVector::<Real, N>::zeros(), 0.0);
    // Basis in d/h: 1, d_k, then d_k d_l (k <= l).
    let basis = |d: &VecD<D>| {
        let mut q = nalgebra::SVector::<Real, N>::zeros();
        q[0] = 1.0;
        let mut m = 1 + D;
        for k in 0..D {
            q[1 + k] = d[k];
            for l in k..D {
                q[m] = d[k] * d[l];
                m += 1;
            }
        }
        q
    };
    let found = cells.for_each_near(x, |f| {
        if p.kind[f] != Kind::Fluid {
            return;
        }
        let d = ctx.domain.min_image(p.x[f] - x);
        let r2 = d.norm_squared();
        if r2 >= support2 {
            return;
        }
        let w = p.mass[f] / p.rho[f] * K::w(r2.sqrt(), h);
        let q = basis(&(d / h));
        a += (q * w) * q.transpose();
        b += q * (w * c[f]);
        s0 += w;
    });
    if !found || s0 <= 0.0 {
        return None;
    }
    // The first n unknowns; the rest pinned to 0.
    let solve = |n: usize| {
        let (mut m, mut rhs) = (a, b);
        for k in n..N {
            m.fill_row(k, 0.0);
            m.fill_column(k, 0.0);
            m[(k, k)] = s0;
            rhs[k] = 0.0;
        }
        let inv = m.try_inverse()?;
        (inv.abs().max() * s0 < 1e4).then(|| inv * rhs)
    };
    Some(match solve(N).or_else(|| solve(1 + D)) {
        Some(z) => (z[0], VecD::<D>::from_fn(|k, _| z[1 + k] / h)),
        None => (b[0] / s0, VecD::<D>::zeros()),
    })
}

/// The smoothed colour and the normal of the wetting wall particles as the continuation of
/// the fluid's interface into the wall at the contact angle: the geometric wetting condition
/// of Ding & Spelt (2007, Phys. Rev. E 75, 046708), written for dummy particles. A wall
/// particle at depth d below the wall surface takes the fluid's colour at the point where the
/// line through it at angle θ (the iso-colour direction τ = n̂_f sin θ + t̂ cos θ of an
/// interface meeting the wall at θ) comes out at height d above the surface:
/// x* = x_w + 2d n̂_f + 2d cot θ t̂, with t̂ the wall tangent along which the colour rises. The
/// value at x* is a quadratic least-squares fit (`fluid_fit_at`); the normal, written to
/// `normal`, is the gradient of the continued colour, Jᵀ∇c(x*) with
/// J = I − 2 n̂_f n̂_fᵀ − 2 cot θ t̂ n̂_fᵀ. So:
///
/// - a straight interface at θ continues straight and keeps its normal;
/// - a curved one at θ continues with its curvature (the map turns τ into −τ, keeping the
///   curvature at the contact point); with these normals on the walls (the continuation
///   model) the fluid beside the wall feels σ/R as the rest of the interface does, and the
///   wall particles' own force, that of the continuation, belongs to no fluid;
/// - an interface at θ_a ≠ θ meets its continuation (at cot θ_g = 2 cot θ − cot θ_a) at a
///   kink centred on the wall surface, and the fluid side of the kink carries the unbalanced
///   Young force: with the continuation model, measured on a vertical interface at a 60° /
///   45° wall, 1.14 / 1.02 of σ (cos θ − cos θ_a) (`tests/test_wetting.py`).
///
/// The adhesion model uses the colour only: its wall normals stay the contact-angle direction.
///
/// Why: with the wall left out of the fluid's colour gradient, the one-sided sum of the first
/// fluid rows carries a second-order error (the stencil's odd moment times the colour's
/// curvature across the band) that tilted their normals by 5–13° at 90°. Against the wall
/// normals those tilts gave the wall particles opposite forces on the two sides of the line,
/// and handed to the fluid they drove a steady vortex pair at every contact line: 4.6× the
/// corner flow with the continued colour, at 90° on a cap at rest (docs/validation.md,
/// thirtieth and thirty-first stops).
///
/// Depth: from the top layer of the same wall, plus half a spacing. θ is clamped to
/// [15°, 165°] for the map (cot θ ≤ 3.7). Wall particles away from the interface, without
/// fluid in reach, or whose mapped point leaves the domain keep their Shepard colour and get
/// no normal. `scratch` is reused.
pub fn ghost_wall_colour<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, cells: &CellList<D>, colour: &mut [Real], normal: &mut [VecD<D>], scratch: &mut Vec<Real>)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    scratch.clear();
    scratch.extend_from_slice(colour);
    let c: &[Real] = scratch;
    colour.par_iter_mut().zip(normal.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(w, (cw, nw))| {
        *nw = VecD::<D>::zeros();
        let Some(m) = mapped_point::<K, D>(ctx, cells, w, c) else { return };
        let fit = if m.cot == 0.0 { Some(m.mirror_fit) } else { fluid_fit_at::<K, D>(ctx, cells, &m.x, p.h[w], c) };
        let Some((value, g)) = fit else { return };
        *cw = value.clamp(0.0, 1.0);
        // The gradient of the continued colour c(x*(x_w)): Jᵀ∇c(x*) with
        // J = I − 2 n̂_f n̂_fᵀ − 2 cot θ t̂ n̂_fᵀ. A straight interface at θ keeps its normal; at
        // 90° the normal is mirrored, so a curved interface continues with its curvature.
        let nf = p.wall_normal[w];
        *nw = g - nf * (2.0 * (nf.dot(&g) + m.cot * m.t.dot(&g)));
    });
}

/// Where a wetting wall particle's colour is read ([`ghost_wall_colour`]).
struct Mapped<const D: usize> {
    /// x* = x_w + 2d n̂_f + 2d cot θ t̂.
    x: VecD<D>,
    /// cot θ (0 where t̂ is undefined).
    cot: Real,
    /// t̂ (zero where the colour does not change along the wall).
    t: VecD<D>,
    /// The fit (value, gradient) at the mirror point x_w + 2d n̂_f, which is x* where cot = 0.
    mirror_fit: (Real, VecD<D>),
}

/// x* of wetting wall particle `w` for the fluid field `c` (None: not a wetting wall, no
/// fluid in reach, one uniform colour over its neighbours or around the mirror point, or x*
/// outside the domain). The depth d is that of the particle under the top layer of its wall,
/// plus half a spacing; t̂ the tangential part of the colour's gradient at the mirror point
/// x_w + 2d n̂_f. θ is clamped to [15°, 165°] (cot θ ≤ 3.7).
fn mapped_point<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, cells: &CellList<D>, w: usize, c: &[Real]) -> Option<Mapped<D>>
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    if !(p.kind[w] == Kind::Wall && p.contact_angle0[w].is_finite()) {
        return None;
    }
    let (xw, hw, nf) = (p.x[w], p.h[w], p.wall_normal[w]);
    if nf.norm_squared() == 0.0 {
        return None;
    }
    let support2 = (K::SUPPORT * hw) * (K::SUPPORT * hw);
    // Away from the interface (one uniform colour over the fluid of the whole neighbour
    // list, which reaches a skin beyond the support) the wall keeps its Shepard colour. The
    // depth is the wall's own geometry, since dummy particles do not move (one taken from the
    // nearest fluid particle made the contact lines wander).
    let (mut reach, mut top, mut first, mut mixed) = (false, 0.0 as Real, Real::NAN, false);
    for &f in ctx.nbrs.neighbors(w) {
        let f = f as usize;
        let d = ctx.domain.min_image(p.x[f] - xw);
        if p.kind[f] == Kind::Fluid {
            if first.is_nan() {
                first = c[f];
            }
            mixed |= c[f] != first || (c[f] > 0.0 && c[f] < 1.0);
            reach |= d.norm_squared() < support2;
        } else if p.kind[f] == Kind::Wall && p.wall_normal[f].dot(&nf) > 0.99 && d.norm_squared() < support2 {
            top = top.max(d.dot(&nf));
        }
    }
    if !reach || !mixed {
        return None;
    }
    let spacing = (p.mass[w] / p.rho[w]).powf(1.0 / D as Real);
    let depth = top + 0.5 * spacing;
    let mirror = xw + nf * (2.0 * depth);
    // t̂ from the tangential part of the colour's gradient fitted at the mirror point. Tried:
    // a direction from the wall particle's own one-sided sum, which saves this fit, changed
    // the corner flow of a cap at rest by 16 % at 60° and 112° with adhesion and doubled it
    // at 60° with continuation.
    let (c_m, g_m) = fluid_fit_at::<K, D>(ctx, cells, &mirror, hw, c)?;
    if g_m.norm() < 1e-3 / hw && (c_m <= 1e-6 || c_m >= 1.0 - 1e-6) {
        return None;
    }
    let t = g_m - nf * nf.dot(&g_m);
    let tn = t.norm();
    let theta = wall_angle(ctx, w);
    if tn <= 1e-3 / hw || (theta - 0.5 * std::f64::consts::PI as Real).abs() <= 1e-6 {
        return Some(Mapped { x: mirror, cot: 0.0, t: VecD::<D>::zeros(), mirror_fit: (c_m, g_m) });
    }
    let min_sin = (15.0 as Real).to_radians().sin();
    let cot = theta.cos() / theta.sin().max(min_sin);
    let t = t / tn;
    let x = mirror + t * (2.0 * depth * cot);
    ctx.domain.contains(&x).then_some(Mapped { x, cot, t, mirror_fit: (c_m, g_m) })
}

/// Colour-gradient vectors with the contact-angle condition applied, written to `out`.
///
/// - Wetting wall particle w (finite `contact_angle0`): its own colour gradient is a one-sided
///   estimate, so (adhesion model) the direction comes from the condition with t̂ taken from
///   the Shepard average s_w of the fluid's colour gradients around it, and the magnitude
///   |s_w|; no interface within reach leaves it zero.
/// - Fluid particle i carrying a normal (|n_i| > ξ) with wetting walls in reach: direction
///   normalise((1 − b) n̂_i + b n̂_θ) with b = min(1, 2 β_i) · `blend`, β_i = Σ_w V_w W_iw /
///   Σ_j V_j W_ij the wall share of its support (≈ ½ on the wall surface, 0 one support away),
///   n̂_θ from the kernel-averaged wall normal and angle; the magnitude |n_i| (the δ of the
///   force) is kept.
/// - Everything else is copied.
///
/// With `walls` false the wall particles get no normal at all (the contact-line force model,
/// whose curvature is the fluid's own); with `wall_normals` they take those (the normals of the
/// continued colour of [`ghost_wall_colour`], the continuation model).
pub fn contact_angle_normals<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, normal: &[VecD<D>], threshold: Real, blend: Real, walls: bool, wall_normals: Option<&[VecD<D>]>, out: &mut [VecD<D>])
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
        if let (true, Some(w)) = (wetting(i) && walls, wall_normals) {
            *oi = w[i];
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
/// settles 0.2–0.8° closer to θ_eq. What stays: the wall normals are the contact-angle
/// direction while the interface beside them curves, so the wall particles carry part of the
/// Laplace force of a cap at rest, and handed out it drives a vortex pair in each corner
/// (case B's fluids at rest, R/dx = 10: rms 11–36 mm/s within 3 dx of the line at 60–112°,
/// 4–10 mm/s along the rest of the interface; the continuation model, which hands nothing
/// out, 4–21 mm/s at the line; docs/validation.md).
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
