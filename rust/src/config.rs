//! Typed run configuration. Strings are matched once, at the Python boundary.
use crate::error::{Result, SphError};
use crate::materials::ThermalProps;
use crate::neighbors::Domain;
use crate::{Real, VecD};

/// Which smoothing kernel the passes use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// [`crate::kernel::CubicSpline`], the paper's.
    CubicSpline,
    /// [`crate::kernel::WendlandC2`].
    WendlandC2,
}

/// Fixed smoothing length, or variable h with the grad-h terms of paper eqs 5–8.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmoothingMode {
    /// h constant per particle; no grad-h work is done.
    Fixed,
    /// h ρ^(1/D) constant (paper eq 7 integrated) and the correction f_i of eq 8.
    GradH,
}

/// Velocity condition that dummy wall particles impose on the viscous term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallSlip {
    /// Ghost velocity 2 v_wall − ṽ_fluid (Adami, Hu & Adams 2012, eq 23).
    NoSlip,
    /// Walls take no part in the viscous term: zero shear stress.
    FreeSlip,
}

/// Which discrete multiphase equations the fluid passes use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// The paper's: continuity density (eq 5) and the momentum equation eq 6 with masses.
    Paper,
    /// Hu & Adams (2006): density from the particle number density, inter-particle averaged
    /// pressure and harmonic-mean viscosity; sharp across density and viscosity jumps.
    HuAdams2006,
}

/// How wetting walls impose their contact angle ([`crate::physics::wetting`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WettingModel {
    /// Brackbill et al. (1992) wall adhesion: the normal at the wall set to the contact angle,
    /// the walls' colour continued at that angle (Ding & Spelt 2007), and the wall particles'
    /// CSF force handed to the fluid.
    Adhesion,
    /// The interface continued into the wall at the contact angle, colour and normals both
    /// (Ding & Spelt 2007), with no force handed out: an experimental model
    /// (docs/validation.md, thirty-first stop).
    Continuation,
    /// Huber et al. (2016) contact-line force σ (cos θ_eq − cos θ) on the fluid's own normals.
    ContactLineForce,
}

/// Weights of the interface-aware Fickian particle shifting ([`crate::physics::shifting`],
/// after Lind et al. 2012): δr = −h² (A_ρ ∇C + A_C ∇̃C) per step, C = ρ/ρ0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleShifting {
    /// A_ρ of the difference-form (smoothed) gradient, whose target is uniform density.
    pub density_gradient: Real,
    /// A_C of Lind et al.'s kernel-sum gradient with the tensile term, which spreads pairs.
    pub concentration: Real,
}

/// A fluid–fluid interface with its surface tension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interface {
    /// Index of the first fluid.
    pub a: u32,
    /// Index of the second fluid; its particles carry colour 1.
    pub b: u32,
    /// Surface tension σ(T_ref) [N/m].
    pub sigma: Real,
    /// dσ/dT [N/(m K)]: σ(T) = σ + σ_T (T − T_ref); 0 holds σ fixed (no Marangoni stress).
    pub dsigma_dt: Real,
    /// Reference temperature of σ [K].
    pub t_ref: Real,
}

impl Interface {
    /// σ(T).
    #[inline]
    pub fn sigma_at(&self, t: Real) -> Real {
        self.sigma + self.dsigma_dt * (t - self.t_ref)
    }
}

/// Which terms of the energy equation (paper eq 3) run besides conduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct EnergyTerms {
    /// −p ∇·v.
    pub pressure_work: bool,
    /// Viscous dissipation Φ.
    pub viscous_dissipation: bool,
}

/// Material constants of one fluid phase.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidProps {
    /// Name, for messages.
    pub name: String,
    /// Reference density ρ0 [kg/m^D].
    pub rho0: Real,
    /// Reference sound speed c0 [m/s].
    pub c0: Real,
    /// Tait exponent γ.
    pub gamma: Real,
    /// Dynamic viscosity μ [Pa s].
    pub mu: Real,
    /// Background pressure added to the Tait law [Pa].
    pub p_background: Real,
    /// Temperature laws (viscosity, conductivity, heat capacity, source); required when the
    /// energy equation is on, and then μ(T) replaces `mu`.
    pub thermal: Option<ThermalProps>,
}

