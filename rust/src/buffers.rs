//! Inflow and outflow buffer zones: open boundaries of the kind of Lastiwka, Basa & Quinlan
//! (2009, Int. J. Numer. Meth. Fluids 61, 709) and Federico, Marrone, Colagrossi, Aristodemo &
//! Antuono (2012, Eur. J. Mech. B/Fluids 34, 35).
//!
//! A buffer is a slab of `length` ≥ kernel support next to the fluid, filled with particles
//! that complete the kernel support of the fluid near the open boundary. Buffer particles are
//! neighbours in every fluid sum but are never integrated by the momentum equation:
//!
//! - **Inlet** particles move with their prescribed velocity (the profile is set per particle
//!   when the scene is built: uniform, parabolic, ...), keep their phase and temperature, and
//!   take the pressure of the fluid in front of them (zero normal gradient, as Federico et al.
//!   2012 do at the inflow, see [`extrapolate_inlet_pressure`]). When one crosses the plane
//!   into the fluid it becomes a fluid particle, and a copy of it is placed one buffer length
//!   upstream, in a parked slot: each row of the inlet stays a lattice row of spacing dx.
//! - **Outlet**: a fluid particle that crosses the outlet plane becomes an outlet particle. It
//!   moves along the outflow with the fluid's streamwise velocity extrapolated with zero
//!   gradient (Federico et al. 2012's outflow) and, by default, the pressure of a
//!   characteristic condition that lets sound waves leave and refers the flow to the outlet
//!   pressure, or else holds that pressure ([`extrapolate_outlet`]); past the end of the
//!   buffer it is parked.
//!
//! Parked slots are in no cell (see [`crate::neighbors::CellList::build_skipping`]), so no
//! pass sees them. The slots are allocated at start-up (`Config::reserve`); should the inlet
//! run out, more are appended here, between steps, never inside a parallel pass.
//!
//! Every crossing moves a whole particle mass between the buffer and fluid counts, so
//! `injected = removed + (fluid mass − initial fluid mass)` holds to round-off by construction.
use crate::config::{Buffer, BufferKind, Config, OutletMode};
use crate::dim::{Dim, DimOps};
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::particles::{Kind, Particles};
use crate::physics::{ordered_sum, Ctx, MIN_ROWS};
use crate::Real;
use rayon::prelude::*;
use std::collections::VecDeque;

/// σ of the characteristic outlet's relaxation K = σ c (1 − M²) / L ([`extrapolate_outlet`]).
/// Measured (docs/validation.md): σ = 0.25 / 0.5 / 1 / 2 reflect +0.03 / +0.02 / −0.04 /
/// −0.09 of a 4 dx sound pulse (+0.03 / −0.04 / −0.09 / −0.17 of an 8 dx one); a channel
/// started at rest, which its inlet's start-up wave pressurises by ρcU, is back at its
/// level after 10 L/c from σ = 0.5 on (0.25 still holds 1 % of density then).
pub const OUTLET_SIGMA: Real = 0.5;

/// Mass that crossed the buffer planes in one transition sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Crossings {
    /// Mass of inlet particles that joined the fluid.
    pub injected: Real,
    /// Mass of fluid particles that entered the outlet.
    pub removed: Real,
    /// Whether particles were spawned or parked (the neighbour list must be rebuilt).
    pub respawned: bool,
}

/// Index lists reused from step to step, so the sweep does not allocate once warm.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    free: Vec<u32>,
    crossed: Vec<u32>,
}

/// The inlet and the outlet of a configuration, if any.
pub fn find<const D: usize>(cfg: &Config<D>, kind: BufferKind) -> Option<Buffer> {
    cfg.buffers.iter().find(|b| b.kind == kind).copied()
}

/// Signed streamwise distance ξ = direction (x[axis] − boundary) of a position past the plane.
#[inline(always)]
fn xi<const D: usize>(b: &Buffer, x: &crate::VecD<D>) -> Real {
    b.direction * (x[b.axis] - b.boundary)
}

