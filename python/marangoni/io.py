"""HDF5 run files with an XDMF sidecar, and their reader.

Layout of one run file (DESIGN §6)::

    /meta                       attrs: case (text), version, options (JSON), run (JSON),
                                       scene (JSON), dim, n_particles (at the start;
                                       a snapshot holds more once an inflow reserve
                                       has grown), created, failed (bool), error (text)
    /steps/NNNNNN/<field>       position (N, D), velocity (N, D), density, pressure, mass,
                                h (float64), phase (uint32), kind (uint8: 0 fluid,
                                1 wall, 2 inlet, 3 outlet, 4 parked = an unused slot of
                                the inflow reserve, to be skipped), and with
                                an interface colour, normal (N, D), curvature,
                                surface_delta (float64)
                                attrs: time, step, failed, run_state (JSON: the
                                engine's buffer mass counters and outlet memory, for
                                Simulation.resume)
    /checkpoints/NNNNNN/        (/meta attr checkpoints = True once the first is written)
                                the engine's exact state at that snapshot, for a bit-for-bit
                                Simulation.resume: fields/<name> (every particle field in
                                the engine's memory order, float64, gzip), x_built (the
                                Verlet list's build positions); attrs: time, step,
                                list_radius, since_sort, rebuilds, rates_valid
    /diagnostics/<name>         1-D, one entry per written step: step, time, dt,
                                kinetic_energy, max_speed, density_variation,
                                binding_limit (string); droplet_count when tracking;
                                with an interface stray_particles (particles inside the
                                other fluid, Simulation.stray_particles) and, when the
                                closed interface is balanced, surface_force_removed
    /diagnostics/droplets/<id>/ with droplet tracking (Simulation.track_droplets,
                                diagnostics.py), one group per droplet id, one entry per
                                written step while the droplet exists: time, step, count,
                                centroid (T, D), velocity (T, D), area (volume in 3D),
                                radius (equivalent), wall_contact (0/1), and on the tracked
                                wall contact_angle [deg], cap_radius, cap_spread,
                                contact_left (T, D), contact_right (T, D) (NaN off the wall)
                                attrs: phase (index), phase_name
    /diagnostics/events/        one entry per droplet event: time, time_before (the event
                                happened in (time_before, time]), kind (string: coalescence,
                                breakup, merge_split, contact, wall_contact, appear,
                                vanish), ids and new_ids (variable-length int64: the
                                droplets before and after)

``NNNNNN`` is the step count, zero-padded to six digits.  The file is flushed after every
step so a crash loses nothing written before it.  ``run.xdmf`` next to ``run.h5`` is
rewritten with every step: XDMF 3, a temporal collection of Polyvertex grids whose data are
the HDF5 datasets, which ParaView (both Xdmf readers), VisIt and ``meshio.xdmf.TimeSeriesReader``
open.  meshio takes the points and cells of a series from its first grid only, so every step
also carries ``position`` as a point attribute (the moving particles), and the first grid's
topology lists its vertices (meshio needs the connectivity written out; the others leave it
implicit).

:func:`load` returns the flat diagnostics in ``Run.diagnostics``, the droplet series in
``Run.droplets`` (id -> name -> array, plus the attrs) and the events in ``Run.events``
(:class:`marangoni.diagnostics.Event`); e.g. the coalescence times are
``[e.time for e in run.events if e.kind == "coalescence"]``.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence
from xml.sax.saxutils import escape, quoteattr

import h5py
import numpy as np

from . import guards

__all__ = ["RunWriter", "Run", "Frame", "load", "write_xdmf", "xdmf_text", "FIELD_DTYPES", "ResumePoint", "prepare_resume"]

#: Storage type of the standard fields; other fields keep their own dtype.
FIELD_DTYPES: dict[str, Any] = {
    "position": np.float64,
    "velocity": np.float64,
    "acceleration": np.float64,
    "density": np.float64,
    "pressure": np.float64,
    "mass": np.float64,
    "h": np.float64,
    "temperature": np.float64,
    "colour": np.float64,
    "normal": np.float64,
    "curvature": np.float64,
    "surface_delta": np.float64,
    "phase": np.uint32,
    "kind": np.uint8,
}
STRING_DIAGNOSTICS = ("binding_limit",)
_STR = h5py.string_dtype()
_IDS = h5py.vlen_dtype(np.int64)
#: Subgroups of /diagnostics that are not flat per-step columns.
DIAGNOSTICS_GROUPS = ("droplets", "events")


def _version() -> str:
    from ._version import __version__

    return __version__


def step_name(step: int) -> str:
    """Group name of a step: the step count, zero-padded to six digits."""
    return f"{int(step):06d}"


class RunWriter:
    """Writes one run: metadata, particle snapshots, diagnostics, and the XDMF sidecar.

    Use as a context manager, or call :meth:`close`.  ``mode="a"`` continues an existing
    file written by this class.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        dim: int,
        n_particles: int,
        case_text: str = "",
        options: Mapping[str, Any] | None = None,
        run_options: Mapping[str, Any] | None = None,
        scene: Mapping[str, Any] | None = None,
        version: str | None = None,
        mode: str = "w",
        xdmf: bool = True,
        extra_meta: Mapping[str, Any] | None = None,
    ) -> None:
        self.path = Path(path)
        if self.path.parent and not self.path.parent.exists():
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self.xdmf_path = self.path.with_suffix(".xdmf") if xdmf else None
        existing = mode == "a" and self.path.exists()
        self._f = h5py.File(self.path, "a" if existing else "w")
        if existing:
            meta = self._f.require_group("meta")
            if int(meta.attrs.get("dim", dim)) != dim:
                self._f.close()
                raise ValueError(f"{self.path}: cannot append: dim: the file holds {meta.attrs.get('dim')}, "
                                 f"this run has {dim}")
            if run_options is not None:  # a continued run: its own t_end and output_every
                meta.attrs["run"] = json.dumps(dict(run_options), default=_json_default)
        else:
            meta = self._f.create_group("meta")
            meta.attrs["case"] = case_text or ""
            meta.attrs["version"] = version or _version()
            meta.attrs["options"] = json.dumps(dict(options or {}), default=_json_default)
            meta.attrs["run"] = json.dumps(dict(run_options or {}), default=_json_default)
            meta.attrs["scene"] = json.dumps(dict(scene or {}), default=_json_default)
            meta.attrs["dim"] = int(dim)
            meta.attrs["n_particles"] = int(n_particles)
            meta.attrs["created"] = _time.strftime("%Y-%m-%dT%H:%M:%S%z")
            meta.attrs["failed"] = False
            meta.attrs["error"] = ""
            for key, value in (extra_meta or {}).items():  # e.g. "dimensionless" (thermal.py), JSON
                meta.attrs[key] = json.dumps(value, default=_json_default)
            self._f.create_group("steps")
            self._f.create_group("diagnostics")
        self.dim = dim
        self.n_particles = n_particles
        self._f.flush()

    # -- context manager -------------------------------------------------------------
    def __enter__(self) -> "RunWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return not bool(self._f)

    def close(self) -> None:
        """Flush and close (idempotent)."""
        if self._f:
            self._f.flush()
            self._f.close()

    def has_step(self, step: int) -> bool:
        return step_name(step) in self._f["steps"]

    def write_frame(self, step: int, time: float, fields: Mapping[str, np.ndarray], *, failed: bool = False,
                    run_state: Mapping[str, Any] | None = None, checkpoint: Mapping[str, Any] | None = None) -> str:
        """Write one snapshot (replacing an earlier one of the same step); returns its group path.
        ``run_state`` (the engine's non-field state, for a continued run) is stored as JSON,
        ``checkpoint`` (the engine's ``checkpoint()``) under ``/checkpoints``, before the
        snapshot, so a snapshot that is there has its checkpoint.
        The particle count may differ from ``/meta``'s ``n_particles`` (the count at the
        start): an inflow reserve grows between steps; every field holds the snapshot's count."""
        arrays: dict[str, np.ndarray] = {}
        count = 0
        for key, value in fields.items():
            arr = np.asarray(value)
            if key in FIELD_DTYPES:
                arr = arr.astype(FIELD_DTYPES[key], copy=False)
            if arr.ndim == 0 or (arrays and arr.shape[0] != count):
                raise ValueError(f"field {key!r}: shape {arr.shape}, expected ({count if arrays else 'N'}, ...): "
                                 "every field of a snapshot has one row per particle")
            count = arr.shape[0]
            arrays[key] = arr
        steps = self._f["steps"]
        name = step_name(step)
        if name in steps:
            del steps[name]
        if checkpoint is not None:
            _write_checkpoint(self._f.require_group("checkpoints"), name, checkpoint)
            meta = self._f["meta"].attrs
            # resume: a file that must have them. Set once: a SIGKILL inside a rewrite of /meta's
            # attribute heap at every snapshot left /meta unreadable (test_kill, 24 December)
            if not bool(meta.get("checkpoints", False)):
                meta["checkpoints"] = True
        g = steps.create_group(name)
        g.attrs["time"] = float(time)
        g.attrs["step"] = int(step)
        g.attrs["failed"] = bool(failed)
        if run_state is not None:
            g.attrs["run_state"] = json.dumps(dict(run_state), default=_json_default)
        for key, arr in arrays.items():
            g.create_dataset(key, data=arr)
        self._f.flush()
        if self.xdmf_path is not None:
            write_xdmf(self._f, self.xdmf_path)
        return g.name

    def append_diagnostics(self, row: Mapping[str, Any]) -> None:
        """Append one row of diagnostics (numbers, or strings for ``binding_limit``).

        Columns stay equally long: a value missing from a row is NaN (or "")."""
        d = self._f["diagnostics"]
        n = _diag_length(d)
        for key, value in row.items():
            is_str = isinstance(value, str)
            if key not in d:
                ds = d.create_dataset(key, shape=(n,), maxshape=(None,), dtype=_STR if is_str else np.float64, chunks=(256,))
                if n and not is_str:
                    ds[:] = np.nan
            ds = d[key]
            ds.resize((n + 1,))
            ds[n] = value if is_str else float(value)
        for key in d:
            ds = d[key]
            if not isinstance(ds, h5py.Dataset):
                continue
            if ds.shape[0] < n + 1:
                ds.resize((n + 1,))
                ds[n] = "" if ds.dtype.kind == "O" else np.nan
        self._f.flush()

    def append_droplets(self, time: float, step: int, rows: Mapping[int, Mapping[str, Any]],
                        events: Sequence[Any] = (), attrs: Mapping[int, Mapping[str, Any]] | None = None) -> None:
        """Append one frame of droplet series (``rows``: droplet id -> name -> number or
        D-vector, as :func:`marangoni.diagnostics.droplet_row`) and the frame's events
        (objects with time, time_before, kind, ids, new_ids).  ``attrs`` are stored on a
        droplet's group when it is created."""
        d = self._f["diagnostics"]
        drops = d.require_group("droplets")
        for did, row in rows.items():
            name = str(int(did))
            new = name not in drops
            g = drops.require_group(name)
            if new:
                for key, value in (attrs or {}).get(did, {}).items():
                    g.attrs[key] = value
            full = {"time": float(time), "step": int(step), **row}
            for key, value in full.items():
                arr = np.asarray(value, dtype=np.float64)
                if key not in g:
                    g.create_dataset(key, shape=(0,) + arr.shape, maxshape=(None,) + arr.shape, dtype=np.float64,
                                     chunks=(64,) + arr.shape)
                ds = g[key]
                if ds.shape[1:] != arr.shape:
                    raise ValueError(f"droplet {name} {key!r}: shape {arr.shape}, expected {ds.shape[1:]}")
                k = ds.shape[0]
                ds.resize((k + 1,) + arr.shape)
                ds[k] = arr
        if events:
            ev = d.require_group("events")
            if "time" not in ev:
                for key, dtype in (("time", np.float64), ("time_before", np.float64), ("kind", _STR),
                                   ("ids", _IDS), ("new_ids", _IDS)):
                    ev.create_dataset(key, shape=(0,), maxshape=(None,), dtype=dtype, chunks=(64,))
            for e in events:
                k = ev["time"].shape[0]
                for key in ev:
                    ev[key].resize((k + 1,))
                ev["time"][k] = float(e.time)
                ev["time_before"][k] = float(e.time_before)
                ev["kind"][k] = str(e.kind)
                ev["ids"][k] = np.asarray(e.ids, np.int64)
                ev["new_ids"][k] = np.asarray(e.new_ids, np.int64)
        self._f.flush()

    def mark_failed(self, message: str) -> None:
        """Record in /meta that the run failed, and why."""
        self._f["meta"].attrs["failed"] = True
        self._f["meta"].attrs["error"] = str(message)
        self._f.flush()