/// Monaghan (1992) artificial viscosity coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArtificialViscosity {
    /// Linear coefficient α.
    pub alpha: Real,
    /// Quadratic coefficient β.
    pub beta: Real,
}

/// Safety factors of the time-step limits (DESIGN §5; Morris et al. 1997).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cfl {
    /// dt ≤ C h / (c + |v|max).
    pub acoustic: Real,
    /// dt ≤ C h² / ν_max.
    pub viscous: Real,
    /// dt ≤ C sqrt(h / |a|max).
    pub force: Real,
    /// dt ≤ C sqrt(ρ_min h³ / (2π σ_max)) (Brackbill et al. 1992; Morris 2000).
    pub capillary: Real,
    /// dt ≤ C h² / α_max, α = k/(ρ c_p).
    pub thermal: Real,
}

impl Default for Cfl {
    fn default() -> Self {
        Cfl { acoustic: 0.5, viscous: 0.125, force: 0.25, capillary: 0.25, thermal: 0.125 }
    }
}

/// Which way a buffer zone works ([`crate::buffers`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BufferKind {
    /// Injects particles of prescribed velocity, temperature and phase.
    Inlet,
    /// Takes particles out of the fluid at a prescribed pressure and removes them.
    Outlet,
}

/// An inflow or outflow buffer: a slab of one buffer length along `axis`, on the upstream
/// (inlet) or downstream (outlet) side of the plane `x[axis] = boundary`.
///
/// With ξ = direction (x[axis] − boundary), the inlet holds ξ ∈ [−length, 0) and its particles
/// join the fluid at ξ ≥ 0; the outlet holds ξ ∈ [0, length): fluid particles become outlet
/// particles at ξ ≥ 0 and are parked at ξ ≥ length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Buffer {
    /// Inlet or outlet.
    pub kind: BufferKind,
    /// Axis normal to the buffer plane (must not be periodic).
    pub axis: usize,
    /// +1 when the flow goes towards +axis through the buffer, −1 otherwise.
    pub direction: Real,
    /// Coordinate of the buffer/fluid plane [m].
    pub boundary: Real,
    /// Buffer length along the axis [m] (at least the kernel support).
    pub length: Real,
    /// Outlet: the pressure held on its particles [Pa] (None: the fluid's background pressure).
    pub pressure: Option<Real>,
    /// Outlet: how its pressure is set ([`OutletMode`]; ignored on an inlet).
    pub outlet_mode: OutletMode,
}

/// How an outlet sets the pressure of its particles ([`crate::buffers::extrapolate_outlet`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutletMode {
    /// Holds the outlet pressure: anchors the level, reflects sound waves whole and inverted.
    Held,
    /// Outgoing Riemann invariant from the fluid, incoming one from the outlet pressure and a
    /// low-passed reference velocity: waves leave, the level stays at the outlet pressure.
    #[default]
    Characteristic,
}

