"""The :class:`Simulation`: the compiled engine wrapped with its run loop, progress, output and bookkeeping.

All physics runs in ``marangoni._core``; this wrapper only drives it in chunks (so it can
print progress and write snapshots on time), writes HDF5 output, and keeps the scene and
case text so every output file says how it was made.
"""

from __future__ import annotations

import math
import os
import sys
import time as _time
import warnings
from pathlib import Path
from typing import Any, Mapping, Sequence, TextIO

import numpy as np

from . import guards
from .casewriter import scene_to_toml
from .diagnostics import _SIDES, MIN_PARTICLES, DropletTracker, FlatWall, _as_wall, droplet_row
from .errors import InstabilityError, InterfaceBreakdownWarning
from .io import RunWriter, prepare_resume
from .scales import derived_defaults, format_derived_defaults, format_dt_limits, format_groups, scene_groups

__all__ = ["Simulation", "core_module"]

#: Wall-clock length of one engine call between progress updates [s].
CHUNK_WALL_S = 0.5
#: Seconds between progress lines when stderr is not a terminal.
LOG_EVERY_S = 5.0
SNAPSHOT_FIELDS = ("position", "velocity", "density", "pressure", "mass", "h", "phase", "kind")
#: Surface-tension fields (colour c, colour gradient n of eq 14, curvature kappa of eq 16,
#: delta = |n|): written when the engine provides them and the scene has an interface.
INTERFACE_FIELDS = ("colour", "normal", "curvature", "surface_delta")
#: :class:`InterfaceBreakdownWarning` when more than this fraction of the interface's two
#: fluids (and at least :data:`STRAY_MIN` particles) are stray.  Sharp runs measure 0-1 stray
#: particles: the square drop, the channel droplets through coalescence and wall contact, the
#: Pendse-Esmaeeli layers (docs/diagnostics.md, "Interface breakdown").
STRAY_FRACTION = 0.005
STRAY_MIN = 5


def core_module() -> Any:
    """The compiled engine module, with a helpful error when it is not built."""
    try:
        from . import _core  # type: ignore[attr-defined]
    except ImportError as exc:
        raise ImportError(
            "the compiled engine marangoni._core is not available; build it with "
            "`pip install -e .` (or `maturin develop`) in the repository"
        ) from exc
    return _core


def _h5_path(path: str | os.PathLike) -> Path:
    """The run file of an output path (``.h5`` added or put in place of another suffix)."""
    p = Path(path)
    return p if p.suffix == ".h5" else p.with_suffix(".h5")


def _fmt_duration(s: float) -> str:
    if not math.isfinite(s):
        return "--:--"
    s = int(round(s))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


class _Progress:
    """One status line on stderr: rewritten in place on a terminal, logged every few
    seconds otherwise."""

    def __init__(self, sim: "Simulation", t_end: float, enabled: bool, stream: TextIO | None = None) -> None:
        self.sim = sim
        self.t_end = t_end
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = sim.time
        self.steps0 = sim.step_count
        self.wall0 = _time.perf_counter()
        self.last_log = -math.inf
        self.width = 0

    def line(self) -> str:
        sim = self.sim
        wall = max(_time.perf_counter() - self.wall0, 1e-9)
        steps = sim.step_count - self.steps0
        rate = steps * sim.n_particles / wall
        sim_rate = (sim.time - self.t0) / wall
        eta = (self.t_end - sim.time) / sim_rate if sim_rate > 0 else math.inf
        d = sim.diagnostics()
        frac = 100.0 * sim.time / self.t_end if self.t_end > 0 else 100.0
        return (
            f"t = {sim.time:.4e} / {self.t_end:.4e} s ({frac:5.1f} %)  step {sim.step_count}  "
            f"dt = {d.get('dt', float('nan')):.3e} s ({d.get('binding_limit', '?')})  "
            f"{rate:.3g} particle-steps/s  ETA {_fmt_duration(eta)}"
        )

    def update(self, final: bool = False) -> None:
        if not self.enabled:
            return
        now = _time.perf_counter()
        if self.tty:
            text = self.line()
            pad = " " * max(self.width - len(text), 0)
            self.width = len(text)
            self.stream.write("\r" + text + pad + ("\n" if final else ""))
            self.stream.flush()
        elif final or now - self.last_log >= LOG_EVERY_S:
            self.last_log = now
            self.stream.write(self.line() + "\n")
            self.stream.flush()


