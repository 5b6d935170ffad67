"""Continuing a run from its file: ``Simulation.resume`` and ``marangoni run --restart``."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

import marangoni as mg
from conftest import square_drop_scene


def _drop(threads: int = 0) -> mg.Scene:
    scene = square_drop_scene()
    scene.threads = threads
    return scene


@pytest.fixture
def core():
    return pytest.importorskip("marangoni._core")


def _same_state(a: mg.Simulation, b: mg.Simulation) -> list[str]:
    """Names of the engine fields (memory order, checkpoint()) in which two runs differ."""
    ca, cb = a.core.checkpoint(), b.core.checkpoint()
    bad = [k for k in ca["fields"] if not np.array_equal(ca["fields"][k], cb["fields"][k], equal_nan=True)]
    return bad + ([] if np.array_equal(ca["x_built"], cb["x_built"]) else ["x_built"])


def test_resume_continues_a_run_bit_for_bit_on_another_thread_count(core, tmp_path):
    out = tmp_path / "run.h5"
    first = _drop(threads=1).build()
    first.run(0.1, every=0.05, output=out, progress=False)
    straight = _drop(threads=1).build()
    straight.run(0.2, every=0.05, progress=False)

    again = _drop(threads=2).build()
    assert again.resume(out) == pytest.approx(0.1)
    assert again.step_count == first.step_count
    again.run(0.2, every=0.05, output=out, progress=False)
    assert again.step_count == straight.step_count
    assert _same_state(again, straight) == []
    run = mg.load(out)
    assert np.allclose(run.times, [0.0, 0.05, 0.1, 0.15, 0.2])
    assert list(run.diagnostics["time"]) == pytest.approx(list(run.times))


def test_a_file_without_checkpoints_continues_to_round_off(core, tmp_path):
    out = tmp_path / "run.h5"
    _drop().build().run(0.1, every=0.05, output=out, progress=False)
    with h5py.File(out, "a") as f:  # what a file written before checkpoints holds
        del f["checkpoints"]
    straight = _drop().build()
    straight.run(0.2, every=0.05, progress=False)
    again = _drop().build()
    again.resume(out)
    again.run(0.2, every=0.05, output=out, progress=False)
    # Same dt sequence. The first kick uses accelerations recomputed from the full-step
    # velocity where the straight run had those of the half-step one (leapfrog): 2.6e-6 dx
    # after 52 steps. A lost field (density, h, velocity) would put it at 1e-2 dx or more.
    assert again.step_count == straight.step_count
    assert np.abs(again.positions - straight.positions).max() < 1e-4 * 0.025
    assert np.abs(again.velocities - straight.velocities).max() < 1e-3 * np.abs(straight.velocities).max()


def test_a_snapshot_whose_checkpoint_is_lost_gives_way_to_the_last_one_that_has_it(core, tmp_path, capsys):
    # What a SIGKILL inside an HDF5 write can leave for a while: the last good snapshot's
    # checkpoint unreadable. The run goes back to the one before, and is still bit for bit.
    out = tmp_path / "run.h5"
    _drop().build().run(0.1, every=0.05, output=out, progress=False)
    with h5py.File(out, "a") as f:
        last = sorted(f["checkpoints"], key=int)[-1]
        del f["checkpoints"][last]
    straight = _drop().build()
    straight.run(0.2, every=0.05, progress=False)
    again = _drop().build()
    assert again.resume(out) == pytest.approx(0.05)
    assert "removed 1 snapshot" in capsys.readouterr().err
    again.run(0.2, every=0.05, output=out, progress=False)
    assert _same_state(again, straight) == []


def test_a_checkpoint_of_another_scene_is_refused(core, tmp_path):
    sim = _drop().build()
    sim.run(0.01, progress=False)
    c = sim.core.checkpoint()
    other = _drop().build()
    bad_ids = dict(c, fields=dict(c["fields"], id=np.zeros_like(c["fields"]["id"])))
    with pytest.raises(ValueError, match=r"checkpoint\.id\[1\].*permutation"):
        other.core.restore(bad_ids)
    missing = dict(c, fields={k: v for k, v in c["fields"].items() if k != "mass"})
    with pytest.raises(ValueError, match=r"checkpoint\.mass.*missing"):
        other.core.restore(missing)
    short = dict(c, fields={k: v[:-1] for k, v in c["fields"].items()})
    with pytest.raises(ValueError, match=r"checkpoint\.\w+.*values"):
        other.core.restore(short)
    other.core.restore(c)  # the refusals changed nothing; the good one is taken
    assert _same_state(other, sim) == []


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
        square_drop_scene(sigma=0.03).build().resume(out)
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
    assert main(args + ["--t-end", "2.5e-3"]) == 0
    assert main(args + ["--t-end", "4e-3", "--restart"]) == 0
    assert "continuing" in capsys.readouterr().err
    run = mg.load(tmp_path / "poiseuille.h5")
    # the continued run keeps the output times of the first (multiples of --every)
    assert np.allclose(run.times, [0.0, 1e-3, 2e-3, 2.5e-3, 3e-3, 4e-3])
    assert run.meta["run"]["t_end"] == pytest.approx(4e-3)
    # a case with no run file here is refused, and nothing is written for it
    case = (tmp_path / "poiseuille.toml").read_text()
    assert main(["run", "hydrostatic", "--out", str(tmp_path), "--t-end", "5e-3", "--quiet", "--restart"]) == 2
    assert (tmp_path / "poiseuille.toml").read_text() == case and not (tmp_path / "hydrostatic.toml").exists()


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


def _inflow(thermal: bool = False) -> mg.Scene:
    """A channel fed by an inlet and drained by a characteristic outlet (test_inflow.py)."""
    scene = mg.Scene(dim=2, dx=1e-4, domain_min=[0.0, 0.0], domain_max=[2e-3, 1e-3], velocity_scale=0.01)
    heat = {"conductivity": 0.6, "heat_capacity": 4186.0} if thermal else {}
    scene.add_fluid(mg.Fluid("water", density=1000.0, viscosity=1e-3, **heat))
    scene.add_region("water", mg.Box([0.0, 0.0], [2e-3, 1e-3]), temperature=300.0 if thermal else None)
    scene.add_wall("bottom")
    scene.add_wall("top")
    scene.add_inlet("left", "water", velocity=0.01, **({"temperature": 310.0} if thermal else {}))
    scene.add_outlet("right")
    return scene


@pytest.mark.parametrize("thermal", [False, True])
def test_resume_takes_up_the_buffers(core, tmp_path, thermal):
    out = tmp_path / "run.h5"
    first = _inflow(thermal).build()
    first.run(0.03, every=0.015, output=out, progress=False)  # 3 rows in, 3 dx of inflow
    straight = _inflow(thermal).build()
    straight.run(0.06, every=0.015, progress=False)

    again = _inflow(thermal).build()
    again.resume(out)
    assert again.core.mass_balance()["injected"] == pytest.approx(first.core.mass_balance()["injected"], rel=1e-12)
    again.run(0.06, every=0.015, output=out, progress=False)
    assert again.step_count == straight.step_count
    a, b = again.core.mass_balance(), straight.core.mass_balance()
    for key in ("injected", "removed", "fluid"):
        assert a[key] == b[key], key
    assert abs(a["residual"]) <= 1e-12 * a["injected"]
    # The checkpoint holds the slots' kinds and the reserve's order: the same slots, bit for bit.
    assert _same_state(again, straight) == []


def test_a_refused_or_incomplete_snapshot_leaves_the_file_as_it_was(core, tmp_path):
    out = tmp_path / "run.h5"
    sim = _two_drops().build()
    sim.track_droplets("drop")
    sim.run(0.05, every=0.05, output=out, progress=False)
    good = sim.step_count
    with mg.io.RunWriter(out, dim=2, n_particles=sim.n_particles, mode="a") as w:
        w.write_frame(good + 9, 0.06, sim.snapshot(), failed=True)
        w.mark_failed("non-finite velocity")
    # a check that fails (the droplets do not match) changes nothing
    with h5py.File(out, "a") as f:
        f["diagnostics/droplets/0/centroid"][-1] += 0.1
    other = _two_drops().build()
    other.track_droplets("drop")
    with pytest.raises(ValueError, match="not the snapshot"):
        other.resume(out)
    run = mg.load(out)
    assert run.failed and run.steps[-1] == good + 9
    with h5py.File(out, "a") as f:
        f["diagnostics/droplets/0/centroid"][-1] -= 0.1
    # a snapshot cut short by a crash (no density, no diagnostics row) is passed over
    with h5py.File(out, "a") as f:
        g = f["steps"].create_group(mg.io.step_name(good + 20))
        g.attrs.update({"time": 0.07, "step": good + 20, "failed": False})
        g.create_dataset("position", data=sim.positions)
    again = _two_drops().build()
    again.track_droplets("drop")
    assert again.resume(out) == pytest.approx(0.05)
    run = mg.load(out)
    assert not run.failed and run.steps[-1] == good


def test_a_tracker_added_on_resume_starts_its_ids(core, tmp_path):
    out = tmp_path / "run.h5"
    _two_drops().build().run(0.05, output=out, progress=False)
    again = _two_drops().build()
    again.track_droplets("drop")
    again.resume(out)
    again.run(0.1, every=0.05, output=out, progress=False)
    assert sorted(mg.load(out).droplets) == [0, 1]


def test_buffer_kinds_are_refused_without_buffers(core):
    sim = _drop().build()
    kind = sim.kind.astype(float)
    kind[-1] = 2.0
    with pytest.raises(ValueError, match=r"kind\[1599\].*no buffers"):
        sim.core.set_field("kind", kind)
    assert np.count_nonzero(sim.kind == 2) == 0  # nothing written


def test_resume_refuses_a_physics_key_naming_it_and_both_values(core, tmp_path):
    out = tmp_path / "run.h5"
    _drop().build().run(0.02, output=out, progress=False)
    before = mg.load(out).steps
    scene = _drop()
    scene.h_factor = 1.5  # the smoothing length: the engine config holds only h per particle
    with pytest.raises(ValueError, match=r"h_factor: run file has 1\.3, case has 1\.5"):
        scene.build().resume(out)
    scene = _drop()
    scene.regions[0].velocity = [0.1, 0.0]  # a region's initial state: only in the particle arrays
    with pytest.raises(ValueError, match=r"regions\[0\]\.velocity: run file has nothing, case has \[0\.1, 0\.0\]"):
        scene.build().resume(out)
    assert mg.load(out).steps == before  # the refusals left the file alone
    # t_end, output_every and threads do not change the physics: accepted
    scene = _drop()
    scene.threads = 2
    again = scene.build()
    assert again.resume(out) == pytest.approx(0.02)
    again.run(0.04, every=0.01, output=out, progress=False)
    assert mg.load(out).times[-1] == pytest.approx(0.04)


def test_cli_restart_refuses_a_changed_h_factor_and_accepts_t_end_and_threads(core, tmp_path, capsys):
    from marangoni.__main__ import main

    args = ["run", "poiseuille", "--out", str(tmp_path), "--every", "1e-3", "--quiet"]
    assert main(args + ["--t-end", "1e-3"]) == 0
    assert main(args + ["--t-end", "2e-3", "--threads", "2", "--restart"]) == 0  # t_end, threads: accepted
    capsys.readouterr()
    # the case file written beside the run, with h_factor changed (scheme "default" has 1.3)
    text = (tmp_path / "poiseuille.toml").read_text().replace("[simulation]\n", "[simulation]\nh_factor = 1.5\n", 1)
    case = tmp_path / "edited" / "poiseuille.toml"
    case.parent.mkdir()
    case.write_text(text)
    (case.parent / "poiseuille.h5").write_bytes((tmp_path / "poiseuille.h5").read_bytes())
    assert main(["run", str(case), "--out", str(case.parent), "--t-end", "3e-3", "--quiet", "--restart"]) == 2
    err = capsys.readouterr().err
    assert "h_factor: run file has 1.3, case has 1.5" in err and "Traceback" not in err
    assert mg.load(case.parent / "poiseuille.h5").times[-1] == pytest.approx(2e-3)


def _grown_inflow() -> mg.Simulation:
    """The inflow channel with a reserve of 1 slot: the inlet's first row outgrows it and the
    engine grows the arrays (by max(n/16, 64) slots) between steps."""
    scene = _inflow()
    config, particles = scene.arrays()
    config["reserve"] = 1
    return mg.Simulation(config, particles, scene=scene)


def test_a_grown_reserve_is_written_read_plotted_and_continued(core, tmp_path, capsys):
    out = tmp_path / "run.h5"
    first = _grown_inflow()
    n0 = first.n_particles
    first.run(0.03, every=0.01, output=out, progress=False)
    assert first.n_particles > n0  # the reserve grew
    run = mg.load(out)
    counts = [len(f["position"]) for f in run.frames()]
    assert counts[0] == n0 == run.meta["n_particles"] and counts[-1] == first.n_particles
    for f in run.frames():  # every field of a frame has its frame's count
        assert all(len(v) == len(f["position"]) for v in f.values())
    np.testing.assert_array_equal(run.frame(-1)["kind"], first.kind)
    # XDMF: each grid its own point count (VTK's reader, as ParaView)
    xdmf2 = pytest.importorskip("vtkmodules.vtkIOXdmf2")
    reader = xdmf2.vtkXdmfReader()
    reader.SetFileName(str(out.with_suffix(".xdmf")))
    reader.UpdateInformation()
    for t, n in zip(run.times, counts):
        reader.UpdateTimeStep(t)
        assert reader.GetOutputDataObject(0).GetNumberOfPoints() == n
    # meshio: points and cells of the first grid only; each step's point data has its own count
    meshio = pytest.importorskip("meshio")
    with meshio.xdmf.TimeSeriesReader(str(out.with_suffix(".xdmf"))) as series:
        points, _ = series.read_points_cells()
        assert len(points) == n0
        assert [len(series.read_data(k)[1]["position"]) for k in range(series.num_steps)] == counts
    from marangoni.__main__ import main

    assert main(["plot", str(out), "--out", str(tmp_path / "plots")]) == 0
    assert any((tmp_path / "plots").iterdir())
    # resume from the grown snapshot: the engine starts with the reserve grown by the difference
    straight = _grown_inflow()
    straight.run(0.06, every=0.01, progress=False)
    again = _grown_inflow()
    assert again.n_particles == n0
    assert again.resume(out) == pytest.approx(0.03)
    assert again.n_particles == first.n_particles
    np.testing.assert_array_equal(again.kind, first.kind)
    again.run(0.06, every=0.01, output=out, progress=False)
    assert again.step_count == straight.step_count and again.n_particles == straight.n_particles
    assert np.array_equal(np.bincount(again.kind, minlength=5), np.bincount(straight.kind, minlength=5))
    a, b = again.core.mass_balance(), straight.core.mass_balance()
    for key in ("injected", "removed", "fluid"):
        assert a[key] == b[key], key
    assert len(mg.load(out).frame(-1)["position"]) == again.n_particles
    assert _same_state(again, straight) == []


def test_a_snapshot_larger_than_a_scene_without_buffers_is_refused(core, tmp_path):
    out = tmp_path / "run.h5"
    sim = _drop().build()
    sim.run(0.02, output=out, progress=False)
    n = sim.n_particles
    bigger = {k: np.concatenate([v, v[:3]]) for k, v in sim.snapshot().items()}
    with mg.io.RunWriter(out, dim=2, n_particles=n, mode="a") as w:  # with a checkpoint: a usable one
        w.write_frame(sim.step_count + 1, 0.03, bigger, checkpoint=sim.core.checkpoint())
        w.append_diagnostics({"step": sim.step_count + 1, "time": 0.03})
    with pytest.raises(ValueError, match=rf"n_particles: the snapshot at step {sim.step_count + 1} has {n + 3}, "
                                         rf"this scene has {n} \(only an inflow reserve may grow\)"):
        _drop().build().resume(out)