/// Pressure of the outlet for a phase, and the density the EOS gives it.
pub fn outlet_state<const D: usize>(b: &Buffer, cfg: &Config<D>, eos: &[Tait], phase: u32) -> (Real, Real) {
    let p = b.pressure.unwrap_or(cfg.fluids[phase as usize].p_background);
    (p, eos[phase as usize].density(p))
}

/// Zero-gradient pressure of the inlet particles (Federico et al. 2012 extrapolate the fluid
/// pressure into the inflow buffer): p_i = (Σ_j p_j W_ij + g·Σ_j ρ_j r_ij W_ij) / Σ_j W_ij
/// over fluid and inlet neighbours j ≠ i, the Shepard average of Adami et al. (2012, eq 27)
/// with its hydrostatic term, taken over the fluid in front and the inlet particles already
/// done. The inlet values are those of the previous step (one Jacobi sweep per step), which
/// carries the fluid pressure through the layers that do not reach the fluid: buffer particles
/// move ~1/30 dx per step, so a lag of a few steps is invisible. Written for inlet particles;
/// the others get their own pressure.
pub fn extrapolate_inlet_pressure<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, p_out: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let g = ctx.cfg.gravity;
    p_out.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, pi)| {
        *pi = p.p[i];
        if p.kind[i] != Kind::Inlet {
            return;
        }
        let (xi, hi) = (p.x[i], p.h[i]);
        let (mut sw, mut sp, mut sg) = (0.0, 0.0, 0.0);
        for &j in ctx.nbrs.neighbors(i) {
            let j = j as usize;
            if !matches!(p.kind[j], Kind::Fluid | Kind::Inlet) {
                continue;
            }
            let rij = ctx.domain.min_image(xi - p.x[j]);
            let w = K::w(rij.norm(), hi);
            sw += w;
            sp += p.p[j] * w;
            sg += p.rho[j] * g.dot(&rij) * w;
        }
        if sw > 0.0 {
            *pi = (sp + sg) / sw;
        }
    });
}

/// Running state of a characteristic outlet, kept by the simulation from step to step.
#[derive(Clone, Debug, Default)]
pub struct OutletMemory {
    /// Reference velocity of the incoming invariant: the section-mean velocity at the plane,
    /// low-passed (None until the first pass, which starts it at the flow's own).
    u_ref: Option<Real>,
    /// (time, section-mean streamwise velocity in front of the plane), oldest first, back to
    /// the longest delay a buffer particle needs.
    history: VecDeque<(Real, Real)>,
}

impl OutletMemory {
    /// The reference velocity u_ref, once the first pass has set it.
    pub fn reference_velocity(&self) -> Option<Real> {
        self.u_ref
    }

    /// The samples kept, oldest first (to write them with a snapshot).
    pub fn history(&self) -> Vec<(Real, Real)> {
        self.history.iter().copied().collect()
    }

    /// The memory of a continued run, as [`Self::reference_velocity`] and [`Self::history`] gave it.
    pub fn from_parts(u_ref: Option<Real>, history: Vec<(Real, Real)>) -> Self {
        OutletMemory { u_ref, history: history.into() }
    }

    /// Record the section mean `u` sampled at time `now` and relax the reference toward it
    /// at `rate` [1/s] over the time since the previous sample (not a step's dt: the rates
    /// recomputed between steps, at the same time, must not relax it twice). Samples older
    /// than `now − keep` are dropped, but for one that brackets `now − keep`. Returns u_ref.
    pub fn record(&mut self, now: Real, u: Real, rate: Real, keep: Real) -> Real {
        let elapsed = self.history.back().map_or(0.0, |e| (now - e.0).max(0.0));
        let u_ref = match self.u_ref {
            None => u,
            Some(r) => r + (rate * elapsed).min(1.0) * (u - r),
        };
        self.u_ref = Some(u_ref);
        if self.history.back().is_some_and(|e| e.0 >= now) {
            self.history.pop_back();
        }
        self.history.push_back((now, u));
        while self.history.len() > 2 && self.history[1].0 <= now - keep {
            self.history.pop_front();
        }
        u_ref
    }

