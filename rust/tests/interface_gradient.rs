//! The interface's tangential temperature gradient
//! ([`marangoni::physics::surface_tension::interface_tangential_gradient`]): on a band whose
//! tangential gradient varies across one side of the interface, the gradient taken at the
//! interface point gives the interface's value to every band particle, in 2D and 3D; across a
//! tilted interface the fit reproduces a quadratic temperature with no normal curvature exactly.
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::dim::{Dim, DimOps};
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::{CellList, Domain, NeighborList};
use marangoni::particles::{Kind, Particles};
use marangoni::physics::surface_tension::{colour_gradient, interface_tangential_gradient, resmooth_colour, smoothed_colour};
use marangoni::physics::Ctx;
use marangoni::eos::Tait;
use marangoni::{Real, VecD};
use std::f64::consts::PI;

fn fluid(name: &str) -> FluidProps {
    FluidProps { name: name.into(), rho0: 1.0, c0: 10.0, gamma: 7.0, mu: 1.0, p_background: 0.0, thermal: None }
}

/// A lattice of `counts[d]` particles along each axis (dx = 1, h = 1.3, unit mass and density),
/// the particles' phase and temperature left to the caller.
fn lattice<const D: usize>(counts: [usize; D]) -> Particles<D>
where
    Dim<D>: DimOps,
{
    let mut p = Particles::<D>::with_len(counts.iter().product());
    for i in 0..p.len() {
        let mut rest = i;
        for d in 0..D {
            p.x[i][d] = (rest % counts[d]) as Real + 0.5;
            rest /= counts[d];
        }
        p.h[i] = 1.3;
        p.kind[i] = Kind::Fluid;
        p.mass[i] = 1.0;
        p.rho[i] = 1.0;
    }
    p
}

