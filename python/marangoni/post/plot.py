"""Figures of particle snapshots and diagnostics.

Uses matplotlib's non-interactive Agg backend, so plots work without a display.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["PHASE_COLOURS", "fluid_phases", "plot_frame", "plot_diagnostics", "save_frame", "save_diagnostics", "plot_outputs", "frame_dx"]

_LABELS = {
    "speed": "|v| [m/s]",
    "pressure": "p [Pa]",
    "density": "rho [kg/m^3]",
    "temperature": "T [K]",
    "phase": "phase",
    "kind": "kind (0 fluid, 1 wall, 2 inlet, 3 outlet, 4 parked)",
    "mass": "m [kg]",
    "h": "h [m]",
}


def frame_dx(frame: Mapping[str, np.ndarray]) -> float:
    """Particle spacing estimated from mass and density: dx = (m / rho)^(1/D)."""
    d = frame["position"].shape[1]
    with np.errstate(divide="ignore", invalid="ignore"):  # reserve slots carry rho = 0
        vol = np.asarray(frame["mass"], float) / np.asarray(frame["density"], float)
    vol = vol[np.isfinite(vol) & (vol > 0)]
    return float(np.median(vol) ** (1.0 / d)) if len(vol) else 1.0


def _values(frame: Mapping[str, np.ndarray], field: str) -> np.ndarray:
    if field == "speed":
        return np.linalg.norm(frame["velocity"], axis=1)
    if field not in frame:
        raise ValueError(f"field = {field!r}: must be 'speed' or one of {', '.join(sorted(frame))}")
    v = np.asarray(frame[field])
    if v.ndim == 2:
        return np.linalg.norm(v, axis=1)
    return v.astype(float)


#: Colours of the fluid phases (phase 0 first) when plotting by phase.
PHASE_COLOURS = ("#9ecae1", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22")


def fluid_phases(frame: Mapping[str, np.ndarray]) -> np.ndarray:
    """The distinct phase indices of the fluid particles of a frame."""
    kind = np.asarray(frame.get("kind", np.zeros(len(frame["position"]), np.uint8)))
    if "phase" not in frame:
        return np.zeros(1, dtype=np.int64)
    return np.unique(np.asarray(frame["phase"])[kind == 0])


def plot_frame(
    frame: Mapping[str, np.ndarray],
    ax: Any = None,
    field: str = "speed",
    dx: float | None = None,
    show_walls: bool = True,
    cmap: str = "viridis",
    colorbar: bool = True,
    phase_names: list[str] | None = None,
) -> Any:
    """Scatter the particles of one snapshot coloured by ``field``; returns the artist.

    ``field`` is ``"speed"`` (|v|) or any stored field (vectors are shown as magnitude).
    ``"phase"`` uses one flat colour per fluid phase (:data:`PHASE_COLOURS`) with a legend
    naming the fluids (``phase_names``, indexed by phase) instead of a colour bar.
    Marker size follows the particle spacing ``dx`` (estimated from mass and density when
    not given), aspect ratio is equal, walls are grey.  3D frames show the particles
    within one dx of the mid-plane of the second axis (an x-z slice).
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    pos = np.asarray(frame["position"], float)
    dim = pos.shape[1]
    dx = dx or frame_dx(frame)
    values = _values(frame, field)
    kind = np.asarray(frame.get("kind", np.zeros(len(pos), np.uint8)))
    sel = np.ones(len(pos), bool)
    axes = (0, 1)
    if dim == 3:
        mid = 0.5 * (np.nanmin(pos[:, 1]) + np.nanmax(pos[:, 1]))
        sel = np.abs(pos[:, 1] - mid) <= dx
        axes = (0, 2)
    xy = pos[:, axes]
    finite = np.all(np.isfinite(xy), axis=1)
    fluid = sel & finite & (kind == 0)
    walls = sel & finite & (kind == 1)
    # Inflow/outflow buffer particles are drawn pale; parked slots (kind 4) not at all.
    buffers = sel & finite & ((kind == 2) | (kind == 3))
    shown = fluid | walls | buffers
    pts = xy[shown] if np.any(shown) else np.zeros((1, 2))
    lo, hi = pts.min(axis=0) - dx, pts.max(axis=0) + dx
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    fig = ax.figure
    artists = []
    if show_walls and np.any(walls):
        artists.append(ax.scatter(xy[walls, 0], xy[walls, 1], c="0.6", marker="s", linewidths=0))
    if show_walls and np.any(buffers):
        artists.append(ax.scatter(xy[buffers, 0], xy[buffers, 1], c="0.85", marker="o", linewidths=0))
    if field == "phase":
        from matplotlib.colors import BoundaryNorm, ListedColormap
        from matplotlib.patches import Patch

        n_col = max(int(np.max(values[fluid], initial=0)) + 1, 1)
        colours = [PHASE_COLOURS[k % len(PHASE_COLOURS)] for k in range(n_col)]
        art = ax.scatter(xy[fluid, 0], xy[fluid, 1], c=values[fluid], cmap=ListedColormap(colours),
                         norm=BoundaryNorm(np.arange(n_col + 1) - 0.5, n_col), marker="o", linewidths=0)
        artists.append(art)
        if colorbar:
            present = sorted(int(k) for k in np.unique(values[fluid]))
            names = phase_names or []
            handles = [Patch(color=colours[k], label=names[k] if k < len(names) else f"phase {k}") for k in present]
            ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    else:
        art = ax.scatter(xy[fluid, 0], xy[fluid, 1], c=values[fluid], cmap=cmap, marker="o", linewidths=0)
        artists.append(art)
        if colorbar:
            fig.colorbar(art, ax=ax, label=_LABELS.get(field, field), shrink=0.85)
    # marker area in points^2 so that markers roughly tile the lattice (after the colourbar
    # has taken its share of the figure)
    bbox = ax.get_window_extent().transformed(fig.dpi_scale_trans.inverted())
    span = np.maximum(hi - lo, 1e-300)
    pts_per_m = min(bbox.width * 72.0 / span[0], bbox.height * 72.0 / span[1])
    size = max((0.9 * dx * pts_per_m) ** 2, 0.05)
    for a in artists:
        a.set_sizes([size])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]" if dim == 3 else "y [m]")
    t = getattr(frame, "time", None)
    if t is not None:
        title = f"t = {t:.4g} s"
        if getattr(frame, "failed", False):
            title += "  (FAILED)"
        ax.set_title(title)
    return art


