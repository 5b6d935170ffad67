"""``marangoni bench``: whole-step throughput of the engine, per case and thread count.

Each case is a scene builder registered in :data:`CASES`; for every requested thread count
the bench builds a fresh simulation (the thread count is fixed at construction), warms it
up, times ``steps`` steps in one native call (GIL released, loop in Rust) and reports

- ``particle_steps_per_s`` = particles x steps / wall time (GPUSPH's MIPPS x 1e6),
- ``speedup`` against the 1-thread row of the same case (``None`` without one),
- ``ms_per_step`` and its split over the engine's stages (``sim.timings()``),
- ``neighbor_pairs``: directed real pairs (r < 2h) of the last neighbour build,
- ``machine``: core count, load average and CPU model, because on a shared box the load
  decides whether a second thread can help at all.

Add a case (two-phase, thermocapillary, ...) by writing ``def build(particles, threads)``
returning a :class:`marangoni.Simulation` and decorating it with ``@case("name")``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .scene import Box, Disk, Fluid, Scene
from .simulation import Simulation

#: name -> builder(particles, threads) -> Simulation
CASES: dict[str, Callable[[int, int], Simulation]] = {}

#: Minimum timed wall time per run when --steps is not given [s].
MIN_WALL_S = 2.0
STAGES = ("neighbors", "rates", "interface", "energy", "integrate")


def case(name: str) -> Callable[[Callable[[int, int], Simulation]], Callable[[int, int], Simulation]]:
    """Register a benchmark case builder under ``name``."""

    def register(builder: Callable[[int, int], Simulation]) -> Callable[[int, int], Simulation]:
        CASES[name] = builder
        return builder

    return register


@case("single-phase")
def single_phase(particles: int, threads: int) -> Simulation:
    """Water in a doubly periodic square box (no walls), square lattice, h = 1.3 dx, cubic
    spline, with a random velocity perturbation of 1 % of the sound speed so the pair loops
    and the time-step limits see a realistic, non-trivial state. Same setup as the
    criterion bench ``full_step`` in ``benches/sph.rs``."""
    side = max(2, round(math.sqrt(particles)))
    dx = 1.0e-3
    length = side * dx
    c0 = 1.0
    rng = np.random.default_rng(12345)  # fixed seed: identical state for every thread count

    def perturbation(x: np.ndarray) -> np.ndarray:
        return rng.uniform(-0.01 * c0, 0.01 * c0, size=x.shape)

    scene = Scene(
        dim=2,
        dx=dx,
        domain_min=(0.0, 0.0),
        domain_max=(length, length),
        periodic=(True, True),
        h_factor=1.3,
        kernel="cubic_spline",
        threads=threads,
    )
    water = scene.add_fluid(Fluid("water", density=1000.0, viscosity=1.0e-3, sound_speed=c0))
    scene.add_region(water, Box((0.0, 0.0), (length, length)), velocity=perturbation)
    return scene.build()


def _drop_box(particles: int, threads: int, thermal: bool, walls: bool = False, wetting: bool = False,
              formulation: str | None = None, smoothing: str = "fixed", shifting: bool = False,
              transport: bool = False) -> Simulation:
    """A drop of radius L/4 in a doubly periodic box (Hu & Adams formulation, CSF; with
    ``thermal`` also the energy equation, sigma(T) and the Marangoni stress in a linear
    temperature field): the step of issues 3 and 4 at ``particles`` particles.

    The other switches only add the model a scene may not need (issue 23, item 3): no-slip
    walls on the bottom and top (``wetting``: with a 90 degree contact angle), the paper's
    formulation with fixed h or grad-h, particle shifting, the transport velocity."""
    side = max(12, round(math.sqrt(particles)))
    dx = 1.0 / side
    scene = Scene(dim=2, dx=dx, domain_min=(0.0, 0.0), domain_max=(1.0, 1.0), periodic=(True, not walls),
                  threads=threads, length_scale=0.25, formulation=formulation, smoothing=smoothing,
                  particle_shifting={"density_gradient": 0.1} if shifting else None,
                  transport_velocity=0.1 if transport else 0.0)  # 0: off, as before the Marangoni-drop default
    if walls:
        for wall_side in ("bottom", "top"):
            scene.add_wall(wall_side, contact_angle=90.0 if wetting else None)
    extra = {"conductivity": 1.0, "heat_capacity": 1.0} if thermal else {}
    scene.add_fluid(Fluid("outer", density=1.0, viscosity=0.1, **extra))
    scene.add_fluid(Fluid("drop", density=1.0, viscosity=0.1, **extra))
    temp = (lambda x: 300.0 + 10.0 * x[:, 1]) if thermal else None
    scene.add_region("outer", Box((0.0, 0.0), (1.0, 1.0)), temperature=temp)
    scene.add_region("drop", Disk((0.5, 0.5), 0.25), temperature=temp)
    if thermal:
        scene.add_interface(("outer", "drop"), 1.0, dtension_dT=-0.01, T_ref=305.0)
    else:
        scene.add_interface(("outer", "drop"), 1.0)
    with warnings.catch_warnings():  # non-dimensional property values trip the SI plausibility check
        warnings.simplefilter("ignore", UserWarning)
        return scene.build()


@case("two-phase")
def two_phase(particles: int, threads: int) -> Simulation:
    """Static drop with CSF surface tension (colour, normal, curvature passes), issue 3."""
    return _drop_box(particles, threads, thermal=False)


@case("thermocapillary")
def thermocapillary(particles: int, threads: int) -> Simulation:
    """Drop in a linear temperature field: CSF + grad T + Marangoni + conduction, issue 4."""
    return _drop_box(particles, threads, thermal=True)


#: The cases of ``--case all`` (the variants below only serve the pass table).
MAIN_CASES = ("single-phase", "two-phase", "thermocapillary")


@case("two-phase-walls")
def two_phase_walls(particles: int, threads: int) -> Simulation:
    """The two-phase drop between no-slip bottom and top walls."""
    return _drop_box(particles, threads, thermal=False, walls=True)


@case("thermocapillary-walls")
def thermocapillary_walls(particles: int, threads: int) -> Simulation:
    """The thermocapillary drop between adiabatic no-slip walls (wall temperatures extrapolated)."""
    return _drop_box(particles, threads, thermal=True, walls=True)


@case("thermocapillary-wetting")
def thermocapillary_wetting(particles: int, threads: int) -> Simulation:
    """The same walls with a 90 degree contact angle (contact-angle normals every step)."""
    return _drop_box(particles, threads, thermal=True, walls=True, wetting=True)


@case("two-phase-paper")
def two_phase_paper(particles: int, threads: int) -> Simulation:
    """The two-phase drop in the paper's formulation (continuity density), fixed h."""
    return _drop_box(particles, threads, thermal=False, formulation="paper")


