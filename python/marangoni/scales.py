"""Derived scales of a scene: velocity scale, capillary length, default sound speeds,
curvature averaging, resolution per drop radius and the dimensionless groups.

Scene assembly, read-only: every function takes a scene (and its lattice where the
initial velocities matter) and returns a number or the fluids with their defaults filled
in.  The rules behind each default are in :class:`marangoni.Scene`'s docstring and in the
constants below.

Default sound speeds (fluids without ``sound_speed``)
    Every phase gets the same stiffness K = rho0_k c_k^2 (Tait B = K / gamma, a common
    reference pressure: Colagrossi & Landrini 2003, Hu & Adams 2006), so pressure is
    continuous where the phases meet at their reference density.  K is the smallest
    stiffness that keeps the density variation near 1 % (Morris, Fox & Zhu 1997) in
    every phase: ``c_heavy = 10 U`` in the heaviest phase (U the velocity scale) and,
    with an interface, ``rho0_k c_k^2 >= F^2 sigma_max / R`` in every phase, i.e.
    ``c_k >= F sqrt(sigma / (rho0_k R))`` with F = 18 where eq 16's curvature is used as
    printed and 15 where it is averaged across the band (``curvature_passes`` > 0, the
    default at density ratios above 10): :data:`CAPILLARY_SOUND_SPEED_FACTOR`,
    :data:`CAPILLARY_SOUND_SPEED_FACTOR_AVERAGED`; the Laplace pressure then compresses a
    phase by at most 0.31 / 0.44 %.  The heaviest phase thus
    gets ``c = max(10 U, F sqrt(sigma / (rho_heavy R)))`` and a phase n times lighter a
    sound speed sqrt(n) times larger.  Using rho_min in the capillary term for the
    heaviest phase as well would make the light phase sqrt(rho_max/rho_min) times
    stiffer than needed (32x smaller time steps at ratio 1000).  See
    :func:`resolved_fluids`.

Dimensionless groups (physics-references §1.0; radius-based)
    U_ref = -sigma_T |grad T| R / mu_c,  Re = rho_c U_ref R / mu_c,  Ma = U_ref R / alpha_c,
    Ca = mu_c U_ref / sigma_0,  Pr = nu_c / alpha_c,  Bo = |rho_d - rho_c| |g| R^2 / sigma_0,
    with c the continuous (first) and d the drop (second) fluid of the interface and the
    properties evaluated at the reference temperature.  See :func:`dimensionless_groups`.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from . import guards
from .checks import err
from .errors import HeldParticlesWarning, LowOhnesorgeWarning, ResolutionWarning, UnresolvedFlowWarning
from .lattice import Lattice, cells_per_axis
from .laws import LinearProfile, Sinusoidal, value_at
from .materials import Fluid
from .shapes import Box, Cap, Disk, Polar, Shape, equivalent_radius, side_axes

__all__ = [
    "SOUND_SPEED_FACTOR", "CAPILLARY_SOUND_SPEED_FACTOR", "CAPILLARY_SOUND_SPEED_FACTOR_AVERAGED", "CURVATURE_PASSES",
    "CURVATURE_PASSES_RATIO", "MIN_RADIUS_DX", "velocity_scale", "capillary_length", "stiffness",
    "capillary_sound_speed_factor", "resolved_curvature_passes", "resolved_colour_passes", "resolved_fluids", "resolution_warnings",
    "temperature_range", "imposed_gradient", "dimensionless_groups", "format_groups", "scene_groups",
    "SPURIOUS_CA", "RESOLVED_FLOW_MULTIPLE", "spurious_capillary_number", "unresolved_flow_warnings",
    "CONTACT_LINE_SPURIOUS_CA", "CONTACT_LINE_FLOW_MULTIPLE", "contact_line_warnings", "interface_meets_wall",
    "flat_interface_viscosity_ratio", "held_interface_warnings", "scene_warnings",
    "INTERFACE_BACKGROUND_PRESSURE", "has_marangoni", "derived_background_pressure", "laplace_start_pressures",
    "derived_defaults", "format_derived_defaults", "MARANGONI_DROP_TRANSPORT_VELOCITY", "marangoni_drops", "MARANGONI_GRADIENTS",
    "resolved_transport_velocity", "MIN_OHNESORGE", "MIN_OHNESORGE_RATIO", "low_ohnesorge_warnings",
    "VISCOUS_FORMS", "interface_temperature", "viscosity_jumps", "resolved_viscous_form",
]

#: Sweeps of the across-band curvature average (``Scene.curvature_passes``) used by default
#: above :data:`CURVATURE_PASSES_RATIO`: three bring the density-scaled CSF force on a
#: lattice circle within 1.2 % of 2 pi sigma (one leaves 6-9 %, two 3 %).
CURVATURE_PASSES = 3
#: Further Shepard sweeps of the smoothed colour (``Scene.colour_passes``) by default.
COLOUR_PASSES = 0
#: Density ratio above which the curvature is averaged by default.
CURVATURE_PASSES_RATIO = 10.0
#: Sound speed = SOUND_SPEED_FACTOR x velocity scale (Mach 0.1, density variation ~1 %).
SOUND_SPEED_FACTOR = 10.0
#: With an interface every phase gets rho c^2 >= CAPILLARY_SOUND_SPEED_FACTOR^2 sigma / R:
#: the Laplace pressure sigma / R then compresses the drop by 1/324 = 0.31 %.  The factor 10
#: of the velocity rule gives exactly 1 % at rest plus the start-up waves on top, and a
#: softer fluid disorders the particles near the interface.  With eq 16's curvature as printed
#: the largest single-particle deviation of a moving drop is an interface particle whose
#: curvature is an outlier and whose neighbour has closed in; it falls as c^-1.9 and grows
#: with R/dx: 1.2-1.35 % at 20-25 dx with 15, 0.92 % at 20 dx with 18 (the oscillating drop,
#: docs/validation.md).
CAPILLARY_SOUND_SPEED_FACTOR = 18.0
#: The factor where the curvature is averaged across the band (``curvature_passes`` > 0, the
#: default above :data:`CURVATURE_PASSES_RATIO`): the average removes those outliers, and 15
#: keeps the density variation at 0.6-0.9 %, where 18 let the ratio-1000 static drop's
#: spurious currents grow 8x (1.7 % density variation at 20 dx).
CAPILLARY_SOUND_SPEED_FACTOR_AVERAGED = 15.0
#: Fewest particles per radius of a drop (Disk or Cap region of a fluid with an interface, or a
#: closed Box drop by the radius of its area or volume)
#: before :class:`ResolutionWarning`: the static drop's Laplace error (Hu & Adams, ratio 1) is
#: 37 / 24 / 3.0 / 3.2 / 1.4 % at R = 3 / 4 / 5 / 6 / 8 dx, so the curvature of eq 16 holds
#: from 5 dx.
MIN_RADIUS_DX = 5.0



#: Background pressure, in sigma / R, that the fluids of an interface get by default when no
#: interface carries a Marangoni stress (:func:`derived_background_pressure`).  Measured
#: (docs/validation.md, sixteenth session; Hu & Adams, 1 thread): the oscillating drop at density
#: ratio 2, R = 15 dx has a period error of 11.4 / 1.9 / 5.5 / 12.7 % at 0 / 1 / 2 / 4 sigma/R
#: (paper formulation 3.9 / 3.4 / 6.3 % at 0 / 1 / 2); the static drop's Laplace error at 10 /
#: 15 / 20 dx is 0.8 / 3.6 / 2.8 % at 1 (ratio 1) and 5.2 / 1.3 / 0.16 % (ratio 2; at 2 sigma/R
#: 6.4 / 2.7 / 1.6 %), with the Laplace start below.  With a Marangoni
#: stress the default stays 0: a pressure level resists the Lagrangian thermocapillary flow
#: (the Pendse-Esmaeeli deficit, docs/validation.md) -- unless an interface ends on a wall
#: (:func:`interface_meets_wall`): at 0 the paper's case B (R/dx = 10, thirtieth stop) put
#: -730 Pa in the oil beside a contact line and a particle through the bottom wall at 1.4 ms;
#: at sigma / R it ran.
INTERFACE_BACKGROUND_PRESSURE = 1.0


def has_marangoni(scene: Any) -> bool:
    """Whether any interface has a temperature-dependent tension (dtension_dT != 0)."""
    return any(i.dtension_dT != 0.0 for i in scene.interfaces)


def _capillary_defaults_apply(scene: Any) -> bool:
    return bool(scene.interfaces) and not has_marangoni(scene) and max(i.tension for i in scene.interfaces) > 0.0


def interface_meets_wall(scene: Any) -> bool:
    """Whether an interface can end on a wall: a wall with a contact angle, or a Cap region."""
    return any(w.contact_angle is not None for w in scene.walls) or any(isinstance(r.shape, Cap) for r in scene.regions)


def _background_applies(scene: Any) -> bool:
    # With a Marangoni stress the level stays 0 (it resists the thermocapillary flow), except
    # where an interface ends on a wall: there the pressure beside the contact line falls below
    # zero without it (INTERFACE_BACKGROUND_PRESSURE).
    if not scene.interfaces or max(i.tension for i in scene.interfaces) <= 0.0:
        return False
    return not has_marangoni(scene) or interface_meets_wall(scene)


def derived_background_pressure(scene: Any, fluid: Fluid) -> float:
    """The background pressure of ``fluid``: its own ``background_pressure`` when given, else
    :data:`INTERFACE_BACKGROUND_PRESSURE` x sigma / R (the largest tension of the fluid's
    interfaces, R = :func:`capillary_length`) for a fluid of an interface when no interface of
    the scene carries a Marangoni stress or an interface ends on a wall, else 0 (also 0 when R is unknown: no length_scale and
    no Disk, Cap or Polar region, which only a scene that gives every sound speed may have).  A positive level keeps the pressure beside an
    interface above zero, where the surface force pulls on it."""
    if fluid.background_pressure is not None:
        return fluid.background_pressure
    R = _known_capillary_length(scene)
    if not _background_applies(scene) or R is None:
        return 0.0
    sigma = max((i.tension for i in scene.interfaces if fluid.name in i.fluids), default=0.0)
    return INTERFACE_BACKGROUND_PRESSURE * sigma / R if sigma > 0.0 else 0.0


def _known_capillary_length(scene: Any) -> float | None:
    # None for a scene with neither a length_scale nor a drop radius (only one that gives every
    # sound speed builds): the R-based defaults and warnings then do not apply.
    try:
        return capillary_length(scene)
    except ValueError:
        return None


def laplace_start_pressures(scene: Any) -> dict[int, float]:
    """Region index -> initial pressure above the background for the regions that get the
    Laplace start by default: a Disk region without a ``pressure`` whose fluid has an
    interface, when no interface carries a Marangoni stress; (D - 1) sigma / R with R the
    disk's radius.  A circular drop built at its Laplace pressure does not ring: the static
    drop's per-snapshot Laplace scatter fell from 6.4 % to 1.4 % of sigma / R (density ratio 2,
    15 dx).  A Polar drop (a deformed one, set to oscillate) keeps 0: with sigma / R0 its period
    and damping errors moved both ways (docs/validation.md, sixteenth session).  Migrating
    drops keep 0: one started at sigma / R migrated 10 % slower."""
    if not _capillary_defaults_apply(scene):
        return {}
    out = {}
    for k, r in enumerate(scene.regions):
        if r.pressure is not None or not isinstance(r.shape, Disk):
            continue
        sigma = max((i.tension for i in scene.interfaces if r.fluid in i.fluids), default=0.0)
        if sigma > 0.0:
            out[k] = (scene.dim - 1) * sigma / float(r.shape.radius)
    return out


#: beta of the transport velocity (``Scene.transport_velocity``) a drop with a Marangoni stress
#: gets on moving particles by default (:func:`resolved_transport_velocity`).  Measured
#: (docs/validation.md, seventeenth session, twenty-ninth and thirty-second stops): at 0.3 the
#: Ma & Bothe drop holds 0.212 U_ref (-4.6 %) to 10 t_ref where it decays to half without, and
#: the paper's case A migrates (0.97-0.99 U_2D against 0.27-0.42); 0.1 holds Ma & Bothe to
#: 0.203.  A drop's circulation strains the band around its poles while the Laplace pressure
#: inside it times the kernel-sum error Sum (V_i^2 + V_j^2) grad W resists the circulation; the
#: transport velocity moves the particles against exactly that sum.  Flat layers keep it off
#: (the Pendse-Esmaeeli channel's |u| error rises from 33 to 103 % at 0.3), and so do drops
#: without a Marangoni stress (a static drop's spurious currents rise 2-3x at 20 dx).
MARANGONI_DROP_TRANSPORT_VELOCITY = 0.3


def marangoni_drops(scene: Any) -> list[str]:
    """The fluids of free drops (Disk or Polar regions, not wall-bound Caps) that meet another
    fluid at an interface with a Marangoni stress (dtension_dT != 0)."""
    marangoni = {f for i in scene.interfaces if i.dtension_dT != 0.0 and i.tension > 0.0 for f in i.fluids}
    return sorted({r.fluid for r in scene.regions if isinstance(r.shape, (Disk, Polar)) and r.fluid in marangoni})


def resolved_transport_velocity(scene: Any) -> float | None:
    """``transport_velocity`` (0 = off), or its default: :data:`MARANGONI_DROP_TRANSPORT_VELOCITY`
    on moving particles when the scene has a :func:`marangoni_drops` drop, else off (None)."""
    if scene.transport_velocity is not None:
        return scene.transport_velocity or None
    if scene.advection and marangoni_drops(scene):
        return MARANGONI_DROP_TRANSPORT_VELOCITY
    return None


#: Scene.viscous_form values: the Laplacian pair form div(mu grad v), or the central one.
VISCOUS_FORMS = ("laplacian", "central")

#: Scene.marangoni_split values: the Marangoni traction split between an interface's fluids by
#: viscosity (mu_k / (mu_a + mu_b) on side k), or as the CSF's normal part is (csf_density_scaled).
MARANGONI_SPLITS = ("viscosity", "csf")

#: Scene.marangoni_gradient values: the band's Marangoni stress with the interface's tangential
#: temperature gradient (fitted one-sided at the nearest interface point) or each particle's own.
MARANGONI_GRADIENTS = ("interface", "local")

#: Scene.csf_balance_traction values: the closed-interface balance removes the CSF's net force
#: as a normal traction over the band, or as a uniform one.
BALANCE_TRACTIONS = ("normal", "uniform")


def interface_temperature(scene: Any, it: Any) -> float:
    """Where an interface's properties are evaluated: its T_ref when > 0, else the middle of the
    scene's temperature range, else 293.15 K."""
    t_it = float(getattr(it, "T_ref", 0.0) or 0.0)
    rng = temperature_range(scene)
    return t_it if t_it > 0 else (0.5 * (rng[0] + rng[1]) if rng else 293.15)


