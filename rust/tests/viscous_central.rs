//! The central pair form of laminar viscosity: a rigid rotation feels no viscous force where μ
//! jumps (the Newtonian stress of a rigid motion is zero; the Laplacian form's ∇·(μ∇v) is
//! not), and the pair forces conserve linear and angular momentum.
use crate::common::{neighbours, periodic_lattice};
use marangoni::config::{Config, EnergyTerms, FluidProps};
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::physics::multiphase::acceleration_hu_adams;
use marangoni::physics::momentum::acceleration;
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

fn fluid(mu: Real) -> FluidProps {
    FluidProps { name: "f".into(), rho0: 1.0, c0: 10.0, gamma: 7.0, mu, p_background: 0.0, thermal: None }
}

/// Both formulations' accelerations (Hu & Adams, paper) of `p` with the given viscous form.
fn accelerations(p: &Particles<2>, domain: &Domain<2>, central: bool) -> [Vec<VecD<2>>; 2] {
    let mut cfg = Config::new(domain.clone(), vec![fluid(1.0), fluid(0.2)]);
    cfg.viscous_central = central;
    let (nl, eos) = neighbours(p, &cfg, domain);
    let ctx = Ctx { p, nbrs: &nl, domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let terms = EnergyTerms { pressure_work: false, viscous_dissipation: false };
    let mut dt = vec![0.0; p.len()];
    let mut hu = vec![VecD::<2>::zeros(); p.len()];
    acceleration_hu_adams::<CubicSpline, 2, false>(&ctx, &[], terms, &mut hu, &mut dt);
    let mut paper = vec![VecD::<2>::zeros(); p.len()];
    acceleration::<CubicSpline, 2, false>(&ctx, false, &[], terms, &mut paper, &mut dt);
    [hu, paper]
}

/// A 24×24 periodic lattice with a disk of μ = 0.2 (radius 5) in μ = 1, rotating rigidly at
/// Ω = 0.7 about the centre; p = 0.
fn rotating_disk() -> (Domain<2>, Particles<2>, Vec<usize>) {
    let (domain, mut p) = periodic_lattice(24);
    let c = VecD::<2>::new(12.0, 12.0);
    for k in 0..p.len() {
        let d = p.x[k] - c;
        let inside = d.norm() < 5.0;
        p.mass[k] = 1.0;
        p.rho[k] = 1.0;
        p.phase[k] = inside as u32;
        p.mu[k] = if inside { 0.2 } else { 1.0 };
        p.v[k] = VecD::<2>::new(-0.7 * d[1], 0.7 * d[0]);
    }
    // rows whose support stays clear of the periodic seam, where the rotation wraps
    let inner = (0..p.len()).filter(|&k| (p.x[k] - c).norm() < 8.0).collect();
    (domain, p, inner)
}

#[test]
fn a_rigid_rotation_across_a_viscosity_jump_feels_no_viscous_force() {
    let (domain, p, inner) = rotating_disk();
    for (form, a) in ["hu_adams", "paper"].iter().zip(accelerations(&p, &domain, true)) {
        let worst = inner.iter().map(|&k| a[k].norm()).fold(0.0, Real::max);
        assert!(worst < 1e-12, "{form}: central form, |a| up to {worst}");
    }
    // The Laplacian form drives a tangential force ∝ [μ] Ω at the interface.
    for (form, a) in ["hu_adams", "paper"].iter().zip(accelerations(&p, &domain, false)) {
        let worst = inner.iter().map(|&k| a[k].norm()).fold(0.0, Real::max);
        assert!(worst > 0.05, "{form}: Laplacian form, |a| only up to {worst}");
    }
}

#[test]
fn central_pair_forces_conserve_linear_and_angular_momentum() {
    // A jittered 14×14 cloud in an open box (no periodic images, so x × F sums exactly),
    // two viscosities, random velocities and pressures.
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(40.0, 40.0), [false, false]).unwrap();
    let n = 14;
    let mut p = Particles::<2>::with_len(n * n);
    let mut s: u64 = 12345;
    let mut rnd = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as Real / (1u64 << 53) as Real) - 0.5
    };
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            p.x[k] = VecD::<2>::new(13.0 + i as Real + 0.3 * rnd(), 13.0 + j as Real + 0.3 * rnd());
            p.h[k] = 1.3;
            p.kind[k] = Kind::Fluid;
            p.mass[k] = 1.0 + 0.2 * rnd();
            p.rho[k] = 1.0 + 0.05 * rnd();
            p.p[k] = rnd();
            let top = j >= n / 2;
            p.phase[k] = top as u32;
            p.mu[k] = if top { 0.2 } else { 1.0 };
            p.v[k] = VecD::<2>::new(rnd(), rnd());
        }
    }
    let torque = |a: &[VecD<2>]| -> Real { (0..p.len()).map(|k| p.mass[k] * (p.x[k][0] * a[k][1] - p.x[k][1] * a[k][0])).sum() };
    let scale = |a: &[VecD<2>]| -> Real { (0..p.len()).map(|k| p.mass[k] * a[k].norm() * p.x[k].norm()).sum() };
    for (form, a) in ["hu_adams", "paper"].iter().zip(accelerations(&p, &domain, true)) {
        let force: VecD<2> = (0..p.len()).map(|k| a[k] * p.mass[k]).sum();
        let s = scale(&a);
        assert!(force.norm() < 1e-13 * s && torque(&a).abs() < 1e-13 * s, "{form}: force {force:?}, torque {} of {s}", torque(&a));
    }
    // the Laplacian pair force is not along r_ij: it carries a torque
    let [hu, _] = accelerations(&p, &domain, false);
    assert!(torque(&hu).abs() > 1e-4 * scale(&hu), "Laplacian torque {}", torque(&hu));
}
