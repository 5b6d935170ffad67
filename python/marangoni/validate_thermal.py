"""Heat-transfer and Marangoni validations: ``marangoni validate NAME [--json]``.

Same row format as :mod:`marangoni.validate` (``case``, ``variant``, ``resolution``,
``particles``, ``steps``, ``wall_s``, ``error`` plus extras).  :data:`THERMAL_VALIDATIONS`
maps a name to ``(function, default_resolutions, description)`` and
:data:`THERMAL_DEFAULT_VARIANTS` lists the variants ``validate NAME`` runs.

References
    two-slab, wall-conduction: steady 1D conduction (series resistances).
    pendse-esmaeeli: Pendse & Esmaeeli (2010), Int. J. Thermal Sciences 49, 1147, in the
        form of Liu, Valocchi, Zhang & Kang (2014), J. Comput. Phys. 256, 334, with the
        viscosity-ratio dependence derived in shared/notes/physics-references.md §2.
    drop-migration: 2D analogue of Young, Goldstein & Block (1959),
        U = -sigma_T G R / (2 (mu_o + mu_d)(1 + k_d/k_o)) (physics-references §1.2).

Wall temperatures
    Fixed-temperature walls hold the given surface temperature on every dummy layer.
    With that wall model the effective Dirichlet boundary lies ~0.56 dx outside the wall
    surface (matches a direct solve of the same discrete equations), which shows up as a
    first-order error in wall-conduction and pendse-esmaeeli; two-slab with equal slab
    thicknesses is insensitive to it.  Rows carry ``linearity`` / ``wall_offset_dx`` so the
    effect is visible.
"""
from __future__ import annotations

import dataclasses
import math
import time
import warnings
from typing import Any, Callable, ClassVar

import numpy as np

from .diagnostics import arrangement_isotropy, interface_gap
from .scales import VISCOUS_FORMS, flat_interface_viscosity_ratio, ygb_2d_velocity
from .scene import Box, Disk, Fluid, Scene
from .thermal import Sinusoidal
from .validation_params import StepParams, ValidationParams, param

__all__ = ["THERMAL_VALIDATIONS", "THERMAL_DEFAULT_VARIANTS", "THERMAL_PARAMETERS", "pendse_esmaeeli", "ygb_2d_velocity",
           "run_two_slab", "run_wall_conduction", "run_pendse_esmaeeli", "run_drop_migration", "run_ma_bothe",
           "TwoSlabParams", "WallConductionParams", "PendseEsmaeeliParams", "DropMigrationParams", "MaBotheParams"]


def _gap_ratio(core: Any, scene: Scene) -> float:
    """The interface gap ratio of the current particles (:func:`marangoni.diagnostics.interface_gap`)."""
    return interface_gap(core.position, core.phase, core.kind, dx=scene.dx, periodic=scene.periodic,
                         box_min=scene.domain_min, box_max=scene.domain_max)["ratio"]


def _anisotropy(core: Any, scene: Scene) -> dict[str, float]:
    """Mean first-moment anisotropy of the current arrangement in the interface band and the bulk
    (:func:`marangoni.diagnostics.arrangement_isotropy`): 0 on the starting lattice."""
    r = arrangement_isotropy(core.position, core.kind, h=scene.h, mass=core.mass, density=core.density, phase=core.phase,
                             kernel=scene.kernel, periodic=scene.periodic, box_min=scene.domain_min, box_max=scene.domain_max)
    return {"band_moment_anisotropy": r["band_anisotropy"], "bulk_moment_anisotropy": r["bulk_anisotropy"]}


def _advance(core: Any, t: float) -> int:
    steps = 0
    while core.time < t * (1 - 1e-12):
        steps += int(core.run_until(t))
    return steps


def _build(scene: Scene) -> Any:
    with warnings.catch_warnings():  # validation units are chosen for speed, not realism
        warnings.simplefilter("ignore", UserWarning)
        return scene.build()


# ---------------------------------------------------------------------------------------
# Steady conduction between two fixed-temperature walls
# ---------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class ConductionParams(ValidationParams):
    """H = 1 mm column, water-like rho c_p, low viscosity (no flow develops: no gravity)."""

    height: float = param(1.0e-3, "m", "column height H (resolution = particles across it)", gt=0)
    density: float = param(1000.0, "kg/m^3", "density", gt=0)
    conductivity: float = param(0.6, "W/(m K)", "conductivity k (of the lower slab in two-slab)", gt=0)
    heat_capacity: float = param(4000.0, "J/(kg K)", "heat capacity c_p (of the lower slab in two-slab)", gt=0)
    viscosity: float = param(1.0e-4, "Pa s", "dynamic viscosity", gt=0)
    T_hot: float = param(310.0, "K", "bottom wall temperature", gt=0)
    T_cold: float = param(300.0, "K", "top wall temperature", gt=0)
    #: the slowest mode decays like exp(-pi^2 t)
    t_end: float = param(1.2, "H^2/alpha_max", "simulated time (fixed walls)", gt=0)

    def check(self) -> None:
        if not self.T_hot > self.T_cold:
            self.fail("T_hot", f"must be above T_cold = {self.T_cold:g}")


def _column_scene(resolution: int, k_lo: float, k_hi: float, cp_lo: float, cp_hi: float, threads: int,
                  walls: str = "fixed", temperature: Any = None,
                  params: ConductionParams | None = None) -> tuple[Scene, dict[str, float]]:
    p = params or ConductionParams()
    H = p.height
    dx = H / resolution
    width = 8 * dx  # periodic: >= 3 kernel supports
    alpha = max(k_lo / (p.density * cp_lo), k_hi / (p.density * cp_hi))
    h = 1.3 * dx
    periodic = walls == "fixed"
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[width if periodic else H, H],
                  periodic=[periodic, False], threads=threads)
    c0 = alpha / h  # at rest: the acoustic limit just stays above the thermal one
    scene.add_fluid(Fluid("lo", density=p.density, viscosity=p.viscosity, sound_speed=c0,
                          conductivity=k_lo, heat_capacity=cp_lo))
    scene.add_fluid(Fluid("hi", density=p.density, viscosity=p.viscosity, sound_speed=c0,
                          conductivity=k_hi, heat_capacity=cp_hi))
    T_mid = 0.5 * (p.T_hot + p.T_cold)
    xmax = width if periodic else H
    scene.add_region("lo", Box([0.0, 0.0], [xmax, H]), temperature=T_mid if temperature is None else temperature)
    if k_hi != k_lo or cp_hi != cp_lo:
        scene.add_region("hi", Box([0.0, 0.5 * H], [xmax, H]), temperature=T_mid if temperature is None else temperature)
    if walls == "fixed":
        scene.add_wall("bottom", thermal="fixed", temperature=p.T_hot)
        scene.add_wall("top", thermal="fixed", temperature=p.T_cold)
    else:
        for side in ("bottom", "top", "left", "right"):
            scene.add_wall(side, thermal="adiabatic")
    return scene, {"H": H, "dx": dx, "alpha": alpha}