@case("two-phase-grad-h")
def two_phase_grad_h(particles: int, threads: int) -> Simulation:
    """The same with variable h and the grad-h factors (paper eqs 5-8)."""
    return _drop_box(particles, threads, thermal=False, formulation="paper", smoothing="grad_h")


@case("two-phase-shifting")
def two_phase_shifting(particles: int, threads: int) -> Simulation:
    """The two-phase drop with particle shifting (density-gradient coefficient 0.1)."""
    return _drop_box(particles, threads, thermal=False, shifting=True)


@case("thermocapillary-transport")
def thermocapillary_transport(particles: int, threads: int) -> Simulation:
    """The thermocapillary drop with the transport velocity (beta = 0.1)."""
    return _drop_box(particles, threads, thermal=True, transport=True)


def _channel(particles: int, threads: int, buffers: bool) -> Simulation:
    """Water between no-slip walls moving at 1 % of the sound speed along x: periodic in x,
    or fed by an inlet on the left and drained by an outlet on the right (``buffers``)."""
    side = max(12, round(math.sqrt(particles)))
    dx = 1.0e-3
    length = side * dx
    u = 0.01
    scene = Scene(dim=2, dx=dx, domain_min=(0.0, 0.0), domain_max=(length, length), periodic=(not buffers, False),
                  threads=threads)
    water = scene.add_fluid(Fluid("water", density=1000.0, viscosity=1.0e-3, sound_speed=1.0))
    scene.add_region(water, Box((0.0, 0.0), (length, length)), velocity=lambda x: np.tile([u, 0.0], (len(x), 1)))
    scene.add_wall("bottom")
    scene.add_wall("top")
    if buffers:
        scene.add_inlet("left", fluid=water, velocity=u)
        scene.add_outlet("right")
    return scene.build()


