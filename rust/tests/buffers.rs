//! Inflow/outflow buffers: mass bookkeeping, respawning, the reserve, and that parked slots
//! are invisible to the neighbour search.
use marangoni::config::{Buffer, BufferKind, Config, FluidProps, OutletMode};
use marangoni::neighbors::{brute_force_neighbors, CellList, Domain, NeighborList};
use marangoni::particles::{Kind, Particles};
use marangoni::{Simulation, VecD};

const DX: f64 = 1.0e-4;
const ROWS: usize = 8;
const COLS: usize = 16;
const LAYERS: usize = 3;
const U: f64 = 0.01;

fn water() -> FluidProps {
    FluidProps { name: "water".into(), rho0: 1000.0, c0: 0.2, gamma: 7.0, mu: 1.0e-3, p_background: 0.0, thermal: None }
}

/// A 2D channel ROWS dx wide and COLS dx long between walls (y < 0, y > H), inlet buffer at
/// x < 0 moving at U, outlet buffer at x > L; the fluid starts at U everywhere.
fn channel(reserve: usize, outlet: bool) -> Simulation<2> {
    let (h, l, b) = (ROWS as f64 * DX, COLS as f64 * DX, LAYERS as f64 * DX);
    let margin = 3.0 * DX;
    let domain = Domain::new(VecD::<2>::new(-b - margin, -b), VecD::<2>::new(l + b + margin, h + b), [false, false]).unwrap();
    let mut cfg = Config::new(domain, vec![water()]);
    cfg.threads = 1;
    cfg.buffers.push(Buffer { kind: BufferKind::Inlet, axis: 0, direction: 1.0, boundary: 0.0, length: b, pressure: None, outlet_mode: OutletMode::default() });
    if outlet {
        cfg.buffers.push(Buffer { kind: BufferKind::Outlet, axis: 0, direction: 1.0, boundary: l, length: b, pressure: None, outlet_mode: OutletMode::default() });
    }
    cfg.reserve = reserve;
    let mut sites = Vec::new();
    let last = if outlet { COLS + LAYERS } else { COLS };
    for i in -(LAYERS as i64)..(last + LAYERS) as i64 {
        for j in -(LAYERS as i64)..(ROWS + LAYERS) as i64 {
            let x = VecD::<2>::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX);
            let kind = if j < 0 || j >= ROWS as i64 {
                Kind::Wall
            } else if i < 0 {
                Kind::Inlet
            } else if i < COLS as i64 {
                Kind::Fluid
            } else if i < last as i64 {
                Kind::Outlet
            } else {
                continue;
            };
            sites.push((x, kind));
        }
    }
    let mut p = Particles::<2>::with_len(sites.len());
    for (k, (x, kind)) in sites.into_iter().enumerate() {
        p.x[k] = x;
        p.kind[k] = kind;
        p.v[k] = if kind == Kind::Wall { VecD::<2>::zeros() } else { VecD::<2>::new(U, 0.0) };
        p.mass[k] = 1000.0 * DX * DX;
        p.rho[k] = 1000.0;
        p.h[k] = 1.3 * DX;
    }
    Simulation::new(cfg, p).unwrap()
}

fn count(sim: &Simulation<2>, kind: Kind) -> usize {
    sim.particles().kind.iter().filter(|k| **k == kind).count()
}

#[test]
fn mass_in_equals_mass_out_plus_accumulated_to_round_off() {
    let mut sim = channel(200, true);
    let n = sim.particles().len();
    let inlet = count(&sim, Kind::Inlet);
    // ~0.015 dx per step: 600 steps move the fluid 9 dx, so every inlet row has fed the fluid
    // several times and the outlet has parked particles and had its slots reused.
    for _ in 0..600 {
        sim.step().unwrap();
    }
    let m = sim.mass_balance();
    let one = 1000.0 * DX * DX;
    assert!(m.injected >= 5.0 * ROWS as f64 * one, "injected only {} particles", m.injected / one);
    assert!(m.removed >= 5.0 * ROWS as f64 * one, "removed only {} particles", m.removed / one);
    assert!(m.residual().abs() <= 1e-12 * m.injected, "residual {:e} of {:e} injected", m.residual(), m.injected);
    // Every crossing respawns: the inlet keeps its particles, the reserve sufficed.
    assert_eq!(count(&sim, Kind::Inlet), inlet);
    assert_eq!(sim.particles().len(), n);
    assert!(count(&sim, Kind::Parked) > 0);
    // The injected mass is the particles that passed the plane: whole particles.
    assert!((m.injected / one - (m.injected / one).round()).abs() < 1e-9);
}

