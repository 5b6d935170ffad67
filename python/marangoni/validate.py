"""Validations against analytical solutions: ``marangoni validate NAME [--json]``.

Each validation is a function ``run_NAME(resolution, **options) -> dict`` returning one row
with the stable keys ``case``, ``variant``, ``resolution`` (particles across the
characteristic length), ``particles``, ``steps``, ``wall_s`` and ``error`` (relative, against
the reference), plus case-specific extras.  The reference formulas live next to each case.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from typing import Any, Callable, ClassVar

import numpy as np

from .diagnostics import _kernel_w
from .errors import InstabilityError
from .scene import OUTLET_MODES, Box, Disk, Fluid, Polar, Scene
from .validation_params import ParameterError, StepParams, ValidationParams, param
from .validate_thermal import _anisotropy, _gap_ratio


def _count_fluid(sim: Any) -> int:
    return int(np.count_nonzero(sim.kind == 0))


# ---------------------------------------------------------------------------------------
# Poiseuille flow started from rest
# ---------------------------------------------------------------------------------------


def poiseuille_series(y: np.ndarray, t: float, width: float, nu: float, force: float, terms: int = 200) -> np.ndarray:
    """Transient plane Poiseuille flow between walls at y = 0 and y = width, driven from rest
    by a body force ``force`` (Morris, Fox & Zhu 1997, J. Comput. Phys. 136, eq 21):

    u(y, t) = F/(2ν) y (L − y) − Σ_n 4 F L² / (ν π³ (2n+1)³) sin(π y (2n+1)/L) exp(−(2n+1)² π² ν t / L²).
    """
    u = force / (2.0 * nu) * y * (width - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= 4.0 * force * width**2 / (nu * math.pi**3 * k**3) * np.sin(math.pi * y * k / width) * math.exp(-(k**2) * math.pi**2 * nu * t / width**2)
    return u


@dataclasses.dataclass(frozen=True)
class PoiseuilleParams(ValidationParams):
    """Morris et al. (1997): L = 1 mm, nu = 1e-6 m^2/s, F = 1e-4 m/s^2 (u_max = 1.25e-5 m/s),
    compared at fractions of the viscous time L^2/nu (the last one near steady)."""

    NAME: ClassVar[str] = "poiseuille"
    width: float = param(1.0e-3, "m", "channel width L", gt=0)
    nu: float = param(1.0e-6, "m^2/s", "kinematic viscosity", gt=0)
    force: float = param(1.0e-4, "m/s^2", "body force per unit mass along the channel", gt=0)
    density: float = param(1000.0, "kg/m^3", "density", gt=0)
    times: tuple[float, ...] = param((0.0225, 0.1125, 0.5), "L^2/nu", "comparison times", gt=0)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        mid = np.array([0.5 * self.width])
        t_visc = self.width**2 / self.nu
        return {"u_max_steady": self.force * self.width**2 / (8 * self.nu), "t_viscous": t_visc,
                "u_center_at_times": {f"{f:g}": float(poiseuille_series(mid, f * t_visc, self.width, self.nu, self.force)[0])
                                      for f in self.times}}


def run_poiseuille(resolution: int = 30, variant: str = "fixed", threads: int = 0, times: tuple[float, ...] | None = None,
                   params: PoiseuilleParams | None = None) -> dict[str, Any]:
    """Body-force-driven flow between two no-slip walls, periodic in x, against the series
    solution at several times (``times`` overrides ``params.times``). ``error`` is the largest
    relative L2 error over those times."""
    p = (params or PoiseuilleParams()).replace(times=times)
    width, nu, force, rho0 = p.width, p.nu, p.force, p.density
    times = p.times
    dx = width / resolution
    length = 10 * dx  # periodic length: >= 3 kernel supports
    u_max = force * width**2 / (8 * nu)
    # Sound speed: 10x the largest of the flow speed and the viscous scale sqrt(ν U / L)
    # (Morris et al. 1997, eq 11) keeps density variations near 1%.
    c0 = 10.0 * max(u_max, math.sqrt(nu * u_max / width))
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[length, width], periodic=[True, False],
                  gravity=[force, 0.0], smoothing="grad_h" if variant == "grad_h" else "fixed",
                  kernel="wendland_c2" if variant == "wendland" else "cubic_spline",
                  h_factor=1.3 if variant != "wendland" else 1.6, threads=threads)
    scene.add_fluid(Fluid("water", density=rho0, viscosity=nu * rho0, sound_speed=c0))
    scene.add_region("water", Box([0.0, 0.0], [length, width]))
    scene.add_wall("bottom")
    scene.add_wall("top")
    sim = scene.build()
    core = sim.core
    t0 = time.perf_counter()
    errors = []
    steps = 0
    fluid = core.kind == 0
    for frac in times:
        t = frac * width**2 / nu
        while core.time < t * (1 - 1e-12):
            steps += core.run_until(t)
        y = core.position[fluid, 1]
        u = core.velocity[fluid, 0]
        ref = poiseuille_series(y, core.time, width, nu, force)
        errors.append(float(np.sqrt(np.sum((u - ref) ** 2) / np.sum(ref**2))))
    wall_s = time.perf_counter() - t0
    diag = core.diagnostics()
    return {"case": "poiseuille", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": max(errors),
            "errors_at_times": dict(zip([f"{f:g}" for f in times], errors)), "density_variation": diag["density_variation"]}


# ---------------------------------------------------------------------------------------
# Channel flow fed by an inflow buffer and drained by an outflow buffer
# ---------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class ChannelParams(ValidationParams):
    """Plane channel of width H = 1 mm (water-like, nu = 1e-6 m^2/s) and length 4 H between the
    buffers, mean inflow speed 1 cm/s: Re = U H / nu = 10, entrance length ~0.9 H (Durst et al.
    2005, J. Fluids Eng. 127, 1154: L_e/H = [0.631^1.6 + (0.0442 Re)^1.6]^(1/1.6)).  The profile is
    compared in [2 H, 3 H] from the inlet, after t_end = 1.2 viscous times H^2/nu (3 flow-through
    times), when the start-up transient (decaying like exp(-pi^2 nu t / H^2)) is below 1e-4."""

    NAME: ClassVar[str] = "channel-inflow"
    width: float = param(1.0e-3, "m", "channel width H", gt=0)
    length: float = param(4.0e-3, "m", "channel length between the buffers", gt=0)
    nu: float = param(1.0e-6, "m^2/s", "kinematic viscosity", gt=0)
    density: float = param(1000.0, "kg/m^3", "density", gt=0)
    mean_velocity: float = param(0.01, "m/s", "mean inflow speed U", gt=0)
    t_end: float = param(1.2, "H^2/nu", "simulated time", gt=0)
    window: tuple[float, float] = param((2.0, 3.0), "H", "streamwise window of the profile, from the inlet", ge=0)
    average_from: float = param(0.8, "H^2/nu", "start of the time average", ge=0)
    background_pressure: float = param(0.0, "Pa", "background pressure of the fluid", ge=0)
    kernel: str = param("wendland_c2", "", "kernel", choices=("cubic_spline", "wendland_c2"))
    h_factor: float = param(1.6, "dx", "smoothing length", gt=0)
    density_diffusion: float = param(0.0, "", "delta-SPH coefficient", ge=0)
    outlet_pressure: float | None = param(None, "Pa", "outlet pressure (none: the Poiseuille pressure drop)")
    outlet_mode: str = param("characteristic", "", "outlet mode", choices=OUTLET_MODES)
    samples: int = param(200, "per H^2/nu", "samples of the wall-leakage check and the averaged profile", gt=0)

    def check(self) -> None:
        if not self.window[0] < self.window[1] <= self.length / self.width:
            self.fail("window", f"must be increasing and end inside the channel (<= length/width = {self.length / self.width:g})")
        if not self.average_from < self.t_end:
            self.fail("average_from", f"must be below t_end = {self.t_end:g}")
        entrance = self.reference()["entrance_length"] / self.width
        if entrance >= self.window[0]:  # the reference is the developed profile
            self.fail("mean_velocity", f"gives Re = {self.reference()['Re']:g}, an entrance length of {entrance:.3g} H, "
                      f"reaching the window from {self.window[0]:g} H (lower U, raise nu or move the window)")

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        re = self.mean_velocity * self.width / self.nu
        return {"Re": re, "u_max": 1.5 * self.mean_velocity,
                "entrance_length": self.width * (0.631**1.6 + (0.0442 * re) ** 1.6) ** (1 / 1.6),
                "pressure_drop": 12.0 * self.nu * self.density * self.mean_velocity * self.length / self.width**2}


#: Wendland C2 at h = 1.6 dx: with the cubic spline (h = 1.3 dx) the near-wall particle rows,
#: seeded with ~1 % transverse noise where the inlet rows join the fluid, go disordered in the
#: shear downstream (transverse rms velocity growing to ~7 % of U by x = 3 H) and the profile
#: error doubles (3.9 % against 1.5 % at 10 across, parabolic inlet); Wendland kernels resist
#: that pairing (Dehnen & Aly 2012).
CHANNEL_PROFILES = ("uniform", "parabolic")


def poiseuille_profile(y: np.ndarray, width: float, mean_velocity: float) -> np.ndarray:
    """Steady plane Poiseuille flow between walls at y = 0 and y = width with the given mean
    speed: u = 6 U (y/H)(1 - y/H) (the t -> infinity limit of :func:`poiseuille_series`)."""
    s = y / width
    return 6.0 * mean_velocity * s * (1.0 - s)


def channel_scene(resolution: int, profile: str = "uniform", threads: int = 0, params: ChannelParams | None = None) -> Scene:
    """The channel-inflow scene: fluid box [0, length] x [0, width], walls on bottom and top,
    inlet on the left with the given ``profile`` (the fluid starts with that profile
    everywhere), outlet on the right at the pressure dp of the Poiseuille pressure drop."""
    p = params or ChannelParams()
    width, length, nu, rho0, u = p.width, p.length, p.nu, p.density, p.mean_velocity
    dx = width / resolution
    # Sound speed: 10x the larger of the peak speed and sqrt(dp/rho), dp = 12 mu U L / H^2 the
    # Poiseuille pressure drop along the channel, so both the flow and the pressure gradient
    # that drives it compress the fluid by ~1 % (Morris et al. 1997, eq 11).
    dp = 12.0 * nu * rho0 * u * length / width**2
    c0 = 10.0 * max(1.5 * u, math.sqrt(dp / rho0))
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[length, width], threads=threads,
                  kernel=p.kernel, h_factor=p.h_factor, density_diffusion=p.density_diffusion)
    scene.add_fluid(Fluid("water", density=rho0, viscosity=nu * rho0, sound_speed=c0,
                          background_pressure=p.background_pressure))
    scene.add_wall("bottom")
    scene.add_wall("top")
    scene.add_inlet("left", "water", velocity=u, profile=profile)
    # Outlet pressure dp: the pressure then stays >= dp > 0 along the channel.  At p_out = 0 the
    # fluid next to the outlet sits at p ~ 0 and its fluctuations go negative; the walls,
    # which extrapolate that pressure, then pull near-wall particles in (a particle reached the
    # first wall layer, 0.5 dx behind the wall surface, at 10 and 20 across with the uniform
    # inlet), and the profile error is 20 % larger.
    p_out = dp if p.outlet_pressure is None else p.outlet_pressure
    scene.add_outlet("right", pressure=p_out, mode=p.outlet_mode)
    scene.add_region("water", Box([0.0, 0.0], [length, width]), velocity=scene.inlet_velocity)
    return scene


def run_channel_inflow(resolution: int = 10, variant: str = "uniform", threads: int = 0,
                       params: ChannelParams | None = None) -> dict[str, Any]:
    """Channel flow between two no-slip walls fed by an inlet (``variant``: its profile,
    uniform or parabolic) and drained by an outlet.  ``error``: relative L2 error of the
    time-averaged streamwise velocity profile in the window [2 H, 3 H] from the inlet (fluid
    particles sampled ``params.samples`` times per H^2/nu over the last third of the run,
    binned by y in bins of dx, each bin's mean u against the reference at the bin's mean y)
    against plane Poiseuille flow (:func:`poiseuille_profile`) carrying the inlet's volume
    flux, sum over its rows of u dx; ``error_particles`` is the same over the individual
    samples (it includes the particle-disorder noise).  Also reported: the mass-balance residual
    injected - removed - (fluid - initial fluid) relative to the injected mass (zero up to
    round-off by construction), the outflow rate over the inflow rate in the averaging window
    (the physical balance), and the extreme fluid y over all samples (no wall leakage: no
    fluid particle reaches the first layer of wall particles, 0.5 dx behind the wall surface).
    ``variant`` may name the outlet mode after a slash (``"parabolic/held"``; default
    ``params.outlet_mode``)."""
    profile, _, mode = variant.partition("/")
    if profile not in CHANNEL_PROFILES or (mode and mode not in OUTLET_MODES):
        raise ValueError(f"variant = {variant!r}: must be one of {', '.join(CHANNEL_PROFILES)}, "
                         f"optionally followed by /{' or /'.join(OUTLET_MODES)}")
    p = (params or ChannelParams()).replace(outlet_mode=mode or None)
    width, nu, rho0 = p.width, p.nu, p.density
    scene = channel_scene(resolution, profile, threads, p)
    sim = scene.build()
    core = sim.core
    dx = scene.dx
    t_visc = width**2 / nu
    t_end = p.t_end * t_visc
    t_avg = p.average_from * t_visc
    times = np.linspace(0.0, t_end, int(round(p.t_end * p.samples)) + 1)[1:]
    # Mass flux of the inlet per unit depth: each row j carries rho0 dx^2 particles at u_j / dx.
    config, particles = scene.arrays()
    inlet = particles["kind"] == 2
    rows = np.unique(np.round(particles["position"][inlet, 1] / dx, 6))
    u_rows = np.array([particles["velocity"][inlet][np.isclose(particles["position"][inlet, 1] / dx, r), 0][0] for r in rows])
    flux_in = rho0 * dx * float(np.sum(u_rows))
    x0, x1 = p.window[0] * width, p.window[1] * width
    t0 = time.perf_counter()
    steps = 0
    y_min, y_max = math.inf, -math.inf
    samples_u: list[np.ndarray] = []
    samples_y: list[np.ndarray] = []
    rho_window: list[float] = []
    bal_start = None
    for t in times:
        steps += _advance(core, float(t))
        kind = core.kind
        pos = core.position
        flowing = (kind == 0) | (kind == 3)
        y_min, y_max = min(y_min, float(pos[flowing, 1].min())), max(y_max, float(pos[flowing, 1].max()))
        if t >= t_avg * (1 - 1e-12):
            if bal_start is None:
                bal_start = (core.time, core.mass_balance())
            win = (kind == 0) & (pos[:, 0] >= x0) & (pos[:, 0] <= x1)
            samples_y.append(pos[win, 1])
            samples_u.append(core.velocity[win, 0])
            rho_window.append(float(core.density[win].mean()))
    wall_s = time.perf_counter() - t0
    bal = core.mass_balance()
    y = np.concatenate(samples_y)
    u = np.concatenate(samples_u)
    rho_mean = float(np.mean(rho_window))
    # The inlet puts particles of volume dx^2 on its lattice rows, so the volume flux is
    # sum_rows u dx whatever density the particles carry (their continuity density starts from
    # the extrapolated inlet pressure: offset by the pressure level, not by their volume).
    mean_u = flux_in / (rho0 * width)
    # The time-averaged profile: samples binned by y in bins of dx, each bin's mean u against
    # the reference at the bin's mean y (the particles of a bin move across it).
    nb = int(round(width / dx))
    b = np.clip((y / dx).astype(int), 0, nb - 1)
    count = np.bincount(b, minlength=nb)
    u_bin = np.bincount(b, u, nb) / np.maximum(count, 1)
    y_bin = np.bincount(b, y, nb) / np.maximum(count, 1)
    ref_bin = poiseuille_profile(y_bin, width, mean_u)
    err = float(np.sqrt(np.sum((u_bin - ref_bin) ** 2) / np.sum(ref_bin**2)))
    ref = poiseuille_profile(y, width, mean_u)
    err_particles = float(np.sqrt(np.sum((u - ref) ** 2) / np.sum(ref**2)))
    assert bal_start is not None
    t_b, bal0 = bal_start
    rate_in = (bal["injected"] - bal0["injected"]) / (core.time - t_b)
    rate_out = (bal["removed"] - bal0["removed"]) / (core.time - t_b)
    diag = core.diagnostics()
    return {"case": "channel-inflow", "variant": variant, "resolution": resolution, "outlet_mode": p.outlet_mode,
            "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": err, "error_particles": err_particles,
            "profile_y_over_H": (y_bin / width).tolist(), "profile_u_over_mean": (u_bin / mean_u).tolist(),
            "mass_residual": abs(bal["residual"]) / bal["injected"], "mass_injected": bal["injected"],
            "mass_removed": bal["removed"], "fluid_mass": bal["fluid"], "initial_fluid_mass": bal["initial_fluid"],
            "inflow_rate": rate_in, "outflow_rate": rate_out, "outflow_over_inflow": rate_out / rate_in,
            "inflow_rate_nominal": flux_in, "y_min_over_H": y_min / width, "y_max_over_H": y_max / width,
            "no_wall_leakage": bool(y_min > -0.5 * dx and y_max < width + 0.5 * dx), "window_density_over_rho0": rho_mean / rho0,
            "density_variation": diag["density_variation"], "max_speed_over_mean": diag["max_speed"] / p.mean_velocity}


# ---------------------------------------------------------------------------------------
# Outlet reflection of a sound pulse
# ---------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class PulseParams(ValidationParams):
    """Free-slip channel 80 dx long and 8 dx high (dx = 1 mm, c = 1 m/s, plug flow 1 cm/s) with a
    Gaussian velocity bump of 2 cm/s at 40 dx; the probe is the mean fluid pressure in a slab
    of 2 dx at 60 dx, sampled 120 times over one L / c.  (``resolution`` is the bump's width.)"""

    NAME: ClassVar[str] = "outlet-reflection"
    dx: float = param(1e-3, "m", "particle spacing", gt=0)
    cells: int = param(80, "dx", "channel length L", gt=0)
    height: int = param(8, "dx", "channel height", ge=4)
    sound_speed: float = param(1.0, "m/s", "sound speed c", gt=0)
    density: float = param(1000.0, "kg/m^3", "density", gt=0)
    viscosity: float = param(1e-4, "Pa s", "dynamic viscosity", ge=0)
    u0: float = param(0.01, "m/s", "plug-flow speed", ge=0)
    amplitude: float = param(0.02, "m/s", "velocity bump A", gt=0)
    x0: int = param(40, "dx", "bump position", gt=0)
    probe: int = param(60, "dx", "probe position", gt=0)

    def check(self) -> None:
        if not self.x0 < self.probe < self.cells:
            self.fail("probe", f"must lie between the bump (x0 = {self.x0}) and the outlet (cells = {self.cells})")
        if self.u0 + self.amplitude >= 0.1 * self.sound_speed:  # linear acoustics
            self.fail("amplitude", f"u0 + amplitude must stay below 0.1 sound_speed = {0.1 * self.sound_speed:g}")

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        # a non-reflecting outlet: no reflection; each half of the bump carries rho c A / 2
        return {"reflection": 0.0, "incident_pressure": 0.5 * self.density * self.sound_speed * self.amplitude}


def pulse_probe(mode: str, cells: int | None = None, width: float = 4.0, threads: int = 0,
                params: PulseParams | None = None) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The pulse channel ``cells`` dx long (default ``params.cells``) with an outlet in ``mode``:
    the bump (e-folding ``width`` dx) splits into two sound waves of pressure +-rho c A / 2, and
    the right-going one meets the outlet.  Returns the times (in units of L / c, L =
    ``params.cells`` dx), the probe pressure, the particle count and the steps taken."""
    q = params or PulseParams()
    cells = q.cells if cells is None else cells
    dx, c, u0, amp = q.dx, q.sound_speed, q.u0, q.amplitude
    length, height, x0, w = cells * dx, q.height * dx, q.x0 * dx, width * dx
    scene = Scene(dim=2, dx=dx, domain_min=[0, 0], domain_max=[length, height], wall_slip="free_slip",
                  kernel="wendland_c2", h_factor=1.6, threads=threads)
    scene.add_fluid(Fluid("w", density=q.density, viscosity=q.viscosity, sound_speed=c))
    scene.add_region("w", Box([0, 0], [length, height]),
                     velocity=lambda x: np.c_[u0 + amp * np.exp(-(((x[:, 0] - x0) / w) ** 2)), 0 * x[:, 0]])
    scene.add_wall("bottom")
    scene.add_wall("top")
    scene.add_inlet("left", "w", velocity=u0)
    scene.add_outlet("right", mode=mode)
    core = scene.build().core
    times = np.linspace(0.0, 1.0, 120)
    probe, steps = [], 0
    for t in times:
        if t > 0:
            steps += _advance(core, float(t * q.cells * dx / c))
        slab = (core.kind == 0) & (np.abs(core.position[:, 0] - q.probe * dx) < dx)
        probe.append(float(core.pressure[slab].mean()))
    return times, np.array(probe), int(core.n_particles), steps


def run_outlet_reflection(resolution: int = 4, variant: str = "characteristic", threads: int = 0,
                          params: PulseParams | None = None) -> dict[str, Any]:
    """Reflection coefficient of the outlet (``variant``: its mode) for a sound pulse of
    e-folding width ``resolution`` dx (:func:`pulse_probe`).  The incident wave passes the
    probe at ~0.27 L/c and the outlet's reflection comes back at ~0.8-0.9 L/c (the inlet's
    reflection of the left-going half arrives at ~1.3).  The probe also sees the pulse's own
    wake (SPH dispersion and the channel's start: -0.24 of the incident amplitude for a 4 dx
    pulse with no outlet in reach), so ``reflection`` is the extreme, over t in (0.6, 1.0)
    L/c, of the difference from a channel twice as long, whose outlet's reflection reaches
    the probe only at 2.75 L/c, over the incident amplitude; ``error`` is its magnitude.
    ``reflection_raw``: the probe's minimum in (0.75, 1.0) over the incident amplitude
    without that subtraction (the measure of the earlier test), ``background`` the same
    for the long channel."""
    if variant not in OUTLET_MODES:
        raise ValueError(f"variant = {variant!r}: must be one of {', '.join(OUTLET_MODES)}")
    t0 = time.perf_counter()
    q = params or PulseParams()
    t, reference, _, _ = pulse_probe("held", 2 * q.cells, resolution, threads, q)
    t, probe, particles, steps = pulse_probe(variant, q.cells, resolution, threads, q)
    incident = float(reference[(t > 0.15) & (t < 0.45)].max())
    window = (t > 0.6) & (t < 1.0)
    d = (probe - reference)[window] / incident
    k = int(np.argmax(np.abs(d)))
    late = (t > 0.75) & (t < 1.0)
    return {"case": "outlet-reflection", "variant": variant, "resolution": resolution, "particles": particles,
            "steps": steps, "wall_s": time.perf_counter() - t0, "error": abs(float(d[k])), "reflection": float(d[k]),
            "reflection_time": float(t[window][k]), "incident": incident,
            "reflection_raw": float(probe[late].min() / incident), "background": float(reference[late].min() / incident)}


# ---------------------------------------------------------------------------------------
# Hydrostatic tank
# ---------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class HydrostaticParams(ValidationParams):
    """A 10 cm column of water; delta-SPH (delta = 0.1) damps the density noise that the square
    start lattice releases as it rearranges under pressure (see docs/validation.md)."""

    NAME: ClassVar[str] = "hydrostatic"
    height: float = param(0.1, "m", "water depth H (resolution = particles across it)", gt=0)
    width: float = param(0.1, "m", "tank width", gt=0)
    g: float = param(9.81, "m/s^2", "gravity", gt=0)
    density: float = param(1000.0, "kg/m^3", "density", gt=0)
    viscosity: float = param(0.05, "Pa s", "dynamic viscosity (damps the settling)", gt=0)
    t_end: float = param(1.0, "s", "settling time", gt=0)
    delta: float = param(0.1, "", "delta-SPH coefficient", ge=0)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        return {"p_bottom": self.density * self.g * self.height}


def run_hydrostatic(resolution: int = 30, variant: str = "fixed", threads: int = 0,
                    params: HydrostaticParams | None = None) -> dict[str, Any]:
    """Water column in a walled tank (free top) under gravity, after settling: pressure against
    ρ0 g (η − y) below the top layers, η the free-surface height.  ``error`` is the relative L2
    error over fluid particles deeper than 3 dx (the free-surface layer has a truncated kernel)."""
    p = params or HydrostaticParams()
    height, width, g, rho0 = p.height, p.width, p.g, p.density
    dx = height / resolution
    c0 = 10.0 * math.sqrt(2 * g * height)
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[width, height], gravity=[0.0, -g],
                  hydrostatic=True, smoothing="grad_h" if variant == "grad_h" else "fixed", threads=threads,
                  density_diffusion=p.delta)
    scene.add_fluid(Fluid("water", density=rho0, viscosity=p.viscosity, sound_speed=c0))
    scene.add_region("water", Box([0.0, 0.0], [width, height]))
    for side in ("bottom", "left", "right"):
        scene.add_wall(side)
    sim = scene.build()
    core = sim.core
    t0 = time.perf_counter()
    steps = 0
    while core.time < p.t_end * (1 - 1e-12):
        steps += core.run_until(p.t_end)
    wall_s = time.perf_counter() - t0
    fluid = core.kind == 0
    y = core.position[fluid, 1]
    pr = core.pressure[fluid]
    surface = float(np.max(y)) + 0.5 * dx
    deep = y < surface - 3 * dx
    ref = rho0 * g * (surface - y[deep])
    err = float(np.sqrt(np.sum((pr[deep] - ref) ** 2) / np.sum(ref**2)))
    diag = core.diagnostics()
    return {"case": "hydrostatic", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": err, "max_speed": diag["max_speed"],
            "max_speed_over_sqrt_gH": diag["max_speed"] / math.sqrt(g * height), "density_variation": diag["density_variation"]}


# ---------------------------------------------------------------------------------------
# Surface tension: shared set-up (non-dimensional: unit periodic box, sigma = 1)
# ---------------------------------------------------------------------------------------

#: density ratio -> (drop density, drop viscosity, outer viscosity).
#: Ratio 1: mu = 0.05, Laplace number La = sigma rho D / mu^2 = 200.
#: Ratio 1000 (water-in-air-like): mu_drop = 1 (La = 500 in the drop), mu_out = 0.01
#: (viscosity ratio 100).
DROP_FLUIDS = {1: (1.0, 0.05, 0.05), 1000: (1000.0, 1.0, 0.01)}
FORMULATION_NAMES = ("paper", "hu_adams")
#: Background pressure of both phases, in units of sigma / R: keeps the outer phase's pressure
#: positive next to the interface, which the CSF force pulls on; it lowers the spurious
#: speed about 3x at R = 12-20 dx (docs/validation.md).  Moving drops keep it low: a pressure
#: level resists the flow of a deforming arrangement (docs/physics.md, Laplace gauge).  Drops
#: that end at rest take more: the static drop STATIC_BACKGROUND_PRESSURE, the square SquareDropletParams.background.
SURFACE_BACKGROUND_PRESSURE = 1.0
#: The static drop's, per density ratio: at rest a higher level only orders the particles.
#: Ratio 1, 4 sigma / R: dp error 2.3 / 1.9 / 1.3 / 0.07 % at 10 / 12 / 15 / 20 dx (1 sigma / R:
#: 0.6 / 0.9 / 2.1 / 2.7 %, rising). Ratio 1000 keeps 1 sigma / R: at 4 the spurious currents
#: are 5x larger. (An older build measured a 20-35 % bias at 5 sigma / R; this one does not.)
STATIC_BACKGROUND_PRESSURE = {1: 4.0, 1000: 1.0}


@dataclasses.dataclass(frozen=True)
class DropParams(StepParams):
    """A drop in a periodic box, non-dimensional: unit box, R = 0.25 L, sigma = 1, outer
    density 1, the drop's density that of the variant's ratio (:data:`DROP_FLUIDS`)."""

    length: float = param(1.0, "", "side of the periodic box", gt=0)
    radius: float = param(0.25, "", "drop radius R (resolution = particles across it)", gt=0)
    sigma: float = param(1.0, "", "surface tension", gt=0)
    rho_out: float = param(1.0, "", "outer density", gt=0)
    rho_drop: float | None = param(None, "", "drop density (none: the variant's ratio, 1 or 1000)", gt=0)

    def check(self) -> None:
        # the pressure jump is sampled at r > 1.5 R: that zone must not reach the drop's image
        if not 1.5 * self.radius < 0.5 * self.length:
            self.fail("radius", f"must be below length / 3 = {self.length / 3:g} (drop and outer sampling zone in the box)")

    def drop_fluids(self, ratio: int) -> tuple[float, float, float]:
        """(drop density, drop viscosity, outer viscosity) for the variant's density ratio."""
        rho_d, mu_d, mu_o = DROP_FLUIDS[ratio]
        return (rho_d if self.rho_drop is None else self.rho_drop), mu_d, mu_o