    /// The section mean at time t: linear between samples, the first or last outside them.
    pub fn at(&self, t: Real) -> Real {
        let h = &self.history;
        let k = h.partition_point(|&(tk, _)| tk <= t);
        if k == 0 {
            return h.front().map_or(0.0, |e| e.1);
        }
        if k == h.len() {
            return h[k - 1].1;
        }
        let ((t0, u0), (t1, u1)) = (h[k - 1], h[k]);
        u0 + (u1 - u0) * (t - t0) / (t1 - t0)
    }
}

/// Section mean of the fluid's streamwise velocity in front of an outlet plane: fluid particles
/// within a kernel support of it (−2h < ξ < 0), weighted by the kernel of their distance to
/// the plane. Returns (Σ w, Σ w u, Σ w ξ), all zero when no fluid is near the plane.
fn plane_sample<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, b: &Buffer) -> (Real, Real, Real)
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    ordered_sum(
        p.len(),
        (0.0, 0.0, 0.0),
        |i| {
            let s = xi(b, &p.x[i]);
            if p.kind[i] != Kind::Fluid || s >= 0.0 || s <= -K::SUPPORT * p.h[i] {
                return (0.0, 0.0, 0.0);
            }
            let w = K::w(-s, p.h[i]);
            (w, w * b.direction * p.v[i][b.axis], w * s)
        },
        |a, c| (a.0 + c.0, a.1 + c.1, a.2 + c.2),
    )
}

/// Length of fluid the outlet's waves cross: inlet plane to outlet plane, or without an inlet
/// on that axis the far face of the domain (the domain also holds the buffers).
fn fluid_length<const D: usize>(cfg: &Config<D>, b: &Buffer) -> Real {
    match find(cfg, BufferKind::Inlet) {
        Some(inlet) if inlet.axis == b.axis => (b.boundary - inlet.boundary).abs(),
        _ if b.direction > 0.0 => b.boundary - cfg.domain.min[b.axis],
        _ => cfg.domain.max[b.axis] - b.boundary,
    }
}

