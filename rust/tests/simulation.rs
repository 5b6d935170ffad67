//! Whole-step checks: conservation, thread determinism, loud failures.
use marangoni::config::{Config, FluidProps, Interface, SmoothingMode};
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::{Simulation, SphError, VecD};

fn water(c0: f64, mu: f64) -> FluidProps {
    FluidProps { name: "water".into(), rho0: 1000.0, c0, gamma: 7.0, mu, p_background: 0.0, thermal: None }
}

/// A periodic 2D box of n×n particles with a smooth shear wave plus a small deterministic
/// perturbation of positions (so the state is not a lattice symmetry).
fn periodic_box(n: usize, threads: usize, smoothing: SmoothingMode) -> Simulation<2> {
    let dx = 1.0e-3;
    let l = n as f64 * dx;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(l, l), [true, true]).unwrap();
    let mut cfg = Config::new(domain, vec![water(1.0, 1.0e-3)]);
    cfg.threads = threads;
    cfg.smoothing = smoothing;
    cfg.artificial_viscosity.alpha = 0.05;
    let mut p = Particles::<2>::with_len(n * n);
    let mut s: u64 = 12345;
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let jitter = ((s % 1000) as f64 / 1000.0 - 0.5) * 0.1 * dx;
            let x = VecD::<2>::new((i as f64 + 0.5) * dx + jitter, (j as f64 + 0.5) * dx - jitter);
            p.x[k] = x;
            p.v[k] = VecD::<2>::new(0.01 * (2.0 * std::f64::consts::PI * x[1] / l).sin(), 0.003 * (2.0 * std::f64::consts::PI * x[0] / l).cos());
            p.mass[k] = 1000.0 * dx * dx;
            p.rho[k] = 1000.0;
            p.h[k] = 1.3 * dx;
            p.kind[k] = Kind::Fluid;
        }
    }
    Simulation::new(cfg, p).unwrap()
}

#[test]
fn momentum_is_conserved_in_a_periodic_box() {
    for smoothing in [SmoothingMode::Fixed, SmoothingMode::GradH] {
        let mut sim = periodic_box(24, 0, smoothing);
        let m0 = sim.momentum();
        let scale: f64 = sim.particles().mass.iter().sum::<f64>() * 0.01;
        for _ in 0..50 {
            sim.step().unwrap();
        }
        let drift = (sim.momentum() - m0).norm() / scale;
        // Pairwise antisymmetric forces: only round-off remains.
        assert!(drift < 1e-10, "{smoothing:?}: momentum drift {drift:e} of m·U");
    }
}

#[test]
fn results_are_identical_for_one_and_two_threads() {
    let mut a = periodic_box(30, 1, SmoothingMode::GradH);
    let mut b = periodic_box(30, 2, SmoothingMode::GradH);
    for _ in 0..30 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let xa = a.in_id_order(&a.particles().x);
    let xb = b.in_id_order(&b.particles().x);
    let va = a.in_id_order(&a.particles().v);
    let vb = b.in_id_order(&b.particles().v);
    assert_eq!(xa, xb, "positions differ between 1 and 2 threads");
    assert_eq!(va, vb, "velocities differ between 1 and 2 threads");
    assert_eq!(a.time(), b.time());
}

