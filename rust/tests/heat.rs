//! Energy equation and Marangoni-gradient checks.
use marangoni::config::{Config, EnergyTerms, FluidProps, Formulation, Interface, SmoothingMode};
use marangoni::kernel::{CubicSpline, Kernel, WendlandC2};
use marangoni::materials::{PropertyLaw, ThermalProps};
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles, WallThermal};
use marangoni::{KernelKind, Simulation, VecD};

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
    let dx = 1e-3;
    let l = n as f64 * dx;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(l, l), [true, true]).unwrap();
    let mut cfg = Config::new(domain, vec![fluid("a", 0.6), fluid("b", k2)]);
    cfg.energy = true;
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

/// A channel periodic in x with wall layers in y (the bottom wall at fixed T and moving, the
/// top adiabatic), two fluids (k 0.6 | 2.4, μ 1e-3 | 3e-3, c_p and a source Q per fluid),
/// jittered positions, random velocities, densities and h (1.0–1.6 dx), T varying on both
/// axes, pressure work and dissipation on.
fn stirred_channel(formulation: Formulation, smoothing: SmoothingMode, kernel: KernelKind, central: bool) -> Simulation<2> {
    let thermal_fluid = |name: &str, k: f64, mu: f64, cp: f64, q: f64| FluidProps {
        name: name.into(),
        rho0: 1000.0,
        c0: 10.0,
        gamma: 7.0,
        mu,
        p_background: 5000.0,
        thermal: Some(ThermalProps { viscosity: PropertyLaw::Constant(mu), conductivity: PropertyLaw::Constant(k), heat_capacity: PropertyLaw::Constant(cp), heat_source: q }),
    };
    let dx = 1e-3;
    let (nx, ny, nw) = (16usize, 14usize, 4usize);
    let lx = nx as f64 * dx;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(lx, (ny + 2 * nw) as f64 * dx), [true, false]).unwrap();
    let mut cfg = Config::new(domain, vec![thermal_fluid("a", 0.6, 1e-3, 4000.0, 1e6), thermal_fluid("b", 2.4, 3e-3, 2000.0, -5e5)]);
    cfg.energy = true;
    cfg.energy_terms = EnergyTerms { pressure_work: true, viscous_dissipation: true };
    cfg.formulation = formulation;
    cfg.smoothing = smoothing;
    cfg.kernel = kernel;
    cfg.advection = false;
    cfg.viscous_central = central;
    let mut p = Particles::<2>::with_len(nx * (ny + 2 * nw));
    let mut s: u64 = 12345;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 100_000) as f64 / 100_000.0 - 0.5
    };
    for i in 0..nx {
        for j in 0..ny + 2 * nw {
            let k = i * (ny + 2 * nw) + j;
            let wall = j < nw || j >= ny + nw;
            let jit = if wall { (0.0, 0.0) } else { (rnd() * 0.2 * dx, rnd() * 0.2 * dx) };
            p.x[k] = VecD::<2>::new((i as f64 + 0.5) * dx + jit.0, (j as f64 + 0.5) * dx + jit.1);
            p.mass[k] = 1000.0 * dx * dx;
            p.rho[k] = 1000.0 * (1.0 + 0.01 * rnd());
            p.h[k] = (1.3 + 0.6 * rnd()) * dx;
            p.kind[k] = if wall { Kind::Wall } else { Kind::Fluid };
            p.phase[k] = if p.x[k][0] < 0.5 * lx { 0 } else { 1 };
            p.temperature[k] = 300.0 + 4e3 * p.x[k][0] + 2e5 * p.x[k][1] * p.x[k][1];
            if !wall {
                p.v[k] = VecD::<2>::new(0.05 * rnd(), 0.05 * rnd());
            } else if j < nw {
                p.wall_thermal[k] = WallThermal::Fixed;
                p.wall_temperature[k] = 350.0;
                p.v[k] = VecD::<2>::new(0.02, 0.0);
            }
        }
    }
    Simulation::new(cfg, p).unwrap()
}