def _fit_at(y: np.ndarray, T: np.ndarray, y0: float) -> float:
    return float(np.polyval(np.polyfit(y, T, 1), y0))


#: variant -> k2 / k1 of two-slab
TWO_SLAB_RATIOS = {"k4": 4.0, "k0.25": 0.25}


@dataclasses.dataclass(frozen=True)
class TwoSlabParams(ConductionParams):
    """Two slabs of equal thickness H/2, the upper one k_ratio times as conducting and with
    k_ratio times the heat capacity (equal diffusivities)."""

    NAME: ClassVar[str] = "two-slab"
    k_ratio: float | None = param(None, "", "k_top / k_bottom (none: the variant's, 4 or 0.25)", gt=0)

    def ratio(self, variant: str | None) -> float:
        if self.k_ratio is not None:
            return self.k_ratio
        if variant not in TWO_SLAB_RATIOS:
            raise ValueError(f"variant = {variant!r}: must be one of {', '.join(TWO_SLAB_RATIOS)}")
        return TWO_SLAB_RATIOS[variant]

    def reference(self, variant: str | None = "k4") -> dict[str, Any]:
        k1, k2 = self.conductivity, self.conductivity * self.ratio(variant)
        return {"T_interface": (k1 * self.T_hot + k2 * self.T_cold) / (k1 + k2)}  # series resistances, a = b


def run_two_slab(resolution: int = 20, variant: str = "k4", threads: int = 0,
                 params: TwoSlabParams | None = None) -> dict[str, Any]:
    """Two slabs of equal thickness H/2 between walls at T_hot (bottom, k1) and T_cold (top,
    k2 = r k1); r = 4 ("k4") or 1/4 ("k0.25"), the harmonic-mean conduction of Cleary &
    Monaghan.  Interface temperature T_i = (k1 T_hot / a + k2 T_cold / b)/(k1 / a + k2 / b)
    (series resistances; a = b = H/2 at an even resolution, the lattice's interface height
    y_i = a otherwise).  Measured T_i: each slab's particle temperatures fitted by a line (the
    layer next to the interface excluded) and extrapolated to y_i; the mean of the two.
    ``error`` = |T_i - exact| / (T_hot - T_cold); resolutions below 6 leave too few rows for
    the fit and raise ValueError."""
    p = params or TwoSlabParams()
    ratio = p.ratio(variant)
    k1, cp1 = p.conductivity, p.heat_capacity
    k2, cp2 = k1 * ratio, cp1 * ratio  # equal diffusivities: both slabs settle together
    scene, g = _column_scene(resolution, k1, k2, cp1, cp2, threads, params=p)
    sim = _build(scene)
    core = sim.core
    t0 = time.perf_counter()
    steps = _advance(core, p.t_end * g["H"] ** 2 / g["alpha"])
    wall_s = time.perf_counter() - t0
    fluid = core.kind == 0
    y, T, ph = core.position[fluid, 1], core.temperature[fluid], core.phase[fluid]
    H, dx = g["H"], g["dx"]
    # the material interface lies between the last lower and the first upper particle row: at
    # H/2 for an even resolution, half a spacing off it for an odd one
    yi = 0.5 * (float(np.max(y[ph == 0])) + float(np.min(y[ph == 1])))
    lo = (ph == 0) & (y < yi - dx)
    hi = (ph == 1) & (y > yi + dx)
    for name, sel in (("lower", lo), ("upper", hi)):
        rows = len(np.unique(np.round(y[sel] / dx)))
        if rows < 2:  # one row: the line fit is singular (a resolution of 5 gave T_i off by 27 dT)
            raise ValueError(f"two-slab: resolution = {resolution} leaves {rows} particle row(s) of the {name} slab "
                             "outside the interface layer; the line fit needs 2 (resolution >= 6)")
    t_lo, t_hi = _fit_at(y[lo], T[lo], yi), _fit_at(y[hi], T[hi], yi)
    Ti = 0.5 * (t_lo + t_hi)
    a, b = yi, H - yi  # series resistances a/k1 and b/k2
    exact = (k1 / a * p.T_hot + k2 / b * p.T_cold) / (k1 / a + k2 / b)
    dT = p.T_hot - p.T_cold
    return {"case": "two-slab", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": abs(Ti - exact) / dT, "T_interface": Ti, "T_exact": exact,
            "T_interface_lo_fit": t_lo, "T_interface_hi_fit": t_hi, "max_speed": float(core.diagnostics()["max_speed"])}


@dataclasses.dataclass(frozen=True)
class WallConductionParams(ConductionParams):
    """One fluid between fixed-temperature walls, or a closed adiabatic box."""

    NAME: ClassVar[str] = "wall-conduction"
    adiabatic_t_end: float = param(0.5, "H^2/alpha", "simulated time of the adiabatic box", gt=0)

    def reference(self, variant: str | None = "fixed") -> dict[str, Any]:
        if variant == "adiabatic":
            return {"energy_drift": 0.0, "T_mixed": 0.5 * (self.T_hot + self.T_cold)}
        return {"T_bottom": self.T_hot, "T_top": self.T_cold, "gradient": -(self.T_hot - self.T_cold) / self.height}


def run_wall_conduction(resolution: int = 20, variant: str = "fixed", threads: int = 0,
                        params: WallConductionParams | None = None) -> dict[str, Any]:
    """``fixed``: one fluid between walls at T_hot (bottom) and T_cold (top): after 1.2 H^2/alpha
    the profile vs T_hot - (T_hot - T_cold) y/H (walls at the surfaces); ``error`` = max
    |T - exact| / dT; ``linearity`` = max deviation from the best-fit line / dT;
    ``wall_offset_dx`` = where the fitted line reaches the wall temperatures, beyond the
    surfaces, in dx.
    ``adiabatic``: closed box with four adiabatic walls, hot lower half, cold upper half;
    ``error`` = max relative drift of the thermal energy sum m c_p T over 0.5 H^2/alpha (and the
    mixed state must be approached: ``spread`` = final (max - min) T / dT)."""
    p = params or WallConductionParams()
    k, cp = p.conductivity, p.heat_capacity
    dT = p.T_hot - p.T_cold
    if variant == "fixed":
        scene, g = _column_scene(resolution, k, k, cp, cp, threads, params=p)
        sim = _build(scene)
        core = sim.core
        t0 = time.perf_counter()
        steps = _advance(core, p.t_end * g["H"] ** 2 / g["alpha"])
        wall_s = time.perf_counter() - t0
        fluid = core.kind == 0
        y, T = core.position[fluid, 1], core.temperature[fluid]
        H = g["H"]
        exact = p.T_hot - dT * y / H
        fit = np.polyfit(y, T, 1)
        offset = (dT / (-fit[0] * H) - 1.0) * 0.5 * H / g["dx"]
        return {"case": "wall-conduction", "variant": variant, "resolution": resolution,
                "particles": int(core.n_particles), "steps": steps, "wall_s": wall_s,
                "error": float(np.max(np.abs(T - exact)) / dT),
                "linearity": float(np.max(np.abs(T - np.polyval(fit, y))) / dT),
                "wall_offset_dx": float(offset), "max_speed": float(core.diagnostics()["max_speed"])}
    if variant != "adiabatic":
        raise ValueError(f"variant = {variant!r}: must be 'fixed' or 'adiabatic'")
    H = p.height

    def halves(x: np.ndarray) -> np.ndarray:
        return np.where(x[:, 1] < 0.5 * H, p.T_hot, p.T_cold)

    scene, g = _column_scene(resolution, k, k, cp, cp, threads, walls="adiabatic", temperature=halves, params=p)
    sim = _build(scene)
    core = sim.core
    fluid = core.kind == 0
    m = core.mass[fluid]

    def energy() -> float:
        return float(np.sum(m * core.get_field("heat_capacity")[fluid] * core.temperature[fluid]))

    e0 = energy()
    t0 = time.perf_counter()
    steps, drift = 0, 0.0
    t_end = p.adiabatic_t_end * H**2 / g["alpha"]
    for frac in (0.05, 0.1, 0.25, 0.5, 0.75, 1.0):
        steps += _advance(core, frac * t_end)
        drift = max(drift, abs(energy() - e0) / abs(e0))
    wall_s = time.perf_counter() - t0
    T = core.temperature[fluid]
    # relative to the energy that conduction moves (m c_p dT/2 per particle), not to absolute T
    e_moved = float(np.sum(m * core.get_field("heat_capacity")[fluid])) * 0.5 * dT
    return {"case": "wall-conduction", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": drift, "drift_vs_moved_energy": drift * abs(e0) / e_moved,
            "spread": float((T.max() - T.min()) / dT)}