/// State of the outlet particles from the fluid in front of them, one Jacobi sweep per step
/// over fluid and outlet neighbours j ≠ i (previous-step outlet values).
///
/// Velocity: the Shepard average ũ_i of the streamwise velocity, clamped at ≥ 0 (a start-up
/// eddy must not pull outlet particles back), no transverse part. A velocity frozen at the
/// crossing (the first version) made the outlet a wall wherever the flow started from rest:
/// on a channel started at rest the outlet removed 12 % of the injected mass over 10 ms and
/// the channel pressurised by 4 %.
///
/// Pressure, by [`OutletMode`]:
///
/// - `Held`: the outlet pressure p_out, set at the crossing and left alone here. Anchors the
///   level of a channel flow; reflects a sound wave inverted (−0.6 of it in the pulse test
///   of docs/validation.md).
/// - `Characteristic`: for a subsonic outlet the outgoing invariant J+ = u + p/(ρc) comes
///   from the fluid and the incoming one J− = u − p/(ρc) from a reference state (p_out,
///   u_ref), so p = p_out + ρ0 c0 (u − u_ref) (the characteristic outflow of Lastiwka, Basa &
///   Quinlan 2009, Int. J. Numer. Meth. Fluids 61, 709, written with the linear acoustic
///   invariants). u is the section mean of the fluid's streamwise velocity in front of the
///   plane (`plane_sample`): a plane wave is uniform across the section, and the mean
///   carries neither the lateral profile of the flow (u(y) of a channel, which a reference
///   per lateral position would have to learn, and whose differences times ρc are larger
///   than a channel's pressure drop) nor much of the particle noise. An outlet particle at
///   ξ_i takes the u that was at the sample's mean position ξ̄ a time (ξ_i − ξ̄)/(c0 + u)
///   ago: J+ carried along its characteristic into the buffer (the time-line interpolation
///   of Wang, Zhang, Ming, Sun & Cheng 2019, J. Fluid Mech., for SPH buffer layers), so the
///   pressure and (added to ũ_i of the layers that see the fluid) the velocity inside the
///   buffer continue the outgoing wave instead of repeating the value at the plane (which
///   reflected +0.05 of a pulse against +0.03, at σ = 0.25). u_ref relaxes toward
///   u at the rate K = σ c0 (1 − M²) / L, σ = [`OUTLET_SIGMA`], L the fluid length (the
///   partially non-reflecting outflow of Poinsot & Lele 1992, J. Comput. Phys. 101, 104,
///   written for the reference velocity instead of the pressure): waves faster than K
///   leave, slower changes are reflected, and the level returns to p_out on the time 1/K,
///   so that in a steady flow the outlet holds p_out exactly. Without the relaxation the
///   level of a channel started at rest would stay at the ρcU of its start-up wave.
///
/// Writes the outlet particles' entries of `v_out` and `p_out`; the others keep their own.
pub fn extrapolate_outlet<K: Kernel<D>, const D: usize>(ctx: &Ctx<D>, b: &Buffer, now: Real, memory: &mut OutletMemory, v_out: &mut [crate::VecD<D>], p_out: &mut [Real])
where
    Dim<D>: DimOps,
{
    let p = ctx.p;
    let cfg = ctx.cfg;
    let characteristic = b.outlet_mode == OutletMode::Characteristic;
    let (mut u_plane, mut xi_bar, mut u_ref) = (0.0, 0.0, 0.0);
    if characteristic {
        let (sw, su, sx) = plane_sample::<K, D>(ctx, b);
        if sw > 0.0 {
            (u_plane, xi_bar) = (su / sw, sx / sw);
        } else {
            // No fluid at the plane (drained): keep the last value, so the pressure stays.
            u_plane = memory.history.back().map_or(0.0, |e| e.1);
        }
        let c_max = cfg.fluids.iter().map(|f| f.c0).fold(0.0, Real::max);
        let c_min = cfg.fluids.iter().map(|f| f.c0).fold(Real::INFINITY, Real::min);
        let mach = (u_plane / c_max).min(1.0);
        let rate = OUTLET_SIGMA * c_max * (1.0 - mach * mach) / fluid_length(cfg, b);
        // The deepest particle (ξ < length) needs the value of (length − ξ̄)/c ago.
        u_ref = memory.record(now, u_plane, rate, (b.length - xi_bar) / c_min);
    }
    let memory = &*memory;
    v_out.par_iter_mut().zip(p_out.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (vi, pi))| {
        *vi = p.v[i];
        *pi = p.p[i];
        if p.kind[i] != Kind::Outlet {
            return;
        }
        let x_i = p.x[i];
        // Fluid neighbours alone where there are any (the outlet's own lagged values would
        // smear a passing wave); deeper layers take the outlet particles in front of them.
        let sums = |fluid_only: bool| {
            let (mut sw, mut su) = (0.0, 0.0);
            for &j in ctx.nbrs.neighbors(i) {
                let j = j as usize;
                let ok = if fluid_only { p.kind[j] == Kind::Fluid } else { p.kind[j] == Kind::Outlet };
                if j == i || !ok {
                    continue;
                }
                let w = K::w(ctx.domain.min_image(x_i - p.x[j]).norm(), p.h[i]);
                sw += w;
                su += b.direction * p.v[j][b.axis] * w;
            }
            (sw, su)
        };
        let (mut sw, mut su) = sums(true);
        let sees_fluid = sw > 0.0;
        if !sees_fluid {
            (sw, su) = sums(false);
        }
        let mut u = if sw > 0.0 { su / sw } else { b.direction * p.v[i][b.axis] };
        if characteristic {
            let fluid = &cfg.fluids[p.phase[i] as usize];
            let delay = ((xi(b, &x_i) - xi_bar) / (fluid.c0 + u_plane.abs())).max(0.0);
            let u_char = memory.at(now - delay);
            *pi = b.pressure.unwrap_or(fluid.p_background) + fluid.rho0 * fluid.c0 * (u_char - u_ref);
            // The wave's velocity on the layers that see the fluid only: deeper ones average
            // outlet neighbours that carry it already.
            if sees_fluid {
                u += u_char - u_plane;
            }
        }
        *vi = crate::VecD::<D>::zeros();
        vi[b.axis] = b.direction * u.max(0.0);
    });
}

