//! The simulation: owns the state, the neighbour structures and the thread pool.
use crate::boundary::{extrapolate_wall_pressure_by_phase, extrapolate_wall_temperature, extrapolate_walls};
use crate::buffers::{self, extrapolate_inlet_pressure, extrapolate_outlet};
use crate::config::BufferKind;
use crate::config::{Config, Formulation, KernelKind, ParticleShifting, SmoothingMode, WettingModel};
use crate::dim::{Dim, DimOps};
use crate::eos::Tait;
use crate::error::{Result, SphError};
use crate::integrator::{drift, drift_density, drift_transport, kick};
use crate::physics::transport::transport_terms;
use crate::kernel::{CubicSpline, Kernel, WendlandC2};
use crate::neighbors::{CellList, NeighborList};
use crate::particles::{Kind, Particles};
use crate::physics::continuity::density_rate;
use crate::physics::momentum::acceleration_in;
use crate::physics::multiphase::{acceleration_hu_adams_in, number_density};
use crate::physics::packed::Neighbour;
use crate::physics::ordered_sum;
use crate::physics::shifting::shift_displacements;
use crate::physics::viscosity::viscous_transpose;
use crate::physics::heat::update_properties;
use crate::physics::surface_tension::{balance_closed_interface, band_curvature, colour_gradient, curvature, interface_tangential_gradient, laplace_gauge, resmooth_colour, smoothed_colour, surface_acceleration};
use crate::physics::wetting::{contact_angle_normals, contact_line_acceleration, ghost_wall_colour, wall_force_to_fluid};
use crate::physics::{Ctx, MIN_ROWS};
use crate::timestep::{self, Limits};
use crate::{Real, VecD};
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Whole-run summary numbers for monitoring and output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Simulated time [s].
    pub time: Real,
    /// Last step [s] (0 before the first step).
    pub dt: Real,
    /// Σ ½ m v² over fluid particles [J per unit depth in 2D].
    pub kinetic_energy: Real,
    /// max |v| over fluid particles.
    pub max_speed: Real,
    /// max |ρ/ρ0 − 1| over fluid particles: how far from incompressible the run is.
    pub density_variation: Real,
}

/// Mass bookkeeping of the inflow/outflow buffers (all zero-flux without buffers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassBalance {
    /// Mass of inlet particles that have joined the fluid so far.
    pub injected: Real,
    /// Mass of fluid particles that have entered the outlet so far.
    pub removed: Real,
    /// Current mass of the fluid particles (buffers excluded).
    pub fluid: Real,
    /// Fluid mass at the start of the run.
    pub initial_fluid: Real,
}

impl MassBalance {
    /// injected − removed − (fluid − initial_fluid): zero up to round-off when no mass is
    /// created or lost anywhere but through the buffer planes.
    pub fn residual(&self) -> Real {
        self.injected - self.removed - (self.fluid - self.initial_fluid)
    }
}

/// The timed passes of a step, one timer and one call counter each. A pass a scene does not
/// need is never entered, so its counter stays 0 (the bench's proof of the skip).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Verlet check, cell list, re-sort and CSR neighbour list.
    Neighbors,
    /// Continuity (with the grad-h factors f_i when on) or number density, and its drift.
    Density,
    /// Equation of state of the fluid particles.
    Eos,
    /// Inlet pressure and outlet velocity extrapolated into the buffers.
    BufferState,
    /// Wall pressure, density and ghost velocity extrapolated from the fluid.
    Walls,
    /// Wall temperatures extrapolated from the fluid (energy on, walls present).
    WallTemperature,
    /// Smoothed colour and its re-smoothing passes (an interface present).
    Colour,
    /// Colour gradient (normals), with the temperature gradient when σ depends on T.
    ColourGradient,
    /// Normals turned to the contact angle at wetting walls.
    ContactAngle,
    /// Curvature and its band averaging.
    Curvature,
    /// Pressure, viscous (and energy-equation) pair sums; Laplace gauge, viscous transpose.
    Momentum,
    /// Transport-velocity background push and its extra stress (`Config::transport_velocity`).
    Transport,
    /// CSF and Marangoni accelerations, their balance, and the wetting forces.
    SurfaceForce,
    /// T update from the gathered rate, then the temperature-dependent properties.
    Temperature,
    /// Particle shifting.
    Shifting,
    /// Particles across the inlet and outlet planes.
    BufferTransfer,
    /// Time-step limits.
    TimeStep,
    /// Kicks, drift and the state checks.
    Integrate,
}

impl Pass {
    /// Every pass, in step order.
    pub const ALL: [Pass; 18] = [
        Pass::Neighbors,
        Pass::Density,
        Pass::Eos,
        Pass::BufferState,
        Pass::Walls,
        Pass::WallTemperature,
        Pass::Colour,
        Pass::ColourGradient,
        Pass::ContactAngle,
        Pass::Curvature,
        Pass::Momentum,
        Pass::Transport,
        Pass::SurfaceForce,
        Pass::Temperature,
        Pass::Shifting,
        Pass::BufferTransfer,
        Pass::TimeStep,
        Pass::Integrate,
    ];

    /// Stable name (the binding's timings() keys and the bench's pass table).
    pub fn name(self) -> &'static str {
        match self {
            Pass::Neighbors => "neighbors",
            Pass::Density => "density",
            Pass::Eos => "eos",
            Pass::BufferState => "buffer_state",
            Pass::Walls => "walls",
            Pass::WallTemperature => "wall_temperature",
            Pass::Colour => "colour",
            Pass::ColourGradient => "colour_gradient",
            Pass::ContactAngle => "contact_angle",
            Pass::Curvature => "curvature",
            Pass::Momentum => "momentum",
            Pass::Transport => "transport",
            Pass::SurfaceForce => "surface_force",
            Pass::Temperature => "temperature",
            Pass::Shifting => "shifting",
            Pass::BufferTransfer => "buffer_transfer",
            Pass::TimeStep => "time_step",
            Pass::Integrate => "integrate",
        }
    }

    /// The coarse stage it belongs to (the five buckets the progress line and older benches use).
    pub fn stage(self) -> &'static str {
        match self {
            Pass::Neighbors => "neighbors",
            Pass::Density | Pass::Eos | Pass::BufferState | Pass::Walls | Pass::Momentum | Pass::Transport | Pass::SurfaceForce => "rates",
            Pass::Colour | Pass::ColourGradient | Pass::ContactAngle | Pass::Curvature => "interface",
            Pass::WallTemperature | Pass::Temperature => "energy",
            Pass::Shifting | Pass::BufferTransfer | Pass::TimeStep | Pass::Integrate => "integrate",
        }
    }
}

/// Accumulated wall-clock seconds and calls per pass, for benchmarks and the progress line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Seconds per pass, indexed by `Pass as usize`.
    pub seconds: [f64; Pass::ALL.len()],
    /// Times each pass ran (initial rate passes included).
    pub calls: [u64; Pass::ALL.len()],
    /// Steps timed.
    pub steps: u64,
}