# ---------------------------------------------------------------------------------------
# Pendse & Esmaeeli (2010): two layers, sinusoidal wall temperature
# ---------------------------------------------------------------------------------------


def pendse_esmaeeli(x: np.ndarray, y: np.ndarray, *, a: float, b: float, L: float, k1: float, k2: float,
                    mu1: float, mu2: float, T_h: float, T_c: float, T_0: float, sigma_T: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Steady temperature and velocity of the two-layer channel (physics-references §2):
    fluid 1 on top (0 <= y <= a), fluid 2 below (-b <= y <= 0), walls T(-b) = T_h + T_0 cos(pi x/L),
    T(a) = T_c, no slip, flat interface at y = 0.  Returns ``(T, u, v, U_max)``, with U_max the
    interface velocity amplitude u(x, 0) = U_max sin(pi x / L)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    lam, mu = k1 / k2, mu1 / mu2
    w = math.pi / L
    A, B = w * a, w * b
    f = 1.0 / (lam * math.sinh(B) * math.cosh(A) + math.sinh(A) * math.cosh(B))
    g = f * math.sinh(A)
    top = y >= 0
    T = np.where(
        top,
        ((T_c - T_h) * y + lam * T_c * b + T_h * a) / (a + lam * b) + T_0 * f * np.sinh(w * (a - y)) * np.cos(w * x),
        (lam * (T_c - T_h) * y + lam * T_c * b + T_h * a) / (a + lam * b)
        + T_0 * f * (math.sinh(A) * np.cosh(w * y) - lam * np.sinh(w * y) * math.cosh(A)) * np.cos(w * x),
    )
    Sa, Sb = math.sinh(A) ** 2 - A**2, math.sinh(B) ** 2 - B**2
    hh = Sa * Sb / (mu * Sb * (math.sinh(2 * A) - 2 * A) + Sa * (math.sinh(2 * B) - 2 * B))
    U = -T_0 * sigma_T / mu2 * g * hh
    c1 = (math.sinh(A) ** 2 / Sa, -w * a**2 / Sa, (2 * A - math.sinh(2 * A)) / (2 * Sa))
    c2 = (math.sinh(B) ** 2 / Sb, -w * b**2 / Sb, (math.sinh(2 * B) - 2 * B) / (2 * Sb))
    C1 = np.where(top, c1[0], c2[0])
    C2 = np.where(top, c1[1], c2[1])
    C3 = np.where(top, c1[2], c2[2])
    u = U * ((C1 + w * (C2 + C3 * y)) * np.cosh(w * y) + (C3 + w * C1 * y) * np.sinh(w * y)) * np.sin(w * x)
    v = -w * U * (C1 * y * np.cosh(w * y) + (C2 + C3 * y) * np.sinh(w * y)) * np.cos(w * x)
    return T, u, v, U


#: variant -> (a/L, b/L, k_top/k_bottom, mu_top/mu_bottom).  "k1", "k0.2": the Liu et al.
#: (2014) cases; "unequal": a top layer 2/3 as thick as the bottom one and half as
#: conducting, whose viscosity (None: flat_interface_viscosity_ratio, 0.292 at b = 1.5 a)
#: makes the flat interface carry no normal-stress jump, so that the flat-interface
#: reference is exact at the run's Ca.  b is rounded to whole spacings (an odd resolution
#: gives b = 22 dx for 1.5 a = 22.5) and the ratio taken for the rounded layers.
PE_VARIANTS: dict[str, tuple[float, float, float, float | None]] = {
    "k1": (0.5, 0.5, 1.0, 1.0), "k0.2": (0.5, 0.5, 0.2, 1.0), "unequal": (0.5, 0.75, 0.5, None)}
@dataclasses.dataclass(frozen=True)
class PendseEsmaeeliParams(StepParams):
    """SI parameters: a = 1 mm layers (for a = L/2), rho = 1000, mu_bottom = 1e-2 Pa s, Pr = 1 in
    the bottom layer, T_h = 20 + 273.15 K, T_c = T_ref = 10 + 273.15, T_0 = 4 K, and sigma_T such
    that Re = Ma = 0.1 at U_max for case k1; sigma_0 such that Ca ~ 5e-3.  The layer
    thicknesses and the property ratios default to the variant's (:data:`PE_VARIANTS`)."""

    NAME: ClassVar[str] = "pendse-esmaeeli"
    L: float = param(2.0e-3, "m", "half wavelength of the wall temperature (the channel is 2 L long)", gt=0)
    rho: float = param(1000.0, "kg/m^3", "density of both layers", gt=0)
    mu2: float = param(1.0e-2, "Pa s", "bottom-layer viscosity", gt=0)
    k2: float = param(5.0, "W/(m K)", "bottom-layer conductivity (c_p follows from Pr = 1)", gt=0)
    T_h: float = param(293.15, "K", "mean bottom-wall temperature", gt=0)
    T_c: float = param(283.15, "K", "top-wall temperature (also T_ref of sigma)", gt=0)
    T_0: float = param(4.0, "K", "amplitude of the bottom-wall cosine", gt=0)
    sigma_T: float = param(-7.5e-5, "N/(m K)", "dsigma/dT (times min(1, mu_top/mu_bottom))")
    sigma_0: float = param(2.0e-3, "N/m", "surface tension at T_ref", gt=0)
    t_end: float = param(1.5, "(a+b)^2/alpha_max", "simulated time", gt=0)
    a_over_L: float | None = param(None, "L", "top-layer thickness a (none: the variant's)", gt=0)
    b_over_L: float | None = param(None, "L", "bottom-layer thickness b (none: the variant's)", gt=0)
    k_ratio: float | None = param(None, "", "k_top / k_bottom (none: the variant's)", gt=0)
    mu_ratio: float | None = param(None, "", "mu_top / mu_bottom (none: the variant's, or the flat-interface ratio)", gt=0)

    def check(self) -> None:
        if self.sigma_T == 0:
            self.fail("sigma_T", "must be nonzero (the errors are relative to the Marangoni flow it drives)")
        if not self.T_0 < self.T_h:
            self.fail("T_0", f"must be below T_h = {self.T_h:g} K")

    def layers(self, base: str, resolution: int | None = None) -> tuple[float, float, float, float, float]:
        """(a, b, k_top/k_bottom, mu_top/mu_bottom, sigma_T) of variant ``base``; with a
        ``resolution``, b rounded to whole spacings (dx = a / resolution)."""
        if base not in PE_VARIANTS:
            raise ValueError(f"variant = {base!r}: must be one of {', '.join(PE_VARIANTS)}")
        af, bf, lam, mur = PE_VARIANTS[base]
        af = af if self.a_over_L is None else self.a_over_L
        bf = bf if self.b_over_L is None else self.b_over_L
        lam = lam if self.k_ratio is None else self.k_ratio
        mur = mur if self.mu_ratio is None else self.mu_ratio
        L = self.L
        a = af * L
        b = bf * L
        if resolution is not None:
            dx = a / resolution
            nb = bf * L / dx
            b = bf * L if abs(nb - round(nb)) < 1e-9 else round(nb) * dx
        mur = flat_interface_viscosity_ratio(a, b, L) if mur is None else mur
        # sigma_T scaled with a thinner top fluid so that Re (top layer) stays ~0.1 as in k1
        return a, b, lam, mur, self.sigma_T * min(1.0, mur)

    def reference(self, variant: str | None = "k1") -> dict[str, Any]:
        a, b, lam, mur, sigma_T = self.layers((variant or "k1").partition("/")[0])
        k1, mu1 = lam * self.k2, mur * self.mu2
        _, _, _, U = pendse_esmaeeli(np.zeros(1), np.zeros(1), a=a, b=b, L=self.L, k1=k1, k2=self.k2, mu1=mu1,
                                     mu2=self.mu2, T_h=self.T_h, T_c=self.T_c, T_0=self.T_0, sigma_T=sigma_T)
        return {"U_max": U, "U_max_dimensionless": U * self.mu2 / (self.T_0 * abs(sigma_T)),
                "T_interface_mean": (lam * self.T_c * b + self.T_h * a) / (a + lam * b),
                "Re": self.rho * abs(U) * a / mu1, "Ca": mu1 * abs(U) / self.sigma_0, "b_over_a": b / a,
                "mu_top_over_bottom": mur, "sigma_T": sigma_T}


#: Shifting weights of the "/shifting" variants, chosen on k1 at 10 across (docs/validation.md):
#: A_rho = 1 (2 is unstable), A_C = 0.003 (0.001-0.006 scanned; more adds velocity noise).
PE_SHIFTING = {"density_gradient": 1.0, "concentration": 0.003}


def pendse_esmaeeli_scene(resolution: int = 10, variant: str = "k1", threads: int = 0,
                          params: PendseEsmaeeliParams | None = None) -> tuple[Scene, dict[str, Any]]:
    """The two-layer channel of :func:`run_pendse_esmaeeli`, unbuilt, with what the run needs
    to compare against the reference: the layers a, b, half wavelength L, conductivities,
    viscosities, sigma_T, U_max of the reference, dx and the run's stop time."""
    base, _, flavour = variant.partition("/")
    if base not in PE_VARIANTS or flavour not in ("", "eulerian", "shifting"):
        raise ValueError(f"variant = {variant!r}: must be one of {', '.join(PE_VARIANTS)}, optionally with '/eulerian' or '/shifting'")
    # "/eulerian": particles held in place (Re = Ma = 0 exactly, flat interface), which
    # separates the discrete Marangoni/viscous operators from Lagrangian particle disorder.
    # Held particles carry no kinematic condition at the interface (fluid may cross it): the
    # run is only right where the flat interface balances the normal stress as well, which
    # every variant's viscosity ratio ensures (flat_interface_viscosity_ratio).
    # "/shifting": Lagrangian with the interface-aware particle shifting (PE_SHIFTING).
    eulerian = flavour == "eulerian"
    extra: dict[str, Any] = {"formulation": "paper", "advection": False} if eulerian else {}
    # Unequal viscosities on moving particles get the Scene's central viscous form, which
    # carries the normal viscous stress jump 2[mu] dv_n/dn (scales.resolved_viscous_form).
    # The held check of the operators keeps the correction it was converged with
    # (|u| 7.6 % at 20 across against 9.3 % with the central form; docs/validation.md), and the
    # CSF's split of the Marangoni traction: split by viscosity, fluid crosses the held interface
    # (the cos mode of v beside it -0.079 / -0.036 U_max at 10 / 20 across, against 0.003 / 0.010).
    # The same holds for the interface's tangential gradient on the unequal layers: the
    # crossing is set by the first moment of the band's traction across it, and with the
    # gradient carried to the interface it is 0.031 / 0.018 (U_max 7.3 / 2.7 % against
    # 9.1 / 4.3 %); held k1 and k0.2 layers cross less with it and keep the default.
    if eulerian:
        extra["viscous_transpose"] = True
        extra["marangoni_split"] = "csf"
        if base == "unequal":
            extra["marangoni_gradient"] = "local"
    if flavour == "shifting":
        extra["particle_shifting"] = PE_SHIFTING
    P = params or PendseEsmaeeliParams()
    L = P.L
    a, b, lam, mur, sigma_T = P.layers(base, resolution)
    dx = a / resolution
    k2, mu2, rho = P.k2, P.mu2, P.rho
    cp2 = k2 / (rho * (mu2 / rho))  # Pr = 1 below: alpha = nu
    k1, mu1 = lam * k2, mur * mu2
    cp1 = cp2  # alpha_top = lam alpha_bottom
    alpha_max = max(k1, k2) / (rho * cp2)
    _, _, _, U = pendse_esmaeeli(np.zeros(1), np.zeros(1), a=a, b=b, L=L, k1=k1, k2=k2, mu1=mu1, mu2=mu2,
                                 T_h=P.T_h, T_c=P.T_c, T_0=P.T_0, sigma_T=sigma_T)
    Tif = (lam * P.T_c * b + P.T_h * a) / (a + lam * b)  # mean interface temperature
    scene = Scene(dim=2, dx=dx, domain_min=[-L, 0.0], domain_max=[L, a + b], periodic=[True, False],
                  threads=threads, length_scale=a, **extra)
    # 10 U (0.01 m/s) went unstable (density +100 % near the interface by t ~ 0.2 s at
    # resolution 10); 0.5 m/s keeps the density variation ~0.05 %
    c0 = max(500.0 * U, 0.5)
    scene.add_fluid(Fluid("bottom", density=rho, viscosity=mu2, sound_speed=c0, conductivity=k2, heat_capacity=cp2))
    scene.add_fluid(Fluid("top", density=rho, viscosity=mu1, sound_speed=c0, conductivity=k1, heat_capacity=cp1))

    def t_init(pos: np.ndarray) -> np.ndarray:  # the conduction profile without the cosine part
        yy = pos[:, 1] - b
        return np.where(yy >= 0, Tif + (P.T_c - Tif) * yy / a, Tif + (Tif - P.T_h) * yy / b)

    scene.add_region("bottom", Box([-L, 0.0], [L, a + b]), temperature=t_init)
    scene.add_region("top", Box([-L, b], [L, a + b]), temperature=t_init)
    scene.add_wall("bottom", thermal="fixed", temperature=Sinusoidal(P.T_h, P.T_0, 2 * L, axis=0))
    scene.add_wall("top", thermal="fixed", temperature=P.T_c)
    scene.add_interface(("bottom", "top"), P.sigma_0, dtension_dT=sigma_T, T_ref=Tif)
    info = {"a": a, "b": b, "L": L, "k1": k1, "k2": k2, "mu1": mu1, "mu2": mu2, "cp2": cp2, "sigma_T": sigma_T, "U": U, "dx": dx,
            "t_stop": P.t_end * (a + b) ** 2 / alpha_max, "params": P, "eulerian": eulerian}
    return P.apply_steps(scene), info


def run_pendse_esmaeeli(resolution: int = 10, variant: str = "k1", threads: int = 0, t_end: float | None = None,
                        params: PendseEsmaeeliParams | None = None) -> dict[str, Any]:
    """Two layers in a periodic channel with a sinusoidal bottom-wall temperature, run to steady
    state; ``resolution`` = particles across the top layer a.  ``error`` = err_T (the
    relative L2 error of T - T_c); the row also holds ``error_u`` (relative L2 of |u|),
    ``error_Umax`` (interface velocity amplitude at t_end), ``error_Umax_mean`` (its mean over the
    last 30 % of the run), both errors at 0.7 / 0.8 / 0.9 / 1.0 t_end (``error_u_at``,
    ``error_Umax_at``: the Lagrangian error grows with the run), the dimensionless U_max
    mu2/(T_0|sigma_T|) and ``interface_crossing``, the cos mode of v - v_exact beside the
    interface in U_max (0 for a flow that keeps to its layers).  ``t_end`` overrides ``params``."""
    P = (params or PendseEsmaeeliParams()).replace(t_end=t_end)
    scene, info = pendse_esmaeeli_scene(resolution, variant, threads, P)
    a, b, L, k1, k2, mu1, mu2, sigma_T, U, dx = (info[k] for k in ("a", "b", "L", "k1", "k2", "mu1", "mu2", "sigma_T", "U", "dx"))
    eulerian = info["eulerian"]
    sim = _build(scene)
    core = sim.core
    t_stop = info["t_stop"]
    fluid = core.kind == 0

    def state() -> tuple[np.ndarray, ...]:
        x, y = core.position[fluid, 0], core.position[fluid, 1] - b
        Tex, uex, vex, _ = pendse_esmaeeli(x, y, a=a, b=b, L=L, k1=k1, k2=k2, mu1=mu1, mu2=mu2, T_h=P.T_h,
                                           T_c=P.T_c, T_0=P.T_0, sigma_T=sigma_T)
        return x, y, core.temperature[fluid], core.velocity[fluid], Tex, uex, vex

    def amplitude(x: np.ndarray, y: np.ndarray, vel: np.ndarray, uex: np.ndarray) -> float:
        # interface velocity amplitude: the two particle rows next to the interface, projected
        # on sin(pi x / L), against the exact field at the same points
        rows = np.abs(y) < 0.75 * dx
        s = np.sin(math.pi * x[rows] / L)
        return U * float(np.dot(vel[rows, 0], s)) / float(np.dot(uex[rows], s))

    t0 = time.perf_counter()
    # The end value of U_max wanders by a few % on disordered particles although the flow is
    # steady, so its mean over the last 30 % of the run is reported as well.
    # The Lagrangian error grows with the run length (docs/validation.md), so the |u| error
    # is kept at every sample too.
    steps, samples, errors_u = 0, [], []
    fracs = (0.7, 0.8, 0.9, 1.0)
    for frac in fracs:
        steps += _advance(core, frac * t_stop)
        xs, ys, _, vs, _, us, vxs = state()
        samples.append(amplitude(xs, ys, vs, us))
        ex = np.hypot(us, vxs)
        errors_u.append(float(np.linalg.norm(np.linalg.norm(vs, axis=1) - ex) / np.linalg.norm(ex)))
    wall_s = time.perf_counter() - t0
    x, y, T, vel, Tex, uex, vex = state()
    err_T = float(np.linalg.norm(T - Tex) / np.linalg.norm(Tex - P.T_c))
    err_T_liu = float(np.linalg.norm(T - Tex) / np.linalg.norm(Tex))
    speed, speed_ex = np.linalg.norm(vel, axis=1), np.hypot(uex, vex)
    err_u = float(np.linalg.norm(speed - speed_ex) / np.linalg.norm(speed_ex))
    U_sim = samples[-1]
    U_mean = float(np.mean(samples))
    # flow through the interface: the cos(pi x/L) mode of v - v_exact in the two rows beside
    # it, in U_max (a held interface that should deform lets fluid cross, docs/validation.md)
    rows = np.abs(y) < 0.75 * dx
    cosx = np.cos(math.pi * x[rows] / L)
    crossing = float(np.dot(vel[rows, 1] - vex[rows], cosx) / np.dot(cosx, cosx)) / U
    diag = core.diagnostics()
    return {"case": "pendse-esmaeeli", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": err_T, "error_T_liu": err_T_liu, "error_u": err_u,
            "error_Umax": abs(U_sim - U) / abs(U), "U_max": U_sim, "U_max_exact": U,
            "error_Umax_mean": abs(U_mean - U) / abs(U), "U_max_mean": U_mean,
            "error_u_at": {f"{f:g}": e for f, e in zip(fracs, errors_u)},
            "error_Umax_at": {f"{f:g}": abs(u - U) / abs(U) for f, u in zip(fracs, samples)},
            "U_max_dimensionless": U_sim * mu2 / (P.T_0 * abs(sigma_T)),
            "U_max_dimensionless_exact": U * mu2 / (P.T_0 * abs(sigma_T)),
            "b_over_a": b / a, "mu_top_over_bottom": mu1 / mu2, "interface_crossing": crossing,
            "Re": P.rho * abs(U) * a / mu1, "density_variation": diag["density_variation"], "t_end": core.time,
            **_anisotropy(core, scene)}


#: The thermocapillary stability run: sigma_T of the Pendse-Esmaeeli k1 channel times this, on
#: moving particles: Re = Ma = 0.1 x 100 = 10 (issue 19, item 8).
THERMOCAPILLARY_EDGE_SCALE = 100.0


def run_thermocapillary_edge(resolution: int = 10, threads: int = 0, scale: float = THERMOCAPILLARY_EDGE_SCALE,
                             duration: float = 0.25, params: PendseEsmaeeliParams | None = None) -> dict[str, Any]:
    """The two-layer channel (:func:`pendse_esmaeeli_scene`, variant k1, moving particles) with
    sigma_T times ``scale`` (Re = Ma = 0.1 scale), run for ``duration`` thermal times
    (a + b)^2 / alpha (the reference's own run is 1.5; 0.25 is 2.5 viscous times a^2 / nu, by
    which the flow has grown to its Re = 10 level) at the automatic time step.  One row: ``status`` is ``stable`` (finite, no
    particle of one layer inside the other), ``breakdown`` (finite, but stray particles:
    the InterfaceBreakdownWarning condition) or ``unstable`` (the engine stopped with
    InstabilityError: ``message``). A non-finite state without an error is reported as an
    engine bug. ``error`` is None: the reference is a Re = Ma = 0 solution."""
    from .errors import InstabilityError

    P = params or PendseEsmaeeliParams()
    P = P.replace(sigma_T=P.sigma_T * scale)
    scene, info = pendse_esmaeeli_scene(resolution, "k1", threads, P)
    sim = _build(scene)
    core = sim.core
    a, U = info["a"], abs(info["U"])
    t_run = duration * info["t_stop"] / P.t_end
    t0 = time.perf_counter()
    status, message, steps = "stable", "", 0
    try:
        steps = _advance(core, t_run)
    except InstabilityError as exc:
        status, message = "unstable", str(exc)
    finite = all(np.all(np.isfinite(getattr(core, k))) for k in ("position", "velocity", "pressure", "density", "temperature"))
    stray = sim.stray_particles() or {}
    if not finite:
        status, message = "unstable", message or "non-finite state without an InstabilityError (engine bug)"
    elif status == "stable" and sum(stray.values()) > 0:
        status, message = "breakdown", f"stray particles {stray}"
    k2, mu2, cp2 = info["k2"], info["mu2"], info["cp2"]
    diag = core.diagnostics()
    return {"case": "thermocapillary-edge", "variant": f"k1 x{scale:g}", "resolution": resolution,
            "particles": int(core.n_particles), "steps": int(core.step_count), "wall_s": time.perf_counter() - t0,
            "error": None, "status": status, "message": message, "finite": bool(finite),
            "stray_particles": int(sum(stray.values())), "time": float(core.time), "t_run": t_run,
            "Re": P.rho * U * a / mu2, "Ma": U * a * P.rho * cp2 / k2, "U_max_reference": U,
            "max_speed": float(diag["max_speed"]), "density_variation": float(diag["density_variation"])}


# ---------------------------------------------------------------------------------------
# 2D thermocapillary drop migration
# ---------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class DropMigrationParams(ValidationParams):
    """Non-dimensional set: R = 1, rho = mu = 1 in both phases, k = c_p = 1 (Pr = 1), G = 1,
    sigma_T = -0.1 -> U_ref = 0.1: Re = Ma = 0.1, sigma_0 = 4 -> Ca = 0.025.  Unbounded
    U_2D = U_ref / (2 (1 + 1)(1 + 1)) = U_ref / 8 = 0.0125.  The drop's viscosity and
    conductivity are the outer ones times ``viscosity_ratio`` and ``conductivity_ratio``."""

    NAME: ClassVar[str] = "drop-migration"
    R: float = param(1.0, "", "drop radius (resolution = particles across it)", gt=0)
    rho: float = param(1.0, "", "density of both phases", gt=0)
    mu: float = param(1.0, "", "outer viscosity", gt=0)
    k: float = param(1.0, "", "outer conductivity", gt=0)
    cp: float = param(1.0, "", "heat capacity of both phases", gt=0)
    G: float = param(1.0, "K/length", "temperature gradient (hot bottom wall)", gt=0)
    sigma_T: float = param(-0.1, "", "dsigma/dT (negative: the drop moves to the hot wall)", lt=0)
    sigma_0: float = param(4.0, "", "surface tension at T_mid", gt=0)
    T_mid: float = param(10.0, "K", "temperature at mid-height (T_ref)")
    t_end: float = param(4.0, "R^2/nu", "simulated time", gt=0)
    viscosity_ratio: float = param(1.0, "", "mu_drop / mu_outer", gt=0)
    conductivity_ratio: float = param(1.0, "", "k_drop / k_outer", gt=0)
    transport_velocity: float | None = param(None, "", "beta of the transport-velocity formulation (Scene.transport_velocity; none: the Scene's default, 0: off)", ge=0.0, le=1.0)
    viscous_form: str | None = param(None, "", "Scene.viscous_form (none: the Scene's default, central where the viscosities differ)", choices=VISCOUS_FORMS)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        mu_d, k_d = self.mu * self.viscosity_ratio, self.k * self.conductivity_ratio
        U_ref = abs(self.sigma_T) * self.G * self.R / self.mu
        return {"U_2D": ygb_2d_velocity(self.sigma_T, self.G, self.R, self.mu, mu_d, self.k, k_d), "U_ref": U_ref,
                "Re": self.rho * U_ref * self.R / self.mu, "Ma": U_ref * self.R * self.rho * self.cp / self.k,
                "Ca": self.mu * U_ref / self.sigma_0}
#: variant -> box edge in drop radii (square periodic-x box, walls top and bottom); a variant
#: may add ``/gauge`` (Scene(laplace_gauge=True), docs/physics.md) or ``/no_marangoni``
#: (sigma_T = 0), see :func:`_box_variant`.
DROP_BOXES = {"box6": 6.0, "box10": 10.0}
#: Terminal velocity: the mean drop velocity over [0.6, 1] t_end, t_end in R^2/nu.


def _box_variant(variant: str, boxes: dict[str, float], flags: tuple[str, ...]) -> tuple[float, set[str]]:
    """``"box10/gauge"`` -> ``(10.0, {"gauge"})``: the box edge in drop radii and the flags."""
    head, *rest = variant.split("/")
    if head not in boxes or not set(rest) <= set(flags) or len(set(rest)) != len(rest):
        raise ValueError(f"variant = {variant!r}: must be one of {', '.join(boxes)}, optionally followed by "
                         + " and ".join(f"'/{f}'" for f in flags))
    return boxes[head], set(rest)


def _migration_scene(dx: float, Lb: float, R: float, G: float, T_mid: float,
                     fluids: dict[str, tuple[float, float, float, float]], sigma_0: float, sigma_T: float,
                     **scene_kw: Any) -> Scene:
    """A drop of radius R in the middle of a square box of edge Lb, periodic in x, between a hot
    bottom and a cold top wall (fixed T, gradient G about T_mid), the temperature linear at the
    start; ``fluids`` maps "outer" and "drop" to (rho, mu, k, c_p)."""
    T_hot, T_cold = T_mid + 0.5 * G * Lb, T_mid - 0.5 * G * Lb
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[Lb, Lb], periodic=[True, False], **scene_kw)
    for name in ("outer", "drop"):
        rho, mu, k, cp = fluids[name]
        scene.add_fluid(Fluid(name, density=rho, viscosity=mu, conductivity=k, heat_capacity=cp))

    def linear(pos: np.ndarray) -> np.ndarray:
        return T_hot - G * pos[:, 1]

    scene.add_region("outer", Box([0.0, 0.0], [Lb, Lb]), temperature=linear)
    scene.add_region("drop", Disk([0.5 * Lb, 0.5 * Lb], R), temperature=linear)
    scene.add_wall("bottom", thermal="fixed", temperature=T_hot)
    scene.add_wall("top", thermal="fixed", temperature=T_cold)
    scene.add_interface(("outer", "drop"), sigma_0, dtension_dT=sigma_T, T_ref=T_mid)
    return scene