def viscosity_jumps(scene: Any) -> list[tuple[str, str, float]]:
    """The interfaces whose two fluids differ in viscosity, as (fluid, fluid, mu ratio): the
    ratio second over first at :func:`interface_temperature`."""
    out = []
    for it in scene.interfaces:
        T = interface_temperature(scene, it)
        a, b = (value_at(scene.fluid(name).viscosity, T) for name in it.fluids)
        if a != b:
            out.append((it.fluids[0], it.fluids[1], b / a if a > 0.0 else math.inf))
    return out


def resolved_viscous_form(scene: Any) -> str:
    """``viscous_form``, or its default: ``"central"`` when an interface joins fluids of
    different viscosity (:func:`viscosity_jumps`) and ``viscous_transpose`` is off, else
    ``"laplacian"`` (where mu is uniform both forms have the same divergence, to O(div v))."""
    if scene.viscous_form is not None:
        return scene.viscous_form
    if not scene.viscous_transpose and viscosity_jumps(scene):
        return "central"
    return "laplacian"


def derived_defaults(scene: Any) -> dict[str, Any]:
    """The defaults the scene derived (empty when none applies): the background pressure of
    every fluid left at None, the regions' Laplace starts, the transport velocity of a
    Marangoni drop and the central viscous form where the viscosity jumps."""
    out: dict[str, Any] = {}
    if scene.transport_velocity is None and (beta := resolved_transport_velocity(scene)) is not None:
        out["transport_velocity"] = beta
        out["transport_velocity_drops"] = marangoni_drops(scene)
    if scene.viscous_form is None and resolved_viscous_form(scene) == "central":
        out["viscous_form"] = "central"
        out["viscous_form_jumps"] = [[a, b, ratio] for a, b, ratio in viscosity_jumps(scene)]
    if not _background_applies(scene):
        return out
    bg = {f.name: derived_background_pressure(scene, f) for f in scene.fluids if f.background_pressure is None}
    starts = {f"region[{k}] '{scene.regions[k].fluid}'": p for k, p in laplace_start_pressures(scene).items()}
    if any(v > 0.0 for v in bg.values()):
        out["background_pressure"] = bg
        out["background_pressure_sigma_over_R"] = INTERFACE_BACKGROUND_PRESSURE
        out["R"] = _known_capillary_length(scene)
    if starts:
        out["laplace_start"] = starts
    return out