/// The closed-interface balance and the Laplace gauge sum over every band particle: those
/// sums must not depend on how the threads split the range (a rayon `reduce` did, so the
/// drop's bits differed between runs and thread counts).
#[test]
fn a_drop_with_the_interface_sums_is_identical_on_one_and_two_threads() {
    for gauge in [false, true] {
        let run = |threads: usize| {
            // Big enough for many rayon splits (a small range is split the same way every time).
            let sim = periodic_box(120, threads, SmoothingMode::Fixed);
            let (mut cfg, mut p) = (sim.config().clone(), sim.particles().clone());
            cfg.fluids.push(FluidProps { name: "drop".into(), ..water(1.0, 2.0e-3) });
            cfg.interfaces.push(Interface { a: 0, b: 1, sigma: 1.0e-4, dsigma_dt: 0.0, t_ref: 0.0 });
            cfg.laplace_gauge = gauge;
            let centre = VecD::<2>::new(0.06, 0.06);
            for k in 0..p.len() {
                if (p.x[k] - centre).norm() < 0.03 {
                    p.phase[k] = 1;
                }
            }
            let mut sim = Simulation::new(cfg, p).unwrap();
            for _ in 0..10 {
                sim.step().unwrap();
            }
            (sim.in_id_order(&sim.particles().x), sim.in_id_order(&sim.particles().v), sim.time())
        };
        let one = run(1);
        for _ in 0..3 {
            assert!(one == run(2), "gauge {gauge}: the drop differs between 1 and 2 threads");
        }
    }
}

/// A run restored from a checkpoint (through the column layout a file stores) steps bit for
/// bit as the run that wrote it, across a re-sort and Verlet rebuilds, on another thread count.
#[test]
fn a_restored_checkpoint_continues_bit_for_bit() {
    let mut straight = periodic_box(24, 1, SmoothingMode::GradH);
    for _ in 0..17 {
        straight.step().unwrap();
    }
    let c = straight.checkpoint();
    let columns: Vec<(String, Vec<f64>)> = c.particles.to_columns().into_iter().map(|(n, _, v)| (n.to_string(), v)).collect();
    let mut c2 = c.clone();
    c2.particles = Particles::<2>::from_columns(c.particles.len(), &columns).unwrap();
    let mut again = periodic_box(24, 2, SmoothingMode::GradH);
    again.restore(c2).unwrap();
    for _ in 0..40 {
        straight.step().unwrap();
        again.step().unwrap();
    }
    assert!(straight.neighbor_rebuilds() > c.rebuilds, "the continuation must rebuild the list");
    let (a, b) = (straight.checkpoint(), again.checkpoint());
    for ((n, _, x), (_, _, y)) in a.particles.to_columns().iter().zip(b.particles.to_columns().iter()) {
        let diff = x.iter().zip(y).filter(|(p, q)| p.to_bits() != q.to_bits()).count();
        assert_eq!(diff, 0, "{n}: {diff} values differ");
    }
    assert_eq!((a.time, a.step, a.x_built, a.since_sort), (b.time, b.step, b.x_built, b.since_sort));
}

#[test]
fn a_checkpoint_that_is_not_this_runs_is_refused() {
    let mut sim = periodic_box(12, 1, SmoothingMode::Fixed);
    sim.step().unwrap();
    let c = sim.checkpoint();
    let mut other = periodic_box(13, 1, SmoothingMode::Fixed);
    let err = other.restore(c.clone()).unwrap_err().to_string();
    assert!(err.contains("checkpoint.particles") && err.contains("144") && err.contains("169"), "{err}");
    let mut twice = c.clone();
    twice.particles.id[1] = twice.particles.id[0];
    let err = sim.restore(twice).unwrap_err().to_string();
    assert!(err.contains("checkpoint.id[1]") && err.contains("permutation"), "{err}");
    let mut walls = c.clone();
    walls.particles.kind[3] = Kind::Wall;
    let err = sim.restore(walls).unwrap_err().to_string();
    assert!(err.contains("checkpoint.kind") && err.contains("not the same scene"), "{err}");
    let mut cols: Vec<(String, Vec<f64>)> = c.particles.to_columns().into_iter().map(|(n, _, v)| (n.to_string(), v)).collect();
    cols.retain(|(n, _)| n != "mass");
    let err = Particles::<2>::from_columns(144, &cols).unwrap_err().to_string();
    assert!(err.contains("checkpoint.mass") && err.contains("missing"), "{err}");
    cols.push(("kind".into(), vec![9.0; 144]));
    let err = Particles::<2>::from_columns(144, &cols).unwrap_err().to_string();
    assert!(err.contains("checkpoint.kind[0]"), "{err}");
}