/// Move particles across the buffer planes, once after every step (serial: a few comparisons
/// per particle, and only in scenes with buffers).
///
/// Inlet particles at ξ ≥ 0 become fluid and are replaced one buffer length upstream; fluid
/// particles at ξ ≥ 0 of the outlet become outlet particles at the outlet pressure; outlet
/// particles at ξ ≥ length are parked.
pub fn transfer<const D: usize>(p: &mut Particles<D>, cfg: &Config<D>, eos: &[Tait], scratch: &mut Scratch) -> Crossings {
    let Scratch { free, crossed } = scratch;
    let inlet = find(cfg, BufferKind::Inlet);
    let outlet = find(cfg, BufferKind::Outlet);
    let mut out = Crossings::default();
    free.clear();
    crossed.clear();
    for i in 0..p.len() {
        match p.kind[i] {
            Kind::Inlet => {
                if inlet.is_some_and(|b| xi(&b, &p.x[i]) >= 0.0) {
                    crossed.push(i as u32);
                }
            }
            Kind::Fluid => {
                if let Some(b) = outlet.filter(|b| xi(b, &p.x[i]) >= 0.0) {
                    out.removed += p.mass[i];
                    p.kind[i] = Kind::Outlet;
                    // Streamwise part only until the next extrapolation: a transverse component
                    // left over from the fluid (corner eddies of the start-up) would carry the
                    // particle through a side wall before it leaves the buffer.
                    let u = p.v[i][b.axis];
                    p.v[i] = crate::VecD::<D>::zeros();
                    p.v[i][b.axis] = u;
                    // A characteristic outlet keeps the fluid's pressure until the next
                    // extrapolation: resetting it here would be a pressure sink at the plane.
                    if b.outlet_mode == OutletMode::Held {
                        let (pr, rho) = outlet_state(&b, cfg, eos, p.phase[i]);
                        p.p[i] = pr;
                        p.rho[i] = rho;
                    }
                }
            }
            Kind::Outlet => {
                if outlet.is_some_and(|b| xi(&b, &p.x[i]) >= b.length) {
                    park(p, i);
                    free.push(i as u32);
                    out.respawned = true;
                }
            }
            Kind::Parked => free.push(i as u32),
            Kind::Wall => {}
        }
    }
    let Some(b) = inlet else { return out };
    let inv_d = 1.0 / D as Real;
    // Take the lowest free slots first, so the reserve stays at the end of the arrays.
    free.reverse();
    for &i in crossed.iter() {
        let i = i as usize;
        out.injected += p.mass[i];
        if free.is_empty() {
            let new = grow_reserve(p);
            free.extend(new.rev().map(|k| k as u32));
        }
        let slot = free.pop().expect("the reserve was just grown") as usize;
        p.copy_particle(i, slot);
        p.x[slot][b.axis] -= b.direction * b.length;
        p.kind[slot] = Kind::Inlet;
        p.kind[i] = Kind::Fluid;
        // Grad-h keeps h ρ^(1/D) from here on.
        p.h_rho[i] = p.h[i] * p.rho[i].powf(inv_d);
        out.respawned = true;
    }
    out
}

/// Append parked slots, about 6 % more particles and at least 64 (amortised, between steps);
/// returns their indices.
pub fn grow_reserve<const D: usize>(p: &mut Particles<D>) -> std::ops::Range<usize> {
    let n = p.len();
    let extra = (n / 16).max(64);
    p.grow(extra);
    for k in n..n + extra {
        p.id[k] = k as u32;
        park(p, k);
    }
    n..n + extra
}

/// Park slot i: kind Parked, at rest; its other fields are left as they were.
pub fn park<const D: usize>(p: &mut Particles<D>, i: usize) {
    p.kind[i] = Kind::Parked;
    p.v[i] = crate::VecD::<D>::zeros();
    p.a[i] = crate::VecD::<D>::zeros();
    p.drho[i] = 0.0;
}