def plot_diagnostics(run: Any, fig: Any = None) -> Any:
    """Kinetic energy, max speed, density variation and dt against time; returns the figure.

    ``run`` is a :class:`marangoni.io.Run` or a mapping of diagnostic arrays.
    """
    diag = run.diagnostics if hasattr(run, "diagnostics") else run
    if fig is None:
        fig = plt.figure(figsize=(9, 6))
    t = np.asarray(diag.get("time", []), float)
    panels = [
        ("kinetic_energy", "kinetic energy [J]"),
        ("max_speed", "max |v| [m/s]"),
        ("density_variation", "density variation"),
        ("dt", "dt [s]"),
    ]
    axs = fig.subplots(2, 2, sharex=True)
    for ax, (key, label) in zip(axs.flat, panels):
        if key in diag and len(t):
            ax.plot(t, np.asarray(diag[key], float), marker=".", ms=3)
        else:
            ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axs[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def save_frame(frame: Mapping[str, np.ndarray], path: str | os.PathLike, field: str = "speed", dx: float | None = None,
               phase_names: list[str] | None = None) -> Path:
    """Write a PNG of one snapshot."""
    fig, ax = plt.subplots(figsize=(7, 5))
    plot_frame(frame, ax, field=field, dx=dx, phase_names=phase_names)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return Path(path)


def save_diagnostics(run: Any, path: str | os.PathLike) -> Path:
    """Write a PNG of the diagnostics time series."""
    fig = plot_diagnostics(run)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def plot_outputs(path: str | os.PathLike, field: str | None = None, out_dir: str | os.PathLike | None = None) -> list[Path]:
    """PNGs of a run's last frame and diagnostics: ``<run>.png`` and ``<run>_diagnostics.png``.

    ``field`` colours ``<run>.png``; by default it is ``"phase"`` when the fluid holds more
    than one phase (a speed plot ``<run>_speed.png`` is then written too) and ``"speed"``
    otherwise.  ``path`` is a run file or a directory holding one; the PNGs go next to the
    run file unless ``out_dir`` is given.
    """
    from ..io import load

    run = load(path)
    target = Path(out_dir) if out_dir is not None else run.path.parent
    target.mkdir(parents=True, exist_ok=True)
    written = []
    if len(run):
        dx = None
        scene = run.meta.get("scene")
        if isinstance(scene, dict) and scene.get("dx"):
            dx = float(scene["dx"])
        frame = run.frame(-1)
        options = run.meta.get("options")
        names = [f.get("name", "") for f in options.get("fluids", [])] if isinstance(options, dict) else None
        auto = field is None
        if auto:
            field = "phase" if len(fluid_phases(frame)) > 1 else "speed"
        written.append(save_frame(frame, target / f"{run.path.stem}.png", field=field, dx=dx, phase_names=names))
        if auto and field == "phase":
            written.append(save_frame(frame, target / f"{run.path.stem}_speed.png", field="speed", dx=dx))
    written.append(save_diagnostics(run, target / f"{run.path.stem}_diagnostics.png"))
    return written