#: Scalars of an engine checkpoint, stored as attributes.
CHECKPOINT_SCALARS = ("time", "step", "list_radius", "since_sort", "rebuilds", "rates_valid")


def _write_checkpoint(group: h5py.Group, name: str, c: Mapping[str, Any]) -> None:
    if name in group:
        del group[name]
    g = group.create_group(name)
    for key in CHECKPOINT_SCALARS:
        g.attrs[key] = c[key]
    fields = g.create_group("fields")
    arrays = [(fields, k, np.asarray(v)) for k, v in c["fields"].items()] + [(g, "x_built", np.asarray(c["x_built"]))]
    for parent, key, arr in arrays:
        # Most columns are constant or smooth (mass, kind, phase, wall fields): shuffle + gzip 1
        # halves the state at a few ms per 10^4 particles.
        packed = {"compression": "gzip", "compression_opts": 1, "shuffle": True} if arr.size else {}
        parent.create_dataset(key, data=arr, **packed)


def read_checkpoint(g: h5py.Group) -> dict[str, Any]:
    """An engine checkpoint as written by :meth:`RunWriter.write_frame` (for ``core.restore``)."""
    out: dict[str, Any] = {k: g.attrs[k].item() if isinstance(g.attrs[k], np.generic) else g.attrs[k] for k in CHECKPOINT_SCALARS}
    out["rates_valid"] = bool(out["rates_valid"])
    out["step"], out["since_sort"], out["rebuilds"] = int(out["step"]), int(out["since_sort"]), int(out["rebuilds"])
    out["fields"] = {k: np.asarray(g["fields"][k], dtype=np.float64) for k in g["fields"]}
    out["x_built"] = np.asarray(g["x_built"], dtype=np.float64)
    return out


