"""Built-in cases, listed by ``marangoni cases`` and runnable by name.

The registry maps a name to ``(description, source)`` where ``source`` is either the
path of a TOML case file or a builder function returning ``(Scene, run_options)``.

* Every ``*.toml`` file in this directory is registered automatically; its name is the
  file stem with ``_`` written as ``-`` and its description is the first comment line.
* Python modules in this package may call :func:`register` at import time; they are
  imported when the registry is first listed.
"""

from __future__ import annotations

import importlib
import pkgutil
import warnings
from pathlib import Path
from typing import Any, Callable, Union

__all__ = ["CASES", "register", "list_cases", "resolve_case", "case_dir"]

Builder = Callable[[], tuple[Any, dict]]
Source = Union[Path, Builder]

#: name -> (description, TOML path or builder function)
CASES: dict[str, tuple[str, Source]] = {}
_discovered = False


def case_dir() -> Path:
    """Directory holding the shipped case files."""
    return Path(__file__).resolve().parent


def register(name: str, description: str, source: Source | str) -> None:
    """Add a built-in case (a TOML path or a function returning ``(scene, run_options)``)."""
    if isinstance(source, str):
        source = Path(source)
    CASES[name] = (description, source)


def _description(path: Path) -> str:
    for line in path.read_text().splitlines():
        s = line.strip()
        if s.startswith("#"):
            return s.lstrip("#").strip()
        if s:
            break
    return ""


def _discover() -> None:
    global _discovered
    if _discovered:
        return
    _discovered = True
    for path in sorted(case_dir().glob("*.toml")):
        name = path.stem.replace("_", "-")
        CASES.setdefault(name, (_description(path), path))
    for mod in pkgutil.iter_modules([str(case_dir())]):
        try:
            importlib.import_module(f"{__name__}.{mod.name}")
        except Exception as exc:  # a broken optional case must not break the listing
            warnings.warn(f"built-in case module {mod.name!r} failed to import: {exc}", stacklevel=2)


def list_cases() -> list[tuple[str, str]]:
    """``(name, description)`` of every built-in case, sorted by name."""
    _discover()
    return sorted((name, desc) for name, (desc, _) in CASES.items())


def resolve_case(name: str) -> Source | None:
    """The source of a built-in case (``_`` and ``-`` are interchangeable), or None."""
    _discover()
    for key in (name, name.replace("_", "-"), name.removesuffix(".toml").replace("_", "-")):
        if key in CASES:
            return CASES[key][1]
    return None
