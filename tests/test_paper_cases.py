"""The paper's two cases (§III.A droplet-migration, §III.B microchannel-coalescence) on short,
coarse windows: the physics each window can show, the paper's time steps refused, and the
figures regenerated from the run file (docs/paper-cases.md has the longer runs)."""

from __future__ import annotations

import numpy as np
import pytest

import marangoni as mg
from marangoni.casefile import CaseError, case_variants, load_case
from marangoni.post import paper
from marangoni.post.paper import plot_run

core = pytest.importorskip("marangoni._core")

#: the paper's time steps (§III.A and §III.B)
PAPER_DT = {"droplet-migration": 2.0e-4, "microchannel-coalescence": 1.0e-4}


def _run(name, tmp_path, resolution, t_end, every, variant=None):
    scene, opts = load_case(name, resolution=resolution, variant=variant)
    scene.threads = 1
    sim = scene.build()
    sim.run_options.update(opts)
    sim.track_droplets(opts["track"], wall=opts.get("track_wall"))
    out = tmp_path / f"{name}-{variant or 'base'}.h5"
    sim.run(t_end, every=every, output=out, progress=False)
    return mg.load(out)


@pytest.mark.parametrize("name", sorted(PAPER_DT))
def test_the_papers_time_step_is_refused_before_any_step(name):
    scene, _ = load_case(name, resolution=5)
    scene.dt = PAPER_DT[name]
    scene.threads = 1
    sim = scene.build()
    limits = sim.dt_limits()
    assert PAPER_DT[name] > min(limits[k] for k in ("acoustic", "viscous", "capillary", "force", "thermal"))
    with pytest.raises(mg.StabilityLimitError, match="exceeds"):
        sim.step(1)
    assert sim.step_count == 0 and sim.time == 0.0


def test_resolution_sets_dx_from_the_drop_radius_and_variants_are_listed():
    scene, opts = load_case("microchannel-coalescence", resolution=8)
    assert scene.dx == pytest.approx(1.0e-4 / 8) and opts["resolution"] == 8
    assert "--resolution 8" in scene.case_text
    assert set(case_variants("microchannel-coalescence")) == {"no-marangoni"}
    scene, opts = load_case("microchannel-coalescence", variant="no-marangoni")
    assert scene.interfaces[0].dtension_dT == 0.0 and opts["variant"] == "no-marangoni"
    with pytest.raises(CaseError, match="not a variant"):
        load_case("droplet-migration", variant="no-marangoni")


@pytest.fixture(scope="module")
def migration(tmp_path_factory):
    # R/dx = 6, 0.2 s (~4 800 steps): the start-up, over which the drop accelerates
    return _run("droplet-migration", tmp_path_factory.mktemp("mig"), 6, 0.2, 0.05)


def test_the_drop_migrates_towards_the_hot_wall_with_a_rising_velocity(migration):
    s = paper.migration_summary(migration)
    t, y = s["time"], s["centroid_y"]
    assert y[-1] - y[0] > 0.05e-3  # up, towards the hot (top) wall, by more than R/20
    # rising through the start-up: the mean velocity (centroid displacement, smoother than
    # the sampled instantaneous one) over the second 0.1 s beats the first by half
    mid = int(np.argmin(np.abs(t - 0.1)))
    u1, u2 = (y[mid] - y[0]) / (t[mid] - t[0]), (y[-1] - y[mid]) / (t[-1] - t[mid])
    assert u2 > 1.5 * u1 > 0, (u1, u2)
    # the creeping-flow 2D YGB velocity is the scale: at Re = 34 the start-up overshoots it
    # (docs/paper-cases.md), but not by an order of magnitude
    assert 0.2 < u2 / s["U_2D"] < 5.0


def test_the_drops_interface_stays_whole_through_the_start_up(migration):
    # an immiscible drop keeps its particles: with the case's transport velocity 0-4 stray
    # particles over 0.2 s at R/dx = 6 (without it 10-16 from t = 0.1 s on, 18-38 at R/dx = 10:
    # docs/paper-cases.md); the bound is half the breakdown warning's 0.5 %
    fluid = np.count_nonzero(np.asarray(migration.frame(0)["kind"]) == 0)
    assert np.max(migration.diagnostics["stray_particles"]) <= 0.0025 * fluid


def test_the_surface_tension_gradient_is_symmetric_about_the_migration_axis(migration):
    g = paper.interface_tension_gradient(migration.frame(-1), migration.meta["dimensionless"])
    assert g["symmetry_error"] < 0.10
    # sigma falls towards the hot pole on both sides (sigma_T < 0): a net pull to +y
    side = (np.abs(g["angle_deg"]) > 45) & (np.abs(g["angle_deg"]) < 135)
    assert np.mean(g["towards_hot"][side]) < 0


def test_the_pole_temperature_difference_starts_at_the_far_field_one(migration):
    # the start is the linear profile, so the poles differ by G 2R (sampled over 0.2 R discs);
    # the fall of this ratio below 1 is what ends the velocity's rise (docs/paper-cases.md)
    p = paper.pole_temperature_difference(migration)
    assert len(p["time"]) == len(migration.times)
    assert p["ratio"][0] == pytest.approx(1.0, abs=0.02)
    assert np.all(p["ratio"] < 1.1)


