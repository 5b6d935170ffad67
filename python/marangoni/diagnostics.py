"""Droplet diagnostics from the phase field: identification, tracking, events and wetting.

numpy only.  Definitions (docs/diagnostics.md):

Droplet
    A connected component of the *fluid* particles (``kind == 0``) of one phase, two
    particles being connected when closer than the linking length ``link`` (default
    1.5 dx: the lattice's axis and diagonal neighbours, 1 dx and 1.41 dx, but not the
    second neighbours at 2 dx).  Periodic axes use the minimum image.  Components of fewer
    than ``min_particles`` particles are ignored (stray particles, not droplets).
Properties
    centroid: mass-weighted, periodic-safe (min-image displacements from one member, so a
    droplet must be smaller than half a period); velocity: mass-weighted mean; area (2D) or
    volume (3D) = sum m / rho; radius: equivalent radius (A / pi)^(1/2) or (3 V / (4 pi))^(1/3).
Tracking
    Particle indices are stable in the engine (fields are always in the original order), so
    droplets of consecutive frames are matched by shared particles.  A droplet keeps its id
    while it maps one-to-one; any merge or split ends the old ids and gives the results new
    ids, with an event naming both.
Events
    ``coalescence`` (several ids -> one), ``breakup`` (one -> several), ``merge_split``
    (both at once), ``contact`` (two separate droplets first within the contact distance,
    default 2h, of each other: their kernels overlap through the outer fluid), ``wall_contact``
    (a droplet particle first within ``link`` of a wall particle), ``appear`` and ``vanish``.
    Each event has ``time`` (the frame it was seen in) and ``time_before`` (the previous
    frame): the event happened in ``(time_before, time]``.
Wetting
    :func:`fit_cap` fits a circle (sphere in 3D) to boundary points: the algebraic Kasa fit,
    refined by Gauss-Newton on the geometric distances.  With ``y_c`` the centre's signed
    height above the wall surface and ``R`` its radius, the apparent contact angle measured
    through the liquid is ``theta = arccos(-y_c / R)``.  :func:`contact_angle` picks a
    droplet touching a flat wall, takes its boundary points (midpoints of the droplet /
    outer-fluid particle pairs closer than ``link``) higher than
    ``exclude`` (default 2h) above the wall, fits them, and adds the contact-line points.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .checks import err as _err, positive as _positive  # the project's one error format
from .shapes import equivalent_radius

__all__ = [
    "FlatWall",
    "CapFit",
    "Droplet",
    "Event",
    "FrameDroplets",
    "DropletTracker",
    "neighbour_pairs",
    "connected_components",
    "find_droplets",
    "fit_cap",
    "contact_angle",
    "wall_from_side",
    "droplet_row",
    "interface_gap",
    "arrangement_isotropy",
    "EVENT_KINDS",
    "LINK_FACTOR",
    "H_FACTOR",
]

#: Default linking length in units of dx.
LINK_FACTOR = 1.5
#: h / dx assumed for the defaults (the scene's default h_factor); contact distance and the
#: wall exclusion band are 2h.
H_FACTOR = 1.3
#: Reach of :func:`interface_gap` in dx: gaps up to about this wide are measured.
GAP_REACH = 3.0
#: Default smallest particle count of a droplet.
MIN_PARTICLES = 5
EVENT_KINDS = ("appear", "vanish", "coalescence", "breakup", "merge_split", "contact", "wall_contact")


def _points(name: str, a: Any, dim: int | None = None) -> np.ndarray:
    p = np.asarray(a, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3) or (dim is not None and p.shape[1] != dim):
        want = f"({dim})" if dim else "2 or 3"
        raise _err(f"{name}.shape", p.shape, f"(N, D) with D = {want}")
    if not np.all(np.isfinite(p)):
        raise _err(name, "non-finite values", "finite")
    return p


def _per_particle(name: str, a: Any, n: int) -> np.ndarray:
    arr = np.asarray(a)
    if arr.shape[:1] != (n,):
        raise _err(f"{name}.shape", arr.shape, f"({n}, ...) like position")
    return arr


# --------------------------------------------------------------------------------------
# Periodic box
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Box:
    """Periodic axes and their periods (non-periodic axes ignore min/max)."""

    periodic: np.ndarray  # (D,) bool
    lo: np.ndarray
    length: np.ndarray

    @staticmethod
    def make(dim: int, periodic: Sequence[bool] | None, box_min: Any, box_max: Any) -> "_Box":
        per = np.zeros(dim, bool) if periodic is None else np.asarray(periodic, bool)
        if per.shape != (dim,):
            raise _err("periodic", periodic, f"a list of {dim} booleans")
        lo = np.zeros(dim)
        length = np.ones(dim)
        if per.any():
            if box_min is None or box_max is None:
                raise _err("box_min/box_max", (box_min, box_max), "the domain corners when an axis is periodic")
            lo = np.asarray(box_min, float).reshape(dim)
            hi = np.asarray(box_max, float).reshape(dim)
            length = np.where(per, hi - lo, 1.0)
            if np.any(length <= 0):
                raise _err("box_max - box_min", (hi - lo).tolist(), "> 0 on periodic axes")
        return _Box(per, lo, length)

    def wrap_delta(self, d: np.ndarray) -> np.ndarray:
        if self.periodic.any():
            d = d.copy()
            ax = self.periodic
            d[..., ax] -= self.length[ax] * np.round(d[..., ax] / self.length[ax])
        return d

    def wrap(self, p: np.ndarray) -> np.ndarray:
        if self.periodic.any():
            p = p.copy()
            ax = self.periodic
            p[..., ax] = self.lo[ax] + np.mod(p[..., ax] - self.lo[ax], self.length[ax])
        return p


# --------------------------------------------------------------------------------------
# Neighbour pairs (cell grid) and connected components (union-find)
# --------------------------------------------------------------------------------------


def _pairs(points: np.ndarray, radius: float, box: _Box) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n, dim = points.shape
    empty = (np.empty(0, np.int64), np.empty(0, np.int64), np.empty((0, dim)))
    if n < 2:
        return empty
    p = box.wrap(points)
    lo = np.where(box.periodic, box.lo, p.min(axis=0))
    span = np.where(box.periodic, box.length, p.max(axis=0) - lo)
    # cells at least `radius` wide, so neighbours lie in the 3^D block around a cell
    ncell = np.maximum(np.floor(span / radius).astype(np.int64), 1)
    size = np.where(box.periodic, box.length / ncell, radius)
    cell = np.floor((p - lo) / size).astype(np.int64)
    cell = np.clip(cell, 0, np.where(box.periodic, ncell - 1, np.iinfo(np.int64).max // 4))
    ncell = np.where(box.periodic, ncell, cell.max(axis=0) + 1)
    stride = np.cumprod(np.concatenate(([1], ncell[:-1])))
    key = cell @ stride
    order = np.argsort(key, kind="stable")
    skey = key[order]
    # offsets per axis; a periodic axis with 1 or 2 cells would visit a cell twice
    offs = []
    for a in range(dim):
        if box.periodic[a] and ncell[a] < 3:
            offs.append(range(ncell[a]))
        else:
            offs.append((-1, 0, 1))
    out_i, out_j, out_d = [], [], []
    r2 = radius * radius
    for off in itertools.product(*offs):
        c = cell + np.asarray(off, np.int64)
        ok = np.ones(n, bool)
        for a in range(dim):
            if box.periodic[a]:
                c[:, a] = np.mod(c[:, a], ncell[a])
            else:
                ok &= (c[:, a] >= 0) & (c[:, a] < ncell[a])
        src = np.nonzero(ok)[0]
        k = c[src] @ stride
        start = np.searchsorted(skey, k, "left")
        stop = np.searchsorted(skey, k, "right")
        cnt = stop - start
        total = int(cnt.sum())
        if total == 0:
            continue
        ii = np.repeat(src, cnt)
        first = np.repeat(start - np.concatenate(([0], np.cumsum(cnt)[:-1])), cnt)
        jj = order[first + np.arange(total)]
        keep = ii < jj
        ii, jj = ii[keep], jj[keep]
        d = box.wrap_delta(p[jj] - p[ii])
        close = np.einsum("ij,ij->i", d, d) < r2
        out_i.append(ii[close])
        out_j.append(jj[close])
        out_d.append(d[close])
    if not out_i:
        return empty
    return np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_d)


def neighbour_pairs(points: Any, radius: float, *, periodic: Sequence[bool] | None = None,
                    box_min: Any = None, box_max: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pairs ``i < j`` closer than ``radius``: ``(i, j, delta)`` with ``delta = p_j - p_i``
    (minimum image on periodic axes).  Cell grid: O(N) for a bounded number per cell."""
    p = _points("points", points)
    box = _Box.make(p.shape[1], periodic, box_min, box_max)
    return _pairs(p, _positive("radius", radius), box)


