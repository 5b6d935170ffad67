"""The :class:`Scene`: a declarative particle scene that assembles fluids, regions, walls,
buffers and interfaces, and builds the :class:`marangoni.Simulation`.

The user-facing top of the scene assembly: its methods check what they are given and
record it; the work is delegated to the modules below, one concept each: shapes and side
names (:mod:`marangoni.shapes`), fluids (:mod:`marangoni.materials`), walls and buffers
(:mod:`marangoni.boundaries`), the lattice (:mod:`marangoni.lattice`), default sound speeds
and other derived scales (:mod:`marangoni.scales`), the engine input
(:mod:`marangoni.engine_config`) and the scene's description (:mod:`marangoni.casewriter`).
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Mapping, Sequence

import numpy as np

from . import engine_config, guards, lattice, plausibility, scales
from .boundaries import INLET_PROFILES, OUTLET_MODES, WALL_SLIP, Inlet, Outlet, Wall  # noqa: F401  (old home)
from .boundaries import buffer_config, buffer_layers, buffer_side, check_wall_side, inlet_velocity
from .casewriter import scene_dict
from .checks import choice as _choice, count as _count, err as _err, finite as _finite, flag as _flag
from .checks import positive as _positive, vector as _vector, within as _within
from .engine_config import (  # noqa: F401
    CFL_MAX, DEFAULT_CFL, DEFAULT_CSF_THRESHOLD, FORMULATIONS, KERNEL_SUPPORT, KERNELS, SMOOTHING, WETTING_MODELS,
    parse_av, parse_cfl, parse_shifting, parse_transport_velocity,
)
from .lattice import Lattice
from .materials import Fluid, Interface, make_interface
from .scales import (  # noqa: F401
    CAPILLARY_SOUND_SPEED_FACTOR, CAPILLARY_SOUND_SPEED_FACTOR_AVERAGED, CURVATURE_PASSES, CURVATURE_PASSES_RATIO,
    MIN_RADIUS_DX, SOUND_SPEED_FACTOR,
)
from .shapes import Box, Cap, Disk, Polar, Region, RegionShape, ScalarLike, Shape, Vector, VelocityLike, check_inside
from .simulation import Simulation
from .thermal import check_wall
from .wetting import parse_contact_angle

__all__ = ["Scene", "Fluid", "Box", "Disk", "Cap", "Shape", "Polar", "Wall", "Inlet", "Outlet", "Region", "Interface",
           "INLET_PROFILES", "OUTLET_MODES", "KERNELS", "SMOOTHING", "WALL_SLIP", "FORMULATIONS", "WETTING_MODELS"]


class Scene:
    """A declarative particle scene.

    Parameters
    ----------
    dim: 2 or 3.
    dx: particle spacing [m].
    domain_min, domain_max: corners of the fluid box [m]; walls go outside it.
    periodic: per-axis periodicity (default: none).
    h_factor: h = h_factor dx, in [1.0, 2.0].
    kernel: ``"cubic_spline"`` or ``"wendland_c2"``.
    smoothing: ``"fixed"`` or ``"grad_h"`` (variable h, paper eqs 5–8).
    gravity: body acceleration [m/s^2] (default zero).
    wall_layers: wall thickness in particles (default ``ceil(support/dx)``).
    wall_slip: ``"no_slip"`` or ``"free_slip"``.
    artificial_viscosity: Monaghan alpha, or ``(alpha, beta)``.
    density_diffusion: delta of the delta-SPH density diffusion (Fourtakas et al. 2019 form,
        hydrostatic-corrected); 0 = off, 0.1 usual for long runs under gravity.
    dt: fixed time step [s] (``None`` = automatic); ``dt_override`` runs a fixed dt above
        a stability limit anyway.
    threads: worker threads (0 = all cores).
    velocity_scale: typical flow speed [m/s], used for default sound speeds.
    cfl: overrides of the time-step safety factors ``{"acoustic", "viscous", "force",
        "capillary"}``.
    hydrostatic: start from the hydrostatic density instead of rho0.
    formulation: ``"paper"`` (eqs 5-6: continuity density) or ``"hu_adams"`` (Hu & Adams
        2006); default (None): ``"hu_adams"`` with an interface, else ``"paper"``.
    particle_shifting: ``{"density_gradient": A_rho, "concentration": A_C}``, A_rho in [0, 1], A_C
        in [0, 0.02]: interface-aware Fickian shifting after each drift (Lind et al. 2012); None: off.
    transport_velocity: beta in [0, 1] of the transport-velocity formulation (Adami, Hu & Adams
        2013): a background pressure beta rho0 c0^2 moves the particles (not the momentum) towards
        an even spacing; 0: off; None (the default): 0.3 on moving particles for a free drop
        (Disk or Polar region) with a Marangoni stress, else off (scales.resolved_transport_velocity,
        printed at start-up and stored in /meta). Measured in docs/validation.md (seventeenth
        session): it holds the Ma & Bothe drop's speed to 10 t_ref at beta = 0.3 and lowers the
        two-layer channel's error at 0.03, but raises a static drop's spurious currents.
    csf_threshold: the CSF normal threshold, xi = csf_threshold / h (paper eq 15).
    csf_balance: remove the net surface force of a closed interface every step (True, default).
    csf_balance_traction: how that force is removed, ``"normal"`` (default: a traction along
        the band's normals, which drives no tangential flow) or ``"uniform"`` (the same traction
        everywhere on the band, whose tangential part acts like a Marangoni stress);
        docs/physics.md.
    laplace_gauge: carry the mean Laplace pressure as a pressure gauge on the minority phase
        (False, default).
    viscous_transpose: add the (grad v)^T grad mu part of the viscous stress divergence
        (False, default): balances a flat interface where mu jumps.
    viscous_form: laminar viscosity between fluid particles, ``"laplacian"`` (Morris et al. 1997
        / Hu & Adams 2006: div(mu grad v)) or ``"central"`` (pair forces along the pair
        direction: div(mu (grad v + grad v^T)) plus a bulk viscosity, so the stress balance at
        a curved interface where mu jumps is the Newtonian one); default (None):
        :func:`marangoni.scales.resolved_viscous_form`, printed at start-up and stored in /meta.
    marangoni_split: how the Marangoni traction is shared between the two fluids of the band,
        ``"viscosity"`` (default: side k carries mu_k / (mu_a + mu_b), which leaves no spurious
        velocity jump across the band where mu jumps) or ``"csf"`` (as the CSF's normal part:
        by density); docs/physics.md.
    marangoni_gradient: which temperature gradient the band's Marangoni stress takes,
        ``"interface"`` (default: each band particle takes the gradient at the nearest
        interface point, where the tangential gradient is continuous, from a quadratic fitted
        to its own fluid's temperatures) or ``"local"``
        (the particle's own two-sided gradient, which a band half-width from the interface
        differs from the interface's where the conductivities differ); docs/physics.md.
    curvature_passes: sweeps of the across-band curvature average before the CSF force, an
        integer in [0, 10] (0 = eq 16 as printed); default (None): :data:`CURVATURE_PASSES`
        above density ratio :data:`CURVATURE_PASSES_RATIO`, else 0.
    colour_passes: further Shepard sweeps of the colour before the CSF normal and curvature, an
        integer in [0, 10]; default (None): :data:`marangoni.scales.COLOUR_PASSES`.
    wetting_blend: weight in [0, 1] of the contact-angle direction on fluid interface
        particles near a wetting wall (0: on the wall particles only; see marangoni.wetting).
    length_scale: capillary length R [m] for the default sound speed of scenes with an
        interface (default: the smallest Disk or Cap radius among the regions).
    advection, wetting_model, energy, pressure_work, viscous_dissipation: see
        :mod:`marangoni.engine_config`, which also gives the reasons behind the defaults above.
    Default sound speeds (fluids without ``sound_speed``): :mod:`marangoni.scales`.
    """

    #: Warn (:class:`marangoni.PlausibilityWarning`) at :meth:`build` for material values
    #: no real fluid has or that look like unit slips; False silences it for this scene.
    plausibility_warnings: bool = True

    def __init__(
        self,
        dim: int = 2,
        dx: float | None = None,
        domain_min: Vector | None = None,
        domain_max: Vector | None = None,
        periodic: Sequence[bool] | None = None,
        h_factor: float = 1.3,
        kernel: str = "cubic_spline",
        smoothing: str = "fixed",
        gravity: Vector | None = None,
        wall_layers: int | None = None,
        wall_slip: str = "no_slip",
        artificial_viscosity: float | Sequence[float] = 0.0,
        density_diffusion: float = 0.0,
        dt: float | None = None,
        dt_override: bool = False,
        threads: int = 0,
        velocity_scale: float | None = None,
        cfl: Mapping[str, float] | None = None,
        hydrostatic: bool = False,
        formulation: str | None = None,
        advection: bool = True,
        particle_shifting: Mapping[str, float] | None = None,
        transport_velocity: float | None = None,
        csf_threshold: float = DEFAULT_CSF_THRESHOLD,
        csf_balance: bool = True,
        csf_balance_traction: str = "normal",
        laplace_gauge: bool = False,
        viscous_transpose: bool = False,
        viscous_form: str | None = None,
        marangoni_split: str = "viscosity",
        marangoni_gradient: str = "interface",
        curvature_passes: int | None = None,
        colour_passes: int | None = None,
        wetting_blend: float = 1.0,
        wetting_model: str = "adhesion",
        length_scale: float | None = None,
        energy: bool | None = None,
        pressure_work: bool = False,
        viscous_dissipation: bool = False,
    ) -> None:
        if dim not in (2, 3) or not isinstance(dim, (int, np.integer)) or isinstance(dim, bool):
            raise _err("dim", dim, "2 or 3")
        self.dim = int(dim)
        self.dx = _positive("dx", dx)
        self.domain_min, self.domain_max, self.periodic = lattice.fluid_box(self.dim, domain_min, domain_max, periodic)
        guards.check_domain(self.domain_min, self.domain_max)
        self.h_factor = _within("h_factor", h_factor, 1.0, 2.0, "in [1.0, 2.0] (h = h_factor dx)")
        self.kernel = _choice("kernel", kernel, KERNELS)
        self.smoothing = _choice("smoothing", smoothing, SMOOTHING)
        self.gravity = np.zeros(self.dim) if gravity is None else _vector("gravity", gravity, self.dim)
        self._wall_layers = None if wall_layers is None else _count("wall_layers", wall_layers, 1, 10, "an integer in [1, 10]")
        self.wall_slip = _choice("wall_slip", wall_slip, WALL_SLIP)
        self.artificial_viscosity = parse_av(artificial_viscosity)
        self.density_diffusion = _within("density_diffusion", density_diffusion, 0.0, 1.0, "in [0, 1] (delta of delta-SPH; 0.1 is usual)")
        self.dt = None if dt is None else _positive("dt", dt)
        self.dt_override = bool(dt_override)
        self.threads = _count("threads", threads, 0, math.inf, "an integer >= 0 (0 = all cores)")
        guards.check_threads(self.threads)
        self.velocity_scale = None if velocity_scale is None else _positive("velocity_scale", velocity_scale)
        self.cfl = parse_cfl(cfl)
        self.hydrostatic = bool(hydrostatic)
        self.formulation = formulation  # the property checks it
        #: False: particles stay put (Eulerian SPH, creeping flow with a fixed interface only).
        self.advection = bool(advection)
        self.particle_shifting = parse_shifting(particle_shifting, self.advection)
        self.transport_velocity = parse_transport_velocity(transport_velocity, self.advection)
        self.csf_threshold = _positive("csf_threshold", csf_threshold)
        self.csf_balance = _flag("csf_balance", csf_balance)
        self.csf_balance_traction = _choice("csf_balance_traction", csf_balance_traction, scales.BALANCE_TRACTIONS)
        self.laplace_gauge = _flag("laplace_gauge", laplace_gauge)
        self.viscous_transpose = _flag("viscous_transpose", viscous_transpose)
        self.viscous_form = None if viscous_form is None else _choice("viscous_form", viscous_form, scales.VISCOUS_FORMS)
        if self.viscous_transpose and self.viscous_form == "central":
            raise _err("viscous_transpose", True, "False with viscous_form = 'central', which already carries (grad v)^T grad mu")
        self.marangoni_split = _choice("marangoni_split", marangoni_split, scales.MARANGONI_SPLITS)
        self.marangoni_gradient = _choice("marangoni_gradient", marangoni_gradient, scales.MARANGONI_GRADIENTS)
        passes = "None or an integer in [0, 10]"
        self.curvature_passes = None if curvature_passes is None else _count("curvature_passes", curvature_passes, 0, 10, passes)
        self.colour_passes = None if colour_passes is None else _count("colour_passes", colour_passes, 0, 10, passes)
        self.wetting_blend = _within("wetting_blend", wetting_blend, 0.0, 1.0, "a number in [0, 1] (0: on the wall particles only)")
        self.wetting_model = _choice("wetting_model", wetting_model, WETTING_MODELS)
        self.length_scale = None if length_scale is None else _positive("length_scale", length_scale)
        #: Energy equation: None = on when any fluid has a conductivity (thermal.energy_on).
        self.energy = None if energy is None else bool(energy)
        self.pressure_work = bool(pressure_work)
        self.viscous_dissipation = bool(viscous_dissipation)
        self.fluids: list[Fluid] = []
        self.regions: list[Region] = []
        self.walls: list[Wall] = []
        self.inlet: Inlet | None = None
        self.outlet: Outlet | None = None
        self.interfaces: list[Interface] = []
        #: Source text stored in the output's /meta (set by the case-file loader).
        self.case_text: str | None = None
        self.case_path: str | None = None

    @property
    def formulation(self) -> str:
        """The formulation in force (see the class docstring for the default)."""
        if self._formulation is not None:
            return self._formulation
        return "hu_adams" if self.interfaces else "paper"

    @formulation.setter
    def formulation(self, value: str | None) -> None:
        self._formulation = None if value is None else _choice("formulation", value, FORMULATIONS)

    @property
    def h(self) -> float:
        """Smoothing length h = h_factor dx [m]."""
        return self.h_factor * self.dx

    @property
    def support(self) -> float:
        """Kernel support radius [m]."""
        return KERNEL_SUPPORT[self.kernel] * self.h

    @property
    def wall_layers(self) -> int:
        """Wall thickness in particle layers (default: enough to fill the kernel support)."""
        if self._wall_layers is not None:
            return self._wall_layers
        return int(math.ceil(self.support / self.dx - 1e-9))

    def fluid(self, name: str) -> Fluid:
        """The fluid called ``name``."""
        for f in self.fluids:
            if f.name == name:
                return f
        known = ", ".join(f.name for f in self.fluids) or "none defined yet"
        raise _err("fluid", name, f"the name of a fluid added with add_fluid ({known})")

    def fluid_index(self, name: str) -> int:
        return self.fluids.index(self.fluid(name))

    def add_fluid(self, fluid: Fluid) -> Fluid:
        """Add a fluid phase; names must be unique.  Returns the fluid."""
        if not isinstance(fluid, Fluid):
            raise _err("add_fluid(fluid)", fluid, "a marangoni.Fluid")
        if any(f.name == fluid.name for f in self.fluids):
            raise _err("fluid.name", fluid.name, "unique (a fluid of that name already exists)")
        self.fluids.append(fluid)
        return fluid

    def add_region(
        self,
        fluid: Fluid | str,
        shape: RegionShape,
        velocity: VelocityLike = None,
        temperature: ScalarLike = None,
        pressure: ScalarLike = None,
    ) -> Region:
        """Fill ``shape`` (a :class:`marangoni.Box`, ``Disk``, ``Cap``, ``Shape`` or ``Polar``)
        with ``fluid``, overwriting earlier regions there.

        ``velocity`` is a constant vector or a function ``f(positions (M, D)) -> (M, D)``;
        ``temperature`` is a constant [K] or a function ``f(positions) -> (M,)``;
        ``pressure`` [Pa], constant or ``f(positions) -> (M,)``, is the initial pressure above
        the fluid's background (added to the hydrostatic one when ``hydrostatic``).  The
        region then starts compressed to it: density from the inverse EOS and mass = density
        dx**dim, so the particle volume stays dx**dim in both formulations.  A drop given its
        Laplace pressure (``sigma / R`` in 2D, ``2 sigma / R`` in 3D) starts without the
        acoustic ringing of its own compression.
        """
        name = fluid.name if isinstance(fluid, Fluid) else fluid
        self.fluid(name)  # raises for unknown names
        k = len(self.regions)
        label = f"region[{k}]"
        if not isinstance(shape, (Box, Disk, Cap, Shape, Polar)):
            raise _err(f"{label}.shape", shape, "a marangoni.Box, Disk, Cap, Shape or Polar")
        if isinstance(shape, Cap):
            shape.resolve(self, f"{label}.shape")
        shape.validate(self.dim, f"{label}.shape")
        check_inside(shape, self.domain_min, self.domain_max, self.dx, f"{label}.shape")
        if velocity is not None and not callable(velocity):
            velocity = _vector(f"{label}.velocity", velocity, self.dim)
        if temperature is not None and not callable(temperature):
            temperature = _positive(f"{label}.temperature", temperature)
        if pressure is not None and not callable(pressure):
            pressure = _finite(f"{label}.pressure", pressure)
        region = Region(name, shape, velocity, temperature, pressure)
        self.regions.append(region)
        return region

    def add_wall(self, side: str | Wall, velocity: Vector | None = None, slip: str | None = None,
                 thermal: str = "adiabatic", temperature: Any = None, flux: float | None = None,
                 contact_angle: Any = None) -> Wall:
        """Put a dummy-particle wall on ``side`` (see the module docstring for side names).

        ``thermal``: ``"adiabatic"`` (default), ``"fixed"`` with ``temperature`` [K] (a number,
        or a function of positions (M, D) -> (M,) such as ``marangoni.Sinusoidal``), or
        ``"flux"`` with ``flux`` [W/m^2] into the fluid (see :mod:`marangoni.thermal`).
        ``contact_angle``: the angle [degrees] at which the interface meets this wall, or a
        law of temperature (see :mod:`marangoni.wetting`).
        """
        wall = side if isinstance(side, Wall) else Wall(side, velocity, slip, thermal, temperature, flux, contact_angle)
        label = f"wall[{len(self.walls)}]"
        check_wall_side(self, wall, label)  # side free and non-periodic, slip, tangential velocity
        check_wall(wall, label)  # thermal condition
        wall.contact_angle = parse_contact_angle(f"{label}.contact_angle", wall.contact_angle)
        self.walls.append(wall)
        return wall

    def add_inlet(self, side: str = "left", fluid: Fluid | str | None = None, velocity: Any = None,
                  profile: str = "uniform", temperature: float | None = None, layers: int | None = None) -> Inlet:
        """An inflow buffer on ``side`` (see :class:`Inlet`); at most one per scene."""
        label = "inlet"
        if self.inlet is not None:
            raise _err(label, side, "added once (this engine version has at most one inlet)")
        buffer_side(self, side, label)
        if fluid is None:
            raise _err(f"{label}.fluid", None, "the name of a fluid added with add_fluid")
        name = fluid.name if isinstance(fluid, Fluid) else fluid
        self.fluid(name)
        if profile not in INLET_PROFILES:
            raise _err(f"{label}.profile", profile, f"one of {', '.join(INLET_PROFILES)}")
        if not callable(velocity):
            velocity = _positive(f"{label}.velocity", velocity)
        if temperature is not None:
            temperature = _positive(f"{label}.temperature", temperature)
        self.inlet = Inlet(side, name, velocity, profile, temperature, buffer_layers(self, layers, label))
        return self.inlet

    def add_outlet(self, side: str = "right", layers: int | None = None, pressure: float | None = None,
                   mode: str = "characteristic") -> Outlet:
        """An outflow buffer on ``side`` (see :class:`Outlet`); at most one per scene."""
        label = "outlet"
        if self.outlet is not None:
            raise _err(label, side, "added once (this engine version has at most one outlet)")
        buffer_side(self, side, label)
        if pressure is not None:
            pressure = _finite(f"{label}.pressure", pressure)
        if mode not in OUTLET_MODES:
            raise _err(f"{label}.mode", mode, f"one of {', '.join(OUTLET_MODES)}")
        self.outlet = Outlet(side, buffer_layers(self, layers, label), pressure, mode)
        return self.outlet

    def add_interface(self, fluids: Sequence[Fluid | str], tension: float, dtension_dT: float = 0.0,
                      T_ref: float = 0.0) -> Interface:
        """Surface tension ``tension`` sigma [N/m] between two fluids (names or Fluids).

        Each pair of fluids takes at most one interface; the fluids must be added first.
        """
        interface = make_interface(fluids, tension, dtension_dT, T_ref, [f.name for f in self.fluids], self.interfaces)
        self.interfaces.append(interface)
        return interface

    def cells_per_axis(self) -> np.ndarray:
        """Lattice cells across the fluid box per axis (:func:`marangoni.lattice.cells_per_axis`)."""
        return lattice.cells_per_axis(self)

    def inlet_velocity(self, positions: np.ndarray) -> np.ndarray:
        """The inlet's velocity at ``positions`` (M, D) (:func:`marangoni.boundaries.inlet_velocity`)."""
        return inlet_velocity(self, positions)

    def buffer_reserve(self) -> int:
        """Parked slots for the inlet (:func:`marangoni.engine_config.buffer_reserve`)."""
        return engine_config.buffer_reserve(self)

    def capillary_length(self) -> float:
        """R of the capillary pressure sigma / R (:func:`marangoni.scales.capillary_length`)."""
        return scales.capillary_length(self)

    def capillary_sound_speed_factor(self) -> float:
        """F of c >= F sqrt(sigma / (rho R)) (:func:`marangoni.scales.capillary_sound_speed_factor`)."""
        return scales.capillary_sound_speed_factor(self)

    def resolved_fluids(self, lat: Lattice | None = None) -> list[Fluid]:
        """The fluids with their default sound speeds (:func:`marangoni.scales.resolved_fluids`)."""
        return scales.resolved_fluids(self, lat if lat is not None else lattice.build(self))

    def resolution_warnings(self) -> list[str]:
        """Why the scene is under-resolved, one message per drop; empty when resolved
        (:func:`marangoni.scales.resolution_warnings`).  :meth:`build` warns with each."""
        return scales.resolution_warnings(self)

    def config(self, fluids: list[Fluid] | None = None) -> dict[str, Any]:
        """The engine configuration dictionary (:func:`marangoni.engine_config.config`)."""
        return engine_config.config(self, fluids)

    def arrays(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """``(config, particles)`` for ``marangoni._core.Simulation``; one lattice pass."""
        return engine_config.arrays(self)

    def particles(self) -> dict[str, np.ndarray]:
        """The engine's particle arrays (fluid particles first, then buffers and walls)."""
        return self.arrays()[1]

    def to_dict(self, strict: bool = True) -> dict[str, Any]:
        """A JSON-able description of the scene (:func:`marangoni.casewriter.scene_dict`);
        ``strict`` refuses regions whose shape is a Python function."""
        return scene_dict(self, strict)

    def __repr__(self) -> str:
        n = self.cells_per_axis()
        return (
            f"Scene(dim={self.dim}, dx={self.dx:.4g}, domain={self.domain_min.tolist()}..{self.domain_max.tolist()}, "
            f"cells={n.tolist()}, fluids={[f.name for f in self.fluids]}, regions={len(self.regions)}, "
            f"walls={[w.side for w in self.walls]}, interfaces={[i.fluids for i in self.interfaces]})"
        )

    def build(self) -> Simulation:
        """Create the :class:`marangoni.Simulation` (needs the compiled engine); warns with each
        of :func:`marangoni.scales.scene_warnings` (resolution, unresolved flow, held particles)."""
        for category, msg in scales.scene_warnings(self):
            warnings.warn(msg, category, stacklevel=2)
        plausibility.warn_implausible(self, stacklevel=3)
        return Simulation.from_scene(self)
