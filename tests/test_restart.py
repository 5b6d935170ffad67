"""Continuing a run from its file: ``Simulation.resume`` and ``marangoni run --restart``."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

import marangoni as mg


def _drop(sigma: float = 0.02) -> mg.Scene:
    """A small square drop relaxing in a periodic box (1600 particles, fixed h)."""
    dx = 0.025
    scene = mg.Scene(dim=2, dx=dx, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), length_scale=0.28)
    scene.add_fluid(mg.Fluid("outer", 1.0, 0.05))
    scene.add_fluid(mg.Fluid("drop", 1.0, 0.05))
    scene.add_region("outer", mg.Box((0, 0), (1, 1)))
    scene.add_region("drop", mg.Box((0.25, 0.25), (0.75, 0.75)))
    scene.add_interface(("outer", "drop"), sigma)
    return scene


@pytest.fixture
def core():
    return pytest.importorskip("marangoni._core")


def test_resume_continues_a_run_to_round_off(core, tmp_path):
    out = tmp_path / "run.h5"
    first = _drop().build()
    first.run(0.1, every=0.05, output=out, progress=False)
    straight = _drop().build()
    straight.run(0.2, every=0.05, progress=False)

    again = _drop().build()
    assert again.resume(out) == pytest.approx(0.1)
    assert again.step_count == first.step_count
    again.run(0.2, every=0.05, output=out, progress=False)
    # Same dt sequence. The continued run's first kick uses accelerations recomputed from the
    # full-step velocity where the straight run had those of the half-step one (leapfrog), a
    # viscous-term difference of order the step's own velocity change: 2.6e-6 dx here after
    # 52 steps. A lost field (density, h, velocity) would put it at 1e-2 dx or more.
    assert again.step_count == straight.step_count
    dx = 0.025
    assert np.abs(again.positions - straight.positions).max() < 1e-4 * dx
    v = np.abs(straight.velocities).max()
    assert np.abs(again.velocities - straight.velocities).max() < 1e-3 * v
    run = mg.load(out)
    assert np.allclose(run.times, [0.0, 0.05, 0.1, 0.15, 0.2])
    assert list(run.diagnostics["time"]) == pytest.approx(list(run.times))


def test_resume_drops_a_failed_snapshot(core, tmp_path):
    out = tmp_path / "run.h5"
    sim = _drop().build()
    sim.run(0.05, output=out, progress=False)
    good = sim.step_count
    # what an InstabilityError leaves: a later snapshot tagged failed, and the run marked failed
    with mg.io.RunWriter(out, dim=2, n_particles=sim.n_particles, mode="a") as w:
        w.write_frame(good + 7, 0.06, sim.snapshot(), failed=True)
        w.append_diagnostics({"step": good + 7, "time": 0.06, "kinetic_energy": np.nan})
        w.mark_failed("non-finite velocity")
    again = _drop().build()
    assert again.resume(out) == pytest.approx(0.05)
    assert again.step_count == good
    run = mg.load(out)
    assert not run.failed and run.steps[-1] == good
    assert len(run.diagnostics["time"]) == len(run.steps)


def test_resume_refuses_another_scene(core, tmp_path):
    out = tmp_path / "run.h5"
    _drop().build().run(0.02, output=out, progress=False)
    with pytest.raises(ValueError, match="different configuration.*interfaces"):
        _drop(sigma=0.03).build().resume(out)
    with pytest.raises(FileNotFoundError, match="no run file"):
        _drop().build().resume(tmp_path / "missing.h5")
    with h5py.File(out, "a") as f:
        for name in f["steps"]:
            f["steps"][name].attrs["failed"] = True
    with pytest.raises(ValueError, match="no snapshot to continue from"):
        _drop().build().resume(out)


def test_cli_restart(core, tmp_path, capsys):
    from marangoni.__main__ import main

    args = ["run", "poiseuille", "--out", str(tmp_path), "--every", "1e-3", "--quiet"]
    assert main(args + ["--t-end", "2e-3", "--restart"]) == 2
    assert "no run file to continue" in capsys.readouterr().err
    assert main(args + ["--t-end", "2e-3"]) == 0
    assert main(args + ["--t-end", "4e-3", "--restart"]) == 0
    assert "continuing" in capsys.readouterr().err
    run = mg.load(tmp_path / "poiseuille.h5")
    assert np.allclose(run.times, [0.0, 1e-3, 2e-3, 3e-3, 4e-3])


def _two_drops() -> mg.Scene:
    scene = _drop()
    scene.regions.pop()  # the square drop
    scene.add_region("drop", mg.Box((0.1, 0.1), (0.4, 0.35)))
    scene.add_region("drop", mg.Box((0.55, 0.5), (0.9, 0.9)))
    return scene


def test_resume_keeps_the_droplet_ids(core, tmp_path):
    out = tmp_path / "run.h5"
    first = _two_drops().build()
    first.track_droplets("drop")
    first.run(0.1, every=0.05, output=out, progress=False)
    straight = _two_drops().build()
    straight.track_droplets("drop")
    straight.run(0.2, every=0.05, progress=False)

    # Swap the two ids in the file: the continued run must take its ids from the file, not
    # from the order in which it finds the droplets (which gives the straight run's ids).
    with h5py.File(out, "a") as f:
        d = f["diagnostics/droplets"]
        d.move("0", "tmp")
        d.move("1", "0")
        d.move("tmp", "1")
    again = _two_drops().build()
    again.track_droplets("drop")
    again.resume(out)
    again.run(0.2, every=0.05, output=out, progress=False)
    run = mg.load(out)
    assert sorted(run.droplets) == [0, 1]
    assert not [e for e in run.events if e.kind in ("appear", "vanish")]
    for i, j in ((0, 1), (1, 0)):
        series = run.droplets[i]
        assert np.allclose(series["time"], [0.0, 0.05, 0.1, 0.15, 0.2])
        ref = straight.tracker.arrays(j)
        assert ref["count"][-1] == series["count"][-1]
        assert np.abs(series["centroid"][-1] - ref["centroid"][-1]).max() < 1e-4 * 0.025
    # a snapshot that is not the one the droplets were recorded from is refused
    with h5py.File(out, "a") as f:
        f["diagnostics/droplets/0/centroid"][-1] += 0.1
    other = _two_drops().build()
    other.track_droplets("drop")
    with pytest.raises(ValueError, match="not the snapshot"):
        other.resume(out)
