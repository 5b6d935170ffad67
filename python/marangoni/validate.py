"""Validations against analytical solutions: ``marangoni validate NAME [--json]``.

Each validation is a function ``run_NAME(resolution, **options) -> dict`` returning one row
with the stable keys ``case``, ``variant``, ``resolution`` (particles across the
characteristic length), ``particles``, ``steps``, ``wall_s`` and ``error`` (relative, against
the reference), plus case-specific extras.  The reference formulas live next to each case.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Callable

import numpy as np

from .scene import Box, Fluid, Scene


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


#: Morris et al. (1997) parameters: L = 1 mm, ν = 1e-6 m²/s, F = 1e-4 m/s² (u_max = 1.25e-5 m/s).
POISEUILLE = {"width": 1.0e-3, "nu": 1.0e-6, "force": 1.0e-4, "density": 1000.0}
#: Comparison times as fractions of the viscous time L²/ν (the last one is near steady).
POISEUILLE_TIMES = (0.0225, 0.1125, 0.5)


def run_poiseuille(resolution: int = 30, variant: str = "fixed", threads: int = 0, times: tuple[float, ...] = POISEUILLE_TIMES, **params: float) -> dict[str, Any]:
    """Body-force-driven flow between two no-slip walls, periodic in x, against the series
    solution at several times. ``error`` is the largest relative L2 error over those times."""
    p = {**POISEUILLE, **params}
    width, nu, force, rho0 = p["width"], p["nu"], p["force"], p["density"]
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
# Hydrostatic tank
# ---------------------------------------------------------------------------------------

#: A 10 cm column of water; delta-SPH (delta = 0.1) damps the density noise that the square
#: start lattice releases as it rearranges under pressure (see docs/validation.md).
HYDROSTATIC = {"height": 0.1, "width": 0.1, "g": 9.81, "density": 1000.0, "viscosity": 0.05, "t_end": 1.0, "delta": 0.1}


def run_hydrostatic(resolution: int = 30, variant: str = "fixed", threads: int = 0, **params: float) -> dict[str, Any]:
    """Water column in a walled tank (free top) under gravity, after settling: pressure against
    ρ0 g (η − y) below the top layers, η the free-surface height.  ``error`` is the relative L2
    error over fluid particles deeper than 3 dx (the free-surface layer has a truncated kernel)."""
    p = {**HYDROSTATIC, **params}
    height, width, g, rho0 = p["height"], p["width"], p["g"], p["density"]
    dx = height / resolution
    c0 = 10.0 * math.sqrt(2 * g * height)
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[width, height], gravity=[0.0, -g],
                  hydrostatic=True, smoothing="grad_h" if variant == "grad_h" else "fixed", threads=threads,
                  density_diffusion=p["delta"])
    scene.add_fluid(Fluid("water", density=rho0, viscosity=p["viscosity"], sound_speed=c0))
    scene.add_region("water", Box([0.0, 0.0], [width, height]))
    for side in ("bottom", "left", "right"):
        scene.add_wall(side)
    sim = scene.build()
    core = sim.core
    t0 = time.perf_counter()
    steps = 0
    while core.time < p["t_end"] * (1 - 1e-12):
        steps += core.run_until(p["t_end"])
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


VALIDATIONS: dict[str, tuple[Callable[..., dict[str, Any]], tuple[int, ...], str]] = {
    "hydrostatic": (run_hydrostatic, (20, 30, 40), "water column at rest in a walled tank: p = rho g depth"),
    "poiseuille": (run_poiseuille, (15, 30, 45), "body-force-driven channel flow from rest vs the series solution"),
}


def main(argv: list[str] | None = None) -> int:
    """CLI entry: ``marangoni validate [NAME ...] [--json] [--resolutions N ...] [--variant V]``."""
    ap = argparse.ArgumentParser(prog="marangoni validate", description="Run validations against analytical references.")
    ap.add_argument("names", nargs="*", help=f"validations to run (default: all): {', '.join(VALIDATIONS)}")
    ap.add_argument("--json", action="store_true", help="print a JSON list of rows")
    ap.add_argument("--resolutions", type=int, nargs="+", help="particles across the characteristic length")
    ap.add_argument("--variant", default="fixed", help="scheme variant: fixed, grad_h, wendland")
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args(argv)
    names = args.names or list(VALIDATIONS)
    for n in names:
        if n not in VALIDATIONS:
            ap.error(f"unknown validation {n!r}; known: {', '.join(VALIDATIONS)}")
    rows = []
    for n in names:
        fn, default_res, _ = VALIDATIONS[n]
        for res in args.resolutions or default_res:
            row = fn(resolution=res, variant=args.variant, threads=args.threads)
            rows.append(row)
            if not args.json:
                print(f"{row['case']:<14} {row['variant']:<9} res={row['resolution']:<4} N={row['particles']:<7} "
                      f"steps={row['steps']:<7} wall={row['wall_s']:7.2f}s error={row['error']:.3e}", flush=True)
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