def format_derived_defaults(d: Mapping[str, Any]) -> str:
    """:func:`derived_defaults` as start-up lines ('' when empty)."""
    lines = []
    if d.get("background_pressure"):
        names = ", ".join(f"'{n}' {p:.4g} Pa" for n, p in d["background_pressure"].items())
        lines.append(f"background pressure (default, {d['background_pressure_sigma_over_R']:g} x sigma/R, R = {d['R']:.4g} m): {names}")
    if d.get("laplace_start"):
        names = ", ".join(f"{n} {p:.4g} Pa" for n, p in d["laplace_start"].items())
        lines.append(f"Laplace start (default, (D-1) sigma/R above the background): {names}")
    if d.get("viscous_form"):
        jumps = ", ".join(f"'{b}'/'{a}' mu ratio {r:.3g}" for a, b, r in d["viscous_form_jumps"])
        lines.append(f"viscous form (default where an interface joins fluids of different viscosity, {jumps}): "
                     "central, the Newtonian stress jump at the interface; viscous_form = 'laplacian' turns it off")
    if d.get("transport_velocity"):
        drops = ", ".join(f"'{n}'" for n in d["transport_velocity_drops"])
        lines.append(f"transport velocity (default for a Marangoni drop on moving particles, drop {drops}): "
                     f"beta = {d['transport_velocity']:g}; transport_velocity = 0 turns it off")
    return "\n".join(lines)


def velocity_scale(scene: Any, lat: Lattice) -> float:
    """Largest of: the user's scale, initial region and wall speeds, sqrt(|g| H)."""
    scale = scene.velocity_scale or 0.0
    if len(lat.velocity):
        scale = max(scale, float(np.max(np.linalg.norm(lat.velocity, axis=1))))
    g = np.where(scene.periodic, 0.0, scene.gravity)  # a body force along a periodic axis drives a flow
    gmag = float(np.linalg.norm(g))
    if gmag > 0.0:
        fluid = lat.position[lat.kind == 0]
        height = fluid @ (-g / gmag)
        depth = float(height.max() - height.min()) + scene.dx
        scale = max(scale, math.sqrt(gmag * depth))
    return scale