#[test]
fn a_too_large_fixed_dt_is_refused_with_the_limit_named() {
    let mut sim = periodic_box(12, 1, SmoothingMode::Fixed);
    let mut cfg = sim.config().clone();
    let acoustic = 0.25 * 1.3e-3 / (1.0 + 0.0105);
    cfg.dt_fixed = Some(4.0 * acoustic);
    let mut bad = Simulation::new(cfg, sim.particles().clone()).unwrap();
    match bad.step() {
        Err(SphError::StabilityLimit { limit, .. }) => assert_eq!(limit, "acoustic"),
        other => panic!("expected a StabilityLimit error, got {other:?}"),
    }
    sim.step().unwrap();
}

#[test]
fn an_unstable_run_stops_with_a_named_error_not_nan() {
    let sim = periodic_box(16, 1, SmoothingMode::Fixed);
    let mut cfg = sim.config().clone();
    cfg.dt_fixed = Some(2.0e-3); // ~6x the acoustic limit
    cfg.dt_override = true;
    cfg.artificial_viscosity.alpha = 0.0;
    let mut p = sim.particles().clone();
    for v in p.v.iter_mut() {
        *v *= 30.0;
    }
    let mut sim = Simulation::new(cfg, p).unwrap();
    let mut err = None;
    for _ in 0..2000 {
        if let Err(e) = sim.step() {
            err = Some(e);
            break;
        }
        assert!(sim.particles().v.iter().all(|v| v.iter().all(|c| c.is_finite())), "NaN slipped through");
    }
    match err {
        Some(SphError::Unstable { field, .. }) => assert_eq!(field, "speed"),
        Some(SphError::NonFinite { .. }) | Some(SphError::OutOfDomain { .. }) => {}
        other => panic!("expected an instability error, got {other:?}"),
    }
}

#[test]
fn bad_configuration_names_the_field() {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(1.0, 1.0), [false, false]).unwrap();
    let mut f = water(10.0, 1e-3);
    f.rho0 = -1.0;
    let cfg = Config::new(domain, vec![f]);
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("fluids[0].density") && err.contains("-1"), "{err}");
}

#[test]
fn a_particle_outside_the_domain_is_reported() {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(1.0, 1.0), [false, false]).unwrap();
    let cfg = Config::new(domain, vec![water(10.0, 1e-3)]);
    let mut p = Particles::<2>::with_len(2);
    p.x[0] = VecD::<2>::new(0.5, 0.5);
    p.x[1] = VecD::<2>::new(0.5, 1.5);
    for i in 0..2 {
        p.mass[i] = 1.0;
        p.rho[i] = 1000.0;
        p.h[i] = 0.1;
    }
    match Simulation::new(cfg, p) {
        Err(SphError::OutOfDomain { index, .. }) => assert_eq!(index, 1),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted a particle outside the domain"),
    }
}

#[test]
fn verlet_skin_changes_cost_not_results() {
    let mut a = periodic_box(24, 1, SmoothingMode::GradH);
    let mut cfg = a.config().clone();
    cfg.neighbor_skin = 0.0;
    let mut b = Simulation::new(cfg, a.particles().clone()).unwrap();
    for _ in 0..60 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert!(a.neighbor_rebuilds() < b.neighbor_rebuilds() / 2, "skin did not save rebuilds: {} vs {}", a.neighbor_rebuilds(), b.neighbor_rebuilds());
    let (xa, xb) = (a.in_id_order(&a.particles().x), b.in_id_order(&b.particles().x));
    let (va, vb) = (a.in_id_order(&a.particles().v), b.in_id_order(&b.particles().v));
    let dx = xa.iter().zip(&xb).map(|(p, q)| a.config().domain.min_image(p - q).norm()).fold(0.0, f64::max);
    let dv = va.iter().zip(&vb).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
    // Only the summation order differs: round-off level.
    assert!(dx < 1e-13 && dv < 1e-12, "skin changed the result: dx {dx:e} m, dv {dv:e} m/s");
}

