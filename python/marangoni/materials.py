"""Fluids and interfaces: the materials of a scene (Tait EOS, properties, surface tension).

Plain data with checks, below the scene assembly: a :class:`Fluid` holds a phase's
reference density, equation-of-state parameters and properties (numbers or laws of T from
:mod:`marangoni.laws`); an :class:`Interface` holds the surface tension of a pair of fluids.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from .checks import err, finite, positive
from .laws import Law, as_law

__all__ = ["Fluid", "Interface", "make_interface"]


@dataclass
class Fluid:
    """A fluid phase with a Tait equation of state.

    Parameters
    ----------
    name: unique name, used by regions and in messages.
    density: reference density rho0 [kg/m^3].
    viscosity: *dynamic* viscosity mu [Pa s] (water: 1.0e-3, not the kinematic 1.0e-6).
    sound_speed: artificial sound speed c0 [m/s]; ``None`` = the scene's default: 10 x the
        velocity scale for the heaviest phase, raised for the capillary pressure scale when the
        scene has an interface, and a common rho0 c0^2 for all phases (see :class:`Scene`).
    gamma: Tait exponent (7 for water-like liquids), in [1, 10].
    background_pressure: constant added to the Tait pressure [Pa]; ``None`` = the scene's
        default (:func:`marangoni.scales.derived_background_pressure`: sigma / R for the fluids
        of an interface without Marangoni stress, else 0).
    conductivity: k [W/(m K)], a number or a law of T (:mod:`marangoni.laws`); giving it
        turns the energy equation on (``None``: no temperature work for this scene).
    heat_capacity: c_p [J/(kg K)], a number or a law of T (needed with ``conductivity``).
    heat_source: volumetric source Q [W/m^3] (default 0).
    ``viscosity`` may also be a law of T (e.g. ``marangoni.PaperViscosity(mu0)``).
    """

    name: str
    density: float
    viscosity: Any
    sound_speed: float | None = None
    gamma: float = 7.0
    background_pressure: float | None = None
    conductivity: Any = None
    heat_capacity: Any = None
    heat_source: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise err("fluid.name", self.name, "a non-empty string")
        n = f"fluid '{self.name}'"
        self.density = positive(f"{n}: density", self.density)
        if isinstance(self.viscosity, (Law, Mapping)):  # a law of temperature (laws.py)
            self.viscosity = as_law(self.viscosity, f"{n}: viscosity")
        else:
            self.viscosity = finite(f"{n}: viscosity", self.viscosity)
            if self.viscosity < 0.0:
                raise err(f"{n}: viscosity", self.viscosity, ">= 0 (dynamic viscosity in Pa s)")
        for prop in ("conductivity", "heat_capacity"):  # numbers or laws; None = no energy equation
            v = getattr(self, prop)
            if v is not None:
                v = as_law(v, f"{n}: {prop}") if isinstance(v, (Law, Mapping)) else finite(f"{n}: {prop}", v)
                if not isinstance(v, Law) and (v < 0.0 if prop == "conductivity" else v <= 0.0):
                    raise err(f"{n}: {prop}", v, ">= 0 W/(m K)" if prop == "conductivity" else "> 0 J/(kg K)")
                setattr(self, prop, v)
        self.heat_source = finite(f"{n}: heat_source", self.heat_source)
        if self.sound_speed is not None:
            self.sound_speed = positive(f"{n}: sound_speed", self.sound_speed)
        self.gamma = finite(f"{n}: gamma", self.gamma)
        if not 1.0 <= self.gamma <= 10.0:
            raise err(f"{n}: gamma", self.gamma, "in [1, 10]")
        if self.background_pressure is not None:
            self.background_pressure = finite(f"{n}: background_pressure", self.background_pressure)
            if self.background_pressure < 0.0:
                raise err(f"{n}: background_pressure", self.background_pressure, ">= 0 Pa (or None: the scene's default)")


@dataclass
class Interface:
    """Surface tension ``tension`` sigma [N/m] between two fluids (by name).

    The engine applies the CSF force of the paper (eqs 9-16) on the pair's interface.
    """

    fluids: tuple[str, str]
    tension: float
    #: sigma(T) = tension + dtension_dT (T - T_ref): the Marangoni stress (energy equation, see marangoni.thermal).
    dtension_dT: float = 0.0
    T_ref: float = 0.0


def make_interface(fluids: Sequence[Any], tension: float, dtension_dT: float, T_ref: float, known: Sequence[str],
                   existing: Sequence[Interface]) -> Interface:
    """A checked :class:`Interface` between two of the ``known`` fluid names (or Fluids), at
    most one per pair among the ``existing`` interfaces (``Scene.add_interface``)."""
    label = f"interface[{len(existing)}]"
    if isinstance(fluids, (str, Fluid)) or not isinstance(fluids, Sequence) or len(fluids) != 2:
        raise err(f"{label}.fluids", fluids, "a pair of fluid names, e.g. (\"oil\", \"water\")")
    names = tuple(f.name if isinstance(f, Fluid) else f for f in fluids)
    for k, name in enumerate(names):
        if not isinstance(name, str) or name not in known:
            raise err(f"{label}.fluids[{k}]", name, f"the name of a fluid added with add_fluid ({', '.join(known) or 'none defined yet'})")
    if names[0] == names[1]:
        raise err(f"{label}.fluids", list(names), "two different fluids")
    sigma = positive(f"{label}.tension", tension)
    for k, other in enumerate(existing):
        if set(other.fluids) == set(names):
            raise err(f"{label}.fluids", list(names), f"a pair without an interface yet (interface[{k}] joins them)")
    interface = Interface((names[0], names[1]), sigma, finite(f"{label}.dtension_dT", dtension_dT),
                          finite(f"{label}.T_ref", T_ref))
    if interface.T_ref < 0.0:
        raise err(f"{label}.T_ref", T_ref, ">= 0 K")
    return interface