def _diag_length(d: h5py.Group) -> int:
    return max((d[k].shape[0] for k in d if isinstance(d[k], h5py.Dataset)), default=0)


@dataclass
class ResumePoint:
    """The state a run continues from (:func:`prepare_resume`)."""

    step: int
    time: float
    fields: dict[str, np.ndarray]
    dropped: int  # snapshots after it (failed, or left by a crash) that were removed
    #: The engine's run_state() written with the snapshot (None in files from before 2026-12-15).
    run_state: dict[str, Any] | None = None
    #: With droplet diagnostics: id -> {"centroid", "count"} of the droplets alive at
    #: ``step``, and the tracker's memory (``contacts``: pairs that ever touched, ``on_wall``:
    #: ids that ever touched the wall, ``next_id``), for DropletTracker.seed.
    droplets: dict[str, Any] | None = None
    #: The engine's checkpoint at ``step`` (None in files from before 2026-12-20): with it the
    #: continued run is bit-identical to the uninterrupted one.
    checkpoint: dict[str, Any] | None = None


#: Keys that may change between a run and its continuation: they do not change the physics.
#: ``threads`` (the sum order of a step is fixed), ``reserve`` (the inflow buffer's spare
#: slots; a continued run takes up a grown reserve).  Run options (t_end, output_every,
#: max_wall_s, progress) are not part of the compared dicts at all.
RESTART_FREE_KEYS = ("threads", "reserve")


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or (math.isnan(a) and math.isnan(b))
    return bool(a == b)