@dataclasses.dataclass(frozen=True)
class ViscousDropParams(DropParams):
    """A drop whose viscosities default to the variant's (:data:`DROP_FLUIDS`)."""

    mu_drop: float | None = param(None, "", "drop viscosity (none: the variant's, 0.05 or 1)", gt=0)
    mu_out: float | None = param(None, "", "outer viscosity (none: the variant's, 0.05 or 0.01)", gt=0)

    def drop_fluids(self, ratio: int) -> tuple[float, float, float]:
        rho_d, mu_d, mu_o = super().drop_fluids(ratio)
        return rho_d, (mu_d if self.mu_drop is None else self.mu_drop), (mu_o if self.mu_out is None else self.mu_out)


def parse_variant(variant: str | None) -> tuple[int, str]:
    """``"ratio1"``, ``"ratio1000"``, optionally ``"/hu_adams"`` (or ``"/paper"``) and
    ``"/gauge"`` (the Laplace-pressure gauge, :func:`uses_gauge`); a bare formulation name means
    ratio 1.  Returns ``(density_ratio, formulation)``."""
    ratio, form = 1, "paper"
    for part in (variant or "ratio1").replace("-", "/").split("/"):
        if part.startswith("ratio"):
            try:
                ratio = int(part[5:])
            except ValueError:
                raise ValueError(f"variant = {variant!r}: density ratio must be an integer, e.g. ratio1000") from None
        elif part in FORMULATION_NAMES:
            form = part
        elif part not in ("", "fixed", "gauge"):
            raise ValueError(f"variant = {variant!r}: must look like 'ratio1', 'ratio1000', 'ratio1000/hu_adams', "
                             "optionally with '/gauge'")
    if ratio not in DROP_FLUIDS:
        raise ValueError(f"variant = {variant!r}: density ratio must be one of {sorted(DROP_FLUIDS)}")
    return ratio, form