@case("channel")
def channel(particles: int, threads: int) -> Simulation:
    """Single-phase water between walls, periodic along the channel."""
    return _channel(particles, threads, buffers=False)


@case("channel-buffers")
def channel_buffers(particles: int, threads: int) -> Simulation:
    """The same channel with an inlet and an outlet buffer (inflow/outflow passes)."""
    return _channel(particles, threads, buffers=True)


#: (scene, reference): the reference runs the model the scene leaves out; the pass table
#: reports what the reference spends in the passes the scene skips (issue 23, item 3).
SKIP_PAIRS = (
    ("two-phase", "two-phase-walls"),
    ("two-phase", "thermocapillary"),
    ("thermocapillary", "thermocapillary-walls"),
    ("thermocapillary-walls", "thermocapillary-wetting"),
    ("two-phase", "two-phase-shifting"),
    ("thermocapillary", "thermocapillary-transport"),
    ("two-phase-paper", "two-phase-grad-h"),
    ("channel", "channel-buffers"),
)
#: The scenes of ``--case variants``: every scene of SKIP_PAIRS once.
VARIANTS = tuple(dict.fromkeys(name for pair in SKIP_PAIRS for name in pair))


# --------------------------------------------------------------------------------------
# Machine state
# --------------------------------------------------------------------------------------


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine_state() -> dict[str, Any]:
    """Cores, current load average and CPU model (read at the start of each run)."""
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except (OSError, AttributeError):
        load = None
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {"nproc": os.cpu_count(), "usable_cpus": usable, "loadavg": load, "cpu_model": _cpu_model()}