#[test]
fn inlet_rows_stay_lattice_rows_of_spacing_dx() {
    let mut sim = channel(200, true);
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let p = sim.particles();
    for row in 0..ROWS {
        let y = (row as f64 + 0.5) * DX;
        let mut xs: Vec<f64> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Inlet && (p.x[i][1] - y).abs() < 1e-3 * DX).map(|i| p.x[i][0]).collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs.len(), LAYERS, "row {row}: {xs:?}");
        assert!(xs[0] >= -(LAYERS as f64) * DX && xs[LAYERS - 1] < 0.0, "row {row} left the buffer: {xs:?}");
        for w in xs.windows(2) {
            assert!((w[1] - w[0] - DX).abs() < 1e-9 * DX, "row {row}: spacing {} dx", (w[1] - w[0]) / DX);
        }
    }
}

#[test]
fn an_exhausted_reserve_grows_between_steps() {
    // No outlet and no reserve: every injection needs a new slot. 150 steps at the acoustic
    // factor 0.5: the front of the fluid must stay short of the domain's end (no outlet).
    let mut sim = channel(0, false);
    let n0 = sim.particles().len();
    for _ in 0..150 {
        sim.step().unwrap();
    }
    let n = sim.particles().len();
    assert!(n > n0, "no growth");
    let m = sim.mass_balance();
    assert!(m.injected > 0.0 && m.removed == 0.0);
    assert!(m.residual().abs() <= 1e-12 * m.injected);
    // Ids still map the arrays one to one onto 0..n.
    let mut ids: Vec<u32> = sim.particles().id.clone();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(k, &id)| id as usize == k));
    assert_eq!(count(&sim, Kind::Inlet), ROWS * LAYERS);
}

#[test]
fn buffer_configuration_errors_name_the_field() {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(1.0, 1.0), [true, false]).unwrap();
    let mut cfg = Config::new(domain, vec![water()]);
    cfg.buffers.push(Buffer { kind: BufferKind::Inlet, axis: 0, direction: 1.0, boundary: 0.5, length: 0.1, pressure: None, outlet_mode: OutletMode::default() });
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("buffers[0].axis") && err.contains("periodic"), "{err}");
    cfg.domain.periodic = [false, false];
    cfg.buffers[0].boundary = 0.05;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("buffers[0].boundary"), "{err}");
    cfg.buffers[0].boundary = 0.5;
    cfg.validate().unwrap();
    // Inlet particles need an inlet.
    cfg.buffers.clear();
    let mut p = Particles::<2>::with_len(2);
    for k in 0..2 {
        p.x[k] = VecD::<2>::new(0.3 + 0.1 * k as f64, 0.5);
        p.mass[k] = 1.0;
        p.rho[k] = 1000.0;
        p.h[k] = 0.1;
    }
    p.kind[1] = Kind::Inlet;
    let err = Simulation::new(cfg, p).err().expect("inlet particles without an inlet").to_string();
    assert!(err.contains("particles.kind[1]"), "{err}");
}

#[test]
fn skipped_particles_are_in_no_cell_and_no_neighbour_row() {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(1.0, 1.0), [true, false]).unwrap();
    let mut s: u64 = 99;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 1_000_000) as f64 / 1_000_000.0
    };
    let n = 600;
    let mut x: Vec<VecD<2>> = (0..n).map(|_| VecD::<2>::new(rnd(), rnd())).collect();
    let skip = |i: usize| i % 3 == 1;
    // A skipped particle's position is not even checked.
    x[1] = VecD::<2>::new(f64::NAN, 7.0);
    let cutoff = 0.08;
    let mut cells = CellList::new();
    cells.build_skipping(&domain, &x, cutoff, skip).unwrap();
    let kept: Vec<usize> = (0..n).filter(|&i| !skip(i)).collect();
    let skipped: Vec<u32> = (0..n).filter(|&i| skip(i)).map(|i| i as u32).collect();
    // Skipped particles come last in `order`, in index order.
    assert_eq!(&cells.order[kept.len()..], &skipped[..]);
    let mut nl = NeighborList::new();
    nl.build(&cells, &domain, &x, |_, _| cutoff);
    let xk: Vec<VecD<2>> = kept.iter().map(|&i| x[i]).collect();
    let brute = brute_force_neighbors(&domain, &xk, |_, _| cutoff);
    for (a, &i) in kept.iter().enumerate() {
        let mut row: Vec<u32> = nl.neighbors(i).to_vec();
        row.sort_unstable();
        let want: Vec<u32> = brute[a].iter().map(|&b| kept[b as usize] as u32).collect();
        assert_eq!(row, want, "row {i}");
    }
    for &i in &skipped {
        assert!(nl.neighbors(i as usize).is_empty());
    }
    // After a re-sort the skipped particles sit at the end and the list still describes the arrays.
    let sorted: Vec<VecD<2>> = cells.order.iter().map(|&k| x[k as usize]).collect();
    cells.apply_sort();
    nl.build(&cells, &domain, &sorted, |_, _| cutoff);
    for k in kept.len()..n {
        assert!(nl.neighbors(k).is_empty());
    }
    assert_eq!(nl.total_pairs(), brute.iter().map(Vec::len).sum::<usize>());
}