/// Everything a [`crate::Simulation`] needs besides the particles.
#[derive(Clone, Debug)]
pub struct Config<const D: usize> {
    /// Box covered by the cell list, wall particles included; periodic axes wrap.
    pub domain: Domain<D>,
    /// Kernel.
    pub kernel: KernelKind,
    /// Fixed h or grad-h.
    pub smoothing: SmoothingMode,
    /// Body acceleration [m/s²].
    pub gravity: VecD<D>,
    /// Fluid phases; a particle's `phase` indexes this list.
    pub fluids: Vec<FluidProps>,
    /// Multiphase formulation.
    pub formulation: Formulation,
    /// Energy equation (paper eq 3) on: temperature, conduction, T-dependent properties.
    pub energy: bool,
    /// Optional terms of the energy equation.
    pub energy_terms: EnergyTerms,
    /// Fluid–fluid interfaces with surface tension (CSF); at most one in this version.
    pub interfaces: Vec<Interface>,
    /// ξ h of the normal threshold of paper eq 15 (ξ = csf_threshold / h; paper: 1e-4).
    pub csf_threshold: Real,
    /// Divide the CSF force by the mean density of the two phases instead of the particle's
    /// own (Brackbill et al. 1992, density-scaled δ): keeps light-phase accelerations bounded
    /// at large density ratios; identical at ratio 1.
    pub csf_density_scaled: bool,
    /// Sweeps of the across-band curvature average
    /// ([`crate::physics::surface_tension::band_curvature`]) before the CSF force; 0 = eq 16's
    /// κ as it is.
    pub curvature_passes: usize,
    /// Further Shepard sweeps of the smoothed colour before the normal and curvature
    /// ([`crate::physics::surface_tension::resmooth_colour`]); 0 = eq 12's colour as it is.
    pub colour_passes: usize,
    /// Remove the net surface force of a closed interface every step
    /// ([`crate::physics::surface_tension::balance_closed_interface`]); skipped while the
    /// interface band touches a wall.
    pub csf_balance: bool,
    /// Remove that net force as a normal traction (n̂n̂ᵀ N⁻¹ F per unit δ-volume, N the band's
    /// Σ δ V n̂n̂ᵀ) instead of a uniform one, whose tangential part drives the drop like a
    /// Marangoni stress; a band whose N is singular (a flat layer) takes the uniform one.
    pub csf_balance_normal: bool,
    /// Carry the uniform part σ0 κ̄ of the capillary force as a pressure gauge
    /// ([`crate::physics::surface_tension::laplace_gauge`]), so that the pressure operator and
    /// the capillary force it balances are the same discrete operator. Ignored in scenes with
    /// wetting walls.
    pub laplace_gauge: bool,
    /// Add the (∇v)ᵀ∇μ part of the viscous stress divergence that the Laplacian viscous terms
    /// leave out ([`crate::physics::viscosity::viscous_transpose`]): the normal viscous stress
    /// jump at an interface between fluids of different viscosity.
    pub viscous_transpose: bool,
    /// Laminar viscosity between fluid particles in the central pair form
    /// ([`crate::physics::viscosity::central_pair_direction`]), whose continuum limit is the
    /// divergence of the full Newtonian stress μ(∇v + ∇vᵀ) (plus a bulk viscosity), instead of
    /// the Laplacian ∇·(μ∇v): with it the tangential stress balance at a curved interface
    /// between fluids of different viscosity carries the [μ] κ u_t term that the Laplacian form
    /// leaves out. Wall pairs keep the Laplacian form.
    pub viscous_central: bool,
    /// Split the Marangoni traction between the two fluids of an interface in proportion to
    /// their viscosities ([`crate::physics::surface_tension::marangoni_share`]) instead of as
    /// the CSF's normal part is split (`csf_density_scaled`): a tangential force spread over
    /// the band across a viscosity jump otherwise opens a velocity jump of order
    /// F w (1/μ_a − 1/μ_b) there.
    pub marangoni_viscosity_split: bool,
    /// Take the Marangoni stress of every band particle with the interface's tangential
    /// temperature gradient ([`crate::physics::surface_tension::interface_tangential_gradient`]):
    /// a quadratic fitted one-sided to the particle's own fluid, at the nearest interface point.
    /// Off, each particle uses its own two-sided ∇T, which a band half-width from the interface
    /// differs from the interface's wherever the tangential gradient varies across the band.
    pub marangoni_interface_gradient: bool,
    /// Weight of the contact-angle direction on fluid interface particles near a wetting wall
    /// ([`crate::physics::wetting`]): 0 sets it on the wall particles only, 1 blends it fully.
    pub wetting_blend: Real,
    /// Contact-angle model of wetting walls.
    pub wetting_model: WettingModel,
    /// Artificial viscosity (α = β = 0 switches it off).
    pub artificial_viscosity: ArtificialViscosity,
    /// Wall velocity condition.
    pub wall_slip: WallSlip,
    /// Time-step safety factors.
    pub cfl: Cfl,
    /// A user-fixed time step, checked against the limits.
    pub dt_fixed: Option<Real>,
    /// Run a fixed dt above a limit anyway.
    pub dt_override: bool,
    /// δ of the density diffusion term (δ-SPH; 0 switches it off, 0.1 is usual).
    pub density_diffusion: Real,
    /// Move the particles with the flow (true, the Lagrangian method). False keeps them in
    /// place (Eulerian SPH): valid only for creeping flow with a fixed interface (Re, Ma → 0,
    /// no convection); it isolates the discrete operators from particle disorder.
    pub advection: bool,
    /// Particle shifting after each drift (None: off, the default).
    pub particle_shifting: Option<ParticleShifting>,
    /// β of the transport-velocity formulation (background pressure β ρ0 c0² in the advection
    /// velocity only, [`crate::physics::transport`]); None: off, the default.
    pub transport_velocity: Option<Real>,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Verlet skin of the neighbour list as a fraction of the kernel support (0: rebuild
    /// every step).
    pub neighbor_skin: Real,
    /// Re-sort particle data by cell every this many neighbour-list builds (locality; the cell list itself is
    /// rebuilt every step).
    pub resort_every: u32,
    /// A fluid speed above this fraction of the sound speed stops the run (weak compressibility
    /// no longer holds: the run is going unstable).
    pub max_mach: Real,
    /// Inflow/outflow buffers (at most one inlet and one outlet in this version).
    pub buffers: Vec<Buffer>,
    /// Parked reserve slots allocated at start-up for the inlet (more are added between steps
    /// if the inlet runs out).
    pub reserve: usize,
    /// Where fluid may be: a fluid particle outside this box (per axis; ±∞ on axes without
    /// walls) has crossed a wall and the step fails loudly. The scene sets it to the fluid box
    /// widened to the first dummy layer on every walled side.
    pub fluid_bounds: Option<(VecD<D>, VecD<D>)>,
}

fn finite_pos(field: &str, v: Real) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(SphError::config(field, v, "a finite number > 0"));
    }
    Ok(())
}

