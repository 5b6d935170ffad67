"""Heat transfer on the Python side: property laws of temperature, thermal wall
conditions, temperature profiles, plausibility checks and dimensionless groups.

Property laws (paper §III.B; DESIGN §2 ``materials``)
    A fluid's ``viscosity``, ``conductivity`` and ``heat_capacity`` are each a number or a
    law of the temperature T [K].  The engine re-evaluates them every step from T; the
    Python objects here give the engine's configuration (:meth:`Law.to_config`) and can be
    evaluated with numpy (``law(T)``) for checks and plots:

    ========================================  ===============================================
    ``Constant(v)``                           v
    ``Linear(value, slope, T_ref)``           value + slope (T - T_ref)
    ``Table(T, values)``                      linear interpolation, clamped at the ends
    ``PaperViscosity(mu0)``                   mu0 / (1 + 0.0337 t + 0.000221 t^2), t = T - 273.15
                                              (the paper's water law; "poiseuille" in case files)
    ``Quadratic(c0, c1, c2)``                 c0 + c1 T + c2 T^2 (T in K)
    ========================================  ===============================================

    The paper's water conductivity law ``Quadratic(-1.95626, 0.178, -3.95068e-5)`` gives
    about 47 W/(m K) at 293 K, some 80 times water's 0.6: it is shipped as printed
    (:data:`PAPER_WATER_CONDUCTIVITY`) and :func:`check_plausible` warns about it.

Thermal walls
    ``"adiabatic"`` (code 0: the wall takes the kernel average of the fluid temperature, so
    no heat crosses it), ``"fixed"`` (1: the wall particles hold a given temperature, a
    constant or a function of position such as :class:`Sinusoidal`), ``"flux"`` (2: a heat
    flux q [W/m^2] into the fluid through the wall surface).  The unit wall normal points
    into the fluid (:func:`wall_normal`).

Dimensionless groups (physics-references §1.0; radius-based)
    U_ref = -sigma_T |grad T| R / mu_c,  Re = rho_c U_ref R / mu_c,  Ma = U_ref R / alpha_c,
    Ca = mu_c U_ref / sigma_0,  Pr = nu_c / alpha_c,  Bo = |rho_d - rho_c| |g| R^2 / sigma_0,
    with c the continuous (first) and d the drop (second) fluid of the interface and the
    properties evaluated at the reference temperature.  See :func:`dimensionless_groups`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping, Sequence, Union

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .scene import Scene

__all__ = [
    "Law", "Constant", "Linear", "Table", "PaperViscosity", "Quadratic", "as_law", "law_to_config",
    "law_from_config", "PLAUSIBLE", "check_plausible", "PAPER_WATER_CONDUCTIVITY", "PAPER_VISCOSITY_COEFFS",
    "WALL_THERMAL", "wall_normal", "Profile", "Sinusoidal", "LinearProfile", "profile_from_config",
    "dimensionless_groups", "format_groups", "LAW_NAMES",
]

# --------------------------------------------------------------------------------------
# Property laws
# --------------------------------------------------------------------------------------

#: Coefficients of the paper's viscosity law mu0 / (1 + a t + b t^2), t in deg C (§III.B).
PAPER_VISCOSITY_COEFFS = (0.0337, 0.000221)


class Law:
    """A property as a function of temperature T [K]."""

    law: str = ""

    def __call__(self, T: Any) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def to_config(self) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError

    def describe(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_config().items() if k != "law")
        return f"{self.law}({args})"

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.to_config().items() if k != 'law')})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Law) and self.to_config() == other.to_config()

    def __hash__(self) -> int:
        return hash(repr(self))


def _num(name: str, v: Any) -> float:
    if isinstance(v, bool):
        raise ValueError(f"{name} = {v!r}: must be a number")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {v!r}: must be a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {v!r}: must be a finite number")
    return x


class Constant(Law):
    """``value`` at every temperature."""

    law = "constant"

    def __init__(self, value: float) -> None:
        self.value = _num("constant.value", value)

    def __call__(self, T: Any) -> np.ndarray:
        return np.full(np.shape(T), self.value, dtype=float)

    def to_config(self) -> dict[str, Any]:
        return {"law": "constant", "value": self.value}


class Linear(Law):
    """``value + slope (T - T_ref)``."""

    law = "linear"

    def __init__(self, value: float, slope: float, T_ref: float) -> None:
        self.value = _num("linear.value", value)
        self.slope = _num("linear.slope", slope)
        self.T_ref = _num("linear.T_ref", T_ref)

    def __call__(self, T: Any) -> np.ndarray:
        return self.value + self.slope * (np.asarray(T, dtype=float) - self.T_ref)

    def to_config(self) -> dict[str, Any]:
        return {"law": "linear", "value": self.value, "slope": self.slope, "T_ref": self.T_ref}


class Table(Law):
    """Linear interpolation in a table ``(T [K], values)``, clamped at the ends
    (the paper's Table 1 for silicone oil is one)."""

    law = "table"

    def __init__(self, T: Sequence[float], values: Sequence[float]) -> None:
        t = np.asarray(T, dtype=float)
        v = np.asarray(values, dtype=float)
        if t.ndim != 1 or v.shape != t.shape or len(t) < 1:
            raise ValueError(f"table: T = {list(np.ravel(t))!r} and values = {list(np.ravel(v))!r}: must be two lists of the same length >= 1")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("table: T and values must be finite numbers")
        if np.any(np.diff(t) <= 0):
            raise ValueError(f"table: T = {t.tolist()!r}: must be strictly increasing [K]")
        self.T = t
        self.values = v

    def __call__(self, T: Any) -> np.ndarray:
        return np.interp(np.asarray(T, dtype=float), self.T, self.values)

    def to_config(self) -> dict[str, Any]:
        return {"law": "table", "T": self.T.tolist(), "values": self.values.tolist()}


class PaperViscosity(Law):
    """The paper's viscosity law ``mu0 / (1 + 0.0337 t + 0.000221 t^2)`` with
    t = T - 273.15 (deg C); ``mu0`` is the viscosity at 0 deg C (Poiseuille's fit for water)."""

    law = "paper_viscosity"

    def __init__(self, mu0: float) -> None:
        self.mu0 = _num("paper_viscosity.mu0", mu0)
        if self.mu0 <= 0:
            raise ValueError(f"paper_viscosity.mu0 = {mu0!r}: must be > 0 Pa s")

    def __call__(self, T: Any) -> np.ndarray:
        t = np.asarray(T, dtype=float) - 273.15
        a, b = PAPER_VISCOSITY_COEFFS
        return self.mu0 / (1.0 + a * t + b * t * t)

    def to_config(self) -> dict[str, Any]:
        return {"law": "paper_viscosity", "mu0": self.mu0}


class Quadratic(Law):
    """``c0 + c1 T + c2 T^2`` with T in K."""

    law = "quadratic"

    def __init__(self, c0: float, c1: float, c2: float) -> None:
        self.c0 = _num("quadratic.c0", c0)
        self.c1 = _num("quadratic.c1", c1)
        self.c2 = _num("quadratic.c2", c2)

    def __call__(self, T: Any) -> np.ndarray:
        T = np.asarray(T, dtype=float)
        return self.c0 + self.c1 * T + self.c2 * T * T

    def to_config(self) -> dict[str, Any]:
        return {"law": "quadratic", "c0": self.c0, "c1": self.c1, "c2": self.c2}


#: The paper's water conductivity law as printed (§III.B): ~47 W/(m K) at 293 K, about
#: 80 x water's 0.6 W/(m K). Shipped as printed; :func:`check_plausible` warns about it.
PAPER_WATER_CONDUCTIVITY = Quadratic(-1.95626, 0.178, -3.95068e-5)

#: Law names accepted in configurations and case files ("poiseuille" = "paper_viscosity",
#: DESIGN §6).
LAW_NAMES = ("constant", "linear", "table", "paper_viscosity", "poiseuille", "quadratic")
_LAW_KEYS = {
    "constant": ("value",),
    "linear": ("value", "slope", "T_ref"),
    "table": ("T", "values"),
    "paper_viscosity": ("mu0",),
    "poiseuille": ("mu0",),
    "quadratic": ("c0", "c1", "c2"),
}

PropertyLike = Union[float, int, Law]


def law_from_config(d: Mapping[str, Any], name: str = "law") -> Law:
    """A :class:`Law` from its configuration / case-file table, e.g.
    ``{"law": "linear", "value": 1e-3, "slope": -2e-5, "T_ref": 293}``.
    Also accepts ``{"table": {"T": [...], "values": [...]}}`` (DESIGN §6)."""
    if not isinstance(d, Mapping):
        raise ValueError(f"{name} = {d!r}: must be a number or a law table such as {{ law = \"linear\", ... }}")
    if "law" not in d and set(d) == {"table"} and isinstance(d["table"], Mapping):
        d = {"law": "table", **d["table"]}
    kind = d.get("law")
    if kind not in _LAW_KEYS:
        raise ValueError(f"{name}.law = {kind!r}: must be one of {', '.join(map(repr, LAW_NAMES))}")
    keys = _LAW_KEYS[kind]
    extra = [k for k in d if k != "law" and k not in keys]
    if extra:
        raise ValueError(f"{name}.{extra[0]}: unknown key for law {kind!r} (allowed: law, {', '.join(keys)})")
    missing = [k for k in keys if k not in d]
    if missing:
        raise ValueError(f"{name}.{missing[0]}: missing (law {kind!r} needs {', '.join(keys)})")
    if kind == "constant":
        return Constant(d["value"])
    if kind == "linear":
        return Linear(d["value"], d["slope"], d["T_ref"])
    if kind == "table":
        return Table(d["T"], d["values"])
    if kind in ("paper_viscosity", "poiseuille"):
        return PaperViscosity(d["mu0"])
    return Quadratic(d["c0"], d["c1"], d["c2"])


def as_law(v: Any, name: str = "property") -> Law:
    """A number, a :class:`Law` or a law table -> a :class:`Law`."""
    if isinstance(v, Law):
        return v
    if isinstance(v, Mapping):
        return law_from_config(v, name)
    return Constant(_num(name, v))


def law_to_config(v: Any) -> Any:
    """Engine form of a property: numbers stay numbers, laws become their dicts."""
    if isinstance(v, Constant):
        return v.value
    if isinstance(v, Law):
        return v.to_config()
    return v


def is_constant(v: Any) -> bool:
    return not isinstance(v, Law) or isinstance(v, Constant)


def value_at(v: Any, T: float) -> float:
    """A property (number or law) at temperature T."""
    if isinstance(v, Law):
        return float(v(T))
    return float(v)


# --------------------------------------------------------------------------------------
# Plausibility of property values (warn, never refuse: the paper's data must stay runnable)
# --------------------------------------------------------------------------------------

#: Plausible ranges for liquids, SI units: viscosity [Pa s], conductivity [W/(m K)],
#: heat capacity [J/(kg K)].  Values outside are warned about by :func:`check_plausible`.
PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "viscosity": (1.0e-6, 10.0, "Pa s"),
    "conductivity": (0.01, 5.0, "W/(m K)"),
    "heat_capacity": (100.0, 1.0e4, "J/(kg K)"),
}