def _differing_keys(a: Any, b: Any, prefix: str = "") -> list[tuple[str, Any, Any]]:
    """``(key path, a's value, b's value)`` for every leaf where ``a`` and ``b`` differ, e.g.
    ``("regions[0].velocity", [0, 0], [0.1, 0])``; a key missing on one side is ``None`` there."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[tuple[str, Any, Any]] = []
        for k in sorted(set(a) | set(b), key=str):
            if k in RESTART_FREE_KEYS:
                continue
            out += _differing_keys(a.get(k), b.get(k), f"{prefix}.{k}" if prefix else str(k))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        if any(isinstance(x, (dict, list)) for x in a + b):
            out = []
            for i, (x, y) in enumerate(zip(a, b)):
                out += _differing_keys(x, y, f"{prefix}[{i}]")
            return out
        return [] if all(_same(x, y) for x, y in zip(a, b)) else [(prefix or "(top level)", a, b)]
    return [] if _same(a, b) else [(prefix or "(top level)", a, b)]


def _short(v: Any, width: int = 60) -> str:
    text = json.dumps(v, default=_json_default) if v is not None else "nothing"
    return text if len(text) <= width else text[: width - 3] + "..."


def restart_differences(stored: Mapping[str, Any], wanted: Mapping[str, Any], *, label: str = "case") -> list[str]:
    """One line per key that differs between a run file's scene (or engine configuration)
    ``stored`` and the one that would continue it, ``wanted``:
    ``"h_factor: run file has 1.3, case has 1.5"``.  Keys in :data:`RESTART_FREE_KEYS` are skipped."""
    wanted = json.loads(json.dumps(dict(wanted), default=_json_default))
    return [f"{key}: run file has {_short(old)}, {label} has {_short(new)}"
            for key, old, new in _differing_keys(dict(stored), wanted)]


def prepare_resume(path: str | os.PathLike, *, config: Mapping[str, Any], dim: int, n_particles: int,
                   required: Sequence[str] = (), check: Callable[[ResumePoint], None] | None = None,
                   scene: Mapping[str, Any] | None = None, grows: bool = False) -> ResumePoint:
    """Make the run file ``path`` ready to be continued and return its last good snapshot.

    The file must have been written by the same scene (``scene``, a ``Scene.to_dict``,
    compared key by key with the ``scene`` in ``/meta``; without one the engine
    configuration ``config`` is compared with the ``options``), refused with every differing
    key, its stored and its new value (:func:`restart_differences`), and the same dimension.
    The snapshot holds ``n_particles``, or more when ``grows`` (an inflow reserve that grew).
    A good snapshot is not tagged ``failed``, holds every field in ``required`` and has its
    diagnostics row (a crash while writing leaves neither).  ``check`` sees the chosen
    snapshot before anything is changed and may refuse it by raising.  Then the snapshots
    after it, their diagnostics rows, droplet series and events are removed, ``/meta`` is no
    longer marked failed, and the tracker's state at that snapshot is returned
    (:attr:`ResumePoint.droplets`)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no run file to continue")
    with h5py.File(path, "a") as f:
        meta = f.get("meta")
        if meta is None or "steps" not in f:
            raise ValueError(f"{path}: not a marangoni run file (no /meta or /steps)")
        if int(meta.attrs.get("dim", -1)) != dim:
            raise ValueError(f"{path}: dim: run file has {meta.attrs.get('dim')}, this scene has {dim}")
        lines: list[str] = []
        stored_scene = _json_attr(meta, "scene")
        if scene and stored_scene:  # the case's own keys: h_factor, regions[0].velocity, ...
            lines = restart_differences(stored_scene, scene)
        if not lines:  # a Simulation without a scene, or a difference only the engine sees
            lines = [f"engine config {x}" for x in restart_differences(_json_attr(meta, "options"), config)]
        if lines:
            more = f" (and {len(lines) - 8} more)" if len(lines) > 8 else ""
            raise ValueError(f"{path}: the run was made with a different configuration: " + "; ".join(lines[:8]) + more
                             + "; continue it with the case it was made with (only t_end, output_every, threads, "
                             "max_wall_s and progress may change)")
        diag = f.get("diagnostics")
        rows = set(np.asarray(diag["step"]).astype(np.int64).tolist()) if diag is not None and "step" in diag else None
        steps = f["steps"]
        names = sorted(steps, key=lambda n: int(steps[n].attrs["step"]))

        def usable(n: str) -> bool:
            g = steps[n]
            return (not bool(g.attrs.get("failed", False)) and all(k in g for k in required)
                    and (rows is None or int(g.attrs["step"]) in rows))

        good = [n for n in names if usable(n)]
        if not good:
            raise ValueError(f"{path}: no snapshot to continue from (none, or all tagged failed or incomplete)")
        # A file that keeps checkpoints continues from the last snapshot whose checkpoint reads
        # back whole: a SIGKILL inside an HDF5 write can leave an earlier group's index torn
        # for a while (a checkpoint found missing, then there again once later links are
        # written), and without its checkpoint the run would go on to round-off only.
        cps = f.get("checkpoints")
        checkpoint = None
        if bool(meta.attrs.get("checkpoints", False)) or (cps is not None and len(cps)):
            for n in reversed(good if cps is not None else []):
                try:
                    checkpoint = read_checkpoint(cps[n])
                except (KeyError, OSError, RuntimeError, ValueError):
                    continue
                good = good[: good.index(n) + 1]
                break
            else:
                sys.stderr.write(f"marangoni: {path}: no readable engine checkpoint with any good snapshot: "
                                 "the run continues from the last one to round-off, not bit for bit\n")
        last = steps[good[-1]]
        step, time = int(last.attrs["step"]), float(last.attrs["time"])
        fields = {k: np.asarray(last[k]) for k in last}
        run_state = json.loads(last.attrs["run_state"]) if "run_state" in last.attrs else None
        dropped = [n for n in names if int(steps[n].attrs["step"]) > step]
        droplets = _droplet_state(diag, step, time) if diag is not None and "droplets" in diag else None
        n_snap = int(np.asarray(fields["position"]).shape[0]) if "position" in fields else n_particles
        if n_snap != n_particles and not (grows and n_snap > n_particles):
            raise ValueError(f"{path}: n_particles: the snapshot at step {step} has {n_snap}, this scene has "
                             f"{n_particles}" + (" (only an inflow reserve may grow)" if n_snap > n_particles else ""))
        point = ResumePoint(step, time, fields, len(dropped), run_state, droplets, checkpoint)
        if check is not None:
            check(point)
        for n in dropped:
            del steps[n]
        if cps is not None:  # later ones, and any a crash left without their snapshot
            for n in [n for n in cps if n not in steps or int(n) > step]:
                del cps[n]
        if diag is not None and "step" in diag:
            _keep_rows(diag, int(np.count_nonzero(np.asarray(diag["step"]) <= step)))
        if droplets is not None:
            _truncate_droplets(diag, step, time)
        meta.attrs["failed"] = False
        meta.attrs["error"] = ""
        f.flush()
        xdmf = path.with_suffix(".xdmf")
        if xdmf.exists():
            write_xdmf(f, xdmf)
    return point