def capillary_length(scene: Any) -> float:
    """R of the capillary pressure scale sigma / R: ``length_scale``, else the smallest
    Disk or Cap radius, or Polar equivalent radius, among the regions (ValueError when
    neither exists; a Box or a Shape says nothing about a drop radius)."""
    if scene.length_scale is not None:
        return scene.length_scale
    radii = [float(r.shape.radius) if isinstance(r.shape, (Disk, Cap)) else r.shape.equivalent_radius()
             for r in scene.regions if isinstance(r.shape, (Disk, Cap, Polar))]
    if not radii:
        raise err(
            "length_scale",
            None,
            "given for a scene with an interface and no Disk region: Scene(length_scale=R) with R "
            "the drop radius [m] (it sets the capillary pressure sigma/R behind the default sound speed)",
        )
    return min(radii)


def stiffness(scene: Any, lat: Lattice) -> float:
    """Common rho0 c0^2 [Pa] of the fluids with a default sound speed (see the class
    docstring): max(rho_heavy (10 U)^2, F^2 sigma_max / R), F = :func:`capillary_sound_speed_factor`."""
    scale = velocity_scale(scene, lat)
    heavy = max(f.density for f in scene.fluids)
    k = heavy * (SOUND_SPEED_FACTOR * scale) * (SOUND_SPEED_FACTOR * scale)  # inf, not OverflowError, past 1e308
    if scene.interfaces:
        sigma = max(i.tension for i in scene.interfaces)
        k = max(k, capillary_sound_speed_factor(scene) ** 2 * sigma / capillary_length(scene))
    guards.check_stiffness(scene, k, scale)
    return k


def capillary_sound_speed_factor(scene: Any) -> float:
    """F of the capillary sound speed c >= F sqrt(sigma / (rho R)): 18 with eq 16's
    curvature as printed, 15 where it is averaged across the band (see the class docstring)."""
    averaged = resolved_curvature_passes(scene, scene.fluids) > 0
    return CAPILLARY_SOUND_SPEED_FACTOR_AVERAGED if averaged else CAPILLARY_SOUND_SPEED_FACTOR


def resolved_curvature_passes(scene: Any, fluids: list[Fluid]) -> int:
    """``curvature_passes``, or its default: :data:`CURVATURE_PASSES` when an interface
    joins fluids whose density ratio exceeds :data:`CURVATURE_PASSES_RATIO`, else 0."""
    if scene.curvature_passes is not None:
        return scene.curvature_passes
    rho = {f.name: f.density for f in fluids}
    ratios = [max(rho[a], rho[b]) / min(rho[a], rho[b]) for a, b in (i.fluids for i in scene.interfaces)]
    return CURVATURE_PASSES if ratios and max(ratios) > CURVATURE_PASSES_RATIO else 0


def resolved_colour_passes(scene: Any) -> int:
    """``colour_passes``, or its default :data:`COLOUR_PASSES`."""
    return COLOUR_PASSES if scene.colour_passes is None else scene.colour_passes


def resolved_fluids(scene: Any, lat: Lattice) -> list[Fluid]:
    """The fluids with every default (sound speed) filled in.

    A fluid without ``sound_speed`` gets ``c_k = sqrt(K / rho0_k)`` with the common
    stiffness K of :func:`stiffness`, so all such phases share rho0 c0^2 (and the Tait B
    when their gammas agree): the heaviest phase gets ``10 x`` the velocity scale (or
    ``F sqrt(sigma / (rho_heavy R))`` with an interface, if larger), lighter ones more.
    """
    out = []
    k = None
    for f in scene.fluids:
        c = f.sound_speed
        if c is None:
            if k is None:
                k = stiffness(scene, lat)
            if k <= 0.0:
                raise err(
                    f"fluid '{f.name}': sound_speed",
                    None,
                    "given, or derivable: pass Scene(velocity_scale=U) with U a typical flow speed "
                    "[m/s], give a region velocity, add gravity, or add an interface "
                    "(sound speed = 10 x velocity scale)",
                )
            c = math.sqrt(k / f.density)
        out.append(Fluid(f.name, f.density, f.viscosity, c, f.gamma, derived_background_pressure(scene, f),
                         f.conductivity, f.heat_capacity, f.heat_source))
    return out


def resolution_warnings(scene: Any) -> list[str]:
    """Why the scene is under-resolved, one message per drop: every Disk or Cap region of
    a fluid that has an interface needs at least :data:`MIN_RADIUS_DX` particles per radius,
    and so does a Box drop (one inside the fluid box on every axis, not a layer) by the
    radius of the circle or sphere of its area or volume, the shape it relaxes to; a Polar
    drop by the radius of its area, a :class:`marangoni.Shape` by that of the lattice
    sites it encloses (unless they reach a side of the fluid box).
    Empty when it is resolved; :meth:`build` warns with each (:class:`ResolutionWarning`)."""
    in_interface = {name for i in scene.interfaces for name in i.fluids}
    out = []
    for k, r in enumerate(scene.regions):
        if r.fluid not in in_interface:
            continue
        if isinstance(r.shape, (Disk, Cap)):
            radius, what = float(r.shape.radius), "radius"
        elif isinstance(r.shape, Box):
            lo, hi = (np.asarray(b, float) for b in r.shape.bounds())
            tol = 1e-9 * float(np.max(scene.domain_max - scene.domain_min))
            if np.any(lo <= scene.domain_min + tol) or np.any(hi >= scene.domain_max - tol):
                continue  # reaches a side of the fluid box: the ambient or a layer, no closed drop
            radius = float(equivalent_radius(np.prod(hi - lo), scene.dim))
            what = "equivalent radius (of the same " + ("area" if scene.dim == 2 else "volume") + ")"
        elif isinstance(r.shape, Polar):
            radius, what = r.shape.equivalent_radius(), "equivalent radius (of the same area)"
        elif isinstance(r.shape, Shape):
            sites = _enclosed_sites(scene, r.shape)
            if sites is None:
                continue  # reaches a side of the fluid box (or holds no site: the lattice says so)
            radius = float(equivalent_radius(sites * scene.dx**scene.dim, scene.dim))
            what = "equivalent radius (of the enclosed lattice " + ("area" if scene.dim == 2 else "volume") + ")"
        else:
            continue
        per = radius / scene.dx
        if per < MIN_RADIUS_DX:
            kind = type(r.shape).__name__
            out.append(
                f"regions[{k}] ({kind} of fluid '{r.fluid}'): {what} = {per:.3g} dx, below {MIN_RADIUS_DX:g} "
                f"particles per radius: the interface curvature is not resolved (static-drop Laplace error "
                f"24 % at 4 dx, 3 % at 5 dx); use dx <= {radius / MIN_RADIUS_DX:.3g} m"
            )
    return out


