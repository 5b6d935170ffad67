"""TOML case files: every key documented, unknown keys rejected with their line.

A case file holds one scene and its run options, in SI units::

    [simulation]
    dim = 2                  # 2 or 3 (required)
    dx = 3.3333e-5           # particle spacing [m] (required)
    t_end = 1.0              # simulated time [s]
    output_every = 0.05      # snapshot interval [s] (default t_end / 50)
    scheme = "default"       # named preset: "default" or "paper"; keys below override it
    h_factor = 1.3           # h = h_factor dx, in [1, 2]
    kernel = "cubic_spline"  # or "wendland_c2"
    smoothing = "fixed"      # or "grad_h" (variable h, paper eqs 5-8)
    artificial_viscosity = 0.0   # Monaghan alpha, or [alpha, beta]
    density_diffusion = 0.0      # delta of delta-SPH density diffusion (0 = off, 0.1 usual)
    velocity_scale = 1.0e-3  # typical flow speed [m/s]; default sound speed = 10 x this
    hydrostatic = false      # start from the hydrostatic density
    wall_layers = 3          # wall thickness in particles (default: fills the kernel support)
    wall_slip = "no_slip"    # default for walls: "no_slip" or "free_slip"
    threads = 0              # 0 = all cores
    dt = 1.0e-5              # fixed time step [s] (default: automatic)
    dt_override = false      # run a fixed dt above a stability limit anyway
    cfl = { acoustic = 0.5, viscous = 0.125, force = 0.25, capillary = 0.25 }
    max_wall_s = 3600.0      # stop after this much wall time [s]
    formulation = "hu_adams" # "paper" (eqs 5-6) or "hu_adams" (Hu & Adams 2006); default: hu_adams with an interface
    csf_threshold = 1.0e-4   # CSF normal threshold xi = csf_threshold / h (paper eq 15)
    csf_balance = true       # remove the net surface force of a closed interface
    csf_balance_traction = "normal" # as a traction along the normals ("normal") or "uniform"
    laplace_gauge = false    # carry the mean Laplace pressure as a pressure gauge (drops near rest)
    viscous_transpose = false # add (grad v)^T grad mu: the normal viscous stress jump where mu jumps
    viscous_form = "central" # "laplacian" (div(mu grad v)) or "central" (div of the Newtonian
                             # stress; default where an interface joins fluids of different mu)
    marangoni_split = "viscosity" # share of the Marangoni traction per side: "viscosity"
                             # (mu_k / (mu_a + mu_b), default) or "csf" (by density)
    marangoni_gradient = "interface" # the band's grad T: the interface's tangential gradient
                             # ("interface", default) or each particle's own ("local")
    curvature_passes = 3     # across-band curvature sweeps before the CSF force (0 = eq 16 as
                             # printed; default 3 above density ratio 10, else 0)
    colour_passes = 2        # further Shepard sweeps of the colour before the CSF normal
    transport_velocity = 0.3 # beta in [0, 1] of the transport velocity (Adami, Hu & Adams 2013):
                             # background pressure beta rho0 c0^2 in the advection only; 0 = off;
                             # default 0.3 for a Disk/Polar drop with a Marangoni stress, else off
    length_scale = 2.5e-4    # drop radius R [m] for the default sound speed with an interface
                             # (default: the smallest disk radius among the regions)

    [domain]
    min = [0.0, 0.0]         # fluid box [m]; walls are added outside it
    max = [1.0e-3, 1.0e-3]
    periodic = [true, false]
    gravity = [0.0, -9.81]   # body acceleration [m/s^2] (default zero)

    [[fluid]]
    name = "water"
    density = 1000.0         # [kg/m^3]
    viscosity = 1.0e-3       # dynamic [Pa s]
    sound_speed = 0.1        # [m/s] (default: 10 x velocity scale in the heaviest phase,
                             # >= 18 sqrt(sigma / (rho R)) with an interface (15 with
                             # curvature_passes > 0), and one
                             # rho c^2 for all phases; see marangoni.Scene)
    gamma = 7.0
    background_pressure = 0.0  # [Pa] (default: sigma / R for the fluids of an interface
                             # without Marangoni stress, else 0; see marangoni.scales)

    [[region]]               # later regions overwrite earlier ones
    fluid = "water"
    shape = { box = { min = [0.0, 0.0], max = [1.0e-3, 1.0e-3] } }   # or { disk = { center, radius } },
                             # { cap = { wall, center, radius, angle } } or, in 2D, a perturbed drop
                             # { polar = { center, radius = R0, modes = [[2, 0.05]] } }:
                             # R(theta) = R0 (1 + sum a_n cos(n theta))
    velocity = [0.0, 0.0]
    pressure = 0.0           # initial pressure above the background [Pa], e.g. sigma / R in a
                             # 2D drop: it then starts at its Laplace state, without ringing
                             # (default: that Laplace pressure for a disk drop of an
                             # interface without Marangoni stress, else 0)

    [[wall]]
    side = "bottom"          # left, right, bottom, top (3D also front, back)
    slip = "no_slip"
    velocity = [0.0, 0.0]    # tangential wall velocity [m/s]

    [[interface]]            # CSF surface tension between two fluids (paper eqs 9-16)
    fluids = ["oil", "water"]
    tension = 0.03           # sigma [N/m]

Heat transfer (:mod:`marangoni.thermal`; the energy equation is on when a fluid has a
conductivity, or with ``energy = true`` in [simulation], beside ``pressure_work`` and
``viscous_dissipation``, both false by default)::

    [[fluid]]
    viscosity = { law = "paper_viscosity", mu0 = 1.79e-3 }   # alias "poiseuille"; or a number,
                             # { law = "constant", value }, { law = "linear", value, slope, T_ref },
                             # { law = "table", T = [...], values = [...] }, { law = "quadratic", c0, c1, c2 }
    conductivity = 0.6       # k [W/(m K)], number or law
    heat_capacity = 4180.0   # c_p [J/(kg K)], number or law
    heat_source = 0.0        # Q [W/m^3]

    [[region]]
    temperature = 293.0      # [K], or { profile = "linear", value, gradient = [..], origin = [..] }

    [[wall]]
    thermal = "fixed"        # "adiabatic" (default), "fixed" or "flux"
    temperature = 300.0      # fixed walls: [K], or { profile = "sinusoidal", mean, amplitude,
                             # wavelength, axis = 0, origin = 0.0 } or a linear profile
    flux = 100.0             # flux walls: heat flux INTO the fluid [W/m^2]

    [[interface]]
    dtension_dT = -1.0e-4    # sigma_T [N/(m K)]: sigma = tension + dtension_dT (T - T_ref)
    T_ref = 293.0            # [K]

Inflow and outflow buffers (:class:`marangoni.Inlet`, :class:`marangoni.Outlet`; the domain
must not be periodic along their axis)::

    [[buffer]]
    kind = "inlet"
    side = "left"
    fluid = "water"
    velocity = 0.01          # mean speed along the inward normal [m/s]
    profile = "parabolic"    # or "uniform" (default)
    temperature = 293.0      # [K], needed with the energy equation
    layers = 3               # buffer thickness in particles (default: fills the kernel support)

    [[buffer]]
    kind = "outlet"
    side = "right"
    pressure = 0.0           # [Pa], default: the fluid's background pressure
    mode = "characteristic"  # (default) sound waves leave; or "held" (reflects them)

Variants and resolution (``marangoni run CASE --variant NAME --resolution N``; Python:
``load_case(path, variant=..., resolution=...)``)::

    [variant.fixed-sigma]    # keys that replace the case's own: tables are merged key by
    description = "sigma_T = 0"   # key, [[arrays]] element by element (by position)
    [[variant.fixed-sigma.interface]]
    dtension_dT = 0.0

    # --resolution N sets dx = [simulation] length_scale / N (particles per drop radius);
    # the case must give length_scale

Keys of the full case format that this version does not implement yet (``restart``) are
refused with a message saying so, never silently ignored.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any, Mapping, Sequence


from .boundaries import INLET_PROFILES, OUTLET_MODES, WALL_SLIP
from .casewriter import BUFFER_KIND_KEYS, scene_to_toml  # noqa: F401  (scene_to_toml: re-exported)
from .engine_config import CFL_MAX, DEFAULT_CFL, FORMULATIONS, KERNELS, SMOOTHING, WETTING_MODELS
from .scales import BALANCE_TRACTIONS, MARANGONI_GRADIENTS, MARANGONI_SPLITS, VISCOUS_FORMS
from .materials import Fluid
from .scene import Scene
from .shapes import Box, Cap, Disk, Polar, RegionShape, side_axes
from .wetting import parse_contact_angle
from .thermal import (
    CASE_FLUID_KEYS,
    CASE_INTERFACE_KEYS,
    CASE_SIMULATION_KEYS,
    CASE_WALL_KEYS,
    case_fluid,
    case_property,
    case_temperature,
    case_wall,
)

__all__ = ["CaseError", "load_case", "load_case_text", "case_variants", "scene_to_toml", "SCHEMES"]

#: Named presets of scheme options; keys given in [simulation] override them.
#: "paper": the combination of the reference paper (cubic spline, variable h with the
#: grad-h terms of eqs 5-8, Monaghan artificial viscosity). The paper prints no alpha;
#: 0.1 is a common low-Mach choice (Monaghan 2005, Rep. Prog. Phys. 68, 1703).
SCHEMES: dict[str, dict[str, Any]] = {
    "default": {"kernel": "cubic_spline", "smoothing": "fixed", "h_factor": 1.3, "artificial_viscosity": 0.0},
    "paper": {"kernel": "cubic_spline", "smoothing": "grad_h", "h_factor": 1.3, "artificial_viscosity": 0.1},
}

#: Part of the case format (DESIGN §6) but not implemented in this version.
RESERVED = {
    "": {},
    "fluid": {},
    "region": {},
    "wall": {},
    "simulation": {"restart": "a run is continued from its file with `marangoni run CASE --out DIR --restart`"},
    "domain": {},
    "interface": {},
}


class CaseError(ValueError):
    """A problem in a case file, located by key and line."""

    def __init__(self, path: str, line: int | None, key: str, message: str) -> None:
        self.path = path
        self.line = line
        self.key = key
        where = f"{path}:{line}" if line else path
        super().__init__(f"{where}: {key}: {message}")


# --------------------------------------------------------------------------------------
# Finding keys in the text (tomllib reports no positions)
# --------------------------------------------------------------------------------------

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")


def _strip_comment(line: str) -> str:
    out, quote = [], None
    for ch in line:
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            break
        out.append(ch)
    return "".join(out)


class _Locator:
    """Maps (table, array index, key path) to a line number of the case text."""

    def __init__(self, text: str) -> None:
        self.lines = [_strip_comment(l) for l in text.splitlines()]
        # sections: (header name, occurrence index, first line index, end index)
        self.sections: list[tuple[str, int, int, int]] = []
        counts: dict[str, int] = {}
        starts: list[tuple[str, int, int]] = [("", 0, 0)]
        for i, line in enumerate(self.lines):
            m = _HEADER.match(line)
            if m:
                name = re.sub(r"\s*\.\s*", ".", m.group(2)).replace('"', "").replace("'", "")
                k = counts.get(name, 0)
                counts[name] = k + 1
                starts.append((name, k if m.group(1) == "[[" else 0, i))
        for j, (name, k, start) in enumerate(starts):
            end = starts[j + 1][2] if j + 1 < len(starts) else len(self.lines)
            self.sections.append((name, k, start, end))

    def section(self, name: str, index: int = 0) -> tuple[int, int] | None:
        for sname, k, start, end in self.sections:
            if sname == name and k == index:
                return start, end
        return None

    def find(self, table: str, index: int | None, keys: Sequence[str]) -> int | None:
        """1-based line of the innermost key found, else of the table header."""
        sec = self.section(table, index or 0)
        if sec is None:
            return None
        start, end = sec
        pos, found = start, None
        for key in keys:
            pat = re.compile(r"(^|[\s{,.])[\"']?" + re.escape(key) + r"[\"']?\s*[=.]")
            for i in range(pos, end):
                if pat.search(self.lines[i]):
                    pos, found = i, i
                    break
            else:
                # maybe a sub-table header such as [simulation.extra]
                sub = self.section(".".join([table, *keys[: keys.index(key) + 1]]) if table else key)
                if sub is not None:
                    return sub[0] + 1
                break
        return (found if found is not None else start) + 1


# --------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------


class _Reader:
    """Validates the parsed case and raises :class:`CaseError` with positions."""

    def __init__(self, text: str, path: str) -> None:
        self.path = path
        self.loc = _Locator(text)

    def fail(self, table: str, index: int | None, keys: Sequence[str], message: str) -> CaseError:
        name = table + (f"[{index}]" if index is not None else "")
        dotted = ".".join([name, *keys]) if name else ".".join(keys)
        line = self.loc.find(table, index, list(keys))
        return CaseError(self.path, line, dotted, message)

    def check_keys(self, table: str, index: int | None, data: dict, allowed: Sequence[str], prefix: Sequence[str] = ()) -> None:
        reserved = RESERVED.get(table, {}) if not prefix else {}
        for key in data:
            if key in allowed:
                continue
            keys = [*prefix, key]
            if key in reserved:
                raise self.fail(table, index, keys, f"not supported by this version ({reserved[key]})")
            where = f"[[{table}]]" if index is not None else (f"[{table}]" if table else "the top level")
            raise self.fail(table, index, keys, f"unknown key (allowed in {where}: {', '.join(allowed)})")

    # value checkers: each returns the converted value
    def number(self, t: str, i: int | None, keys: Sequence[str], v: Any, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False, integer: bool = False) -> Any:
        ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok_type:
            raise self.fail(t, i, keys, f"{v!r} must be {'an integer' if integer else 'a number'}")
        if not math.isfinite(v):
            raise self.fail(t, i, keys, f"{v!r} must be finite")
        if lo is not None and (v <= lo if lo_open else v < lo):
            raise self.fail(t, i, keys, f"{v!r} must be {'>' if lo_open else '>='} {lo}" + (f" and <= {hi}" if hi is not None else ""))
        if hi is not None and v > hi:
            raise self.fail(t, i, keys, f"{v!r} must be <= {hi}" + (f" and {'>' if lo_open else '>='} {lo}" if lo is not None else ""))
        return int(v) if integer else float(v)

    def choice(self, t: str, i: int | None, keys: Sequence[str], v: Any, options: Sequence[Any]) -> Any:
        if v not in options or type(v) is not type(options[0]):  # 2.0 == 2 and True == 1, but neither is a choice
            raise self.fail(t, i, keys, f"{v!r} must be one of {', '.join(map(repr, options))}")
        return v

    def boolean(self, t: str, i: int | None, keys: Sequence[str], v: Any) -> bool:
        if not isinstance(v, bool):
            raise self.fail(t, i, keys, f"{v!r} must be true or false")
        return v

    def string(self, t: str, i: int | None, keys: Sequence[str], v: Any) -> str:
        if not isinstance(v, str) or not v.strip():
            raise self.fail(t, i, keys, f"{v!r} must be a non-empty string")
        return v

    def vector(self, t: str, i: int | None, keys: Sequence[str], v: Any, dim: int, kind: str = "number") -> list:
        if not isinstance(v, list) or len(v) != dim:
            raise self.fail(t, i, keys, f"{v!r} must be a list of {dim} {kind}s (dim = {dim})")
        if kind == "boolean":
            if not all(isinstance(x, bool) for x in v):
                raise self.fail(t, i, keys, f"{v!r} must be a list of {dim} booleans")
            return list(v)
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
            raise self.fail(t, i, keys, f"{v!r} must be a list of {dim} finite numbers")
        return [float(x) for x in v]

    def table(self, t: str, i: int | None, keys: Sequence[str], v: Any) -> dict:
        if not isinstance(v, dict):
            raise self.fail(t, i, keys, f"{v!r} must be a table")
        return v


SIMULATION_KEYS = (
    "dim", "dx", "t_end", "output_every", "scheme", "h_factor", "kernel", "smoothing", "artificial_viscosity",
    "density_diffusion", "velocity_scale", "hydrostatic", "wall_layers", "wall_slip", "threads", "dt", "dt_override", "cfl", "max_wall_s",
    "formulation", "csf_threshold", "csf_balance", "csf_balance_traction", "laplace_gauge", "viscous_transpose", "viscous_form", "marangoni_split", "marangoni_gradient", "curvature_passes", "colour_passes", "transport_velocity", "wetting_model", "wetting_blend", "length_scale", "track", "track_wall",
    *CASE_SIMULATION_KEYS,
)
DOMAIN_KEYS = ("min", "max", "periodic", "gravity")
FLUID_KEYS = ("name", "density", "viscosity", "sound_speed", "gamma", "background_pressure", *CASE_FLUID_KEYS)
REGION_KEYS = ("fluid", "shape", "velocity", "temperature", "pressure")
WALL_KEYS = ("side", "slip", "velocity", "contact_angle", *CASE_WALL_KEYS)
INTERFACE_KEYS = ("fluids", "tension", *CASE_INTERFACE_KEYS)
BUFFER_KEYS = ("kind", "side", "fluid", "velocity", "profile", "temperature", "layers", "pressure", "mode")
TOP_KEYS = ("simulation", "domain", "fluid", "region", "wall", "interface", "buffer", "variant")


def _scene_error(path: str, line: int | None, key: str, exc: ValueError) -> CaseError:
    """A Scene ValueError ("field = value: must be ...") located at a case-file line."""
    msg = str(exc)
    field, sep, rest = msg.partition(" = ")
    if sep and field.startswith(key.split("[")[0]):
        return CaseError(path, line, field, f"{rest}")
    return CaseError(path, line, key, msg)


def _merge(base: Any, over: Any) -> Any:
    """``over`` laid on ``base``: tables key by key, arrays of tables element by element."""
    if isinstance(base, dict) and isinstance(over, dict):
        out = dict(base)
        for k, v in over.items():
            out[k] = _merge(base[k], v) if k in base else v
        return out
    if isinstance(base, list) and isinstance(over, list) and all(isinstance(x, dict) for x in base + over):
        return [_merge(b, o) for b, o in zip(base, over)] + base[len(over):] + over[len(base):]
    return over


def _apply_options(rd: "_Reader", data: dict, path: str, variant: str | None, resolution: float | None) -> dict:
    """The case data with ``[variant.NAME]`` laid over it and dx set from ``resolution``."""
    variants = data.pop("variant", {})
    if not isinstance(variants, dict) or not all(isinstance(v, dict) for v in variants.values()):
        raise CaseError(path, rd.loc.find("variant", None, []), "variant", "must be written as [variant.NAME] tables")
    if variant is not None:
        if variant not in variants:
            known = ", ".join(variants) or "none"
            raise CaseError(path, None, "variant", f"{variant!r} is not a variant of this case (known: {known})")
        over = dict(variants[variant])
        over.pop("description", None)
        data = _merge(data, over)
    if resolution is not None:
        if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) or not (math.isfinite(resolution) and resolution > 0):
            raise CaseError(path, None, "resolution", f"{resolution!r} must be a number of particles per length_scale > 0")
        sim = data.get("simulation")
        if not isinstance(sim, dict) or "length_scale" not in sim:
            raise CaseError(path, rd.loc.find("simulation", None, []), "simulation.length_scale",
                            "--resolution needs the drop radius length_scale (dx = length_scale / resolution)")
        data = _merge(data, {"simulation": {"dx": float(sim["length_scale"]) / float(resolution)}})
    return data


def case_variants(path: str | os.PathLike) -> dict[str, str]:
    """``{name: description}`` of the ``[variant.NAME]`` tables of a case file or built-in case."""
    p = _case_path(path)
    if p is None:
        return {}
    data = tomllib.loads(p.read_text())
    return {k: str(v.get("description", "")) for k, v in data.get("variant", {}).items() if isinstance(v, dict)}


def _parse(text: str, path: str, variant: str | None = None, resolution: float | None = None) -> tuple[Scene, dict[str, Any]]:
    rd = _Reader(text, path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise CaseError(path, int(m.group(1)) if m else None, "TOML", str(exc)) from None

    rd.check_keys("", None, data, TOP_KEYS)
    data = _apply_options(rd, data, path, variant, resolution)
    for name in ("simulation", "domain"):
        if name not in data:
            raise CaseError(path, None, f"[{name}]", "missing table")
        rd.table(name, None, [], data[name])
    for name in ("fluid", "region"):
        if name not in data:
            raise CaseError(path, None, f"[[{name}]]", "missing: at least one is needed")
    for name in ("fluid", "region", "wall", "interface", "buffer"):
        if name in data and not (isinstance(data[name], list) and all(isinstance(x, dict) for x in data[name])):
            raise CaseError(path, rd.loc.find(name, 0, []), name, f"must be written as [[{name}]] tables")

    # [simulation]
    sim = data["simulation"]
    S = "simulation"
    rd.check_keys(S, None, sim, SIMULATION_KEYS)
    for req in ("dim", "dx"):
        if req not in sim:
            raise CaseError(path, rd.loc.find(S, None, []), f"simulation.{req}", "missing (required)")
    dim = rd.choice(S, None, ["dim"], sim["dim"], [2, 3])
    scheme = rd.choice(S, None, ["scheme"], sim.get("scheme", "default"), list(SCHEMES))
    opts = dict(SCHEMES[scheme])
    num = lambda key, **kw: rd.number(S, None, [key], sim[key], **kw)
    kw: dict[str, Any] = {"dim": dim, "dx": num("dx", lo=0.0, lo_open=True)}
    if "h_factor" in sim:
        opts["h_factor"] = num("h_factor", lo=1.0, hi=2.0)
    if "kernel" in sim:
        opts["kernel"] = rd.choice(S, None, ["kernel"], sim["kernel"], list(KERNELS))
    if "smoothing" in sim:
        opts["smoothing"] = rd.choice(S, None, ["smoothing"], sim["smoothing"], list(SMOOTHING))
    if "artificial_viscosity" in sim:
        av = sim["artificial_viscosity"]
        if isinstance(av, list):
            vals = rd.vector(S, None, ["artificial_viscosity"], av, 2)
            for k, v in enumerate(vals):
                rd.number(S, None, ["artificial_viscosity"], v, lo=0.0, hi=10.0)
            opts["artificial_viscosity"] = tuple(vals)
        else:
            opts["artificial_viscosity"] = num("artificial_viscosity", lo=0.0, hi=10.0)
    if "density_diffusion" in sim:
        opts["density_diffusion"] = num("density_diffusion", lo=0.0, hi=1.0)
    kw.update(opts)
    if "velocity_scale" in sim:
        kw["velocity_scale"] = num("velocity_scale", lo=0.0, lo_open=True)
    if "hydrostatic" in sim:
        kw["hydrostatic"] = rd.boolean(S, None, ["hydrostatic"], sim["hydrostatic"])
    if "wall_layers" in sim:
        kw["wall_layers"] = rd.number(S, None, ["wall_layers"], sim["wall_layers"], lo=1, hi=10, integer=True)
    if "wall_slip" in sim:
        kw["wall_slip"] = rd.choice(S, None, ["wall_slip"], sim["wall_slip"], list(WALL_SLIP))
    if "threads" in sim:
        kw["threads"] = rd.number(S, None, ["threads"], sim["threads"], lo=0, integer=True)
    if "dt" in sim:
        kw["dt"] = num("dt", lo=0.0, lo_open=True)
    if "dt_override" in sim:
        kw["dt_override"] = rd.boolean(S, None, ["dt_override"], sim["dt_override"])
    if "cfl" in sim:
        cfl = rd.table(S, None, ["cfl"], sim["cfl"])
        rd.check_keys(S, None, cfl, list(DEFAULT_CFL), prefix=["cfl"])
        kw["cfl"] = {k: rd.number(S, None, ["cfl", k], v, lo=0.0, lo_open=True, hi=CFL_MAX[k]) for k, v in cfl.items()}
    run: dict[str, Any] = {}
    if "t_end" in sim:
        run["t_end"] = num("t_end", lo=0.0, lo_open=True)
    if "output_every" in sim:
        run["output_every"] = num("output_every", lo=0.0, lo_open=True)
    elif "t_end" in run:
        run["output_every"] = run["t_end"] / 50.0
    if "max_wall_s" in sim:
        run["max_wall_s"] = num("max_wall_s", lo=0.0, lo_open=True)
    if "formulation" in sim:
        kw["formulation"] = rd.choice(S, None, ["formulation"], sim["formulation"], list(FORMULATIONS))
    if "csf_threshold" in sim:
        kw["csf_threshold"] = num("csf_threshold", lo=0.0, lo_open=True)
    if "csf_balance" in sim:
        kw["csf_balance"] = rd.boolean(S, None, ["csf_balance"], sim["csf_balance"])
    if "csf_balance_traction" in sim:
        kw["csf_balance_traction"] = rd.choice(S, None, ["csf_balance_traction"], sim["csf_balance_traction"], list(BALANCE_TRACTIONS))
    if "laplace_gauge" in sim:
        kw["laplace_gauge"] = rd.boolean(S, None, ["laplace_gauge"], sim["laplace_gauge"])
    if "viscous_transpose" in sim:
        kw["viscous_transpose"] = rd.boolean(S, None, ["viscous_transpose"], sim["viscous_transpose"])
    if "viscous_form" in sim:
        kw["viscous_form"] = rd.choice(S, None, ["viscous_form"], sim["viscous_form"], list(VISCOUS_FORMS))
    if "marangoni_split" in sim:
        kw["marangoni_split"] = rd.choice(S, None, ["marangoni_split"], sim["marangoni_split"], list(MARANGONI_SPLITS))
    if "marangoni_gradient" in sim:
        kw["marangoni_gradient"] = rd.choice(S, None, ["marangoni_gradient"], sim["marangoni_gradient"], list(MARANGONI_GRADIENTS))
    if "curvature_passes" in sim:
        kw["curvature_passes"] = rd.number(S, None, ["curvature_passes"], sim["curvature_passes"], lo=0, hi=10, integer=True)
    if "colour_passes" in sim:
        kw["colour_passes"] = rd.number(S, None, ["colour_passes"], sim["colour_passes"], lo=0, hi=10, integer=True)
    if "transport_velocity" in sim:
        kw["transport_velocity"] = num("transport_velocity", lo=0.0, hi=1.0)
    if "wetting_model" in sim:
        kw["wetting_model"] = rd.choice(S, None, ["wetting_model"], sim["wetting_model"], list(WETTING_MODELS))
    if "wetting_blend" in sim:
        kw["wetting_blend"] = num("wetting_blend", lo=0.0, hi=1.0)
    if "length_scale" in sim:
        kw["length_scale"] = num("length_scale", lo=0.0, lo_open=True)
    for key in CASE_SIMULATION_KEYS:
        if key in sim:
            kw[key] = rd.boolean(S, None, [key], sim[key])

    # [domain]
    dom = data["domain"]
    D = "domain"
    rd.check_keys(D, None, dom, DOMAIN_KEYS)
    for req in ("min", "max"):
        if req not in dom:
            raise CaseError(path, rd.loc.find(D, None, []), f"domain.{req}", "missing (required)")
    kw["domain_min"] = rd.vector(D, None, ["min"], dom["min"], dim)
    kw["domain_max"] = rd.vector(D, None, ["max"], dom["max"], dim)
    for k in range(dim):
        if kw["domain_max"][k] <= kw["domain_min"][k]:
            raise rd.fail(D, None, ["max"], f"{dom['max']!r} must exceed domain.min = {dom['min']!r} along every axis (axis {k})")
    if "periodic" in dom:
        kw["periodic"] = rd.vector(D, None, ["periodic"], dom["periodic"], dim, kind="boolean")
    if "gravity" in dom:
        kw["gravity"] = rd.vector(D, None, ["gravity"], dom["gravity"], dim)
    try:
        scene = Scene(**kw)
    except ValueError as exc:
        raise CaseError(path, rd.loc.find(S, None, []), "simulation", str(exc)) from None

    # [[fluid]]
    F = "fluid"
    for i, fl in enumerate(data["fluid"]):
        rd.check_keys(F, i, fl, FLUID_KEYS)
        for req in ("name", "density", "viscosity"):
            if req not in fl:
                raise CaseError(path, rd.loc.find(F, i, []), f"fluid[{i}].{req}", "missing (required)")
        name = rd.string(F, i, ["name"], fl["name"])
        if any(f.name == name for f in scene.fluids):
            raise rd.fail(F, i, ["name"], f"{name!r} is already used by another [[fluid]]")
        fkw = {
            "name": name,
            "density": rd.number(F, i, ["density"], fl["density"], lo=0.0, lo_open=True),
            "viscosity": case_property(rd, F, i, "viscosity", fl["viscosity"], lo=0.0),
        }
        case_fluid(rd, F, i, fl, fkw)
        if "sound_speed" in fl:
            fkw["sound_speed"] = rd.number(F, i, ["sound_speed"], fl["sound_speed"], lo=0.0, lo_open=True)
        if "gamma" in fl:
            fkw["gamma"] = rd.number(F, i, ["gamma"], fl["gamma"], lo=1.0, hi=10.0)
        if "background_pressure" in fl:
            fkw["background_pressure"] = rd.number(F, i, ["background_pressure"], fl["background_pressure"], lo=0.0)
        scene.add_fluid(Fluid(**fkw))
    names = [f.name for f in scene.fluids]

    # [[region]]
    R = "region"
    for i, rg in enumerate(data["region"]):
        rd.check_keys(R, i, rg, REGION_KEYS)
        for req in ("fluid", "shape"):
            if req not in rg:
                raise CaseError(path, rd.loc.find(R, i, []), f"region[{i}].{req}", "missing (required)")
        fluid = rd.string(R, i, ["fluid"], rg["fluid"])
        if fluid not in names:
            raise rd.fail(R, i, ["fluid"], f"{fluid!r} is not a [[fluid]] name (known: {', '.join(names)})")
        shape_t = rd.table(R, i, ["shape"], rg["shape"])
        if len(shape_t) != 1:
            raise rd.fail(R, i, ["shape"], "must hold exactly one shape: { box = { min, max } }, { disk = { center, radius } } "
                                           "or { cap = { wall, center, radius, angle } }")
        (kind, spec), = shape_t.items()
        if kind == "box":
            spec = rd.table(R, i, ["shape", "box"], spec)
            rd.check_keys(R, i, spec, ["min", "max"], prefix=["shape", "box"])
            for req in ("min", "max"):
                if req not in spec:
                    raise rd.fail(R, i, ["shape", "box"], f"missing {req!r}")
            shape: RegionShape = Box(rd.vector(R, i, ["shape", "box", "min"], spec["min"], dim),
                                    rd.vector(R, i, ["shape", "box", "max"], spec["max"], dim))
        elif kind == "disk":
            spec = rd.table(R, i, ["shape", "disk"], spec)
            rd.check_keys(R, i, spec, ["center", "radius"], prefix=["shape", "disk"])
            for req in ("center", "radius"):
                if req not in spec:
                    raise rd.fail(R, i, ["shape", "disk"], f"missing {req!r}")
            shape = Disk(rd.vector(R, i, ["shape", "disk", "center"], spec["center"], dim),
                         rd.number(R, i, ["shape", "disk", "radius"], spec["radius"], lo=0.0, lo_open=True))
        elif kind == "cap":
            spec = rd.table(R, i, ["shape", "cap"], spec)
            rd.check_keys(R, i, spec, ["wall", "center", "center_x", "radius", "angle"], prefix=["shape", "cap"])
            for req in ("wall", "radius"):
                if req not in spec:
                    raise rd.fail(R, i, ["shape", "cap"], f"missing {req!r}")
            if ("center" in spec) == ("center_x" in spec):
                raise rd.fail(R, i, ["shape", "cap"], "needs exactly one of 'center' (coordinates along the wall) or 'center_x'")
            if "center" in spec:
                c = spec["center"]
                center = rd.vector(R, i, ["shape", "cap", "center"], c, dim - 1) if isinstance(c, list) else \
                    [rd.number(R, i, ["shape", "cap", "center"], c)]
            else:
                center = [rd.number(R, i, ["shape", "cap", "center_x"], spec["center_x"])]
            shape = Cap(rd.choice(R, i, ["shape", "cap", "wall"], spec["wall"], list(side_axes(dim))), center,
                        rd.number(R, i, ["shape", "cap", "radius"], spec["radius"], lo=0.0, lo_open=True),
                        rd.number(R, i, ["shape", "cap", "angle"], spec.get("angle", 90.0), lo=0.0, hi=180.0, lo_open=True))
        elif kind == "polar":  # R(theta) = radius (1 + sum a_n cos(n theta)): a perturbed drop (2D)
            spec = rd.table(R, i, ["shape", "polar"], spec)
            rd.check_keys(R, i, spec, ["center", "radius", "modes"], prefix=["shape", "polar"])
            for req in ("center", "radius"):
                if req not in spec:
                    raise rd.fail(R, i, ["shape", "polar"], f"missing {req!r}")
            modes = spec.get("modes", [])
            if not isinstance(modes, list) or not all(isinstance(m, list) and len(m) == 2 for m in modes):
                raise rd.fail(R, i, ["shape", "polar", "modes"], f"{modes!r} must be a list of [n, amplitude] pairs")
            shape = Polar(rd.vector(R, i, ["shape", "polar", "center"], spec["center"], dim),
                          rd.number(R, i, ["shape", "polar", "radius"], spec["radius"], lo=0.0, lo_open=True),
                          [(rd.number(R, i, ["shape", "polar", "modes"], m[0], lo=0, integer=True),
                            rd.number(R, i, ["shape", "polar", "modes"], m[1])) for m in modes])
        else:
            raise rd.fail(R, i, ["shape", kind], "unknown shape (allowed: box, disk, cap, polar)")
        rkw: dict[str, Any] = {}
        if "velocity" in rg:
            rkw["velocity"] = rd.vector(R, i, ["velocity"], rg["velocity"], dim)
        if "temperature" in rg:
            rkw["temperature"] = case_temperature(rd, R, i, rg["temperature"])
        if "pressure" in rg:
            rkw["pressure"] = rd.number(R, i, ["pressure"], rg["pressure"])
        try:
            scene.add_region(fluid, shape, **rkw)
        except ValueError as exc:
            raise _scene_error(path, rd.loc.find(R, i, ["shape"]), f"region[{i}]", exc) from None

    # [[wall]]
    W = "wall"
    sides = list(side_axes(dim))
    for i, wl in enumerate(data.get("wall", [])):
        rd.check_keys(W, i, wl, WALL_KEYS)
        if "side" not in wl:
            raise CaseError(path, rd.loc.find(W, i, []), f"wall[{i}].side", "missing (required)")
        side = rd.choice(W, i, ["side"], wl["side"], sides)
        slip = rd.choice(W, i, ["slip"], wl["slip"], list(WALL_SLIP)) if "slip" in wl else None
        velocity = rd.vector(W, i, ["velocity"], wl["velocity"], dim) if "velocity" in wl else None
        thermal_kw = case_wall(rd, W, i, wl)
        if "contact_angle" in wl:
            ca = wl["contact_angle"]
            try:
                thermal_kw["contact_angle"] = parse_contact_angle(f"wall[{i}].contact_angle", dict(ca) if isinstance(ca, Mapping) else ca)
            except (ValueError, TypeError) as exc:
                raise _scene_error(path, rd.loc.find(W, i, ["contact_angle"]), f"wall[{i}]", exc) from None
        try:
            scene.add_wall(side, velocity=velocity, slip=slip, **thermal_kw)
        except ValueError as exc:
            raise _scene_error(path, rd.loc.find(W, i, ["side"]), f"wall[{i}]", exc) from None
    # [[buffer]]
    B = "buffer"
    for i, bf in enumerate(data.get("buffer", [])):
        rd.check_keys(B, i, bf, BUFFER_KEYS)
        for req in ("kind", "side"):
            if req not in bf:
                raise CaseError(path, rd.loc.find(B, i, []), f"buffer[{i}].{req}", "missing (required)")
        kind = rd.choice(B, i, ["kind"], bf["kind"], ["inlet", "outlet"])
        rd.check_keys(B, i, bf, BUFFER_KIND_KEYS[kind])
        side = rd.choice(B, i, ["side"], bf["side"], sides)
        layers = rd.number(B, i, ["layers"], bf["layers"], lo=1, hi=20, integer=True) if "layers" in bf else None
        try:
            if kind == "inlet":
                for req in ("fluid", "velocity"):
                    if req not in bf:
                        raise CaseError(path, rd.loc.find(B, i, []), f"buffer[{i}].{req}", "missing (required for an inlet)")
                if bf["fluid"] not in names:
                    raise rd.fail(B, i, ["fluid"], f"{bf['fluid']!r} is not a [[fluid]] name (known: {', '.join(names)})")
                scene.add_inlet(side, bf["fluid"], velocity=rd.number(B, i, ["velocity"], bf["velocity"], lo=0.0, lo_open=True),
                                profile=rd.choice(B, i, ["profile"], bf.get("profile", "uniform"), list(INLET_PROFILES)),
                                temperature=rd.number(B, i, ["temperature"], bf["temperature"], lo=0.0, lo_open=True) if "temperature" in bf else None,
                                layers=layers)
            else:
                scene.add_outlet(side, layers=layers,
                                 pressure=rd.number(B, i, ["pressure"], bf["pressure"]) if "pressure" in bf else None,
                                 mode=rd.choice(B, i, ["mode"], bf.get("mode", OUTLET_MODES[0]), list(OUTLET_MODES)))
        except ValueError as exc:
            if isinstance(exc, CaseError):
                raise
            raise _scene_error(path, rd.loc.find(B, i, ["side"]), f"buffer[{i}]", exc) from None

    if len({w.slip or scene.wall_slip for w in scene.walls}) > 1:
        raise CaseError(path, rd.loc.find(W, 0, ["slip"]), "wall.slip",
                        "every wall must have the same slip condition in this version")

    # [[interface]]
    I = "interface"
    for i, it in enumerate(data.get("interface", [])):
        rd.check_keys(I, i, it, INTERFACE_KEYS)
        for req in ("fluids", "tension"):
            if req not in it:
                raise CaseError(path, rd.loc.find(I, i, []), f"interface[{i}].{req}", "missing (required)")
        pair = it["fluids"]
        if not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(x, str) for x in pair):
            raise rd.fail(I, i, ["fluids"], f"{pair!r} must be a list of two [[fluid]] names")
        for name in pair:
            if name not in names:
                raise rd.fail(I, i, ["fluids"], f"{name!r} is not a [[fluid]] name (known: {', '.join(names)})")
        if pair[0] == pair[1]:
            raise rd.fail(I, i, ["fluids"], f"{pair!r} must name two different fluids")
        tension = rd.number(I, i, ["tension"], it["tension"], lo=0.0, lo_open=True)
        thermal_kw = {k: rd.number(I, i, [k], it[k], lo=0.0 if k == "T_ref" else None) for k in CASE_INTERFACE_KEYS if k in it}
        try:
            scene.add_interface(pair, tension, **thermal_kw)
        except ValueError as exc:
            raise _scene_error(path, rd.loc.find(I, i, ["fluids"]), f"interface[{i}]", exc) from None
    if scene.interfaces and any(f.sound_speed is None for f in scene.fluids):
        try:  # the default sound speed needs the capillary length
            scene.capillary_length()
        except ValueError as exc:
            raise CaseError(path, rd.loc.find(S, None, []), "simulation.length_scale", str(exc).partition(": ")[2]) from None

    try:  # the lattice must fit the domain (periodic and walled axes)
        scene.cells_per_axis()
    except ValueError as exc:
        raise CaseError(path, rd.loc.find(S, None, ["dx"]), "simulation.dx", str(exc)) from None

    if "track" in sim:  # droplet diagnostics (marangoni.diagnostics), by fluid name
        names = [f.name for f in scene.fluids]
        track = sim["track"] if isinstance(sim["track"], list) else [sim["track"]]
        for v in track:
            rd.choice(S, None, ["track"], v, names)
        run["track"] = list(track)
        if "track_wall" in sim:
            run["track_wall"] = rd.choice(S, None, ["track_wall"], sim["track_wall"], [w.side for w in scene.walls])
    elif "track_wall" in sim:
        raise rd.fail(S, None, ["track_wall"], "needs 'track' (the fluids whose droplets are tracked)")

    chosen = {k: v for k, v in (("variant", variant), ("resolution", resolution)) if v is not None}
    # the saved case text says which options made this scene (a restart must repeat them)
    scene.case_text = "".join(f"# run with --{k} {v}\n" for k, v in chosen.items()) + text
    scene.case_path = path
    run.update(chosen)
    return scene, run


def load_case_text(text: str, path: str = "<case>", variant: str | None = None,
                   resolution: float | None = None) -> tuple[Scene, dict[str, Any]]:
    """Parse case-file text; ``path`` is only used in messages."""
    return _parse(text, path, variant, resolution)


def _case_path(path: str | os.PathLike) -> Path | None:
    p = Path(path)
    if p.exists():
        return p
    from .cases import resolve_case

    resolved = resolve_case(str(path))
    return resolved if isinstance(resolved, Path) else None


def load_case(path: str | os.PathLike, variant: str | None = None,
              resolution: float | None = None) -> tuple[Scene, dict[str, Any]]:
    """Read a case file (or a built-in case by name, see ``marangoni cases``).

    variant: the name of a ``[variant.NAME]`` table laid over the case.
    resolution: particles per ``length_scale`` (dx = length_scale / resolution).
    Returns ``(scene, run_options)``; ``run_options`` holds ``t_end``, ``output_every``
    and ``max_wall_s`` when given (and the variant and resolution chosen).  Build and run with
    ``scene.build().run(opts["t_end"], every=opts["output_every"], output=...)``.
    """
    p = Path(path)
    if not p.exists():
        from .cases import resolve_case

        resolved = resolve_case(str(path))
        if resolved is None:
            raise FileNotFoundError(f"{path}: no such case file or built-in case (see `marangoni cases`)")
        if callable(resolved):
            if variant is not None or resolution is not None:
                raise ValueError(f"{path}: a built-in case made in Python takes no --variant or --resolution")
            return resolved()
        p = resolved
    return _parse(read_case_text(p), str(p), variant, resolution)


def read_case_text(path: Path) -> str:
    """The text of a case file; a file that is not UTF-8 text is a CaseError, not a codec error."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise CaseError(str(path), line, "file", f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}): "
                                                 "a case file must be TOML text") from None
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise CaseError(str(path), line, "file", "contains a NUL byte: a case file must be TOML text, not binary")
    return text