impl<const D: usize> Config<D> {
    /// A configuration with defaults for everything but the domain and fluids.
    pub fn new(domain: Domain<D>, fluids: Vec<FluidProps>) -> Self {
        Config {
            domain,
            kernel: KernelKind::CubicSpline,
            smoothing: SmoothingMode::Fixed,
            gravity: VecD::<D>::zeros(),
            fluids,
            formulation: Formulation::Paper,
            energy: false,
            energy_terms: EnergyTerms::default(),
            interfaces: Vec::new(),
            csf_threshold: 1e-4,
            csf_density_scaled: true,
            curvature_passes: 0,
            colour_passes: 0,
            csf_balance: true,
            csf_balance_normal: true,
            laplace_gauge: false,
            viscous_transpose: false,
            viscous_central: false,
            marangoni_viscosity_split: true,
            marangoni_interface_gradient: true,
            wetting_blend: 1.0,
            wetting_model: WettingModel::Adhesion,
            artificial_viscosity: ArtificialViscosity { alpha: 0.0, beta: 0.0 },
            wall_slip: WallSlip::NoSlip,
            cfl: Cfl::default(),
            dt_fixed: None,
            dt_override: false,
            density_diffusion: 0.0,
            advection: true,
            particle_shifting: None,
            transport_velocity: None,
            threads: 0,
            neighbor_skin: 0.1,
            resort_every: 10,
            max_mach: 0.5,
            buffers: Vec::new(),
            reserve: 0,
            fluid_bounds: None,
        }
    }

