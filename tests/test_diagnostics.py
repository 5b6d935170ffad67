"""Droplet diagnostics (diagnostics.py) on synthetic lattices, the HDF5 round trip of the
droplet series and events, and one short engine run.

Lattices are cell-centred with dx = 1: a disk of radius R holds the sites within R of its
centre, so areas, centroids and fitted circles carry lattice errors of a fraction of dx,
which set the tolerances below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import marangoni as mg
from marangoni import diagnostics as D
from marangoni.io import RunWriter


def lattice(nx: int, ny: int, x0: float = 0.0, y0: float = 0.0) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([x0 + i.ravel() + 0.5, y0 + j.ravel() + 0.5], axis=1)


def disk_sites(radius: float) -> np.ndarray:
    """Lattice sites of a disk of ``radius`` centred on a lattice vertex at the origin."""
    n = int(math.ceil(radius)) + 1
    p = lattice(2 * n, 2 * n, -n, -n)
    return p[np.linalg.norm(p, axis=1) < radius]


# --------------------------------------------------------------------------------------
# Identification and properties
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("center", [(40.0, 40.0), (40.3, 39.6), (39.77, 40.41)])
def test_disk_area_radius_centroid_velocity(center):
    rng = np.random.default_rng(3)
    p = lattice(80, 80)
    R = 20.0
    inside = np.linalg.norm(p - center, axis=1) < R
    phase = inside.astype(np.uint32)
    kind = np.zeros(len(p), np.uint8)
    mass = rng.uniform(0.5, 1.5, len(p))
    density = mass.copy()  # m / rho = 1 = dx^2 per site, with uneven masses
    velocity = rng.normal(size=(len(p), 2))
    drops = D.find_droplets(p, phase, kind, 1, velocity=velocity, mass=mass, density=density)
    assert len(drops) == 1
    d = drops[0]
    assert d.count == inside.sum() and d.phase == 1
    # lattice-site count of a disk: within 1 % of pi R^2 at R = 20 dx (measured <= 0.3 %)
    assert d.area == pytest.approx(math.pi * R * R, rel=0.01)
    assert d.radius == pytest.approx(R, rel=0.005)
    equal = D.find_droplets(p, phase, kind, 1, dx=1.0)[0]  # equal masses: the sites' centroid
    assert np.linalg.norm(equal.centroid - center) < 0.1  # lattice asymmetry < 0.1 dx
    np.testing.assert_allclose(d.centroid, np.average(p[inside], axis=0, weights=mass[inside]), atol=1e-12)
    np.testing.assert_allclose(d.velocity, np.average(velocity[inside], axis=0, weights=mass[inside]), atol=1e-12)


def test_ball_volume_and_radius_3d():
    n = 24
    i, j, k = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    p = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) + 0.5
    R = 8.0
    inside = np.linalg.norm(p - 12.2, axis=1) < R
    drops = D.find_droplets(p, inside.astype(int), np.zeros(len(p), int), 1, dx=1.0)
    assert len(drops) == 1 and drops[0].count == inside.sum()
    assert drops[0].area == pytest.approx(4.0 / 3.0 * math.pi * R**3, rel=0.02)
    assert drops[0].radius == pytest.approx(R, rel=0.01)


def test_two_phases_walls_and_strays_are_not_droplets():
    p = lattice(60, 30)
    phase = np.zeros(len(p), int)
    kind = np.zeros(len(p), int)
    phase[np.linalg.norm(p - (15, 15), axis=1) < 8] = 1
    phase[np.linalg.norm(p - (45, 15), axis=1) < 8] = 2
    phase[np.argmin(np.linalg.norm(p - (30.5, 28.5), axis=1))] = 1  # one stray particle
    kind[p[:, 1] < 2] = 1  # a "wall" band of phase 0
    drops = D.find_droplets(p, phase, kind, [1, 2], dx=1.0)
    assert sorted(d.phase for d in drops) == [1, 2]
    assert D.find_droplets(p, phase, kind, 1, dx=1.0, min_particles=1)[-1].count == 1
    assert len(D.find_droplets(p, phase, kind, 0, dx=1.0)) == 1  # the outer phase, walls left out
    assert np.all(kind[D.find_droplets(p, phase, kind, 0, dx=1.0)[0].indices] == 0)


def test_periodic_droplet_across_the_boundary():
    p = lattice(60, 40)
    box = dict(periodic=[True, False], box_min=[0, 0], box_max=[60, 40])
    dxp = p[:, 0] - 1.0
    dxp -= 60 * np.round(dxp / 60)
    inside = np.hypot(dxp, p[:, 1] - 20.0) < 8.0
    phase = inside.astype(int)
    kind = np.zeros(len(p), int)
    drops = D.find_droplets(p, phase, kind, 1, dx=1.0, **box)
    assert len(drops) == 1 and drops[0].count == inside.sum()
    # centroid next to the boundary (x = 1 dx), not at the mean x of the two halves (~30)
    cx = drops[0].centroid[0]
    assert min(abs(cx - 1.0), abs(cx - 61.0)) < 0.1 and abs(drops[0].centroid[1] - 20.0) < 0.1
    assert drops[0].radius == pytest.approx(8.0, rel=0.02)
    assert len(D.find_droplets(p, phase, kind, 1, dx=1.0)) == 2  # without periodicity: two halves


def test_neighbour_pairs_match_brute_force():
    rng = np.random.default_rng(0)
    p = rng.random((400, 2)) * [10.0, 6.0]
    i, j, d = D.neighbour_pairs(p, 0.7, periodic=[True, False], box_min=[0, 0], box_max=[10, 6])
    got = set(zip(i.tolist(), j.tolist()))
    delta = p[None, :, :] - p[:, None, :]
    delta[..., 0] -= 10.0 * np.round(delta[..., 0] / 10.0)
    near = np.linalg.norm(delta, axis=2) < 0.7
    want = {(a, b) for a, b in zip(*np.nonzero(near)) if a < b}
    assert got == want
    np.testing.assert_allclose(d, delta[i, j])


# --------------------------------------------------------------------------------------
# Tracking and events
# --------------------------------------------------------------------------------------


def two_disk_frame(distance: float, R: float = 8.0) -> dict[str, np.ndarray]:
    """Disk A at the origin, disk B (same particles, translated) ``distance`` along x:
    the nearest particles of the two are ``distance - 2 (R - 0.5)`` apart (R = 8: d - 15)."""
    a = disk_sites(R)
    p = np.vstack([a + (20.0, 20.0), a + (20.0 + distance, 20.0)])
    n = len(a)
    v = np.zeros_like(p)
    v[:n, 0], v[n:, 0] = 1.0, -3.0
    return {"position": p, "velocity": v, "mass": np.ones(2 * n), "density": np.ones(2 * n),
            "phase": np.ones(2 * n, int), "kind": np.zeros(2 * n, int)}


def test_tracking_contact_coalescence_and_breakup():
    tr = D.DropletTracker(1, dx=1.0)  # link 1.5, contact 2.6
    # gaps 5 (apart), 2 (contact: < 2.6 but not linked), 1 (one droplet), 5 (apart again)
    frames = [(0.0, 20.0), (1.0, 19.0), (2.0, 17.0), (3.0, 16.0), (4.0, 20.0)]
    found = [tr.update(t, k, two_disk_frame(dist)) for k, (t, dist) in enumerate(frames)]
    assert [len(f.droplets) for f in found] == [2, 2, 2, 1, 2]
    assert [d.id for d in found[0].droplets] == [0, 1] and [d.id for d in found[2].droplets] == [0, 1]
    kinds = [(e.time, e.kind, e.ids, e.new_ids) for e in tr.events]
    assert kinds == [(2.0, "contact", (0, 1), ()), (3.0, "coalescence", (0, 1), (2,)),
                     (4.0, "breakup", (2,), (3, 4))]
    assert tr.events[1].time_before == 2.0
    merged = found[3].droplets[0]
    assert merged.count == 2 * len(disk_sites(8.0))
    np.testing.assert_allclose(merged.velocity, [-1.0, 0.0])  # (1 - 3) / 2: equal masses
    assert tr.arrays(0)["time"].tolist() == [0.0, 1.0, 2.0] and tr.arrays(2)["time"].tolist() == [3.0]
    assert tr.update(4.0, 4, two_disk_frame(99.0)) is found[-1]  # same step: no new analysis


def test_tracker_wall_contact_and_appear_vanish():
    wall = lattice(40, 3, 0, -3)
    fluid = lattice(40, 30)
    p = np.vstack([fluid, wall])
    kind = np.r_[np.zeros(len(fluid), int), np.ones(len(wall), int)]
    tr = D.DropletTracker(1, dx=1.0, wall="bottom")

    def frame(cy: float | None) -> dict[str, np.ndarray]:
        phase = np.zeros(len(p), int)
        if cy is not None:
            phase[(np.linalg.norm(p - (20.0, cy), axis=1) < 6.0) & (kind == 0)] = 1
        return {"position": p, "phase": phase, "kind": kind}

    f0 = tr.update(0.0, 0, frame(20.0))
    f1 = tr.update(0.5, 1, frame(5.0))  # no particle in common with frame 0: a new id
    assert f0.droplets[0].cap is None and not f0.droplets[0].wall_contact
    assert f1.droplets[0].wall_contact and f1.droplets[0].cap is not None
    # centre 5 above the wall, radius 6: theta = arccos(-5/6) = 146 deg
    assert f1.droplets[0].cap.theta_deg == pytest.approx(math.degrees(math.acos(-5 / 6)), abs=3.0)
    tr.update(1.0, 2, frame(None))
    assert [(e.kind, e.ids, e.new_ids) for e in tr.events] == [
        ("vanish", (0,), ()), ("appear", (), (1,)), ("wall_contact", (1,), ()), ("vanish", (1,), ())]


# --------------------------------------------------------------------------------------
# Cap fit and contact angle
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("theta", [30.0, 60.0, 90.0, 120.0, 150.0])
def test_fit_cap_on_exact_arcs(theta):
    R, x0 = 3.0, 1.5
    yc = -R * math.cos(math.radians(theta))
    phi = np.linspace(-math.pi / 2 + math.radians(theta) - 0.05, 3 * math.pi / 2 - math.radians(theta), 40)
    phi = phi[np.sin(phi) * R + yc > 0.1]
    pts = np.stack([x0 + R * np.cos(phi), yc + R * np.sin(phi)], axis=1)
    fit = D.fit_cap(pts, (0.0, 0.0), (0.0, 2.0))
    assert fit.theta_deg == pytest.approx(theta, abs=1e-6)
    assert fit.radius == pytest.approx(R, rel=1e-9) and fit.spread < 1e-9
    np.testing.assert_allclose(fit.contact_points[:, 0], x0 + np.array([-1, 1]) * R * math.sin(math.radians(theta)), atol=1e-8)
    # a top wall: normal pointing down, so the same points make the supplementary angle with it
    assert D.fit_cap(pts, (0.0, yc + R + 1.0), (0.0, -1.0)).intersects is False


def test_fit_cap_refinement_lowers_the_geometric_residual_on_a_noisy_short_arc():
    rng = np.random.default_rng(0)
    R, theta = 10.0, 50.0
    yc = -R * math.cos(math.radians(theta))
    phi = np.linspace(math.radians(90 - theta + 8), math.radians(90 + theta - 8), 60)
    r = R + rng.normal(0, 0.1, phi.size)
    pts = np.stack([r * np.cos(phi), yc + r * np.sin(phi)], axis=1)
    refined = D.fit_cap(pts, (0, 0), (0, 1))
    kasa = D.fit_cap(pts, (0, 0), (0, 1), refine=False)

    def residual(fit):
        return np.sum((np.linalg.norm(pts - fit.center, axis=1) - fit.radius) ** 2)

    assert residual(refined) < residual(kasa)
    # 0.01 R noise on an 84 deg arc: measured |error| <= 1.1 deg over 6 noise seeds
    assert refined.theta_deg == pytest.approx(theta, abs=1.5)
    assert refined.spread == pytest.approx(0.1 / R, rel=0.3)


def sessile_lattice(theta: float, R: float, x0: float, nx: int = 100, ny: int = 60):
    """Outer fluid (phase 0) on a lattice above a 3-layer wall at y < 0, a drop (phase 1):
    the sites of a circle of radius R centred at (x0, -R cos theta)."""
    fluid = lattice(nx, ny)
    wall = lattice(nx, 3, 0, -3)
    p = np.vstack([fluid, wall])
    kind = np.r_[np.zeros(len(fluid), int), np.ones(len(wall), int)]
    c = np.array([x0, -R * math.cos(math.radians(theta))])
    phase = ((np.linalg.norm(p - c, axis=1) < R) & (kind == 0)).astype(int)
    return p, phase, kind


@pytest.mark.parametrize("theta", [60.0, 90.0, 120.0])
@pytest.mark.parametrize("x0", [50.0, 50.37, 50.81])
def test_contact_angle_of_lattice_caps(theta, x0):
    R = 20.0
    p, phase, kind = sessile_lattice(theta, R, x0)
    fit = D.contact_angle(p, phase, kind, 1, "bottom", dx=1.0)
    # Measured over 20 sub-lattice offsets at R = 20 dx: |error| <= 1.2 deg (60), 0.4 (90),
    # 0.7 (120): boundary points scatter ~0.3 dx about the circle and the fit uses the arc
    # above 2h = 2.6 dx only, shortest at 60 deg.
    assert fit.theta_deg == pytest.approx(theta, abs=2.0)
    # the radius trades off against the centre height on the short 60 deg arc (measured
    # <= 3.0 %; <= 0.9 % at 90 and 120 deg)
    assert fit.radius == pytest.approx(R, rel=0.04 if theta < 90 else 0.015)
    assert fit.spread < 0.02 and fit.spread_max < 0.05  # measured std <= 1.5 %, max <= 4.2 %
    half = R * math.sin(math.radians(theta))
    # contact line: the outermost site of the first row plus dx/2, within a spacing of the
    # circle's (measured <= 0.76 dx)
    assert fit.contact_left[0] == pytest.approx(x0 - half, abs=1.0) and fit.contact_left[1] == 0.0
    assert fit.contact_right[0] == pytest.approx(x0 + half, abs=1.0) and fit.contact_right[1] == 0.0


def test_contact_angle_explicit_wall_periodic_and_errors():
    p, phase, kind = sessile_lattice(90.0, 15.0, 2.0, nx=80)  # straddles x = 0 ...
    dxp = p[:, 0] - 2.0
    dxp -= 80 * np.round(dxp / 80)
    phase = ((np.hypot(dxp, p[:, 1]) < 15.0) & (kind == 0)).astype(int)  # ... periodically
    box = dict(periodic=[True, False], box_min=[0.0, 0.0], box_max=[80.0, 60.0])
    fit = D.contact_angle(p, phase, kind, 1, D.FlatWall((0.0, 0.0), (0.0, 1.0)), dx=1.0, **box)
    assert fit.theta_deg == pytest.approx(90.0, abs=2.0) and fit.radius == pytest.approx(15.0, rel=0.02)
    with pytest.raises(ValueError, match="wall = 'floor'"):
        D.contact_angle(p, phase, kind, 1, "floor", dx=1.0)
    with pytest.raises(ValueError, match="droplet_phase = 3"):
        D.contact_angle(p, phase, kind, 3, "bottom", dx=1.0)
    with pytest.raises(ValueError, match="touches the wall"):
        D.contact_angle(p, phase, kind, 1, ((0.0, 40.0), (0.0, -1.0)), dx=1.0, **box)  # the top
    with pytest.raises(ValueError, match=r"len\(points\) = 3"):
        D.fit_cap(np.zeros((3, 2)), (0, 0), (0, 1))
    with pytest.raises(ValueError, match="wall.normal"):
        D.fit_cap(np.random.default_rng(0).random((9, 2)), (0, 0), (0, 0))
    with pytest.raises(ValueError, match="contact = 1.0"):
        D.DropletTracker(1, dx=1.0, contact=1.0)


# --------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------


def test_droplet_series_and_events_round_trip_through_hdf5(tmp_path):
    tr = D.DropletTracker(1, dx=1.0)
    path = tmp_path / "run.h5"
    frames = [(0.0, 20.0), (0.1, 17.0), (0.2, 16.0)]
    n = len(two_disk_frame(20.0)["position"])
    with RunWriter(path, dim=2, n_particles=n) as w:
        for k, (t, dist) in enumerate(frames):
            fields = two_disk_frame(dist)
            found = tr.update(t, k, fields)
            w.write_frame(k, t, fields)
            w.append_diagnostics({"step": k, "time": t, "droplet_count": len(found.droplets)})
            w.append_droplets(t, k, {d.id: D.droplet_row(d) for d in found.droplets}, found.events,
                              attrs={d.id: {"phase": d.phase, "phase_name": "drop"} for d in found.droplets})
    run = mg.load(path)
    np.testing.assert_array_equal(run.diagnostics["droplet_count"], [2, 2, 1])
    assert sorted(run.droplets) == [0, 1, 2]
    for did in (0, 1, 2):
        want = tr.arrays(did)
        got = run.droplets[did]
        assert got["phase"] == 1 and got["phase_name"] == "drop"
        for key in ("time", "centroid", "velocity", "area", "radius", "count", "contact_angle"):
            np.testing.assert_array_equal(got[key], np.asarray(want[key], float))
    assert run.droplets[0]["centroid"].shape == (2, 2)
    # coalescence and contact times from the file alone
    coal = [e for e in run.events if e.kind == "coalescence"]
    assert [(e.time, e.time_before, e.ids, e.new_ids) for e in coal] == [(0.2, 0.1, (0, 1), (2,))]
    assert [e.time for e in run.events if e.kind == "contact"] == [0.1]


# Drops of 3 dx on purpose: the bookkeeping, not the curvature, is under test.
@pytest.mark.filterwarnings("ignore::marangoni.ResolutionWarning")
def test_short_run_writes_droplet_diagnostics(tmp_path):
    pytest.importorskip("marangoni._core")
    L, dx = 1.0, 1.0 / 30
    scene = mg.Scene(dim=2, dx=dx, domain_min=[0, 0], domain_max=[L, 0.6], periodic=[True, False], threads=1)
    scene.add_fluid(mg.Fluid("outer", density=1.0, viscosity=0.05, background_pressure=4.0))
    scene.add_fluid(mg.Fluid("drop", density=1.0, viscosity=0.05, background_pressure=4.0))
    scene.add_region("outer", mg.Box([0, 0], [L, 0.6]))
    scene.add_region("drop", mg.Disk([0.5, 0.2], 0.2))  # resting on the bottom wall
    scene.add_region("drop", mg.Disk([0.85, 0.4], 0.1))
    scene.add_interface(("outer", "drop"), 1.0)
    scene.add_wall("bottom")
    scene.add_wall("top")
    sim = scene.build()
    with pytest.raises(ValueError, match="phases\\[0\\] = 'water'"):
        sim.track_droplets("water")
    sim.track_droplets("drop", wall="bottom")
    out = tmp_path / "run.h5"
    sim.run(t_end=0.01, every=0.005, output=out, progress=False)
    run = mg.load(out)
    assert len(run) == 3
    np.testing.assert_array_equal(run.diagnostics["droplet_count"], [2, 2, 2])
    assert sorted(run.droplets) == [0, 1]
    big, small = run.droplets[0], run.droplets[1]
    np.testing.assert_allclose(big["time"], run.times)
    assert big["phase_name"] == "drop" and big["centroid"].shape == (3, 2)
    # areas from m / rho: the lattice disks' site counts times dx^2, conserved to the
    # density variation (~1 %)
    np.testing.assert_allclose(big["area"], big["count"] * dx * dx, rtol=0.02)
    assert big["radius"][0] == pytest.approx(0.2, rel=0.03) and small["radius"][0] == pytest.approx(0.1, rel=0.06)
    assert np.all(big["wall_contact"] == 1) and np.all(np.isfinite(big["contact_angle"]))
    assert np.all(small["wall_contact"] == 0) and np.all(np.isnan(small["contact_angle"]))
    assert [(e.kind, e.ids) for e in run.events] == [("wall_contact", (0,))]
    assert sim.tracker is not None and sim.history[-1]["droplet_count"] == 2


def _lattice(n: int, hexagonal: bool = False) -> tuple[np.ndarray, float]:
    dx = 1.0 / n
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x = (i + 0.5 + (0.5 * (j % 2) if hexagonal else 0.0)) * dx
    y = (j + 0.5) * dx
    return np.stack([x.ravel(), y.ravel()], axis=1), dx


@pytest.mark.parametrize("gap", [0.0, 0.25, 1.0, 1.9])
def test_interface_gap_of_a_lattice_cut_along_a_line_and_drawn_apart(gap):
    # Two half-lattices: the front rows sit (1 + gap) dx apart, the rows within a phase dx.
    pts, dx = _lattice(40)
    ph = (pts[:, 0] > 0.5).astype(int)
    pts[ph == 1, 0] += gap * dx
    r = D.interface_gap(pts, ph, np.zeros(len(pts), int), dx=dx, periodic=[False, True], box_min=[0, 0], box_max=[1, 1])
    assert r["ratio"] == pytest.approx(1.0 + gap, rel=1e-9)
    assert r["band"] == 80  # one front row of 40 on each side, whatever the gap


def test_interface_gap_of_a_lattice_drop_and_of_interpenetrating_phases():
    pts, dx = _lattice(60)
    drop = np.linalg.norm(pts - 0.5, axis=1) < 0.25
    kind = np.zeros(len(pts), int)
    box = dict(periodic=[True, True], box_min=[0, 0], box_max=[1, 1])
    # A drop cut out of the lattice: the staircase's front particles have unlike neighbours at
    # dx (faces) or sqrt(2) dx (corners), like ones at dx.
    r = D.interface_gap(pts, drop.astype(int), kind, dx=dx, **box)
    assert 1.0 <= r["ratio"] <= math.sqrt(2.0)
    # Shuffled colours in a band: an unlike neighbour is as close as the lattice allows (dx),
    # a like one often farther, so the ratio falls below 1.
    rng = np.random.default_rng(3)
    mixed = drop.copy()
    band = np.abs(np.linalg.norm(pts - 0.5, axis=1) - 0.25) < 2 * dx
    mixed[band] = rng.random(band.sum()) < 0.5
    assert D.interface_gap(pts, mixed.astype(int), kind, dx=dx, **box)["ratio"] < 0.99
    # dx from mass and density; wall particles are not part of the interface.
    kind2 = kind.copy()
    kind2[pts[:, 1] < 2 * dx] = 1
    r2 = D.interface_gap(pts, drop.astype(int), kind2, mass=np.full(len(pts), dx * dx), density=np.ones(len(pts)), **box)
    assert r2["ratio"] == pytest.approx(r["ratio"])


def test_interface_gap_errors_name_the_input():
    pts, dx = _lattice(10)
    one = np.zeros(len(pts), int)
    with pytest.raises(ValueError, match="phase"):
        D.interface_gap(pts, one, one, dx=dx)
    with pytest.raises(ValueError, match="dx"):
        D.interface_gap(pts, (pts[:, 0] > 0.5).astype(int), one)
    with pytest.raises(ValueError, match="reach"):
        D.interface_gap(pts, (pts[:, 0] > 0.5).astype(int), one, dx=dx, reach=0.5 * dx)


def _periodic_lattice(n: int, hexagonal: bool = False) -> tuple[np.ndarray, tuple[float, float]]:
    if hexagonal:  # rows sqrt(3)/2 apart, every other row shifted by half a spacing
        dy = math.sqrt(3) / 2
        pts = [((i + 0.5 * (k % 2)), k * dy) for k in range(n) for i in range(n)]
        return np.array(pts, float), (float(n), n * dy)
    g = np.arange(n) + 0.5
    X, Y = np.meshgrid(g, g)
    return np.c_[X.ravel(), Y.ravel()], (float(n), float(n))


@pytest.mark.parametrize("hexagonal", [False, True])
def test_arrangement_isotropy_is_zero_on_square_and_hexagonal_lattices(hexagonal):
    # both lattices have M = (tr M / 2) I by symmetry (4- and 6-fold), and one number density
    p, box = _periodic_lattice(20, hexagonal)
    n = len(p)
    ones = np.ones(n)
    vol = 1.0 if not hexagonal else math.sqrt(3) / 2
    phase = (p[:, 1] > box[1] / 2).astype(int)
    r = D.arrangement_isotropy(p, np.zeros(n, int), h=1.3, mass=ones * vol, density=ones, phase=phase,
                               periodic=(True, True), box_min=(0, 0), box_max=box)
    for region in ("band", "bulk"):
        assert r[f"{region}_anisotropy_p95"] < 1e-12, r
        assert r[f"{region}_density_spread"] < 1e-12, r
    if not hexagonal:
        # rows within 2h = 2.6 of an unlike row: two on each side of both (periodic) interfaces
        assert r["band"] == 8 * 20 and r["bulk"] == 12 * 20, r


def test_arrangement_isotropy_of_jittered_particles_against_a_direct_sum():
    p, box = _periodic_lattice(16)
    rng = np.random.default_rng(3)
    p = p + rng.uniform(-0.15, 0.15, p.shape)
    n = len(p)
    m, rho = rng.uniform(0.9, 1.1, n), rng.uniform(0.95, 1.05, n)
    r = D.arrangement_isotropy(p, np.zeros(n, int), h=1.3, mass=m, density=rho, periodic=(True, True),
                               box_min=(0, 0), box_max=box)
    assert r["bulk"] == n and r["band"] == 0
    # direct sum over every particle and its periodic images: M_i, eigenvalue spread, number density
    h, norm = 1.3, 10 / (7 * math.pi * 1.3**2)
    aniso, nd = [], []
    for i in range(n):
        d = p - p[i]
        d -= np.round(d / box) * box
        q = np.hypot(d[:, 0], d[:, 1]) / h
        f = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
        df = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
        M = np.zeros((2, 2))
        for k in np.nonzero((q > 0) & (q < 2))[0]:
            grad_i = -(norm / h) * df[k] * d[k] / (q[k] * h)  # grad_i W_ik, d = x_k - x_i
            M += (m[k] / rho[k]) * np.outer(d[k], grad_i)
        ev = np.linalg.eigvalsh(0.5 * (M + M.T))
        aniso.append(ev[1] - ev[0])
        nd.append(norm * f.sum())
    assert r["bulk_anisotropy"] == pytest.approx(np.mean(aniso), rel=1e-10)
    assert r["bulk_anisotropy_p95"] == pytest.approx(np.percentile(aniso, 95), rel=1e-10)
    assert r["bulk_density_spread"] == pytest.approx(np.std(nd) / np.mean(nd), rel=1e-10)
    assert r["bulk_anisotropy"] > 0.02  # a 0.15 dx jitter is far from isotropic


def test_arrangement_isotropy_errors_name_the_input():
    p, box = _periodic_lattice(6)
    n = len(p)
    ones = np.ones(n)
    with pytest.raises(ValueError, match="kernel"):
        D.arrangement_isotropy(p, np.zeros(n, int), h=1.3, mass=ones, density=ones, kernel="gauss")
    with pytest.raises(ValueError, match="h"):
        D.arrangement_isotropy(p, np.zeros(n, int), h=0.0, mass=ones, density=ones)
    with pytest.raises(ValueError, match="density"):
        D.arrangement_isotropy(p, np.zeros(n, int), h=1.3, mass=ones, density=-ones)
    with pytest.raises(ValueError, match="mass"):
        D.arrangement_isotropy(p, np.zeros(n, int), h=1.3, mass=ones[:-1], density=ones)