class Simulation:
    """A running SPH simulation.

    Usually made by :meth:`marangoni.Scene.build` or :func:`marangoni.load_case`; the
    constructor takes the engine's ``config`` and ``particles`` dictionaries directly.
    Field accessors return copies, always in the original particle order.
    """

    def __init__(
        self,
        config: Mapping[str, Any],
        particles: Mapping[str, np.ndarray],
        *,
        case_text: str = "",
        scene: Any = None,
        run_options: Mapping[str, Any] | None = None,
    ) -> None:
        core = core_module()
        self.config: dict[str, Any] = dict(config)
        self.scene = scene
        self.case_text = case_text
        #: Run options from a case file (t_end, output_every), for reference.
        self.run_options: dict[str, Any] = dict(run_options or {})
        core_particles = dict(particles)
        if "temperature" in core_particles and not hasattr(core.Simulation, "temperature"):
            raise ValueError(
                "temperature: this engine build has no temperature field; "
                "remove the region temperatures (thermal physics is not available yet)"
            )
        guards.check_threads(self.config.get("threads", 0), "config.threads")  # before rayon starts the pool
        self._core = core.Simulation(self.config, core_particles)
        self._core_particles = core_particles  # to rebuild with a grown reserve (resume)
        #: Diagnostics rows recorded at every output time of :meth:`run`.
        self.history: list[dict[str, Any]] = []
        self._outputs: set[Path] = set()
        #: Dimensionless groups of a scene with an interface (scales.dimensionless_groups),
        #: printed when the first run starts and stored in the output's /meta.
        self.dimensionless: dict[str, Any] | None = None
        if scene is not None:
            self.dimensionless = scene_groups(scene)
        #: The capillary defaults the scene derived (scales.derived_defaults), printed when the
        #: first run starts and stored in the output's /meta.
        self.derived_defaults: dict[str, Any] = derived_defaults(scene) if scene is not None else {}
        self._groups_printed = False
        #: Droplet tracker (:meth:`track_droplets`); None = no droplet diagnostics.
        self.tracker: DropletTracker | None = None
        self._resumed_at: float | None = None
        self._breakdown_warned = False
        self._interface_checked = -math.inf

    @classmethod
    def from_scene(cls, scene: Any) -> "Simulation":
        """Build from a :class:`marangoni.Scene`."""
        config, particles = scene.arrays()
        text = scene.case_text if scene.case_text is not None else _scene_text(scene)
        return cls(config, particles, case_text=text, scene=scene)

    def resume(self, path: str | os.PathLike) -> float:
        """Continue the run file ``path`` from its last good snapshot; returns its time [s].

        This simulation must come from the same scene (the engine configuration, dimension
        and particle count are checked against the file).  Positions, velocities, density,
        mass, h, pressure and temperature are taken from the snapshot and the clock is set to its
        time and step; snapshots after it (a failed one, an incomplete one a crash left, any
        later) and their diagnostics rows are removed, after every check has passed.  A following :meth:`run` with ``output=path`` appends.
        The snapshot's engine checkpoint (every particle field in memory order, the
        last step's rates and the neighbour list's memory) makes the continued run
        bit-identical to the uninterrupted one, on any thread count; a file from before
        checkpoints continues to round-off.  A droplet tracker
        (:meth:`track_droplets`, set up before this call) takes up the ids the file recorded
        at that snapshot (a run that did not track starts its ids at 0); inlet/outlet buffers take up their particles' kinds, mass counters
        and outlet memory (the snapshot's ``run_state``).  A run whose inlet outgrew its
        reserve has more particles than its scene: the engine restarts with the reserve
        grown by the difference.  Every scene key that changes the physics must be the
        file's; a difference is refused naming the key, the stored and the new value
        (``h_factor: run file has 1.3, case has 1.5``); ``threads`` may change."""
        path = _h5_path(path)
        guards.check_run_file(path, "run file to continue")
        buffers = bool(self.config.get("buffers"))
        energy = bool(self.config.get("energy"))
        required = [*SNAPSHOT_FIELDS, *(("temperature",) if energy else ())]

        def check(point: Any) -> None:
            # Refuse before the file is touched. With buffers, slots move between fluid, inlet,
            # outlet and reserve, and a reused slot takes the inlet fluid's phase: only the
            # walls must be the scene's.
            kind, phase = np.asarray(point.fields["kind"]), np.asarray(point.fields["phase"])
            n = self.n_particles
            if len(kind) > n and np.any(kind[n:] == 1):  # the grown reserve's slots are never walls
                raise ValueError(f"{path}: the snapshot's kind has wall particles beyond this scene's {n}: not the same scene")
            kind, phase = kind[:n], phase[:n]
            same = (kind == 1) | (self.kind == 1) if buffers else np.ones(len(kind), bool)
            for name, stored, mine in (("kind", kind, self.kind), ("phase", phase, self.phase)):
                bad = np.nonzero(same & (stored != mine))[0]
                if len(bad):
                    raise ValueError(f"{path}: the snapshot's {name} differs from this scene's at {len(bad)} particles "
                                     f"(first: index {bad[0]}, {stored[bad[0]]} against {mine[bad[0]]}): not the same scene")
            if buffers and point.run_state is None:
                raise ValueError(f"{path}: the snapshot holds no run state (buffer mass counters, outlet memory): "
                                 "written by an older version, it cannot be continued")
            # The engine state is taken here too, into a new engine that replaces this one only
            # when all of it was accepted: a refused checkpoint leaves file and run as they were.
            self._core, self.config = self._continued_engine(point, buffers, energy)
            if self.tracker is not None and point.droplets is not None:
                self.tracker.seed(point.time, point.step, point.fields, point.droplets)

        scene = self.scene.to_dict(strict=False) if self.scene is not None else None
        point = prepare_resume(path, config=self.config, dim=self.dim, n_particles=self.n_particles,
                               required=required, check=check, scene=scene, grows=buffers)
        self._resumed_at = point.time
        self._outputs.add(path.resolve())
        if point.dropped:
            sys.stderr.write(f"marangoni: {path}: removed {point.dropped} snapshot(s) after step {point.step}\n")
        return point.time

    def _continued_engine(self, point: Any, buffers: bool, energy: bool) -> tuple[Any, dict[str, Any]]:
        """A new engine holding the state of ``point``, the snapshot a run continues from, and
        its configuration (the reserve grown by what the inlet added)."""
        config = dict(self.config)
        grown = len(point.fields["position"]) - self.n_particles
        if grown > 0:  # the inlet outgrew its reserve: start the engine with the grown reserve
            config["reserve"] = int(config.get("reserve", 0)) + grown
        core = core_module().Simulation(config, self._core_particles)
        if point.run_state is not None:
            state = dict(point.run_state)
            state["outlet_history"] = [tuple(x) for x in state.get("outlet_history") or []]  # JSON made them lists
            core.set_run_state(state)
        if point.checkpoint is not None:
            core.restore(point.checkpoint)
        else:  # a file from before checkpoints: the fields, to round-off
            if buffers:
                core.set_field("kind", np.asarray(point.fields["kind"], dtype=np.float64))
                core.set_field("phase", np.asarray(point.fields["phase"], dtype=np.float64))
            for name in ("position", "velocity", "density", "mass", "h", "pressure", *(("temperature",) if energy else ())):
                core.set_field(name, np.asarray(point.fields[name], dtype=np.float64))
            core.set_clock(point.time, point.step)
        return core, config

    # ---- fields ----------------------------------------------------------------------
    @property
    def core(self) -> Any:
        """The underlying ``marangoni._core.Simulation``."""
        return self._core

    @property
    def positions(self) -> np.ndarray:
        """(N, D) positions [m]."""
        return self._core.position

    @property
    def velocities(self) -> np.ndarray:
        """(N, D) velocities [m/s]."""
        return self._core.velocity

    @property
    def accelerations(self) -> np.ndarray:
        """(N, D) accelerations of the last step [m/s^2]."""
        return self._core.acceleration

    @property
    def density(self) -> np.ndarray:
        """(N,) density [kg/m^D]."""
        return self._core.density

    @property
    def pressure(self) -> np.ndarray:
        """(N,) pressure [Pa]."""
        return self._core.pressure

    @property
    def mass(self) -> np.ndarray:
        """(N,) mass [kg]."""
        return self._core.mass

    @property
    def h(self) -> np.ndarray:
        """(N,) smoothing length [m]."""
        return self._core.h

    @property
    def phase(self) -> np.ndarray:
        """(N,) fluid index (into ``config["fluids"]``)."""
        return self._core.phase

    @property
    def kind(self) -> np.ndarray:
        """(N,) 0 = fluid, 1 = wall."""
        return self._core.kind

    @property
    def temperature(self) -> np.ndarray:
        """(N,) temperature [K] (only with an engine that has a temperature field)."""
        if not hasattr(self._core, "temperature"):
            raise AttributeError("temperature: this engine build has no temperature field")
        return self._core.temperature

    def _interface_field(self, name: str) -> np.ndarray:
        if not hasattr(self._core, name):
            raise AttributeError(f"{name}: this engine build has no surface-tension fields")
        return getattr(self._core, name)

    @property
    def colour(self) -> np.ndarray:
        """(N,) smoothed colour function c (paper eqs 11-12; 1 in the drop phase)."""
        return self._interface_field("colour")

    @property
    def normal(self) -> np.ndarray:
        """(N, D) unnormalised interface normal n = grad c (paper eq 14)."""
        return self._interface_field("normal")

    @property
    def curvature(self) -> np.ndarray:
        """(N,) interface curvature kappa (paper eq 16; positive for a drop) [1/m]."""
        return self._interface_field("curvature")

    @property
    def surface_delta(self) -> np.ndarray:
        """(N,) surface delta |n| of the CSF force (paper eqs 9-10) [1/m]."""
        return self._interface_field("surface_delta")

    @property
    def has_interface_fields(self) -> bool:
        """Whether the snapshots hold colour, normal, curvature and surface_delta."""
        return bool(self.config.get("interfaces")) and all(hasattr(self._core, n) for n in INTERFACE_FIELDS)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self._core.time)

    @property
    def step_count(self) -> int:
        return int(self._core.step_count)

    @property
    def n_particles(self) -> int:
        return int(self._core.n_particles)

    @property
    def dim(self) -> int:
        return int(self._core.dim)

    @property
    def threads(self) -> int:
        return int(self._core.threads)

    @property
    def fluid_names(self) -> list[str]:
        return [f["name"] for f in self.config.get("fluids", [])]

    def set_field(self, name: str, values: np.ndarray) -> None:
        """Replace a whole field (``position``, ``velocity``, ``density``, ``mass``, ``h``)."""
        self._core.set_field(name, np.ascontiguousarray(values))

    def dt_limits(self) -> dict[str, Any]:
        """Each time-step limit [s], the chosen dt and which limit binds."""
        return dict(self._core.dt_limits())

    def diagnostics(self) -> dict[str, Any]:
        """time, dt, kinetic_energy, max_speed, density_variation, binding_limit, and in scenes
        whose closed interface is balanced ``surface_force_removed``: |net CSF force| [N, per
        unit depth in 2D] the last step removed (``Scene(csf_balance=...)``)."""
        d = dict(self._core.diagnostics())
        removed = self._core.surface_force_removed()
        if removed is not None:
            d["surface_force_removed"] = float(np.linalg.norm(removed))
        stray = self.stray_particles()
        if stray is not None:
            d["stray_particles"] = sum(stray.values())
        return d

    def stray_particles(self) -> dict[str, int] | None:
        """Per fluid of the (first) interface, the particles whose own fluid holds less than
        half of their kernel neighbourhood: smoothed colour c < 1/2 on the fluid with c = 1,
        c > 1/2 on the other.  At a sharp interface every particle's own fluid holds more
        than half (0.76 on a flat lattice interface, >= 0.51 on the disordered two-layer
        channel), so a stray particle is one that has crossed into the other fluid: mixing at
        the particle scale or fragments of a single particle.  None without an interface."""
        counted = self._stray_counts()
        return None if counted is None else counted[0]

    def _stray_counts(self) -> tuple[dict[str, int], int] | None:
        """(stray particles per fluid, particles of the two fluids), one read of each field."""
        if not self.has_interface_fields:
            return None
        a, b = self.config["interfaces"][0]["fluids"]
        if self.step_count == 0:
            self._core.dt_limits()  # the colour is computed with the first forces
        colour, phase, kind = self._core.colour, self._core.phase, self._core.kind
        fluid = kind == 0
        in_a, in_b = fluid & (phase == a), fluid & (phase == b)
        names = self.fluid_names
        stray = {names[a]: int(np.count_nonzero(in_a & (colour > 0.5))), names[b]: int(np.count_nonzero(in_b & (colour < 0.5)))}
        return stray, int(np.count_nonzero(in_a | in_b))

    def _check_interface(self, force: bool = False) -> None:
        """Warn once (:class:`InterfaceBreakdownWarning`) when the interface breaks down.
        Checked at every written step (``force``) and otherwise at most every
        :data:`LOG_EVERY_S` of wall time, so stepping in a loop does not copy fields each step."""
        now = _time.perf_counter()
        if self._breakdown_warned or (not force and now - self._interface_checked < LOG_EVERY_S):
            return
        self._interface_checked = now
        counted = self._stray_counts()
        if counted is None:
            return
        stray, n = counted
        total = sum(stray.values())
        if total < STRAY_MIN or total <= STRAY_FRACTION * n:
            return
        self._breakdown_warned = True
        fa, fb = stray
        other = {fa: fb, fb: fa}
        where = ", ".join(f"{k} of fluid '{f}' inside '{other[f]}'" for f, k in stray.items() if k)
        msg = (
            f"interface breakdown at t = {self.time:.6g} s (step {self.step_count}): {where} "
            f"({total} of {n} particles, {100.0 * total / n:.2g} %; a sharp interface has none). "
            "Surface tension, curvature and Marangoni stress near the interface are unreliable from here. "
            "Likely causes: a fixed dt above the capillary limit, a sound speed too low for the "
            "capillary pressure sigma/R, too few particles across the drop, or the 'paper' "
            "formulation at a density ratio > 10 (use 'hu_adams'). The count is the diagnostic "
            "'stray_particles'."
        )
        warnings.warn(msg, InterfaceBreakdownWarning, stacklevel=3)

    def snapshot(self) -> dict[str, np.ndarray]:
        """Every stored field, as written to the output."""
        fields = {name: getattr(self._core, name) for name in SNAPSHOT_FIELDS}
        if hasattr(self._core, "temperature"):
            fields["temperature"] = self._core.temperature
        if self.has_interface_fields:
            for name in INTERFACE_FIELDS:
                fields[name] = getattr(self._core, name)
        return fields

    def __repr__(self) -> str:
        return (
            f"Simulation(dim={self.dim}, n_particles={self.n_particles}, t={self.time:.6g} s, "
            f"step={self.step_count}, fluids={self.fluid_names})"
        )

    # ---- droplet diagnostics ---------------------------------------------------------
    def track_droplets(
        self,
        phases: str | int | Sequence[str | int],
        *,
        wall: Any = None,
        link: float | None = None,
        contact: float | None = None,
        min_particles: int | None = None,
        exclude: float | None = None,
    ) -> DropletTracker:
        """Track the droplets of ``phases`` (fluid names or indices) at every output time of
        :meth:`run`: their series and events go to ``/diagnostics/droplets`` and
        ``/diagnostics/events`` of the output (io.py) and to :attr:`tracker`.

        wall: a side name (``"bottom"``, ...) or :class:`marangoni.diagnostics.FlatWall`;
            droplets touching it get a contact angle and contact-line points every frame.
        link, contact, exclude [m]: as in :class:`marangoni.diagnostics.DropletTracker`
            (defaults 1.5 dx, 2h, 2h).  min_particles: smallest droplet (default 5).
        Calling it again replaces the tracker (ids start again at 0).
        """
        names = self.fluid_names
        items = [phases] if isinstance(phases, (str, int, np.integer)) else list(phases)
        index = []
        for k, p in enumerate(items):
            if isinstance(p, str) and p in names:
                index.append(names.index(p))
            elif isinstance(p, (int, np.integer)) and not isinstance(p, bool) and 0 <= p < len(names):
                index.append(int(p))
            else:
                raise ValueError(f"phases[{k}] = {p!r}: must be a fluid name ({', '.join(names)}) or index in [0, {len(names) - 1}]")
        if not index:
            raise ValueError(f"phases = {phases!r}: must name at least one fluid ({', '.join(names)})")
        dom = self.config.get("domain", {})
        dx = self.scene.dx if self.scene is not None else None
        if dx is None:
            fluid = self.kind == 0
            dx = float(np.median(self.mass[fluid] / self.density[fluid]) ** (1.0 / self.dim))
        h = float(np.median(self.h))
        if isinstance(wall, str) and self.scene is not None:
            # the scene knows the wall surface exactly: the fluid box boundary
            axis, end = _sides(self.dim).get(wall, (None, None))
            if axis is None:
                raise ValueError(f"wall = {wall!r}: must be one of {', '.join(_sides(self.dim))} or a FlatWall")
            point = 0.5 * (self.scene.domain_min + self.scene.domain_max)
            point[axis] = (self.scene.domain_min if end == 0 else self.scene.domain_max)[axis]
            normal = np.zeros(self.dim)
            normal[axis] = 1.0 if end == 0 else -1.0
            wall = FlatWall(tuple(point), tuple(normal))
        elif wall is not None:
            wall = _as_wall(wall, self.dim, self.positions, self.kind, dx)
        self.tracker = DropletTracker(
            index, dx=dx, link=link, contact=contact if contact is not None else 2.0 * h,
            min_particles=MIN_PARTICLES if min_particles is None else min_particles, wall=wall,
            exclude=exclude if exclude is not None else 2.0 * h, periodic=dom.get("periodic"),
            box_min=dom.get("min"), box_max=dom.get("max"), phase_names=names,
        )
        return self.tracker

    def _track(self) -> Any:
        return self.tracker.update(self.time, self.step_count, {
            "position": self.positions, "velocity": self.velocities, "mass": self.mass,
            "density": self.density, "phase": self.phase, "kind": self.kind,
        })

    # ---- stepping --------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance ``n`` time steps."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n = {n!r}: must be an integer >= 1")
        self._core.step(int(n))
        self._check_interface()

    def run(
        self,
        t_end: float,
        every: float | None = None,
        output: str | os.PathLike | None = None,
        progress: bool = True,
        max_wall_s: float | None = None,
    ) -> int:
        """Advance to simulated time ``t_end`` [s]; returns the number of steps taken.

        every: write a snapshot every ``every`` seconds of simulated time (and at the
            start and at ``t_end``); without ``output`` only diagnostics are recorded in
            :attr:`history`.
        output: path of the ``.h5`` run file (an ``.xdmf`` sidecar is written next to it).
            Calling ``run`` again with the same path appends to it.
        progress: print a progress line on stderr.
        max_wall_s: stop (after writing a snapshot) when this much wall time has passed.

        On :class:`marangoni.InstabilityError` a last snapshot tagged ``failed`` and the
        error text are written before the error is re-raised.
        """
        t_end = float(t_end)
        if not math.isfinite(t_end) or t_end < self.time:
            raise ValueError(f"t_end = {t_end!r}: must be a finite time >= the current time {self.time!r} s")
        if every is not None and not (math.isfinite(every) and every > 0):
            raise ValueError(f"every = {every!r}: must be a time > 0 s (or None)")
        if max_wall_s is not None and not max_wall_s > 0:
            raise ValueError(f"max_wall_s = {max_wall_s!r}: must be > 0 s (or None)")
        guards.check_run_length(self, t_end, every)

        writer = self._open(output, t_end, every) if output is not None else None
        if progress and self.dimensionless is not None and not self._groups_printed:
            sys.stderr.write(format_groups(self.dimensionless) + "\n")
        if progress and self.derived_defaults and not self._groups_printed:
            sys.stderr.write(format_derived_defaults(self.derived_defaults) + "\n")
        if progress and not self._groups_printed:
            sys.stderr.write(format_dt_limits(self.dt_limits(), self.config.get("dt")) + "\n")
            self._groups_printed = True
        bar = _Progress(self, t_end, progress)
        wall0 = _time.perf_counter()
        steps0 = self.step_count
        t_start = self.time
        span = t_end - t_start
        tol = 1e-9 * max(span, abs(t_end), 1e-300)
        # A continued run keeps the output times of the run it continues (multiples of
        # ``every`` from t = 0), not a grid shifted to where it stopped.
        origin = t_start if self._resumed_at is None else 0.0
        k_out = 0
        if every is not None and origin != t_start:
            k_out = int(math.floor((t_start - origin) / every))
            while origin + (k_out + 1) * every <= t_start + tol:
                k_out += 1
        self._resumed_at = None

        def next_output() -> float:
            if every is None:
                return t_end
            return min(origin + (k_out + 1) * every, t_end)

        recorded: list[int] = []

        def record() -> None:
            if recorded and recorded[-1] == self.step_count:
                return
            recorded.append(self.step_count)
            self._record(writer)
            self._check_interface(force=True)

        try:
            if writer is not None and not writer.has_step(self.step_count):
                record()
            elif writer is None and every is not None:
                record()
            else:
                recorded.append(self.step_count)
            target = next_output()
            stalled = 0
            while self.time < t_end - tol:
                chunk = CHUNK_WALL_S
                if max_wall_s is not None:
                    remaining = max_wall_s - (_time.perf_counter() - wall0)
                    if remaining <= 0:
                        break
                    chunk = min(chunk, remaining)
                taken = int(self._core.run_until(target, chunk))
                self._check_interface()
                stalled = stalled + 1 if taken == 0 else 0
                if stalled > 100:
                    raise RuntimeError(f"the engine made no progress towards t = {target!r} s (at t = {self.time!r} s)")
                if self.time >= target - tol:
                    if target < t_end - tol:
                        record()
                    k_out += 1
                    target = next_output()
                bar.update()
            if writer is not None or every is not None:
                record()
            bar.update(final=True)
            if self.time < t_end - tol:
                sys.stderr.write(
                    f"marangoni: stopped at t = {self.time:.6g} s of {t_end:.6g} s after max_wall_s = {max_wall_s} s\n"
                )
        except InstabilityError as exc:
            bar.update(final=True)
            if writer is not None:
                self._record_failure(writer, exc)
                writer.close()
                exc.add_note(f"last state written to {writer.path} (step {self.step_count}, tagged failed)")
            raise
        except KeyboardInterrupt:
            if writer is not None:
                record()
                writer.close()
            raise
        finally:
            if writer is not None:
                writer.close()
        return self.step_count - steps0

    # ---- output ----------------------------------------------------------------------
    def _open(self, output: str | os.PathLike, t_end: float, every: float | None) -> RunWriter:
        path = _h5_path(output)
        key = path.resolve()
        mode = "a" if key in self._outputs else "w"
        run_options = dict(self.run_options)
        run_options.update({"t_end": t_end, "output_every": every})
        writer = RunWriter(
            path,
            dim=self.dim,
            n_particles=self.n_particles,
            case_text=self.case_text,
            options=self.config,
            run_options=run_options,
            scene=self.scene.to_dict(strict=False) if self.scene is not None else None,
            mode=mode,
            extra_meta={k: v for k, v in (("dimensionless", self.dimensionless), ("derived_defaults", self.derived_defaults or None))
                        if v is not None} or None,
        )
        self._outputs.add(key)
        return writer

    def _diagnostics_row(self) -> dict[str, Any]:
        row = {"step": self.step_count}
        row.update(self.diagnostics())
        row["time"] = self.time
        return row

    def _record(self, writer: RunWriter | None) -> None:
        row = self._diagnostics_row()
        found = self._track() if self.tracker is not None else None
        if found is not None:
            row["droplet_count"] = len(found.droplets)
        self.history.append(row)
        if writer is not None:
            state = self._core.run_state() if hasattr(self._core, "run_state") else None
            checkpoint = self._core.checkpoint() if hasattr(self._core, "checkpoint") else None
            writer.write_frame(self.step_count, self.time, self.snapshot(), run_state=state, checkpoint=checkpoint)
            writer.append_diagnostics(row)
            if found is not None:
                names = self.fluid_names
                writer.append_droplets(
                    found.time, found.step, {d.id: droplet_row(d) for d in found.droplets}, found.events,
                    attrs={d.id: {"phase": d.phase, "phase_name": names[d.phase]} for d in found.droplets},
                )

    def _record_failure(self, writer: RunWriter, exc: BaseException) -> None:
        writer.mark_failed(f"{type(exc).__name__}: {exc}")
        try:
            fields = self.snapshot()
        except Exception:  # the state may be unreadable after a failure; the error is recorded
            return
        writer.write_frame(self.step_count, self.time, fields, failed=True)
        try:
            writer.append_diagnostics(self._diagnostics_row())
        except Exception:
            pass


def _sides(dim: int) -> dict[str, tuple[int, int]]:
    return _SIDES[dim]


def _scene_text(scene: Any) -> str:
    """Case text for a scene built in Python: the equivalent TOML case file."""
    try:
        return scene_to_toml(scene)
    except ValueError:  # e.g. velocity given as a Python function
        return repr(scene)
