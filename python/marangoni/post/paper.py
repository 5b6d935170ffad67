"""Figures and numbers of the paper's two cases, from a run file alone.

* a single tracked drop in a temperature field (``droplet-migration``, paper Figs 2-4):
  :func:`migration_summary` and :func:`save_migration_figures`;
* wall-bound drops in a channel (``microchannel-coalescence``, Figs 5-8):
  :func:`coalescence_summary` and :func:`save_coalescence_figures`.

Everything is computed from the stored frames (positions, velocities, temperature, phase,
surface delta), the droplet diagnostics and the run's /meta (dimensionless groups).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .plot import plot_frame, plot_outputs, plt

__all__ = ["migration_summary", "pole_temperature_difference", "interface_tension_gradient", "save_migration_figures",
           "coalescence_summary", "save_coalescence_figures", "paper_figures", "plot_run"]


def _groups(run: Any) -> dict[str, Any]:
    g = run.meta.get("dimensionless")
    return g if isinstance(g, dict) else {}


def _main_drop(run: Any) -> tuple[int, dict[str, Any]]:
    """The droplet series seen in the most frames (the migrating drop)."""
    if not run.droplets:
        raise ValueError(f"{run.path}: no droplet diagnostics (run with [simulation] track)")
    did = max(run.droplets, key=lambda k: len(run.droplets[k]["time"]))
    return did, run.droplets[did]


def migration_summary(run: Any) -> dict[str, Any]:
    """Migration velocity history of the tracked drop along the gradient (+ towards hot), its
    peak, and the 2D YGB reference velocity of the run's properties (at T_ref)."""
    g = _groups(run)
    _, d = _main_drop(run)
    t = np.asarray(d["time"], float)
    v = np.asarray(d["velocity"], float)[:, 1]
    y = np.asarray(d["centroid"], float)[:, 1]
    k = int(np.argmax(v))
    out = {"time": t, "velocity": v, "centroid_y": y, "peak_time": float(t[k]), "peak_velocity": float(v[k]),
           "final_velocity": float(v[-1]), "U_2D": g.get("U_2D"), "U_ref": g.get("U_ref"),
           "peak_is_interior": bool(0 < k < len(t) - 1), "displacement": float(y[-1] - y[0])}
    if g.get("U_2D"):
        out["peak_over_U_2D"] = out["peak_velocity"] / g["U_2D"]
    return out


def pole_temperature_difference(run: Any, radius_frac: float = 0.2) -> dict[str, np.ndarray]:
    """Temperature difference between the drop's hot and cold poles in every stored frame,
    and its ratio to the far-field difference G 2R across the drop (G = the run's imposed
    |grad T|, the migration axis +y).

    The Marangoni pull scales with this difference: a drop at large Ma carries cold fluid to
    its front, so the ratio falls below 1 while the far field stays linear, the "temperature
    difference decrease" behind the paper's velocity peak (§III.A, Fig. 4). Each pole's
    temperature is the mean over fluid particles of both phases within ``radius_frac`` R of
    c ± R e_y, c and R the drop's tracked centroid and equivalent radius."""
    g = _groups(run)
    _, d = _main_drop(run)
    G = float(g.get("gradient") or 0.0)
    t_d = np.asarray(d["time"], float)
    times, dT, R_last = [], [], math.nan
    for k, t in enumerate(run.times):
        if not len(t_d) or np.min(np.abs(t_d - t)) > 1e-12:
            continue
        frame = run.frame(k)
        if "temperature" not in frame:
            raise ValueError(f"{run.path}: the run stores no temperature")
        j = int(np.argmin(np.abs(t_d - t)))
        c = np.asarray(d["centroid"], float)[j]
        R = float(np.asarray(d["radius"], float)[j])
        x = np.asarray(frame["position"], float)
        fluid = np.asarray(frame["kind"]) == 0
        T = np.asarray(frame["temperature"], float)
        e = np.zeros(x.shape[1])
        e[1] = 1.0
        pole = [T[fluid & (np.linalg.norm(x - (c + s * R * e), axis=1) < radius_frac * R)] for s in (1.0, -1.0)]
        if min(len(p) for p in pole) == 0:
            continue
        times.append(float(t))
        dT.append(float(np.mean(pole[0]) - np.mean(pole[1])))
        R_last = R
    times_a, dT_a = np.asarray(times), np.asarray(dT)
    ratio = dT_a / (G * 2.0 * R_last) if G > 0 and len(dT_a) else np.full_like(dT_a, np.nan)
    return {"time": times_a, "dT": dT_a, "ratio": ratio}