def _json_attr(meta: h5py.Group, key: str) -> dict[str, Any]:
    try:
        value = json.loads(meta.attrs.get(key, "{}") or "{}")
    except (json.JSONDecodeError, TypeError):
        return {}
    return value if isinstance(value, dict) else {}


def _keep_rows(g: h5py.Group, keep: int) -> None:
    """Cut every dataset of ``g`` to its first ``keep`` rows."""
    for k in g:
        if isinstance(g[k], h5py.Dataset) and g[k].shape[0] > keep:
            g[k].resize((keep,) + g[k].shape[1:])


def _droplet_state(diag: h5py.Group, step: int, time: float) -> dict[str, Any]:
    """The tracker's state at the snapshot ``step`` (read only): the droplets alive there,
    the pairs that touched and the ids that touched the wall up to ``time``, the next id."""
    series, events = _read_droplets(diag)
    alive: dict[int, dict[str, Any]] = {}
    max_id = -1
    for did, s in series.items():
        at = np.nonzero(np.asarray(s["step"]) == step)[0]
        if np.any(np.asarray(s["step"]) <= step):
            max_id = max(max_id, did)
        if len(at):
            alive[did] = {"centroid": np.asarray(s["centroid"][at[-1]]), "count": int(s["count"][at[-1]])}
    contacts: set[tuple[int, int]] = set()
    on_wall: set[int] = set()
    for e in events:
        if e.time > time * (1 + 1e-12):
            continue
        if e.kind == "contact":
            contacts.add(tuple(sorted(e.ids)))  # type: ignore[arg-type]
        elif e.kind == "wall_contact":
            on_wall.update(e.ids)
        max_id = max([max_id, *e.new_ids])
    return {"alive": alive, "contacts": contacts, "on_wall": on_wall, "next_id": max_id + 1}


