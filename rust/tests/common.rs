//! Set-up shared by the interface tests: neighbours of a 2D particle set (h = 1.3, support
//! 2.6) and the CSF colour and colour gradient on it.
use marangoni::config::Config;
use marangoni::eos::Tait;
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::{CellList, Domain, NeighborList};
use marangoni::particles::{Kind, Particles};
use marangoni::Real;
use marangoni::physics::surface_tension::{colour_gradient, smoothed_colour};
use marangoni::physics::Ctx;
use marangoni::VecD;

/// Cell list and neighbour list with the 2.6 support, and the fluids' EOS.
pub fn neighbours(p: &Particles<2>, cfg: &Config<2>, domain: &Domain<2>) -> (NeighborList, Vec<Tait>) {
    let mut cells = CellList::new();
    cells.build(domain, &p.x, 2.6).unwrap();
    let mut nl = NeighborList::new();
    nl.build(&cells, domain, &p.x, |_, _| 2.6);
    (nl, cfg.fluids.iter().map(Tait::new).collect())
}

/// Neighbours, then the smoothed colour and the colour gradient of the first interface,
/// written to `p.colour` and `p.normal`.
pub fn interface_fields(p: &mut Particles<2>, cfg: &Config<2>, domain: &Domain<2>) -> (NeighborList, Vec<Tait>) {
    let (nl, eos) = neighbours(p, cfg, domain);
    let mut colour = vec![0.0; p.len()];
    let mut normal = vec![VecD::<2>::zeros(); p.len()];
    {
        let ctx = Ctx { p, nbrs: &nl, domain, cfg, eos: &eos, wall_pressure: &[] };
        smoothed_colour::<CubicSpline, 2>(&ctx, &cfg.interfaces[0], &mut colour);
    }
    p.colour = colour;
    {
        let ctx = Ctx { p, nbrs: &nl, domain, cfg, eos: &eos, wall_pressure: &[] };
        colour_gradient::<CubicSpline, 2>(&ctx, &p.colour, &mut normal, None, false);
    }
    p.normal = normal;
    (nl, eos)
}

/// A periodic n×n lattice (dx = 1, cell centres, h = 1.3) of fluid particles; mass and
/// density are left to the caller.
pub fn periodic_lattice(n: usize) -> (Domain<2>, Particles<2>) {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(n as Real, n as Real), [true, true]).unwrap();
    let mut p = Particles::<2>::with_len(n * n);
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            p.x[k] = VecD::<2>::new(i as Real + 0.5, j as Real + 0.5);
            p.h[k] = 1.3;
            p.kind[k] = Kind::Fluid;
        }
    }
    (domain, p)
}
