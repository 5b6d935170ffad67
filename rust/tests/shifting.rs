//! Particle shifting: direction, interface restriction, temperature transport, configuration.
use marangoni::config::{Config, FluidProps, ParticleShifting};
use marangoni::eos::Tait;
use marangoni::kernel::{CubicSpline, Kernel};
use marangoni::neighbors::{CellList, Domain, NeighborList};
use marangoni::physics::shifting::shift_displacements;
use marangoni::physics::Ctx;
use crate::common::periodic_lattice;
use marangoni::{Real, VecD};

fn fluid() -> FluidProps {
    FluidProps { name: "f".into(), rho0: 1000.0, c0: 1.0, gamma: 7.0, mu: 1e-3, p_background: 0.0, thermal: None }
}

/// A periodic n×n lattice (dx = 1) with particle `moved` displaced by `offset`, T = x + 2y,
/// and the shift of every particle.
fn shifts(coef: ParticleShifting, offset: VecD<2>, normal: Option<VecD<2>>) -> (usize, Vec<(VecD<2>, Real)>) {
    let n = 12;
    let (domain, mut p) = periodic_lattice(n);
    let cfg = Config::new(domain.clone(), vec![fluid()]);
    p.mass.fill(1000.0);
    let moved = 6 * n + 6;
    p.x[moved] += offset;
    for k in 0..n * n {
        // Number density (Hu & Adams 2006), which the shift reads as ρ.
        let s: Real = (0..n * n).map(|j| <CubicSpline as Kernel<2>>::w(domain.min_image(p.x[k] - p.x[j]).norm(), 1.3)).sum::<Real>();
        p.rho[k] = 1000.0 * s;
        p.temperature[k] = p.x[k][0] + 2.0 * p.x[k][1];
    }
    let mut cells = CellList::new();
    cells.build(&domain, &p.x, 2.6).unwrap();
    let mut nl = NeighborList::new();
    nl.build(&cells, &domain, &p.x, |_, _| 2.6);
    let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
    let normals: Vec<VecD<2>> = (0..n * n).map(|_| normal.unwrap_or_else(VecD::<2>::zeros)).collect();
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let mut out = vec![(VecD::<2>::zeros(), 0.0); n * n];
    shift_displacements::<CubicSpline, 2>(&ctx, coef, normal.map(|_| (&normals[..], 1e-4)), true, &mut out);
    (moved, out)
}

#[test]
fn a_displaced_particle_is_shifted_back_toward_its_site() {
    let offset = VecD::<2>::new(0.15, -0.1);
    for coef in [ParticleShifting { density_gradient: 1.0, concentration: 0.0 }, ParticleShifting { density_gradient: 0.0, concentration: 0.01 }] {
        let (k, out) = shifts(coef, offset, None);
        let dr = out[k].0;
        assert!(dr.dot(&offset) < 0.0 && dr.norm() < 0.2, "{coef:?}: shift {dr:?} for offset {offset:?}");
        // First-order transport of the linear T = x + 2y (uncorrected SPH gradient: a few % off
        // around the displaced particle).
        assert!((out[k].1 - (dr[0] + 2.0 * dr[1])).abs() < 0.05 * 5f64.sqrt() * dr.norm(), "{coef:?}: dT {} for {dr:?}", out[k].1);
    }
    // On the undisturbed lattice nothing moves.
    let (_, out) = shifts(ParticleShifting { density_gradient: 1.0, concentration: 0.01 }, VecD::<2>::zeros(), None);
    assert!(out.iter().all(|(dr, _)| dr.norm() < 1e-12));
}

#[test]
fn at_an_interface_only_the_tangential_part_is_kept() {
    let offset = VecD::<2>::new(0.15, -0.1);
    let (k, out) = shifts(ParticleShifting { density_gradient: 1.0, concentration: 0.01 }, offset, Some(VecD::<2>::new(0.0, 3.0)));
    let dr = out[k].0;
    assert!(dr[1].abs() < 1e-15 && dr[0] < 0.0, "shift {dr:?}");
}

#[test]
fn bad_shifting_weights_are_refused_with_the_field_named() {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(1.0, 1.0), [false, false]).unwrap();
    let mut cfg = Config::new(domain, vec![fluid()]);
    cfg.particle_shifting = Some(ParticleShifting { density_gradient: 2.0, concentration: 0.0 });
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("particle_shifting.density_gradient"), "{err}");
    cfg.particle_shifting = Some(ParticleShifting { density_gradient: 1.0, concentration: -0.1 });
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("particle_shifting.concentration"), "{err}");
    cfg.particle_shifting = Some(ParticleShifting { density_gradient: 1.0, concentration: 0.0 });
    cfg.advection = false;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("particle_shifting") && err.contains("advection"), "{err}");
    cfg.advection = true;
    cfg.validate().unwrap();
}