/// A duct periodic across (a plane flow, no walls) of `COLS` dx between an inlet at x < 0 and
/// an outlet at x > L, 8 dx wide on each lateral axis; the inlet at U, the fluid and the
/// outlet at `u0`, the fluid at pressure `p0` (its density from the Tait EOS), the outlet's
/// target pressure 0.
fn duct<const D: usize>(mode: OutletMode, u0: f64, p0: f64) -> Simulation<D>
where
    marangoni::Dim<D>: marangoni::DimOps,
{
    const SIDE: usize = 8;
    let (l, b) = (COLS as f64 * DX, LAYERS as f64 * DX);
    let margin = 3.0 * DX;
    let mut lo = VecD::<D>::zeros();
    let mut hi = VecD::<D>::from_element(SIDE as f64 * DX);
    lo[0] = -b - margin;
    hi[0] = l + b + margin;
    let mut periodic = [true; D];
    periodic[0] = false;
    let mut cfg = Config::new(Domain::new(lo, hi, periodic).unwrap(), vec![water()]);
    cfg.threads = 1;
    cfg.buffers.push(Buffer { kind: BufferKind::Inlet, axis: 0, direction: 1.0, boundary: 0.0, length: b, pressure: None, outlet_mode: mode });
    cfg.buffers.push(Buffer { kind: BufferKind::Outlet, axis: 0, direction: 1.0, boundary: l, length: b, pressure: None, outlet_mode: mode });
    cfg.reserve = 4 * SIDE.pow(D as u32 - 1) * LAYERS;
    let f = water();
    let bulk = f.rho0 * f.c0 * f.c0 / f.gamma;
    let rho_fluid = f.rho0 * (1.0 + p0 / bulk).powf(1.0 / f.gamma);
    let columns = COLS + 2 * LAYERS;
    let per_column = SIDE.pow(D as u32 - 1);
    let mut p = Particles::<D>::with_len(columns * per_column);
    for k in 0..columns * per_column {
        let (i, mut lat) = (k / per_column, k % per_column);
        let mut x = VecD::<D>::zeros();
        x[0] = (i as f64 - LAYERS as f64 + 0.5) * DX;
        for a in 1..D {
            x[a] = ((lat % SIDE) as f64 + 0.5) * DX;
            lat /= SIDE;
        }
        p.x[k] = x;
        p.kind[k] = if i < LAYERS {
            Kind::Inlet
        } else if i < LAYERS + COLS {
            Kind::Fluid
        } else {
            Kind::Outlet
        };
        p.v[k][0] = if p.kind[k] == Kind::Inlet { U } else { u0 };
        p.mass[k] = 1000.0 * DX.powi(D as i32);
        p.rho[k] = if p.kind[k] == Kind::Fluid { rho_fluid } else { 1000.0 };
        p.h[k] = 1.3 * DX;
    }
    Simulation::new(cfg, p).unwrap()
}

/// Largest |p| of the outlet particles, and the mean pressure of the fluid.
fn outlet_and_fluid_pressure<const D: usize>(sim: &Simulation<D>) -> (f64, f64)
where
    marangoni::Dim<D>: marangoni::DimOps,
{
    let p = sim.particles();
    let outlet = (0..p.len()).filter(|&i| p.kind[i] == Kind::Outlet).map(|i| p.p[i].abs()).fold(0.0, f64::max);
    let fluid: Vec<f64> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).map(|i| p.p[i]).collect();
    (outlet, fluid.iter().sum::<f64>() / fluid.len() as f64)
}