def _enclosed_sites(scene: Any, shape: Shape) -> int | None:
    """Fluid-box lattice sites inside ``shape``; None when none are, or when they reach a side."""
    n = cells_per_axis(scene)
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), axis=-1).reshape(-1, scene.dim)
    inside = shape.contains(scene.domain_min + (idx + 0.5) * scene.dx, 1e-9 * scene.dx)
    if not np.any(inside) or np.any(idx[inside] == 0) or np.any(idx[inside] == n - 1):
        return None
    return int(np.count_nonzero(inside))


def temperature_range(scene: Any) -> tuple[float, float] | None:
    """(min, max) of the constant temperatures a scene names (regions and fixed walls)."""
    vals: list[float] = []
    for r in scene.regions:
        if r.temperature is not None and not callable(r.temperature):
            vals.append(float(r.temperature))
    for w in scene.walls:
        t = getattr(w, "temperature", None)
        if t is not None and not callable(t):
            vals.append(float(t))
        elif isinstance(t, Sinusoidal):
            vals += [t.mean - abs(t.amplitude), t.mean + abs(t.amplitude)]
    return (min(vals), max(vals)) if vals else None


def imposed_gradient(scene: Any) -> float | None:
    """|grad T| imposed by fixed-temperature walls: the largest |T_hi - T_lo| / distance over
    pairs of opposite fixed walls (profiles are sampled at their wall surface), else the
    gradient of a :class:`LinearProfile` wall, else None."""
    sides = side_axes(scene.dim)
    best = None
    by_axis: dict[int, dict[int, Any]] = {}
    for w in scene.walls:
        if getattr(w, "thermal", "adiabatic") != "fixed" or getattr(w, "temperature", None) is None:
            continue
        axis, end = sides[w.side]
        by_axis.setdefault(axis, {})[end] = w
        if isinstance(w.temperature, LinearProfile):
            g = float(np.linalg.norm(w.temperature.gradient))
            best = g if best is None else max(best, g)
    for axis, ends in by_axis.items():
        if 0 in ends and 1 in ends:
            dist = float(scene.domain_max[axis] - scene.domain_min[axis])
            # sample each wall surface on a line of points across the other axes
            pts = np.tile(0.5 * (scene.domain_min + scene.domain_max), (33, 1))
            other = [a for a in range(scene.dim) if a != axis]
            if other:
                a = other[0]
                pts[:, a] = np.linspace(scene.domain_min[a], scene.domain_max[a], 33)
            vals = []
            for end in (0, 1):
                t = ends[end].temperature
                p = pts.copy()
                p[:, axis] = scene.domain_max[axis] if end else scene.domain_min[axis]
                vals.append(np.asarray(t(p) if callable(t) else np.full(len(p), float(t)), float))
            g = float(abs(np.mean(vals[1]) - np.mean(vals[0])) / dist)
            best = g if best is None else max(best, g)
    return best


def ygb_2d_velocity(sigma_T: float, G: float, R: float, mu_o: float, mu_d: float, k_o: float, k_d: float) -> float:
    """2D analogue of Young-Goldstein-Block: U = -sigma_T G R / (2 (mu_o + mu_d)(1 + k_d/k_o))
    (physics-references §1.2), positive towards the hot side for sigma_T < 0."""
    return -sigma_T * G * R / (2.0 * (mu_o + mu_d) * (1.0 + k_d / k_o))


def dimensionless_groups(scene: Any, gradient: float | None = None, length: float | None = None,
                         T_ref: float | None = None, interface: int = 0) -> dict[str, Any]:
    """Re, Ma, Ca, Pr, Bo, the density/viscosity/conductivity ratios (drop / continuous),
    U_ref = -sigma_T |grad T| R / mu_c and R/dx of a scene with an interface.

    c is the interface's first fluid (continuous), d its second (the drop, colour 1).
    gradient: |grad T| [K/m] (default: :func:`imposed_gradient`, or 0).
    length: R [m] (default: the scene's capillary length, else half the smallest domain extent).
    T_ref: temperature of the property evaluation (default: the interface's T_ref when > 0,
        else the middle of the scene's temperature range, else 293.15 K).
    Groups that need missing data (no conductivity: Ma, Pr) are None.
    """
    if not scene.interfaces:
        raise ValueError("dimensionless_groups: the scene has no interface")
    it = scene.interfaces[interface]
    fc, fd = scene.fluid(it.fluids[0]), scene.fluid(it.fluids[1])
    sigma0 = float(it.tension)
    sigma_T = float(getattr(it, "dtension_dT", 0.0) or 0.0)
    if T_ref is None:
        T_ref = interface_temperature(scene, it)
    G = gradient if gradient is not None else (imposed_gradient(scene) or 0.0)
    length_source = "given"
    if length is None:
        try:
            length = capillary_length(scene)
            length_source = "length_scale" if scene.length_scale is not None else "drop radius"
        except ValueError:
            length = 0.5 * float(np.min(scene.domain_max - scene.domain_min))
            length_source = "half the smallest domain extent"
    R = float(length)
    mu_c, mu_d = value_at(fc.viscosity, T_ref), value_at(fd.viscosity, T_ref)
    rho_c, rho_d = fc.density, fd.density
    k_c = getattr(fc, "conductivity", None)
    k_d = getattr(fd, "conductivity", None)
    cp_c = getattr(fc, "heat_capacity", None)
    k_c = value_at(k_c, T_ref) if k_c is not None else None
    k_d = value_at(k_d, T_ref) if k_d is not None else None
    cp_c = value_at(cp_c, T_ref) if cp_c is not None else None
    U = -sigma_T * G * R / mu_c if mu_c > 0 else math.inf
    alpha_c = k_c / (rho_c * cp_c) if (k_c and cp_c) else None
    g = float(np.linalg.norm(scene.gravity))
    out: dict[str, Any] = {
        "continuous": fc.name,
        "drop": fd.name,
        "T_ref": T_ref,
        "gradient": G,
        "R": R,
        "R_source": length_source,
        "sigma": sigma0,
        "sigma_T": sigma_T,
        "U_ref": U,
        "Re": rho_c * abs(U) * R / mu_c if mu_c > 0 else math.inf,
        "Ma": abs(U) * R / alpha_c if alpha_c else None,
        "Ca": mu_c * abs(U) / sigma0,
        "Pr": (mu_c / rho_c) / alpha_c if alpha_c else None,
        "Bo": abs(rho_d - rho_c) * g * R * R / sigma0,
        "density_ratio": rho_d / rho_c,
        "viscosity_ratio": mu_d / mu_c if mu_c > 0 else math.inf,
        "conductivity_ratio": (k_d / k_c) if (k_c and k_d is not None) else None,
        "R_over_dx": R / scene.dx,
        # creeping-flow terminal velocity of a free planar drop (2D YGB), at T_ref
        "U_2D": (ygb_2d_velocity(sigma_T, G, R, mu_c, mu_d, k_c, k_d) if (k_c and k_d is not None and scene.dim == 2)
                 else None),
        "t_ref": R / abs(U) if U else None,
    }
    return out