def connected_components(n: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Component labels ``0..k-1`` of ``n`` nodes joined by the edges ``(i, j)``, numbered by
    their smallest node (union-find by vectorised hooking of roots and path halving)."""
    parent = np.arange(n)
    i = np.asarray(i, np.int64)
    j = np.asarray(j, np.int64)
    while i.size:
        pi, pj = parent[i], parent[j]
        differ = pi != pj
        if not differ.any():
            break
        i, j, pi, pj = i[differ], j[differ], pi[differ], pj[differ]
        # hook the larger root onto the smaller: parent[x] <= x always, so no cycles
        np.minimum.at(parent, np.maximum(pi, pj), np.minimum(pi, pj))
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand
    return np.unique(parent, return_inverse=True)[1].reshape(n)


# --------------------------------------------------------------------------------------
# Droplets
# --------------------------------------------------------------------------------------


@dataclass
class Droplet:
    """One droplet in one frame.  ``id`` is the tracker's id (-1 from :func:`find_droplets`)."""

    id: int
    phase: int
    indices: np.ndarray  # particle indices (sorted)
    centroid: np.ndarray
    velocity: np.ndarray
    area: float  # area in 2D, volume in 3D [m^D]
    radius: float  # equivalent radius
    count: int
    wall_contact: bool = False
    cap: "CapFit | None" = None


def _prepare(position: Any, phase: Any, kind: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = _points("position", position)
    n = len(p)
    ph = _per_particle("phase", phase, n).astype(np.int64).reshape(n)
    kd = _per_particle("kind", kind, n).astype(np.int64).reshape(n)
    return p, ph, kd


def _phase_set(name: str, phases: Any) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(phases))
    if arr.size == 0 or arr.dtype.kind not in "iu" or np.any(arr < 0):
        raise _err(name, phases, "a phase index >= 0 or a list of them")
    return arr.astype(np.int64)


class _Labelled:
    """Shared work of one frame: neighbour pairs within ``link`` among all particles,
    droplet labels of the tracked phases, and which pairs cross to other fluid or wall."""

    def __init__(self, p: np.ndarray, ph: np.ndarray, kd: np.ndarray, phases: np.ndarray, link: float,
                 box: _Box, min_particles: int) -> None:
        n = len(p)
        self.p, self.ph, self.kd, self.box = p, ph, kd, box
        i, j, d = _pairs(p, link, box)
        self.i, self.j, self.d = i, j, d
        tracked = (kd == 0) & np.isin(ph, phases)
        same = tracked[i] & tracked[j] & (ph[i] == ph[j])
        comp = connected_components(n, i[same], j[same])
        comp = np.where(tracked, comp, -1)
        labels = np.full(n, -1, np.int64)
        sel = comp >= 0
        if sel.any():
            _, inv, counts = np.unique(comp[sel], return_inverse=True, return_counts=True)
            big = counts >= min_particles
            new = np.cumsum(big) - 1
            lab = np.where(big[inv], new[inv], -1)
            labels[np.nonzero(sel)[0]] = lab
        self.labels = labels
        self.n_droplets = int(labels.max() + 1) if n else 0

    def outside_pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every (droplet particle, fluid particle of another phase, delta) pair within
        ``link``: the interface crosses each of these segments."""
        i, j, d = self.i, self.j, self.d
        a = np.concatenate((i, j))
        b = np.concatenate((j, i))
        dd = np.concatenate((d, -d))
        m = (self.labels[a] >= 0) & (self.kd[b] == 0) & (self.ph[b] != self.ph[a])
        return a[m], b[m], dd[m]

    def wall_touch(self) -> np.ndarray:
        """(n_droplets,) bool: a member within ``link`` of a wall particle."""
        i, j = self.i, self.j
        out = np.zeros(self.n_droplets, bool)
        for a, b in ((i, j), (j, i)):
            m = (self.labels[a] >= 0) & (self.kd[b] == 1)
            out[self.labels[a[m]]] = True
        return out

    def droplets(self, velocity: np.ndarray | None, mass: np.ndarray | None, density: np.ndarray | None,
                 dx: float | None) -> list[Droplet]:
        k = self.n_droplets
        if k == 0:
            return []
        lab = self.labels
        members = np.nonzero(lab >= 0)[0]
        L = lab[members]
        p = self.p
        dim = p.shape[1]
        m = np.ones(len(p)) if mass is None else np.asarray(mass, float)
        order = np.argsort(L, kind="stable")
        members, L = members[order], L[order]
        starts = np.searchsorted(L, np.arange(k))
        ref = members[starts]
        disp = self.box.wrap_delta(p[members] - p[ref[L]])
        mw = m[members]
        msum = np.bincount(L, mw, k)
        cen = np.stack([np.bincount(L, mw * disp[:, a], k) for a in range(dim)], axis=1) / msum[:, None]
        cen = self.box.wrap(p[ref] + cen)
        if velocity is not None:
            v = np.asarray(velocity, float)[members]
            vel = np.stack([np.bincount(L, mw * v[:, a], k) for a in range(dim)], axis=1) / msum[:, None]
        else:
            vel = np.full((k, dim), np.nan)
        if mass is not None and density is not None:
            vol = np.bincount(L, mw / np.asarray(density, float)[members], k)
        elif dx is not None:
            vol = np.bincount(L, minlength=k) * dx**dim
        else:
            vol = np.full(k, np.nan)
        rad = equivalent_radius(vol, dim)
        counts = np.bincount(L, minlength=k)
        bounds = np.append(starts, len(members))
        return [
            Droplet(-1, int(self.ph[ref[c]]), np.sort(members[bounds[c]:bounds[c + 1]]), cen[c], vel[c],
                    float(vol[c]), float(rad[c]), int(counts[c]))
            for c in range(k)
        ]


def _dx_estimate(mass: Any, density: Any, kind: np.ndarray, dim: int) -> float | None:
    if mass is None or density is None:
        return None
    vol = np.asarray(mass, float)[kind == 0] / np.asarray(density, float)[kind == 0]
    return float(np.median(vol) ** (1.0 / dim)) if vol.size else None


def find_droplets(position: Any, phase: Any, kind: Any, droplet_phase: int | Sequence[int], *,
                  velocity: Any = None, mass: Any = None, density: Any = None, dx: float | None = None,
                  link: float | None = None, periodic: Sequence[bool] | None = None, box_min: Any = None,
                  box_max: Any = None, min_particles: int = MIN_PARTICLES) -> list[Droplet]:
    """The droplets (connected components, module docstring) of ``droplet_phase`` (an index
    or a list), largest first.

    ``link`` defaults to 1.5 dx; ``dx`` defaults to the median (m / rho)^(1/D) of the fluid
    particles.  Areas are sum m / rho (or count dx^D without mass and density).  Periodic axes
    need ``box_min``/``box_max`` (the engine's ``config["domain"]``)."""
    p, ph, kd = _prepare(position, phase, kind)
    phases = _phase_set("droplet_phase", droplet_phase)
    dx, link = _lengths(dx, link, mass, density, kd, p.shape[1])
    box = _Box.make(p.shape[1], periodic, box_min, box_max)
    lab = _Labelled(p, ph, kd, phases, link, box, _min_particles(min_particles))
    drops = lab.droplets(velocity, mass, density, dx)
    return sorted(drops, key=lambda d: -d.count)


def _min_particles(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise _err("min_particles", v, "an integer >= 1")
    return int(v)


def _lengths(dx: Any, link: Any, mass: Any, density: Any, kd: np.ndarray, dim: int) -> tuple[float, float]:
    if dx is None:
        dx = _dx_estimate(mass, density, kd, dim)
        if dx is None and link is None:
            raise _err("dx", None, "given (or mass and density, or link) to set the linking length")
    else:
        dx = _positive("dx", dx)
    link = LINK_FACTOR * dx if link is None else _positive("link", link)
    return dx, link


# --------------------------------------------------------------------------------------
# Interface gap
# --------------------------------------------------------------------------------------


def interface_gap(position: Any, phase: Any, kind: Any, *, dx: float | None = None, mass: Any = None,
                  density: Any = None, reach: float | None = None, periodic: Sequence[bool] | None = None,
                  box_min: Any = None, box_max: Any = None) -> dict[str, float]:
    """How far apart the phases sit at a fluid-fluid interface, against the spacing within a phase.

    The band is the front row of each phase: the fluid particles (``kind == 0``) that are the
    nearest other-phase particle of some fluid particle within ``reach`` (default
    :data:`GAP_REACH` dx).  The second row is nobody's nearest, so the band stays the front row
    however wide a gap opens (up to ``reach``).  Over the band, ``unlike`` is the mean distance
    to the nearest particle of another phase and ``like`` the mean distance to the nearest one
    of the same phase; ``ratio = unlike / like`` is 1 when the interface packs like the bulk
    (a lattice cut along a line), above 1 when the phases draw apart (an empty layer between
    them) and below 1 when they interpenetrate.  ``band`` is the band's particle count.
    ``dx`` defaults to the median (m / rho)^(1/D) of the fluid particles; periodic axes need
    ``box_min``/``box_max``."""
    p, ph, kd = _prepare(position, phase, kind)
    dim = p.shape[1]
    if dx is None:
        dx = _dx_estimate(mass, density, kd, dim)
        if dx is None:
            raise _err("dx", None, "given (or mass and density) to set the band's reach")
    else:
        dx = _positive("dx", dx)
    reach = GAP_REACH * dx if reach is None else _positive("reach", reach)
    box = _Box.make(dim, periodic, box_min, box_max)
    fluid = np.nonzero(kd == 0)[0]
    if np.unique(ph[fluid]).size < 2:
        raise _err("phase", f"{np.unique(ph[fluid]).size} fluid phase(s)", "at least two fluid phases for an interface")
    i, j, d = _pairs(p[fluid], reach, box)
    r = np.sqrt(np.einsum("ij,ij->i", d, d))
    same = ph[fluid][i] == ph[fluid][j]
    n = fluid.size
    like = np.full(n, np.inf)
    unlike = np.full(n, np.inf)
    nearest = np.full(n, -1)
    for a in (i, j):
        np.minimum.at(like, a[same], r[same])
        np.minimum.at(unlike, a[~same], r[~same])
    for a, b in ((i, j), (j, i)):
        hit = ~same & (r == unlike[a])
        nearest[a[hit]] = b[hit]
    front = np.zeros(n, bool)
    front[nearest[nearest >= 0]] = True
    band = front & np.isfinite(like)
    if not band.any():
        raise _err("reach", reach, f"wide enough that some particle has one of another phase within it (no pair found; dx = {dx:g})")
    u, l_ = float(unlike[band].mean()), float(like[band].mean())
    return {"ratio": u / l_, "unlike": u, "like": l_, "band": int(band.sum()), "reach": float(reach)}


# --------------------------------------------------------------------------------------
# Arrangement isotropy
# --------------------------------------------------------------------------------------

_KERNEL_SHAPES = {
    # W = norm / h^D f(q), f' = df/dq (the engine's kernels, rust/src/kernel.rs)
    "cubic_spline": (lambda q: np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0)),
                     lambda q: np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0)),
                     {2: 10 / (7 * math.pi), 3: 1 / math.pi}),
    "wendland_c2": (lambda q: np.where(q < 2, (1 - 0.5 * q) ** 4 * (2 * q + 1), 0.0),
                    lambda q: np.where(q < 2, -5 * q * (1 - 0.5 * q) ** 3, 0.0),
                    {2: 7 / (4 * math.pi), 3: 21 / (16 * math.pi)}),
}