def run_drop_migration(resolution: int = 8, variant: str = "box6", threads: int = 0, t_end: float | None = None,
                       surface_force: bool = True, params: DropMigrationParams | None = None) -> dict[str, Any]:
    """A circular drop (R = ``resolution`` dx) in a linear temperature field between a hot
    bottom and a cold top wall (fixed T), periodic sides, no gravity; drop and outer fluid
    with equal properties (beta = lambda = 1).  ``error`` = |U - U_2D| / U_2D with U the
    drop's mean velocity towards the hot wall late in the run.  Extras: the direction of the
    interface flow (``interface_flow_hot_to_cold``), the total surface force over
    pi |sigma_T| G R (``surface_force_ratio``), and for ``.../no_marangoni`` (sigma_T = 0)
    the velocity relative to U_2D.  ``t_end`` overrides ``params``."""
    D = (params or DropMigrationParams()).replace(t_end=t_end)
    box, flags = _box_variant(variant, DROP_BOXES, ("gauge", "no_marangoni"))
    marangoni = "no_marangoni" not in flags
    gauge = "gauge" in flags
    R = D.R
    dx = R / resolution
    Lb = box * R
    sigma_T = D.sigma_T if marangoni else 0.0
    G = D.G
    props = (D.rho, D.mu, D.k, D.cp)
    drop_props = (D.rho, D.mu * D.viscosity_ratio, D.k * D.conductivity_ratio, D.cp)
    scene = _migration_scene(dx, Lb, R, G, D.T_mid, {"outer": props, "drop": drop_props}, D.sigma_0, sigma_T,
                             threads=threads, velocity_scale=abs(D.sigma_T) * G * R / D.mu, laplace_gauge=gauge,
                             transport_velocity=D.transport_velocity, viscous_form=D.viscous_form)
    sim = _build(scene)
    core = sim.core
    nu = D.mu / D.rho
    t_stop = D.t_end * R * R / nu
    U2 = D.reference(variant)["U_2D"]
    fluid = core.kind == 0
    drop = fluid & (core.phase == 1)
    m = core.mass[drop]
    t0 = time.perf_counter()
    steps = 0
    ts, ys, vs = [], [], []
    for k in range(1, 21):
        steps += _advance(core, t_stop * k / 20)
        ts.append(core.time)
        ys.append(float(np.sum(m * core.position[drop, 1]) / m.sum()))
        vs.append(float(np.sum(m * core.velocity[drop, 1]) / m.sum()))
    wall_s = time.perf_counter() - t0
    vs_a = np.asarray(vs)
    late = np.asarray(ts) >= 0.6 * t_stop
    U_hot = float(-np.mean(vs_a[late]))  # towards the hot (bottom) wall
    U_plateau_drift = float((vs_a[late][-1] - vs_a[late][0]) / U2) if late.sum() > 1 else 0.0
    # interface flow: tangential velocity (drop frame) on interface particles, against
    # e_theta... positive means running from the hot pole (bottom) to the cold pole (top)
    pos, vel = core.position[fluid], core.velocity[fluid]
    delta = core.surface_delta[fluid]
    c = np.array([0.5 * Lb, ys[-1]])
    rel = pos - c
    r = np.linalg.norm(rel, axis=1)
    band = (delta > 0.5 * delta.max()) & (r > 0.5 * R) & (r < 1.5 * R)
    v_drop = np.array([0.0, vs[-1]])
    tang = np.stack([-rel[:, 1], rel[:, 0]], axis=1) / np.maximum(r, 1e-300)[:, None]
    # unit vector along the interface pointing from bottom pole to top pole on either side:
    # sign(x - xc) * e_theta points upwards on both halves
    up = tang * np.sign(rel[:, 0])[:, None]
    flow_up = float(np.mean(np.sum((vel - v_drop)[band] * up[band], axis=1))) if np.any(band) else float("nan")
    row = {"case": "drop-migration", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
           "steps": steps, "wall_s": wall_s, "error": abs(U_hot - U2) / U2, "U": U_hot, "U_2D": U2,
           "U_over_U2D": U_hot / U2, "box_over_R": box, "plateau_drift": U_plateau_drift,
           "interface_flow": flow_up / U2, "interface_flow_hot_to_cold": bool(flow_up > 0),
           "moves_to_hot": bool(U_hot > 0), "density_variation": core.diagnostics()["density_variation"],
           "interface_gap": _gap_ratio(core, scene), **_anisotropy(core, scene),
           "velocity_history": vs, "time_history": ts}
    if not marangoni:
        row["error"] = abs(U_hot) / U2  # relative to the sigma_T != 0 velocity scale
    if surface_force:
        scale = abs(D.sigma_T) * G * R * math.pi
        row["surface_force_ratio"] = _surface_force(sim, scale)
        # the CSF's own net force, which the closed-interface balance removed in the last step
        removed = core.surface_force_removed()
        row["surface_force_removed_ratio"] = None if removed is None else float(np.linalg.norm(removed)) / scale
    return row


