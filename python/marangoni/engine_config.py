"""The engine's input: its configuration dictionary and particle arrays, assembled from a scene.

Scene assembly, the last step below the :class:`marangoni.Simulation`: :func:`arrays`
lays down the lattice (:mod:`marangoni.lattice`), fills in the default sound speeds
(:mod:`marangoni.scales`), writes the configuration (:func:`config`) and adds the thermal and
wetting fields of the walls.  The option names and ranges the scene accepts are here too.

Options of :class:`marangoni.Scene` and the reasons behind their defaults

formulation: ``"paper"`` (eqs 5-6: continuity density) or ``"hu_adams"`` (Hu & Adams
    2006: number-density summation, interface-sharp pressure and viscous terms). Default
    (None): ``"hu_adams"`` for scenes with an interface — the validations show it better
    (square drop dp 0.4 % vs 5.9 % at R = 12 dx; the paper form cannot run density ratio
    1000) — and ``"paper"`` otherwise (summation density is wrong at free surfaces).
csf_balance: remove the net surface force of a closed interface every step (True,
    default): the CSF sum is not pairwise antisymmetric, and on a moving drop its
    curvature errors leave a net force that can rival the Marangoni propulsion (see
    ``rust/src/physics/surface_tension.rs``). Skipped while the interface touches a wall
    and in scenes with wetting walls.
laplace_gauge: carry the mean Laplace pressure sigma_0 kappa_mean of the interface as a
    pressure gauge on the minority phase (False, default; see docs/physics.md). The
    pressure operator then no longer acts on the full capillary pressure inside a drop,
    whose kernel-moment error biases a drop at rest (static Delta p error falls with
    resolution with it, rises without) and resists the circulation inside a migrating
    drop. It also removes the positive pressure that keeps the drop's particles ordered:
    long runs of a moving drop (Ma & Bothe) degrade with it. Ignored in scenes with
    wetting walls; walls are assumed to touch the more numerous phase.
viscous_transpose: add the (grad v)^T grad mu part of the viscous stress divergence
    (False, default). The Laplacian viscous terms of both formulations leave it out; it
    is what carries the normal viscous stress 2 mu dv_n/dn across an interface where mu
    jumps, so a flat interface between fluids of unequal viscosity is balanced only with
    it (docs/validation.md, two-layer channel). Zero, and skipped, where mu is uniform.
curvature_passes: sweeps of the across-band curvature average before the CSF force (an
    integer in [0, 10]; 0 = eq 16's curvature as printed; ``None``, the default, is
    :data:`CURVATURE_PASSES` when an interface joins fluids whose density ratio exceeds
    :data:`CURVATURE_PASSES_RATIO`, else 0). Eq 16's curvature is one-sided at both band
    edges (kappa R 1.2 on a drop's side, 0.8 outside at R = 20 dx); the density-scaled
    CSF puts the force on the heavy side, and a heavy drop's Laplace jump was then 12-20 %
    too high. At density ratio 1 the sides cancel; there the average improves the square
    and oscillating drops but weakens the interface against particle-scale disorder (the
    two-layer channel's flow gets worse): docs/physics.md, docs/validation.md.
advection: False keeps the particles in place (Eulerian SPH: creeping flow with a fixed
    interface only; needs the ``"paper"`` formulation).
wetting_model: ``"adhesion"`` (Brackbill et al. 1992 wall adhesion, default),
    ``"contact_line_force"`` (Huber et al. 2016) or ``"continuation"`` (experimental: the
    interface continued into the wall, Ding & Spelt 2007); see :mod:`marangoni.wetting`.
energy: the energy equation on or off; None (default): on when a fluid has a conductivity.
pressure_work, viscous_dissipation: the pressure-work and viscous-heating terms of the
    energy equation (paper eq 3; both off by default).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from . import lattice, thermal, wetting
from .boundaries import buffer_config, buffers, wall_slip
from .checks import err, finite
from .materials import Fluid
from .scales import laplace_start_pressures, resolved_colour_passes, resolved_curvature_passes, resolved_fluids, resolved_transport_velocity, resolved_viscous_form
from .shapes import side_axes

__all__ = ["KERNELS", "SMOOTHING", "FORMULATIONS", "WETTING_MODELS", "DEFAULT_CSF_THRESHOLD", "KERNEL_SUPPORT",
           "DEFAULT_CFL", "CFL_MAX", "parse_av", "config", "buffer_reserve", "arrays"]

KERNELS = ("cubic_spline", "wendland_c2")
SMOOTHING = ("fixed", "grad_h")
#: Multiphase momentum/density formulation: the paper's eqs 5-6 (continuity density) or
#: Hu & Adams (2006) (number-density summation, interface-sharp pressure and viscous terms).
FORMULATIONS = ("paper", "hu_adams")
#: Contact-angle models of wetting walls: Brackbill et al. (1992) wall adhesion, or the
#: contact-line force of Huber et al. (2016) (see marangoni.wetting).
WETTING_MODELS = ("adhesion", "contact_line_force", "continuation")
#: Default CSF threshold: xi = csf_threshold / h (paper eq 15, 0.0001/h as printed).
DEFAULT_CSF_THRESHOLD = 1.0e-4
#: Kernel support radius in units of h (both kernels have support 2h).
KERNEL_SUPPORT = {"cubic_spline": 2.0, "wendland_c2": 2.0}
#: Default safety factors of the time-step limits (DESIGN §5).  The acoustic one is 0.5 since
#: the stability map (issue 23, docs/benchmarks.md "Stability map"): every map scene ran as
#: accurately at 2 and 4 x the old 0.25 (errors within 0.1 point), 4 x broke a static drop at
#: density ratio 1000 (error 1 % -> 6.9 %) and one at viscosity ratio 10; 0.5 keeps a factor 2 below
#: that edge.  The others bind in none of the map's scenes where they were scaled and stay.
#: The capillary one, dt <= C sqrt(rho_min h^3 / (2 pi sigma_max)), is used only by scenes
#: with an interface (Morris 2000; Brackbill et al. 1992).
DEFAULT_CFL = {"acoustic": 0.5, "viscous": 0.125, "force": 0.25, "capillary": 0.25, "thermal": 0.125}
#: Upper bounds of the safety factors (the engine's allowed range).
CFL_MAX = {"acoustic": 1.0, "viscous": 0.5, "force": 1.0, "capillary": 1.0, "thermal": 0.5}


def parse_av(av: Any) -> tuple[float, float]:
    """Monaghan artificial viscosity ``alpha``, ``(alpha, beta)`` or ``{alpha, beta}`` as (alpha, beta)."""
    if isinstance(av, Mapping):
        alpha, beta = av.get("alpha", 0.0), av.get("beta", 0.0)
    elif isinstance(av, (list, tuple)):
        if len(av) != 2:
            raise err("artificial_viscosity", av, "alpha or (alpha, beta)")
        alpha, beta = av
    else:
        alpha, beta = av, 0.0
    a = finite("artificial_viscosity.alpha", alpha)
    b = finite("artificial_viscosity.beta", beta)
    for name, v in (("alpha", a), ("beta", b)):
        if not 0.0 <= v <= 10.0:
            raise err(f"artificial_viscosity.{name}", v, "in [0, 10]")
    return a, b


def parse_cfl(cfl: Mapping[str, float] | None) -> dict[str, float]:
    """The time-step safety factors: :data:`DEFAULT_CFL` with the given overrides, each in (0, max]."""
    out = dict(DEFAULT_CFL)
    for key, value in (cfl or {}).items():
        if key not in DEFAULT_CFL:
            raise err("cfl", key, f"a key among {', '.join(DEFAULT_CFL)}")
        v = finite(f"cfl.{key}", value)
        if not 0.0 < v <= CFL_MAX[key]:
            raise err(f"cfl.{key}", value, f"in (0, {CFL_MAX[key]}]")
        out[key] = v
    return out


def parse_transport_velocity(beta: float | None, advection: bool) -> float | None:
    """beta of the transport-velocity formulation (background pressure beta rho0 c0^2 in the
    advection velocity only, Adami, Hu & Adams 2013); 0: off; None: the scene's default
    (scales.resolved_transport_velocity)."""
    if beta is None:
        return None
    if isinstance(beta, bool) or not isinstance(beta, (int, float)) or not (0.0 <= float(beta) <= 1.0):
        raise err("transport_velocity", beta, "None (the default), 0 (off) or a number in (0, 1] (beta of the background pressure beta rho0 c0^2)")
    if not advection and float(beta) > 0.0:
        raise err("transport_velocity", beta, "None or 0 when advection is off (fixed particles are not transported)")
    return float(beta)


def parse_shifting(particle_shifting: Mapping[str, float] | None, advection: bool) -> dict[str, float] | None:
    """Particle-shifting coefficients ``{density_gradient, concentration}`` (None: off)."""
    if particle_shifting is None:
        return None
    unknown = set(particle_shifting) - {"density_gradient", "concentration"}
    if unknown:
        raise err("particle_shifting", sorted(unknown), "keys 'density_gradient' and 'concentration' only")
    out = {k: finite(f"particle_shifting.{k}", float(particle_shifting.get(k, 0.0)))
           for k in ("density_gradient", "concentration")}
    if not advection:
        raise err("particle_shifting", particle_shifting, "None when advection is off (fixed particles are not shifted)")
    return out


def config(scene: Any, fluids: list[Fluid] | None = None) -> dict[str, Any]:
    """The engine configuration dictionary (``marangoni._core.Simulation(config, ...)``)."""
    fluids = fluids if fluids is not None else resolved_fluids(scene, lattice.build(scene))
    dmin, dmax = lattice.core_domain(scene)
    config: dict[str, Any] = {
        "dim": scene.dim,
        "domain": {"min": dmin.tolist(), "max": dmax.tolist(), "periodic": list(scene.periodic)},
        "kernel": scene.kernel,
        "smoothing": scene.smoothing,
        "gravity": scene.gravity.tolist(),
        "fluids": [
            {
                "name": f.name,
                "density": f.density,
                "sound_speed": f.sound_speed,
                "gamma": f.gamma,
                "viscosity": f.viscosity,
                "background_pressure": f.background_pressure,
            }
            for f in fluids
        ],
        "artificial_viscosity": {"alpha": scene.artificial_viscosity[0], "beta": scene.artificial_viscosity[1]},
        "density_diffusion": scene.density_diffusion,
        "wall_slip": wall_slip(scene),
        "cfl": dict(scene.cfl),
        "dt": scene.dt,
        "dt_override": scene.dt_override,
        "threads": scene.threads,
    }
    # Two-phase keys go to the engine only when they matter, so single-phase scenes keep
    # the configuration of engines without surface tension.
    if not scene.interfaces:
        config["cfl"].pop("capillary", None)
    if scene.formulation != "paper" or scene.interfaces:
        config["formulation"] = scene.formulation
    if not scene.advection:
        if scene.formulation != "paper":
            raise err("advection", False, "True unless formulation = 'paper' (fixed particles need the continuity density)")
        config["advection"] = False
    if scene.particle_shifting is not None:
        config["particle_shifting"] = dict(scene.particle_shifting)
    if (beta := resolved_transport_velocity(scene)) is not None:
        config["transport_velocity"] = beta
    if scene.viscous_transpose:
        config["viscous_transpose"] = True
    if resolved_viscous_form(scene) == "central":
        config["viscous_central"] = True
    if scene.interfaces:
        index = {f.name: k for k, f in enumerate(fluids)}
        config["interfaces"] = [
            {"fluids": [index[i.fluids[0]], index[i.fluids[1]]], "tension": i.tension} for i in scene.interfaces
        ]
        config["csf_threshold"] = scene.csf_threshold
        config["csf_balance"] = scene.csf_balance
        config["csf_balance_normal"] = scene.csf_balance_traction == "normal"
        config["laplace_gauge"] = scene.laplace_gauge
        config["marangoni_viscosity_split"] = scene.marangoni_split == "viscosity"
        config["marangoni_interface_gradient"] = scene.marangoni_gradient == "interface"
        config["curvature_passes"] = resolved_curvature_passes(scene, fluids)
        config["colour_passes"] = resolved_colour_passes(scene)
        if any(w.contact_angle is not None for w in scene.walls):
            config["wetting_blend"] = scene.wetting_blend
            config["wetting_model"] = scene.wetting_model
    if scene.walls:
        # A fluid particle past the first dummy layer of a wall has leaked: the engine
        # stops the run (issue 5: no particle ever crosses a wall).
        lo = np.full(scene.dim, -math.inf)
        hi = np.full(scene.dim, math.inf)
        sides = side_axes(scene.dim)
        for w in scene.walls:
            axis, end = sides[w.side]
            if end:
                hi[axis] = scene.domain_max[axis] + 0.5 * scene.dx
            else:
                lo[axis] = scene.domain_min[axis] - 0.5 * scene.dx
        config["fluid_bounds"] = {"min": lo.tolist(), "max": hi.tolist()}
    if scene.inlet is not None or scene.outlet is not None:
        config["buffers"] = buffer_config(scene)
        config["reserve"] = buffer_reserve(scene)
    thermal.apply_config(scene, config, fluids)  # energy, property laws, thermal cfl, sigma(T)
    return config


def buffer_reserve(scene: Any) -> int:
    """Parked slots allocated at start-up for the inlet: twice the particles the inlet and
    outlet buffers hold, plus 64.  In steady flow the inlet spawns as many particles as
    the outlet parks, so the reserve only covers the transient imbalance; the engine adds
    more between steps if it runs out (the particle count then grows)."""
    n = lattice.cells_per_axis(scene)
    count = 0
    for _, _, axis, _, layers in buffers(scene):
        count += layers * int(np.prod([n[k] for k in range(scene.dim) if k != axis]))
    return 2 * count + 64


def arrays(scene: Any) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(config, particles)`` for ``marangoni._core.Simulation``; one lattice pass."""
    lat = lattice.build(scene, laplace_start_pressures(scene))
    fluids = resolved_fluids(scene, lat)
    cfg = config(scene, fluids)
    rho0 = np.array([f.density for f in fluids])
    mass = rho0[lat.phase] * scene.dx**scene.dim
    pressed = lat.pressure != 0.0
    if scene.hydrostatic or np.any(pressed):
        p = lattice.hydrostatic_pressure(scene, lat, fluids) if scene.hydrostatic else np.zeros(len(lat.position))
        density = lattice.eos_density(lat, fluids, p + lat.pressure)
        # the number-density formulation recomputes rho from m: the mass carries the pressure
        mass[pressed] = density[pressed] * scene.dx**scene.dim
    else:
        density = rho0[lat.phase]
    n = len(lat.position)
    particles = {
        "position": np.ascontiguousarray(lat.position, dtype=np.float64),
        "velocity": np.ascontiguousarray(lat.velocity, dtype=np.float64),
        "mass": mass,
        "density": np.ascontiguousarray(density, dtype=np.float64),
        "h": np.full(n, scene.h),
        "phase": lat.phase.astype(np.uint32),
        "kind": lat.kind.astype(np.uint8),
    }
    if lat.temperature is not None:
        particles["temperature"] = lat.temperature.astype(np.float64)
    thermal.apply_particles(scene, lat, particles)  # wall_thermal, wall_flux, wall_normal, fixed wall T
    wetting.apply_particles(scene, lat, particles)  # contact angles, wall normals
    return cfg, particles