def _kernel_w(r: np.ndarray, h: float, dim: int = 2, kernel: str = "cubic_spline") -> np.ndarray:
    """The engine's kernel W(r, h) (``kernel``: cubic_spline or wendland_c2; 2D or 3D)."""
    f, _, norms = _KERNEL_SHAPES[kernel]
    return norms[dim] / h**dim * f(np.asarray(r) / h)


def arrangement_isotropy(position: Any, kind: Any, *, h: float, mass: Any, density: Any, phase: Any = None,
                         kernel: str = "cubic_spline", periodic: Sequence[bool] | None = None,
                         box_min: Any = None, box_max: Any = None) -> dict[str, float]:
    """How far the particle arrangement is from an isotropic one, in the interface band and the bulk.

    Per fluid particle (``kind == 0``), over all its neighbours within the kernel support 2h
    (wall particles included, as they complete the support):

    * ``anisotropy`` = the difference of the eigenvalues (largest minus smallest) of the
      symmetric part of M_i = Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij, V = m/ρ: the first-moment matrix
      of the kernel-gradient correction of Bonet & Lok (1999): isotropic on square and hexagonal
      lattices, 0.04-0.9 % anisotropic on a lattice stretched by 5-20 % at h = 1.3 dx, 6 % on one
      jittered by +-0.1 dx;
    * the number density n_i = Σ_j W_ij (self term included), whose relative spread (standard
      deviation over mean) is reported: the quantity shifting and a background pressure act on.
      A weakly compressible run keeps it uniform through the pressure; nothing keeps M isotropic
      (the Pendse-Esmaeeli channel's arrangement at its end time: spread 0.04-0.08 %, anisotropy
      1.6 % in the bulk and 5.7 % in the band, docs/validation.md).

    ``band`` is the fluid particles with a neighbour of another fluid phase within 2h (needs
    ``phase``), ``bulk`` the rest. Returns ``{band,bulk}_anisotropy`` (mean),
    ``{band,bulk}_anisotropy_p95``, ``{band,bulk}_density_spread`` and the counts ``band``,
    ``bulk`` (a region without particles reports NaN). Particles whose support is cut by an open
    box edge (no wall there) read as anisotropic; periodic axes need ``box_min``/``box_max``."""
    p = _points("position", position)
    n, dim = p.shape
    kd = _per_particle("kind", kind, n).astype(np.int64)
    m = _per_particle("mass", mass, n).astype(float)
    rho = _per_particle("density", density, n).astype(float)
    if kernel not in _KERNEL_SHAPES:
        raise _err("kernel", kernel, f"one of {', '.join(_KERNEL_SHAPES)}")
    h = _positive("h", h)
    if np.any(~(rho > 0)):
        raise _err("density", float(rho[~(rho > 0)][0]), "positive values")
    f, df, norms = _KERNEL_SHAPES[kernel]
    if dim not in norms:
        raise _err("position", f"{dim} columns", "2 or 3 (2D or 3D)")
    norm = norms[dim] / h**dim
    box = _Box.make(dim, periodic, box_min, box_max)
    i, j, d = _pairs(p, 2.0 * h, box)  # d = x_j - x_i
    r = np.sqrt(np.einsum("ij,ij->i", d, d))
    keep = r > 0
    i, j, d, r = i[keep], j[keep], d[keep], r[keep]
    q = r / h
    w = norm * f(q)
    # (x_j - x_i) (x) grad_i W_ij = -(dW/dr / r) d (x) d, the same for the pair seen from j
    phi = -(norm / h) * df(q) / r
    dd = np.einsum("pa,pb->pab", d, d) * phi[:, None, None]
    vol = m / rho
    M = np.zeros((n, dim, dim))
    np.add.at(M, i, dd * vol[j][:, None, None])
    np.add.at(M, j, dd * vol[i][:, None, None])
    nd = np.full(n, norm * float(f(np.zeros(1))[0]))
    np.add.at(nd, i, w)
    np.add.at(nd, j, w)
    ev = np.linalg.eigvalsh(0.5 * (M + np.transpose(M, (0, 2, 1))))
    aniso = ev[:, -1] - ev[:, 0]
    fluid = kd == 0
    band = np.zeros(n, bool)
    if phase is not None:
        ph = _per_particle("phase", phase, n).astype(np.int64)
        unlike = fluid[i] & fluid[j] & (ph[i] != ph[j])
        band[i[unlike]] = True
        band[j[unlike]] = True
    out: dict[str, float] = {}
    for name, sel in (("band", fluid & band), ("bulk", fluid & ~band)):
        k = int(sel.sum())
        out[name] = k
        out[f"{name}_anisotropy"] = float(aniso[sel].mean()) if k else math.nan
        out[f"{name}_anisotropy_p95"] = float(np.percentile(aniso[sel], 95)) if k else math.nan
        out[f"{name}_density_spread"] = float(nd[sel].std() / nd[sel].mean()) if k else math.nan
    return out


