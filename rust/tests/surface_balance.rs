//! The closed-interface balance of the CSF force: the net force goes, as a normal traction (or a
//! uniform one), a flat band takes the uniform one, a band touching a wall is left alone.
use marangoni::config::{Config, FluidProps};
use marangoni::eos::Tait;
use marangoni::neighbors::{CellList, Domain, NeighborList};
use marangoni::particles::{Kind, Particles};
use marangoni::physics::surface_tension::balance_closed_interface;
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

fn fluid() -> FluidProps {
    FluidProps { name: "f".into(), rho0: 1.0, c0: 10.0, gamma: 7.0, mu: 0.1, p_background: 0.0, thermal: None }
}

/// A periodic 16×16 lattice (dx = 1); particles on a ring of radius 4 carry a radial surface
/// acceleration with a spurious bias `bias` along x, |n| varying around the ring; particle
/// `wall` (if any) is made a wall particle next to the ring.
fn balanced(bias: Real, wall: Option<usize>, normal: bool) -> (Option<VecD<2>>, Particles<2>, Vec<VecD<2>>, Vec<VecD<2>>) {
    balanced_band(bias, wall, normal, |r| r.norm() - 4.0, |r| r / r.norm())
}

/// As [`balanced`], for the band |d(r)| < 1 with outward normal `nh(r)`, r relative to (8, 8).
fn balanced_band(bias: Real, wall: Option<usize>, normal: bool, d: impl Fn(VecD<2>) -> Real, nh: impl Fn(VecD<2>) -> VecD<2>) -> (Option<VecD<2>>, Particles<2>, Vec<VecD<2>>, Vec<VecD<2>>) {
    let n = 16;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(n as Real, n as Real), [true, true]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid()]);
    cfg.csf_balance_normal = normal;
    let mut p = Particles::<2>::with_len(n * n);
    let c = VecD::<2>::new(8.0, 8.0);
    let mut a = vec![VecD::<2>::zeros(); n * n];
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            p.x[k] = VecD::<2>::new(i as Real + 0.5, j as Real + 0.5);
            p.mass[k] = 1.0 + 0.1 * (k % 3) as Real;
            p.rho[k] = 1.0 + 0.01 * (k % 5) as Real;
            p.h[k] = 1.3;
            p.kind[k] = Kind::Fluid;
            let r = p.x[k] - c;
            if d(r).abs() < 1.0 {
                let nh = nh(r);
                p.normal[k] = -nh * (0.3 + 0.1 * nh[1]);
                a[k] = -nh * 2.0 + VecD::<2>::new(bias * (1.0 + nh[0]), 0.0);
            }
        }
    }
    if let Some(w) = wall {
        p.kind[w] = Kind::Wall;
    }
    let mut cells = CellList::new();
    cells.build(&domain, &p.x, 2.6).unwrap();
    let mut nl = NeighborList::new();
    nl.build(&cells, &domain, &p.x, |_, _| 2.6);
    let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
    let before = a.clone();
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let f = balance_closed_interface::<2>(&ctx, &mut a);
    (f, p, before, a)
}

fn net(p: &Particles<2>, a: &[VecD<2>]) -> VecD<2> {
    (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).map(|i| a[i] * p.mass[i]).sum()
}

#[test]
fn the_net_force_of_a_closed_interface_is_removed_in_proportion_to_the_delta() {
    let (f, p, before, after) = balanced(0.05, None, false);
    let f = f.expect("a closed interface is balanced");
    assert!((f - net(&p, &before)).norm() < 1e-12, "returns the removed force");
    assert!(f.norm() > 1.0, "the set-up has a net force to remove: {f:?}");
    assert!(net(&p, &after).norm() < 1e-12 * f.norm(), "net force left: {:?}", net(&p, &after));
    // the correction is a uniform traction over the band: per unit delta-volume it is the same
    let mut shift = None;
    for i in 0..p.len() {
        if before[i] != VecD::<2>::zeros() {
            let s = (before[i] - after[i]) * p.rho[i] / p.normal[i].norm();
            let s0 = *shift.get_or_insert(s);
            assert!((s - s0).norm() < 1e-12, "non-uniform traction at {i}");
        } else {
            assert_eq!(after[i], VecD::<2>::zeros(), "a particle without surface force got one");
        }
    }
}

#[test]
fn a_band_that_touches_a_wall_is_left_alone() {
    // particle (4, 8) sits one dx inside the ring of radius 4 about (8, 8): its neighbours
    // on the ring now see a wall
    let (f, _, before, after) = balanced(0.05, Some(4 * 16 + 8), true);
    assert!(f.is_none());
    assert_eq!(before, after);
}

#[test]
fn the_normal_balance_removes_the_net_force_along_the_normals_only() {
    let (f, p, before, after) = balanced(0.05, None, true);
    let f = f.expect("a closed interface is balanced");
    assert!(f.norm() > 1.0, "the set-up has a net force to remove: {f:?}");
    assert!(net(&p, &after).norm() < 1e-12 * f.norm(), "net force left: {:?}", net(&p, &after));
    // no tangential part: the correction of every band particle is parallel to its normal
    let mut largest: Real = 0.0;
    for i in 0..p.len() {
        let da = before[i] - after[i];
        if before[i] == VecD::<2>::zeros() {
            assert_eq!(after[i], VecD::<2>::zeros(), "a particle without surface force got one");
            continue;
        }
        let n = p.normal[i] / p.normal[i].norm();
        assert!((da[0] * n[1] - da[1] * n[0]).abs() < 1e-12 * da.norm().max(1e-300), "tangential correction at {i}: {da:?}");
        largest = largest.max(da.norm());
    }
    assert!(largest > 0.0);
}

#[test]
fn a_flat_band_takes_the_uniform_balance() {
    // two flat bands (y = 4 and y = 12): every normal is ±y, so a net force along x cannot be
    // taken out along the normals; the uniform traction is used
    let flat = |r: VecD<2>| r[1].abs() - 4.0;
    let up = |r: VecD<2>| VecD::<2>::new(0.0, r[1].signum());
    let (f, p, _, after) = balanced_band(0.05, None, true, flat, up);
    let f = f.expect("the bands are closed by periodicity");
    assert!(f[0].abs() > 0.1, "a net force along the bands: {f:?}");
    assert!(net(&p, &after).norm() < 1e-12 * f.norm());
    let (_, _, _, uniform) = balanced_band(0.05, None, false, flat, up);
    for i in 0..p.len() {
        assert!((after[i] - uniform[i]).norm() < 1e-14, "particle {i}: {:?} against {:?}", after[i], uniform[i]);
    }
}