def _system_busy_s() -> float | None:
    """CPU-seconds all processes have been busy since boot (/proc/stat), or None."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _own_cpu_s() -> float:
    return time.process_time()  # user + system time of all threads of this process


# --------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------


def _timings(core: Any) -> dict[str, float]:
    """The stage keys, and the per-pass ``pass.<name>`` seconds and ``calls.<name>`` counts."""
    t = core.timings()
    out = {k: float(v) for k, v in t.items() if k.startswith(("pass.", "calls."))}
    out.update({k: float(t.get(k, 0.0)) for k in (*STAGES, "steps")})
    return out


def _pass_names(t: dict[str, float]) -> list[str]:
    return [k[len("pass."):] for k in t if k.startswith("pass.")]


def _neighbor_pairs(core: Any) -> int | None:
    v = getattr(core, "neighbor_pairs", None)
    if callable(v):
        v = v()
    return None if v is None else int(v)


def run_one(name: str, particles: int, threads: int, steps: int | None, warmup: int) -> dict[str, Any]:
    """Build case ``name`` at ``threads`` threads, warm up, time, and return one row."""
    sim = CASES[name](particles, threads)
    core = sim.core
    n = int(core.n_particles)
    machine = machine_state()
    # Warm-up: first rates, first re-sort, page faults, rayon workers spun up. The first step
    # also computes the initial rates, so only the later ones estimate the cost of a step.
    core.step(1)
    t0 = time.perf_counter()
    core.step(max(1, warmup - 1))
    per_step = (time.perf_counter() - t0) / max(1, warmup - 1)
    before = _timings(core)
    busy0, own0 = _system_busy_s(), _own_cpu_s()
    t0 = time.perf_counter()
    if steps is not None:
        core.step(steps)
        wall = time.perf_counter() - t0
    else:
        # Step in chunks until MIN_WALL_S has passed: the estimate is rough on a busy machine.
        steps, wall = 0, 0.0
        while wall < MIN_WALL_S:
            chunk = max(1, math.ceil(1.1 * (MIN_WALL_S - wall) / max(per_step, 1e-6)))
            core.step(chunk)
            steps += chunk
            wall = time.perf_counter() - t0
            per_step = wall / steps
    after = _timings(core)
    own = (_own_cpu_s() - own0) / wall
    busy1 = _system_busy_s()
    # Cores kept busy by everything else during the timed window: on a 2-core box anything
    # near 1 means the second thread had no core of its own.
    machine["other_cpu_load"] = None if busy0 is None or busy1 is None else round(max(0.0, (busy1 - busy0) / wall - own), 2)
    machine["own_cpu_load"] = round(own, 2)
    stages = {k: 1e3 * (after[k] - before[k]) / steps for k in STAGES}
    ms = 1e3 * wall / steps
    stages["other"] = max(0.0, ms - sum(stages.values()))
    pairs = _neighbor_pairs(core)
    names = _pass_names(after)
    calls = {k: int(after[f"calls.{k}"] - before[f"calls.{k}"]) for k in names}
    return {
        "case": name,
        "threads": int(core.threads),
        "particles": n,
        "steps": steps,
        "wall_s": round(wall, 4),
        "ms_per_step": round(ms, 3),
        "particle_steps_per_s": round(n * steps / wall, 1),
        "speedup": None,
        "stages_ms_per_step": {k: round(v, 3) for k, v in stages.items()},
        "passes_ms_per_step": {k: round(1e3 * (after[f"pass.{k}"] - before[f"pass.{k}"]) / steps, 4) for k in names},
        "pass_calls": calls,
        # Passes never entered in the timed window: the scene does not need them.
        "skipped": [k for k in names if calls[k] == 0],
        "neighbor_pairs": pairs,
        "pairs_per_particle": None if pairs is None else round(pairs / n, 2),
        "machine": machine,
    }


def run(cases: Sequence[str], particles: int, threads: Sequence[int], steps: int | None, warmup: int, log: Callable[[str], None] | None = None, repeat: int = 1) -> list[dict[str, Any]]:
    """All rows: every case at every thread count, with speed-ups against 1 thread.

    With ``repeat`` > 1 each configuration runs that many times, interleaved over the thread
    counts, and the fastest run is kept (on a shared machine the others measure the
    neighbours); ``ms_per_step_runs`` lists them all."""
    rows: list[dict[str, Any]] = []
    for name in cases:
        runs: dict[int, list[dict[str, Any]]] = {t: [] for t in threads}
        for k in range(repeat):
            for t in threads:
                if log:
                    log(f"bench: {name}, {particles} particles, {t} thread(s), run {k + 1}/{repeat} ...")
                runs[t].append(run_one(name, particles, t, steps, warmup))
        case_rows = []
        for t in threads:
            best = min(runs[t], key=lambda r: r["ms_per_step"])
            best["repeats"] = repeat
            best["ms_per_step_runs"] = [r["ms_per_step"] for r in runs[t]]
            case_rows.append(best)
        base = next((r for r in case_rows if r["threads"] == 1), None)
        for r in case_rows:
            if base is not None:
                r["speedup"] = round(r["particle_steps_per_s"] / base["particle_steps_per_s"], 3)
        rows.extend(case_rows)
    return rows


def format_yardstick(rows: Sequence[dict[str, Any]]) -> str:
    """One line per row: its ratio to the yardstick's f64 2-thread figure of the same window."""
    if not rows:
        return ""
    b, a = rows[0]["yardstick_mps"]
    fig = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
    head = f"yardstick f64 thr=2: {fig(b)} M p-steps/s before, {fig(a)} after"
    lines = [head] + [f"  {r['case']:<16} thr={r['threads']}: "
                      + ("-" if r["yardstick_ratio"] is None else f"{r['yardstick_ratio']:.2f}x the yardstick") for r in rows]
    return "\n".join(lines)


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """A fixed-width table of the rows, then the machine state."""
    head = ("case", "thr", "particles", "steps", "wall s", "ms/step", "M p-steps/s", "speedup", "nbrs ms", "rates ms", "intf ms", "energy ms", "integ ms", "other ms", "pairs/p", "others' load")
    lines = [head]
    for r in rows:
        s = r["stages_ms_per_step"]
        lines.append(
            (
                r["case"],
                str(r["threads"]),
                str(r["particles"]),
                str(r["steps"]),
                f"{r['wall_s']:.2f}",
                f"{r['ms_per_step']:.2f}",
                f"{r['particle_steps_per_s'] / 1e6:.3f}",
                "-" if r["speedup"] is None else f"{r['speedup']:.2f}x",
                f"{s['neighbors']:.2f}",
                f"{s['rates']:.2f}",
                f"{s['interface']:.2f}",
                f"{s['energy']:.2f}",
                f"{s['integrate']:.2f}",
                f"{s['other']:.2f}",
                "-" if r["pairs_per_particle"] is None else f"{r['pairs_per_particle']:.1f}",
                "-" if r["machine"].get("other_cpu_load") is None else f"{r['machine']['other_cpu_load']:.2f}",
            )
        )
    widths = [max(len(row[k]) for row in lines) for k in range(len(head))]
    out = ["  ".join(c.rjust(w) if k else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths))) for row in lines]
    if rows:
        m = rows[0]["machine"]
        out.append("")
        out.append(
            f"machine: {m['cpu_model']}, {m['nproc']} CPUs ({m['usable_cpus']} usable); "
            f"load average (1/5/15 min) {m['loadavg']} at the first run, {rows[-1]['machine']['loadavg']} at the last"
        )
        out.append(
            "pairs/p = directed real pairs (r < 2h) per particle; speedup = vs 1 thread, same case; "
            "others' load = cores busy with other processes during the timed window"
        )
    return "\n".join(out)


