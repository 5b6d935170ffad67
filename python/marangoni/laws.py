"""Laws of temperature and temperature fields: property laws, temperature profiles, plausibility.

Plain data, below the scene assembly.  A fluid's ``viscosity``, ``conductivity`` and
``heat_capacity`` (:class:`marangoni.Fluid`) are each a number or a law of the temperature
T [K] (paper §III.B; DESIGN §2 ``materials``).  The engine re-evaluates them every step from
T; the objects here give the engine's configuration (:meth:`Law.to_config`) and can be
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

Temperature profiles (:class:`Sinusoidal`, :class:`LinearProfile`) are fields T(positions)
that a case file can hold: a fixed wall's temperature or a region's initial one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Mapping, Sequence, Union

import numpy as np

from .errors import PlausibilityWarning

__all__ = [
    "Law", "Constant", "Linear", "Table", "PaperViscosity", "Quadratic", "as_law", "law_to_config",
    "law_from_config", "is_constant", "value_at", "PLAUSIBLE", "check_plausible", "PAPER_WATER_CONDUCTIVITY",
    "PAPER_VISCOSITY_COEFFS", "Profile", "Sinusoidal", "LinearProfile", "profile_from_config", "LAW_NAMES",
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
    if isinstance(v, (bool, str, bytes)):  # float() would take "1000" and True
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
        # element by element, so that a string, a boolean or a table inside a list is named
        def column(name: str, seq: Any) -> np.ndarray:
            if isinstance(seq, (list, tuple)):
                seq = [_num(f"table: {name}[{k}]", x) for k, x in enumerate(seq)]
            return np.asarray(seq, dtype=float)

        t, v = column("T", T), column("values", values)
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
    warnings.warn(msg, PlausibilityWarning, stacklevel=3)
    return [msg]



# --------------------------------------------------------------------------------------
# Temperature profiles
# --------------------------------------------------------------------------------------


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