@dataclasses.dataclass(frozen=True)
class MaBotheParams(ValidationParams):
    """Herrmann et al. (2008) / Ma & Bothe (2011) 2D benchmark (physics-references §1.3): SI,
    ambient fluid below, every drop property ``ratio`` (0.5) times the ambient one (beta =
    lambda = 0.5); U_ref = |sigma_T| G R / mu_o = 0.024 m/s, Re = Ma = 0.72, Ca = 0.0576, Pr = 1."""

    NAME: ClassVar[str] = "ma-bothe"
    R: float = param(1.44e-3, "m", "drop radius (resolution = particles across it)", gt=0)
    rho: float = param(500.0, "kg/m^3", "ambient density", gt=0)
    mu: float = param(0.024, "Pa s", "ambient viscosity", gt=0)
    k: float = param(2.4e-6, "W/(m K)", "ambient conductivity", gt=0)
    cp: float = param(1.0e-4, "J/(kg K)", "ambient heat capacity", gt=0)
    ratio: float = param(0.5, "", "every drop property over the ambient one", gt=0)
    G: float = param(200.0, "K/m", "temperature gradient (hot bottom wall)", gt=0)
    sigma_T: float = param(-0.002, "N/(m K)", "dsigma/dT (negative: the drop moves to the hot wall)", lt=0)
    sigma_0: float = param(0.01, "N/m", "surface tension at T_mid", gt=0)
    T_mid: float = param(290.0, "K", "temperature at mid-height (T_ref)", gt=0)
    t_end: float = param(4.0, "R/U_ref", "simulated time", gt=0)
    transport_velocity: float | None = param(None, "", "beta of the transport-velocity formulation (Scene.transport_velocity; none: the Scene's default, 0: off)", ge=0.0, le=1.0)
    viscous_form: str | None = param(None, "", "Scene.viscous_form (none: the Scene's default, central where the viscosities differ)", choices=VISCOUS_FORMS)

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        U_ref = abs(self.sigma_T) * self.G * self.R / self.mu
        q = self.ratio
        return {"U_2D": ygb_2d_velocity(self.sigma_T, self.G, self.R, self.mu, q * self.mu, self.k, q * self.k),
                "U_ref": U_ref, "Re": self.rho * U_ref * self.R / self.mu,
                "Ma": U_ref * self.R * self.rho * self.cp / self.k, "Ca": self.mu * U_ref / self.sigma_0}