def _label(r: dict[str, Any]) -> str:
    return f"{r['case']}/{r['threads']}t"


def format_passes(rows: Sequence[dict[str, Any]]) -> str:
    """ms/step per pass and scene ("-": 0 calls, the scene skipped the pass), then for every
    (scene, reference) of :data:`SKIP_PAIRS` present at the same thread count what the
    reference spends in the passes the scene skips."""
    if not rows:
        return ""
    names = list(rows[0]["passes_ms_per_step"])
    head = ("pass", *(_label(r) for r in rows))
    lines = [head]
    for k in names:
        lines.append((k, *("-" if r["pass_calls"][k] == 0 else f"{r['passes_ms_per_step'][k]:.3f}" for r in rows)))
    lines.append(("whole step", *(f"{r['ms_per_step']:.3f}" for r in rows)))
    lines.append(("particles", *(str(r["particles"]) for r in rows)))
    widths = [max(len(row[k]) for row in lines) for k in range(len(head))]
    out = ["  ".join(c.rjust(w) if k else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths))) for row in lines]
    out.append('ms per step; "-" = 0 calls in the timed window (the scene skips the pass)')
    pairs = []
    for r in rows:
        for scene, ref in SKIP_PAIRS:
            b = next((x for x in rows if x["case"] == ref and x["threads"] == r["threads"]), None)
            if r["case"] == scene and b is not None:
                pairs.append(skip_saving(r, b))
    if pairs:
        head2 = ("scene", "reference", "skipped (reference runs them)", "saved ms/step", "scene ms/step", "ref ms/step", "ref - scene", "us/p-step scene", "us/p-step ref")
        lines = [head2]
        for p in pairs:
            lines.append((p["scene"], p["reference"], ",".join(p["skipped"]) or "(none)", f"{p['saved_ms_per_step']:.3f}",
                          f"{p['scene_ms_per_step']:.3f}", f"{p['reference_ms_per_step']:.3f}",
                          f"{p['reference_ms_per_step'] - p['scene_ms_per_step']:.3f}",
                          f"{p['scene_us_per_particle_step']:.3f}", f"{p['reference_us_per_particle_step']:.3f}"))
        widths = [max(len(row[k]) for row in lines) for k in range(len(head2))]
        out.append("")
        out.extend("  ".join(c.rjust(w) if k > 2 else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths))) for row in lines)
        out.append("saved = the reference's ms/step in the passes the scene skips; us/p-step = wall us per particle-step "
                   "(the scenes' particle counts differ by the wall and buffer particles); ref - scene also holds the model's "
                   "cost inside shared passes (energy sums in momentum, grad T in colour_gradient, grad-h in density)")
    return "\n".join(out)


def skip_saving(scene: dict[str, Any], ref: dict[str, Any]) -> dict[str, Any]:
    """The passes ``scene`` skips and ``ref`` runs, and the reference's ms/step in them."""
    skipped = [k for k in scene["skipped"] if ref["pass_calls"].get(k, 0) > 0]
    return {
        "scene": _label(scene),
        "reference": _label(ref),
        "skipped": skipped,
        "saved_ms_per_step": round(sum(ref["passes_ms_per_step"][k] for k in skipped), 4),
        "scene_ms_per_step": scene["ms_per_step"],
        "reference_ms_per_step": ref["ms_per_step"],
        "scene_us_per_particle_step": round(1e6 / scene["particle_steps_per_s"], 4),
        "reference_us_per_particle_step": round(1e6 / ref["particle_steps_per_s"], 4),
    }