fn steady_flow_keeps_the_outlet_pressure<const D: usize>()
where
    marangoni::Dim<D>: marangoni::DimOps,
{
    // A uniform flow at the outlet's pressure is a steady state of the characteristic outlet
    // (the section mean equals its reference): the outlet stays at its pressure.
    let mut sim = duct::<D>(OutletMode::Characteristic, U, 0.0);
    let rho_c_u = 1000.0 * water().c0 * U;
    for _ in 0..150 {
        sim.step().unwrap();
    }
    let (outlet, fluid) = outlet_and_fluid_pressure(&sim);
    assert!(outlet < 1e-6 * rho_c_u && fluid.abs() < 1e-6 * rho_c_u, "{D}D: outlet |p| {outlet:e}, fluid mean p {fluid:e}");
    let m = sim.mass_balance();
    assert!(m.removed > 0.0 && m.residual().abs() <= 1e-12 * m.injected);
}

#[test]
fn characteristic_outlet_keeps_its_pressure_in_a_uniform_flow_2d() {
    steady_flow_keeps_the_outlet_pressure::<2>();
}

#[test]
fn characteristic_outlet_keeps_its_pressure_in_a_uniform_flow_3d() {
    steady_flow_keeps_the_outlet_pressure::<3>();
}

#[test]
fn characteristic_outlet_relaxes_the_start_up_level_of_a_duct_started_at_rest() {
    // The inlet starts the resting fluid impulsively: its wave (ρ c U, u = U) leaves through
    // the outlet, whose reference velocity started at the resting fluid's 0, so the duct
    // first stays at ρ c (U − u_ref) ≈ ρ c U. The reference relaxes toward U at
    // K = σ c / L, and the level must come back to the outlet pressure (0) within a few 1/K;
    // without the relaxation (σ = 0) it would stay at ρ c U.
    let mut sim = duct::<2>(OutletMode::Characteristic, 0.0, 0.0);
    let f = water();
    let (crossing, rho_c_u) = (COLS as f64 * DX / f.c0, f.rho0 * f.c0 * U);
    let (mut early, mut late, mut n_late) = (0.0, 0.0, 0);
    while sim.time() < 10.0 * crossing {
        sim.step().unwrap();
        let level = outlet_and_fluid_pressure(&sim).1;
        if (sim.time() - 1.5 * crossing).abs() < 0.5 * crossing {
            early = f64::max(early, level);
        }
        if sim.time() > 8.0 * crossing {
            (late, n_late) = (late + level, n_late + 1);
        }
    }
    late /= n_late as f64;
    eprintln!("start-up level {early:.3} Pa, last 2 L/c {late:.4} Pa (rho c U = {rho_c_u} Pa)");
    assert!(early > 0.5 * rho_c_u, "the start-up wave did not pressurise the duct: {early} Pa");
    assert!(late.abs() < 0.1 * rho_c_u, "mean fluid pressure {late} Pa over the last 2 L/c");
    let m = sim.mass_balance();
    assert!(m.residual().abs() <= 1e-12 * m.injected);
}

#[test]
fn outlet_memory_relaxes_once_per_time_and_interpolates() {
    let mut m = marangoni::buffers::OutletMemory::default();
    assert_eq!(m.reference_velocity(), None);
    // The first sample starts the reference at the flow's own velocity.
    assert_eq!(m.record(0.0, 1.0, 10.0, 1.0), 1.0);
    // Relaxed by rate × elapsed = 0.5 of the way.
    assert!((m.record(0.05, 3.0, 10.0, 1.0) - 2.0).abs() < 1e-12);
    // The same time again (rates recomputed between steps) replaces the sample and does not
    // relax again.
    assert!((m.record(0.05, 5.0, 10.0, 1.0) - 2.0).abs() < 1e-12);
    // Linear between samples, the end values outside them.
    assert!((m.at(0.025) - 3.0).abs() < 1e-12);
    assert_eq!(m.at(-1.0), 1.0);
    assert_eq!(m.at(9.0), 5.0);
    // A relaxation longer than the time constant lands on the sample, not beyond it.
    assert_eq!(m.record(1.0, 7.0, 10.0, 0.1), 7.0);
    // Samples older than `keep` go, but for the one that brackets now − keep.
    assert!((m.at(0.9) - (5.0 + 2.0 * (0.9 - 0.05) / 0.95)).abs() < 1e-12);
    m.record(2.0, 7.0, 10.0, 0.1);
    assert_eq!(m.at(0.9), 7.0);
}