def check_plausible(fluid: str, prop: str, value: Any, temperatures: Sequence[float] | np.ndarray,
                    ranges: Mapping[str, tuple[float, float, str]] | None = None) -> list[str]:
    """Warn (``UserWarning``) when the property ``prop`` of ``fluid`` (a number or a
    :class:`Law`) leaves its plausible range at any of ``temperatures`` [K].

    Returns the warning texts (one per property at most: the worst temperature is named).
    Scenes in non-SI or non-dimensional units (the validations) pass their own ``ranges``
    or silence the warnings.
    """
    ranges = PLAUSIBLE if ranges is None else ranges
    if prop not in ranges or value is None:
        return []
    lo, hi, unit = ranges[prop]
    T = np.atleast_1d(np.asarray(temperatures, dtype=float))
    T = T[np.isfinite(T)]
    if len(T) == 0:
        return []
    vals = np.atleast_1d(value(T)) if isinstance(value, Law) else np.full(len(T), float(value))
    bad = (vals < lo) | (vals > hi) | ~np.isfinite(vals)
    if not np.any(bad):
        return []
    # the worst offender (largest factor outside the range)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(vals > hi, vals / hi, np.where(vals > 0, lo / vals, np.inf))
    k = int(np.nanargmax(np.where(bad, factor, -np.inf)))
    law = value.describe() if isinstance(value, Law) else "constant"
    msg = (f"fluid '{fluid}': {prop} = {vals[k]:.4g} {unit} at T = {T[k]:.2f} K from law {law} is outside "
           f"the plausible range [{lo:g}, {hi:g}] {unit} for a liquid (check the law and its units)")
    warnings.warn(msg, UserWarning, stacklevel=3)
    return [msg]