/// The energy equation written out over all pairs within 2h_i (Cleary & Monaghan 1999
/// conduction, walls at their wall temperature with the fluid's k; pressure work with
/// ∇·v_i = Σ_j V_j (v_j − v_i)·∇_iW; the Morris-term dissipation, fluid pairs only, with
/// (D + 2)(v_ij·r̂)² for |v_ij|² under the central viscous form; Q).
fn energy_equation_by_pairs<K: Kernel<2>>(sim: &Simulation<2>) -> Vec<f64> {
    let p = sim.particles();
    let domain = &sim.config().domain;
    (0..p.len())
        .map(|i| {
            if p.kind[i] != Kind::Fluid {
                return 0.0;
            }
            let (hi, rhoi, ki, mui) = (p.h[i], p.rho[i], p.conductivity[i], p.mu[i]);
            let (mut cond, mut div_v, mut phi) = (0.0, 0.0, 0.0);
            for j in (0..p.len()).filter(|&j| j != i) {
                let rij = domain.min_image(p.x[i] - p.x[j]);
                let r = rij.norm();
                if r >= 2.0 * hi {
                    continue;
                }
                let r_dw = r * K::dw_dr(r, hi);
                let eta2 = r * r + 0.01 * hi * hi;
                let kj = if p.kind[j] == Kind::Wall { ki } else { p.conductivity[j] };
                cond += p.mass[j] / (rhoi * p.rho[j]) * 4.0 * ki * kj / (ki + kj) * (p.temperature[i] - p.temperature[j]) * r_dw / eta2;
                div_v += p.mass[j] / p.rho[j] * (p.v[j] - p.v[i]).dot(&K::grad(&rij, r, hi));
                if p.kind[j] != Kind::Wall {
                    let vij = p.v[i] - p.v[j];
                    let v2 = if sim.config().viscous_central { 4.0 * vij.dot(&rij).powi(2) / (r * r) } else { vij.norm_squared() };
                    phi -= 0.5 * p.mass[j] * (mui + p.mu[j]) / (rhoi * p.rho[j]) * r_dw / eta2 * v2;
                }
            }
            let cp = p.heat_capacity[i];
            let q = sim.config().fluids[p.phase[i] as usize].thermal.as_ref().unwrap().heat_source;
            (cond + phi) / cp + (q - p.p[i] * div_v) / (rhoi * cp)
        })
        .collect()
}

/// The momentum pass gathers the energy equation's sums: its dT/dt must be the equation written
/// out over all pairs, in both formulations, with fixed h and grad-h, for both kernels, across a
/// conductivity jump, beside walls, with pressure work, dissipation and a source; and a step must
/// advance T by exactly dt times that rate.
#[test]
fn the_momentum_pass_gathers_the_energy_equation() {
    for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        for (formulation, smoothing, central) in [
            (Formulation::Paper, SmoothingMode::Fixed, false),
            (Formulation::Paper, SmoothingMode::GradH, false),
            (Formulation::HuAdams2006, SmoothingMode::Fixed, false),
            (Formulation::Paper, SmoothingMode::Fixed, true),
            (Formulation::HuAdams2006, SmoothingMode::Fixed, true),
        ] {
            let tag = format!("{kernel:?} {formulation:?} {smoothing:?} central {central}");
            let mut sim = stirred_channel(formulation, smoothing, kernel, central);
            sim.limits().unwrap(); // computes the rates
            let expected = match kernel {
                KernelKind::CubicSpline => energy_equation_by_pairs::<CubicSpline>(&sim),
                KernelKind::WendlandC2 => energy_equation_by_pairs::<WendlandC2>(&sim),
            };
            let p = sim.particles();
            let scale = expected.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let worst = (0..p.len()).map(|i| (p.dtemp[i] - expected[i]).abs()).fold(0.0, f64::max);
            assert!(scale > 0.0, "{tag}: no heating at all");
            assert!(worst < 1e-10 * scale, "{tag}: dT/dt off the pair sums by {worst:e} (largest rate {scale:e})");

            let by_id = |s: &Simulation<2>| {
                let p = s.particles();
                let mut t = vec![0.0; p.len()];
                for i in 0..p.len() {
                    t[p.id[i] as usize] = p.temperature[i];
                }
                t
            };
            let (t0, time0) = (by_id(&sim), sim.time());
            sim.step().unwrap();
            let (t1, dt) = (by_id(&sim), sim.time() - time0);
            let p = sim.particles();
            for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
                let id = p.id[i] as usize;
                let change = t1[id] - t0[id];
                assert!((change - dt * p.dtemp[i]).abs() <= 1e-10 * (dt * scale), "{tag}: particle {id} changed T by {change:e}, dt dT/dt = {:e}", dt * p.dtemp[i]);
            }
        }
    }
}