def format_groups(g: Mapping[str, Any]) -> str:
    """The groups of :func:`dimensionless_groups` as a short text block."""

    def f(v: Any) -> str:
        return "n/a" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))

    lines = [
        f"dimensionless groups (continuous '{g['continuous']}', drop '{g['drop']}', properties at T = {g['T_ref']:.2f} K)",
        f"  R = {g['R']:.4g} m ({g['R_source']}), |grad T| = {g['gradient']:.4g} K/m, sigma_T = {g['sigma_T']:.4g} N/(m K)",
        f"  U_ref = -sigma_T |grad T| R / mu_c = {g['U_ref']:.4g} m/s"
        + (f", 2D YGB U = {g['U_2D']:.4g} m/s" if g.get("U_2D") is not None else ""),
        f"  Re = {f(g['Re'])}  Ma = {f(g['Ma'])}  Ca = {f(g['Ca'])}  Pr = {f(g['Pr'])}  Bo = {f(g['Bo'])}",
        f"  ratios d/c: density {f(g['density_ratio'])}  viscosity {f(g['viscosity_ratio'])}  "
        f"conductivity {f(g['conductivity_ratio'])}",
        f"  resolution R/dx = {g['R_over_dx']:.3g}",
    ]
    return "\n".join(lines)



DT_LIMITS = ("acoustic", "viscous", "capillary", "force", "thermal")


def format_dt_limits(limits: Mapping[str, Any], fixed_dt: float | None = None) -> str:
    """The engine's time-step limits (``Simulation.dt_limits()``) as one line; with a fixed
    ``dt``, by how much it exceeds the smallest limit (the engine refuses to step then)."""
    parts = [f"{k} {float(limits[k]):.3g}" for k in DT_LIMITS if limits.get(k) is not None and math.isfinite(float(limits[k]))]
    line = f"time-step limits [s]: {', '.join(parts)}; dt = {float(limits['dt']):.3g} s"
    finite = {k: float(limits[k]) for k in DT_LIMITS if limits.get(k) is not None and math.isfinite(float(limits[k]))}
    if fixed_dt is not None and finite:
        k = min(finite, key=finite.get)
        ratio = fixed_dt / finite[k]
        line += f" (fixed; {ratio:.3g} x the {k} limit)" if ratio > 1 else " (fixed)"
    else:
        line += f" (binding: {limits.get('binding')})"
    return line


def scene_groups(scene: Any) -> dict[str, Any] | None:
    """:func:`dimensionless_groups` of a scene with an interface, else None."""
    if not scene.interfaces:
        return None
    try:
        return dimensionless_groups(scene)
    except (ValueError, ZeroDivisionError):
        return None



# ---------------------------------------------------------------------------------------
# Flows below what the scheme resolves
# ---------------------------------------------------------------------------------------

#: Spurious capillary number Ca_s = mu_max max|u| / sigma_0 of the static drop with the Scene
#: defaults (density ratio 1, Hu & Adams, La = 200), the largest over the second half of a run
#: of >= 10^4 steps, by particles per radius (``marangoni validate static-droplet --variant
#: ratio1/hu_adams``; docs/validation.md, "Spurious currents"). It does not fall with the
#: resolution: it is set by the curvature's particle-scale noise, which does not shrink at
#: fixed h/dx.
SPURIOUS_CA = ((10.0, 1.2e-3), (15.0, 1.4e-3), (20.0, 2.0e-3))
#: A thermocapillary flow counts as resolved when its capillary number |sigma_T| |grad T| R /
#: sigma_0 (the Marangoni velocity scale in units of sigma_0 / mu) is at least this many times
#: Ca_s: the spurious currents are then a tenth of the flow or less.
RESOLVED_FLOW_MULTIPLE = 10.0


def spurious_capillary_number(per_radius: float) -> float:
    """Ca_s of :data:`SPURIOUS_CA` at ``per_radius`` particles per radius (linear in between,
    the end values outside the measured range)."""
    r, ca = zip(*SPURIOUS_CA)
    return float(np.interp(per_radius, r, ca))


def unresolved_flow_warnings(scene: Any) -> list[str]:
    """One message per interface whose Marangoni flow is weaker than
    :data:`RESOLVED_FLOW_MULTIPLE` times the scheme's spurious currents at the scene's
    resolution: Ca_M = |sigma_T| |grad T| R / sigma_0 against Ca_s (:func:`spurious_capillary_number`),
    with |grad T| imposed by fixed-temperature walls (:func:`imposed_gradient`) and R the
    capillary length. Empty when every thermocapillary flow is resolved or there is none."""
    out = []
    grad = imposed_gradient(scene)
    if not grad:
        return out
    R = _known_capillary_length(scene)
    if R is None:
        return out
    per = R / scene.dx
    ca_s = spurious_capillary_number(per)
    for k, it in enumerate(scene.interfaces):
        sigma_T = float(getattr(it, "dtension_dT", 0.0) or 0.0)
        if sigma_T == 0.0:
            continue
        sigma0 = float(it.tension)
        ca_m = abs(sigma_T) * grad * R / sigma0
        if ca_m >= RESOLVED_FLOW_MULTIPLE * ca_s:
            continue
        g = dimensionless_groups(scene, gradient=grad, length=R, interface=k)
        mu = max(value_at(scene.fluid(n).viscosity, g["T_ref"]) for n in it.fluids)
        out.append(
            f"interfaces[{k}] ({it.fluids[0]}/{it.fluids[1]}): the Marangoni flow's capillary number "
            f"|sigma_T| |grad T| R / sigma_0 = {ca_m:.3g} (U_ref = {g['U_ref']:.3g} m/s) is below "
            f"{RESOLVED_FLOW_MULTIPLE:g} x the scheme's spurious currents, Ca_s = {ca_s:.3g} at R/dx = {per:.3g} "
            f"(a spurious speed of ~{ca_s * sigma0 / mu:.3g} m/s): the flow is not resolved. Ca_s does not fall "
            f"with resolution ({SPURIOUS_CA[0][1]:.2g} to {SPURIOUS_CA[-1][1]:.2g} from {SPURIOUS_CA[0][0]:g} to "
            f"{SPURIOUS_CA[-1][0]:g} dx), so a finer dx does not help; the flow is "
            f"resolved from |sigma_T| |grad T| R / sigma_0 >= {RESOLVED_FLOW_MULTIPLE * ca_s:.3g} "
            f"(|grad T| >= {RESOLVED_FLOW_MULTIPLE * ca_s * sigma0 / (abs(sigma_T) * R):.3g} K/m here)"
        )
    return out


