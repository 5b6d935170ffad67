"""The stability map (issue 23, item 1): which time-step safety factors and sound speeds a scene
survives, and at what accuracy.

``marangoni stability-map --out ROWS.jsonl [--png MAP.png] [--workers 2 | --scheduler ADDRESS]``
runs, as one :mod:`marangoni.sweep` on Dask, four validations at one coarse resolution, each at
its defaults and then with one change of :class:`~marangoni.validation_params.StepParams`:

* every limit's CFL factor (``cfl_limit = all``) times 0.5 and 2 (0.25 on the static drop
  only: 4 x the steps of the default for nothing a 0.5 does not show), the acoustic one alone
  times 2 (the engine's cap, 1.0), the viscous and the capillary ones alone times 2 and 4
  (:data:`KNOBS`).  The force and
  thermal limits bind in none of the map's scenes nor in the paper's cases (their steps are
  19-500 x the acoustic one there, ``Simulation.dt_limits``), so scaling them alone changes no
  step; ``cfl_limit = all`` covers them;
* every fluid's sound speed times 0.5 and 1.41 (the acoustic step scales as 1/c, the density
  variation as 1/c^2);
* and, on the static drop, the density ratios 1 and 1000 and the viscosity ratios 0.1 and 10
  (drop over outer), at the default step and at 2 x every factor, and the paper formulation
  at 1000 (:data:`PAPER_AT_1000`).

The drops run in the Scene's default formulation for an interface (Hu & Adams 2006).

Each run is classified against the run of the same physics at the default step
(:func:`classify`):

* ``failed``: the engine stopped with its named error (``InstabilityError``,
  ``TimeStepCollapseError``, ``StabilityLimitError``); a run that raised anything else is a
  ``bug``, and so would be a non-finite state, which the engine's state check forbids;
* ``noisy``: it ran, but worse than the default by more than the stated margins
  (:data:`NOISY`): its error above 2 x the default's + 1 point, its spurious capillary number
  above 2 x the default's, or its density variation above both 1 % and 1.5 x the default's;
* ``stable`` otherwise.

Every run, the default-step ones included, is also held to the absolute bounds of
:data:`ABSOLUTE` (error 10 %, density variation 3 %), so that no step is called fine against a
default that is itself unresolved.  The rows carry the step gain (the run's step count over the
default's, inverted) so the map says what a larger factor buys.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

from .sweep import Task, load_rows, run_sweep, write_csv
from .validate import PARAMETERS
from .validation_params import CFL_LIMITS

__all__ = ["MAP_CASES", "NOISY", "ABSOLUTE", "map_tasks", "classify", "plot_map", "format_map", "main"]

#: (validation, variant) of the map: a static drop, an oscillating drop, a thermocapillary
#: channel and a wetting drop.
#: The drops in the Scene's default formulation for an interface (Hu & Adams).
MAP_CASES: tuple[tuple[str, str], ...] = (
    ("static-droplet", "ratio1/hu_adams"),
    ("oscillating-droplet", "ratio1/hu_adams"),
    ("pendse-esmaeeli", "k1"),
    ("sessile-droplet", "theta60"),
)
#: (cfl_limit, cfl_scale) of the map's runs besides the default, up to the engine's caps
#: (engine_config.CFL_MAX: acoustic 1.0 = 2 x today's 0.5, the others 4 x).  The map of
#: docs/benchmarks.md was measured at the old acoustic 0.25 with ("all", 4) and ("acoustic", 4).
KNOBS = (("all", 0.5), ("all", 2.0), ("acoustic", 2.0), ("viscous", 2.0), ("viscous", 4.0), ("capillary", 2.0),
         ("capillary", 4.0))
SOUND_SCALES = (0.5, 1.41)
#: Density ratio (drop / outer) -> the static drop's variant and parameters; viscosity ratios.
#: The paper formulation at 1000 is in too: it fails at the first step, loudly (its mass-weighted
#: density rate across a 1000 x mass jump), the map's example of a method's own edge.
DENSITY_RATIOS = {1: ("ratio1/hu_adams", {}), 1000: ("ratio1000/hu_adams", {})}
PAPER_AT_1000 = ("static-droplet", "ratio1000")
VISCOSITY_RATIOS = (0.1, 10.0)
#: Margins of a noisy run over the default-step run of the same physics.
NOISY = {"error_factor": 2.0, "error_points": 0.01, "spurious_factor": 2.0, "density_variation": 0.01,
         "density_factor": 1.5}
#: Bounds for the default-step runs themselves (their error, their density variation).
ABSOLUTE = {"error": 0.1, "density_variation": 0.03}
#: Errors the engine names when a run fails (a row whose message starts otherwise is a bug).
NAMED_ERRORS = ("InstabilityError", "TimeStepCollapseError", "StabilityLimitError")
STEP_KEYS = ("cfl_limit", "cfl_scale", "sound_speed_scale")


def _task(name: str, variant: str, resolution: int, **params: Any) -> Task:
    return Task(name, variant, resolution, PARAMETERS[name]().replace(**params))


def map_tasks(resolution: int = 10, cases: Sequence[tuple[str, str]] = MAP_CASES, ratios: bool = True) -> list[Task]:
    """The map's tasks (see the module docstring), defaults first."""
    tasks = []
    for name, variant in cases:
        tasks.append(_task(name, variant, resolution))
        if name == "static-droplet":
            tasks.append(_task(name, variant, resolution, cfl_limit="all", cfl_scale=0.25))
        tasks += [_task(name, variant, resolution, cfl_limit=lim, cfl_scale=s) for lim, s in KNOBS]
        tasks += [_task(name, variant, resolution, sound_speed_scale=s) for s in SOUND_SCALES]
    if ratios:
        for ratio, (variant, extra) in DENSITY_RATIOS.items():
            for m in VISCOSITY_RATIOS:
                base = PARAMETERS["static-droplet"]().replace(**extra)
                mu_out = base.drop_fluids(ratio)[2]
                phys = dict(extra, mu_drop=round(m * mu_out, 12), mu_out=mu_out)
                for step in ({}, {"cfl_limit": "all", "cfl_scale": 2.0}):
                    tasks.append(_task("static-droplet", variant, resolution, **phys, **step))
        tasks.append(_task(*PAPER_AT_1000, resolution))
    seen: set[str] = set()
    return [t for t in tasks if not (t.key in seen or seen.add(t.key))]