impl Timings {
    /// Seconds spent in `pass`.
    pub fn seconds(&self, pass: Pass) -> f64 {
        self.seconds[pass as usize]
    }
    /// Times `pass` ran.
    pub fn calls(&self, pass: Pass) -> u64 {
        self.calls[pass as usize]
    }
    /// Seconds of one coarse stage (`Pass::stage`): the sum of its passes.
    pub fn stage(&self, stage: &str) -> f64 {
        Pass::ALL.iter().filter(|p| p.stage() == stage).map(|p| self.seconds(*p)).sum()
    }
    /// Cell list, re-sort and CSR neighbour list.
    pub fn neighbors(&self) -> f64 {
        self.stage("neighbors")
    }
    /// Density, EOS, buffer and wall extrapolation, momentum and surface forces.
    pub fn rates(&self) -> f64 {
        self.stage("rates")
    }
    /// Colour, colour gradient, contact-angle normals and curvature.
    pub fn interface(&self) -> f64 {
        self.stage("interface")
    }
    /// Wall temperatures, the temperature update and property updates.
    pub fn energy(&self) -> f64 {
        self.stage("energy")
    }
    /// Kicks, drift, shifting, buffer transfer, time step and state checks.
    pub fn integrate(&self) -> f64 {
        self.stage("integrate")
    }
    /// One Instant per pass per step: far below the passes' own cost.
    fn record(&mut self, pass: Pass, since: Instant) {
        self.add_time(pass, since);
        self.calls[pass as usize] += 1;
    }
    /// More time for a pass already counted in this step (the integrator's second half).
    fn add_time(&mut self, pass: Pass, since: Instant) {
        self.seconds[pass as usize] += since.elapsed().as_secs_f64();
    }
}

/// What a continued run needs besides the particle fields: the buffers' mass counters and
/// the characteristic outlet's memory ([`Simulation::run_state`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunState {
    /// Mass the inlet has fed into the fluid.
    pub mass_injected: Real,
    /// Mass the outlet has taken out of the fluid.
    pub mass_removed: Real,
    /// Fluid mass at the start of the run (the mass balance's reference).
    pub initial_fluid_mass: Real,
    /// The characteristic outlet's reference velocity u_ref (None before its first pass).
    pub outlet_reference: Option<Real>,
    /// Its (time, section-mean velocity) samples, oldest first.
    pub outlet_history: Vec<(Real, Real)>,
}

/// Everything the next step reads besides the configuration and the [`RunState`]: the
/// particles in memory order (the order every neighbour sum adds in) with the rates of the
/// last step (its second half-kick's accelerations are the next step's first), and the
/// neighbour list's memory (the positions it was built at, its radius, the steps since the
/// last re-sort), so that a run restored from it steps bit for bit as the one that wrote it.
#[derive(Clone, Debug)]
pub struct Checkpoint<const D: usize> {
    /// Every particle field, in memory order.
    pub particles: Particles<D>,
    /// Simulated time.
    pub time: Real,
    /// Steps taken.
    pub step: u64,
    /// Whether `particles` hold the rates of their state (false before the first step).
    pub rates_valid: bool,
    /// Positions the Verlet list was built at (empty: no list yet).
    pub x_built: Vec<VecD<D>>,
    /// The list's radius (0: rebuild at the next step).
    pub list_radius: Real,
    /// Neighbour rebuilds since the re-sort.
    pub since_sort: u32,
    /// Neighbour rebuilds so far (a diagnostic).
    pub rebuilds: u64,
}

/// A running SPH simulation in D dimensions.
pub struct Simulation<const D: usize> {
    cfg: Config<D>,
    eos: Vec<Tait>,
    p: Particles<D>,
    cells: CellList<D>,
    nbrs: NeighborList,
    time: Real,
    step: u64,
    limits: Option<Limits>,
    rates_valid: bool,
    since_sort: u32,
    x_built: Vec<VecD<D>>,
    list_radius: Real,
    rebuilds: u64,
    has_walls: bool,
    has_wetting: bool,
    pool: Arc<rayon::ThreadPool>,
    scratch_p: Vec<Real>,
    scratch_rho: Vec<Real>,
    /// Per wall particle and phase: the wall pressure each phase sees (empty without an
    /// interface or walls).
    wall_pressure: Vec<Real>,
    scratch_n: Vec<VecD<D>>,
    /// Wetting wall particles' normals of the continued colour ([`ghost_wall_colour`]).
    ghost_normal: Vec<VecD<D>>,
    scratch_kappa: (Vec<Real>, Vec<Real>),
    scratch_v: Vec<VecD<D>>,
    scratch_shift: Vec<(VecD<D>, Real)>,
    /// The momentum pass's packed neighbour records.
    scratch_nb: Vec<Neighbour<D>>,
    timings: Timings,
    has_buffers: bool,
    buffer_scratch: buffers::Scratch,
    outlet_memory: buffers::OutletMemory,
    /// Time of the state the rate passes see (t + dt inside a step, after the drift).
    rate_time: Real,
    mass_injected: Real,
    mass_removed: Real,
    initial_fluid_mass: Real,
    /// Net surface force the last rate pass removed (None: not balanced, see `Config::csf_balance`).
    surface_force_removed: Option<VecD<D>>,
    /// v saved while the continuity sum takes the transport velocity (reused buffer).
    scratch_v_transport: Vec<VecD<D>>,
}

