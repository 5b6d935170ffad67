//! The interface passes on a disordered two-phase arrangement beside a wall: the smoothed
//! colour equals its definition (the bulk's shortcut, c̄ = c where every fluid neighbour shares
//! c, must not change a value), and the colour-gradient pass gives the same n with or without
//! ∇T, ∇T only in the band, and there ∇T exact for a linear field (Bonet & Lok correction).
use crate::common::neighbours;
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::kernel::{CubicSpline, Kernel};
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::physics::surface_tension::{colour_gradient, smoothed_colour};
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

const NX: usize = 40;
const NY: usize = 30;
/// Wall rows below y = 0.
const WALL_ROWS: usize = 3;
const GRAD_T: (Real, Real) = (0.3, -1.7);

fn fluid(name: &str) -> FluidProps {
    FluidProps { name: name.into(), rho0: 1.0, c0: 10.0, gamma: 1.0, mu: 0.0, p_background: 0.0, thermal: None }
}

/// A lattice jittered by up to ±0.2 (a fixed pseudo-random sequence), a wavy interface at
/// y ≈ 15, three wall rows at the bottom (periodic in x), T linear.
fn scene() -> (Particles<2>, Config<2>, Domain<2>) {
    let domain = Domain::new(VecD::<2>::new(0.0, -(WALL_ROWS as Real)), VecD::<2>::new(NX as Real, NY as Real), [true, false]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid("below"), fluid("above")]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: 0.0, t_ref: 0.0 }];
    let n = NX * (NY + WALL_ROWS);
    let mut p = Particles::<2>::with_len(n);
    let mut seed: u64 = 12345;
    let mut jitter = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as Real / (1u64 << 53) as Real - 0.5) * 0.4
    };
    for row in 0..NY + WALL_ROWS {
        for col in 0..NX {
            let k = row * NX + col;
            let y = row as Real - WALL_ROWS as Real + 0.5;
            let wall = row < WALL_ROWS;
            let x = VecD::<2>::new(col as Real + 0.5, y);
            p.x[k] = if wall { x } else { x + VecD::<2>::new(jitter(), jitter()) };
            p.kind[k] = if wall { Kind::Wall } else { Kind::Fluid };
            let above = p.x[k][1] > 15.0 + 2.0 * (p.x[k][0] * std::f64::consts::TAU / NX as Real).sin();
            p.phase[k] = (!wall && above) as u32;
            p.rho[k] = 1.0;
            p.mass[k] = 1.0;
            p.h[k] = 1.3;
            p.temperature[k] = 300.0 + GRAD_T.0 * p.x[k][0] + GRAD_T.1 * p.x[k][1];
        }
    }
    (p, cfg, domain)
}

#[test]
fn smoothed_colour_matches_its_definition_bulk_and_band() {
    let (p, cfg, domain) = scene();
    let (nl, eos) = neighbours(&p, &cfg, &domain);
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let mut colour = vec![0.0; p.len()];
    smoothed_colour::<CubicSpline, 2>(&ctx, &cfg.interfaces[0], &mut colour);
    let c = |j: usize| if p.phase[j] == 1 { 1.0 } else { 0.0 };
    let (mut band, mut bulk) = (0, 0);
    for (i, &ci) in colour.iter().enumerate() {
        // Paper eq 12 with the Shepard denominator, summed over every particle in reach.
        let (mut s, mut norm) = (0.0, 0.0);
        for j in 0..p.len() {
            let r = domain.min_image(p.x[i] - p.x[j]).norm();
            if p.kind[j] != Kind::Fluid || r >= 2.6 || (j == i && p.kind[i] != Kind::Fluid) {
                continue;
            }
            let w = p.mass[j] / p.rho[j] * <CubicSpline as Kernel<2>>::w(r, p.h[i]);
            s += c(j) * w;
            norm += w;
        }
        let expected = if norm > 0.0 { s / norm } else { c(i) };
        assert!((ci - expected).abs() < 1e-12, "particle {i}: {ci} against {expected}");
        if p.kind[i] == Kind::Fluid {
            if ci > 0.0 && ci < 1.0 {
                band += 1;
            } else {
                bulk += 1;
            }
        }
    }
    assert!(band > 2 * NX && bulk > 10 * NX, "band {band}, bulk {bulk}: the scene should have both");
}

#[test]
fn colour_gradient_with_temperature_keeps_n_and_is_exact_for_linear_t_in_the_band() {
    let (mut p, cfg, domain) = scene();
    let (nl, eos) = neighbours(&p, &cfg, &domain);
    let mut colour = vec![0.0; p.len()];
    {
        let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
        smoothed_colour::<CubicSpline, 2>(&ctx, &cfg.interfaces[0], &mut colour);
    }
    p.colour = colour;
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    let mut n_plain = vec![VecD::<2>::zeros(); p.len()];
    colour_gradient::<CubicSpline, 2>(&ctx, &p.colour, &mut n_plain, None, false);
    let mut n = vec![VecD::<2>::zeros(); p.len()];
    let mut gt = vec![VecD::<2>::zeros(); p.len()];
    colour_gradient::<CubicSpline, 2>(&ctx, &p.colour, &mut n, Some(&mut gt), false);
    let exact = VecD::<2>::new(GRAD_T.0, GRAD_T.1);
    let mut checked = 0;
    for i in 0..p.len() {
        assert!((n[i] - n_plain[i]).norm() <= 1e-12 * (1.0 + n_plain[i].norm()), "particle {i}: n {:?} against {:?}", n[i], n_plain[i]);
        if n[i] == VecD::<2>::zeros() {
            assert_eq!(gt[i], VecD::<2>::zeros(), "particle {i}: ∇T outside the band");
        } else if p.kind[i] == Kind::Fluid && p.x[i][0] > 3.0 && p.x[i][0] < NX as Real - 3.0 {
            // Away from the periodic seam (where the linear T jumps) the corrected gradient is
            // exact, beside the wall too (its particles carry the same linear T).
            assert!((gt[i] - exact).norm() < 1e-9, "particle {i}: ∇T {:?} against {exact:?}", gt[i]);
            checked += 1;
        }
    }
    assert!(checked > 2 * NX, "only {checked} band particles checked");
}