def _truncate_droplets(diag: h5py.Group, step: int, time: float) -> None:
    """Cut the droplet series after ``step`` and the events after ``time``."""
    drops = diag["droplets"]
    for name in list(drops):
        keep = int(np.count_nonzero(np.asarray(drops[name]["step"]) <= step))
        if keep == 0:
            del drops[name]
        else:
            _keep_rows(drops[name], keep)
    ev = diag.get("events")
    if ev is not None and "time" in ev:
        _keep_rows(ev, int(np.count_nonzero(np.asarray(ev["time"]) <= time * (1 + 1e-12))))


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    return repr(o)


# --------------------------------------------------------------------------------------
# XDMF
# --------------------------------------------------------------------------------------

_XDMF_NUMBER = {
    "f": lambda it: ("Float", it),
    "i": lambda it: ("Int", it),
    "u": lambda it: ("UChar", 1) if it == 1 else ("UInt", it),
    "b": lambda it: ("UChar", 1),
}


def _number_type(dtype: np.dtype) -> tuple[str, int]:
    kind = dtype.kind
    if kind == "i" and dtype.itemsize == 1:
        return "Char", 1
    return _XDMF_NUMBER[kind](dtype.itemsize)


def _data_item(h5_name: str, ds: h5py.Dataset) -> str:
    number, precision = _number_type(ds.dtype)
    dims = " ".join(str(s) for s in ds.shape)
    return (
        f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" Format="HDF">'
        f"{escape(h5_name)}:{escape(ds.name)}</DataItem>"
    )


