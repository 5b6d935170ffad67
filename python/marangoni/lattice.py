"""The particle lattice: cells per axis, wall and buffer layers, the sites of every region,
wall and buffer, and the initial density of a hydrostatic or pressurised start.

Scene assembly.  The lattice is cell-centred and square: along every axis
``x = domain_min + (i + 0.5) dx``.  Regions are laid down in order, a later one overwriting
earlier ones on the sites it covers.  Walls are ``wall_layers`` layers of dummy particles on
the same lattice, *outside* the fluid box ``[domain_min, domain_max]``; corners between two
walled sides are filled and corner particles take the velocity of the wall added last.  The
only physics here is the inverse of the Tait equation of state for an initial pressure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import guards
from .boundaries import KIND_INLET, KIND_OUTLET, buffers, inlet_velocity
from .checks import err, vector
from .materials import Fluid
from .shapes import side_axes

__all__ = ["Lattice", "build", "fluid_box", "cells_per_axis", "layers", "core_domain", "hydrostatic_pressure", "eos_density",
           "MAX_PARTICLES", "PERIODIC_MIN_SUPPORTS"]

#: A periodic axis must be at least this many kernel supports long (the cell list's need).
PERIODIC_MIN_SUPPORTS = 3
#: Refuse scenes larger than this: almost always a unit mistake in dx or the domain.
MAX_PARTICLES = guards.MAX_PARTICLES  # one cap; guards.py says why 2e7


@dataclass
class Lattice:
    """Particle arrays produced from a scene, plus what the config needs."""

    position: np.ndarray
    velocity: np.ndarray
    phase: np.ndarray
    kind: np.ndarray
    temperature: np.ndarray | None
    wall_side: np.ndarray  # index into scene.walls for wall particles, -1 for fluid
    n_cells: np.ndarray  # fluid cells per axis
    fluid_index: np.ndarray  # (n_fluid, D) integer lattice index of each fluid particle
    pressure: np.ndarray  # initial region pressure above the background [Pa] (0 outside such regions)


def fluid_box(dim: int, domain_min: Any, domain_max: Any, periodic: Any) -> tuple[np.ndarray, np.ndarray, tuple[bool, ...]]:
    """The checked corners and per-axis periodicity of the fluid box (``Scene(...)``)."""
    if domain_min is None or domain_max is None:
        raise err("domain_min/domain_max", (domain_min, domain_max), f"two lists of {dim} numbers")
    lo = vector("domain_min", domain_min, dim)
    hi = vector("domain_max", domain_max, dim)
    for k in range(dim):
        if hi[k] <= lo[k]:
            raise err(f"domain_max[{k}]", float(hi[k]), f"> domain_min[{k}] = {lo[k]!r}")
    if periodic is None:
        periodic = [False] * dim
    if len(periodic) != dim or not all(isinstance(p, (bool, np.bool_)) for p in periodic):
        raise err("periodic", periodic, f"a list of {dim} booleans")
    return lo, hi, tuple(bool(p) for p in periodic)


def cells_per_axis(scene: Any) -> np.ndarray:
    """Number of lattice cells across the fluid box along each axis.

    Periodic and walled axes need a whole number of cells (the lattice must tile the
    period and meet the wall); free axes are truncated.
    """
    guards.check_lattice(scene)
    sides = side_axes(scene.dim)
    walled = {sides[w.side][0] for w in scene.walls} | {b[2] for b in buffers(scene)}
    n = np.zeros(scene.dim, dtype=np.int64)
    for a in range(scene.dim):
        length = float(scene.domain_max[a] - scene.domain_min[a])
        ratio = length / scene.dx
        nearest = round(ratio)
        if abs(ratio - nearest) <= 1e-6 * max(1.0, ratio):
            n[a] = nearest
        elif scene.periodic[a] or a in walled:
            why = "periodic" if scene.periodic[a] else "walled"
            raise err(
                "dx",
                scene.dx,
                f"a divisor of the domain length along {why} axis {a} "
                f"({length:.6g} m = {ratio:.4f} dx); choose dx = {length / max(nearest, 1):.6g}",
            )
        else:
            n[a] = math.floor(ratio)
        if n[a] < 1:
            raise err("dx", scene.dx, f"smaller than the domain length along axis {a} ({length:.6g} m)")
        if scene.periodic[a] and length < PERIODIC_MIN_SUPPORTS * scene.support * (1 - 1e-12):
            raise err(
                f"domain length along periodic axis {a}",
                length,
                f">= {PERIODIC_MIN_SUPPORTS} kernel supports = {PERIODIC_MIN_SUPPORTS * scene.support:.6g} m "
                f"({PERIODIC_MIN_SUPPORTS * scene.support / scene.dx:.2f} dx)",
            )
    return n


def layers(scene: Any) -> tuple[np.ndarray, np.ndarray]:
    """Wall layers below/above the fluid box per axis."""
    lo = np.zeros(scene.dim, dtype=np.int64)
    hi = np.zeros(scene.dim, dtype=np.int64)
    sides = side_axes(scene.dim)
    for w in scene.walls:
        axis, end = sides[w.side]
        (hi if end else lo)[axis] = scene.wall_layers
    for _, _, axis, end, layers in buffers(scene):
        (hi if end else lo)[axis] = layers
    return lo, hi


def core_domain(scene: Any) -> tuple[np.ndarray, np.ndarray]:
    """The box the engine's cell list covers: the fluid box plus wall layers on walled
    sides, buffer layers plus that margin on inlet and outlet sides, and a margin of two
    support lengths on free (non-periodic, unwalled) sides."""
    lo_layers, hi_layers = layers(scene)
    cells_per_axis(scene)  # validates dx against periodic and walled axes
    margin = 2.0 * scene.support
    out_min, out_max = scene.domain_min.copy(), scene.domain_max.copy()
    buffered = {(axis, end) for _, _, axis, end, _ in buffers(scene)}
    for a in range(scene.dim):
        if scene.periodic[a]:
            continue
        out_min[a] -= lo_layers[a] * scene.dx + (margin if (a, 0) in buffered else 0.0) if lo_layers[a] else margin
        out_max[a] += hi_layers[a] * scene.dx + (margin if (a, 1) in buffered else 0.0) if hi_layers[a] else margin
    return out_min, out_max


def _fluid_index(scene: Any, name: str) -> int:
    return [f.name for f in scene.fluids].index(name)


def build(scene: Any, default_pressure: dict[int, float] | None = None) -> Lattice:
    """The particle lattice of ``scene``: fluid sites by region (later regions overwrite),
    buffer and wall sites outside the fluid box, and the initial fields of each.
    ``default_pressure``: region index -> initial pressure of a region without one (the
    scene's Laplace starts, :func:`marangoni.scales.laplace_start_pressures`)."""
    if not scene.fluids:
        raise err("fluids", [], "at least one fluid (use scene.add_fluid)")
    if not scene.regions:
        raise err("regions", [], "at least one region (use scene.add_region)")
    n = cells_per_axis(scene)
    lo_l, hi_l = layers(scene)
    total = int(np.prod(n + lo_l + hi_l))
    if total > guards.MAX_PARTICLES:
        raise err(
            "dx",
            scene.dx,
            f"large enough for at most {guards.MAX_PARTICLES:,} particles; this scene needs {total:,} "
            "(check the units: SI, metres)",
        )
    axes = [np.arange(-lo_l[a], n[a] + hi_l[a]) for a in range(scene.dim)]
    idx = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, scene.dim)
    pos = scene.domain_min + (idx + 0.5) * scene.dx
    in_fluid = np.all((idx >= 0) & (idx < n), axis=1)

    # Fluid sites: regions in order, later ones overwrite.
    fidx = idx[in_fluid]
    fpos = pos[in_fluid]
    phase = np.full(len(fpos), -1, dtype=np.int64)
    vel = np.zeros_like(fpos)
    temp = np.full(len(fpos), np.nan)
    pres = np.zeros(len(fpos))
    any_temp = False
    tol = 1e-9 * scene.dx
    for k, region in enumerate(scene.regions):
        mask = region.shape.contains(fpos, tol)
        if not np.any(mask):
            raise err(f"region[{k}].shape", region.shape, f"large enough to hold a lattice site (dx = {scene.dx:.6g})")
        phase[mask] = _fluid_index(scene, region.fluid)
        vel[mask] = 0.0
        if region.velocity is not None:
            v = region.velocity(fpos[mask].copy()) if callable(region.velocity) else region.velocity
            v = np.broadcast_to(np.asarray(v, dtype=float), (int(mask.sum()), scene.dim))
            if not np.all(np.isfinite(v)):
                raise err(f"region[{k}].velocity", "f(positions)", "finite values")
            vel[mask] = v
        temp[mask] = np.nan
        if region.temperature is not None:
            any_temp = True
            t = region.temperature(fpos[mask].copy()) if callable(region.temperature) else region.temperature
            t = np.broadcast_to(np.asarray(t, dtype=float), (int(mask.sum()),))
            if not np.all(np.isfinite(t) & (t > 0)):
                raise err(f"region[{k}].temperature", "f(positions)", "finite values > 0 K")
            temp[mask] = t
        pres[mask] = 0.0
        given = region.pressure if region.pressure is not None else (default_pressure or {}).get(k)
        if given is not None:
            q = given(fpos[mask].copy()) if callable(given) else given
            q = np.broadcast_to(np.asarray(q, dtype=float), (int(mask.sum()),))
            if not np.all(np.isfinite(q)):
                raise err(f"region[{k}].pressure", "f(positions)", "finite values [Pa]")
            pres[mask] = q
    keep = phase >= 0
    if not np.any(keep):
        raise err("regions", scene.regions, "covering at least one lattice site with fluid")
    if any_temp and np.any(np.isnan(temp[keep])):
        raise err("temperature", "partly given", "given for every region, or for none")

    # Buffer sites: outside the fluid box along the buffer's axis only.
    buf_kind = np.zeros(len(idx), dtype=np.uint8)
    for kind, _, axis, end, _ in buffers(scene):
        others = np.all([(idx[:, k] >= 0) & (idx[:, k] < n[k]) for k in range(scene.dim) if k != axis], axis=0)
        beyond = idx[:, axis] >= n[axis] if end else idx[:, axis] < 0
        buf_kind[others & beyond] = KIND_INLET if kind == "inlet" else KIND_OUTLET
    # Wall sites: outside the fluid box, inside the walled expansion.
    wall_mask = ~in_fluid & (buf_kind == 0)
    widx = idx[wall_mask]
    wpos = pos[wall_mask]
    wside = np.full(len(wpos), -1, dtype=np.int64)
    wvel = np.zeros_like(wpos)
    sides = side_axes(scene.dim)
    for k, w in enumerate(scene.walls):
        axis, end = sides[w.side]
        on = widx[:, axis] >= n[axis] if end else widx[:, axis] < 0
        wside[on] = k
        wvel[on] = 0.0 if w.velocity is None else w.velocity
    assert np.all(wside >= 0), "every site outside the fluid box belongs to a wall or a buffer"

    # A wall particle uses the EOS of the fluid at the nearest fluid site.
    grid = np.full(tuple(n), -1, dtype=np.int64)
    grid[tuple(fidx[keep].T)] = phase[keep]
    near = np.clip(widx, 0, n - 1)
    wphase = grid[tuple(near.T)] if len(widx) else np.zeros(0, dtype=np.int64)
    if np.any(wphase < 0):
        common = int(np.bincount(phase[keep]).argmax())
        wphase = np.where(wphase < 0, common, wphase)

    # Buffer particles: the inlet's fluid, velocity profile and temperature; the outlet
    # continues the nearest fluid site (phase, velocity, temperature).
    bsel = buf_kind > 0
    bidx, bpos, bkind = idx[bsel], pos[bsel], buf_kind[bsel]
    vgrid = np.zeros(tuple(n) + (scene.dim,))
    vgrid[tuple(fidx[keep].T)] = vel[keep]
    bnear = tuple(np.clip(bidx, 0, n - 1).T)
    bphase = grid[bnear] if len(bidx) else np.zeros(0, dtype=np.int64)
    bphase = np.where(bphase < 0, int(np.bincount(phase[keep]).argmax()), bphase)
    bvel = vgrid[bnear] if len(bidx) else np.zeros((0, scene.dim))
    is_in = bkind == KIND_INLET
    if np.any(is_in):
        bphase[is_in] = _fluid_index(scene, scene.inlet.fluid)
        bvel[is_in] = inlet_velocity(scene, bpos[is_in])

    position = np.concatenate([fpos[keep], bpos, wpos])
    velocity = np.concatenate([vel[keep], bvel, wvel])
    phases = np.concatenate([phase[keep], bphase, wphase]).astype(np.uint32)
    kind = np.concatenate([np.zeros(int(keep.sum()), np.uint8), bkind, np.ones(len(wpos), np.uint8)])
    wall_side = np.concatenate([np.full(int(keep.sum()) + len(bpos), -1, np.int64), wside])
    temperature = None
    if any_temp:
        # walls: temperature of the nearest fluid site (fixed-temperature walls come later)
        tgrid = np.full(tuple(n), np.nan)
        tgrid[tuple(fidx[keep].T)] = temp[keep]
        wt = tgrid[tuple(near.T)] if len(widx) else np.zeros(0)
        wt = np.where(np.isnan(wt), float(np.nanmean(temp[keep])), wt)
        bt = tgrid[bnear] if len(bidx) else np.zeros(0)
        bt = np.where(np.isnan(bt), float(np.nanmean(temp[keep])), bt)
        if np.any(is_in):
            if scene.inlet.temperature is None:
                raise err("inlet.temperature", None, "given (K) when the regions have a temperature")
            bt[is_in] = scene.inlet.temperature
        temperature = np.concatenate([temp[keep], bt, wt])
    pressure = np.concatenate([pres[keep], np.zeros(len(bpos) + len(wpos))])
    return Lattice(position, velocity, phases, kind, temperature, wall_side, n, fidx[keep], pressure)