    /// Check every value against its allowed range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        if self.fluids.is_empty() {
            return Err(SphError::config("fluids", "[]", "at least one fluid"));
        }
        let max_threads = max_threads();
        if self.threads > max_threads {
            return Err(SphError::config("threads", self.threads, format!("0 (all cores) to {max_threads} (4 x the {} cores this machine has)", max_threads / 4)));
        }
        for (k, f) in self.fluids.iter().enumerate() {
            finite_pos(&format!("fluids[{k}].density"), f.rho0)?;
            finite_pos(&format!("fluids[{k}].sound_speed"), f.c0)?;
            if !(f.gamma.is_finite() && f.gamma >= 1.0 && f.gamma <= 10.0) {
                return Err(SphError::config(format!("fluids[{k}].gamma"), f.gamma, "a number in [1, 10]"));
            }
            if !(f.mu.is_finite() && f.mu >= 0.0) {
                return Err(SphError::config(format!("fluids[{k}].viscosity"), f.mu, "a finite number >= 0 (dynamic viscosity, Pa s)"));
            }
            match (&f.thermal, self.energy) {
                (Some(t), _) => {
                    t.viscosity.validate(&format!("fluids[{k}].viscosity"))?;
                    t.conductivity.validate(&format!("fluids[{k}].conductivity"))?;
                    t.heat_capacity.validate(&format!("fluids[{k}].heat_capacity"))?;
                    if !t.heat_source.is_finite() {
                        return Err(SphError::config(format!("fluids[{k}].heat_source"), t.heat_source, "a finite number [W/m^3]"));
                    }
                }
                (None, true) => {
                    return Err(SphError::config(format!("fluids[{k}].conductivity"), "missing", "conductivity and heat_capacity for every fluid when energy is on"));
                }
                (None, false) => {}
            }
            if !f.p_background.is_finite() {
                return Err(SphError::config(format!("fluids[{k}].background_pressure"), f.p_background, "a finite number"));
            }
        }
        for (k, g) in self.gravity.iter().enumerate() {
            if !g.is_finite() {
                return Err(SphError::config(format!("gravity[{k}]"), g, "a finite number"));
            }
        }
        let av = self.artificial_viscosity;
        if !(av.alpha.is_finite() && (0.0..=10.0).contains(&av.alpha)) {
            return Err(SphError::config("artificial_viscosity.alpha", av.alpha, "a number in [0, 10]"));
        }
        if !(av.beta.is_finite() && (0.0..=10.0).contains(&av.beta)) {
            return Err(SphError::config("artificial_viscosity.beta", av.beta, "a number in [0, 10]"));
        }
        for (name, v, hi) in [("cfl.acoustic", self.cfl.acoustic, 1.0), ("cfl.viscous", self.cfl.viscous, 0.5), ("cfl.force", self.cfl.force, 1.0), ("cfl.capillary", self.cfl.capillary, 1.0), ("cfl.thermal", self.cfl.thermal, 0.5)] {
            if !(v.is_finite() && v > 0.0 && v <= hi) {
                return Err(SphError::config(name, v, format!("a number in (0, {hi}]")));
            }
        }
        if self.interfaces.len() > 1 {
            return Err(SphError::config("interfaces", format!("{} interfaces", self.interfaces.len()), "at most one interface in this version"));
        }
        for (k, it) in self.interfaces.iter().enumerate() {
            let n = self.fluids.len() as u32;
            if it.a >= n || it.b >= n || it.a == it.b {
                return Err(SphError::config(format!("interfaces[{k}].fluids"), format!("[{}, {}]", it.a, it.b), format!("two distinct fluid indices in [0, {n})")));
            }
            if !(it.sigma.is_finite() && it.sigma > 0.0) {
                return Err(SphError::config(format!("interfaces[{k}].tension"), it.sigma, "a finite surface tension > 0 [N/m]"));
            }
            if !(it.dsigma_dt.is_finite() && it.t_ref.is_finite()) {
                return Err(SphError::config(format!("interfaces[{k}].dtension_dT"), it.dsigma_dt, "finite dtension_dT and T_ref"));
            }
            if it.dsigma_dt != 0.0 && !self.energy {
                return Err(SphError::config(format!("interfaces[{k}].dtension_dT"), it.dsigma_dt, "0 unless the energy equation is on (a temperature field is needed)"));
            }
        }
        if !(self.wetting_blend.is_finite() && (0.0..=1.0).contains(&self.wetting_blend)) {
            return Err(SphError::config("wetting_blend", self.wetting_blend, "a number in [0, 1] (0: contact angle on the wall particles only)"));
        }
        if !(self.csf_threshold.is_finite() && self.csf_threshold >= 0.0 && self.csf_threshold < 1.0) {
            return Err(SphError::config("csf_threshold", self.csf_threshold, "a number in [0, 1) (ξ h of paper eq 15; paper: 1e-4)"));
        }
        if let Some(dt) = self.dt_fixed {
            finite_pos("dt", dt)?;
        }
        if !(self.density_diffusion.is_finite() && (0.0..=1.0).contains(&self.density_diffusion)) {
            return Err(SphError::config("density_diffusion", self.density_diffusion, "a number in [0, 1] (δ of δ-SPH; 0.1 is usual)"));
        }
        if let Some(b) = self.transport_velocity {
            if !(b.is_finite() && b > 0.0 && b <= 1.0) {
                return Err(SphError::config("transport_velocity", b, "a number in (0, 1] (β of the background pressure β ρ0 c0² of the transport velocity) or None"));
            }
            if !self.advection {
                return Err(SphError::config("transport_velocity", b, "None when advection is off (fixed particles are not transported)"));
            }
        }
        if let Some(s) = self.particle_shifting {
            // Measured on Pendse–Esmaeeli k1: A_ρ = 1 stable, 2 unstable (the shift is an explicit
            // diffusion of ρ with number ~A_ρ); A_C = 0.01 alone already adds velocity noise.
            if !(s.density_gradient.is_finite() && (0.0..=1.0).contains(&s.density_gradient)) {
                return Err(SphError::config("particle_shifting.density_gradient", s.density_gradient, "a number in [0, 1] (A_ρ of δr = −A_ρ h² ∇(ρ/ρ0) per step; above ~1.5 the shift is unstable)"));
            }
            if !(s.concentration.is_finite() && (0.0..=0.02).contains(&s.concentration)) {
                return Err(SphError::config("particle_shifting.concentration", s.concentration, "a number in [0, 0.02] (A_C of Lind et al. 2012's δr = −A_C h² ∇C per step)"));
            }
            if !self.advection {
                return Err(SphError::config("particle_shifting", "set", "None when advection is off (fixed particles are not shifted)"));
            }
        }
        if !(self.neighbor_skin.is_finite() && (0.0..=1.0).contains(&self.neighbor_skin)) {
            return Err(SphError::config("neighbor_skin", self.neighbor_skin, "a number in [0, 1] (fraction of the kernel support)"));
        }
        if self.resort_every == 0 {
            return Err(SphError::config("resort_every", 0, "an integer >= 1"));
        }
        if !(self.max_mach.is_finite() && self.max_mach > 0.0 && self.max_mach <= 10.0) {
            return Err(SphError::config("max_mach", self.max_mach, "a number in (0, 10]"));
        }
        for kind in [BufferKind::Inlet, BufferKind::Outlet] {
            let n = self.buffers.iter().filter(|b| b.kind == kind).count();
            if n > 1 {
                return Err(SphError::config("buffers", format!("{n} {kind:?} buffers"), "at most one inlet and one outlet in this version"));
            }
        }
        for (k, b) in self.buffers.iter().enumerate() {
            let f = |name: &str| format!("buffers[{k}].{name}");
            if b.axis >= D {
                return Err(SphError::config(f("axis"), b.axis, format!("an axis in [0, {D})")));
            }
            if self.domain.periodic[b.axis] {
                return Err(SphError::config(f("axis"), b.axis, "a non-periodic axis (periodic axes need no buffer)"));
            }
            if b.direction != 1.0 && b.direction != -1.0 {
                return Err(SphError::config(f("direction"), b.direction, "+1 or -1"));
            }
            finite_pos(&f("length"), b.length)?;
            let (lo, hi) = (self.domain.min[b.axis], self.domain.max[b.axis]);
            let far = match b.kind {
                BufferKind::Inlet => b.boundary - b.direction * b.length,
                BufferKind::Outlet => b.boundary + b.direction * b.length,
            };
            if !(b.boundary.is_finite() && b.boundary > lo && b.boundary < hi && far >= lo && far <= hi) {
                return Err(SphError::config(f("boundary"), b.boundary, format!("a plane such that the buffer [{}, {}] lies inside the domain [{lo}, {hi}] on axis {}", b.boundary.min(far), b.boundary.max(far), b.axis)));
            }
            if let Some(p) = b.pressure {
                if b.kind != BufferKind::Outlet || !p.is_finite() {
                    return Err(SphError::config(f("pressure"), p, "a finite pressure, on an outlet only"));
                }
            }
        }
        Ok(())
    }
}

/// The most worker threads a run may ask for: 4 x the machine's cores. More only adds
/// switching, and a pool of 10^5 OS threads takes minutes to start (issue 22).
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}