def flat_interface_viscosity_ratio(a: float, b: float, L: float) -> float:
    """The ratio mu_top/mu_bottom at which the flat-interface solution of Pendse & Esmaeeli
    (2010) also balances the normal stress, so that it is exact at any Ca, not only as Ca -> 0.

    Per layer the Stokes stream function of the mode sin(pi x/L) gives, at the interface,
    sigma_yy = -p + 2 mu dv/dy = 2 mu w U_max (w h)^2 / (sinh^2(w h) - (w h)^2) cos(w x),
    w = pi/L, h the layer's thickness (both layers alike: the mirror image keeps p and dv/dy).
    The jump vanishes when mu_top A^2/S_A = mu_bottom B^2/S_B, A = w a, B = w b. Otherwise
    the interface must deform by O(Ca a) to carry the jump, which the reference ignores and
    particles held in place cannot do (docs/validation.md)."""
    A, B = math.pi * a / L, math.pi * b / L
    Sa, Sb = math.sinh(A) ** 2 - A**2, math.sinh(B) ** 2 - B**2
    return (B**2 / Sb) / (A**2 / Sa)


#: Relative mismatch of the layers' viscosity ratio from :func:`flat_interface_viscosity_ratio`
#: above which held particles are warned about.
HELD_RATIO_TOLERANCE = 0.01


def _phase_column(scene: Any, axis: int) -> tuple[np.ndarray, list[str | None]]:
    """The fluid at points along ``axis`` through the middle of the fluid box (the last region
    that contains a point wins, as in the lattice)."""
    mid = 0.5 * (scene.domain_min + scene.domain_max)
    s = np.arange(scene.domain_min[axis] + 0.5 * scene.dx, scene.domain_max[axis], scene.dx)
    pts = np.tile(mid, (len(s), 1))
    pts[:, axis] = s
    owner: list[str | None] = [None] * len(s)
    for r in scene.regions:
        inside = np.asarray(r.shape.contains(pts), bool)
        for i in np.flatnonzero(inside):
            owner[i] = r.fluid
    return s, owner


def held_interface_warnings(scene: Any) -> list[str]:
    """Why particles held in place (``advection = False``) give a wrong flow in this scene:
    a closed drop of an interface fluid (a curved interface at rest is no steady solution
    without the particles' motion: the pressure cannot build the Laplace jump's balance), or
    two layers between a sinusoidally heated wall and another whose viscosity ratio is not the
    one at which the flat interface carries no normal-stress jump
    (:func:`flat_interface_viscosity_ratio`; the interface must then deform by O(Ca a),
    which held particles cannot). Empty with advection or without an interface."""
    if scene.advection or not scene.interfaces:
        return []
    out = []
    in_interface = {name for i in scene.interfaces for name in i.fluids}
    for k, r in enumerate(scene.regions):
        if r.fluid in in_interface and isinstance(r.shape, (Disk, Cap, Polar)):
            out.append(f"regions[{k}] ({type(r.shape).__name__} of fluid '{r.fluid}'): particles held in place "
                       f"(advection = False) keep this drop's curved interface fixed, which is not a steady "
                       f"solution: the held run's flow is wrong (a static drop held in place has 26x the "
                       f"spurious currents of a moving one); use advection = True")
    walls = {w.side: w for w in scene.walls}
    heated = [w for w in scene.walls if isinstance(getattr(w, "temperature", None), Sinusoidal)]
    if scene.dim != 2 or not heated or not ({"bottom", "top"} <= set(walls)):
        return out
    law = heated[0].temperature
    s, owner = _phase_column(scene, 1)
    changes = [i for i in range(1, len(s)) if owner[i] != owner[i - 1]]
    if len(changes) != 1 or owner[0] is None or owner[-1] is None:
        return out
    y = 0.5 * (s[changes[0] - 1] + s[changes[0]])
    b, a = y - scene.domain_min[1], scene.domain_max[1] - y
    bottom, top = scene.fluid(owner[0]), scene.fluid(owner[-1])
    T = float(getattr(scene.interfaces[0], "T_ref", 0.0) or law.mean)
    ratio = value_at(top.viscosity, T) / value_at(bottom.viscosity, T)
    need = flat_interface_viscosity_ratio(a, b, 0.5 * law.wavelength)
    if abs(ratio / need - 1.0) > HELD_RATIO_TOLERANCE:
        out.append(f"particles held in place (advection = False) with layers a = {a:.4g} m ('{owner[-1]}', top) "
                   f"and b = {b:.4g} m ('{owner[0]}', bottom) under a wall heated with wavelength "
                   f"{law.wavelength:.4g} m: their viscosity ratio mu_top/mu_bottom = {ratio:.4g} is not "
                   f"{need:.4g}, the ratio at which the flat interface carries no normal-stress jump, so the "
                   f"interface has to deform, which held particles cannot: the held run's flow is wrong "
                   f"(fluid crosses the interface); use advection = True, or mu_top/mu_bottom = {need:.4g}")
    return out


#: Ohnesorge number Oh = mu / sqrt(rho sigma R) below which a fluid of an interface whose density
#: ratio exceeds :data:`MIN_OHNESORGE_RATIO` warns: between the 0.0085 at which every such drop
#: failed and the 0.02 from which it held.  Measured on a static
#: drop (docs/validation.md, sixteenth session; 10 dx, Scene defaults): water in air (ratio 833,
#: Oh 0.0085 / 0.0044) stops with InstabilityError within 0.5 ms; with the air's viscosity x 5
#: (Oh 0.022) it runs with a -68 % Laplace error, with the water's x 8 (0.068) it stops later, and
#: with both (0.068 / 0.022) it holds (+2.3 %, like the ratio-1000 validation's 0.063 / 0.020).
#: At ratio 83 (air x 10 in density, Oh 0.0014) it stopped too.  At ratio 1.25 (water in oil,
#: Oh 0.008 / 0.046) it holds (+3.3 %, scatter 2.2 %).
MIN_OHNESORGE = 0.015
#: Density ratio above which :data:`MIN_OHNESORGE` is checked.
MIN_OHNESORGE_RATIO = 10.0