# --------------------------------------------------------------------------------------
# Thermal walls and temperature profiles
# --------------------------------------------------------------------------------------

#: Wall thermal condition -> engine code (particles["wall_thermal"]).
WALL_THERMAL = {"adiabatic": 0, "fixed": 1, "flux": 2}


def wall_normal(side: str, dim: int) -> np.ndarray:
    """Unit normal of a wall side pointing INTO the fluid (bottom: +y in 2D, +z in 3D)."""
    from .scene import _side_axes

    axis, end = _side_axes(dim)[side]
    n = np.zeros(dim)
    n[axis] = -1.0 if end else 1.0
    return n


class Profile:
    """A temperature field T(positions (M, D)) -> (M,) that a case file can hold."""

    kind: str = ""

    def __call__(self, positions: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def to_config(self) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.to_config().items() if k != 'profile')})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Profile) and self.to_config() == other.to_config()

    def __hash__(self) -> int:
        return hash(repr(self))


@dataclass(eq=False, repr=False)
class Sinusoidal(Profile):
    """``mean + amplitude cos(2 pi (x_axis - origin) / wavelength)`` (Pendse & Esmaeeli's
    heated wall: mean = T_h, amplitude = T_0, wavelength = 2L, axis = 0)."""

    mean: float
    amplitude: float
    wavelength: float
    axis: int = 0
    origin: float = 0.0
    kind = "sinusoidal"

    def __post_init__(self) -> None:
        self.mean = _num("sinusoidal.mean", self.mean)
        self.amplitude = _num("sinusoidal.amplitude", self.amplitude)
        self.wavelength = _num("sinusoidal.wavelength", self.wavelength)
        self.origin = _num("sinusoidal.origin", self.origin)
        if self.wavelength <= 0:
            raise ValueError(f"sinusoidal.wavelength = {self.wavelength!r}: must be > 0 m")
        if isinstance(self.axis, bool) or int(self.axis) != self.axis or not 0 <= int(self.axis) <= 2:
            raise ValueError(f"sinusoidal.axis = {self.axis!r}: must be 0, 1 or 2")
        self.axis = int(self.axis)

    def __call__(self, positions: np.ndarray) -> np.ndarray:
        x = np.asarray(positions, float)[:, self.axis]
        return self.mean + self.amplitude * np.cos(2.0 * math.pi * (x - self.origin) / self.wavelength)

    def to_config(self) -> dict[str, Any]:
        return {"profile": "sinusoidal", "mean": self.mean, "amplitude": self.amplitude,
                "wavelength": self.wavelength, "axis": self.axis, "origin": self.origin}