impl<const D: usize> Simulation<D>
where
    Dim<D>: DimOps,
{
    /// Validate the configuration and particles and set up the run. Particle ids are their
    /// indices in `particles` as given.
    pub fn new(cfg: Config<D>, mut particles: Particles<D>) -> Result<Self> {
        cfg.validate()?;
        particles.validate(cfg.fluids.len())?;
        for (i, x) in particles.x.iter().enumerate() {
            if !cfg.domain.contains(x) {
                return Err(SphError::OutOfDomain {
                    index: i,
                    step: 0,
                    time: 0.0,
                    position: x.iter().copied().collect(),
                    min: cfg.domain.min.iter().copied().collect(),
                    max: cfg.domain.max.iter().copied().collect(),
                });
            }
        }
        let n = particles.len();
        let inv_d = 1.0 / D as Real;
        for i in 0..n {
            particles.id[i] = i as u32;
            particles.h_rho[i] = particles.h[i] * particles.rho[i].powf(inv_d);
            particles.f_gradh[i] = 1.0;
            particles.x[i] = cfg.domain.wrap(particles.x[i]);
            particles.v_ghost[i] = particles.v[i];
            particles.wall_temperature[i] = particles.temperature[i];
        }
        let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
        for i in 0..n {
            particles.p[i] = eos[particles.phase[i] as usize].pressure(particles.rho[i]);
        }
        for (kind, code) in [(BufferKind::Inlet, Kind::Inlet), (BufferKind::Outlet, Kind::Outlet)] {
            if let Some(i) = particles.kind.iter().position(|k| *k == code) {
                if buffers::find(&cfg, kind).is_none() {
                    return Err(SphError::config(format!("particles.kind[{i}]"), code as u8, format!("{} only with an {kind:?} in config.buffers", code as u8)));
                }
            }
        }
        if let Some(b) = buffers::find(&cfg, BufferKind::Outlet) {
            for i in 0..n {
                if particles.kind[i] == Kind::Outlet {
                    (particles.p[i], particles.rho[i]) = buffers::outlet_state(&b, &cfg, &eos, particles.phase[i]);
                }
            }
        }
        let initial_fluid_mass = (0..n).filter(|&i| particles.kind[i] == Kind::Fluid).map(|i| particles.mass[i]).sum();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(cfg.threads)
            .build()
            .map_err(|e| SphError::config("threads", cfg.threads, format!("a thread count the system can start ({e})")))?;
        let has_walls = particles.kind.contains(&Kind::Wall);
        let has_wetting = (0..n).any(|i| particles.kind[i] == Kind::Wall && particles.contact_angle0[i].is_finite());
        if has_wetting && cfg.interfaces.is_empty() {
            return Err(SphError::config("particles.contact_angle0", "set on wall particles", "NaN unless the scene has a fluid-fluid interface (a contact angle needs one)"));
        }
        if cfg.energy && !particles.temperature.iter().all(|t| t.is_finite() && *t > 0.0) {
            return Err(SphError::config("particles.temperature", "missing or <= 0", "a finite absolute temperature > 0 K for every particle when energy is on"));
        }
        let has_buffers = !cfg.buffers.is_empty();
        if has_buffers && cfg.reserve > 0 {
            let first = particles.len();
            particles.grow(cfg.reserve);
            for k in first..particles.len() {
                particles.id[k] = k as u32;
                particles.x[k] = cfg.domain.min;
                buffers::park(&mut particles, k);
            }
        }
        let n = particles.len();
        update_properties(&mut particles, &cfg);
        Ok(Simulation {
            since_sort: cfg.resort_every,
            x_built: Vec::new(),
            list_radius: 0.0,
            rebuilds: 0,
            cfg,
            eos,
            p: particles,
            cells: CellList::new(),
            nbrs: NeighborList::new(),
            time: 0.0,
            step: 0,
            limits: None,
            rates_valid: false,
            has_walls,
            has_wetting,
            surface_force_removed: None,
            pool: Arc::new(pool),
            scratch_p: vec![0.0; n],
            scratch_rho: vec![0.0; n],
            wall_pressure: Vec::new(),
            scratch_n: Vec::new(),
            ghost_normal: Vec::new(),
            scratch_kappa: (Vec::new(), Vec::new()),
            scratch_v: Vec::new(),
            scratch_shift: Vec::new(),
            scratch_nb: Vec::new(),
            timings: Timings::default(),
            has_buffers,
            buffer_scratch: buffers::Scratch::default(),
            outlet_memory: buffers::OutletMemory::default(),
            rate_time: 0.0,
            mass_injected: 0.0,
            mass_removed: 0.0,
            initial_fluid_mass,
            scratch_v_transport: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config<D> {
        &self.cfg
    }
    /// The particles, in the current (cell-sorted) order; `id` maps back to the input order.
    pub fn particles(&self) -> &Particles<D> {
        &self.p
    }
    /// Mutable particles; rates are recomputed before the next step.
    pub fn particles_mut(&mut self) -> &mut Particles<D> {
        self.rates_valid = false;
        self.list_radius = 0.0;
        &mut self.p
    }
    /// Simulated time.
    pub fn time(&self) -> Real {
        self.time
    }
    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Set the clock of a run continued from a written state (the particle fields come
    /// through the constructor or `particles_mut`, the rest through [`Self::set_run_state`]),
    /// so times and step numbers follow on.
    pub fn set_clock(&mut self, time: Real, step: u64) -> Result<()> {
        if !(time.is_finite() && time >= 0.0) {
            return Err(SphError::config("time", time, "a finite time >= 0 s"));
        }
        self.time = time;
        self.rate_time = time;
        self.step = step;
        self.rates_valid = false;
        Ok(())
    }
    /// Limits of the last step taken (or of the initial state before any step).
    pub fn limits(&mut self) -> Result<Limits> {
        if let Some(l) = self.limits {
            return Ok(l);
        }
        self.ensure_rates()?;
        let mut l = timestep::limits(&self.p, &self.cfg, &self.eos);
        if let Some(dt) = self.cfg.dt_fixed {
            l.dt = dt;
        }
        Ok(l)
    }
    /// Number of threads of the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
    /// Wall-clock time per stage so far.
    pub fn timings(&self) -> Timings {
        self.timings
    }
    /// Neighbour pairs (directed) of the last neighbour build (skin included).
    pub fn neighbor_pairs(&self) -> usize {
        self.nbrs.total_pairs()
    }
    /// Neighbour-list builds so far (the Verlet skin lets steps reuse a list).
    pub fn neighbor_rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// A field copied into input (id) order.
    pub fn in_id_order<T: Copy>(&self, field: &[T]) -> Vec<T> {
        let mut out = field.to_vec();
        for (k, &id) in self.p.id.iter().enumerate() {
            out[id as usize] = field[k];
        }
        out
    }

    /// Net surface force Σ m a_s that the last rate pass removed from a closed interface
    /// (`Config::csf_balance`), or None when it did not balance (no interface, switched off,
    /// wetting walls, or the band touched a wall).
    pub fn surface_force_removed(&self) -> Option<VecD<D>> {
        self.surface_force_removed
    }

    /// The state that is not a particle field, to be written with a snapshot.
    pub fn run_state(&self) -> RunState {
        RunState {
            mass_injected: self.mass_injected,
            mass_removed: self.mass_removed,
            initial_fluid_mass: self.initial_fluid_mass,
            outlet_reference: self.outlet_memory.reference_velocity(),
            outlet_history: self.outlet_memory.history(),
        }
    }

    /// Take up the [`RunState`] of a continued run.
    pub fn set_run_state(&mut self, s: RunState) -> Result<()> {
        for (name, v) in [("mass_injected", s.mass_injected), ("mass_removed", s.mass_removed), ("initial_fluid_mass", s.initial_fluid_mass)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SphError::config(format!("run_state.{name}"), v, "a finite mass >= 0"));
            }
        }
        if s.outlet_reference.is_some_and(|u| !u.is_finite()) || s.outlet_history.iter().any(|(t, u)| !t.is_finite() || !u.is_finite()) {
            return Err(SphError::config("run_state.outlet", "non-finite", "finite outlet reference and samples"));
        }
        self.mass_injected = s.mass_injected;
        self.mass_removed = s.mass_removed;
        self.initial_fluid_mass = s.initial_fluid_mass;
        self.outlet_memory = buffers::OutletMemory::from_parts(s.outlet_reference, s.outlet_history);
        Ok(())
    }

    /// The state the next step reads ([`Checkpoint`]); with [`Simulation::run_state`] a
    /// restart continues bit for bit.
    pub fn checkpoint(&self) -> Checkpoint<D> {
        Checkpoint {
            particles: self.p.clone(),
            time: self.time,
            step: self.step,
            rates_valid: self.rates_valid,
            x_built: self.x_built.clone(),
            list_radius: self.list_radius,
            since_sort: self.since_sort,
            rebuilds: self.rebuilds,
        }
    }

    /// Take up a [`Checkpoint`] written by a run of this configuration: same particle count
    /// (grow the reserve first), the same wall particles, ids a permutation. The neighbour
    /// list is rebuilt at the positions the writer built it at, which gives the writer's list.
    pub fn restore(&mut self, c: Checkpoint<D>) -> Result<()> {
        let n = self.p.len();
        let q = &c.particles;
        if q.len() != n {
            return Err(SphError::config("checkpoint.particles", q.len(), format!("{n} particles, this run's count")));
        }
        if let Some((name, len)) = q.lengths_agree() {
            return Err(SphError::config(format!("checkpoint.{name}"), format!("length {len}"), format!("length {n}")));
        }
        let mut seen = vec![false; n];
        for (k, &id) in q.id.iter().enumerate() {
            let id = id as usize;
            if id >= n || std::mem::replace(&mut seen[id], true) {
                return Err(SphError::config(format!("checkpoint.id[{k}]"), id, format!("a permutation of 0..{n}")));
            }
        }
        // Walls are the scene's; everything else may have moved between fluid, buffers and reserve.
        let mut wall = vec![false; n];
        (0..n).for_each(|k| wall[self.p.id[k] as usize] = self.p.kind[k] == Kind::Wall);
        if let Some(k) = (0..n).find(|&k| (q.kind[k] == Kind::Wall) != wall[q.id[k] as usize]) {
            return Err(SphError::config(format!("checkpoint.kind[id {}]", q.id[k]), q.kind[k] as u8, "this run's kind for walls (not the same scene)"));
        }
        if let Some(k) = (0..n).find(|&k| q.phase[k] as usize >= self.cfg.fluids.len()) {
            return Err(SphError::config(format!("checkpoint.phase[{k}]"), q.phase[k], format!("an index in [0, {})", self.cfg.fluids.len())));
        }
        if !(c.time.is_finite() && c.time >= 0.0) || !(c.list_radius.is_finite() && c.list_radius >= 0.0) {
            return Err(SphError::config("checkpoint.time/list_radius", format!("{} / {}", c.time, c.list_radius), "finite and >= 0"));
        }
        if !c.x_built.is_empty() && c.x_built.len() != n {
            return Err(SphError::config("checkpoint.x_built", c.x_built.len(), format!("0 or {n} positions")));
        }
        self.p = c.particles;
        self.time = c.time;
        self.step = c.step;
        self.rate_time = c.time;
        self.rates_valid = c.rates_valid;
        self.since_sort = c.since_sort;
        self.rebuilds = c.rebuilds;
        self.limits = None;
        self.scratch_p.resize(n, 0.0);
        self.scratch_rho.resize(n, 0.0);
        self.list_radius = 0.0;
        self.x_built.clear();
        if c.list_radius > 0.0 && c.x_built.len() == n {
            // The counting sort is stable, so binning x_built in this memory order gives the
            // writer's cells, and its list, pair for pair in the same order.
            let pool = Arc::clone(&self.pool);
            pool.install(|| -> Result<()> {
                bin_cells(&mut self.cells, &self.cfg.domain, &self.p, &c.x_built, self.has_buffers, c.list_radius, self.step, self.time)?;
                self.nbrs.build(&self.cells, &self.cfg.domain, &c.x_built, |_, _| c.list_radius);
                Ok(())
            })?;
            self.x_built = c.x_built;
            self.list_radius = c.list_radius;
        }
        Ok(())
    }

    /// Kinetic energy, peak speed and density variation of the fluid.
    pub fn diagnostics(&self) -> Diagnostics {
        let p = &self.p;
        let eos = &self.eos;
        // In a fixed order (physics::ordered_sum), so the written diagnostics are the same bits
        // on any thread count, as the state is.
        let (ke, v2, dv) = ordered_sum(
            p.len(),
            (0.0, 0.0, 0.0),
            |i| {
                if p.kind[i] != Kind::Fluid {
                    return (0.0, 0.0, 0.0);
                }
                let v2 = p.v[i].norm_squared();
                (0.5 * p.mass[i] * v2, v2, (p.rho[i] / eos[p.phase[i] as usize].rho0() - 1.0).abs())
            },
            |a: (Real, Real, Real), b: (Real, Real, Real)| (a.0 + b.0, a.1.max(b.1), a.2.max(b.2)),
        );
        Diagnostics { time: self.time, dt: self.limits.map_or(0.0, |l| l.dt), kinetic_energy: ke, max_speed: v2.sqrt(), density_variation: dv }
    }

    /// Mass that crossed the inlet and outlet planes, and the fluid mass now and at the start.
    pub fn mass_balance(&self) -> MassBalance {
        let p = &self.p;
        let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).map(|i| p.mass[i]).sum();
        MassBalance { injected: self.mass_injected, removed: self.mass_removed, fluid, initial_fluid: self.initial_fluid_mass }
    }

    /// One time step.
    pub fn step(&mut self) -> Result<()> {
        let pool = Arc::clone(&self.pool);
        pool.install(|| {
            let dt = self.choose_dt(0.0)?;
            self.advance(dt)
        })
    }

    /// Step until `t_end` (the last step shortened to land on it) or until `max_wall_s`
    /// seconds of wall time have passed. Returns the number of steps taken.
    pub fn run_until(&mut self, t_end: Real, max_wall_s: f64) -> Result<u64> {
        if !t_end.is_finite() {
            return Err(SphError::config("t_end", t_end, "a finite time"));
        }
        let start = Instant::now();
        let pool = Arc::clone(&self.pool);
        let span = t_end - self.time;
        pool.install(|| {
            let mut taken = 0;
            // Relative slack only: an absolute one made a t_end below it "done" at t = 0.
            while self.time < t_end * (1.0 - 1e-14) {
                let mut dt = self.choose_dt(span)?;
                let remaining = t_end - self.time;
                if dt >= remaining {
                    dt = remaining;
                } else if dt > 0.5 * remaining {
                    // Two equal steps instead of a full one and a sliver.
                    dt = 0.5 * remaining;
                }
                self.advance(dt)?;
                taken += 1;
                if start.elapsed().as_secs_f64() >= max_wall_s {
                    break;
                }
            }
            Ok(taken)
        })
    }

    fn ensure_rates(&mut self) -> Result<()> {
        if !self.rates_valid {
            let pool = Arc::clone(&self.pool);
            pool.install(|| self.compute_rates())?;
            self.rates_valid = true;
        }
        Ok(())
    }

    /// The next step's size; `span` is the simulated time the caller asked for (0 for a
    /// single step), which sets the floor with the acoustic time.
    fn choose_dt(&mut self, span: Real) -> Result<Real> {
        if !self.rates_valid {
            self.compute_rates()?;
            self.rates_valid = true;
        }
        let t0 = Instant::now();
        let mut l = timestep::limits(&self.p, &self.cfg, &self.eos);
        let mut binding = l.binding;
        if let Some(dt) = self.cfg.dt_fixed {
            if dt > l.dt && !self.cfg.dt_override {
                return Err(SphError::StabilityLimit { dt, limit: l.binding, max: l.dt });
            }
            l.dt = dt;
            binding = "fixed dt";
        }
        // Floor: 1e-12 x max(span, h/(c + |v|max)). Below it a run would need more than 1e12
        // steps for its span (years of wall time for any scene), and a limit 1e11 times
        // stiffer than sound (whose own CFL step is 0.5 h/c by default) is a collapsed input, not
        // physics. The floor sits four decades above f64's 2.2e-16, so a step at the floor
        // still moves the clock; the second test catches a clock too large for any step.
        let t_acoustic = l.acoustic / self.cfg.cfl.acoustic;
        let floor = 1e-12 * span.max(t_acoustic);
        if !(l.dt.is_finite() && l.dt > floor && self.time + l.dt > self.time) {
            let rule = if self.time + l.dt > self.time || !l.dt.is_finite() {
                format!("1e-12 x max(span {span:.4e} s, acoustic time h/(c+|v|) {t_acoustic:.4e} s)")
            } else {
                format!("t + dt rounds to t at t = {:.6e} s", self.time)
            };
            if binding == "fixed dt" {
                // The user's own number: a configuration error, not a collapse of the state.
                return Err(SphError::config("dt", format!("{:e}", l.dt), format!("a fixed step > {floor:.4e} s ({rule})")));
            }
            let inputs = timestep::limit_inputs(&self.p, &self.cfg, &self.eos, binding);
            return Err(SphError::TimeStepCollapsed { step: self.step, time: self.time, dt: l.dt, floor, rule, limit: binding, inputs });
        }
        self.limits = Some(l);
        self.timings.record(Pass::TimeStep, t0);
        Ok(l.dt)
    }

    fn advance(&mut self, dt: Real) -> Result<()> {
        let t0 = Instant::now();
        kick(&mut self.p, 0.5 * dt);
        if self.cfg.advection {
            if self.cfg.transport_velocity.is_some() {
                drift_transport(&mut self.p, dt, &self.cfg.domain);
            } else {
                drift(&mut self.p, dt, &self.cfg.domain);
            }
        }
        self.timings.record(Pass::Integrate, t0);
        if let (true, Some(coef)) = (self.cfg.advection, self.cfg.particle_shifting) {
            // The shift sums over neighbours at the drifted positions: the list must hold them
            // (a list due since the last step, or one the drift outran, is rebuilt; its time is
            // the neighbour pass's, counted once per step with the rate pass's call).
            let t = Instant::now();
            match self.cfg.kernel {
                KernelKind::CubicSpline => self.update_neighbors::<CubicSpline>()?,
                KernelKind::WendlandC2 => self.update_neighbors::<WendlandC2>()?,
            }
            self.timings.add_time(Pass::Neighbors, t);
            let t = Instant::now();
            match self.cfg.kernel {
                KernelKind::CubicSpline => self.shift_pass::<CubicSpline>(coef),
                KernelKind::WendlandC2 => self.shift_pass::<WendlandC2>(coef),
            }
            self.timings.record(Pass::Shifting, t);
        }
        match self.cfg.kernel {
            KernelKind::CubicSpline => self.advance_rates::<CubicSpline>(dt)?,
            KernelKind::WendlandC2 => self.advance_rates::<WendlandC2>(dt)?,
        }
        let t1 = Instant::now();
        kick(&mut self.p, 0.5 * dt);
        self.time += dt;
        self.step += 1;
        self.timings.add_time(Pass::Integrate, t1);
        if self.has_buffers {
            let t = Instant::now();
            self.transfer_buffers();
            self.timings.record(Pass::BufferTransfer, t);
        }
        let t2 = Instant::now();
        self.check_state()?;
        self.timings.add_time(Pass::Integrate, t2);
        self.timings.steps += 1;
        Ok(())
    }

    /// Particles across the buffer planes (between steps, outside every parallel pass).
    fn transfer_buffers(&mut self) {
        let c = buffers::transfer(&mut self.p, &self.cfg, &self.eos, &mut self.buffer_scratch);
        self.mass_injected += c.injected;
        self.mass_removed += c.removed;
        if c.respawned {
            // Spawned and parked particles change neighbour sets: rebuild at the next step.
            self.list_radius = 0.0;
            let n = self.p.len();
            self.scratch_p.resize(n, 0.0);
            self.scratch_rho.resize(n, 0.0);
        }
    }

    /// Particle shifting on the neighbour list, densities and normals of the last rate pass
    /// (the Verlet check of the next step sees the shift as part of the displacement).
    fn shift_pass<K: Kernel<D>>(&mut self, coef: ParticleShifting) {
        let mut out = std::mem::take(&mut self.scratch_shift);
        out.resize(self.p.len(), (VecD::<D>::zeros(), 0.0));
        let normals = (!self.cfg.interfaces.is_empty()).then_some((&self.p.normal[..], self.cfg.csf_threshold));
        shift_displacements::<K, D>(&self.ctx(), coef, normals, self.cfg.energy, &mut out);
        let domain = &self.cfg.domain;
        let p = &mut self.p;
        p.x.par_iter_mut().zip(p.temperature.par_iter_mut()).zip(out.par_iter()).with_min_len(MIN_ROWS).for_each(|((x, t), (dr, dt_shift))| {
            *x = domain.wrap(*x + dr);
            *t += dt_shift;
        });
        self.scratch_shift = out;
    }

    /// Neighbours at the drifted positions, the density drift, then the accelerations.
    fn advance_rates<K: Kernel<D>>(&mut self, dt: Real) -> Result<()> {
        let t0 = Instant::now();
        self.rate_time = self.time + dt;
        self.update_neighbors::<K>()?;
        self.timings.record(Pass::Neighbors, t0);
        let t1 = Instant::now();
        match self.cfg.formulation {
            Formulation::Paper => {
                // With the transport velocity the continuity sum takes ṽ = v + dv.
                let transport = self.cfg.transport_velocity.is_some();
                if transport {
                    let mut saved = std::mem::take(&mut self.scratch_v_transport);
                    saved.clone_from(&self.p.v);
                    self.scratch_v_transport = saved;
                    let p = &mut self.p;
                    p.v.par_iter_mut().zip(p.dv_tvf.par_iter()).with_min_len(MIN_ROWS).for_each(|(v, dv)| *v += dv);
                }
                self.density_pass::<K>();
                if transport {
                    std::mem::swap(&mut self.p.v, &mut self.scratch_v_transport);
                }
                drift_density(&mut self.p, dt, self.cfg.smoothing);
            }
            Formulation::HuAdams2006 => self.number_density_pass::<K>(),
        }
        self.timings.record(Pass::Density, t1);
        if self.cfg.energy {
            self.wall_temperature_pass::<K>();
        }
        self.interface_passes::<K>();
        self.force_passes::<K>();
        if self.cfg.energy {
            self.advance_temperature(dt);
        }
        Ok(())
    }

    /// Accelerations of the current state from scratch (start of a run, or after edits).
    fn compute_rates(&mut self) -> Result<()> {
        match self.cfg.kernel {
            KernelKind::CubicSpline => self.compute_rates_with::<CubicSpline>(),
            KernelKind::WendlandC2 => self.compute_rates_with::<WendlandC2>(),
        }
    }

    fn compute_rates_with<K: Kernel<D>>(&mut self) -> Result<()> {
        self.rate_time = self.time;
        let t0 = Instant::now();
        self.update_neighbors::<K>()?;
        self.timings.record(Pass::Neighbors, t0);
        let t1 = Instant::now();
        match self.cfg.formulation {
            // ρ̇ is only needed for f_i (grad-h) here; the density itself does not move.
            Formulation::Paper => self.density_pass::<K>(),
            Formulation::HuAdams2006 => self.number_density_pass::<K>(),
        }
        self.timings.record(Pass::Density, t1);
        if self.cfg.energy {
            self.wall_temperature_pass::<K>();
            let t2 = Instant::now();
            update_properties(&mut self.p, &self.cfg);
            self.timings.record(Pass::Temperature, t2);
        }
        self.interface_passes::<K>();
        self.force_passes::<K>();
        Ok(())
    }

    fn number_density_pass<K: Kernel<D>>(&mut self) {
        let mut rho = std::mem::take(&mut self.p.rho);
        number_density::<K, D>(&self.ctx(), &mut rho);
        self.p.rho = rho;
    }

    fn wall_temperature_pass<K: Kernel<D>>(&mut self) {
        if !self.has_walls {
            return;
        }
        let t0 = Instant::now();
        let mut t = std::mem::take(&mut self.scratch_p);
        extrapolate_wall_temperature::<K, D>(&self.ctx(), &mut t);
        // Fluid entries are copies of their own temperature, so one swap updates the walls.
        self.scratch_p = std::mem::replace(&mut self.p.temperature, t);
        self.timings.record(Pass::WallTemperature, t0);
    }

    /// T_{n+1} = T_n + dt dT/dt, the rate gathered by the momentum pass at the drifted positions
    /// with the properties of T_n, then the properties of T_{n+1}. The forces of this step saw
    /// σ, μ and ∇T of T_n: a lag of one step, of the explicit T update's own order, which saves
    /// the energy equation a pair pass of its own.
    fn advance_temperature(&mut self, dt: Real) {
        let t0 = Instant::now();
        let p = &mut self.p;
        p.temperature.par_iter_mut().zip(p.dtemp.par_iter()).with_min_len(MIN_ROWS).for_each(|(t, dt_rate)| *t += dt * dt_rate);
        update_properties(&mut self.p, &self.cfg);
        self.timings.record(Pass::Temperature, t0);
    }

    /// Colour, colour gradient and curvature (paper eqs 12, 14, 16), when there is an interface.
    fn interface_passes<K: Kernel<D>>(&mut self) {
        let Some(it) = self.cfg.interfaces.first().copied() else { return };
        let t0 = Instant::now();
        let mut c = std::mem::take(&mut self.p.colour);
        // Adhesion and continuation continue the colour into the wetting walls at the contact
        // angle; continuation takes the walls' normals from it as well.
        let continued = self.has_wetting && self.cfg.wetting_model == WettingModel::Continuation;
        let ghost = self.has_wetting && self.cfg.wetting_model != WettingModel::ContactLineForce;
        smoothed_colour::<K, D>(&self.ctx(), &it, &mut c);
        if self.cfg.colour_passes > 0 {
            let mut scratch = std::mem::take(&mut self.scratch_kappa.0);
            resmooth_colour::<K, D>(&self.ctx(), self.cfg.colour_passes, &mut c, &mut scratch);
            self.scratch_kappa.0 = scratch;
        }
        let mut ghost_n = std::mem::take(&mut self.ghost_normal);
        if ghost {
            let mut scratch = std::mem::take(&mut self.scratch_kappa.0);
            ghost_n.resize(c.len(), VecD::<D>::zeros());
            ghost_wall_colour::<K, D>(&self.ctx(), &self.cells, &mut c, &mut ghost_n, &mut scratch);
            self.scratch_kappa.0 = scratch;
        }
        self.p.colour = c;
        self.timings.record(Pass::Colour, t0);
        let t1 = Instant::now();
        let mut n = std::mem::take(&mut self.p.normal);
        if it.dsigma_dt != 0.0 {
            let mut gt = std::mem::take(&mut self.p.grad_t);
            colour_gradient::<K, D>(&self.ctx(), &self.p.colour, &mut n, Some(&mut gt), self.has_wetting && !ghost);
            self.p.grad_t = gt;
        } else {
            colour_gradient::<K, D>(&self.ctx(), &self.p.colour, &mut n, None, self.has_wetting && !ghost);
        }
        self.timings.record(Pass::ColourGradient, t1);
        if self.has_wetting {
            let t2 = Instant::now();
            let mut out = std::mem::take(&mut self.scratch_n);
            out.resize(n.len(), VecD::<D>::zeros());
            let blend = if ghost { self.cfg.wetting_blend } else { 0.0 };
            contact_angle_normals::<K, D>(&self.ctx(), &n, self.cfg.csf_threshold, blend, ghost, continued.then_some(&ghost_n[..]), &mut out);
            self.scratch_n = n;
            n = out;
            self.timings.record(Pass::ContactAngle, t2);
        }
        self.ghost_normal = ghost_n;
        self.p.normal = n;
        let t3 = Instant::now();
        let mut k = std::mem::take(&mut self.p.curvature);
        curvature::<K, D>(&self.ctx(), &self.p.normal, self.cfg.csf_threshold, &mut k);
        if self.cfg.curvature_passes > 0 {
            let (mut scratch, mut weights) = std::mem::take(&mut self.scratch_kappa);
            band_curvature::<K, D>(&self.ctx(), &self.p.normal, self.cfg.csf_threshold, self.cfg.curvature_passes, &mut k, &mut scratch, &mut weights);
            self.scratch_kappa = (scratch, weights);
        }
        self.p.curvature = k;
        self.timings.record(Pass::Curvature, t3);
        if it.dsigma_dt != 0.0 && self.cfg.marangoni_interface_gradient {
            let t4 = Instant::now();
            let mut out = std::mem::take(&mut self.scratch_n);
            out.resize(self.p.len(), VecD::<D>::zeros());
            interface_tangential_gradient::<K, D>(&self.ctx(), &it, self.cfg.csf_threshold, &self.p.grad_t, &mut out);
            self.scratch_n = std::mem::replace(&mut self.p.grad_t, out);
            self.timings.record(Pass::ColourGradient, t4);
        }
    }

    fn density_pass<K: Kernel<D>>(&mut self) {
        let grad_h = self.cfg.smoothing == SmoothingMode::GradH;
        let mut f = std::mem::take(&mut self.p.f_gradh);
        let mut drho = std::mem::take(&mut self.p.drho);
        density_rate::<K, D>(&self.ctx(), grad_h, &mut f, &mut drho);
        self.p.f_gradh = f;
        self.p.drho = drho;
    }

    /// Verlet list over the cell list: the CSR list is built with radius (1 + skin) × support
    /// and reused until some pair could have come within the support, i.e. until
    /// support_now + 2 max|x − x_built| exceeds the list radius. Passes test r against their own
    /// kernel support, so a longer list changes no result, only the cost.
    fn update_neighbors<K: Kernel<D>>(&mut self) -> Result<()> {
        let h_max = self.p.h.par_iter().with_min_len(4096).copied().reduce(|| 0.0, Real::max);
        let support = K::SUPPORT * h_max;
        if self.list_radius > 0.0 && self.x_built.len() == self.p.len() {
            let domain = &self.cfg.domain;
            let max_disp = self.p.x.par_iter().zip(self.x_built.par_iter()).with_min_len(4096).map(|(x, x0)| domain.min_image(x - x0).norm_squared()).reduce(|| 0.0, Real::max).sqrt();
            if support + 2.0 * max_disp <= self.list_radius {
                return Ok(());
            }
        }
        // The skin must leave 3 cells on every periodic axis.
        let mut skin = self.cfg.neighbor_skin;
        for k in 0..D {
            if self.cfg.domain.periodic[k] {
                skin = skin.min((self.cfg.domain.length()[k] / (3.0 * support) - 1.0).max(0.0) * 0.999);
            }
        }
        let cutoff = support * (1.0 + skin);
        bin_cells(&mut self.cells, &self.cfg.domain, &self.p, &self.p.x, self.has_buffers, cutoff, self.step, self.time)?;
        self.since_sort += 1;
        if self.since_sort >= self.cfg.resort_every {
            self.p.permute(&self.cells.order);
            self.cells.apply_sort();
            self.since_sort = 0;
        }
        self.nbrs.build(&self.cells, &self.cfg.domain, &self.p.x, |_, _| cutoff);
        self.x_built.clone_from(&self.p.x);
        self.list_radius = cutoff;
        self.rebuilds += 1;
        Ok(())
    }

    /// EOS, wall extrapolation and the momentum pass.
    fn force_passes<K: Kernel<D>>(&mut self) {
        let t0 = Instant::now();
        {
            let eos = &self.eos;
            let (pr, rho, phase, kind) = (&mut self.p.p, &self.p.rho, &self.p.phase, &self.p.kind);
            pr.par_iter_mut().enumerate().with_min_len(MIN_ROWS).for_each(|(i, pi)| {
                if kind[i] == Kind::Fluid {
                    *pi = eos[phase[i] as usize].pressure(rho[i]);
                }
            });
        }
        self.timings.record(Pass::Eos, t0);
        if self.has_buffers {
            let t = Instant::now();
            self.buffer_state_pass::<K>();
            self.timings.record(Pass::BufferState, t);
        }
        if self.has_walls {
            let t = Instant::now();
            let mut wp = std::mem::take(&mut self.scratch_p);
            let mut wr = std::mem::take(&mut self.scratch_rho);
            let mut vg = std::mem::take(&mut self.p.v_ghost);
            extrapolate_walls::<K, D>(&self.ctx(), &mut wp, &mut wr, &mut vg);
            self.p.v_ghost = vg;
            let p = &mut self.p;
            p.p.par_iter_mut().zip(p.rho.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (pi, ri))| {
                if p.kind[i] == Kind::Wall {
                    *pi = wp[i];
                    *ri = wr[i];
                }
            });
            self.scratch_p = wp;
            self.scratch_rho = wr;
            if !self.cfg.interfaces.is_empty() {
                let mut wp = std::mem::take(&mut self.wall_pressure);
                extrapolate_wall_pressure_by_phase::<K, D>(&self.ctx(), &mut wp);
                self.wall_pressure = wp;
            }
            self.timings.record(Pass::Walls, t);
        }
        let t1 = Instant::now();
        let grad_h = self.cfg.smoothing == SmoothingMode::GradH;
        let (gauge, g) = match self.cfg.interfaces.first() {
            Some(it) if self.cfg.laplace_gauge && !self.has_wetting => laplace_gauge(&self.ctx(), it, self.cfg.csf_threshold),
            _ => (Vec::new(), 0.0),
        };
        let mut a = std::mem::take(&mut self.p.a);
        let mut dtemp = std::mem::take(&mut self.p.dtemp);
        let terms = self.cfg.energy_terms;
        let mut nb = std::mem::take(&mut self.scratch_nb);
        match (self.cfg.formulation, self.cfg.energy) {
            (Formulation::Paper, false) => acceleration_in::<K, D, false>(&self.ctx(), grad_h, &gauge, terms, &mut nb, &mut a, &mut dtemp),
            (Formulation::Paper, true) => acceleration_in::<K, D, true>(&self.ctx(), grad_h, &gauge, terms, &mut nb, &mut a, &mut dtemp),
            (Formulation::HuAdams2006, false) => acceleration_hu_adams_in::<K, D, false>(&self.ctx(), &gauge, terms, &mut nb, &mut a, &mut dtemp),
            (Formulation::HuAdams2006, true) => acceleration_hu_adams_in::<K, D, true>(&self.ctx(), &gauge, terms, &mut nb, &mut a, &mut dtemp),
        }
        self.scratch_nb = nb;
        self.p.dtemp = dtemp;
        if self.cfg.viscous_transpose {
            viscous_transpose::<K, D>(&self.ctx(), &mut a);
        }
        self.timings.record(Pass::Momentum, t1);
        if let (Some(beta), true) = (self.cfg.transport_velocity, self.cfg.advection) {
            let t = Instant::now();
            let mut ab = std::mem::take(&mut self.p.a_tvf);
            transport_terms::<K, D>(&self.ctx(), beta, &self.p.dv_tvf, &mut ab, &mut a);
            self.p.a_tvf = ab;
            self.timings.record(Pass::Transport, t);
        }
        if let Some(it) = self.cfg.interfaces.first() {
            let t = Instant::now();
            let mut a_s = std::mem::take(&mut self.p.a_surface);
            let mut mg = std::mem::take(&mut self.p.marangoni);
            surface_acceleration(&self.ctx(), it, self.cfg.csf_threshold, self.cfg.csf_density_scaled, g, &mut a_s, &mut mg);
            self.surface_force_removed = None;
            if self.cfg.csf_balance && !self.has_wetting {
                self.surface_force_removed = balance_closed_interface(&self.ctx(), &mut a_s);
            }
            a.par_iter_mut().zip(a_s.par_iter()).with_min_len(MIN_ROWS).for_each(|(ai, si)| *ai += si);
            if self.has_wetting {
                match self.cfg.wetting_model {
                    WettingModel::Adhesion => {
                        let mut share = std::mem::take(&mut self.scratch_v);
                        wall_force_to_fluid::<K, D>(&self.ctx(), it, self.cfg.csf_threshold, self.cfg.csf_density_scaled, &mut share, &mut a, &mut a_s);
                        self.scratch_v = share;
                    }
                    WettingModel::ContactLineForce => contact_line_acceleration::<K, D>(&self.ctx(), it, self.cfg.csf_threshold, self.cfg.csf_density_scaled, &mut a, &mut a_s),
                    // The walls' force is that of the continued interface, which no fluid has.
                    WettingModel::Continuation => {}
                }
            }
            self.p.a_surface = a_s;
            self.p.marangoni = mg;
            self.timings.record(Pass::SurfaceForce, t);
        }
        self.p.a = a;
    }

    /// Inlet pressure extrapolated from the fluid (with the density the EOS gives it) and
    /// the outlet velocity.
    fn buffer_state_pass<K: Kernel<D>>(&mut self) {
        let mut ip = std::mem::take(&mut self.scratch_p);
        extrapolate_inlet_pressure::<K, D>(&self.ctx(), &mut ip);
        let eos = &self.eos;
        let p = &mut self.p;
        p.p.par_iter_mut().zip(p.rho.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (pi, ri))| {
            if p.kind[i] == Kind::Inlet {
                *pi = ip[i];
                *ri = eos[p.phase[i] as usize].density(ip[i]);
            }
        });
        self.scratch_p = ip;
        if let Some(b) = buffers::find(&self.cfg, BufferKind::Outlet) {
            let mut v = std::mem::take(&mut self.scratch_v);
            let mut op = std::mem::take(&mut self.scratch_p);
            v.resize(self.p.len(), VecD::<D>::zeros());
            op.resize(self.p.len(), 0.0);
            let mut memory = std::mem::take(&mut self.outlet_memory);
            extrapolate_outlet::<K, D>(&self.ctx(), &b, self.rate_time, &mut memory, &mut v, &mut op);
            self.outlet_memory = memory;
            std::mem::swap(&mut self.p.v, &mut v);
            let eos = &self.eos;
            let p = &mut self.p;
            p.p.par_iter_mut().zip(p.rho.par_iter_mut()).enumerate().with_min_len(MIN_ROWS).for_each(|(i, (pi, ri))| {
                if p.kind[i] == Kind::Outlet && op[i] != *pi {
                    *pi = op[i];
                    *ri = eos[p.phase[i] as usize].density(op[i]);
                }
            });
            self.scratch_v = v;
            self.scratch_p = op;
        }
    }

    fn ctx(&self) -> Ctx<'_, D> {
        Ctx { p: &self.p, nbrs: &self.nbrs, domain: &self.cfg.domain, cfg: &self.cfg, eos: &self.eos, wall_pressure: &self.wall_pressure }
    }

    /// Stop loudly on NaN, on speeds the weakly compressible model cannot represent, or on
    /// collapsed density, naming particle, field and likely cause.
    fn check_state(&self) -> Result<()> {
        let p = &self.p;
        let c_max: Vec<Real> = self.cfg.fluids.iter().map(|f| self.cfg.max_mach * f.c0).collect();
        let rho0: Vec<Real> = self.cfg.fluids.iter().map(|f| f.rho0).collect();
        let domain = &self.cfg.domain;
        let inside_walls = |x: &VecD<D>| self.cfg.fluid_bounds.as_ref().is_none_or(|(lo, hi)| (0..D).all(|k| x[k] >= lo[k] && x[k] <= hi[k]));
        let bad = (0..p.len()).into_par_iter().with_min_len(4096).find_first(|&i| {
            p.kind[i] == Kind::Fluid
                && !(p.x[i].iter().all(|c| c.is_finite())
                    && domain.contains(&p.x[i])
                    && inside_walls(&p.x[i])
                    && p.v[i].iter().all(|c| c.is_finite())
                    && p.rho[i].is_finite()
                    && p.temperature[i].is_finite()
                    && p.v[i].norm() <= c_max[p.phase[i] as usize]
                    && (0.5..2.0).contains(&(p.rho[i] / rho0[p.phase[i] as usize])))
        });
        let Some(i) = bad else { return Ok(()) };
        let id = p.id[i] as usize;
        let hint = "the time step is too large for the forces, or the sound speed is too low for the flow; lower the CFL factors or dt, raise the sound speed, or refine the resolution".to_string();
        let field = if !p.x[i].iter().all(|c| c.is_finite()) {
            "position"
        } else if !domain.contains(&p.x[i]) {
            return Err(SphError::OutOfDomain {
                index: id,
                step: self.step,
                time: self.time,
                position: p.x[i].iter().copied().collect(),
                min: domain.min.iter().copied().collect(),
                max: domain.max.iter().copied().collect(),
            });
        } else if !inside_walls(&p.x[i]) {
            let (lo, hi) = self.cfg.fluid_bounds.as_ref().expect("only set bounds reject");
            let k = (0..D).find(|&k| p.x[i][k] < lo[k] || p.x[i][k] > hi[k]).unwrap_or(0);
            return Err(SphError::Unstable {
                field: "position",
                index: id,
                step: self.step,
                time: self.time,
                value: p.x[i][k],
                limit: if p.x[i][k] < lo[k] { lo[k] } else { hi[k] },
                hint: format!("a fluid particle crossed a wall on axis {k} (it is past the first dummy layer): the pressure near the wall is probably negative (raise the background pressure), or the time step is too large; the walls need as many layers as the kernel support"),
            });
        } else if !p.v[i].iter().all(|c| c.is_finite()) {
            "velocity"
        } else if !p.rho[i].is_finite() {
            "density"
        } else if !p.temperature[i].is_finite() {
            "temperature"
        } else if !(0.5..2.0).contains(&(p.rho[i] / rho0[p.phase[i] as usize])) {
            return Err(SphError::Unstable {
                field: "density",
                index: id,
                step: self.step,
                time: self.time,
                value: p.rho[i],
                limit: if p.rho[i] < rho0[p.phase[i] as usize] { 0.5 * rho0[p.phase[i] as usize] } else { 2.0 * rho0[p.phase[i] as usize] },
                hint: format!("density left [0.5, 2] x rho0: particles are clumping or tearing apart (weak compressibility no longer holds); {hint}"),
            });
        } else {
            return Err(SphError::Unstable {
                field: "speed",
                index: id,
                step: self.step,
                time: self.time,
                value: p.v[i].norm(),
                limit: c_max[p.phase[i] as usize],
                hint: format!("speed above max_mach = {} of the sound speed: weak compressibility no longer holds; {hint}", self.cfg.max_mach),
            });
        };
        Err(SphError::NonFinite { field, index: id, step: self.step, time: self.time, hint })
    }

    /// Total momentum of the fluid (for conservation checks).
    pub fn momentum(&self) -> VecD<D> {
        let p = &self.p;
        (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).fold(VecD::<D>::zeros(), |s, i| s + p.v[i] * p.mass[i])
    }
}

/// Bin `x` into the cells (parked reserve slots left out when the scene has buffers); an
/// out-of-domain particle is named by its id.
#[allow(clippy::too_many_arguments)]
fn bin_cells<const D: usize>(cells: &mut CellList<D>, domain: &crate::neighbors::Domain<D>, p: &Particles<D>, x: &[VecD<D>], has_buffers: bool, cutoff: Real, step: u64, time: Real) -> Result<()>
where
    Dim<D>: DimOps,
{
    let built = if has_buffers {
        let kind = &p.kind;
        cells.build_skipping(domain, x, cutoff, |i| kind[i] == Kind::Parked)
    } else {
        cells.build(domain, x, cutoff)
    };
    built.map_err(|e| match e {
        SphError::OutOfDomain { index, position, min, max, .. } => SphError::OutOfDomain { index: p.id[index] as usize, step, time, position, min, max },
        other => other,
    })
}