def _drop_interface(frame: Any, phase: int, delta_frac: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    kind = np.asarray(frame["kind"])
    ph = np.asarray(frame["phase"])
    fluid = kind == 0
    drop = fluid & (ph == phase)
    delta = np.asarray(frame["surface_delta"], float) if "surface_delta" in frame else None
    if delta is None:
        raise ValueError("the run stores no surface_delta (needs an interface)")
    band = drop & (delta > delta_frac * np.max(delta[fluid]))
    return np.flatnonzero(drop), np.flatnonzero(band)


def interface_tension_gradient(frame: Any, groups: dict[str, Any], phase: int = 1, bins: int = 36) -> dict[str, Any]:
    """Tangential surface-tension gradient along the drop's interface against the polar angle.

    sigma(T) = sigma_0 + sigma_T (T - T_ref) on the interface band (the drop's particles with
    surface delta above 0.3 of its maximum); T is averaged in ``bins`` polar-angle bins
    (angle from the +y migration axis, positive towards +x) and d sigma / ds = sigma_T dT /
    (R d phi), differentiated around the circle.  ``symmetry_error`` = mean |g(phi) - g(-phi)|
    / mean |g|, with g taken along the direction from the cold to the hot pole on each side
    (mirror symmetry about the migration axis makes it zero)."""
    drop, band = _drop_interface(frame, phase)
    pos = np.asarray(frame["position"], float)
    m = np.asarray(frame["mass"], float)
    c = np.sum(m[drop, None] * pos[drop], axis=0) / m[drop].sum()
    rel = pos[band] - c
    phi = np.arctan2(rel[:, 0], rel[:, 1])  # 0 at the +y (hot) pole, +pi/2 at +x
    R = float(np.median(np.linalg.norm(rel, axis=1)))
    T = np.asarray(frame["temperature"], float)[band]
    edges = np.linspace(-math.pi, math.pi, bins + 1)
    idx = np.clip(np.digitize(phi, edges) - 1, 0, bins - 1)
    counts = np.bincount(idx, minlength=bins)
    Tb = np.bincount(idx, weights=T, minlength=bins) / np.maximum(counts, 1)
    if np.any(counts == 0):  # fill empty bins around the circle
        ok = counts > 0
        centres = 0.5 * (edges[:-1] + edges[1:])
        Tb = np.interp(centres, centres[ok], Tb[ok], period=2 * math.pi)
    centres = 0.5 * (edges[:-1] + edges[1:])
    dphi = edges[1] - edges[0]
    dT = (np.roll(Tb, -1) - np.roll(Tb, 1)) / (2 * dphi)
    sigma_T = float(groups.get("sigma_T", 0.0))
    grad = sigma_T * dT / R  # d sigma / ds along +phi (clockwise seen with y up, x right)
    # along the cold -> hot direction on each side: -e_phi on phi > 0, +e_phi on phi < 0
    towards_hot = np.where(centres > 0, -grad, grad)
    mirror = towards_hot[::-1]  # bin -phi
    scale = float(np.mean(np.abs(towards_hot)))
    sym = float(np.mean(np.abs(towards_hot - mirror)) / scale) if scale > 0 else math.nan
    sigma = float(groups.get("sigma", 0.0)) + sigma_T * (Tb - float(groups.get("T_ref", 0.0)))
    return {"angle_deg": np.degrees(centres), "gradient": grad, "towards_hot": towards_hot, "sigma": sigma,
            "temperature": Tb, "radius": R, "centre": c, "symmetry_error": sym, "time": float(frame.time)}


def _gridded(frames: list[Any], box: tuple[np.ndarray, np.ndarray], n: int, refs: list[np.ndarray],
             origins: list[np.ndarray]) -> tuple[np.ndarray, ...]:
    """Fluid velocity (minus each frame's ``refs`` entry) averaged on an n x m grid of cells over
    ``box`` and over all ``frames``, positions taken relative to each frame's ``origins`` entry."""
    pos = np.concatenate([np.asarray(f["position"], float) - o for f, o in zip(frames, origins)])
    vel = np.concatenate([np.asarray(f["velocity"], float) - r for f, r in zip(frames, refs)])
    fluid = np.concatenate([np.asarray(f["kind"]) == 0 for f in frames])
    lo, hi = box
    nx = n
    ny = max(int(round(n * (hi[1] - lo[1]) / (hi[0] - lo[0]))), 2)
    ix = np.floor((pos[fluid, 0] - lo[0]) / (hi[0] - lo[0]) * nx).astype(int)
    iy = np.floor((pos[fluid, 1] - lo[1]) / (hi[1] - lo[1]) * ny).astype(int)
    ok = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    flat = iy[ok] * nx + ix[ok]
    cnt = np.bincount(flat, minlength=nx * ny)
    u = np.bincount(flat, weights=vel[fluid][ok, 0], minlength=nx * ny) / np.maximum(cnt, 1)
    w = np.bincount(flat, weights=vel[fluid][ok, 1], minlength=nx * ny) / np.maximum(cnt, 1)
    xs = lo[0] + (np.arange(nx) + 0.5) * (hi[0] - lo[0]) / nx
    ys = lo[1] + (np.arange(ny) + 0.5) * (hi[1] - lo[1]) / ny
    return xs, ys, u.reshape(ny, nx), w.reshape(ny, nx), cnt.reshape(ny, nx)


def _nearest_frame(run: Any, t: float) -> int:
    return int(np.argmin(np.abs(np.asarray(run.times) - t)))


def _fluid_box(frame: Any) -> tuple[np.ndarray, np.ndarray]:
    pos = np.asarray(frame["position"], float)
    fluid = np.asarray(frame["kind"]) == 0
    return pos[fluid].min(axis=0), pos[fluid].max(axis=0)


def _names(run: Any) -> list[str] | None:
    options = run.meta.get("options")
    return [f.get("name", "") for f in options.get("fluids", [])] if isinstance(options, dict) else None


def _vectors(ax: Any, frames: list[Any], box: tuple[np.ndarray, np.ndarray], n: int, refs: list[np.ndarray],
             streamlines: bool = False, phase_outline: int | None = None, origins: list[Any] | None = None) -> None:
    """Velocity vectors (and streamlines) of ``frames`` averaged on a grid (:func:`_gridded`);
    ``origins`` default to 0, the outline is the last frame's."""
    origins = origins if origins is not None else [np.zeros(2)] * len(frames)
    xs, ys, u, w, cnt = _gridded(frames, box, n, refs, origins)
    full = cnt > 0
    ax.quiver(*np.meshgrid(xs, ys), np.where(full, u, np.nan), np.where(full, w, np.nan), color="k",
              angles="xy", scale_units="xy", pivot="mid", width=0.003)
    if streamlines:
        ax.streamplot(xs, ys, np.where(full, u, 0.0), np.where(full, w, 0.0), color="tab:blue", density=1.2,
                      linewidth=0.7, arrowsize=0.7)
    if phase_outline is not None:
        last = frames[-1]
        pos = np.asarray(last["position"], float) - origins[-1]
        sel = (np.asarray(last["kind"]) == 0) & (np.asarray(last["phase"]) == phase_outline)
        ax.scatter(pos[sel, 0], pos[sel, 1], s=2, c="tab:red", alpha=0.25, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlim(box[0][0], box[1][0])
    ax.set_ylim(box[0][1], box[1][1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def save_migration_figures(run: Any, target: Path, fig2_time: float = 4.0, fig2_window: float = 0.5) -> list[Path]:
    """Figs 2-4 analogues of a drop-migration run: ``<run>_fig2_velocity.png`` (lab-frame
    velocity vectors near ``fig2_time``, or the last frame, and drop-frame streamlines averaged
    over the frames of the ``fig2_window`` seconds before it),
    ``<run>_fig3_tension_gradient.png``, ``<run>_fig4_migration.png`` (velocity against time
    beside the 2D YGB line, and the temperature field)."""
    g = _groups(run)
    stem = run.path.stem
    written = []
    did, d = _main_drop(run)
    phase = int(d.get("phase", 1))
    s = migration_summary(run)
    k = _nearest_frame(run, fig2_time)
    frame = run.frame(k)
    dt_d = np.asarray(d["time"], float)
    v_drop = np.asarray(d["velocity"], float)[int(np.argmin(np.abs(dt_d - frame.time)))]
    R = float(g.get("R") or 1.0)
    c = np.asarray(d["centroid"], float)[int(np.argmin(np.abs(dt_d - frame.time)))]
    box = (c - 2.0 * R, c + 2.0 * R)
    lo, hi = _fluid_box(frame)
    box = (np.maximum(box[0], lo), np.minimum(box[1], hi))

    fig, axs = plt.subplots(1, 2, figsize=(11, 5))
    _vectors(axs[0], [frame], box, 20, [np.zeros(2)], phase_outline=phase)
    axs[0].set_title(f"lab frame, t = {frame.time:.3g} s")
    # The drop-frame flow is quasi-steady over a few frames and the particle-scale noise is not,
    # so the streamlines average the frames of the last fig2_window seconds, centred on the drop.
    window = [j for j in range(len(run.times)) if frame.time - fig2_window - 1e-12 <= run.times[j] <= frame.time]
    rows = [int(np.argmin(np.abs(dt_d - run.times[j]))) for j in window]
    centres = [np.asarray(d["centroid"], float)[r] for r in rows]
    refs = [np.asarray(d["velocity"], float)[r] for r in rows]
    frames = [run.frame(j) for j in window]
    _vectors(axs[1], frames, (box[0] - c, box[1] - c), 20, refs, streamlines=True,
             phase_outline=phase, origins=centres)
    for axis in (axs[1].xaxis, axs[1].yaxis):
        axis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v / R:.3g}"))
    axs[1].set_xlabel("(x - x_drop) / R")
    axs[1].set_ylabel("(y - y_drop) / R")
    axs[1].set_title(f"drop frame, mean of {len(window)} frames over t = {run.times[window[0]]:.3g}-{frame.time:.3g} s")
    fig.suptitle("Fig. 2 analogue: velocity in and around the drop")
    fig.tight_layout()
    written.append(target / f"{stem}_fig2_velocity.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    # the same window as the streamlines: the band's temperature noise is per frame
    tgs = [interface_tension_gradient(f, g, phase=phase, bins=18) for f in frames]
    toward = np.mean([t["towards_hot"] for t in tgs], axis=0)
    scale = float(np.mean(np.abs(toward)))
    asym = float(np.mean(np.abs(toward - toward[::-1])) / scale) if scale > 0 else math.nan
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(tgs[0]["angle_deg"], toward, "o-", ms=3, label="d sigma / ds, cold -> hot pole")
    ax.plot(-tgs[0]["angle_deg"], toward, "--", lw=0.8, label="mirrored about the y axis")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("polar angle from the +y (hot) pole [deg]")
    ax.set_ylabel("surface-tension gradient [N/m^2]")
    ax.set_title(f"Fig. 3 analogue, mean of {len(tgs)} frames over t = {run.times[window[0]]:.3g}-{frame.time:.3g} s:"
                 f" asymmetry {100 * asym:.1f} %", fontsize=10)
    ax.legend(frameon=False, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    written.append(target / f"{stem}_fig3_tension_gradient.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.4, 1]})
    ax = axs[0]
    ax.plot(s["time"], 1e3 * s["velocity"], "o-", ms=3, label="SPH (drop centroid velocity)")
    if s["U_2D"]:
        ax.axhline(1e3 * s["U_2D"], color="tab:red", ls="--", label=f"2D YGB {1e3 * s['U_2D']:.3g} mm/s")
    ax.plot([s["peak_time"]], [1e3 * s["peak_velocity"]], "k*", ms=10,
            label=f"peak {1e3 * s['peak_velocity']:.3g} mm/s at t = {s['peak_time']:.3g} s")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("migration velocity [mm/s]")
    ax.set_title("Fig. 4 analogue: migration velocity")
    ax.legend(frameon=False, fontsize=8)
    ax.grid(alpha=0.3)
    if "temperature" in run.frame(-1) and g.get("gradient"):
        pt = pole_temperature_difference(run)
        tw = ax.twinx()
        tw.plot(pt["time"], pt["ratio"], "-", color="tab:green", lw=1.2)
        tw.set_ylabel("pole temperature difference / (G 2R)", color="tab:green")
        tw.set_ylim(0.0, 1.1)
        ax.set_zorder(tw.get_zorder() + 1)
        ax.patch.set_visible(False)
    plot_frame(run.frame(-1), axs[1], field="temperature", cmap="coolwarm")
    fig.tight_layout()
    written.append(target / f"{stem}_fig4_migration.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)
    return written


# ---------------------------------------------------------------------------------------
# wall-bound drops in a channel
# ---------------------------------------------------------------------------------------


def coalescence_summary(run: Any) -> dict[str, Any]:
    """Contact and coalescence times from the droplet events, and the final drops' sizes,
    aspect ratios (width / height of the particle cloud) and fitted contact angles."""
    first = {kind: next((e for e in run.events if e.kind == kind), None) for kind in ("contact", "coalescence")}
    out: dict[str, Any] = {}
    for kind, e in first.items():
        out[f"{kind}_time"] = None if e is None else float(e.time)
        out[f"{kind}_after"] = None if e is None else float(e.time_before)
    out["t_end"] = float(run.times[-1]) if len(run.times) else None
    frame = run.frame(-1)
    pos = np.asarray(frame["position"], float)
    fluid = np.asarray(frame["kind"]) == 0
    drops = []
    last = float(run.times[-1])
    for did, d in run.droplets.items():
        t = np.asarray(d["time"], float)
        if not len(t) or abs(t[-1] - last) > 1e-12:
            continue
        row = {"id": did, "contact_angle": float(np.asarray(d["contact_angle"])[-1]),
               "centroid": np.asarray(d["centroid"])[-1].tolist(), "wall_contact": bool(np.asarray(d["wall_contact"])[-1])}
        drops.append(row)
    out["final_drops"] = drops
    # aspect ratio of each drop-phase cluster from the final frame's tracked centroids
    ph = np.asarray(frame["phase"])
    sel = fluid & (ph != 0)
    if np.any(sel):
        p = pos[sel]
        out["drop_phase_width"] = float(np.ptp(p[:, 0]))
        out["drop_phase_height"] = float(np.ptp(p[:, 1]))
    out["wall_crossings"] = wall_crossings(run)
    return out


def wall_crossings(run: Any) -> int:
    """Fluid particles outside the channel's fluid box (beyond the wall surfaces) in any frame."""
    scene = run.meta.get("scene")
    if not isinstance(scene, dict) or "domain_min" not in scene:
        return 0
    lo, hi = np.asarray(scene["domain_min"], float), np.asarray(scene["domain_max"], float)
    walls = {w.get("side") for w in scene.get("walls", []) if isinstance(w, dict)}
    n = 0
    for fr in run.frames():
        pos = np.asarray(fr["position"], float)
        fluid = np.asarray(fr["kind"]) == 0
        y = pos[fluid, 1]
        if "bottom" in walls:
            n += int(np.sum(y < lo[1]))
        if "top" in walls:
            n += int(np.sum(y > hi[1]))
    return n


def save_coalescence_figures(run: Any, target: Path, times: tuple[float, ...] = (0.0, 0.6, 1.2, 1.6)) -> list[Path]:
    """Figs 5-8 analogues: ``<run>_snapshots.png`` (particles by phase and by temperature at
    ``times``, or at evenly spaced frames of a shorter run) and ``<run>_vectors.png`` (velocity
    vectors at the first contact or coalescence, or mid-run without one, and at the end)."""
    stem = run.path.stem
    names = _names(run)
    written = []
    span = float(run.times[-1])
    if span < max(times) - 1e-9:  # a short window: four frames across it
        times = tuple(np.linspace(0.0, span, 4))
    ks = sorted({_nearest_frame(run, t) for t in times})
    fig, axs = plt.subplots(2, len(ks), figsize=(4.2 * len(ks), 4.2), squeeze=False)
    for j, k in enumerate(ks):
        fr = run.frame(k)
        plot_frame(fr, axs[0, j], field="phase", phase_names=names, colorbar=(j == len(ks) - 1))
        plot_frame(fr, axs[1, j], field="temperature", cmap="coolwarm", colorbar=(j == len(ks) - 1))
    fig.suptitle("Figs 5-7 analogue: particles by phase (top) and temperature (bottom)")
    fig.tight_layout()
    written.append(target / f"{stem}_snapshots.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # drops that touch and merge between two outputs leave a coalescence without a contact
    contact = next((e for e in run.events if e.kind in ("contact", "coalescence")), None)
    t_first = contact.time if contact is not None else 0.5 * span
    fig, axs = plt.subplots(1, 2, figsize=(12, 3.6))
    for ax, t, label in ((axs[0], t_first, f"first {contact.kind}" if contact is not None else "mid-run (no contact)"),
                         (axs[1], span, "end")):
        fr = run.frame(_nearest_frame(run, t))
        _vectors(ax, [fr], _fluid_box(fr), 44, [np.zeros(2)], phase_outline=1)
        ax.set_title(f"Fig. 8 analogue, {label}: t = {fr.time:.3g} s")
    fig.tight_layout()
    written.append(target / f"{stem}_vectors.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written


def paper_figures(run: Any, target: Path) -> list[Path]:
    """The paper-case figures a run supports: wall-bound tracked drops -> Figs 5-8 analogues;
    one tracked drop with a temperature field -> Figs 2-4 analogues; else none."""
    if not run.droplets or not len(run):
        return []
    frame = run.frame(0)
    if "temperature" not in frame or "surface_delta" not in frame:
        return []
    opts = run.meta.get("run") if isinstance(run.meta.get("run"), dict) else {}
    if opts.get("track_wall"):
        return save_coalescence_figures(run, target)
    return save_migration_figures(run, target)


def plot_run(path: Any, field: str | None = None, out_dir: Any = None) -> list[Path]:
    """:func:`marangoni.post.plot.plot_outputs` and the paper-case figures the run supports
    (what ``marangoni run`` and ``marangoni plot RUN`` write)."""
    from ..io import load

    written = plot_outputs(path, field=field, out_dir=out_dir)
    run = load(path)
    target = Path(out_dir) if out_dir is not None else run.path.parent
    return written + paper_figures(run, target)
