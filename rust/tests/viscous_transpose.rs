//! The (∇v)ᵀ∇μ part of the viscous stress: the normal stress jump across a viscosity jump,
//! nothing where μ is uniform.
use crate::common::{neighbours, periodic_lattice};
use marangoni::config::{Config, FluidProps};
use marangoni::kernel::CubicSpline;
use marangoni::particles::Particles;
use marangoni::physics::viscosity::viscous_transpose;
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

fn fluid(mu: Real) -> FluidProps {
    FluidProps { name: "f".into(), rho0: 1.0, c0: 10.0, gamma: 7.0, mu, p_background: 0.0, thermal: None }
}

/// A periodic 16×16 lattice (dx = 1, h = 1.3), μ = `mu_top` above y = 8 and 1 below, in the
/// field v = (−α x̃ + β ỹ, α ỹ) about the centre (an extension and a shear, so that ∇v is not
/// symmetric and ∇vᵀ∇μ differs from ∇v∇μ); returns the added accelerations.
fn extension(mu_top: Real, alpha: Real, beta: Real) -> (Particles<2>, Vec<VecD<2>>) {
    let (domain, mut p) = periodic_lattice(16);
    let cfg = Config::new(domain.clone(), vec![fluid(1.0), fluid(mu_top)]);
    for k in 0..p.len() {
        p.mass[k] = 1.0;
        p.rho[k] = 1.0;
        let top = p.x[k][1] > 8.0;
        p.phase[k] = top as u32;
        p.mu[k] = if top { mu_top } else { 1.0 };
        // a linear field is exact for the corrected gradient; the periodic seam is kept
        // away from the interface rows by centring on it
        p.v[k] = VecD::<2>::new(-alpha * (p.x[k][0] - 8.0) + beta * (p.x[k][1] - 8.0), alpha * (p.x[k][1] - 8.0));
    }
    let (nl, eos) = neighbours(&p, &cfg, &domain);
    let mut a = vec![VecD::<2>::zeros(); p.len()];
    viscous_transpose::<CubicSpline, 2>(&Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, &mut a);
    (p, a)
}

#[test]
fn a_viscosity_jump_carries_the_normal_viscous_stress_jump() {
    // ∫ ρ a dy across the interface = (∇v)ᵀ ŷ [μ] = (∂v_y/∂x, ∂v_y/∂y) [μ] = (0, α (μ_top − 1)):
    // the shear β must not enter (it would with ∇v∇μ). One column, away from the periodic
    // seams where the linear field wraps; on a lattice the column sum is exact.
    let (alpha, beta, mu_top) = (0.3, 0.7, 0.25);
    let (p, a) = extension(mu_top, alpha, beta);
    let column: Vec<usize> = (0..p.len()).filter(|&k| (p.x[k][0] - 8.5).abs() < 1e-9 && (p.x[k][1] - 8.0).abs() < 4.0).collect();
    let traction: Real = column.iter().map(|&k| a[k][1] * p.rho[k]).sum();
    let exact = alpha * (mu_top - 1.0);
    assert!((traction - exact).abs() < 1e-9 * exact.abs(), "traction {traction} against {exact}");
    for &k in &column {
        assert!(a[k][0].abs() < 1e-12, "a tangential part at {k}: {:?}", a[k]);
    }
}

#[test]
fn uniform_viscosity_adds_nothing() {
    let (_, a) = extension(1.0, 0.3, 0.7);
    assert!(a.iter().all(|ak| *ak == VecD::<2>::zeros()));
}
