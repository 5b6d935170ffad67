"""Accuracy against cost: the error of validation rows against what they took to compute.

Rows are those of ``marangoni validate --json`` (each with ``case``, ``variant``,
``resolution``, ``error``, ``wall_s`` and, where known, ``particles`` and ``steps``); a chart
puts one line per (case, variant) through its resolutions, so a scheme that buys its
accuracy cheaply sits low and to the left.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Iterable, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

__all__ = ["COSTS", "load_rows", "plot_accuracy_cost", "save_accuracy_cost"]

#: Cost measures: wall seconds (depends on the machine and the threads) or particle-steps
#: (particles x steps, the machine-independent work).
COSTS = {"wall_s": "wall time [s]", "particle_steps": "particle-steps"}
#: Errors at or below this are drawn at it (exact results such as a conserved energy to
#: round-off would otherwise sit at minus infinity on the log axis).
ERROR_FLOOR = 1e-12


def load_rows(paths: Sequence[str | os.PathLike]) -> list[dict[str, Any]]:
    """The rows of one or more ``marangoni validate --json`` files (a JSON list), or
    ``marangoni sweep`` files (``.jsonl``, a row per line; its failed rows left out),
    concatenated."""
    rows: list[dict[str, Any]] = []
    for p in paths:
        path = Path(p)
        try:
            if path.suffix == ".jsonl":
                data = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
                data = [r for r in data if not (isinstance(r, dict) and r.get("status") == "failed")]
            else:
                data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not JSON ({exc.msg} at line {exc.lineno})") from None
        if not isinstance(data, list) or not all(isinstance(r, dict) and "case" in r for r in data):
            raise ValueError(f"{path}: not a list of validation rows (each a mapping with 'case', 'error', 'wall_s'), "
                             "as `marangoni validate --json` prints")
        rows.extend(data)
    return rows


def _cost(row: dict[str, Any], cost: str) -> float | None:
    if cost == "wall_s":
        v = row.get("wall_s")
    else:
        n, s = row.get("particles"), row.get("steps")
        v = None if n is None or s is None else float(n) * float(s)
    return float(v) if v is not None and math.isfinite(float(v)) and float(v) > 0 else None


def plot_accuracy_cost(rows: Iterable[dict[str, Any]], ax: Any = None, cost: str = "wall_s", title: str | None = None,
                       error: str | Sequence[str] = "error") -> Any:
    """Log-log chart of the column ``error`` (in %) against ``cost`` (:data:`COSTS`), one
    line per (case, variant) ordered by resolution, each point labelled with its resolution.
    ``error`` may name several columns (e.g. ``("error", "error_u")``: the two-layer
    channel's headline error is that of T, its open one that of |u|); each row then gives a
    line per column it has, labelled with the column beyond the first.  Rows with none of
    them finite, or without a cost (failed runs, stability-edge rows), are left out and
    counted in the caption.  Returns the axes."""
    if cost not in COSTS:
        raise ValueError(f"cost = {cost!r}: must be one of {', '.join(COSTS)}")
    columns = [error] if isinstance(error, str) else list(error)
    if not columns:
        raise ValueError("error = []: name at least one error column")
    groups: dict[tuple[str, str], list[tuple[float, float, Any]]] = {}
    skipped = 0
    for row in rows:
        c = _cost(row, cost)
        found = False
        for k, col in enumerate(columns if c is not None else ()):
            err = row.get(col)
            if not isinstance(err, (int, float)) or not math.isfinite(float(err)):
                continue
            found = True
            variant = str(row.get("variant", "")) + ("" if k == 0 else f" ({col})")
            key = (str(row.get("case", "")), variant.strip())
            groups.setdefault(key, []).append((c, max(float(err), ERROR_FLOOR) * 100.0, row.get("resolution")))
        skipped += not found
    if not groups:
        raise ValueError(f"no row has both a finite {' or '.join(map(repr, columns))} and a cost "
                         f"({'wall_s' if cost == 'wall_s' else 'particles and steps'}): nothing to chart")
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 5.5))
    # past the default cycle's 10 colours two lines would share one: take tab20's then
    tab20 = plt.get_cmap("tab20").colors
    colours = [tab20[k % 20] if len(groups) > 10 else None for k in range(len(groups))]
    for ((case, variant), pts), colour in zip(sorted(groups.items()), colours):
        pts.sort(key=lambda p: (p[2] is None, p[2] if p[2] is not None else 0, p[0]))
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        (line,) = ax.plot(xs, ys, marker="o", ms=4, color=colour, label=f"{case} {variant}".strip())
        for x, y, res in pts:
            if res is not None:
                ax.annotate(str(res), (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7, color=line.get_color())
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        # plain numbers at 1, 2, 5 of each decade (the minor labels would overlap); over more
        # than four decades at 1 of each only, or 1000 and 2000 run into each other
        subs = (1.0, 2.0, 5.0) if math.log10(lim[1] / lim[0]) <= 4.0 else (1.0,)
        axis.set_major_locator(LogLocator(base=10.0, subs=subs))
        axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(COSTS[cost])
    ax.set_ylabel("error [%]" if columns == ["error"] else f"{', '.join(columns)} [%]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    caption = "labels: resolution (particles across the validation's length; per radius for drops)"
    if skipped:
        caption += f"; {skipped} row(s) without an error or cost not shown"
    ax.set_title(title or "error against cost", fontsize=10)
    ax.text(0.0, -0.14, caption, transform=ax.transAxes, fontsize=7, va="top")
    return ax


def save_accuracy_cost(rows: Iterable[dict[str, Any]], path: str | os.PathLike, cost: str = "wall_s", title: str | None = None,
                       error: str | Sequence[str] = "error") -> Path:
    """Write the chart of :func:`plot_accuracy_cost` as a PNG."""
    fig, ax = plt.subplots(figsize=(9, 5.5))
    try:
        plot_accuracy_cost(rows, ax, cost=cost, title=title, error=error)
        fig.tight_layout()
        fig.savefig(path, dpi=130)
    finally:
        plt.close(fig)
    return Path(path)