def uses_gauge(variant: str | None) -> bool:
    """Whether a variant asks for ``Scene(laplace_gauge=True)`` (a ``/gauge`` part)."""
    return "gauge" in (variant or "").replace("-", "/").split("/")


def _variant_name(ratio: int, formulation: str, gauge: bool = False) -> str:
    return f"ratio{ratio}" + ("" if formulation == "paper" else f"/{formulation}") + ("/gauge" if gauge else "")


def _two_phase_scene(resolution: int, ratio: int, formulation: str, threads: int, inner: Any,
                     mu: tuple[float, float] | None = None, background_pressure: float | None = None,
                     length: float | None = None, inner_pressure: float | None = None,
                     params: DropParams | None = None, **scene_kw: Any) -> Scene:
    """Outer fluid filling the periodic box (side ``length``, default ``params.length``) and a drop
    (the interface's second fluid, colour 1, so its curvature is positive) in ``inner``,
    starting at ``inner_pressure`` above the background (None: the Scene's default, its Laplace
    pressure when no interface has a Marangoni stress); dx = R / resolution."""
    q = params or DropParams()
    R, sigma = q.radius, q.sigma
    L = q.length if length is None else length
    rho_d, mu_d, mu_o = q.drop_fluids(ratio)
    if mu is not None:
        mu_d, mu_o = mu
    dx = R / resolution
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[L, L], periodic=[True, True],
                  formulation=formulation, threads=threads, **scene_kw)
    pb = SURFACE_BACKGROUND_PRESSURE * sigma / R if background_pressure is None else background_pressure
    scene.add_fluid(Fluid("outer", density=q.rho_out, viscosity=mu_o, background_pressure=pb))
    scene.add_fluid(Fluid("drop", density=rho_d, viscosity=mu_d, background_pressure=pb))
    scene.add_region("outer", Box([0.0, 0.0], [L, L]))
    scene.add_region("drop", inner, pressure=inner_pressure)
    scene.add_interface(("outer", "drop"), sigma)
    return q.apply_steps(scene)