@dataclass(eq=False, repr=False)
class LinearProfile(Profile):
    """``value + gradient . (x - origin)`` [K]; gradient in K/m."""

    value: float
    gradient: Sequence[float]
    origin: Sequence[float] | None = None
    kind = "linear"

    def __post_init__(self) -> None:
        self.value = _num("linear.value", self.value)
        self.gradient = [_num("linear.gradient", g) for g in self.gradient]
        self.origin = [0.0] * len(self.gradient) if self.origin is None else [_num("linear.origin", o) for o in self.origin]
        if len(self.origin) != len(self.gradient):
            raise ValueError(f"linear.origin = {self.origin!r}: must have as many entries as gradient ({len(self.gradient)})")

    def __call__(self, positions: np.ndarray) -> np.ndarray:
        p = np.asarray(positions, float)
        return self.value + (p - np.asarray(self.origin)) @ np.asarray(self.gradient)

    def to_config(self) -> dict[str, Any]:
        return {"profile": "linear", "value": self.value, "gradient": list(self.gradient), "origin": list(self.origin)}


_PROFILE_KEYS = {"sinusoidal": (("mean", "amplitude", "wavelength"), ("axis", "origin")),
                 "linear": (("value", "gradient"), ("origin",))}


def profile_from_config(d: Mapping[str, Any], name: str = "temperature") -> Profile:
    """A :class:`Profile` from ``{ profile = "sinusoidal" | "linear", ... }``."""
    if not isinstance(d, Mapping):
        raise ValueError(f"{name} = {d!r}: must be a number [K] or a profile table")
    kind = d.get("profile")
    if kind not in _PROFILE_KEYS:
        raise ValueError(f"{name}.profile = {kind!r}: must be one of 'sinusoidal', 'linear'")
    req, opt = _PROFILE_KEYS[kind]
    extra = [k for k in d if k != "profile" and k not in req + opt]
    if extra:
        raise ValueError(f"{name}.{extra[0]}: unknown key for profile {kind!r} (allowed: profile, {', '.join(req + opt)})")
    missing = [k for k in req if k not in d]
    if missing:
        raise ValueError(f"{name}.{missing[0]}: missing (profile {kind!r} needs {', '.join(req)})")
    kw = {k: d[k] for k in req + opt if k in d}
    return Sinusoidal(**kw) if kind == "sinusoidal" else LinearProfile(**kw)