def _thread_list(text: str) -> list[int]:
    try:
        out = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--threads {text!r}: must be a comma-separated list of integers >= 1, e.g. 1,2") from None
    if not out or any(t < 1 for t in out):
        raise argparse.ArgumentTypeError(f"--threads {text!r}: must be a comma-separated list of integers >= 1, e.g. 1,2")
    return out


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1")
    return v


def add_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The bench options, for a standalone parser or a CLI sub-command."""
    p.add_argument("--json", action="store_true", help="print a JSON list of rows instead of a table")
    p.add_argument("--particles", type=_positive_int, default=40000, help="particles per case (default 40000)")
    p.add_argument("--steps", type=_positive_int, default=None, help=f"timed steps per run (default: enough for >= {MIN_WALL_S:g} s)")
    p.add_argument("--threads", type=_thread_list, default=[1, 2], help="comma-separated thread counts (default 1,2)")
    p.add_argument("--repeat", type=_positive_int, default=1, help="runs per configuration; the fastest is reported (default 1)")
    p.add_argument("--warmup", type=int, default=3, help="untimed steps before timing (default 3)")
    p.add_argument("--case", default="single-phase",
                   help=f"comma-separated cases, 'all' ({', '.join(MAIN_CASES)}) or 'variants' (the pass-skipping scenes; known: {', '.join(CASES)})")
    p.add_argument("--passes", action="store_true",
                   help="print ms/step per engine pass and the passes each scene skips (with --case variants: the measured savings)")
    p.add_argument("--yardstick", default=None,
                   help="path of the built yardstick (../shared/yardstick), or 'auto' for $TMPDIR/yardstick/release/yardstick "
                        "(its README's build place): run it before and after, in the same window, and print each row's ratio to it")
    return p


def parser() -> argparse.ArgumentParser:
    return add_arguments(argparse.ArgumentParser(prog="marangoni bench", description="Time whole SPH steps per case and thread count."))


# --------------------------------------------------------------------------------------
# The yardstick (issue 23, item 2): a plain-Rust naive step, the same-window reference
# --------------------------------------------------------------------------------------

#: The yardstick's line to compare with (its README): f64 on 2 threads.
YARDSTICK_LINE = re.compile(r"f64 thr=2 .*?\|\s*([0-9.]+) Mparticle-steps/s")


def yardstick_path(given: str | None) -> Path | None:
    """The yardstick binary: None without ``--yardstick``, its README's build place for ``auto``."""
    if not given:
        return None
    if given == "auto":
        return Path(os.environ.get("TMPDIR", "/tmp")) / "yardstick" / "release" / "yardstick"
    return Path(given)


def parse_yardstick(text: str) -> float | None:
    """M particle-steps/s of the yardstick's ``f64 thr=2`` line (None if it is not there)."""
    m = YARDSTICK_LINE.search(text)
    return float(m.group(1)) if m else None


def run_yardstick(path: Path, steps: int = 20) -> float | None:
    out = subprocess.run([str(path), str(steps)], capture_output=True, text=True, timeout=600)
    return parse_yardstick(out.stdout + out.stderr)


def with_yardstick(rows: list[dict[str, Any]], before: float | None, after: float | None) -> list[dict[str, Any]]:
    """Each row's ``yardstick_ratio`` (its particle-steps/s over the yardstick's, the mean of
    the runs before and after it) and the two yardstick figures."""
    runs = [y for y in (before, after) if y]
    ref = sum(runs) / len(runs) if runs else None
    for r in rows:
        r["yardstick_mps"] = [before, after]
        r["yardstick_ratio"] = None if ref is None else r["particle_steps_per_s"] / 1e6 / ref
    return rows


# --------------------------------------------------------------------------------------
# Paper cases: physical time per wall hour (issue 23, item 4)
# --------------------------------------------------------------------------------------

#: The built-in cases of ``marangoni bench cases`` (the paper's A and B, docs/paper-cases.md).
PAPER_CASES = ("droplet-migration", "microchannel-coalescence")
#: Default wall budget per case [s] and warm-up steps before it.
CASE_WALL_S = 60.0
CASE_WARMUP_STEPS = 3


