"""Physical parameters of the validations: a frozen dataclass per validation, ``--set`` / ``--show``.

Each validation in :mod:`marangoni.validate`, :mod:`marangoni.validate_thermal` and
:mod:`marangoni.validate_wetting` is a function of one :class:`ValidationParams` subclass,
whose defaults are the published set the validation was measured with, and whose
``reference(variant)`` evaluates the analytical reference at the parameters given.  Fields are
declared with :func:`param`, which carries the unit, the meaning and the allowed range, so
that range checks, ``marangoni validate NAME --show`` and the parsing of
``--set key=value`` are written once here.
"""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from typing import Any, ClassVar, Sequence, TypeVar

__all__ = ["ParameterError", "ValidationParams", "StepParams", "param", "CFL_LIMITS"]

P = TypeVar("P", bound="ValidationParams")


class ParameterError(ValueError):
    """A validation parameter that is unknown, of the wrong type or outside its range; the
    message names the parameter, the value and what is allowed."""


def param(default: Any, unit: str = "", help: str = "", *, gt: float | None = None, ge: float | None = None,
          lt: float | None = None, le: float | None = None, choices: Sequence[Any] | None = None) -> Any:
    """A dataclass field with its unit, meaning and allowed range (open ``gt``/``lt``,
    closed ``ge``/``le`` bounds, or ``choices``), checked on construction."""
    meta = {"unit": unit, "help": help, "gt": gt, "ge": ge, "lt": lt, "le": le,
            "choices": tuple(choices) if choices is not None else None}
    return dataclasses.field(default=default, metadata=meta)


def _range_text(meta: typing.Mapping[str, Any]) -> str:
    parts = []
    for key, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(key) is not None:
            parts.append(f"{op} {meta[key]:g}")
    if meta.get("choices"):
        parts.append("one of " + ", ".join(map(str, meta["choices"])))
    return " and ".join(parts)


def _in_range(value: float, meta: typing.Mapping[str, Any]) -> bool:
    if isinstance(value, float) and not math.isfinite(value):
        return False
    return not ((meta["gt"] is not None and not value > meta["gt"]) or (meta["ge"] is not None and not value >= meta["ge"])
                or (meta["lt"] is not None and not value < meta["lt"]) or (meta["le"] is not None and not value <= meta["le"]))


def _scalar_types(tp: Any) -> tuple[Any, ...]:
    """The member types of ``X | None`` (``(X, NoneType)``) or ``(tp,)``."""
    if isinstance(tp, types.UnionType) or typing.get_origin(tp) is typing.Union:
        return typing.get_args(tp)
    return (tp,)


def _parse_scalar(text: str, tp: Any) -> Any:
    if tp is bool:
        low = text.strip().lower()
        if low in ("true", "1", "yes", "on"):
            return True
        if low in ("false", "0", "no", "off"):
            return False
        raise ValueError("expected true or false")
    if tp is int:
        return int(text)
    if tp is float:
        return float(text)
    if tp is str:
        return text
    raise ValueError(f"cannot parse a {tp}")


def _parse(text: str, tp: Any) -> Any:
    """``text`` as a value of the field type ``tp`` (float, int, bool, str, ``X | None``
    with ``none``, a tuple written ``a,b,...``)."""
    members = _scalar_types(tp)
    if type(None) in members and text.strip().lower() in ("none", "null", ""):
        return None
    tp = next(t for t in members if t is not type(None))
    if typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        items = [s for s in text.replace(" ", "").split(",") if s]
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_parse_scalar(s, args[0]) for s in items)
        if len(items) != len(args):
            raise ValueError(f"expected {len(args)} comma-separated values")
        return tuple(_parse_scalar(s, t) for s, t in zip(items, args))
    return _parse_scalar(text, tp)


def _type_name(tp: Any) -> str:
    return " | ".join("none" if t is type(None) else getattr(t, "__name__", str(t)) for t in _scalar_types(tp)) \
        if typing.get_origin(tp) is not tuple else str(tp).replace("typing.", "")


def _type_ok(value: Any, tp: Any) -> bool:
    for t in _scalar_types(tp):
        if t is type(None) and value is None:
            return True
        if typing.get_origin(t) is tuple:
            if isinstance(value, tuple):
                return True
            continue
        if t is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            return True
        if t is int and isinstance(value, int) and not isinstance(value, bool):
            return True
        if t in (bool, str) and isinstance(value, t):
            return True
    return False


