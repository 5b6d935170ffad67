//! The wall pressure each phase sees (`extrapolate_wall_pressure_by_phase`): where an
//! interface meets a wall, each phase's wall pressure is its own, and a phase with no
//! particle in reach falls back to the mixed extrapolation.
use crate::common::neighbours;
use marangoni::boundary::{extrapolate_wall_pressure_by_phase, extrapolate_walls};
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

const NX: usize = 40;
const NY: usize = 12;
const WALL_ROWS: usize = 3;
/// Phase 0 left of x = 20 at pressure P[0], phase 1 right of it at P[1]: a Laplace jump
/// across a vertical interface that ends on the wall.
const P: [Real; 2] = [1.0, 3.0];

fn fluid(name: &str) -> FluidProps {
    FluidProps { name: name.into(), rho0: 1.0, c0: 10.0, gamma: 1.0, mu: 0.0, p_background: 0.0, thermal: None }
}

#[test]
fn each_phase_sees_its_own_wall_pressure_at_a_contact_line() {
    let domain = Domain::new(VecD::<2>::new(0.0, -(WALL_ROWS as Real)), VecD::<2>::new(NX as Real, NY as Real), [false, false]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid("left"), fluid("right")]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: 0.0, t_ref: 0.0 }];
    let n = NX * (NY + WALL_ROWS);
    let mut p = Particles::<2>::with_len(n);
    for row in 0..NY + WALL_ROWS {
        for col in 0..NX {
            let k = row * NX + col;
            p.x[k] = VecD::<2>::new(col as Real + 0.5, row as Real - WALL_ROWS as Real + 0.5);
            let wall = row < WALL_ROWS;
            p.kind[k] = if wall { Kind::Wall } else { Kind::Fluid };
            p.phase[k] = (p.x[k][0] > 20.0) as u32;
            p.p[k] = if wall { 0.0 } else { P[p.phase[k] as usize] };
            p.rho[k] = 1.0;
            p.mass[k] = 1.0;
            p.h[k] = 1.3;
        }
    }
    let (nl, eos) = neighbours(&p, &cfg, &domain);
    let (mut wp, mut wr, mut vg) = (vec![0.0; n], vec![0.0; n], vec![VecD::<2>::zeros(); n]);
    extrapolate_walls::<CubicSpline, 2>(&Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, &mut wp, &mut wr, &mut vg);
    for (k, &pw) in wp.iter().enumerate() {
        if p.kind[k] == Kind::Wall {
            p.p[k] = pw;
        }
    }
    let mut by_phase = Vec::new();
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    extrapolate_wall_pressure_by_phase::<CubicSpline, 2>(&ctx, &mut by_phase);
    assert_eq!(by_phase.len(), 2 * n);
    let (mut mixed_seen, mut fallback_seen) = (false, false);
    for k in (0..n).filter(|&k| p.kind[k] == Kind::Wall) {
        let (x, mixed) = (p.x[k][0], p.p[k]);
        let (p0, p1) = (by_phase[2 * k], by_phase[2 * k + 1]);
        if (x - 20.0).abs() < 1.0 && p.x[k][1] > -1.0 {
            // Both phases in reach: the mixed value lies strictly between, each phase's is its own.
            assert!(mixed > P[0] + 0.1 && mixed < P[1] - 0.1, "x = {x}: mixed {mixed}");
            mixed_seen = true;
        }
        for (ph, pk) in [(0usize, p0), (1, p1)] {
            let in_reach = (0..n).any(|f| p.kind[f] == Kind::Fluid && p.phase[f] as usize == ph && (p.x[f] - p.x[k]).norm() < 2.6);
            let want = if in_reach { P[ph] } else { mixed };
            assert!((pk - want).abs() < 1e-12, "wall x = {x}, y = {}: phase {ph} sees {pk}, expected {want}", p.x[k][1]);
            fallback_seen |= !in_reach;
        }
    }
    assert!(mixed_seen && fallback_seen);
}
