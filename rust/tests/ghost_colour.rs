//! The wetting walls' colour as the interface's continuation at the contact angle
//! (`ghost_wall_colour`): a straight interface meeting the wall at θ is continued into the
//! wall particles, so the fluid's colour gradient beside the wall, taken over the whole
//! support, points along the contact-angle normal as it does away from the wall.
use crate::common::neighbours;
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::{CellList, Domain};
use marangoni::particles::{Kind, Particles};
use marangoni::physics::surface_tension::colour_gradient;
use marangoni::physics::wetting::ghost_wall_colour;
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

const NX: usize = 48;
const NY: usize = 14;
const WALL_ROWS: usize = 3;
const X_LINE: Real = 24.3;

fn fluid(name: &str) -> FluidProps {
    FluidProps { name: name.into(), rho0: 1.0, c0: 10.0, gamma: 1.0, mu: 0.0, p_background: 0.0, thermal: None }
}

/// The smoothed colour of a straight interface through (X_LINE, 0) whose normal into the
/// colour-1 fluid is `n`: a tanh profile one spacing wide, curved across the band as the
/// kernel-smoothed colour is.
fn colour_at(x: &VecD<2>, n: &VecD<2>) -> Real {
    0.5 * (1.0 + ((x - VecD::<2>::new(X_LINE, 0.0)).dot(n)).tanh())
}

/// Errors of the wall colour and of the first fluid rows' normals for an interface meeting the
/// wall (y = 0, wall particles below) at `theta_deg` through colour 1: (largest wall-colour
/// error, ghost; the same for the copy of the nearest fluid row, the zero-normal-derivative
/// colour; largest normal-direction error in degrees of the band's particles in the two rows
/// beside the wall with the ghost colour and the whole support; the same one-sided, the wall
/// left out with the first-order correction; the same in two rows far from the wall).
fn measure(theta_deg: Real) -> [Real; 6] {
    let theta = theta_deg.to_radians();
    let n_theta = VecD::<2>::new(theta.sin(), -theta.cos());
    // The colour-1 side of a periodic box also has a second interface; it is kept far away
    // (the flat part x > X_LINE + 16 is levelled off to 1 by the tanh), and only particles
    // within 6 of the line are measured.
    let domain = Domain::new(VecD::<2>::new(0.0, -(WALL_ROWS as Real)), VecD::<2>::new(NX as Real, NY as Real), [true, false]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid("a"), fluid("b")]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: 0.0, t_ref: 0.0 }];
    let n = NX * (NY + WALL_ROWS);
    let mut p = Particles::<2>::with_len(n);
    let mut exact = vec![0.0; n];
    for row in 0..NY + WALL_ROWS {
        for col in 0..NX {
            let k = row * NX + col;
            p.x[k] = VecD::<2>::new(col as Real + 0.5, row as Real - WALL_ROWS as Real + 0.5);
            exact[k] = colour_at(&p.x[k], &n_theta);
            if p.x[k][1] < 0.0 {
                p.kind[k] = Kind::Wall;
                p.contact_angle0[k] = theta;
                p.wall_normal[k] = VecD::<2>::new(0.0, 1.0);
            } else {
                p.kind[k] = Kind::Fluid;
                p.phase[k] = (exact[k] > 0.5) as u32;
            }
            p.rho[k] = 1.0;
            p.mass[k] = 1.0;
            p.h[k] = 1.3;
        }
    }
    let near = |k: usize| (p.x[k][0] - X_LINE - p.x[k][1] * theta.cos() / theta.sin()).abs() < 6.0;
    let (nl, eos) = neighbours(&p, &cfg, &domain);
    let mut cells = CellList::new();
    cells.build(&domain, &p.x, 2.6).unwrap();
    // Fluid: the exact colour; walls: the copy of the fluid above (the Shepard colour's
    // zero normal derivative), then the ghost.
    let mut copied = exact.clone();
    for k in (0..n).filter(|&k| p.kind[k] == Kind::Wall) {
        copied[k] = colour_at(&VecD::<2>::new(p.x[k][0], 0.5), &n_theta);
    }
    let mut ghost = copied.clone();
    let mut scratch = Vec::new();
    let mut ghost_n = vec![VecD::<2>::zeros(); n];
    ghost_wall_colour::<CubicSpline, 2>(&Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, &cells, &mut ghost, &mut ghost_n, &mut scratch);
    // The continued normal of a straight interface is its own: worst direction error, in
    // degrees, over the wall particles with a normal of at least 0.4 of the profile's peak (the band).
    let wall_normal_err = (0..n)
        .filter(|&k| p.kind[k] == Kind::Wall && near(k) && ghost_n[k].norm() > 0.4 * 0.5)
        .map(|k| ghost_n[k].normalize().dot(&n_theta).clamp(-1.0, 1.0).acos().to_degrees())
        .fold(0.0, Real::max);
    // Wall particles the fluid reads: within the support (2.6) of the first row (y = 0.5).
    let read = |k: usize| p.kind[k] == Kind::Wall && p.x[k][1] > 0.5 - 2.6 && near(k);
    let worst = |c: &[Real]| (0..n).filter(|&k| read(k)).map(|k| (c[k] - exact[k]).abs()).fold(0.0, Real::max);
    let angle = |c: &[Real], one_sided: bool, rows: (Real, Real)| -> Real {
        let mut normal = vec![VecD::<2>::zeros(); n];
        colour_gradient::<CubicSpline, 2>(&Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] }, c, &mut normal, None, one_sided);
        (0..n)
            .filter(|&k| p.kind[k] == Kind::Fluid && p.x[k][1] > rows.0 && p.x[k][1] < rows.1 && near(k) && (exact[k] - 0.5).abs() < 0.4)
            .map(|k| normal[k].normalize().dot(&n_theta).clamp(-1.0, 1.0).acos().to_degrees())
            .fold(0.0, Real::max)
    };
    [worst(&ghost), worst(&copied), angle(&ghost, false, (0.0, 2.0)), angle(&copied, true, (0.0, 2.0)), angle(&ghost, false, (7.0, 9.0)), wall_normal_err]
}

fn theta_is_steep(theta_deg: Real) -> bool {
    (60.0..=120.0).contains(&theta_deg)
}

#[test]
fn a_straight_interface_continues_into_the_wall_at_the_contact_angle() {
    for theta in [45.0, 60.0, 90.0, 120.0, 135.0] {
        let [e_ghost, e_copy, n_ghost, n_one_sided, n_bulk, n_wall] = measure(theta);
        let msg = format!("theta {theta}: wall colour error ghost {e_ghost:.4} (copy {e_copy:.4}); normal error beside the wall ghost {n_ghost:.2} deg, one-sided {n_one_sided:.2} deg, bulk {n_bulk:.2} deg; wall normals {n_wall:.2} deg");
        // Measured: ghost ≤ 0.026 and ≤ 0.65° (the quadratic fit's error on the tanh
        // profile); one-sided 9–18°; the bulk 0–0.13°.
        assert!(e_ghost < 0.05, "{msg}");
        assert!(n_ghost < 1.5, "{msg}");
        assert!(n_one_sided > 5.0, "the measure no longer separates the two: {msg}");
        // Wall normals (the fit's gradient at x*, taken 2d cot θ along the wall): measured
        // 0.3–0.7° at 60–120°, 4.0–4.5° at 45° and 135°, where x* lies twice as far.
        let wall_tol = if theta_is_steep(theta) { 1.5 } else { 6.0 };
        assert!(n_wall < wall_tol, "{msg}");
    }
}