def low_ohnesorge_warnings(scene: Any) -> list[str]:
    """One message per interface of density ratio above :data:`MIN_OHNESORGE_RATIO` with a fluid
    whose Oh = mu / sqrt(rho sigma R) (R the capillary length, properties at the scene's mean
    temperature) is below :data:`MIN_OHNESORGE`. Empty otherwise."""
    R = _known_capillary_length(scene) if scene.interfaces else None
    if R is None:
        return []
    span = temperature_range(scene)
    T = 0.5 * (span[0] + span[1]) if span else 293.15
    out = []
    for k, it in enumerate(scene.interfaces):
        fl = [scene.fluid(n) for n in it.fluids]
        ratio = max(f.density for f in fl) / min(f.density for f in fl)
        if ratio <= MIN_OHNESORGE_RATIO or it.tension <= 0.0:
            continue
        oh = {f.name: value_at(f.viscosity, T) / math.sqrt(f.density * it.tension * R) for f in fl}
        low = {n: v for n, v in oh.items() if v < MIN_OHNESORGE}
        if not low:
            continue
        need = ", ".join(f"'{n}' mu >= {MIN_OHNESORGE * math.sqrt(scene.fluid(n).density * it.tension * R):.3g} Pa s" for n in low)
        out.append(
            f"interfaces[{k}] ({it.fluids[0]}/{it.fluids[1]}): density ratio {ratio:.3g} with Ohnesorge numbers "
            + ", ".join(f"'{n}' {v:.3g}" for n, v in oh.items())
            + f" (mu / sqrt(rho sigma R), R = {R:.3g} m); at density ratios above {MIN_OHNESORGE_RATIO:g} the scheme "
            f"held a drop with Oh >= 0.02 in every fluid and failed at 0.0085 and below (water in air, Oh 0.0085 / 0.0044, "
            f"stops with InstabilityError within a few thousand steps; docs/validation.md). Expect the run to stop or "
            f"to be inaccurate; Oh reaches {MIN_OHNESORGE:g} with {need}, or with a smaller drop (Oh grows as R^-1/2)")
    return out


#: Spurious capillary number at a contact line, Ca_CL = mu_min max|u| / sigma with mu_min the
#: smaller viscosity of the interface's fluids: a water cap resting on a wetting wall in oil
#: (sigma = 0.052 N/m, 90 and 112 deg, R/dx = 5 and 10; the same with both viscosities 10 x)
#: keeps 1.4-3.3e-3, largest in a vortex pair at each contact line; a free drop of the same
#: fluids keeps 1.4e-4 (docs/validation.md, thirtieth stop).
CONTACT_LINE_SPURIOUS_CA = 3.0e-3
#: Warn when that spurious speed is at least this many times the flow's: the channel-droplet
#: case (1.7 x) moves its drop at 0.78 U the same to 1 % with either outlet, case B (~600 x)
#: bridges a one-radius gap in 3 ms that its 400 um/s flow would take 0.25 s to close.
CONTACT_LINE_FLOW_MULTIPLE = 10.0


def contact_line_warnings(scene: Any) -> list[str]:
    """One message per interface that ends on a wall (:func:`interface_meets_wall`) when the
    spurious speed :data:`CONTACT_LINE_SPURIOUS_CA` sigma / mu_min that the scheme keeps at a
    contact line is :data:`CONTACT_LINE_FLOW_MULTIPLE` times the scene's flow speed
    (``velocity_scale``, else the inlet's) or more. Empty without such an interface, without a
    flow speed, or when the flow is fast enough."""
    if not scene.interfaces or not interface_meets_wall(scene):
        return []
    U = scene.velocity_scale
    if U is None and scene.inlet is not None and isinstance(scene.inlet.velocity, (int, float)):
        U = float(scene.inlet.velocity)
    if not U:
        return []
    span = temperature_range(scene)
    T = 0.5 * (span[0] + span[1]) if span else 293.15
    out = []
    for k, it in enumerate(scene.interfaces):
        if it.tension <= 0.0:
            continue
        mu = min(value_at(scene.fluid(n).viscosity, T) for n in it.fluids)
        if not (math.isfinite(mu) and mu > 0.0):  # a law evaluated far outside its range says nothing
            continue
        u_s = CONTACT_LINE_SPURIOUS_CA * it.tension / mu
        if u_s < CONTACT_LINE_FLOW_MULTIPLE * U:
            continue
        out.append(
            f"interfaces[{k}] ({it.fluids[0]}/{it.fluids[1]}) ends on a wall: at a contact line the scheme keeps "
            f"spurious currents of ~{u_s:.3g} m/s (Ca = mu_min |u| / sigma ~ {CONTACT_LINE_SPURIOUS_CA:g}, mu_min = "
            f"{mu:.3g} Pa s), {u_s / U:.3g} x the flow's {U:.3g} m/s; the contact lines' motion is not resolved "
            f"and drops on the wall move as those currents push them (docs/paper-cases.md, case B). The level "
            f"was alike at R/dx = 5 and 10; it falls below {CONTACT_LINE_FLOW_MULTIPLE:g} x the flow at a flow of "
            f"{u_s / CONTACT_LINE_FLOW_MULTIPLE:.3g} m/s, or with the smaller viscosity raised to "
            f"{CONTACT_LINE_SPURIOUS_CA * it.tension / (CONTACT_LINE_FLOW_MULTIPLE * U):.3g} Pa s")
    return out


def scene_warnings(scene: Any) -> list[tuple[type[Warning], str]]:
    """Every build-time warning of a scene, with its category: :func:`resolution_warnings`
    (:class:`marangoni.ResolutionWarning`), :func:`unresolved_flow_warnings` and
    :func:`contact_line_warnings` (:class:`marangoni.UnresolvedFlowWarning`), :func:`held_interface_warnings`
    (:class:`marangoni.HeldParticlesWarning`) and :func:`low_ohnesorge_warnings`
    (:class:`marangoni.LowOhnesorgeWarning`)."""
    return ([(ResolutionWarning, m) for m in resolution_warnings(scene)]
            + [(UnresolvedFlowWarning, m) for m in unresolved_flow_warnings(scene)]
            + [(UnresolvedFlowWarning, m) for m in contact_line_warnings(scene)]
            + [(HeldParticlesWarning, m) for m in held_interface_warnings(scene)]
            + [(LowOhnesorgeWarning, m) for m in low_ohnesorge_warnings(scene)])