def _advance(core: Any, t: float) -> int:
    steps = 0
    while core.time < t * (1 - 1e-12):
        steps += int(core.run_until(t))
    return steps


def _periodic_offsets(pos: np.ndarray, center: np.ndarray, length: float) -> np.ndarray:
    d = pos - center
    return d - length * np.round(d / length)


def _drop_center(pos: np.ndarray, drop: np.ndarray, length: float) -> np.ndarray:
    """Centroid of the drop particles on a periodic box (circular mean per axis)."""
    ang = 2 * np.pi * pos[drop] / length
    return (np.arctan2(np.sin(ang).mean(axis=0), np.cos(ang).mean(axis=0)) % (2 * np.pi)) * length / (2 * np.pi)


def laplace_jump(core: Any, drop_phase: int, radius: float, length: float = 1.0) -> float:
    """Mean fluid pressure at r < 0.5 R minus that at r > 1.5 R about the drop centroid
    (the interface zone, a few h wide, is left out)."""
    fluid = core.kind == 0
    pos, pr = core.position, core.pressure
    drop = fluid & (core.phase == drop_phase)
    r = np.linalg.norm(_periodic_offsets(pos, _drop_center(pos, drop, length), length), axis=1)
    inside, outside = fluid & (r < 0.5 * radius), fluid & (r > 1.5 * radius)
    return float(pr[inside].mean() - pr[outside].mean())


def interface_radii(pos: np.ndarray, is_drop: np.ndarray, center: np.ndarray, h: float, length: float,
                    r_lo: float, r_hi: float, n_theta: int = 72) -> np.ndarray:
    """Radius of the 0.5 iso-line of the Shepard-interpolated phase indicator along
    ``n_theta`` rays from ``center`` (2D; the drop's interface as a continuous curve)."""
    rel = _periodic_offsets(pos, center, length)
    ind = is_drop.astype(float)
    radii = np.empty(n_theta)
    rs = np.arange(r_lo, r_hi, h / 8)
    for k, th in enumerate(np.linspace(0, 2 * np.pi, n_theta, endpoint=False)):
        pts = np.outer(rs, [math.cos(th), math.sin(th)])
        near = np.abs(rel @ np.array([-math.sin(th), math.cos(th)])) < 2 * h
        near &= (rel @ np.array([math.cos(th), math.sin(th)])) > r_lo - 2 * h
        d = np.linalg.norm(pts[:, None, :] - rel[None, near, :], axis=2)
        w = _kernel_w(d, h)
        c = (w @ ind[near]) / np.maximum(w.sum(axis=1), 1e-300)
        below = np.flatnonzero(c < 0.5)
        if len(below) == 0 or below[0] == 0:
            radii[k] = np.nan
            continue
        j = below[0]
        radii[k] = rs[j - 1] + (c[j - 1] - 0.5) / (c[j - 1] - c[j]) * (rs[j] - rs[j - 1])
    return radii


def effective_curvature(core: Any) -> float:
    """The |n|-weighted mean engine curvature, sum kappa |n| V / sum |n| V: the curvature the
    CSF force sigma kappa n integrates to across the interface band (1/R for a circle)."""
    if not hasattr(core, "curvature"):
        return math.nan
    w = core.surface_delta * core.mass / core.density
    return float(np.sum(core.curvature * w) / max(np.sum(w), 1e-300))


# ---------------------------------------------------------------------------------------
# Static droplet: Laplace pressure jump (2D: dp = sigma / R) and spurious currents
# ---------------------------------------------------------------------------------------

#: Simulated time per density ratio.  Ratio 1: 2.3 = 18 capillary times sqrt(rho R^3/sigma),
#: about 10^4 steps at R = 12 dx (the issue's boundedness horizon).  Ratio 1000: 6 = 1.5
#: capillary times of the heavy drop, whose sound waves (c = 0.95) cross it ~10 times.
STATIC_T_END = {1: 2.3, 1000: 6.0}


@dataclasses.dataclass(frozen=True)
class StaticDropletParams(ViscousDropParams):
    """The static drop: its background pressure and run length default to the ratio's
    (:data:`STATIC_BACKGROUND_PRESSURE`, :data:`STATIC_T_END`)."""

    NAME: ClassVar[str] = "static-droplet"
    background: float | None = param(None, "sigma/R", "background pressure of both phases (none: 4 at ratio 1, 1 at 1000)", ge=0)
    t_end: float | None = param(None, "", "simulated time (none: 2.3 at ratio 1, 6 at ratio 1000)", gt=0)
    #: the box's acoustic mode (c_outer / L = 30 Hz at ratio 1) rings for long, so dp is a
    #: time average over many samples per acoustic period
    sample_rate: float = param(200.0, "1/time", "pressure samples per unit time", gt=0)
    laplace_start: bool = param(True, "", "start the drop at its Laplace pressure sigma/R (else it rings)")

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        return {"dp": self.sigma / self.radius}