def _attribute(h5_name: str, key: str, ds: h5py.Dataset, n: int) -> list[str]:
    """An XDMF node attribute for a per-particle dataset (none for other shapes and types)."""
    if not isinstance(ds, h5py.Dataset) or ds.shape[:1] != (n,) or ds.dtype.kind not in "fiub":
        return []
    if ds.ndim == 1:
        kind = "Scalar"
    elif ds.ndim == 2 and ds.shape[1] in (2, 3):
        kind = "Vector"
    else:
        return []
    return [
        f'        <Attribute Name={quoteattr(key)} AttributeType="{kind}" Center="Node">',
        f"          {_data_item(h5_name, ds)}",
        "        </Attribute>",
    ]


def xdmf_text(f: h5py.File, h5_name: str) -> str:
    """XDMF 3 text for every step in the open run file ``f``; ``h5_name`` is how the
    XDMF file refers to the HDF5 file (a relative name: both live side by side)."""
    dim = int(f["meta"].attrs["dim"])
    geometry = "XY" if dim == 2 else "XYZ"
    lines = [
        '<?xml version="1.0" ?>',
        '<Xdmf Version="3.0" xmlns:xi="http://www.w3.org/2001/XInclude">',
        "  <Domain>",
        '    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">',
    ]
    steps = f["steps"]
    first = True
    for name in sorted(steps, key=int):
        g = steps[name]
        if "position" not in g:
            continue
        n = g["position"].shape[0]
        t = float(g.attrs["time"])
        lines += [
            f'      <Grid Name={quoteattr("step_" + name)} GridType="Uniform">',
            f'        <Time Value="{t!r}" />',
        ]
        topology = f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1"'
        if first:  # meshio reads the cells of the whole series from here, and only as data
            lines += [topology + ">",
                      f'          <DataItem Dimensions="{n} 1" NumberType="Int" Precision="4" Format="XML">'
                      + " ".join(map(str, range(n))) + "</DataItem>",
                      "        </Topology>"]
            first = False
        else:
            lines.append(topology + " />")
        lines += [
            f'        <Geometry GeometryType="{geometry}">',
            f"          {_data_item(h5_name, g['position'])}",
            "        </Geometry>",
        ]
        for key in sorted(g):  # position too: meshio's points are the first step's only
            lines += _attribute(h5_name, key, g[key], n)
        lines.append("      </Grid>")
    lines += ["    </Grid>", "  </Domain>", "</Xdmf>", ""]
    return "\n".join(lines)


def write_xdmf(h5: h5py.File | str | os.PathLike, xdmf_path: str | os.PathLike | None = None) -> Path:
    """(Re)write the XDMF sidecar of a run file; returns its path.  Written atomically."""
    if isinstance(h5, h5py.File):
        h5_path = Path(h5.filename)
        target = Path(xdmf_path) if xdmf_path is not None else h5_path.with_suffix(".xdmf")
        text = xdmf_text(h5, os.path.relpath(h5_path, target.parent))
    else:
        h5_path = Path(h5)
        target = Path(xdmf_path) if xdmf_path is not None else h5_path.with_suffix(".xdmf")
        with h5py.File(h5_path, "r") as f:
            text = xdmf_text(f, os.path.relpath(h5_path, target.parent))
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, target)
    return target


# --------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------


class Frame(dict):
    """One snapshot: field name -> numpy array, plus ``time``, ``step`` and ``failed``."""

    time: float
    step: int
    failed: bool

    def __init__(self, data: Mapping[str, np.ndarray], time: float, step: int, failed: bool = False) -> None:
        super().__init__(data)
        self.time = time
        self.step = step
        self.failed = failed

    @property
    def speed(self) -> np.ndarray:
        """|velocity| per particle."""
        return np.linalg.norm(self["velocity"], axis=1)


