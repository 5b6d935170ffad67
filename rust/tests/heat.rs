//! Energy equation and Marangoni-gradient checks.
use marangoni::config::{Config, FluidProps, Formulation, Interface};
use marangoni::kernel::{CubicSpline, Kernel};
use marangoni::materials::{PropertyLaw, ThermalProps};
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::{Simulation, VecD};

fn fluid(name: &str, k: f64) -> FluidProps {
    FluidProps {
        name: name.into(),
        rho0: 1000.0,
        c0: 1.0,
        gamma: 7.0,
        mu: 1e-2,
        p_background: 0.0,
        thermal: Some(ThermalProps { viscosity: PropertyLaw::Constant(1e-2), conductivity: PropertyLaw::Constant(k), heat_capacity: PropertyLaw::Constant(4000.0), heat_source: 0.0 }),
    }
}

/// n×n periodic box, jittered lattice, two fluids split at x = L/2, temperature `t(x)`.
fn boxed(n: usize, t: impl Fn(&VecD<2>) -> f64, k2: f64, interface: Option<Interface>) -> Simulation<2> {
    boxed_with(n, t, k2, interface, Formulation::Paper)
}

fn boxed_with(n: usize, t: impl Fn(&VecD<2>) -> f64, k2: f64, interface: Option<Interface>, formulation: Formulation) -> Simulation<2> {
    let dx = 1e-3;
    let l = n as f64 * dx;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(l, l), [true, true]).unwrap();
    let mut cfg = Config::new(domain, vec![fluid("a", 0.6), fluid("b", k2)]);
    cfg.energy = true;
    cfg.formulation = formulation;
    cfg.interfaces = interface.into_iter().collect();
    let mut p = Particles::<2>::with_len(n * n);
    let mut s: u64 = 99;
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let jit = ((s % 1000) as f64 / 1000.0 - 0.5) * 0.2 * dx;
            p.x[k] = VecD::<2>::new((i as f64 + 0.5) * dx + jit, (j as f64 + 0.5) * dx - 0.5 * jit);
            p.mass[k] = 1000.0 * dx * dx;
            p.rho[k] = 1000.0;
            p.h[k] = 1.3 * dx;
            p.kind[k] = Kind::Fluid;
            p.phase[k] = if p.x[k][0] < 0.5 * l { 0 } else { 1 };
            p.temperature[k] = t(&p.x[k]);
        }
    }
    Simulation::new(cfg, p).unwrap()
}

#[test]
fn conduction_conserves_thermal_energy_across_a_conductivity_jump() {
    let mut sim = boxed(24, |x| if x[1] < 0.012 { 300.0 } else { 340.0 }, 2.4, None);
    let energy = |s: &Simulation<2>| -> f64 { let p = s.particles(); (0..p.len()).map(|i| p.mass[i] * p.heat_capacity[i] * p.temperature[i]).sum() };
    let e0 = energy(&sim);
    let spread0 = 40.0;
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let p = sim.particles();
    let (tmin, tmax) = p.temperature.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
    assert!(tmax - tmin < spread0, "conduction did nothing: spread {}", tmax - tmin);
    let rel = (energy(&sim) - e0).abs() / e0;
    assert!(rel < 1e-13, "thermal energy drift {rel:e}");
}

#[test]
fn corrected_temperature_gradient_is_exact_for_a_linear_field() {
    let g = VecD::<2>::new(300.0, -120.0); // K/m
    let it = Interface { a: 0, b: 1, sigma: 0.01, dsigma_dt: -1e-4, t_ref: 300.0 };
    let mut sim = boxed(30, |x| 300.0 + g.dot(x), 0.6, Some(it));
    sim.limits().unwrap(); // computes the rates
    let p = sim.particles();
    let l = 0.03;
    let mut checked = 0;
    for i in 0..p.len() {
        // away from the periodic seam, where the linear field jumps
        let x = p.x[i];
        if x[0] > 0.006 && x[0] < l - 0.006 && x[1] > 0.006 && x[1] < l - 0.006 && p.normal[i].norm() > 0.0 {
            let err = (p.grad_t[i] - g).norm() / g.norm();
            assert!(err < 1e-9, "particle {i}: grad T {:?} vs {:?}", p.grad_t[i], g);
            checked += 1;
        } else if p.normal[i].norm() == 0.0 {
            // only the Marangoni stress reads ∇T: the bulk does not compute it
            assert_eq!(p.grad_t[i], VecD::<2>::zeros(), "particle {i} off the interface band");
        }
    }
    assert!(checked > 20, "only {checked} interface particles checked");
}

/// The momentum pass gathers the energy equation's sums: its dT/dt must be the
/// Cleary & Monaghan (1999) sum written out over all pairs, in both formulations, across a
/// conductivity jump (k 0.6 | 2.4) and a temperature field varying on both axes.
#[test]
fn the_momentum_pass_gathers_the_cleary_monaghan_conduction_sum() {
    for formulation in [Formulation::Paper, Formulation::HuAdams2006] {
        let mut sim = boxed_with(20, |x| 300.0 + 4e3 * x[0] + 2e5 * x[1] * x[1], 2.4, None, formulation);
        sim.limits().unwrap(); // computes the rates
        let p = sim.particles();
        let l = 0.02;
        let min_image = |d: f64| d - l * (d / l).round();
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in 0..p.len() {
            let mut flux = 0.0;
            for j in 0..p.len() {
                let d = VecD::<2>::new(min_image(p.x[i][0] - p.x[j][0]), min_image(p.x[i][1] - p.x[j][1]));
                let r = d.norm();
                if j == i || r >= 2.0 * p.h[i] {
                    continue;
                }
                let (ki, kj) = (p.conductivity[i], p.conductivity[j]);
                let k_ij = 4.0 * ki * kj / (ki + kj);
                let r_dw = r * <CubicSpline as Kernel<2>>::dw_dr(r, p.h[i]);
                flux += p.mass[j] / p.rho[j] * k_ij * (p.temperature[i] - p.temperature[j]) * r_dw / (r * r + 0.01 * p.h[i] * p.h[i]);
            }
            let expected = flux / (p.rho[i] * p.heat_capacity[i]);
            worst = worst.max((p.dtemp[i] - expected).abs());
            scale = scale.max(expected.abs());
        }
        assert!(scale > 0.0, "no conduction at all");
        assert!(worst < 1e-10 * scale, "{formulation:?}: dT/dt off the pair sum by {worst:e} (largest rate {scale:e})");
    }
}