/// The colour (with `passes` further sweeps), normal and two-sided temperature gradient of the
/// two-fluid particles `p` (stored on them), the normals then turned to `direction` if given
/// (keeping |n|); returns the config, the two-sided gradient and interface_tangential_gradient's.
fn interface_gradients<const D: usize>(domain: &Domain<D>, p: &mut Particles<D>, passes: usize, direction: Option<VecD<D>>) -> (Config<D>, Vec<VecD<D>>, Vec<VecD<D>>)
where
    Dim<D>: DimOps,
{
    let count = p.len();
    let mut cfg = Config::new(domain.clone(), vec![fluid("a"), fluid("b")]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: -0.2, t_ref: 0.0 }];
    cfg.colour_passes = passes;
    let mut cells = CellList::new();
    cells.build(domain, &p.x, 2.6).unwrap();
    let mut nl = NeighborList::new();
    nl.build(&cells, domain, &p.x, |_, _| 2.6);
    let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
    let mut colour = vec![0.0; count];
    smoothed_colour::<CubicSpline, D>(&Ctx { p, nbrs: &nl, domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, &cfg.interfaces[0], &mut colour);
    let mut scratch = vec![0.0; count];
    resmooth_colour::<CubicSpline, D>(&Ctx { p, nbrs: &nl, domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, passes, &mut colour, &mut scratch);
    p.colour = colour;
    let mut normal = vec![VecD::<D>::zeros(); count];
    let mut gt = vec![VecD::<D>::zeros(); count];
    colour_gradient::<CubicSpline, D>(&Ctx { p, nbrs: &nl, domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, &p.colour.clone(), &mut normal, Some(&mut gt), false);
    p.normal = match direction {
        Some(m) => normal.iter().map(|v| m * v.norm()).collect(),
        None => normal,
    };
    let mut out = vec![VecD::<D>::zeros(); count];
    let ctx = Ctx { p, nbrs: &nl, domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    interface_tangential_gradient::<CubicSpline, D>(&ctx, &cfg.interfaces[0], cfg.csf_threshold, &gt, &mut out);
    (cfg, gt, out)
}

/// The bias of the δ-weighted ∂T/∂x over the band particles of `phase`,
/// Σ δ (∂T/∂x − g) g / Σ δ g², g the interfaces' value (the Marangoni traction's error relative
/// to the sharp interface's). A periodic lattice of n along x (and y in 3D) and `nz` along the
/// last axis (dx = 1, h = 1.3); fluid b in nz/4 ≤ z < 3nz/4, T = sin(kx)(1 + α s) with s the
/// depth into fluid b, k = 2π/n: the interfaces' tangential gradient is k cos(kx), fluid b's
/// off them k cos(kx)(1 + α s). `carried` applies interface_tangential_gradient to the
/// two-sided gradient of colour_gradient; `passes` further Shepard sweeps of the colour
/// (Config::colour_passes) widen the band.
fn band_error<const D: usize>(n: usize, nz: usize, alpha: Real, carried: bool, phase: u32, passes: usize) -> Real
where
    Dim<D>: DimOps,
{
    let mut hi = VecD::<D>::from_element(n as Real);
    hi[D - 1] = nz as Real;
    let domain = Domain::new(VecD::<D>::zeros(), hi, [true; D]).unwrap();
    let count = n.pow(D as u32 - 1) * nz;
    let mut counts = [n; D];
    counts[D - 1] = nz;
    let mut p = lattice(counts);
    let k = 2.0 * PI / n as Real;
    let (z0, z1) = (nz as Real / 4.0, 3.0 * nz as Real / 4.0);
    for i in 0..count {
        let z = p.x[i][D - 1];
        let inside = (z0..z1).contains(&z);
        p.phase[i] = inside as u32;
        let s = if inside { (z - z0).min(z1 - z) } else { 0.0 };
        p.temperature[i] = (k * p.x[i][0]).sin() * (1.0 + alpha * s);
    }
    let (cfg, mut gt, out) = interface_gradients(&domain, &mut p, passes, None);
    if carried {
        // the normal part is left as it was
        for i in 0..count {
            assert!((out[i][D - 1] - gt[i][D - 1]).abs() < 1e-12);
        }
        gt = out;
    }
    let (mut err, mut norm) = (0.0, 0.0);
    for i in 0..count {
        let delta = p.normal[i].norm();
        if p.phase[i] != phase || delta <= cfg.csf_threshold / p.h[i] {
            continue;
        }
        let g = k * (k * p.x[i][0]).cos();
        err += delta * (gt[i][0] - g) * g;
        norm += delta * g * g;
    }
    err / norm
}

#[test]
fn the_band_takes_the_interface_tangential_gradient() {
    for (dim, passes) in [(2, 0), (3, 0), (2, 2)] {
        let run = |alpha: Real, carried: bool, phase: u32| match dim {
            2 => band_error::<2>(48, 48, alpha, carried, phase, passes),
            _ => band_error::<3>(24, 16, alpha, carried, phase, passes),
        };
        let (before, after, after_a, floor) = (run(0.1, false, 1), run(0.1, true, 1), run(0.1, true, 0), run(0.0, true, 1));
        eprintln!("{dim}D, {passes} colour passes, fluid b's band: bias {before:.4} with each particle's own gradient, {after:.4} at the interface; fluid a's {after_a:.4}; alpha = 0: {floor:.4}");
        // each particle's own gradient: fluid b's band sees its side's growth, α times its
        // depth (0.5 to 3.5 spacings, more with further colour sweeps), weighted toward the
        // interface by δ
        assert!(before > 0.05, "{dim}D: {before}");
        // at the interface: what is left is the distance estimate's error (0.54 for 0.5, 1.65
        // for 1.5 spacings) times α, and the sine's own error (k h = 0.17 / 0.34)
        assert!((after - floor).abs() < 0.15 * before, "{dim}D: after {after} (alpha = 0: {floor}) against before {before}");
        assert!(floor.abs() < 0.02 && (after_a - floor).abs() < 0.002, "{dim}D: {after_a} {floor}");
    }
}

/// The band of a flat interface tilted against the lattice, in a box of n per side (dx = 1,
/// h = 1.3), fluid b on the side m·x > c of the plane through the box's centre, with
/// T = g₁ τ₁ + g₂ τ₂ + 0.3 s + ½β τ₁² + γ s², s = m·x − c, τ_k = t_k·(x − centre) and t_k the
/// tangents: the tangential gradient is (g₁ + β τ₁) t₁ + g₂ t₂ at every s, and ∂_n²T = 2γ.
/// The particles' normals are set to m (keeping |n|), so that the fit alone is tested. Returns,
/// over fluid b's band particles at least two supports from the box's walls, the share whose
/// tangential gradient is exact to 1e-9 and the largest error relative to |g|.
fn tilted_band<const D: usize>(n: usize, beta: Real, gamma: Real) -> (Real, Real)
where
    Dim<D>: DimOps,
{
    let domain = Domain::new(VecD::<D>::zeros(), VecD::<D>::from_element(n as Real), [false; D]).unwrap();
    let count = n.pow(D as u32);
    let mut m = VecD::<D>::zeros();
    let mut t1 = VecD::<D>::zeros();
    let mut t2 = VecD::<D>::zeros();
    // 20° from the last axis in the (x, z) plane, then 30° about z in 3D
    let (a, b) = (20.0_f64.to_radians(), 30.0_f64.to_radians());
    if D == 2 {
        m[0] = a.sin();
        m[1] = a.cos();
        t1[0] = a.cos();
        t1[1] = -a.sin();
    } else {
        m[0] = a.sin() * b.cos();
        m[1] = a.sin() * b.sin();
        m[2] = a.cos();
        t1[0] = a.cos() * b.cos();
        t1[1] = a.cos() * b.sin();
        t1[2] = -a.sin();
        t2[0] = -b.sin();
        t2[1] = b.cos();
    }
    let (g1, g2) = (1.0, if D == 3 { -0.6 } else { 0.0 });
    let centre = VecD::<D>::from_element(n as Real / 2.0);
    let c = m.dot(&centre);
    let mut p = lattice([n; D]);
    for i in 0..count {
        let s = m.dot(&p.x[i]) - c;
        p.phase[i] = (s > 0.0) as u32;
        let r = p.x[i] - centre;
        let tau = t1.dot(&r);
        p.temperature[i] = g1 * tau + g2 * t2.dot(&r) + 0.3 * s + 0.5 * beta * tau * tau + gamma * s * s;
    }
    let (cfg, _, out) = interface_gradients(&domain, &mut p, 0, Some(m));
    let (mut exact, mut total, mut worst) = (0usize, 0usize, 0.0 as Real);
    for i in 0..count {
        let inner = p.x[i].iter().all(|&v| v > 5.2 && v < n as Real - 5.2);
        if !inner || p.phase[i] != 1 || p.normal[i].norm() <= cfg.csf_threshold / p.h[i] {
            continue;
        }
        let want = t1 * (g1 + beta * t1.dot(&(p.x[i] - centre))) + t2 * g2;
        let err = (out[i] - m * m.dot(&out[i]) - want).norm() / (t1 * g1 + t2 * g2).norm();
        total += 1;
        exact += (err < 1e-9) as usize;
        worst = worst.max(err);
    }
    assert!(total > 0);
    (exact as Real / total as Real, worst)
}

#[test]
fn the_fit_is_exact_across_a_tilted_interface_for_a_quadratic_without_normal_curvature() {
    for dim in [2, 3] {
        let run = |beta: Real, gamma: Real| match dim {
            2 => tilted_band::<2>(40, beta, gamma),
            _ => tilted_band::<3>(22, beta, gamma),
        };
        let (share, worst) = run(0.2, 0.0);
        let (share_linear, worst_linear) = run(0.0, 0.0);
        let (_, worst_curved) = run(0.0, 0.5);
        eprintln!("{dim}D tilted: exact share {share:.3}, worst {worst:.2e}; linear {share_linear:.3}, {worst_linear:.2e}; with ∂_n²T = 1, worst {worst_curved:.2} |g|");
        // the neighbours near x_s are one-sided and, across a tilted lattice, not symmetric about
        // the normal; the fit's terms still reproduce such a T at every band particle. ∂_n²T is
        // not one of them (docs/physics.md, "Interface gradient"): it leaks in where the
        // neighbours are not symmetric, by the last figure printed
        assert!(share == 1.0 && worst < 1e-8, "{dim}D: share {share}, worst {worst}");
        assert!(share_linear == 1.0 && worst_linear < 1e-8, "{dim}D: share {share_linear}, worst {worst_linear}");
    }
}