def run_case(name: str, wall_s: float = CASE_WALL_S, warmup: int = CASE_WARMUP_STEPS, threads: int | None = None) -> dict[str, Any]:
    """Build built-in case ``name`` at its default resolution as ``marangoni run`` does, warm
    up, step it through ``Simulation.run`` (no output, no tracking: the engine and its
    interface checks) for ``wall_s`` seconds, and return the throughput row."""
    from .casefile import load_case
    from .errors import InstabilityError

    scene, opts = load_case(name)
    if threads is not None:
        scene.threads = threads
    with warnings.catch_warnings():  # the cases' own resolution notes; `marangoni run` prints them
        warnings.simplefilter("ignore")
        sim = scene.build()
    sim.run_options.update(opts)
    t_end = float(opts["t_end"])
    machine = machine_state()
    sim.step(max(1, warmup))  # first rates, first re-sort, workers spun up
    t0, steps0 = sim.time, sim.step_count
    before = _timings(sim.core)
    busy0, own0 = _system_busy_s(), _own_cpu_s()
    w0 = time.perf_counter()
    failed = None
    try:
        sim.run(t_end, progress=False, max_wall_s=wall_s)
    except InstabilityError as exc:  # the rate up to the failure is still the case's rate
        failed = str(exc).split(";")[0]
    wall = time.perf_counter() - w0
    own = (_own_cpu_s() - own0) / wall
    busy1 = _system_busy_s()
    machine["other_cpu_load"] = None if busy0 is None or busy1 is None else round(max(0.0, (busy1 - busy0) / wall - own), 2)
    machine["own_cpu_load"] = round(own, 2)
    machine["loadavg_after"] = machine_state()["loadavg"]
    advanced = sim.time - t0
    per_hour = advanced / wall * 3600.0
    steps = sim.step_count - steps0
    after = _timings(sim.core)
    names = _pass_names(after)
    calls = {k: int(after[f"calls.{k}"] - before[f"calls.{k}"]) for k in names}
    return {
        "case": name,
        "resolution": opts.get("resolution"),
        "dx": scene.dx,
        "particles": int(sim.n_particles),
        "threads": int(sim.threads),
        "steps": steps,
        "wall_s": round(wall, 6),
        "sim_time_start_s": t0,
        "sim_time_advanced_s": advanced,
        "mean_dt_s": advanced / steps if steps else None,
        "ms_per_step": round(1e3 * wall / steps, 3) if steps else None,
        "passes_ms_per_step": {k: round(1e3 * (after[f"pass.{k}"] - before[f"pass.{k}"]) / max(1, steps), 4) for k in names},
        "pass_calls": calls,
        "skipped": [k for k in names if calls[k] == 0],
        "physical_s_per_wall_hour": per_hour,
        "t_end_s": t_end,
        # At the rate of this window; dt and the interface's cost change over a run.
        "projected_wall_hours_to_t_end": t_end / per_hour if per_hour > 0 else math.inf,
        # None, or the instability that ended the window early (the case cannot reach t_end).
        "failed": failed,
        "machine": machine,
    }


def format_cases(rows: Sequence[dict[str, Any]]) -> str:
    """A fixed-width table of ``run_case`` rows."""
    head = ("case", "particles", "thr", "steps", "wall s", "ms/step", "mean dt s", "sim s", "sim s / wall h", "t_end s", "proj. wall h", "others' load", "loadavg")
    lines = [head]
    for r in rows:
        m = r["machine"]
        lines.append((r["case"], str(r["particles"]), str(r["threads"]), str(r["steps"]), f"{r['wall_s']:.1f}",
                      "-" if r["ms_per_step"] is None else f"{r['ms_per_step']:.2f}",
                      "-" if r["mean_dt_s"] is None else f"{r['mean_dt_s']:.3e}",
                      f"{r['sim_time_advanced_s']:.4e}", f"{r['physical_s_per_wall_hour']:.4g}", f"{r['t_end_s']:g}",
                      f"{r['projected_wall_hours_to_t_end']:.3g}",
                      "-" if m.get("other_cpu_load") is None else f"{m['other_cpu_load']:.2f}",
                      str(m["loadavg"])))
    widths = [max(len(row[k]) for row in lines) for k in range(len(head))]
    out = ["  ".join(c.rjust(w) if k else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths))) for row in lines]
    if rows:
        m = rows[0]["machine"]
        out.append("")
        out.append(f"machine: {m['cpu_model']}, {m['nproc']} CPUs ({m['usable_cpus']} usable); "
                   "proj. wall h = t_end / (sim s / wall h) at this window's rate; loadavg at the start of each case")
    for r in rows:
        if r["failed"]:
            out.append(f"{r['case']}: the window ended early at t = {r['sim_time_start_s'] + r['sim_time_advanced_s']:.4g} s: {r['failed']}")
    return "\n".join(out)