#: variant -> square box edge in drop radii (periodic x, fixed-T walls top and bottom),
#: optionally with ``/gauge``.
MA_BOTHE_BOXES = {"box8": 8.0, "box12": 12.0}
#: t_end is in t_ref = R / U_ref (the viscous and thermal times R^2/nu = R^2/alpha are 0.72 t_ref).


def run_ma_bothe(resolution: int = 8, variant: str = "box8", threads: int = 0, t_end: float | None = None,
                 params: MaBotheParams | None = None) -> dict[str, Any]:
    """The 2D thermocapillary benchmark of Herrmann et al. (2008, Phys. Fluids 20, 012103) and
    Ma & Bothe (2011, Int. J. Multiphase Flow 37, 1045): Re = Ma = 0.72, all property ratios
    0.5, a drop of R = ``resolution`` dx starting at rest in the middle of a linear temperature
    field.  There is no closed-form answer at finite Re, Ma; the unbounded creeping-flow value
    0.2222 U_ref (2D YGB with beta = lambda = 0.5) is the reference it is compared with
    (``error`` = |U - U_2D| / U_2D, U the mean velocity toward the hot wall over the last 30 %
    of the run; ``plateau_drift`` = its change over that window / U_2D).  ``t_end`` overrides ``params``."""
    box, flags = _box_variant(variant, MA_BOTHE_BOXES, ("gauge",))
    P = (params or MaBotheParams()).replace(t_end=t_end)
    R, G, q = P.R, P.G, P.ratio
    dx = R / resolution
    Lb = box * R
    U_ref = abs(P.sigma_T) * G * R / P.mu
    fluids = {name: tuple(f * getattr(P, key) for key in ("rho", "mu", "k", "cp")) for name, f in (("outer", 1.0), ("drop", q))}
    scene = _migration_scene(dx, Lb, R, G, P.T_mid, fluids, P.sigma_0, P.sigma_T, threads=threads,
                             velocity_scale=U_ref, length_scale=R, laplace_gauge="gauge" in flags,
                             transport_velocity=P.transport_velocity, viscous_form=P.viscous_form)
    sim = _build(scene)
    core = sim.core
    t_stop = P.t_end * R / U_ref
    U2 = P.reference(variant)["U_2D"]
    drop = (core.kind == 0) & (core.phase == 1)
    m = core.mass[drop]
    t0 = time.perf_counter()
    steps, ts, vs = 0, [], []
    for k in range(1, 41):
        steps += _advance(core, t_stop * k / 40)
        ts.append(core.time / (R / U_ref))
        vs.append(float(-np.sum(m * core.velocity[drop, 1]) / m.sum()))  # towards the hot (bottom) wall
    wall_s = time.perf_counter() - t0
    late = np.asarray(ts) >= 0.7 * ts[-1]
    U = float(np.mean(np.asarray(vs)[late]))
    return {"case": "ma-bothe", "variant": variant, "resolution": resolution, "particles": int(core.n_particles),
            "steps": steps, "wall_s": wall_s, "error": abs(U - U2) / U2, "U": U, "U_2D": U2,
            "U_over_U_ref": U / U_ref, "U_2D_over_U_ref": U2 / U_ref, "box_over_R": Lb / R,
            "plateau_drift": float((np.asarray(vs)[late][-1] - np.asarray(vs)[late][0]) / U2),
            "Re": P.rho * U_ref * R / P.mu, "Ca": P.mu * U_ref / P.sigma_0,
            "density_variation": core.diagnostics()["density_variation"], "interface_gap": _gap_ratio(core, scene),
            **_anisotropy(core, scene), "velocity_history_over_U_ref": [v / U_ref for v in vs], "time_history_over_t_ref": ts}


