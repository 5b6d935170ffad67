"""A scene written down: its JSON-able description (``Scene.to_dict``) and the TOML case
file that rebuilds it (:func:`scene_to_toml`).

Serialisation, below the simulation (which stores both in its output) and independent of
the case-file reader :mod:`marangoni.casefile`, which turns such a file back into a scene.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from .shapes import Box, Cap, Polar, RegionShape, Shape
from .thermal import CASE_INTERFACE_KEYS, CASE_SIMULATION_KEYS, CASE_WALL_KEYS

__all__ = ["scene_dict", "scene_to_toml", "BUFFER_KIND_KEYS"]

#: Case-file keys of each kind of [[buffer]].
BUFFER_KIND_KEYS = {"inlet": ("kind", "side", "fluid", "velocity", "profile", "temperature", "layers"),
                    "outlet": ("kind", "side", "layers", "pressure", "mode")}


def scene_dict(scene: Any, strict: bool = True) -> dict[str, Any]:
    """A JSON-able description of ``scene`` (stored in the output's /meta; ``Scene.to_dict``).

    A region shape given as a Python function (a :class:`marangoni.Shape`, a
    :class:`marangoni.Polar` with a callable radius) has no such description: ``strict``
    refuses it with a ValueError naming the region, otherwise it is written as a string
    ``"<Shape ...>"`` (as velocity functions are)."""

    def vec(v: Any) -> Any:
        if v is None:
            return None
        if hasattr(v, "to_config"):  # thermal.Profile
            return v.to_config()
        if callable(v):
            return f"<function {getattr(v, '__name__', 'f')}>"
        return np.asarray(v, float).tolist() if not np.isscalar(v) else float(v)

    def shape(k: int, s: RegionShape) -> Any:
        if isinstance(s, Shape) or (isinstance(s, Polar) and callable(s.radius)):
            if strict:
                raise ValueError(f"regions[{k}].shape = {s!r}: a shape given as a Python function cannot be written "
                                 "to a case file or a scene description; use a Box, Disk, Cap or a Polar with "
                                 "radius = R0 and Fourier modes")
            return f"<{s!r}>"
        if isinstance(s, Polar):
            return {"polar": {"center": vec(s.center), "radius": float(s.radius),
                              "modes": [[int(n), float(a)] for n, a in s.modes]}}
        if isinstance(s, Box):
            return {"box": {"min": vec(s.min), "max": vec(s.max)}}
        if isinstance(s, Cap):
            return {"cap": {"wall": s.side, "center": vec(s.center), "radius": float(s.radius), "angle": float(s.angle)}}
        return {"disk": {"center": vec(s.center), "radius": float(s.radius)}}

    return {
        "dim": scene.dim,
        "dx": scene.dx,
        "domain_min": scene.domain_min.tolist(),
        "domain_max": scene.domain_max.tolist(),
        "periodic": list(scene.periodic),
        "h_factor": scene.h_factor,
        "kernel": scene.kernel,
        "smoothing": scene.smoothing,
        "gravity": scene.gravity.tolist(),
        "wall_layers": scene.wall_layers,
        "wall_slip": scene.wall_slip,
        "artificial_viscosity": list(scene.artificial_viscosity),
        "density_diffusion": scene.density_diffusion,
        "dt": scene.dt,
        "dt_override": scene.dt_override,
        "threads": scene.threads,
        "velocity_scale": scene.velocity_scale,
        "cfl": dict(scene.cfl),
        "hydrostatic": scene.hydrostatic,
        "formulation": scene.formulation,
        "csf_threshold": scene.csf_threshold,
        "csf_balance": scene.csf_balance,
        "csf_balance_traction": scene.csf_balance_traction,
        "laplace_gauge": scene.laplace_gauge,
        "viscous_transpose": scene.viscous_transpose,
        "viscous_form": scene.viscous_form,
        "marangoni_split": scene.marangoni_split,
        "marangoni_gradient": scene.marangoni_gradient,
        "curvature_passes": scene.curvature_passes,
        "colour_passes": scene.colour_passes,
        "transport_velocity": scene.transport_velocity,
        "wetting_blend": scene.wetting_blend,
        "wetting_model": scene.wetting_model,
        "length_scale": scene.length_scale,
        "fluids": [{k: (v.to_config() if hasattr(v, "to_config") else v) for k, v in vars(f).items()} for f in scene.fluids],
        "regions": [
            {"fluid": r.fluid, "shape": shape(k, r.shape), "velocity": vec(r.velocity), "temperature": vec(r.temperature),
             "pressure": vec(r.pressure)}
            for k, r in enumerate(scene.regions)
        ],
        "walls": [{"side": w.side, "velocity": vec(w.velocity), "slip": w.slip, "thermal": w.thermal,
                   "temperature": w.temperature.to_config() if hasattr(w.temperature, "to_config") else vec(w.temperature),
                   "flux": w.flux,
                   "contact_angle": None if w.contact_angle is None else vars(w.contact_angle)} for w in scene.walls],
        "interfaces": [{"fluids": list(i.fluids), "tension": i.tension, "dtension_dT": i.dtension_dT, "T_ref": i.T_ref}
                       for i in scene.interfaces],
        "inlet": None if scene.inlet is None else {
            "side": scene.inlet.side, "fluid": scene.inlet.fluid, "velocity": vec(scene.inlet.velocity),
            "profile": scene.inlet.profile, "temperature": scene.inlet.temperature, "layers": scene.inlet.layers},
        "outlet": None if scene.outlet is None else {
            "side": scene.outlet.side, "layers": scene.outlet.layers, "pressure": scene.outlet.pressure,
            "mode": scene.outlet.mode},
        "energy": scene.energy,
        "pressure_work": scene.pressure_work,
        "viscous_dissipation": scene.viscous_dissipation,
    }


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise ValueError(f"cannot write {v!r} to TOML")


def scene_to_toml(scene: Any, run_options: dict[str, Any] | None = None) -> str:
    """The case-file text that rebuilds ``scene`` (raises ValueError for values a case
    file cannot hold, such as velocity functions)."""
    d = scene_dict(scene)
    sim: dict[str, Any] = {"dim": d["dim"], "dx": d["dx"]}
    for key in ("t_end", "output_every", "max_wall_s", "track", "track_wall"):
        if run_options and run_options.get(key) is not None:
            sim[key] = run_options[key]
    sim.update({"h_factor": d["h_factor"], "kernel": d["kernel"], "smoothing": d["smoothing"]})
    a, b = d["artificial_viscosity"]
    sim["artificial_viscosity"] = [a, b] if b else a
    sim["density_diffusion"] = d["density_diffusion"]
    if d["velocity_scale"] is not None:
        sim["velocity_scale"] = d["velocity_scale"]
    sim["hydrostatic"] = d["hydrostatic"]
    if scene._wall_layers is not None:
        sim["wall_layers"] = scene._wall_layers
    sim["wall_slip"] = d["wall_slip"]
    sim["threads"] = d["threads"]
    if d["dt"] is not None:
        sim["dt"] = d["dt"]
    sim["dt_override"] = d["dt_override"]
    sim["cfl"] = d["cfl"]
    sim["formulation"] = d["formulation"]
    sim["csf_threshold"] = d["csf_threshold"]
    if not d["csf_balance"]:
        sim["csf_balance"] = False
    if d.get("csf_balance_traction", "normal") != "normal":
        sim["csf_balance_traction"] = d["csf_balance_traction"]
    if d.get("laplace_gauge"):
        sim["laplace_gauge"] = True
    if d.get("viscous_transpose"):
        sim["viscous_transpose"] = True
    if d.get("viscous_form") is not None:
        sim["viscous_form"] = d["viscous_form"]
    if d.get("marangoni_split", "viscosity") != "viscosity":
        sim["marangoni_split"] = d["marangoni_split"]
    if d.get("marangoni_gradient", "interface") != "interface":
        sim["marangoni_gradient"] = d["marangoni_gradient"]
    if d.get("curvature_passes") is not None:
        sim["curvature_passes"] = d["curvature_passes"]
    if d.get("colour_passes") is not None:
        sim["colour_passes"] = d["colour_passes"]
    if d.get("transport_velocity") is not None:
        sim["transport_velocity"] = d["transport_velocity"]
    if any(w.get("contact_angle") for w in d["walls"]):
        sim["wetting_model"] = d["wetting_model"]
        sim["wetting_blend"] = d["wetting_blend"]
    if d["length_scale"] is not None:
        sim["length_scale"] = d["length_scale"]
    for key in CASE_SIMULATION_KEYS:
        if d.get(key) not in (None, False):
            sim[key] = d[key]
    out = ["# written by marangoni from a Python scene", "[simulation]"]
    out += [f"{k} = {_toml_value(v)}" for k, v in sim.items()]
    out += ["", "[domain]", f"min = {_toml_value(d['domain_min'])}", f"max = {_toml_value(d['domain_max'])}",
            f"periodic = {_toml_value(d['periodic'])}", f"gravity = {_toml_value(d['gravity'])}"]
    for f in d["fluids"]:
        out += ["", "[[fluid]]"] + [f"{k} = {_toml_value(v)}" for k, v in f.items() if v is not None]
    for r in d["regions"]:
        for key in ("velocity", "temperature", "pressure"):
            if isinstance(r.get(key), str):
                raise ValueError(f"region {key} given as a function cannot be written to a case file")
        out += ["", "[[region]]", f"fluid = {_toml_value(r['fluid'])}", f"shape = {_toml_value(r['shape'])}"]
        out += [f"{k} = {_toml_value(r[k])}" for k in ("velocity", "temperature", "pressure") if r.get(k) is not None]
    for w in d["walls"]:
        out += ["", "[[wall]]", f"side = {_toml_value(w['side'])}"]
        out += [f"{k} = {_toml_value(w[k])}" for k in ("slip", "velocity") if w[k] is not None]
        out += [f"{k} = {_toml_value(w[k])}" for k in CASE_WALL_KEYS if w.get(k) is not None and w.get(k) != "adiabatic"]
        ca = w.get("contact_angle")
        if ca:
            spec: Any = ca["degrees"] if not ca["per_kelvin"] and ca["fluid"] is None else (
                {"law": "linear", "T_ref": ca["T_ref"], "at_T_ref": ca["degrees"], "per_kelvin": ca["per_kelvin"]}
                if ca["per_kelvin"] else {"law": "constant", "value": ca["degrees"]})
            if isinstance(spec, dict) and ca["fluid"] is not None:
                spec["fluid"] = ca["fluid"]
            out.append(f"contact_angle = {_toml_value(spec)}")
    for it in d["interfaces"]:
        out += ["", "[[interface]]", f"fluids = {_toml_value(it['fluids'])}", f"tension = {_toml_value(it['tension'])}"]
        out += [f"{k} = {_toml_value(it[k])}" for k in CASE_INTERFACE_KEYS if it.get(k)]
    for kind in ("inlet", "outlet"):
        b = d.get(kind)
        if b is None:
            continue
        if kind == "inlet" and isinstance(b["velocity"], str):
            raise ValueError("an inlet velocity given as a function cannot be written to a case file")
        out += ["", "[[buffer]]", f"kind = {_toml_value(kind)}"]
        out += [f"{k} = {_toml_value(b[k])}" for k in BUFFER_KIND_KEYS[kind][1:] if b.get(k) is not None]
    return "\n".join(out) + "\n"
