"""The defaults a scene derives (marangoni.scales.derived_defaults): the background
pressure sigma / R (without Marangoni stress, or where an interface ends on a wall) and the
Laplace start of a Disk drop (only without Marangoni stress); the transport velocity of a
Marangoni drop is tested in test_interface.py."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

import marangoni as mg
from marangoni import scales


def drop(sigma=2.0, radius=0.25, rho_drop=2.0, marangoni=False, shape=None, **fluid_kw):
    scene = mg.Scene(dim=2, dx=radius / 8, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True))
    scene.plausibility_warnings = False  # validation units
    thermal = dict(conductivity=1.0, heat_capacity=1.0) if marangoni else {}
    scene.add_fluid(mg.Fluid("outer", 1.0, 0.05, **thermal, **fluid_kw))
    scene.add_fluid(mg.Fluid("drop", rho_drop, 0.05, **thermal))
    T = dict(temperature=300.0) if marangoni else {}
    scene.add_region("outer", mg.Box((0, 0), (1, 1)), **T)
    scene.add_region("drop", shape or mg.Disk((0.5, 0.5), radius), **T)
    scene.add_interface(("outer", "drop"), sigma, dtension_dT=-1e-3 if marangoni else 0.0)
    return scene


def test_background_and_laplace_start_without_marangoni():
    scene = drop()
    cfg, parts = scene.arrays()
    # sigma / R = 2 / 0.25 in both fluids
    assert [f["background_pressure"] for f in cfg["fluids"]] == [pytest.approx(8.0), pytest.approx(8.0)]
    # the drop starts at dp = sigma / R above the background: its density from the inverse Tait law
    f = cfg["fluids"][1]
    b = f["density"] * f["sound_speed"] ** 2 / f["gamma"]
    inside = (parts["phase"] == 1) & (parts["kind"] == 0)
    assert np.allclose(parts["density"][inside], f["density"] * (1 + 8.0 / b) ** (1 / f["gamma"]), rtol=1e-12)
    assert np.all(parts["density"][parts["phase"] == 0] == 1.0)
    d = scales.derived_defaults(scene)
    assert d["background_pressure"] == {"outer": pytest.approx(8.0), "drop": pytest.approx(8.0)}
    assert d["laplace_start"] == {"region[1] 'drop'": pytest.approx(8.0)}


def test_a_deformed_polar_drop_gets_the_background_but_no_laplace_start():
    scene = drop(shape=mg.Polar((0.5, 0.5), 0.2, modes=[(2, 0.1)]))
    assert scales.laplace_start_pressures(scene) == {}
    assert scene.config()["fluids"][1]["background_pressure"] == pytest.approx(2.0 / scene.capillary_length())


def test_marangoni_and_explicit_values_keep_zero():
    cfg, parts = drop(marangoni=True).arrays()
    assert [f["background_pressure"] for f in cfg["fluids"]] == [0.0, 0.0]
    assert np.all(parts["density"][parts["phase"] == 1] == 2.0)
    # no capillary default; the drop's only derived default is the transport velocity
    assert scales.derived_defaults(drop(marangoni=True)) == {"transport_velocity": 0.3, "transport_velocity_drops": ["drop"]}
    # an explicit 0 and an explicit region pressure win
    scene = drop(background_pressure=0.0)
    scene.regions[1].pressure = 1.0
    cfg, parts = scene.arrays()
    assert [f["background_pressure"] for f in cfg["fluids"]] == [0.0, pytest.approx(8.0)]
    assert scales.laplace_start_pressures(scene) == {}
    # a Box drop gets the background but no Laplace start (no radius)
    box = drop(shape=mg.Box((0.3, 0.3), (0.7, 0.7)))
    box.length_scale = 0.2
    assert scales.laplace_start_pressures(box) == {}
    assert box.config()["fluids"][0]["background_pressure"] == pytest.approx(2.0 / 0.2)


def test_an_interface_ending_on_a_wall_gets_the_background_with_marangoni():
    # A wetting wall or a Cap region: without the level the oil beside the paper's case-B
    # contact lines went to -730 Pa and a particle crossed the wall (test_paper_cases).
    def cap(contact_angle, shape):
        scene = mg.Scene(dim=2, dx=0.25 / 8, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, False))
        scene.plausibility_warnings = False
        scene.add_fluid(mg.Fluid("outer", 1.0, 0.05, conductivity=1.0, heat_capacity=1.0))
        scene.add_fluid(mg.Fluid("drop", 1.0, 0.05, conductivity=1.0, heat_capacity=1.0))
        scene.add_region("outer", mg.Box((0, 0), (1, 1)), temperature=300.0)
        scene.add_region("drop", shape, temperature=300.0)
        scene.add_wall("bottom", contact_angle=contact_angle)
        scene.add_wall("top")
        scene.add_interface(("outer", "drop"), 2.0, dtension_dT=-1e-3)
        return scene

    for scene in (cap(100.0, mg.Cap("bottom", [0.5], 0.25, 100.0)), cap(100.0, mg.Disk((0.5, 0.5), 0.25)),
                  cap(None, mg.Cap("bottom", [0.5], 0.25, 90.0))):
        assert scales.interface_meets_wall(scene)
        assert [f["background_pressure"] for f in scene.config()["fluids"]] == [pytest.approx(8.0)] * 2
        assert "laplace_start" not in scales.derived_defaults(scene)  # a Marangoni drop keeps p = 0
    free = cap(None, mg.Disk((0.5, 0.5), 0.25))
    assert not scales.interface_meets_wall(free)
    assert [f["background_pressure"] for f in free.config()["fluids"]] == [0.0, 0.0]


def test_no_interface_no_defaults(channel):
    scene = channel()
    assert scales.derived_defaults(scene) == {}
    assert all(f["background_pressure"] == 0.0 for f in scene.config()["fluids"])


def test_the_run_prints_and_stores_what_it_derived(tmp_path, capsys):
    pytest.importorskip("marangoni._core")
    sim = drop().build()
    sim.run(t_end=2 * sim.dt_limits()["dt"], progress=True, output=tmp_path / "run.h5")
    err = capsys.readouterr().err
    assert "background pressure (default, 1 x sigma/R, R = 0.25 m): 'outer' 8 Pa, 'drop' 8 Pa" in err
    assert "Laplace start (default, (D-1) sigma/R above the background): region[1] 'drop' 8 Pa" in err
    with h5py.File(tmp_path / "run.h5") as h:
        meta = h["meta"].attrs["derived_defaults"]
    assert "laplace_start" in (meta if isinstance(meta, str) else meta.decode())
    sim = drop(marangoni=True).build()
    sim.run(t_end=2 * sim.dt_limits()["dt"], progress=True, output=tmp_path / "tv.h5")
    assert "transport velocity (default for a Marangoni drop on moving particles, drop 'drop'): beta = 0.3" in capsys.readouterr().err
    with h5py.File(tmp_path / "tv.h5") as h:
        meta = h["meta"].attrs["derived_defaults"]
    assert '"transport_velocity": 0.3' in (meta if isinstance(meta, str) else meta.decode())


def test_a_static_drop_built_with_the_defaults_holds_its_laplace_jump():
    # The issue-19 case: density ratio 2, built as a user would (no background pressure, no
    # initial pressure given). Over the second half of the run, sampled every 0.01, the
    # per-snapshot dp scatters by 6.4 % of sigma/R without the two defaults (the drop rings)
    # and by 1.4 % with them; the mean is off by 1.3 %. Tolerances: issue 3's 3 % on the mean,
    # and 3 % on the scatter.
    pytest.importorskip("marangoni._core")
    from marangoni.validate import _advance, laplace_jump
    R, res = 0.25, 15
    scene = mg.Scene(dim=2, dx=R / res, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), threads=1)
    scene.plausibility_warnings = False
    scene.add_fluid(mg.Fluid("outer", 1.0, 0.05))
    scene.add_fluid(mg.Fluid("drop", 2.0, 0.05))
    scene.add_region("outer", mg.Box((0, 0), (1, 1)))
    scene.add_region("drop", mg.Disk((0.5, 0.5), R))
    scene.add_interface(("outer", "drop"), 1.0)
    core = scene.build().core
    dp = []
    for t in np.linspace(0.01, 2.3, 230):
        _advance(core, t)
        dp.append(laplace_jump(core, 1, R, 1.0) * R)  # in units of sigma / R
    late = np.asarray(dp[115:])
    assert abs(late.mean() - 1.0) < 0.03, late.mean()
    assert late.std() < 0.03, late.std()