# --------------------------------------------------------------------------------------
# Walls and the cap fit
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FlatWall:
    """A flat wall surface: a point on it and the unit normal pointing into the fluid."""

    point: tuple[float, ...]
    normal: tuple[float, ...]

    def __post_init__(self) -> None:
        pt = np.asarray(self.point, float)
        nr = np.asarray(self.normal, float)
        if pt.ndim != 1 or pt.size not in (2, 3) or not np.all(np.isfinite(pt)):
            raise _err("wall.point", self.point, "2 or 3 finite numbers")
        if nr.shape != pt.shape or not np.all(np.isfinite(nr)) or np.linalg.norm(nr) == 0:
            raise _err("wall.normal", self.normal, f"a non-zero vector of {pt.size} numbers")
        object.__setattr__(self, "point", tuple(pt.tolist()))
        object.__setattr__(self, "normal", tuple((nr / np.linalg.norm(nr)).tolist()))

    def tangent(self) -> np.ndarray:
        """2D: the in-wall direction whose largest component is positive (x along a
        bottom or top wall, y along a left or right one)."""
        n = np.asarray(self.normal)
        t = np.array([n[1], -n[0]])
        return t if t[np.argmax(np.abs(t))] > 0 else -t


_SIDES = {2: {"left": (0, 0), "right": (0, 1), "bottom": (1, 0), "top": (1, 1)},
          3: {"left": (0, 0), "right": (0, 1), "front": (1, 0), "back": (1, 1), "bottom": (2, 0), "top": (2, 1)}}


