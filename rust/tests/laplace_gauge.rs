//! The Laplace-pressure gauge: on a disordered drop whose pressure carries exactly the jump
//! σκ of a uniform curvature, the pressure and capillary forces cancel to round-off with the
//! gauge, and only to the kernel-moment error without it.
use crate::common::interface_fields;
use marangoni::config::{Config, EnergyTerms, FluidProps, Interface};
use marangoni::eos::Tait;
use marangoni::neighbors::{Domain, NeighborList};
use marangoni::particles::{Kind, Particles};
use marangoni::physics::multiphase::acceleration_hu_adams;
use marangoni::physics::surface_tension::{laplace_gauge, surface_acceleration};
use marangoni::physics::Ctx;
use marangoni::kernel::CubicSpline;
use marangoni::{Real, VecD};

const N: usize = 24;
const KAPPA: Real = 0.2;
const SIGMA: Real = 0.7;
const P_B: Real = 0.3;

fn fluid(name: &str, rho0: Real) -> FluidProps {
    FluidProps { name: name.into(), rho0, c0: 10.0, gamma: 1.0, mu: 0.0, p_background: 0.0, thermal: None }
}

/// A periodic N×N jittered lattice (dx = 1), fluid 1 inside r < 5 (colour 1), fluid 0 outside,
/// with the colour gradient computed and κ = KAPPA on every band particle.
fn drop(ratio: Real) -> (Particles<2>, Config<2>, Domain<2>, NeighborList) {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(N as Real, N as Real), [true, true]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid("out", 1.0), fluid("drop", ratio)]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: SIGMA, dsigma_dt: 0.0, t_ref: 0.0 }];
    let mut p = Particles::<2>::with_len(N * N);
    let c = VecD::<2>::new(N as Real / 2.0, N as Real / 2.0);
    let mut seed: u64 = 12345;
    let mut jitter = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) as Real / (1u64 << 31) as Real - 0.5) * 0.3
    };
    for i in 0..N {
        for j in 0..N {
            let k = i * N + j;
            p.x[k] = VecD::<2>::new(i as Real + 0.5 + jitter(), j as Real + 0.5 + jitter());
            let inside = (p.x[k] - c).norm() < 5.0;
            p.phase[k] = inside as u32;
            p.rho[k] = if inside { ratio } else { 1.0 };
            p.mass[k] = p.rho[k] * (1.0 + 0.05 * jitter());
            p.h[k] = 1.3;
            p.kind[k] = Kind::Fluid;
        }
    }
    let (nl, _) = interface_fields(&mut p, &cfg, &domain);
    for k in 0..p.len() {
        if p.normal[k].norm() > cfg.csf_threshold / p.h[k] {
            p.curvature[k] = KAPPA;
        }
        // the pressure a balanced drop would hold: the Laplace jump on the drop's side
        p.p[k] = P_B + if p.phase[k] == 1 { SIGMA * KAPPA } else { 0.0 };
    }
    (p, cfg, domain, nl)
}

/// Pressure + capillary acceleration, with or without the gauge, minus that of the uniform
/// pressure P_B alone: the part of the Laplace jump the discrete forces leave unbalanced.
fn unbalanced(ratio: Real, gauged: bool) -> (Real, Real, Vec<Real>) {
    let (mut p, cfg, domain, nl) = drop(ratio);
    let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
    let it = cfg.interfaces[0];
    let n = p.len();
    let (mut a, mut a_s, mut mg, mut a_ref) = (vec![VecD::<2>::zeros(); n], vec![VecD::<2>::zeros(); n], vec![VecD::<2>::zeros(); n], vec![VecD::<2>::zeros(); n]);
    let (gauge, g) = {
        let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
        let (gauge, g) = if gauged { laplace_gauge(&ctx, &it, cfg.csf_threshold) } else { (Vec::new(), 0.0) };
        acceleration_hu_adams::<CubicSpline, 2, false>(&ctx, &gauge, EnergyTerms::default(), &mut a, &mut vec![0.0; n]);
        surface_acceleration(&ctx, &it, cfg.csf_threshold, false, g, &mut a_s, &mut mg);
        (gauge, g)
    };
    for k in 0..n {
        p.p[k] = P_B;
    }
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    acceleration_hu_adams::<CubicSpline, 2, false>(&ctx, &[], EnergyTerms::default(), &mut a_ref, &mut vec![0.0; n]);
    let worst = (0..n).map(|k| (a[k] + a_s[k] - a_ref[k]).norm()).fold(0.0, Real::max);
    (worst, g, gauge)
}

#[test]
fn the_gauge_is_the_mean_laplace_pressure_on_the_minority_phase() {
    let (_, g, gauge) = unbalanced(1.0, true);
    assert!((g - SIGMA * KAPPA).abs() < 1e-12, "g = {g}, expected sigma kappa = {}", SIGMA * KAPPA);
    assert_eq!(gauge.len(), 2);
    assert_eq!(gauge[0], 0.0, "the ambient keeps its pressure level");
    assert!((gauge[1] - g).abs() < 1e-12, "the drop's pressure is offset by g");
}

#[test]
fn with_the_gauge_a_uniform_curvature_balances_its_laplace_jump_exactly() {
    for ratio in [1.0, 10.0] {
        let (with, _, _) = unbalanced(ratio, true);
        let (without, _, _) = unbalanced(ratio, false);
        let scale = SIGMA * KAPPA; // the jump per unit length and density, the force scale
        assert!(with < 1e-12 * scale, "ratio {ratio}: gauge leaves {with:e}");
        // without it the pressure operator and the colour gradient disagree on the jittered
        // arrangement, by the kernel-moment error of SPH
        assert!(without > 1e-3 * scale, "ratio {ratio}: no gauge leaves only {without:e}, the set-up tests nothing");
    }
}