# --------------------------------------------------------------------------------------
# Dimensionless groups
# --------------------------------------------------------------------------------------


def _scene_temperature_range(scene: "Scene") -> tuple[float, float] | None:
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


def imposed_gradient(scene: "Scene") -> float | None:
    """|grad T| imposed by fixed-temperature walls: the largest |T_hi - T_lo| / distance over
    pairs of opposite fixed walls (profiles are sampled at their wall surface), else the
    gradient of a :class:`LinearProfile` wall, else None."""
    from .scene import _side_axes

    sides = _side_axes(scene.dim)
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


def dimensionless_groups(scene: "Scene", gradient: float | None = None, length: float | None = None,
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
        t_it = float(getattr(it, "T_ref", 0.0) or 0.0)
        rng = _scene_temperature_range(scene)
        T_ref = t_it if t_it > 0 else (0.5 * (rng[0] + rng[1]) if rng else 293.15)
    G = gradient if gradient is not None else (imposed_gradient(scene) or 0.0)
    length_source = "given"
    if length is None:
        try:
            length = scene.capillary_length()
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
        f"  U_ref = -sigma_T |grad T| R / mu_c = {g['U_ref']:.4g} m/s",
        f"  Re = {f(g['Re'])}  Ma = {f(g['Ma'])}  Ca = {f(g['Ca'])}  Pr = {f(g['Pr'])}  Bo = {f(g['Bo'])}",
        f"  ratios d/c: density {f(g['density_ratio'])}  viscosity {f(g['viscosity_ratio'])}  "
        f"conductivity {f(g['conductivity_ratio'])}",
        f"  resolution R/dx = {g['R_over_dx']:.3g}",
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# Scene hooks (called by scene.py: Scene.add_wall, Scene.config, Scene.arrays)
# --------------------------------------------------------------------------------------


def check_wall(wall: Any, label: str = "wall") -> None:
    """Validate a wall's thermal condition in place (thermal, temperature, flux)."""
    if wall.thermal not in WALL_THERMAL:
        raise ValueError(f"{label}.thermal = {wall.thermal!r}: must be one of {', '.join(map(repr, WALL_THERMAL))}")
    if wall.thermal == "fixed":
        t = wall.temperature
        if t is None:
            raise ValueError(f"{label}.temperature = None: must be given for a fixed-temperature wall (K, or a function of positions)")
        if isinstance(t, Mapping):
            wall.temperature = profile_from_config(t, f"{label}.temperature")
        elif not callable(t):
            x = _num(f"{label}.temperature", t)
            if x <= 0:
                raise ValueError(f"{label}.temperature = {t!r}: must be > 0 K")
            wall.temperature = x
    elif wall.temperature is not None:
        raise ValueError(f"{label}.temperature = {wall.temperature!r}: only a wall with thermal = 'fixed' takes a temperature")
    if wall.thermal == "flux":
        if wall.flux is None:
            raise ValueError(f"{label}.flux = None: must be given for a heat-flux wall (W/m^2 into the fluid)")
        wall.flux = _num(f"{label}.flux", wall.flux)
    elif wall.flux is not None:
        raise ValueError(f"{label}.flux = {wall.flux!r}: only a wall with thermal = 'flux' takes a flux")


def energy_on(scene: "Scene") -> bool:
    """Whether the scene runs the energy equation: ``Scene(energy=...)``, else automatically
    when any fluid has a conductivity."""
    if scene.energy is not None:
        return bool(scene.energy)
    return any(f.conductivity is not None for f in scene.fluids)


def temperature_samples(scene: "Scene", n: int = 9) -> np.ndarray:
    """Temperatures at which the property laws are checked: n points over the scene's range
    of region and fixed-wall temperatures (293.15 K when it names none)."""
    rng = _scene_temperature_range(scene)
    if rng is None:
        return np.array([293.15])
    return np.linspace(rng[0], rng[1], n) if rng[1] > rng[0] else np.array([rng[0]])


def apply_config(scene: "Scene", config: dict[str, Any], fluids: Sequence[Any]) -> None:
    """Add the thermal keys to an engine configuration (no keys at all without energy, so
    isothermal scenes keep the configuration of engines without heat transfer)."""
    on = energy_on(scene)
    laws = [f.name for f in fluids if isinstance(f.viscosity, Law) and not isinstance(f.viscosity, Constant)]
    if not on:
        config["cfl"].pop("thermal", None)
        if laws:
            raise ValueError(f"fluid '{laws[0]}': viscosity = {fluids[[f.name for f in fluids].index(laws[0])].viscosity!r}: "
                             "a law of temperature needs the energy equation (give the fluids a conductivity and heat_capacity)")
        for k, it in enumerate(scene.interfaces):
            if it.dtension_dT != 0.0:
                raise ValueError(f"interface[{k}].dtension_dT = {it.dtension_dT!r}: a temperature-dependent surface tension "
                                 "needs the energy equation (give the fluids a conductivity and heat_capacity)")
        for f, d in zip(fluids, config["fluids"]):
            d["viscosity"] = law_to_config(f.viscosity)
        return
    samples = temperature_samples(scene)
    for f, d in zip(fluids, config["fluids"]):
        for prop in ("conductivity", "heat_capacity"):
            if getattr(f, prop) is None:
                raise ValueError(f"fluid '{f.name}': {prop} = None: must be given when the energy equation is on "
                                 f"({prop.replace('_', ' ')} of every fluid, a number or a law)")
        for prop in ("viscosity", "conductivity", "heat_capacity"):
            check_plausible(f.name, prop, getattr(f, prop), samples)
        d["viscosity"] = law_to_config(f.viscosity)
        d["conductivity"] = law_to_config(f.conductivity)
        d["heat_capacity"] = law_to_config(f.heat_capacity)
        if f.heat_source:
            d["heat_source"] = f.heat_source
    config["energy"] = True
    config["energy_terms"] = {"pressure_work": scene.pressure_work, "viscous_dissipation": scene.viscous_dissipation}
    for it, d in zip(scene.interfaces, config.get("interfaces", [])):
        d["dtension_dT"] = it.dtension_dT
        d["T_ref"] = it.T_ref


def apply_particles(scene: "Scene", lat: Any, particles: dict[str, np.ndarray]) -> None:
    """Add wall_thermal, wall_flux, wall_normal and the fixed-wall temperatures.

    A fixed wall's temperature is the value at the wall-surface point nearest each wall
    particle (its position with the wall-normal coordinate moved onto the surface), so every
    layer of a wall holds its surface value: a constant, or a function of the tangential
    coordinates such as :class:`Sinusoidal`.  The engine holds these values; with dummy
    particles that simply hold T_w the effective Dirichlet boundary sits about 0.56 dx
    outside the surface (a first-order error, measured by ``validate wall-conduction``).
    """
    from .scene import _side_axes

    sides = _side_axes(scene.dim)
    if not energy_on(scene):
        return
    if "temperature" not in particles:
        raise ValueError("temperature: the energy equation is on, so every region needs a temperature [K] "
                         "(scene.add_region(..., temperature=T))")
    n = len(lat.position)
    code = np.zeros(n, dtype=np.int64)
    flux = np.zeros(n)
    normal = np.zeros((n, scene.dim))
    temp = particles["temperature"].copy()
    for k, w in enumerate(scene.walls):
        on = lat.wall_side == k
        if not np.any(on):
            continue
        code[on] = WALL_THERMAL[w.thermal]
        normal[on] = wall_normal(w.side, scene.dim)
        if w.thermal == "flux":
            flux[on] = w.flux
        elif w.thermal == "fixed":
            t = w.temperature
            axis, end = sides[w.side]
            surface = lat.position[on].copy()
            surface[:, axis] = scene.domain_max[axis] if end else scene.domain_min[axis]
            vals = np.asarray(t(surface), float) if callable(t) else np.full(int(on.sum()), float(t))
            vals = np.broadcast_to(vals, (int(on.sum()),))
            if not np.all(np.isfinite(vals) & (vals > 0)):
                raise ValueError(f"wall[{k}].temperature = {t!r}: must give finite values > 0 K at the wall particles")
            temp[on] = vals
    particles["temperature"] = temp
    particles["wall_thermal"] = code
    particles["wall_flux"] = flux
    particles["wall_normal"] = np.ascontiguousarray(normal)


def scene_groups(scene: "Scene") -> dict[str, Any] | None:
    """:func:`dimensionless_groups` of a scene with an interface, else None."""
    if not scene.interfaces:
        return None
    try:
        return dimensionless_groups(scene)
    except (ValueError, ZeroDivisionError):
        return None


# --------------------------------------------------------------------------------------
# Case-file readers (called by casefile.py; ``rd`` is its located-error reader)
# --------------------------------------------------------------------------------------

#: Case-file keys of the heat-transfer model (DESIGN §6).
CASE_FLUID_KEYS = ("conductivity", "heat_capacity", "heat_source")
CASE_WALL_KEYS = ("thermal", "temperature", "flux")
CASE_INTERFACE_KEYS = ("dtension_dT", "T_ref")
CASE_SIMULATION_KEYS = ("energy", "pressure_work", "viscous_dissipation")


def case_property(rd: Any, t: str, i: int | None, key: str, v: Any, lo: float = 0.0, lo_open: bool = False) -> Any:
    """A [[fluid]] property: a number, or a law table ``{ law = "linear", ... }``."""
    if isinstance(v, dict):
        try:
            return law_from_config(v, key)
        except ValueError as exc:
            raise rd.fail(t, i, [key], str(exc).partition(": ")[2] or str(exc)) from None
    return rd.number(t, i, [key], v, lo=lo, lo_open=lo_open)


def case_temperature(rd: Any, t: str, i: int | None, v: Any, key: str = "temperature") -> Any:
    """A temperature: a number [K] > 0, or a profile table ``{ profile = "sinusoidal", ... }``."""
    if isinstance(v, dict):
        try:
            return profile_from_config(v, key)
        except ValueError as exc:
            raise rd.fail(t, i, [key], str(exc)) from None
    return rd.number(t, i, [key], v, lo=0.0, lo_open=True)


def case_fluid(rd: Any, t: str, i: int, fl: Mapping[str, Any], fkw: dict[str, Any]) -> None:
    """Fill the thermal keyword arguments of a [[fluid]] into ``fkw``."""
    if "conductivity" in fl:
        fkw["conductivity"] = case_property(rd, t, i, "conductivity", fl["conductivity"], lo=0.0)
    if "heat_capacity" in fl:
        fkw["heat_capacity"] = case_property(rd, t, i, "heat_capacity", fl["heat_capacity"], lo=0.0, lo_open=True)
    if "heat_source" in fl:
        fkw["heat_source"] = rd.number(t, i, ["heat_source"], fl["heat_source"])


def case_wall(rd: Any, t: str, i: int, wl: Mapping[str, Any]) -> dict[str, Any]:
    """The thermal keyword arguments of a [[wall]] for ``Scene.add_wall``."""
    out: dict[str, Any] = {}
    if "thermal" in wl:
        out["thermal"] = rd.choice(t, i, ["thermal"], wl["thermal"], list(WALL_THERMAL))
    if "temperature" in wl:
        out["temperature"] = case_temperature(rd, t, i, wl["temperature"])
    if "flux" in wl:
        out["flux"] = rd.number(t, i, ["flux"], wl["flux"])
    return out