#[test]
fn a_continued_run_takes_the_clock_it_is_given() {
    let mut sim = periodic_box(12, 1, SmoothingMode::Fixed);
    sim.set_clock(1.5, 40).unwrap();
    assert_eq!((sim.time(), sim.step_count()), (1.5, 40));
    sim.step().unwrap();
    assert_eq!(sim.step_count(), 41);
    assert!(sim.time() > 1.5);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let err = sim.set_clock(bad, 0).unwrap_err().to_string();
        assert!(err.contains("time"), "{err}");
    }
}

/// The time-step floor (issue 22): a collapsed limit stops the run with the limit's name and
/// inputs instead of stepping forever at dt ~ 0.
#[test]
fn a_collapsed_force_limit_stops_step_and_run_until_with_its_inputs() {
    let mut sim = periodic_box(10, 1, SmoothingMode::Fixed);
    let mut cfg_sim = {
        let dx = 1.0e-3;
        let l = 10.0 * dx;
        let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(l, l), [true, true]).unwrap();
        let mut cfg = Config::new(domain, vec![water(1.0, 1.0e-3)]);
        cfg.gravity = VecD::<2>::new(0.0, -1e300);
        Simulation::new(cfg, sim.particles().clone()).unwrap()
    };
    for err in [cfg_sim.step().unwrap_err(), cfg_sim.run_until(1.0, 60.0).unwrap_err()] {
        match &err {
            SphError::TimeStepCollapsed { limit, inputs, dt, floor, .. } => {
                assert_eq!(*limit, "force");
                assert!(inputs.contains("max |a| = 1.0000e300"), "{inputs}");
                assert!(dt < floor, "{dt} {floor}");
            }
            e => panic!("expected TimeStepCollapsed, got {e}"),
        }
        assert!(err.to_string().contains("force limit collapsed"), "{err}");
    }
    assert_eq!(cfg_sim.time(), 0.0);
    // The same box without the gravity steps normally: the floor is far below a real step.
    sim.run_until(1e-3, 60.0).unwrap();
    assert!(sim.time() >= 1e-3 * (1.0 - 1e-12));
}

#[test]
fn a_fixed_dt_below_the_floor_is_refused_and_one_above_runs() {
    let base = periodic_box(10, 1, SmoothingMode::Fixed);
    let make = |dt: f64| {
        let dx = 1.0e-3;
        let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(10.0 * dx, 10.0 * dx), [true, true]).unwrap();
        let mut cfg = Config::new(domain, vec![water(1.0, 1.0e-3)]);
        cfg.dt_fixed = Some(dt);
        Simulation::new(cfg, base.particles().clone()).unwrap()
    };
    // h/(c+|v|) = 1.3e-3 / 1.01 s here, so the floor is ~1.3e-15 s.
    match make(1e-300).step().unwrap_err() {
        SphError::InvalidConfig { field, value, allowed } => {
            assert_eq!(field, "dt");
            assert_eq!(value, "1e-300");
            assert!(allowed.contains("a fixed step > 1.2"), "{allowed}");
        }
        e => panic!("expected InvalidConfig, got {e}"),
    }
    let mut ok = make(1e-14);
    ok.step().unwrap();
    assert_eq!(ok.time(), 1e-14);
}

#[test]
fn a_clock_too_large_for_the_step_is_a_collapse_not_a_stall() {
    let mut sim = periodic_box(10, 1, SmoothingMode::Fixed);
    // dt ~ 3e-4 s but one ulp of 1e13 s is 2e-3 s: t + dt == t.
    sim.set_clock(1e13, 0).unwrap();
    match sim.step().unwrap_err() {
        SphError::TimeStepCollapsed { rule, .. } => assert!(rule.contains("rounds to t"), "{rule}"),
        e => panic!("expected TimeStepCollapsed, got {e}"),
    }
}