@dataclasses.dataclass(frozen=True)
class ValidationParams:
    """Base of the validations' parameter sets.  Subclasses declare their fields with
    :func:`param`, may add cross-field checks in :meth:`check`, and give the analytical
    reference at their values in :meth:`reference`."""

    #: The validation's name (``marangoni validate NAME``), used in the error messages.
    NAME: ClassVar[str] = ""

    def __post_init__(self) -> None:
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not _type_ok(value, hints[f.name]):
                self.fail(f.name, f"expected {_type_name(hints[f.name])}")
            ranged = [value] if isinstance(value, (int, float)) and not isinstance(value, bool) else (
                list(value) if isinstance(value, tuple) and all(isinstance(v, (int, float)) for v in value) else [])
            if any(not _in_range(v, f.metadata) for v in ranged if f.metadata):
                self.fail(f.name, f"must be {_range_text(f.metadata)}")
            if f.metadata.get("choices") and value is not None and value not in f.metadata["choices"]:
                self.fail(f.name, f"must be {_range_text(f.metadata)}")
        self.check()

    def fail(self, name: str, why: str) -> typing.NoReturn:
        """Raise :class:`ParameterError` for parameter ``name`` (its current value) and ``why``."""
        raise ParameterError(f"{self.NAME}: {name} = {getattr(self, name)!r}: {why}")

    def check(self) -> None:
        """Cross-field constraints (a drop that must fit its box, ...); raise with :meth:`fail`."""

    def reference(self, variant: str | None = None) -> dict[str, Any]:
        """The analytical reference at these parameters (and ``variant``), by name."""
        return {}

    def replace(self: P, **changes: Any) -> P:
        """A copy with ``changes`` (None values are left out: 'not given')."""
        given = {k: v for k, v in changes.items() if v is not None}
        unknown = set(given) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise ParameterError(f"{self.NAME}: unknown parameter(s) {', '.join(sorted(unknown))}; "
                                 f"known: {', '.join(f.name for f in dataclasses.fields(self))}")
        return dataclasses.replace(self, **given) if given else self

    def non_default(self) -> dict[str, Any]:
        """The fields that differ from the defaults, by name."""
        base = type(self)()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != getattr(base, f.name)}

    @classmethod
    def from_settings(cls: type[P], settings: Sequence[str]) -> P:
        """Parameters from ``key=value`` strings (``--set``), each value parsed by its field's type."""
        hints = typing.get_type_hints(cls)
        names = [f.name for f in dataclasses.fields(cls)]
        values: dict[str, Any] = {}
        for item in settings:
            key, eq, text = item.partition("=")
            key = key.strip()
            if not eq:
                raise ParameterError(f"{cls.NAME}: --set {item!r}: expected key=value")
            if key not in names:
                raise ParameterError(f"{cls.NAME}: unknown parameter {key!r}; known: {', '.join(names)}")
            try:
                values[key] = _parse(text, hints[key])
            except ValueError as exc:
                raise ParameterError(f"{cls.NAME}: {key} = {text!r}: expected {_type_name(hints[key])} ({exc})") from None
        return cls(**values)

    def describe(self) -> str:
        """One line per parameter: name, value (and the default where it differs), unit, meaning, range."""
        hints = typing.get_type_hints(type(self))
        base = type(self)()
        lines = []
        for f in dataclasses.fields(self):
            value, default = getattr(self, f.name), getattr(base, f.name)
            shown = f"{value!r}" + ("" if value == default else f" (default {default!r})")
            unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
            rng = _range_text(f.metadata) if f.metadata else ""
            lines.append(f"  {f.name:<22} = {shown:<24} {_type_name(hints[f.name])}{unit}: {f.metadata.get('help', '')}"
                         + (f" ({rng})" if rng else ""))
        return "\n".join(lines)


#: The time-step limits whose safety factors a :class:`StepParams` can scale ("all": every one).
CFL_LIMITS = ("all", "acoustic", "viscous", "force", "capillary", "thermal")


@dataclasses.dataclass(frozen=True)
class StepParams(ValidationParams):
    """The time-step knobs of the stability map (issue 23, ``marangoni.stability_map``): one
    limit's CFL factor (or all of them) times ``cfl_scale``, every fluid's sound speed (given,
    or the Scene's default) times ``sound_speed_scale``, and the transport velocity's beta.  At
    1, 1 and None the scene is untouched (None: the Scene's own transport-velocity default)."""

    cfl_limit: str = param("all", "", "the limit whose CFL factor cfl_scale multiplies", choices=CFL_LIMITS)
    cfl_scale: float = param(1.0, "", "multiplier of the default CFL factor(s) (the engine allows up to 4 x)", ge=0.0625, le=4.0)
    sound_speed_scale: float = param(1.0, "", "multiplier of every fluid's sound speed", ge=0.125, le=8.0)
    transport_velocity: float | None = param(None, "", "beta of the transport-velocity formulation (Scene.transport_velocity; none: the Scene's default, 0: off)", ge=0.0, le=1.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        self._check_steps()  # not in check(): subclasses override that without calling up

    def _check_steps(self) -> None:
        from .engine_config import CFL_MAX, DEFAULT_CFL

        for k in DEFAULT_CFL:
            if self.cfl_limit in ("all", k) and DEFAULT_CFL[k] * self.cfl_scale > CFL_MAX[k] * (1 + 1e-12):
                self.fail("cfl_scale", f"{self.cfl_scale:g} x the default {k} factor {DEFAULT_CFL[k]:g} is above the "
                                       f"engine's {CFL_MAX[k]:g}: at most {CFL_MAX[k] / DEFAULT_CFL[k]:g} for {k}")

    def apply_steps(self, scene: Any) -> Any:
        """``scene`` with the scaled CFL factors and sound speeds (call after its fluids,
        regions and interfaces are in: the default sound speed depends on them)."""
        from .engine_config import DEFAULT_CFL, parse_cfl
        from .lattice import build
        from .scales import resolved_fluids

        if self.cfl_scale != 1.0:
            keys = [k for k in DEFAULT_CFL if self.cfl_limit in ("all", k)]
            scene.cfl = parse_cfl({**scene.cfl, **{k: DEFAULT_CFL[k] * self.cfl_scale for k in keys}})
        if self.sound_speed_scale != 1.0:
            resolved = {f.name: f.sound_speed for f in resolved_fluids(scene, build(scene))}
            scene.fluids = [dataclasses.replace(f, sound_speed=resolved[f.name] * self.sound_speed_scale) for f in scene.fluids]
        if self.transport_velocity is not None:
            from .engine_config import parse_transport_velocity

            scene.transport_velocity = parse_transport_velocity(self.transport_velocity, scene.advection)
        return scene