def wall_from_side(side: str, position: Any, kind: Any, dx: float) -> FlatWall:
    """The surface of a scene wall (``"bottom"``, ...) from the wall particles: half a
    spacing beyond the wall particle layer nearest the fluid.  Wall particles of other
    sides are told apart by lying outside the fluid's extent along the wall."""
    p = _points("position", position)
    dim = p.shape[1]
    kd = _per_particle("kind", kind, len(p)).reshape(len(p))
    if side not in _SIDES[dim]:
        raise _err("wall", side, f"one of {', '.join(_SIDES[dim])} (dim = {dim}) or a FlatWall")
    dx = _positive("dx", dx)
    axis, end = _SIDES[dim][side]
    fluid, wall = p[kd == 0], p[kd == 1]
    if len(fluid) == 0 or len(wall) == 0:
        raise _err("kind", "no fluid or no wall particles", f"both present to locate the {side} wall")
    others = [a for a in range(dim) if a != axis]
    inside = np.ones(len(wall), bool)
    for a in others:
        inside &= (wall[:, a] >= fluid[:, a].min() - 0.25 * dx) & (wall[:, a] <= fluid[:, a].max() + 0.25 * dx)
    mid = np.median(fluid[:, axis])
    mine = inside & ((wall[:, axis] < mid) if end == 0 else (wall[:, axis] > mid))
    if not mine.any():
        raise _err("wall", side, "a side with wall particles")
    coord = wall[mine, axis].max() + 0.5 * dx if end == 0 else wall[mine, axis].min() - 0.5 * dx
    point = fluid.mean(axis=0)
    point[axis] = coord
    normal = np.zeros(dim)
    normal[axis] = 1.0 if end == 0 else -1.0
    return FlatWall(tuple(point), tuple(normal))


def _as_wall(wall: Any, dim: int, position: np.ndarray | None = None, kind: np.ndarray | None = None,
             dx: float | None = None) -> FlatWall:
    if isinstance(wall, FlatWall):
        w = wall
    elif isinstance(wall, str):
        if position is None or dx is None:
            raise _err("wall", wall, "a FlatWall when no particle positions and dx are at hand")
        w = wall_from_side(wall, position, kind, dx)
    elif isinstance(wall, Sequence) and len(wall) == 2:
        w = FlatWall(tuple(wall[0]), tuple(wall[1]))
    else:
        raise _err("wall", wall, "a FlatWall, a (point, normal) pair or a side name like 'bottom'")
    if len(w.point) != dim:
        raise _err("wall.point", w.point, f"{dim} numbers (dim = {dim})")
    return w


@dataclass
class CapFit:
    """A circle (2D) or sphere (3D) fitted to a droplet's boundary points, and the contact
    angle it makes with a flat wall.

    theta_deg: apparent contact angle through the liquid, arccos(-height / radius) [deg].
    radius, center: the fitted circle/sphere.
    height: signed height of the centre above the wall surface (along the wall normal).
    base_radius: half the fitted base width, sqrt(radius^2 - height^2) (0 if the circle
        misses the wall, ``intersects`` False, theta then 0 or 180).
    spread: standard deviation of the points' distances from the centre / radius.
    spread_max: largest |distance - radius| / radius.
    n_points: points used.
    contact_points: 2D, the two points where the fitted circle meets the wall, ordered along
        :meth:`FlatWall.tangent` (None in 3D).
    contact_left, contact_right: 2D, set by :func:`contact_angle`: the contact-line points
        from the particles (None from :func:`fit_cap` and in 3D).
    """

    theta_deg: float
    radius: float
    center: np.ndarray
    height: float
    base_radius: float
    spread: float
    spread_max: float
    n_points: int
    intersects: bool
    contact_points: np.ndarray | None = None
    contact_left: np.ndarray | None = None
    contact_right: np.ndarray | None = None
    points: np.ndarray | None = field(default=None, repr=False)


def _kasa(p: np.ndarray) -> tuple[np.ndarray, float]:
    A = np.hstack((2.0 * p, np.ones((len(p), 1))))
    b = np.einsum("ij,ij->i", p, p)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:-1]
    r2 = sol[-1] + c @ c
    return c, math.sqrt(max(r2, 0.0))