def test_the_migration_figures_come_from_the_run_file(migration, tmp_path):
    written = plot_run(migration.path, out_dir=tmp_path)
    names = {p.name for p in written}
    stem = migration.path.stem
    assert {f"{stem}_fig2_velocity.png", f"{stem}_fig3_tension_gradient.png", f"{stem}_fig4_migration.png"} <= names


@pytest.mark.slow
def test_the_migration_velocity_peaks_and_falls_with_the_pole_temperature_difference(tmp_path):
    # R/dx = 10 to t = 2 s (~7 min on one core; docs/paper-cases.md, Fig. 4): measured 0.99 U_2D
    # over 0.5-1 s, 0.60 over 1.5-2 s, the pole ratio 0.41 at 2 s with the far field linear
    run = _run("droplet-migration", tmp_path, 10, 2.0, 0.05)
    s = paper.migration_summary(run)
    t, y = s["time"], s["centroid_y"]

    def mean_velocity(a, b):
        i, j = int(np.argmin(np.abs(t - a))), int(np.argmin(np.abs(t - b)))
        return (y[j] - y[i]) / (t[j] - t[i])

    early, late = mean_velocity(0.5, 1.0), mean_velocity(1.5, 2.0)
    assert 0.8 < early / s["U_2D"] < 1.25  # the creeping-flow scale, met at Re = 34 within 25 %
    assert late < 0.8 * early  # it falls
    p = paper.pole_temperature_difference(run)
    assert p["ratio"][0] == pytest.approx(1.0, abs=0.02) and p["ratio"][-1] < 0.6  # and so does the drive
    fluid = np.count_nonzero(np.asarray(run.frame(0)["kind"]) == 0)
    assert np.max(run.diagnostics["stray_particles"]) <= 0.0025 * fluid


@pytest.fixture(scope="module")
def channel(tmp_path_factory):
    # R/dx = 5, 1 ms (~1 700 steps each): far from the contact (0.4-0.6 s in the paper,
    # hours here: docs/paper-cases.md), so what is tested is the set-up holding
    d = tmp_path_factory.mktemp("chan")
    return {v: _run("microchannel-coalescence", d, 5, 1.0e-3, 2.5e-4, variant=v) for v in (None, "no-marangoni")}


def test_the_channel_at_its_default_resolution_outlives_the_start_up(tmp_path):
    # R/dx = 10, 2 ms, Marangoni on: with a zero background pressure (the Marangoni default
    # before the thirtieth stop) the oil beside drop A's contact line went to -730 Pa and
    # a particle crossed the bottom wall at t = 1.44 ms (InstabilityError); with sigma / R,
    # derived because the interface ends on a wall, the run went on to 30 ms.
    run = _run("microchannel-coalescence", tmp_path, 10, 2.0e-3, 1.0e-3)
    assert run.times[-1] == pytest.approx(2.0e-3)
    assert paper.coalescence_summary(run)["wall_crossings"] == 0


@pytest.mark.xfail(strict=True, reason="known limit: a few oil particles near the contact lines reach "
                   "0.5-0.9 m/s (1000-2000 x the 400 um/s flow) and some end up to 0.05 dx inside the bottom "
                   "wall (R/dx = 5 and 8; docs/paper-cases.md)")
def test_contact_lines_stay_slow_and_no_particle_crosses_a_wall(channel):
    # Measured at 1 ms: max |v| 0.71-0.82 m/s at R/dx = 5 and 0.87 at 8 with either acoustic
    # factor (0.25, 0.5); wall crossings 1 / 0 (R/dx = 5) and 2 / 4 (8): the crossings come and
    # go with the step, the speeds are the robust sign of the gap.
    for run in channel.values():
        assert np.max(run.diagnostics["max_speed"]) < 10 * 4.0e-4
        assert paper.coalescence_summary(run)["wall_crossings"] == 0


def test_both_drops_start_as_wetted_caps(channel):
    for run in channel.values():
        # the first output after the start: two drops, both on the wall, cap angles near the
        # law's 104-112 deg (within 25 deg at 5 particles per radius)
        rows = [(np.asarray(d["wall_contact"])[1], np.asarray(d["contact_angle"])[1])
                for d in run.droplets.values() if len(d["time"]) > 1 and d["time"][1] == run.times[1]]
        assert len(rows) == 2, rows
        assert all(w and 80.0 < a < 135.0 for w, a in rows), rows


@pytest.mark.xfail(strict=True, reason="known limit: at R/dx = 5-8 the caps spread along the wall at ~0.1 m/s "
                   "and bridge the one-radius gap within 1 ms (docs/paper-cases.md)")
def test_no_contact_within_the_first_millisecond(channel):
    # the gap is R = 0.1 mm; at relative speeds below the imposed 400 um/s it takes > 0.25 s
    for run in channel.values():
        s = paper.coalescence_summary(run)
        assert s["contact_time"] is None and s["coalescence_time"] is None


def test_the_marangoni_stress_changes_the_hot_drops_motion(channel):
    # droplet A (upstream, hot) is the one with the smaller x
    def drop_a_velocity(run):
        d = min(run.droplets.values(), key=lambda s: np.asarray(s["centroid"])[0, 0])
        return np.asarray(d["velocity"])[-1]

    va, vb = (drop_a_velocity(channel[k]) for k in (None, "no-marangoni"))
    assert np.linalg.norm(va - vb) > 0.01 * 4.0e-4  # > 1 % of the imposed 400 um/s