def run_static_droplet(resolution: int = 15, variant: str = "ratio1", threads: int = 0, t_end: float | None = None,
                       samples: int | None = None, dt: float | None = None, dt_override: bool = False,
                       background_pressure: float | None = None, laplace_start: bool | None = None,
                       params: StaticDropletParams | None = None) -> dict[str, Any]:
    """A circular drop (R = 0.25 L, sigma = 1) at rest in a periodic box, starting at its
    Laplace pressure sigma / R (``laplace_start``; else uncompressed, and it rings).  Reference:
    Laplace, 2D dp = sigma / R (physics-references §3.1).  ``error`` is |dp - sigma/R| / (sigma/R)
    with dp the mean pressure at r < 0.5 R minus that at r > 1.5 R, time-averaged over the last
    half of the run (after the start-up waves), sampled ``params.sample_rate`` times per unit time;
    ``kappa_eff_R`` is the band's delta-weighted curvature times R, and ``balance_error`` =
    |dp - sigma kappa_eff| / (sigma / R) the part of the error that is not the curvature's
    (the discrete pressure-CSF balance).  Spurious currents: max |v| over that window,
    also as the capillary number mu_max |v| / sigma; ``spurious_growth`` compares the last
    quarter's max |v| with the second quarter's (bounded: ~1 or below).  ``t_end`` and
    ``laplace_start`` override ``params``; ``background_pressure`` (absolute) its ``background``."""
    ratio, form = parse_variant(variant)
    p = (params or StaticDropletParams()).replace(t_end=t_end, laplace_start=laplace_start)
    R, sigma, L = p.radius, p.sigma, p.length
    laplace_start = p.laplace_start
    gauge = uses_gauge(variant)
    if background_pressure is None:
        background_pressure = (STATIC_BACKGROUND_PRESSURE[ratio] if p.background is None else p.background) * sigma / R
    scene = _two_phase_scene(resolution, ratio, form, threads, Disk([0.5 * L, 0.5 * L], R), dt=dt, dt_override=dt_override,
                             laplace_gauge=gauge, background_pressure=background_pressure,
                             inner_pressure=sigma / R if laplace_start else 0.0, params=p)
    sim = scene.build()
    core = sim.core
    t_end = p.t_end if p.t_end is not None else STATIC_T_END[ratio]
    samples = samples or max(int(p.sample_rate * t_end), 40)
    times = np.linspace(t_end / samples, t_end, samples)
    t0 = time.perf_counter()
    steps = 0
    dp, vmax, dvar, kap = [], [], [], []
    for t in times:
        steps += _advance(core, t)
        dp.append(laplace_jump(core, 1, R, L))
        kap.append(effective_curvature(core))
        d = core.diagnostics()
        vmax.append(d["max_speed"])
        dvar.append(d["density_variation"])
    wall_s = time.perf_counter() - t0
    window = slice(samples // 2, samples)
    dp_mean = float(np.mean(dp[window]))
    ref = p.reference(variant)["dp"]
    q = samples // 4
    spurious = float(np.max(vmax[window]))
    lim = core.dt_limits()
    return {"case": "static-droplet", "variant": _variant_name(ratio, form, gauge), "resolution": resolution,
            "particles": int(core.n_particles), "steps": steps, "wall_s": wall_s, "error": abs(dp_mean - ref) / ref,
            "dp": dp_mean, "dp_ref": ref, "dp_std": float(np.std(dp[window])), "density_ratio": ratio, "formulation": form,
            "t_end": t_end, "spurious_speed": spurious, "spurious_ca": spurious * max(p.drop_fluids(ratio)[1:]) / sigma,
            "spurious_growth": float(np.max(vmax[-q:]) / max(np.max(vmax[q:2 * q]), 1e-300)),
            "density_variation": float(np.max(dvar[window])), "dt": min(v for k, v in lim.items() if k not in ("dt", "binding")),
            "binding_limit": lim["binding"], "dt_capillary": lim.get("capillary"),
            "kappa_eff_R": float(np.mean(kap[window])) * R, "background_pressure": scene.fluids[0].background_pressure,
            "balance_error": abs(dp_mean - sigma * float(np.mean(kap[window]))) / ref, "laplace_start": laplace_start}


# ---------------------------------------------------------------------------------------
# Square droplet relaxing to a circle
# ---------------------------------------------------------------------------------------

#: Square of side 2 R0 (R0 = 0.25) of the same density as the outer fluid; by area
#: conservation R_eq = 2 R0 / sqrt(pi) = 0.2821, dp_eq = sigma / R_eq (physics-references
#: §3.2).  mu = 0.1: La = sigma rho (2 R_eq) / mu^2 = 56, strongly damped relaxation.
#: t_end = 2 (2.5 viscous times R_eq^2 / nu): at t = 1 the kinetic energy was still 1.1e-3 of
#: its peak at R0 = 12 dx (0.45e-3 at t = 2).
#: ``background``: both phases' background pressure in sigma / R0.  The drop moves, then comes to
#: rest.  At 1 sigma / R0 the dp error rose with resolution and with the sound speed (4.9 /
#: 5.2 / 5.6 % at 20 dx with the capillary factors 15 / 17 / 20); with the factor 18, 2 gives
#: 0.4-3.8 % and 4 gives 0.8-4.7 % at 10-20 dx (docs/validation.md).
@dataclasses.dataclass(frozen=True)
class SquareDropletParams(DropParams):
    """The square drop (``radius`` = R0, half its side) and its relaxation."""

    NAME: ClassVar[str] = "square-droplet"
    radius: float = param(0.25, "", "half side R0 of the square (resolution = particles across it)", gt=0)
    mu: float = param(0.1, "", "viscosity of both phases", gt=0)
    background: float = param(2.0, "sigma/R0", "background pressure of both phases", ge=0)
    t_end: float = param(2.0, "", "simulated time", gt=0)
    samples: int = param(100, "", "kinetic-energy and pressure samples over the run", ge=10)

    def check(self) -> None:
        if not 1.5 * self.reference()["r_eq"] < 0.5 * self.length:
            self.fail("radius", f"gives R_eq = {self.reference()['r_eq']:g}: 1.5 R_eq must stay below length / 2 = "
                      f"{0.5 * self.length:g} (radius < {0.5 * self.length / 1.5 * math.sqrt(math.pi) / 2:g})")

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        r_eq = 2 * self.radius / math.sqrt(math.pi)  # area conservation
        return {"r_eq": r_eq, "dp": self.sigma / r_eq}


def run_square_droplet(resolution: int = 15, variant: str = "ratio1", threads: int = 0, t_end: float | None = None,
                       samples: int | None = None, params: SquareDropletParams | None = None) -> dict[str, Any]:
    """A square drop relaxing to a circle.  ``resolution`` = particles across R0 (half the
    side).  ``error`` is |dp - sigma/R_eq| / (sigma/R_eq) at the end (mean over the last 20 %
    of the run); ``circularity`` = (max - min) / mean radius of the 0.5 colour iso-line;
    ``ke_ratio`` = the largest kinetic energy of the last 10 % of the run over its peak.
    ``t_end`` and ``samples`` override ``params``."""
    ratio, form = parse_variant(variant)
    p = (params or SquareDropletParams()).replace(t_end=t_end, samples=samples)
    R0, sigma, L = p.radius, p.sigma, p.length
    r_eq = p.reference(variant)["r_eq"]
    mu = p.mu
    gauge = uses_gauge(variant)
    c = 0.5 * L
    scene = _two_phase_scene(resolution, ratio, form, threads, Box([c - R0, c - R0], [c + R0, c + R0]),
                             mu=(mu, mu), length_scale=r_eq, laplace_gauge=gauge,
                             background_pressure=p.background * sigma / R0, params=p)
    sim = scene.build()
    core = sim.core
    t_end, samples = p.t_end, p.samples
    times = np.linspace(t_end / samples, t_end, samples)
    t0 = time.perf_counter()
    steps = 0
    ke, dp, dvar = [], [], []
    for t in times:
        steps += _advance(core, t)
        d = core.diagnostics()
        ke.append(d["kinetic_energy"])
        dvar.append(d["density_variation"])
        dp.append(laplace_jump(core, 1, r_eq, L) if t >= 0.8 * t_end else math.nan)
    wall_s = time.perf_counter() - t0
    pos, fluid = core.position, core.kind == 0
    drop = fluid & (core.phase == 1)
    center = _drop_center(pos, drop, L)
    radii = interface_radii(pos[fluid], drop[fluid], center, scene.h, L, 0.5 * r_eq, 1.5 * r_eq)
    dp_mean = float(np.nanmean(dp))
    ref = p.reference(variant)["dp"]
    ke = np.asarray(ke)
    tail = max(samples // 10, 1)
    return {"case": "square-droplet", "variant": _variant_name(ratio, form, gauge), "resolution": resolution,
            "particles": int(core.n_particles), "steps": steps, "wall_s": wall_s, "error": abs(dp_mean - ref) / ref,
            "dp": dp_mean, "dp_ref": ref, "r_eq": r_eq, "mean_radius": float(np.nanmean(radii)),
            "circularity": float((np.nanmax(radii) - np.nanmin(radii)) / np.nanmean(radii)),
            "radius_rms": float(np.nanstd(radii) / np.nanmean(radii)),
            "ke_peak": float(ke.max()), "ke_ratio": float(ke[-tail:].max() / ke.max()),
            "t_ke_peak": float(times[int(ke.argmax())]), "density_variation": float(np.max(dvar[samples // 2:])),
            "interface_gap": _gap_ratio(core, scene), **_anisotropy(core, scene), "formulation": form, "t_end": t_end}


# ---------------------------------------------------------------------------------------
# Oscillating droplet, mode 2
# ---------------------------------------------------------------------------------------

#: R(theta) = R (1 + eps cos 2 theta); densities 1 / 1; La = 1000 (mu = 0.0224); periodic box of
#: side 1.5 (R/L = 1/6).  eps = 0.1, not 0.05: at 0.05 the start-up noise of the lattice-built
#: interface is a tenth of the mode's amplitude and moved the fitted period by 4-10 % from one
#: resolution to the next (docs/validation.md).  The box: in the unit box (R/L = 1/4) the
#: periodic images lengthen the period by 2-4 % over the unbounded theory's.
@dataclasses.dataclass(frozen=True)
class OscillatingDropletParams(DropParams):
    """The mode-n drop R (1 + eps cos n theta), both phases of viscosity sqrt(sigma rho_d 2R / La)."""

    NAME: ClassVar[str] = "oscillating-droplet"
    length: float = param(1.5, "", "side of the periodic box", gt=0)
    eps: float = param(0.1, "R", "initial amplitude of the mode", gt=0, lt=0.5)
    mode: int = param(2, "", "mode number n", ge=2)
    laplace: float = param(1000.0, "", "Laplace number La = sigma rho_d 2R / mu^2", gt=0)
    periods: float = param(3.0, "periods", "simulated time in Lamb periods", gt=0)
    samples_per_period: int = param(40, "", "anisotropy samples per Lamb period", ge=8)

    def check(self) -> None:
        super().check()
        if not 1.5 * self.radius * (1 + self.eps) < 0.5 * self.length:
            self.fail("eps", f"the drop's widest radius {self.radius * (1 + self.eps):g} must stay below length / 3")

    def viscosity(self, ratio: int) -> float:
        """Both phases' viscosity, from the Laplace number of the drop."""
        return math.sqrt(self.sigma * self.drop_fluids(ratio)[0] * 2 * self.radius / self.laplace)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        ratio, _ = parse_variant(variant)
        rho_d, R, n = self.drop_fluids(ratio)[0], self.radius, self.mode
        mu = self.viscosity(ratio)
        s = viscous_drop_mode_2d(n, self.sigma, rho_d, mu, self.rho_out, mu, R)
        return {"period_lamb": lamb_period_2d(n, self.sigma, rho_d, self.rho_out, R), "period_viscous": 2 * math.pi / s.imag,
                "damping_rate_viscous": -s.real, "viscosity": mu}


def lamb_period_2d(n: int, sigma: float, rho_in: float, rho_out: float, radius: float) -> float:
    """Inviscid period of mode n of a 2D drop: omega^2 = (n^3 - n) sigma / ((rho_in + rho_out) R^3)
    (Lamb; Basilisk src/test/oscillation.c; physics-references §3.3)."""
    return 2 * math.pi / math.sqrt((n**3 - n) * sigma / ((rho_in + rho_out) * radius**3))


def _bessel_scaled(n: int, z: complex, kind: str) -> complex:
    """e^(-z) I_n(z) or e^(z) K_n(z) for integer n and Re z > 0, by the trapezoidal rule on
    I_n(z) = (1/pi) int_0^pi e^(z cos t) cos(n t) dt and K_n(z) = int_0^inf e^(-z cosh t) cosh(n t) dt
    (Abramowitz & Stegun 9.6.19, 9.6.24; both integrands are smooth and periodic or doubly
    exponentially decaying, so the rule converges spectrally).  The scaling keeps |z| ~ 100 finite."""
    if kind == "I":
        t = np.linspace(0.0, math.pi, 401)
        return complex(np.trapezoid(np.exp(z * (np.cos(t) - 1.0)) * np.cos(n * t), t) / math.pi)
    t = np.linspace(0.0, 12.0, 2401)
    return complex(np.trapezoid(np.exp(-z * (np.cosh(t) - 1.0)) * np.cosh(n * t), t))


def _mode_matrix(s: complex, n: int, R: float, sigma: float, rho_in: float, mu_in: float, rho_out: float,
                 mu_out: float) -> np.ndarray:
    q_in, q_out = np.sqrt(s * rho_in / mu_in), np.sqrt(s * rho_out / mu_out)
    q_in, q_out = (q if q.real > 0 else -q for q in (q_in, q_out))
    cols = []
    for part in ("r^n", "I_n", "r^-n", "K_n"):
        inside = part in ("r^n", "I_n")
        mu, r = (mu_in if inside else mu_out), R
        if part == "r^n":
            f, df, d2f, p = r**n, n * r ** (n - 1), n * (n - 1) * r ** (n - 2), -1j * rho_in * s * r**n
        elif part == "r^-n":
            f, df, d2f, p = r**-n, -n * r ** (-n - 1), n * (n + 1) * r ** (-n - 2), 1j * rho_out * s * r**-n
        else:  # rotational part: del^2 psi = q^2 psi carries no pressure
            q = q_in if inside else q_out
            sgn = 1.0 if part == "I_n" else -1.0
            kind = part[0]
            f = _bessel_scaled(n, q * r, kind)
            df = sgn * q * 0.5 * (_bessel_scaled(n - 1, q * r, kind) + _bessel_scaled(n + 1, q * r, kind))
            d2f = -df / r + (q * q + n * n / r**2) * f
            p = 0.0
        side = 1.0 if inside else -1.0  # rows are (inside - outside) = 0
        tau_rt = mu * (-d2f + df / r - n * n * f / r**2)
        tau_rr = 2j * n * mu * (df / r - f / r**2)
        normal = -side * (-p + tau_rr)
        if inside:  # sigma (n^2 - 1) eta / R^2 with the kinematic eta = i n f(R) / (s R)
            normal -= sigma * (n * n - 1) / R**2 * 1j * n * f / (s * R)
        cols.append([side * f, side * df, side * tau_rt, normal])
    return np.array(cols, dtype=complex).T


def viscous_drop_mode_2d(n: int, sigma: float, rho_in: float, mu_in: float, rho_out: float, mu_out: float,
                         radius: float) -> complex:
    """Complex rate s = -gamma + i omega of mode n of a 2D drop in an unbounded fluid, both
    viscous (linearised Navier-Stokes; the normal-mode method of Miller & Scriven 1968,
    J. Fluid Mech. 32, 417, and Prosperetti 1980, J. Mec. 19, 149, written for a cylinder).

    Stream function psi = f(r) e^(i n theta + s t) with f = A r^n + B I_n(q_in r) inside and
    C r^-n + D K_n(q_out r) outside, q^2 = s rho / mu; the potential parts carry the pressure
    p = -rho s phi.  At r = R: velocity and tangential stress continuous, the normal stress
    jumps by sigma (n^2 - 1) eta / R^2, and s eta = u_r.  s is the root of the 4x4 determinant
    near Lamb's i omega_0 (secant iteration).  Inviscid limit: omega -> omega_0 of
    ``lamb_period_2d``; drop in a vacuum: gamma -> 2 n (n - 1) nu / R^2."""
    w0 = 2 * math.pi / lamb_period_2d(n, sigma, rho_in, rho_out, radius)

    def det(s: complex) -> complex:
        return complex(np.linalg.det(_mode_matrix(s, n, radius, sigma, rho_in, mu_in, rho_out, mu_out)))

    nu = max(mu_in / rho_in, mu_out / rho_out)
    s0 = complex(-min(2 * n * (n - 1) * nu / radius**2, 0.5 * w0), w0)
    s1 = s0 * (1 + 1e-3)
    f0, f1 = det(s0), det(s1)
    for _ in range(100):
        if f1 == f0:
            break
        s0, s1 = s1, s1 - f1 * (s1 - s0) / (f1 - f0)
        f0, f1 = f1, det(s1)
        if abs(s1 - s0) < 1e-12 * abs(s1):
            return s1
    raise RuntimeError(f"viscous_drop_mode_2d: no root near i omega_0 = {w0:g} i (last s = {s1})")


def drop_release_2d(times: np.ndarray, n: int, sigma: float, rho_in: float, mu_in: float, rho_out: float,
                    mu_out: float, radius: float, terms: int = 32) -> np.ndarray:
    """eta(t) / eta(0) of mode n of the same 2D drop released from rest with its interface at
    R + eta(0) cos(n theta): the initial-value problem, which holds the non-modal start-up the
    normal mode of ``viscous_drop_mode_2d`` leaves out.  In Laplace space the initial shape adds
    sigma (n^2 - 1) eta(0) / (R^2 s) to the normal-stress row and s eta - eta(0) = u_r; the
    transform is inverted on the fixed Talbot contour of Abate & Whitt (2006, Queueing Syst.
    52, 80) with ``terms`` nodes (the branch cut of q = sqrt(s rho / mu) lies on the negative
    real axis, inside the contour's opening)."""

    def eta_hat(s: complex) -> complex:
        M = _mode_matrix(s, n, radius, sigma, rho_in, mu_in, rho_out, mu_out)
        rhs = np.zeros(4, complex)
        rhs[3] = sigma * (n * n - 1) / radius**2 / s
        c = np.linalg.solve(M, rhs)
        f_in = c[0] * radius**n + c[1] * _bessel_scaled(n, np.sqrt(s * rho_in / mu_in) * radius, "I")
        return (1j * n * f_in / radius + 1.0) / s

    out = []
    for t in np.asarray(times, float):
        if t <= 0:
            out.append(1.0)
            continue
        r = 2 * terms / (5 * t)
        acc = 0.5 * eta_hat(complex(r, 0.0)) * math.exp(r * t)
        for k in range(1, terms):
            th = k * math.pi / terms
            cot = math.cos(th) / math.sin(th)
            sk = r * th * complex(cot, 1.0)
            acc += (np.exp(t * sk) * eta_hat(sk) * complex(1.0, th + (th * cot - 1.0) * cot)).real
        out.append(float((r / terms * acc).real))
    return np.asarray(out)


def fit_damped_cosine(t: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Least-squares fit of y = e^(-g t) (a cos w t + b sin w t) + c0 + c1 t: linear in
    (a, b, c0, c1), a shrinking grid search in (w, g).  Returns w, g, amplitude, rms."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    yd = y - np.polyval(np.polyfit(t, y, 1), t)
    cross = t[:-1][np.sign(yd[:-1]) * np.sign(yd[1:]) < 0]
    if len(cross) >= 2:
        w0 = math.pi * (len(cross) - 1) / (cross[-1] - cross[0])
    else:
        w0 = 2 * math.pi / (t[-1] - t[0])

    def solve(w: float, g: float) -> tuple[float, np.ndarray]:
        e = np.exp(-g * t)
        A = np.column_stack([e * np.cos(w * t), e * np.sin(w * t), np.ones_like(t), t])
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        r = A @ coef - y
        return float(r @ r), coef

    w_lo, w_hi, g_lo, g_hi = 0.5 * w0, 1.5 * w0, 0.0, w0
    best = (math.inf, w0, 0.0)
    for _ in range(8):
        for w in np.linspace(w_lo, w_hi, 25):
            for g in np.linspace(g_lo, g_hi, 25):
                rss, _ = solve(w, g)
                if rss < best[0]:
                    best = (rss, w, g)
        _, w, g = best
        dw, dg = (w_hi - w_lo) / 6, (g_hi - g_lo) / 6
        w_lo, w_hi, g_lo, g_hi = w - dw, w + dw, max(g - dg, -0.5 * w0), g + dg
    rss, coef = solve(best[1], best[2])
    return {"omega": best[1], "gamma": best[2], "amplitude": float(math.hypot(coef[0], coef[1])),
            "rms": math.sqrt(rss / len(t)), "omega_guess": w0}


def drop_anisotropy(core: Any, drop_phase: int = 1, length: float = 1.0) -> float:
    """(Sxx - Syy) / (Sxx + Syy) of the drop particles' second moments about their centroid:
    for R (1 + eps cos 2 theta) it is ~2 eps, and it oscillates at the mode-2 frequency."""
    pos = core.position
    drop = (core.kind == 0) & (core.phase == drop_phase)
    rel = _periodic_offsets(pos[drop], _drop_center(pos, drop, length), length)
    sxx, syy = float(np.sum(rel[:, 0] ** 2)), float(np.sum(rel[:, 1] ** 2))
    return (sxx - syy) / (sxx + syy)


def run_oscillating_droplet(resolution: int = 15, variant: str = "ratio1", threads: int = 0,
                            periods: float | None = None, eps: float | None = None, box: float | None = None,
                            laplace: float | None = None, params: OscillatingDropletParams | None = None) -> dict[str, Any]:
    """A drop R (1 + eps cos 2 theta) released from rest.  The anisotropy of its second moments
    is fitted with a damped cosine e^(-g t) cos(w_d t) (plus a linear drift).

    ``error``: the damped period 2 pi / w_d against the viscous linear theory of the same
    drop (``viscous_drop_mode_2d``: both fluids viscous, unbounded), whose inviscid limit is
    Lamb's.  At La = 1000 viscosity lengthens the period by 13 % over Lamb's (the interfacial
    boundary layer is 0.23 R thick), so Lamb's period alone is not the reference here; the
    old measure, the natural period 2 pi / sqrt(w_d^2 + g^2) against Lamb, is ``error_lamb``.
    ``damping_error``: g against the theory's.  ``decay`` = mean |A| over the last period /
    over the first.  ``periods``, ``eps``, ``box`` (``params.length``, the periodic side) and
    ``laplace`` override ``params``."""
    ratio, form = parse_variant(variant)
    p = (params or OscillatingDropletParams()).replace(periods=periods, eps=eps, length=box, laplace=laplace)
    R, sigma, L, La, eps, n = p.radius, p.sigma, p.length, p.laplace, p.eps, p.mode
    rho_d = p.drop_fluids(ratio)[0]
    mu = p.viscosity(ratio)
    ref = p.reference(variant)
    period, period_visc, gamma_visc = ref["period_lamb"], ref["period_viscous"], ref["damping_rate_viscous"]
    gauge = uses_gauge(variant)
    drop = Polar([0.5 * L, 0.5 * L], R, modes=[(n, eps)])  # R (1 + eps cos n theta)
    scene = _two_phase_scene(resolution, ratio, form, threads, drop, mu=(mu, mu), length=L, length_scale=R,
                             laplace_gauge=gauge, params=p)
    sim = scene.build()
    core = sim.core
    periods = p.periods
    t_end = periods * period
    samples = int(round(periods * p.samples_per_period))
    times = np.linspace(0.0, t_end, samples + 1)
    t0 = time.perf_counter()
    steps = 0
    aniso = []
    dvar = []
    for t in times:
        if t > 0:
            steps += _advance(core, t)
        aniso.append(drop_anisotropy(core, 1, L))
        dvar.append(core.diagnostics()["density_variation"])
    wall_s = time.perf_counter() - t0
    aniso = np.asarray(aniso)
    fit = fit_damped_cosine(times, aniso)
    w_d, g = fit["omega"], fit["gamma"]
    t_nat = 2 * math.pi / math.sqrt(w_d**2 + g**2)
    t_damped = 2 * math.pi / w_d
    spp = p.samples_per_period
    detr = aniso - np.polyval(np.polyfit(times, aniso, 1), times)
    first, last = np.abs(detr[:spp]).mean(), np.abs(detr[-spp:]).mean()
    return {"case": "oscillating-droplet", "variant": _variant_name(ratio, form, gauge), "resolution": resolution,
            "particles": int(core.n_particles), "steps": steps, "wall_s": wall_s,
            "error": abs(t_damped - period_visc) / period_visc, "period_damped": t_damped,
            "period_viscous_theory": period_visc, "damping_rate": g, "damping_rate_theory": gamma_visc,
            "damping_error": abs(g - gamma_visc) / gamma_visc,
            "error_lamb": abs(t_nat - period) / period, "period": t_nat, "period_lamb": period,
            "damping_rate_lamb_vacuum": 4 * mu / rho_d / R**2, "amplitude": fit["amplitude"],
            "initial_anisotropy": float(aniso[0]), "decay": float(last / first), "fit_rms": fit["rms"],
            "density_variation": float(np.max(dvar)), "laplace_number": La, "eps": eps, "box": L, "formulation": form}


# ---------------------------------------------------------------------------------------
# Stability edge: fixed dt at multiples of the capillary limit
# ---------------------------------------------------------------------------------------

#: "thermocapillary": the Lagrangian two-layer channel at Re = Ma = 10
#: (:func:`marangoni.validate_thermal.run_thermocapillary_edge`), at its own automatic step.
STABILITY_VARIANTS = ("ratio1", "ratio1000", "ratio1000/hu_adams", "thermocapillary")


@dataclasses.dataclass(frozen=True)
class StabilityEdgeParams(ViscousDropParams):
    """The static drop run at fixed time steps around the capillary limit."""

    NAME: ClassVar[str] = "stability-edge"
    factors: tuple[float, ...] = param((0.5, 1.0, 2.0, 4.0), "dt_capillary", "fixed time steps", gt=0)
    #: the 0.5 x run covers the same simulated time in twice as many steps
    steps: int = param(1000, "", "steps of the 1 x run", gt=0)
    speed_limit: float = param(0.1, "c_outer", "a run is bounded while max |v| stays below this", gt=0)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        return {"dp": self.sigma / self.radius}


def run_stability_edge(resolution: int = 12, variant: str | None = None, threads: int = 0,
                       factors: tuple[float, ...] | None = None, steps: int | None = None,
                       params: StabilityEdgeParams | None = None) -> list[dict[str, Any]]:
    """The static droplet with a fixed dt = factor x the capillary limit (``dt_override``),
    for each variant (default: ratio 1 paper, ratio 1000 paper and hu_adams).  One row per run:
    ``status`` is ``stable`` (finite, max |v| below 0.1 c_outer), ``unbounded`` (finite but
    faster), or ``unstable`` (the engine stopped with InstabilityError: ``message``).
    ``error`` is None (this check has no reference value); ``laplace_error_unsettled`` is the
    Laplace error of a stable run at its end, before the pressure has settled.  Every run
    covers the same simulated time, ``steps`` x the capillary limit (``factors`` and ``steps``
    override ``params``)."""
    p = (params or StabilityEdgeParams()).replace(factors=factors, steps=steps)
    factors, steps = p.factors, p.steps
    variants = [variant] if variant else list(STABILITY_VARIANTS)
    R, sigma, L = p.radius, p.sigma, p.length
    rows = []
    for v in variants:
        if v == "thermocapillary":  # the Lagrangian two-layer channel at Re = Ma = 10
            from .validate_thermal import run_thermocapillary_edge

            rows.append(run_thermocapillary_edge(threads=threads))
            continue
        ratio, form = parse_variant(v)
        probe = _two_phase_scene(resolution, ratio, form, threads, Disk([0.5 * L, 0.5 * L], R), params=p).build()
        limits = probe.dt_limits()
        dt_cap = limits["capillary"]
        c_out = probe.config["fluids"][0]["sound_speed"]
        for f in factors:
            scene = _two_phase_scene(resolution, ratio, form, threads, Disk([0.5 * L, 0.5 * L], R), dt=f * dt_cap,
                                     dt_override=True, params=p)
            core = scene.build().core
            t0 = time.perf_counter()
            status, message, err, vmax = "stable", "", None, math.nan
            try:
                core.step(int(round(steps / f)))
                d = core.diagnostics()
                vmax = d["max_speed"]
                finite = all(np.all(np.isfinite(getattr(core, k))) for k in ("position", "velocity", "pressure", "density"))
                if not finite:
                    status, message = "unstable", "non-finite state without an InstabilityError (engine bug)"
                elif vmax > p.speed_limit * c_out:
                    status = "unbounded"
                else:
                    dp_ref = p.reference(v)["dp"]
                    err = abs(laplace_jump(core, 1, R, L) - dp_ref) / dp_ref
            except InstabilityError as exc:
                status, message = "unstable", str(exc)
            rows.append({"case": "stability-edge", "variant": _variant_name(ratio, form), "resolution": resolution,
                         "particles": int(core.n_particles), "steps": int(core.step_count),
                         "wall_s": time.perf_counter() - t0, "error": None, "laplace_error_unsettled": err,
                         "dt_factor": f, "dt": f * dt_cap,
                         "dt_capillary": dt_cap, "dt_acoustic": limits["acoustic"], "dt_viscous": limits["viscous"],
                         "status": status, "message": message, "max_speed": vmax, "time": float(core.time)})
    return rows


VALIDATIONS: dict[str, tuple[Callable[..., Any], tuple[int, ...], str]] = {
    "hydrostatic": (run_hydrostatic, (20, 30, 40), "water column at rest in a walled tank: p = rho g depth"),
    "poiseuille": (run_poiseuille, (15, 30, 45), "body-force-driven channel flow from rest vs the series solution"),
    "static-droplet": (run_static_droplet, (10, 15, 20), "2D drop at rest: Laplace dp = sigma/R, spurious currents"),
    "square-droplet": (run_square_droplet, (10, 15, 20), "square drop relaxing to a circle: shape, dp = sigma/R_eq, KE decay"),
    "oscillating-droplet": (run_oscillating_droplet, (10, 15, 20), "mode-2 drop oscillation: period vs the viscous linear theory (Lamb when inviscid)"),
    "stability-edge": (run_stability_edge, (12,), "static drop at dt = 0.5..4 x the capillary limit: bounded or InstabilityError"),
    "channel-inflow": (run_channel_inflow, (10, 15, 20), "channel fed by an inlet, drained by an outlet: Poiseuille downstream, mass balance"),
    "outlet-reflection": (run_outlet_reflection, (4, 8), "sound pulse leaving through the outlet: reflection coefficient"),
}
#: Variants run by ``marangoni validate NAME`` without ``--variant``.
DEFAULT_VARIANTS: dict[str, tuple[str | None, ...]] = {
    "hydrostatic": ("fixed",),
    "poiseuille": ("fixed",),
    "static-droplet": ("ratio1", "ratio1/hu_adams", "ratio1000", "ratio1000/hu_adams", "ratio1/gauge"),
    "square-droplet": ("ratio1", "ratio1/hu_adams", "ratio1/hu_adams/gauge"),
    "oscillating-droplet": ("ratio1", "ratio1/hu_adams"),
    "stability-edge": (None,),
    "channel-inflow": ("parabolic", "uniform"),
    "outlet-reflection": OUTLET_MODES,
}

#: name -> the parameter dataclass of the validation (``marangoni validate NAME --show``).
PARAMETERS: dict[str, type[ValidationParams]] = {
    c.NAME: c for c in (HydrostaticParams, PoiseuilleParams, StaticDropletParams, SquareDropletParams,
                        OscillatingDropletParams, StabilityEdgeParams, ChannelParams, PulseParams)}

from .validate_thermal import THERMAL_DEFAULT_VARIANTS, THERMAL_PARAMETERS, THERMAL_VALIDATIONS  # noqa: E402

from .validate_wetting import WETTING_DEFAULT_VARIANTS, WETTING_PARAMETERS, WETTING_VALIDATIONS  # noqa: E402

VALIDATIONS.update(THERMAL_VALIDATIONS)
VALIDATIONS.update(WETTING_VALIDATIONS)
DEFAULT_VARIANTS.update(THERMAL_DEFAULT_VARIANTS)
DEFAULT_VARIANTS.update(WETTING_DEFAULT_VARIANTS)
PARAMETERS.update(THERMAL_PARAMETERS)
PARAMETERS.update(WETTING_PARAMETERS)


def _format_reference(ref: dict[str, Any]) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k}: {fmt(x)}" for k, x in v.items()) + "}"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        return format(v, ".6g") if isinstance(v, float) else str(v)

    return " ".join(f"{k}={fmt(v)}" for k, v in ref.items())


def show(name: str, params: ValidationParams, variants: list[str | None]) -> str:
    """The text of ``marangoni validate NAME --show``: the parameters (with their defaults,
    units and ranges) and the reference at them for each variant."""
    lines = [f"{name}: {VALIDATIONS[name][2]}", f"parameters ({type(params).__name__}):", params.describe(), "reference:"]
    for v in variants:
        lines.append(f"  {v or '-':<20} {_format_reference(params.reference(v))}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """CLI entry: ``marangoni validate [NAME ...] [--json] [--resolutions N ...] [--variant V]
    [--set KEY=VALUE ...] [--show]``."""
    ap = argparse.ArgumentParser(prog="marangoni validate", description="Run validations against analytical references.")
    ap.add_argument("names", nargs="*", help=f"validations to run (default: all): {', '.join(VALIDATIONS)}")
    ap.add_argument("--json", action="store_true", help="print a JSON list of rows")
    ap.add_argument("--resolutions", type=int, nargs="+", help="particles across the characteristic length")
    ap.add_argument("--variant", default=None,
                    help="scheme variant: fixed, grad_h, wendland (single phase); ratio1, ratio1000, "
                         "ratio1000/hu_adams, optionally /gauge (surface tension); parabolic, uniform, optionally /held "
                         "(channel-inflow); characteristic, held (outlet-reflection); k1, k0.2, unequal, "
                         "optionally /eulerian or /shifting (pendse-esmaeeli); box6, box10, optionally /gauge "
                         "(drop-migration); box8, box12, optionally /gauge (ma-bothe); default: each validation's own list")
    ap.add_argument("--set", dest="settings", metavar="KEY=VALUE", action="append", nargs="+", default=[],
                    help="run one validation at other physical parameters (see --show); repeatable")
    ap.add_argument("--show", action="store_true",
                    help="print one validation's parameters (defaults, units, ranges) and its reference, and exit")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--plot", metavar="PNG", help="also write a chart of the rows' error against wall time")
    args = ap.parse_args(argv)
    names = args.names or list(VALIDATIONS)
    for n in names:
        if n not in VALIDATIONS:
            ap.error(f"unknown validation {n!r}; known: {', '.join(VALIDATIONS)}")
    settings = [item for group in args.settings for item in group]
    if (settings or args.show) and len(names) != 1:
        ap.error("--set and --show take exactly one validation NAME")
    params: dict[str, ValidationParams] = {}
    try:  # bad parameters: a message naming the parameter, exit 2
        for n in names:
            params[n] = PARAMETERS[n].from_settings(settings)
        if args.show:
            n = names[0]
            print(show(n, params[n], [args.variant] if args.variant else list(DEFAULT_VARIANTS.get(n, ("fixed",)))))
            return 0
    except ValueError as exc:
        print(f"marangoni validate: {exc}", file=sys.stderr)
        return 2
    rows = []
    bad_input = False
    for n in names:
        fn, default_res, _ = VALIDATIONS[n]
        changed = params[n].non_default()
        variants = [args.variant] if args.variant else list(DEFAULT_VARIANTS.get(n, ("fixed",)))
        for variant in variants:
            reference = None
            if changed:  # what the reference gives at these parameters
                try:
                    reference = params[n].reference(variant)
                except ValueError as exc:
                    print(f"marangoni validate: {exc}", file=sys.stderr)
                    return 2
                if not args.json:
                    print(f"{n} {variant or ''} at {_format_reference(changed)}: reference {_format_reference(reference)}",
                          flush=True)
            for res in args.resolutions or default_res:
                kw: dict[str, Any] = {"resolution": res, "threads": args.threads}
                if variant is not None:
                    kw["variant"] = variant
                if changed:
                    kw["params"] = params[n]
                t0 = time.perf_counter()
                try:
                    out = fn(**kw)
                except (InstabilityError, ValueError) as exc:  # a failed run is a row, not a crash
                    if isinstance(exc, ValueError):  # bad input (a resolution too coarse for the case): exit 2
                        print(f"marangoni validate: {exc}", file=sys.stderr)
                        bad_input = True
                    out = {"case": n, "variant": variant or "", "resolution": res, "particles": None, "steps": None,
                           "wall_s": time.perf_counter() - t0, "error": None,
                           "failed": f"{type(exc).__name__}: {exc}"}
                for row in out if isinstance(out, list) else [out]:
                    if changed:
                        row.update(parameters=changed, reference=reference)
                    rows.append(row)
                    if not args.json:
                        err = row.get("error")
                        extra = f" {row['status']} dt={row['dt_factor']}x" if "status" in row else ""
                        extra += f" FAILED: {row['failed']}" if "failed" in row else ""
                        print(f"{row['case']:<20} {row['variant']:<19} res={row['resolution']:<4} N={row['particles']!s:<7} "
                              f"steps={row['steps']!s:<7} wall={row['wall_s']:7.2f}s "
                              f"error={'-' if err is None else format(err, '.3e')}{extra}", flush=True)
    if args.json:
        json.dump(rows, sys.stdout, indent=1, default=float)
        print()
    if args.plot:
        from .post.accuracy import save_accuracy_cost

        try:
            save_accuracy_cost(rows, args.plot)
        except (ValueError, OSError) as exc:
            print(f"marangoni validate: --plot {args.plot}: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {args.plot}", file=sys.stderr)
    return 2 if bad_input else 0


if __name__ == "__main__":
    raise SystemExit(main())