#[test]
fn thread_counts_beyond_four_times_the_cores_are_refused_before_the_pool_starts() {
    let sim = periodic_box(4, 1, SmoothingMode::Fixed);
    let dx = 1.0e-3;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(4.0 * dx, 4.0 * dx), [true, true]).unwrap();
    let mut cfg = Config::new(domain, vec![water(1.0, 1.0e-3)]);
    cfg.threads = 100_000;
    let t0 = std::time::Instant::now();
    match Simulation::new(cfg, sim.particles().clone()) {
        Err(SphError::InvalidConfig { field, value, allowed }) => {
            assert_eq!(field, "threads");
            assert_eq!(value, "100000");
            assert!(allowed.contains(&marangoni::config::max_threads().to_string()), "{allowed}");
        }
        Err(e) => panic!("expected InvalidConfig, got {e}"),
        Ok(_) => panic!("100000 threads accepted"),
    }
    assert!(t0.elapsed().as_secs_f64() < 5.0);
}

#[test]
fn a_t_end_below_1e_300_s_is_reached_in_one_landing_step() {
    let mut sim = periodic_box(10, 1, SmoothingMode::Fixed);
    assert_eq!(sim.run_until(1e-301, 60.0).unwrap(), 1);
    assert_eq!(sim.time(), 1e-301);
    assert_eq!(sim.run_until(1e-301, 60.0).unwrap(), 0);
}

/// Relative spread (std / mean) of the fluid density: with the Hu & Adams number density, how
/// unevenly the particles are spaced.
fn density_spread(sim: &Simulation<2>) -> f64 {
    let rho = &sim.particles().rho;
    let n = rho.len() as f64;
    let mean = rho.iter().sum::<f64>() / n;
    (rho.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / n).sqrt() / mean
}

#[test]
fn the_transport_velocity_conserves_momentum_and_evens_out_the_spacing() {
    use marangoni::config::Formulation;
    let run = |transport: Option<f64>, form: Formulation| {
        let sim = periodic_box(24, 0, SmoothingMode::Fixed);
        let (mut cfg, p) = (sim.config().clone(), sim.particles().clone());
        cfg.formulation = form;
        cfg.transport_velocity = transport;
        let mut sim = Simulation::new(cfg, p).unwrap();
        let m0 = sim.momentum();
        let scale: f64 = sim.particles().mass.iter().sum::<f64>() * 0.01;
        for _ in 0..2 {
            sim.step().unwrap();
        }
        let start = density_spread(&sim);
        for _ in 0..200 {
            sim.step().unwrap();
        }
        ((sim.momentum() - m0).norm() / scale, start, density_spread(&sim))
    };
    for form in [Formulation::Paper, Formulation::HuAdams2006] {
        let (drift, _, _) = run(Some(0.1), form);
        // a_b moves positions only, and the A-stress pair term is antisymmetric
        assert!(drift < 1e-10, "{form:?}: momentum drift {drift:e} of m·U with the transport velocity");
    }
    // The background push relaxes the jittered box towards an even spacing faster than the
    // pressure waves alone (measured over 200 steps: 8.7e-3 -> 1.2e-3 with, 2.2e-3 without).
    let (_, start, with) = run(Some(0.1), Formulation::HuAdams2006);
    let (_, _, without) = run(None, Formulation::HuAdams2006);
    assert!(with < 0.25 * start && with < 0.75 * without, "density spread {start:e} -> {with:e} with, {without:e} without");
}

#[test]
fn the_transport_velocity_is_checked() {
    let sim = periodic_box(8, 0, SmoothingMode::Fixed);
    for (beta, advection) in [(0.0, true), (1.5, true), (f64::NAN, true), (0.1, false)] {
        let (mut cfg, p) = (sim.config().clone(), sim.particles().clone());
        cfg.transport_velocity = Some(beta);
        cfg.advection = advection;
        match Simulation::new(cfg, p) {
            Err(SphError::InvalidConfig { field, .. }) => assert_eq!(field, "transport_velocity"),
            Err(e) => panic!("beta {beta}, advection {advection}: wrong error {e}"),
            Ok(_) => panic!("beta {beta}, advection {advection}: accepted"),
        }
    }
}