def _physics_key(row: Mapping[str, Any]) -> str:
    params = {k: v for k, v in (row.get("parameters") or {}).items() if k not in STEP_KEYS}
    return json.dumps([row.get("case"), row.get("variant"), row.get("resolution"), params], sort_keys=True)


def _step_change(row: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in (row.get("parameters") or {}).items() if k in STEP_KEYS}


def _num(row: Mapping[str, Any], key: str) -> float | None:
    v = row.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def classify(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows with ``map_class`` (stable / noisy / failed / bug), ``map_reason`` and
    ``step_gain`` (default step count / this run's, for the same simulated time)."""
    refs = {_physics_key(r): r for r in rows if not _step_change(r) and r.get("status") == "ok"}
    out = []
    for r in rows:
        r = dict(r)
        ref = refs.get(_physics_key(r))
        reasons: list[str] = []
        if r.get("status") != "ok":
            msg = str(r.get("failed", ""))
            r["map_class"] = "failed" if msg.startswith(NAMED_ERRORS) else "bug"
            reasons.append(msg.splitlines()[0][:160] if msg else "no message")
        else:
            err, dv, ca = _num(r, "error"), _num(r, "density_variation"), _num(r, "spurious_ca")
            # Absolute bounds for every run, so that a step is not called fine against a bad default.
            if err is not None and err > ABSOLUTE["error"]:
                reasons.append(f"error {err:.3g} > {ABSOLUTE['error']}")
            if dv is not None and dv > ABSOLUTE["density_variation"]:
                reasons.append(f"density variation {dv:.3g} > {ABSOLUTE['density_variation']}")
            if ref is not None and ref is not r and _step_change(r):
                e0, d0, c0 = _num(ref, "error"), _num(ref, "density_variation"), _num(ref, "spurious_ca")
                if err is not None and e0 is not None and err > NOISY["error_factor"] * e0 + NOISY["error_points"]:
                    reasons.append(f"error {err:.3g} against {e0:.3g} at the default step")
                if ca is not None and c0 is not None and ca > NOISY["spurious_factor"] * c0:
                    reasons.append(f"spurious Ca {ca:.3g} against {c0:.3g}")
                if dv is not None and d0 is not None and dv > NOISY["density_variation"] and dv > NOISY["density_factor"] * d0:
                    reasons.append(f"density variation {dv:.3g} against {d0:.3g}")
                s, s0 = _num(r, "steps"), _num(ref, "steps")
                if s and s0:
                    r["step_gain"] = s0 / s
            r["map_class"] = "noisy" if reasons else "stable"
        r["map_reason"] = "; ".join(reasons)
        out.append(r)
    return out


def _label(row: Mapping[str, Any]) -> str:
    ch = _step_change(row)
    if "sound_speed_scale" in ch:
        return f"c x {ch['sound_speed_scale']:g}"
    if "cfl_scale" in ch:
        return f"{ch.get('cfl_limit', 'all')} x {ch['cfl_scale']:g}"
    return "default"


def format_map(rows: Sequence[Mapping[str, Any]]) -> str:
    """A fixed-width table of the classified rows."""
    head = ("case", "variant", "physics", "step change", "class", "steps", "gain", "error", "dens.var", "reason")
    lines = [head]
    for r in rows:
        phys = {k: v for k, v in (r.get("parameters") or {}).items() if k not in STEP_KEYS}
        err, dv, gain = _num(r, "error"), _num(r, "density_variation"), _num(r, "step_gain")
        lines.append((str(r.get("case")), str(r.get("variant")), ",".join(f"{k}={v:g}" for k, v in phys.items()) or "-",
                      _label(r), r["map_class"], str(r.get("steps") or "-"), "-" if gain is None else f"{gain:.2f}",
                      "-" if err is None else f"{err:.4f}", "-" if dv is None else f"{dv:.4f}", r.get("map_reason", "")))
    widths = [max(len(row[k]) for row in lines) for k in range(len(head) - 1)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row[:-1], widths)) + "  " + row[-1] for row in lines)