@dataclass
class Run:
    """A run file opened for reading (the file is opened per access, so a run that is
    still being written can be read)."""

    path: Path
    meta: dict[str, Any]
    steps: list[int]
    times: np.ndarray
    diagnostics: dict[str, np.ndarray]
    #: Droplet id -> series name -> array (time, centroid, ...) and the group attrs
    #: (phase, phase_name); empty without droplet tracking.
    droplets: dict[int, dict[str, Any]] = field(default_factory=dict)
    #: Droplet events in order (:class:`marangoni.diagnostics.Event`).
    events: list[Any] = field(default_factory=list)

    @property
    def dim(self) -> int:
        return int(self.meta["dim"])

    @property
    def failed(self) -> bool:
        return bool(self.meta.get("failed", False))

    def __len__(self) -> int:
        return len(self.steps)

    def frame(self, k: int = -1) -> Frame:
        """The k-th written snapshot (negative k counts from the end)."""
        step = self.steps[k]
        with h5py.File(self.path, "r") as f:
            g = f["steps"][step_name(step)]
            data = {key: g[key][()] for key in g}
            return Frame(data, float(g.attrs["time"]), int(g.attrs["step"]), bool(g.attrs.get("failed", False)))

    def frames(self) -> Iterator[Frame]:
        for k in range(len(self.steps)):
            yield self.frame(k)

    def __repr__(self) -> str:
        span = f"t = {self.times[0]:.4g} .. {self.times[-1]:.4g} s" if len(self.times) else "no steps"
        return f"Run({str(self.path)!r}, dim={self.dim}, n_particles={self.meta.get('n_particles')}, {len(self)} steps, {span})"


def _resolve(path: str | os.PathLike) -> Path:
    p = Path(path)
    if p.is_dir():
        found = sorted(p.glob("*.h5"))
        if len(found) != 1:
            raise FileNotFoundError(f"{p}: expected exactly one .h5 run file, found {[x.name for x in found]}")
        return found[0]
    if p.suffix == ".xdmf":
        p = p.with_suffix(".h5")
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such run file")
    return p


def load(path: str | os.PathLike) -> Run:
    """Open a run: an ``.h5`` file, its ``.xdmf`` sidecar, or a directory holding one run."""
    p = _resolve(path)
    guards.check_run_file(p)  # a truncated or foreign file: RunFileError, not h5py's OSError
    with h5py.File(p, "r") as f:
        if "meta" not in f or "steps" not in f:
            raise ValueError(f"{p}: not a marangoni run file (no /meta or /steps)")
        meta: dict[str, Any] = {}
        for key, value in f["meta"].attrs.items():
            if isinstance(value, bytes):
                value = value.decode()
            if isinstance(value, np.generic):
                value = value.item()
            if key in ("options", "run", "scene", "dimensionless") and isinstance(value, str):
                try:
                    value = json.loads(value) if value else {}
                except json.JSONDecodeError:
                    pass
            meta[key] = value
        names = sorted(f["steps"], key=int)
        steps = [int(f["steps"][n].attrs["step"]) for n in names]
        times = np.array([float(f["steps"][n].attrs["time"]) for n in names])
        diagnostics: dict[str, np.ndarray] = {}
        for key in f.get("diagnostics", {}):
            ds = f["diagnostics"][key]
            if not isinstance(ds, h5py.Dataset):
                continue
            if ds.dtype.kind == "O":
                diagnostics[key] = np.array(ds.asstr()[()], dtype=str)
            else:
                diagnostics[key] = ds[()]
        droplets, events = _read_droplets(f.get("diagnostics"))
    return Run(p, meta, steps, times, diagnostics, droplets, events)


def _read_droplets(d: h5py.Group | None) -> tuple[dict[int, dict[str, Any]], list[Any]]:
    from .diagnostics import Event

    droplets: dict[int, dict[str, Any]] = {}
    events: list[Any] = []
    if d is None:
        return droplets, events
    if "droplets" in d:
        for name in sorted(d["droplets"], key=int):
            g = d["droplets"][name]
            series: dict[str, Any] = {}
            for key, value in g.attrs.items():
                series[key] = value.item() if isinstance(value, np.generic) else value
            for key in g:
                series[key] = g[key][()]
            droplets[int(name)] = series
    if "events" in d and "time" in d["events"]:
        ev = d["events"]
        kinds = ev["kind"].asstr()[()]
        for t, tb, kind, ids, new_ids in zip(ev["time"][()], ev["time_before"][()], kinds, ev["ids"][()], ev["new_ids"][()]):
            events.append(Event(float(t), float(tb), str(kind), tuple(int(x) for x in ids), tuple(int(x) for x in new_ids)))
    return droplets, events