def _gauss_newton(p: np.ndarray, c: np.ndarray, r: float, iters: int = 50) -> tuple[np.ndarray, float]:
    # the Kasa fit is biased on short arcs; minimise the geometric residual instead
    x = np.append(c, r)
    for _ in range(iters):
        d = p - x[:-1]
        dist = np.linalg.norm(d, axis=1)
        if np.any(dist == 0):
            break
        res = dist - x[-1]
        J = np.hstack((-d / dist[:, None], -np.ones((len(p), 1))))
        step, *_ = np.linalg.lstsq(J, -res, rcond=None)
        x = x + step
        if np.linalg.norm(step) <= 1e-12 * max(abs(x[-1]), 1e-300):
            break
    return x[:-1], float(abs(x[-1]))


def fit_cap(points: Any, wall_point: Any, wall_normal: Any, *, refine: bool = True) -> CapFit:
    """Fit a circle (2D) / sphere (3D) to ``points`` (M, D) and return the cap it makes with
    the flat wall through ``wall_point`` with normal ``wall_normal`` (into the fluid; need not
    be unit).  Kasa fit, then Gauss-Newton on the distances unless ``refine`` is False.

    theta = arccos(-y_c / R), y_c the centre's height above the wall: 90 deg for a half
    disk, < 90 when the centre is below the wall.  Needs at least D + 2 points, not all on
    one line (plane)."""
    p = _points("points", points)
    dim = p.shape[1]
    wall = FlatWall(tuple(np.asarray(wall_point, float).ravel()), tuple(np.asarray(wall_normal, float).ravel()))
    if len(wall.point) != dim:
        raise _err("wall_point", wall_point, f"{dim} numbers like the points")
    if len(p) < dim + 2:
        raise _err("len(points)", len(p), f">= {dim + 2} for a {'circle' if dim == 2 else 'sphere'} fit")
    # fit about the mean, in units of the points' extent, for a well-conditioned system
    mean = p.mean(axis=0)
    scale = float(np.max(np.ptp(p, axis=0)))
    if scale == 0.0:
        raise _err("points", "all identical", "spread out along an arc")
    q = (p - mean) / scale
    c, r = _kasa(q)
    if refine:
        c, r = _gauss_newton(q, c, r)
    if not (math.isfinite(r) and r > 0 and np.all(np.isfinite(c))):
        raise _err("points", f"{len(p)} points", "along an arc (the circle fit is degenerate)")
    center = mean + scale * c
    radius = scale * r
    dist = np.linalg.norm(p - center, axis=1)
    n = np.asarray(wall.normal)
    height = float((center - np.asarray(wall.point)) @ n)
    cos_t = -height / radius
    theta = math.degrees(math.acos(min(max(cos_t, -1.0), 1.0)))
    intersects = abs(height) < radius
    base = math.sqrt(max(radius * radius - height * height, 0.0))
    contacts = None
    if dim == 2:
        foot = center - height * n
        t = wall.tangent()
        contacts = np.array([foot - base * t, foot + base * t])
    return CapFit(theta_deg=theta, radius=radius, center=center, height=height, base_radius=base,
                  spread=float(np.std(dist - radius) / radius), spread_max=float(np.max(np.abs(dist - radius)) / radius),
                  n_points=len(p), intersects=bool(intersects), contact_points=contacts, points=p)


def _wetting(lab: _Labelled, drop: Droplet, wall: FlatWall, dx: float, exclude: float, boundary: str,
             outside: tuple[np.ndarray, np.ndarray, np.ndarray]) -> CapFit | None:
    """Cap fit and contact line of one droplet on ``wall``; None when it does not touch it
    (no member within dx of the surface) or has too few boundary points above ``exclude``."""
    n = np.asarray(wall.normal)
    wp = np.asarray(wall.point)
    # unwrap around the centroid so a droplet across a periodic boundary stays whole
    rel = lab.box.wrap_delta(lab.p[drop.indices] - drop.centroid)
    pts = drop.centroid + rel
    height = (pts - wp) @ n
    if height.min() >= dx:
        return None
    a, _, dd = outside
    inside = np.isin(a, drop.indices)
    a, dd = a[inside], dd[inside]
    if a.size == 0:
        return None
    if boundary == "particles":
        a = np.unique(a)
    base = drop.centroid + lab.box.wrap_delta(lab.p[a] - drop.centroid)
    # segment midpoints: the crossing is uniform along a segment, so their mean radius is
    # unbiased (nearest-outside-neighbour midpoints sit ~0.15 dx inside on a lattice)
    bpts = base + 0.5 * dd if boundary == "midpoint" else base
    bpts = bpts[(bpts - wp) @ n > exclude]
    dim = lab.p.shape[1]
    if len(bpts) < dim + 2:
        return None
    fit = fit_cap(bpts, wp, n)
    if dim == 2:
        t = wall.tangent()
        near = pts[height < dx]
        s = (near - wp) @ t
        # a particle stands for a cell dx wide: the contact line is half a spacing beyond
        left = wp + (s.min() - 0.5 * dx) * t
        right = wp + (s.max() + 0.5 * dx) * t
        fit.contact_left, fit.contact_right = lab.box.wrap(left), lab.box.wrap(right)
    return fit


