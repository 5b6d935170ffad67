"""The package's import graph: one way, no cycle, each module saying what it owns.

The graph counts every import anywhere in a module's source (top level, inside functions,
under ``if TYPE_CHECKING``), because an import moved into a function still ties the two
modules together: it hides a cycle, it does not break it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "marangoni"

#: Layers, lowest first (README, Layout): a module may import only from its own layer or below.
LAYERS = [
    {"_version", "checks", "errors", "guards", "plausibility"},
    {"shapes", "laws", "materials"},
    {"boundaries", "lattice", "scales", "thermal", "wetting", "engine_config", "casewriter", "diagnostics", "io"},
    {"simulation"},
    {"scene"},
    {"casefile", "cases"},
    {"validate", "validate_thermal", "validate_wetting", "validation_params", "sweep", "stability_map", "bench", "post", "post.plot", "post.accuracy", "post.paper", "__main__", "__init__"},
]


#: Compiled modules of the package (the engine, ``marangoni._core``): leaves of the graph.
COMPILED = {"_core"}


def _modules() -> dict[str, Path]:
    """Module name relative to the package (``scene``, ``post.plot``; a package is its name) -> file."""
    out = {}
    for p in PACKAGE.rglob("*.py"):
        rel = p.relative_to(PACKAGE).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1] or ["__init__"]
        out[".".join(parts)] = p
    return out


def _imports(name: str, path: Path, modules: set[str]) -> set[str]:
    """The package modules that ``name`` imports anywhere in its source."""
    is_pkg = path.name == "__init__.py"
    here = name.split(".") if name != "__init__" else []
    found: set[str] = set()

    def resolve(mod: str) -> str | None:
        mod = mod.strip(".")
        return (mod or "__init__") if (mod or "__init__") in modules else None

    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "marangoni" or a.name.startswith("marangoni."):
                    target = resolve(a.name.removeprefix("marangoni"))
                    if target:
                        found.add(target)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here if is_pkg else here[:-1]
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                mod = ".".join(base + ([node.module] if node.module else []))
            elif node.module and (node.module == "marangoni" or node.module.startswith("marangoni.")):
                mod = node.module.removeprefix("marangoni").strip(".")
            else:
                continue
            for a in node.names:  # ``from . import scales`` imports the module scales
                sub = f"{mod}.{a.name}".strip(".")
                if sub in COMPILED:
                    continue  # the engine is a leaf below every module
                target = resolve(sub) or resolve(mod)
                if target:
                    found.add(target)
    found.discard(name)
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _imports(name, path, set(modules)) for name, path in modules.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a path ``[a, b, ..., a]``, or None."""
    state: dict[str, int] = {}  # 1 = on the stack, 2 = done
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_cycle_finder_finds_a_cycle_hidden_in_a_function(tmp_path):
    # the walker must see function-level imports: a lazy import does not break a cycle
    (tmp_path / "a.py").write_text("def f():\n    from .b import g\n")
    (tmp_path / "b.py").write_text("from .a import f\n")
    graph = {n: _imports(n, tmp_path / f"{n}.py", {"a", "b"}) for n in ("a", "b")}
    assert graph == {"a": {"b"}, "b": {"a"}}
    assert _cycle(graph) in (["a", "b", "a"], ["b", "a", "b"])


def test_no_import_cycle():
    graph = _graph()
    assert "scene" in graph and "simulation" in graph["scene"]  # the walk sees real imports
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_every_module_has_a_layer_and_imports_only_downwards():
    graph = _graph()
    layer = {m: k for k, names in enumerate(LAYERS) for m in names}
    missing = sorted(set(graph) - set(layer))
    assert not missing, f"modules without a layer in LAYERS (and the README table): {missing}"
    upward = [f"{a} (layer {layer[a]}) imports {b} (layer {layer[b]})"
              for a, targets in graph.items() for b in targets if layer[b] > layer[a]]
    assert not upward, "imports against the layering:\n" + "\n".join(sorted(upward))


@pytest.mark.parametrize("name", sorted(_modules()))
def test_module_docstring_says_what_it_owns(name):
    path = _modules()[name]
    doc = ast.get_docstring(ast.parse(path.read_text()))
    assert doc and len(doc.splitlines()[0].split()) >= 4, f"{path.name}: first docstring line should say what it owns"
