"""Command line: ``marangoni run | cases | plot | validate | bench | sweep | stability-map``.

Exit status: 0 success, 1 the run failed (instability), 2 bad input or unavailable tool.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import Sequence

__all__ = ["main"]


def _cmd_cases(args: argparse.Namespace) -> int:
    from .cases import list_cases

    cases = list_cases()
    if not cases:
        print("no built-in cases")
        return 0
    width = max(len(name) for name, _ in cases)
    for name, desc in cases:
        print(f"{name:<{width}}  {desc}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .post.paper import plot_run as plot_outputs
    from .casefile import load_case
    from .errors import InstabilityError, StabilityLimitError

    try:
        scene, opts = load_case(args.case, variant=args.variant, resolution=args.resolution)
    except (ValueError, OSError) as exc:  # OSError: a directory or an unreadable file given as the case
        print(f"marangoni run: {exc}", file=sys.stderr)
        return 2
    t_end = args.t_end if args.t_end is not None else opts.get("t_end")
    if t_end is None:
        print("marangoni run: no t_end: give [simulation] t_end in the case file or --t-end", file=sys.stderr)
        return 2
    every = args.every if args.every is not None else opts.get("output_every")
    max_wall_s = args.max_wall_s if args.max_wall_s is not None else opts.get("max_wall_s")
    if args.threads is not None:
        scene.threads = args.threads
    name = Path(str(args.case)).stem if Path(str(args.case)).suffix else str(args.case)
    if args.variant:
        name = f"{name}-{args.variant}"
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    h5 = out_dir / f"{name}.h5"
    if scene.case_text and not args.restart:  # a continued run keeps the case it was made with
        (out_dir / f"{name}.toml").write_text(scene.case_text)
    try:
        sim = scene.build()
        sim.run_options.update(opts)
        if opts.get("track"):
            sim.track_droplets(opts["track"], wall=opts.get("track_wall"))
        if args.restart:
            t0 = sim.resume(h5)
            print(f"marangoni: {name}: continuing {h5} from t = {t0:.6g} s (step {sim.step_count})", file=sys.stderr)
        print(f"marangoni: {name}: {sim.n_particles} particles, {sim.threads} threads -> {h5}", file=sys.stderr)
        sim.run(t_end, every=every, output=h5, progress=not args.quiet, max_wall_s=max_wall_s)
    except InstabilityError as exc:
        print(f"marangoni run: the run failed: {exc}", file=sys.stderr)
        for note in getattr(exc, "__notes__", []):
            print(f"  {note}", file=sys.stderr)
        _plot_quietly(plot_outputs, h5)
        return 1
    except (StabilityLimitError, ValueError, OSError) as exc:  # OSError: the output cannot be written
        print(f"marangoni run: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:
        print(f"marangoni run: {exc}", file=sys.stderr)
        return 2
    for path in _plot_quietly(plot_outputs, h5):
        print(f"wrote {path}", file=sys.stderr)
    print(f"wrote {h5} and {h5.with_suffix('.xdmf')}", file=sys.stderr)
    return 0


def _plot_quietly(plot_outputs, h5: Path) -> list[Path]:
    try:
        return plot_outputs(h5)
    except Exception as exc:  # a plotting problem must not hide the run's result
        print(f"marangoni: could not plot {h5}: {exc}", file=sys.stderr)
        return []


def _cmd_plot(args: argparse.Namespace) -> int:
    from .post.paper import plot_run as plot_outputs

    paths = [Path(p) for p in args.path]
    try:
        if all(p.suffix in (".json", ".jsonl") for p in paths):
            from .post.accuracy import load_rows, save_accuracy_cost

            target = Path(args.out) if args.out is not None else paths[0].parent
            target.mkdir(parents=True, exist_ok=True)
            written = [save_accuracy_cost(load_rows(paths), target / f"{paths[0].stem}_accuracy.png", cost=args.cost,
                                          error=args.error, title=args.title)]
        elif len(paths) != 1:
            raise ValueError(f"{len(paths)} paths given: plot takes one run (a directory or .h5 file), "
                             "or one or more validation .json files")
        else:
            written = plot_outputs(paths[0], field=args.field, out_dir=args.out)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"marangoni plot: {exc}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    return 0


def _delegate(module: str, argv: Sequence[str]) -> int:
    """Hand the remaining arguments to ``marangoni.<module>.main(argv)``."""
    try:
        mod = importlib.import_module(f"marangoni.{module}")
    except ModuleNotFoundError as exc:
        if exc.name in (f"marangoni.{module}",):
            print(f"marangoni {module}: not available in this installation", file=sys.stderr)
            return 2
        raise
    return int(mod.main(list(argv)) or 0)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="marangoni", description="Multiphase SPH solver for thermocapillary flows.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"marangoni {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="run a case file (or a built-in case by name)")
    p.add_argument("case", help="CASE.toml, or the name of a built-in case")
    p.add_argument("--out", required=True, help="output directory (gets CASE.h5, CASE.xdmf, CASE.png)")
    p.add_argument("--t-end", type=float, help="override [simulation] t_end [s]")
    p.add_argument("--every", type=float, help="override [simulation] output_every [s]")
    p.add_argument("--threads", type=int, help="worker threads (0 = all cores)")
    p.add_argument("--max-wall-s", type=float, help="stop after this much wall time [s]")
    p.add_argument("--restart", action="store_true",
                   help="continue OUT/CASE.h5 from its last good snapshot (same case; e.g. after --max-wall-s or a crash)")
    p.add_argument("--variant", help="a [variant.NAME] of the case (e.g. no-marangoni); output CASE-NAME.h5")
    p.add_argument("--resolution", type=float,
                   help="particles per drop radius: dx = [simulation] length_scale / RESOLUTION")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("cases", help="list the built-in cases")
    p.set_defaults(func=_cmd_cases)

    p = sub.add_parser("plot", help="PNG of the last frame and of the diagnostics, or of validation errors against cost")
    p.add_argument("path", nargs="+",
                   help="a run directory or .h5 file; or one or more `marangoni validate --json` files "
                        "or `marangoni sweep` .jsonl files (chart of error against cost, FIRST_accuracy.png)")
    p.add_argument("--cost", choices=("wall_s", "particle_steps"), default="wall_s",
                   help="cost axis of the validation chart (default: wall_s)")
    p.add_argument("--error", nargs="+", default=["error"],
                   help="error column(s) of the validation chart, a line per column a row has "
                        "(default: error; e.g. --error error error_u adds pendse-esmaeeli's |u| error)")
    p.add_argument("--title", default=None, help="title of the validation chart (default: error against cost)")
    p.add_argument("--field", default=None, help="colour by this field (default: phase for two or more fluids, else speed)")
    p.add_argument("--out", help="directory for the PNGs (default: next to the run file)")
    p.set_defaults(func=_cmd_plot)

    sub.add_parser("validate", help="run validation cases: validate [NAME] [--json] [--resolutions ...]", add_help=False)
    sub.add_parser("bench", help="benchmarks: bench [--json]", add_help=False)
    sub.add_parser("sweep", help="a grid of validations on Dask: sweep NAME ... --out ROWS.jsonl [--set KEY=V1|V2 ...]",
                   add_help=False)
    sub.add_parser("stability-map", help="time-step factors and sound speeds against stability and accuracy: "
                                         "stability-map --out ROWS.jsonl", add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in ("validate", "bench", "sweep"):
        return _delegate(argv[0], argv[1:])
    if argv and argv[0] == "stability-map":
        return _delegate("stability_map", argv[1:])
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