def contact_angle(position: Any, phase: Any, kind: Any, droplet_phase: int, wall: Any, *, dx: float,
                  link: float | None = None, exclude: float | None = None, boundary: str = "midpoint",
                  periodic: Sequence[bool] | None = None, box_min: Any = None, box_max: Any = None,
                  min_particles: int = MIN_PARTICLES) -> CapFit:
    """Apparent contact angle of the largest droplet of phase ``droplet_phase`` touching
    ``wall`` (a :class:`FlatWall`, a ``(point, normal)`` pair, or a side name such as
    ``"bottom"`` located from the wall particles).

    Boundary points: ``"midpoint"`` (default) the midpoints of every pair of a droplet
    particle and an other-phase fluid particle closer than ``link`` (mean radius on the
    interface to 0.01 dx on a lattice), or ``"particles"`` (the droplet particles
    themselves, half a spacing inside).  Points less than ``exclude`` (default 2h = 2.6 dx)
    above the wall are left out: the kernel reaches the wall there.  ``dx`` is the particle
    spacing; ``link`` defaults to 1.5 dx.  Returns a :class:`CapFit` with ``contact_left`` /
    ``contact_right`` (2D): the extreme droplet particles within dx of the wall, moved half a
    spacing outwards along the wall and onto its surface.  Raises ValueError when no droplet
    touches the wall."""
    p, ph, kd = _prepare(position, phase, kind)
    dim = p.shape[1]
    dx = _positive("dx", dx)
    link = LINK_FACTOR * dx if link is None else _positive("link", link)
    exclude = 2.0 * H_FACTOR * dx if exclude is None else float(exclude)
    if not (math.isfinite(exclude) and exclude >= 0):
        raise _err("exclude", exclude, "a finite length >= 0")
    if boundary not in ("midpoint", "particles"):
        raise _err("boundary", boundary, "'midpoint' or 'particles'")
    phases = _phase_set("droplet_phase", droplet_phase)
    if phases.size != 1:
        raise _err("droplet_phase", droplet_phase, "one phase index")
    w = _as_wall(wall, dim, p, kd, dx)
    box = _Box.make(dim, periodic, box_min, box_max)
    lab = _Labelled(p, ph, kd, phases, link, box, _min_particles(min_particles))
    drops = sorted(lab.droplets(None, None, None, dx), key=lambda d: -d.count)
    if not drops:
        raise _err("droplet_phase", int(phases[0]), f"a phase with a droplet of >= {min_particles} fluid particles")
    outside = lab.outside_pairs()
    for d in drops:
        fit = _wetting(lab, d, w, dx, exclude, boundary, outside)
        if fit is not None:
            return fit
    raise ValueError(f"droplet_phase = {int(phases[0])}: no droplet of it touches the wall {w} (a member within "
                     f"dx = {dx:g} of the surface) with >= {dim + 2} boundary points above exclude = {exclude:g}")


# --------------------------------------------------------------------------------------
# Tracking
# --------------------------------------------------------------------------------------


@dataclass
class Event:
    """A droplet event seen at ``time``; it happened in ``(time_before, time]``
    (``time_before`` NaN at the first frame).  ``ids`` are the droplets before, ``new_ids``
    after (coalescence: ids = the parents, new_ids = (merged,); contact: ids = the pair)."""

    time: float
    time_before: float
    kind: str
    ids: tuple[int, ...]
    new_ids: tuple[int, ...] = ()


@dataclass
class FrameDroplets:
    """What :meth:`DropletTracker.update` found in one frame."""

    time: float
    step: int
    droplets: list[Droplet]
    events: list[Event]