COLOURS = {"stable": "#4daf4a", "noisy": "#ffbf00", "failed": "#e41a1c", "bug": "#000000"}


def plot_map(rows: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """One panel per case: a row per knob (every limit, each limit, the sound speed), a column
    per scale, coloured by class and labelled with the error and the step gain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    cases = [(c, v) for c, v in MAP_CASES if any(r.get("case") == c and r.get("variant") == v for r in rows)]
    knobs = [*CFL_LIMITS, "sound speed"]
    scales = sorted({0.25, 0.5, 0.71, 1.0, 1.41, 2.0, 4.0})
    ratio_rows = [r for r in rows if r.get("case") == "static-droplet" and (
        {k for k in (r.get("parameters") or {}) if k not in STEP_KEYS} or r.get("variant") == PAPER_AT_1000[1])]
    panels = len(cases) + (1 if ratio_rows else 0)
    fig, axes = plt.subplots(1, max(panels, 1), figsize=(4.2 * max(panels, 1), 4.2), squeeze=False)
    for ax, (case, variant) in zip(axes[0], cases):
        mine = [r for r in rows if r.get("case") == case and r.get("variant") == variant
                and not {k for k in (r.get("parameters") or {}) if k not in STEP_KEYS}]
        for r in mine:
            ch = _step_change(r)
            if "sound_speed_scale" in ch:
                y, x = knobs.index("sound speed"), ch["sound_speed_scale"]
            else:
                y, x = knobs.index(ch.get("cfl_limit", "all")), ch.get("cfl_scale", 1.0)
            targets = [(y, x)] if ch else [(k, 1.0) for k in range(len(knobs))]
            for yy, xx in targets:
                col = scales.index(min(scales, key=lambda s: abs(s - xx)))
                ax.add_patch(plt.Rectangle((col - 0.45, yy - 0.45), 0.9, 0.9, color=COLOURS[r["map_class"]]))
                err, gain = _num(r, "error"), _num(r, "step_gain")
                text = ("-" if err is None else f"{100 * err:.1f}%") + ("" if gain is None else f"\n{gain:.2g}x")
                ax.text(col, yy, text, ha="center", va="center", fontsize=6)
        ax.set_xlim(-0.5, len(scales) - 0.5)
        ax.set_ylim(len(knobs) - 0.5, -0.5)
        ax.set_xticks(range(len(scales)), [f"{s:g}" for s in scales])
        ax.set_yticks(range(len(knobs)), knobs)
        ax.set_xlabel("scale of the default factor")
        ax.set_title(f"{case} {variant}", fontsize=9)
    if ratio_rows:
        ax = axes[0][len(cases)]
        labels: list[str] = []
        for r in ratio_rows:
            phys = {k: v for k, v in (r.get("parameters") or {}).items() if k not in STEP_KEYS}
            rho = 1000 if str(r.get("variant")).startswith("ratio1000") else 1
            form = "paper" if r.get("variant") == PAPER_AT_1000[1] else "hu_adams"
            mu = phys.get("mu_drop", 0.0) / phys["mu_out"] if "mu_out" in phys else None
            label = f"rho {rho}" + ("" if mu is None else f", mu {mu:g}") + ("" if form == "hu_adams" else f" ({form})")
            if label not in labels:
                labels.append(label)
            scale = _step_change(r).get("cfl_scale", 1.0)
            if scale not in (1.0, 2.0, 4.0):
                continue
            col = [1.0, 2.0, 4.0].index(scale)
            y = labels.index(label)
            ax.add_patch(plt.Rectangle((col - 0.45, y - 0.45), 0.9, 0.9, color=COLOURS[r["map_class"]]))
            err = _num(r, "error")
            ax.text(col, y, "-" if err is None else f"{100 * err:.1f}%", ha="center", va="center", fontsize=6)
        ax.set_xlim(-0.5, 2.5)
        ax.set_ylim(len(labels) - 0.5, -0.5)
        ax.set_xticks(range(3), ["1", "2", "4"])
        ax.set_yticks(range(len(labels)), labels, fontsize=7)
        ax.set_xlabel("scale of every factor")
        ax.set_title("static drop: density / viscosity ratio", fontsize=9)
    fig.legend(handles=[Patch(color=c, label=k) for k, c in COLOURS.items()], loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("stability map: class, error and step gain against the default step", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="marangoni stability-map", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="rows file (JSON Lines; a rerun skips the rows already in it)")
    p.add_argument("--png", default=None, help="map figure (default: next to --out)")
    p.add_argument("--csv", default=None, help="also write the classified rows as CSV")
    p.add_argument("--resolution", type=int, default=10, help="particles across the scene's length (default 10)")
    p.add_argument("--cases", nargs="+", default=None, help="validations of the map (default: all four)")
    p.add_argument("--no-ratios", action="store_true", help="leave out the static drop's density/viscosity-ratio grid")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    p.add_argument("--only-classify", action="store_true", help="classify and plot the rows already in --out")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    cases = MAP_CASES if args.cases is None else tuple(c for c in MAP_CASES if c[0] in args.cases)
    if args.cases and len(cases) != len(args.cases):
        known = ", ".join(c for c, _ in MAP_CASES)
        print(f"marangoni stability-map: --cases {' '.join(args.cases)}: known cases are {known}", file=sys.stderr)
        return 2
    tasks = map_tasks(args.resolution, cases, ratios=not args.no_ratios)
    rows = load_rows(args.out) if args.only_classify else run_sweep(tasks, args.out, scheduler=args.scheduler, n_workers=args.workers)
    keys = {t.key for t in tasks}
    classified = classify([r for r in rows if r.get("task") in keys])
    print(format_map(classified))
    if args.csv:
        write_csv(classified, args.csv)
    png = plot_map(classified, args.png or Path(args.out).with_suffix(".png"))
    print(f"map: {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