def hydrostatic_pressure(scene: Any, lat: Lattice, fluids: list[Fluid]) -> np.ndarray:
    """Hydrostatic pressure of the columns above each particle."""
    gmag = float(np.linalg.norm(scene.gravity))
    if gmag == 0.0:
        raise err("hydrostatic", True, "used with non-zero gravity")
    axes = np.flatnonzero(scene.gravity)
    if len(axes) != 1:
        raise err("gravity", list(scene.gravity), "along one axis when hydrostatic = True")
    a = int(axes[0])
    if scene.periodic[a]:
        raise err("hydrostatic", True, f"used with gravity along a non-periodic axis (axis {a} is periodic)")
    rho0 = np.array([f.density for f in fluids])
    n = lat.n_cells
    is_fluid = lat.kind == 0
    grid = np.zeros(tuple(n))
    grid[tuple(lat.fluid_index.T)] = rho0[lat.phase[is_fluid]]
    down_is_low = scene.gravity[a] < 0  # pressure grows towards low indices
    g = np.flip(grid, axis=a) if down_is_low else grid
    p = gmag * scene.dx * (np.cumsum(g, axis=a) - 0.5 * g)
    p = np.flip(p, axis=a) if down_is_low else p
    pressure = np.empty(len(lat.position))
    pressure[is_fluid] = p[tuple(lat.fluid_index.T)]
    # walls: continue the column below/above the nearest fluid site with the wall's fluid
    walls = ~is_fluid
    if np.any(walls):
        widx = np.rint((lat.position[walls] - scene.domain_min) / scene.dx - 0.5).astype(np.int64)
        near = np.clip(widx, 0, n - 1)
        x_near = scene.domain_min + (near + 0.5) * scene.dx
        p_near = p[tuple(near.T)]
        pressure[walls] = p_near + rho0[lat.phase[walls]] * ((lat.position[walls] - x_near) @ scene.gravity)
    return pressure



def eos_density(lat: Lattice, fluids: list[Fluid], pressure: np.ndarray) -> np.ndarray:
    """Density from the inverse Tait EOS for a pressure above the background."""
    rho = np.empty(len(lat.position))
    for k, f in enumerate(fluids):
        sel = lat.phase == k
        b = f.density * f.sound_speed**2 / f.gamma
        ratio = np.maximum(1.0 + pressure[sel] / b, 0.1)
        rho[sel] = f.density * ratio ** (1.0 / f.gamma)
    return rho