def _surface_force(sim: Any, scale: float) -> float | None:
    """|sum_i m_i a_surface,i| / scale over the fluid (None without an interface)."""
    core = sim.core
    if not sim.config.get("interfaces"):
        return None
    a_s = core.get_field("surface_acceleration")
    fluid = core.kind == 0
    return float(np.linalg.norm(np.sum(core.mass[fluid, None] * a_s[fluid], axis=0)) / scale)


THERMAL_VALIDATIONS: dict[str, tuple[Callable[..., Any], tuple[int, ...], str]] = {
    "two-slab": (run_two_slab, (10, 20, 40), "steady conduction through two slabs, k2/k1 = 4 and 1/4: interface T"),
    "wall-conduction": (run_wall_conduction, (20, 40, 80), "linear profile between fixed-T walls; energy in an adiabatic box"),
    "pendse-esmaeeli": (run_pendse_esmaeeli, (10, 15, 20), "two-layer channel, sinusoidal wall T: T, |u|, U_max (Pendse & Esmaeeli 2010)"),
    "drop-migration": (run_drop_migration, (6, 8, 10), "2D thermocapillary drop migration vs the 2D YGB velocity; box-size study"),
    "ma-bothe": (run_ma_bothe, (6, 8, 10), "Herrmann / Ma & Bothe 2D benchmark (Re = Ma = 0.72, ratios 0.5) vs 0.2222 U_ref"),
}
#: name -> the parameter dataclass of the validation (``marangoni validate NAME --show``).
THERMAL_PARAMETERS: dict[str, type[ValidationParams]] = {
    c.NAME: c for c in (TwoSlabParams, WallConductionParams, PendseEsmaeeliParams, DropMigrationParams, MaBotheParams)}
THERMAL_DEFAULT_VARIANTS: dict[str, tuple[str | None, ...]] = {
    "two-slab": ("k4", "k0.25"),
    "wall-conduction": ("fixed", "adiabatic"),
    "pendse-esmaeeli": ("k1", "k0.2", "unequal", "k1/eulerian", "unequal/eulerian"),
    "drop-migration": ("box6", "box10", "box6/gauge", "box10/gauge", "box6/no_marangoni"),
    "ma-bothe": ("box8", "box12", "box8/gauge"),
}
