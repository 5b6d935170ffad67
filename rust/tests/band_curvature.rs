//! The across-band curvature average: on a lattice circle, eq 16's curvature is one-sided at
//! both edges of the band, and the density-scaled CSF (all of the force on the heavy side at
//! a large density ratio) then sums to more than the 2πσ a closed circle must feel. Three
//! sweeps of `band_curvature` bring the sum back within 2 %; with equal densities the sum
//! was right before and stays so.
use crate::common::interface_fields;
use marangoni::config::{Config, FluidProps, Interface};
use marangoni::kernel::CubicSpline;
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::physics::surface_tension::{band_curvature, curvature};
use marangoni::physics::Ctx;
use marangoni::{Real, VecD};

const N: usize = 60;
const R: Real = 15.0;

fn fluid(name: &str, rho0: Real) -> FluidProps {
    FluidProps { name: name.into(), rho0, c0: 10.0, gamma: 1.0, mu: 0.0, p_background: 0.0, thermal: None }
}

/// Σ_i V_i (ρ_i/ρ̄) κ_i n_i·r̂_i / 2π over the band of a circle of radius R = 15 dx: the
/// density-scaled CSF's radial force on the drop in units of σ (exact: −1).
fn radial_force(ratio: Real, passes: usize) -> Real {
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(N as Real, N as Real), [true, true]).unwrap();
    let mut cfg = Config::new(domain.clone(), vec![fluid("out", 1.0), fluid("drop", ratio)]);
    cfg.interfaces = vec![Interface { a: 0, b: 1, sigma: 1.0, dsigma_dt: 0.0, t_ref: 0.0 }];
    let mut p = Particles::<2>::with_len(N * N);
    let c = VecD::<2>::new(N as Real / 2.0, N as Real / 2.0);
    for i in 0..N {
        for j in 0..N {
            let k = i * N + j;
            p.x[k] = VecD::<2>::new(i as Real + 0.5, j as Real + 0.5);
            let inside = (p.x[k] - c).norm() < R;
            p.phase[k] = inside as u32;
            p.rho[k] = if inside { ratio } else { 1.0 };
            p.mass[k] = p.rho[k];
            p.h[k] = 1.3;
            p.kind[k] = Kind::Fluid;
        }
    }
    let (nl, eos) = interface_fields(&mut p, &cfg, &domain);
    let mut kappa = vec![0.0; p.len()];
    let ctx = Ctx { p: &p, nbrs: &nl, domain: &domain, cfg: &cfg, eos: &eos, wall_pressure: &[] };
    curvature::<CubicSpline, 2>(&ctx, &p.normal, cfg.csf_threshold, &mut kappa);
    let (mut scratch, mut weights) = (Vec::new(), Vec::new());
    band_curvature::<CubicSpline, 2>(&ctx, &p.normal, cfg.csf_threshold, passes, &mut kappa, &mut scratch, &mut weights);
    let rho_mean = 0.5 * (1.0 + ratio);
    let mut f = 0.0;
    for (k, kap) in kappa.iter().enumerate() {
        let d = p.x[k] - c;
        let rhat = d / d.norm().max(1e-12);
        f += (p.mass[k] / p.rho[k]) * (p.rho[k] / rho_mean) * kap * p.normal[k].dot(&rhat);
    }
    f / (2.0 * std::f64::consts::PI)
}

#[test]
fn density_scaled_force_on_a_heavy_circle_is_two_pi_sigma_after_the_band_average() {
    let raw = radial_force(1000.0, 0);
    assert!(raw < -1.10, "eq 16 alone over-loads the heavy side: {raw}");
    let smoothed = radial_force(1000.0, 3);
    assert!((smoothed + 1.0).abs() < 0.02, "three sweeps: {smoothed}");
    let before = radial_force(1.0, 0);
    let after = radial_force(1.0, 3);
    assert!((before + 1.0).abs() < 0.04 && (after - before).abs() < 2e-3, "ratio 1: {before} -> {after}");
}