class DropletTracker:
    """Stable droplet ids and events over a sequence of frames (module docstring).

    phases: phase index or list of indices to track.
    dx: particle spacing; link (default 1.5 dx); contact: droplet-droplet contact distance
        (default 2h = 2.6 dx, > link); min_particles: smallest droplet.
    wall: a :class:`FlatWall` or side name: droplets within dx of it get a :class:`CapFit`
        every frame (``exclude`` as in :func:`contact_angle`).
    periodic, box_min, box_max: the domain (``config["domain"]``).

    :attr:`series` holds per-id time series and :attr:`events` every event so far.
    """

    def __init__(self, phases: int | Sequence[int], *, dx: float, link: float | None = None,
                 contact: float | None = None, min_particles: int = MIN_PARTICLES, wall: Any = None,
                 exclude: float | None = None, periodic: Sequence[bool] | None = None, box_min: Any = None,
                 box_max: Any = None, phase_names: Sequence[str] | None = None) -> None:
        self.phases = _phase_set("phases", phases)
        self.dx = _positive("dx", dx)
        self.link = LINK_FACTOR * self.dx if link is None else _positive("link", link)
        self.contact = 2.0 * H_FACTOR * self.dx if contact is None else _positive("contact", contact)
        if self.contact <= self.link:
            raise _err("contact", self.contact, f"> link = {self.link!r} (closer droplets are one droplet)")
        self.min_particles = _min_particles(min_particles)
        self.exclude = 2.0 * H_FACTOR * self.dx if exclude is None else float(exclude)
        if not (math.isfinite(self.exclude) and self.exclude >= 0):
            raise _err("exclude", exclude, "a finite length >= 0")
        self.wall = wall
        self.periodic = None if periodic is None else [bool(x) for x in periodic]
        self.box_min, self.box_max = box_min, box_max
        self.phase_names = list(phase_names) if phase_names is not None else None
        self.series: dict[int, dict[str, list]] = {}
        self.events: list[Event] = []
        self._owner: np.ndarray | None = None  # particle -> tracked id (-1: none)
        self._next_id = 0
        self._time: float = math.nan
        self._last: FrameDroplets | None = None
        self._in_contact: set[tuple[int, int]] = set()
        self._on_wall: set[int] = set()

    def update(self, time: float, step: int, fields: Mapping[str, Any]) -> FrameDroplets:
        """Analyse one frame (``position``, ``phase``, ``kind`` and optionally ``velocity``,
        ``mass``, ``density``); a repeated ``step`` returns the previous result."""
        if self._last is not None and self._last.step == step:
            return self._last
        for key in ("position", "phase", "kind"):
            if key not in fields:
                raise _err("fields", sorted(fields), f"a mapping with '{key}'")
        p, ph, kd = _prepare(fields["position"], fields["phase"], fields["kind"])
        dim = p.shape[1]
        box = _Box.make(dim, self.periodic, self.box_min, self.box_max)
        lab = _Labelled(p, ph, kd, self.phases, self.link, box, self.min_particles)
        drops = lab.droplets(fields.get("velocity"), fields.get("mass"), fields.get("density"), self.dx)
        events = self._match(lab, drops, float(time))
        touch = lab.wall_touch()
        for c, d in enumerate(drops):
            d.wall_contact = bool(touch[c])
            if d.wall_contact and d.id not in self._on_wall:
                self._on_wall.add(d.id)
                events.append(Event(float(time), self._time, "wall_contact", (d.id,)))
        events += self._contacts(lab, drops, float(time))
        if self.wall is not None and drops:
            w = _as_wall(self.wall, dim, p, kd, self.dx)
            outside = lab.outside_pairs()
            for d in drops:
                d.cap = _wetting(lab, d, w, self.dx, self.exclude, "midpoint", outside)
        for d in drops:
            self._append(float(time), int(step), d)
        self.events += events
        self._time = float(time)
        self._last = FrameDroplets(float(time), int(step), drops, events)
        return self._last

    def seed(self, time: float, step: int, fields: Mapping[str, Any], state: Mapping[str, Any]) -> None:
        """Take up a run continued from its file (:meth:`marangoni.Simulation.resume`):
        label the snapshot ``fields`` and give each droplet the id it had there (``state``,
        from :func:`marangoni.io.prepare_resume`: the same count and centroid within 1e-6 dx),
        with the tracker's memory of contacts, wall contacts and used ids."""
        p, ph, kd = _prepare(fields["position"], fields["phase"], fields["kind"])
        box = _Box.make(p.shape[1], self.periodic, self.box_min, self.box_max)
        lab = _Labelled(p, ph, kd, self.phases, self.link, box, self.min_particles)
        drops = lab.droplets(fields.get("velocity"), fields.get("mass"), fields.get("density"), self.dx)
        alive = dict(state["alive"])
        owner = np.full(len(p), -1, np.int64)
        for d in drops:
            match = [i for i, a in alive.items() if a["count"] == d.count
                     and np.linalg.norm(box.wrap_delta(np.asarray(a["centroid"]) - d.centroid)) <= 1e-6 * self.dx]
            if len(match) != 1:
                raise ValueError(f"seed: a droplet of {d.count} particles at {np.round(d.centroid, 9).tolist()} matches "
                                 f"{len(match)} of the droplets recorded at step {step}: not the snapshot they were recorded from")
            d.id = match[0]
            del alive[d.id]
            owner[d.indices] = d.id
        if alive:
            raise ValueError(f"seed: droplets {sorted(alive)} recorded at step {step} are not in the snapshot")
        self._owner = owner
        self._next_id = max(int(state["next_id"]), max((d.id for d in drops), default=-1) + 1)
        self._in_contact = set(state["contacts"])
        self._on_wall = set(state["on_wall"])
        self._time = float(time)
        self._last = FrameDroplets(float(time), int(step), drops, [])

    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id - 1

    def _match(self, lab: _Labelled, drops: list[Droplet], time: float) -> list[Event]:
        n = len(lab.p)
        owner_new = np.full(n, -1, np.int64)
        events: list[Event] = []
        first = self._owner is None
        if not first and len(self._owner) != n:
            raise _err("len(position)", n, f"{len(self._owner)}, the particle count of the earlier frames")
        if first or not drops:
            for d in drops:
                d.id = self._new_id()
                owner_new[d.indices] = d.id
                if not first:
                    events.append(Event(time, self._time, "appear", (), (d.id,)))
            if not first:
                for old in np.unique(self._owner[self._owner >= 0]):
                    events.append(Event(time, self._time, "vanish", (int(old),)))
            self._owner = owner_new
            return events
        # bipartite overlap graph old id <-> new droplet; its components decide the ids
        comp = np.full(n, -1, np.int64)
        for c, d in enumerate(drops):
            comp[d.indices] = c
        both = (comp >= 0) & (self._owner >= 0)
        pairs = np.unique(np.stack((self._owner[both], comp[both]), axis=1), axis=0) if both.any() else np.empty((0, 2), np.int64)
        olds = np.unique(self._owner[self._owner >= 0])
        old_index = {int(o): k for k, o in enumerate(olds)}
        k_old, k_new = len(olds), len(drops)
        if len(pairs):
            gi = np.array([old_index[int(o)] for o in pairs[:, 0]])
            gj = k_old + pairs[:, 1]
        else:
            gi = gj = np.empty(0, np.int64)
        group = connected_components(k_old + k_new, gi, gj)
        for g in np.unique(group):
            members = np.nonzero(group == g)[0]
            o = [int(olds[m]) for m in members if m < k_old]
            new = [int(m - k_old) for m in members if m >= k_old]
            if len(o) == 1 and len(new) == 1:
                drops[new[0]].id = o[0]
                continue
            for c in new:
                drops[c].id = self._new_id()
            ids = tuple(sorted(o))
            new_ids = tuple(drops[c].id for c in new)
            if not o:
                kind = "appear"
            elif not new:
                kind = "vanish"
            elif len(new) == 1:
                kind = "coalescence"
            elif len(o) == 1:
                kind = "breakup"
            else:
                kind = "merge_split"
            events.append(Event(time, self._time, kind, ids, new_ids))
        for d in drops:
            owner_new[d.indices] = d.id
        self._owner = owner_new
        return events

    def _contacts(self, lab: _Labelled, drops: list[Droplet], time: float) -> list[Event]:
        if len(drops) < 2:
            return []
        lab_of = lab.labels
        cand = np.nonzero(lab_of >= 0)[0]
        i, j, _ = _pairs(lab.p[cand], self.contact, lab.box)
        li, lj = lab_of[cand[i]], lab_of[cand[j]]
        cross = li != lj
        ids = np.array([d.id for d in drops])
        found = {tuple(sorted((int(ids[x]), int(ids[y])))) for x, y in zip(li[cross], lj[cross])}
        events = []
        for pair in sorted(found - self._in_contact):
            events.append(Event(time, self._time, "contact", pair))
        self._in_contact |= found
        return events

    def _append(self, time: float, step: int, d: Droplet) -> None:
        s = self.series.setdefault(d.id, {"phase": d.phase})
        row = {"time": time, "step": step, **droplet_row(d)}
        for key, value in row.items():
            s.setdefault(key, []).append(value)

    def arrays(self, droplet_id: int) -> dict[str, Any]:
        """The series of one id as numpy arrays (``phase`` a scalar)."""
        s = self.series[droplet_id]
        return {k: (v if k == "phase" else np.asarray(v)) for k, v in s.items()}


def droplet_row(d: Droplet) -> dict[str, Any]:
    """One frame of a droplet as written to ``/diagnostics/droplets/<id>`` (io.py)."""
    dim = len(d.centroid)
    nan = np.full(dim, np.nan)
    cap = d.cap
    return {
        "count": d.count,
        "centroid": np.asarray(d.centroid, float),
        "velocity": np.asarray(d.velocity, float),
        "area": d.area,
        "radius": d.radius,
        "wall_contact": float(d.wall_contact),
        "contact_angle": cap.theta_deg if cap else math.nan,
        "cap_radius": cap.radius if cap else math.nan,
        "cap_spread": cap.spread if cap else math.nan,
        "contact_left": cap.contact_left if cap is not None and cap.contact_left is not None else nan,
        "contact_right": cap.contact_right if cap is not None and cap.contact_right is not None else nan,
    }
