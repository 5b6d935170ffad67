//! The Marangoni traction's split between the two fluids of the band
//! ([`marangoni::physics::surface_tension::marangoni_share`]): with the viscosity split each side
//! carries μ_k/(μ_a + μ_b) of it, the total is unchanged, and the CSF split (by density) gives
//! each side half at equal densities.
use crate::common::{interface_fields, periodic_lattice};
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::materials::{PropertyLaw, ThermalProps};
use marangoni::neighbors::Domain;
use marangoni::particles::Particles;
use marangoni::physics::surface_tension::surface_acceleration;
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

fn fluid(name: &str, mu: Real, law: Option<PropertyLaw>) -> FluidProps {
    let thermal = law.map(|viscosity| ThermalProps { viscosity, conductivity: PropertyLaw::Constant(1.0), heat_capacity: PropertyLaw::Constant(1.0), heat_source: 0.0 });
    FluidProps { name: name.into(), rho0: 1.0, c0: 10.0, gamma: 7.0, mu, p_background: 0.0, thermal }
}

/// A 24×24 periodic lattice with two flat interfaces (fluid b in 6 ≤ y < 18), T = 0.5 x so
/// that ∇_sσ runs along x; the Marangoni part of the surface force summed over each fluid.
fn tangential_force(fluids: Vec<FluidProps>, energy: bool, split: bool) -> (Real, Real) {
    let (domain, mut p): (Domain<2>, Particles<2>) = periodic_lattice(24);
    for k in 0..p.len() {
        p.mass[k] = 1.0;
        p.rho[k] = 1.0;
        let inside = (6.0..18.0).contains(&p.x[k][1]);
        p.phase[k] = inside as u32;
        p.temperature[k] = 0.5 * p.x[k][0];
    }
    let mut cfg = Config::new(domain.clone(), fluids);
    cfg.energy = energy;
    cfg.marangoni_viscosity_split = split;
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: -0.2, t_ref: 0.0 }];
    marangoni::physics::heat::update_properties(&mut p, &cfg);
    let (nl, eos) = interface_fields(&mut p, &cfg, &domain);
    // ∇T exact (the lattice's corrected gradient is, for linear T), curvature zero: flat bands
    for k in 0..p.len() {
        p.grad_t[k] = VecD::<2>::new(0.5, 0.0);
        p.curvature[k] = 0.0;
    }
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let mut a_s = vec![VecD::<2>::zeros(); p.len()];
    let mut mg = vec![VecD::<2>::zeros(); p.len()];
    surface_acceleration(&ctx, &cfg.interfaces[0], cfg.csf_threshold, cfg.csf_density_scaled, 0.0, &mut a_s, &mut mg);
    let (mut fa, mut fb) = (0.0, 0.0);
    for k in 0..p.len() {
        let f = p.mass[k] * a_s[k][0];
        if p.phase[k] == 1 {
            fb += f;
        } else {
            fa += f;
        }
    }
    (fa, fb)
}

#[test]
fn each_side_carries_its_viscosity_share_of_the_marangoni_traction() {
    // exact: σ_T ∂T/∂x over two interfaces of length 24
    let exact = -0.2 * 0.5 * 48.0;
    let (fa, fb) = tangential_force(vec![fluid("a", 1.0, None), fluid("b", 3.0, None)], false, true);
    // the lattice band's δ integrates to 1.05 % above one across it
    assert!(((fa + fb) / exact - 1.0).abs() < 0.02, "total {} against {exact}", fa + fb);
    assert!((fb / (fa + fb) - 0.75).abs() < 1e-3, "fluid b (μ = 3 against 1) carries {} of it", fb / (fa + fb));
    // the CSF split (by density, equal here) gives each side half, with the same total
    let (ga, gb) = tangential_force(vec![fluid("a", 1.0, None), fluid("b", 3.0, None)], false, false);
    assert!(((ga + gb) / (fa + fb) - 1.0).abs() < 1e-12);
    assert!((gb / (ga + gb) - 0.5).abs() < 1e-3, "{}", gb / (ga + gb));
}

#[test]
fn the_split_follows_the_viscosity_laws_at_the_local_temperature() {
    // μ_b(T) = 1 + T grows along x; μ_a = 1: at each x fluid b's share is μ_b/(1 + μ_b).
    let law = PropertyLaw::Linear { value: 1.0, slope: 1.0, t_ref: 0.0 };
    let (fa, fb) = tangential_force(vec![fluid("a", 1.0, Some(PropertyLaw::Constant(1.0))), fluid("b", 1.0, Some(law))], true, true);
    // T = 0.5 x on x in (0, 24): the mean of μ_b/(1 + μ_b) = (1 + T)/(2 + T) over the lattice
    let mean: Real = (0..24).map(|i| {
        let t = 0.5 * (i as Real + 0.5);
        (1.0 + t) / (2.0 + t)
    }).sum::<Real>() / 24.0;
    let exact = -0.2 * 0.5 * 48.0;
    assert!(((fa + fb) / exact - 1.0).abs() < 0.02, "total {}", fa + fb);
    assert!((fb / (fa + fb) - mean).abs() < 2e-3, "share {} against {mean}", fb / (fa + fb));
}