def cases_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="marangoni bench cases",
                                description="Physical time per wall hour of the paper cases at their default resolution.")
    p.add_argument("names", nargs="*", default=list(PAPER_CASES), help=f"built-in cases (default: {' '.join(PAPER_CASES)})")
    p.add_argument("--wall", type=float, default=CASE_WALL_S, help=f"timed wall seconds per case (default {CASE_WALL_S:g})")
    p.add_argument("--warmup", type=int, default=CASE_WARMUP_STEPS, help=f"untimed steps first (default {CASE_WARMUP_STEPS})")
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: the case's own; 0 = all cores)")
    p.add_argument("--passes", action="store_true", help="also print ms/step per engine pass")
    p.add_argument("--json", action="store_true", help="print a JSON list of rows instead of a table")
    return p


def cases_main(argv: Sequence[str]) -> int:
    """``marangoni bench cases [NAME ...] [--wall S] [--json]``."""
    args = cases_parser().parse_args(list(argv))
    if not (math.isfinite(args.wall) and args.wall > 0):
        print(f"marangoni bench cases: --wall {args.wall}: must be a time > 0 s", file=sys.stderr)
        return 2
    rows = []
    for name in args.names:
        if not args.json:
            print(f"bench cases: {name}, {args.wall:g} s ...", file=sys.stderr, flush=True)
        try:
            rows.append(run_case(name, args.wall, max(1, args.warmup), args.threads))
        except (FileNotFoundError, ValueError) as exc:
            print(f"marangoni bench cases: {exc}", file=sys.stderr)
            return 2
    print(json.dumps(rows, indent=2) if args.json else format_cases(rows))
    if args.passes and not args.json:
        print()
        print(format_passes(rows))
    return 0


def main(argv: Sequence[str] | argparse.Namespace | None = None) -> int:
    """Entry point of ``marangoni bench``; accepts an argument list or already parsed args."""
    if isinstance(argv, (list, tuple)) and argv and argv[0] == "cases":
        return cases_main(argv[1:])
    if argv is None and sys.argv[1:2] == ["cases"]:
        return cases_main(sys.argv[2:])
    if isinstance(argv, argparse.Namespace):
        defaults = vars(parser().parse_args([]))
        args = argparse.Namespace(**{**defaults, **{k: v for k, v in vars(argv).items() if k in defaults and v is not None}})
        if isinstance(args.threads, str):
            args.threads = _thread_list(args.threads)
    else:
        args = parser().parse_args(list(argv) if argv is not None else None)
    groups = {"all": list(MAIN_CASES), "variants": list(VARIANTS)}
    names = groups.get(args.case) or [c.strip() for c in args.case.split(",") if c.strip()]
    unknown = [c for c in names if c not in CASES]
    if unknown or not names:
        print(f"marangoni bench: unknown case {', '.join(unknown) or repr(args.case)}; known: {', '.join(CASES)}, all", file=sys.stderr)
        return 2
    log = (lambda s: print(s, file=sys.stderr, flush=True)) if not args.json else None
    yard = yardstick_path(args.yardstick)
    if yard is not None and not yard.is_file():
        print(f"marangoni bench: --yardstick {yard}: no such file (build it as ../shared/yardstick/README.md says)", file=sys.stderr)
        return 2
    before = run_yardstick(yard) if yard is not None else None
    rows = run(names, args.particles, args.threads, args.steps, max(1, args.warmup), log, args.repeat)
    if yard is not None:
        rows = with_yardstick(rows, before, run_yardstick(yard))
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(format_table(rows))
        if yard is not None:
            print(format_yardstick(rows))
        if args.passes:
            print()
            print(format_passes(rows))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
