"""The interface-breakdown check: stray particles counted, written, and warned about once."""

from __future__ import annotations

import warnings

import h5py
import numpy as np
import pytest

import marangoni as mg
from conftest import square_drop_scene as _drop
from marangoni.simulation import STRAY_FRACTION


@pytest.fixture
def core():
    return pytest.importorskip("marangoni._core")


def test_a_relaxing_drop_keeps_a_sharp_interface(core):
    sim = _drop().build()
    assert sim.stray_particles() == {"outer": 0, "drop": 0}  # counted from the first forces
    with warnings.catch_warnings():
        warnings.simplefilter("error", mg.InterfaceBreakdownWarning)
        sim.run(0.2, every=0.05, progress=False)
    # Corners collapse and the drop rings; no particle of either fluid ends up inside the other.
    assert [row["stray_particles"] for row in sim.history] == [0] * len(sim.history)


def test_mixed_fluids_are_counted_written_and_warned_about_once(core, tmp_path):
    sim = _drop().build()
    rng = np.random.default_rng(7)
    phase = sim.phase
    fluid = sim.kind == 0
    phase[fluid] = rng.integers(0, 2, int(fluid.sum()))
    sim.set_field("phase", phase.astype(float))
    out = tmp_path / "mixed.h5"
    with pytest.warns(mg.InterfaceBreakdownWarning) as caught:
        sim.run(0.01, every=0.005, output=out, progress=False)
    breakdown = [w for w in caught if issubclass(w.category, mg.InterfaceBreakdownWarning)]
    assert len(breakdown) == 1
    text = str(breakdown[0].message)
    assert "fluid 'outer' inside 'drop'" in text and "fluid 'drop' inside 'outer'" in text and "step" in text
    stray = sim.stray_particles()
    # A random 50/50 mix leaves each particle's own fluid near half of its neighbourhood
    # (its own weight tips many above): well beyond the warning threshold either way.
    assert min(stray.values()) > 0 and sum(stray.values()) > 10 * STRAY_FRACTION * int(fluid.sum())
    with h5py.File(out, "r") as f:
        column = f["diagnostics/stray_particles"][()]
    assert len(column) == 3 and np.all(column > 0)
    assert int(column[-1]) == sum(stray.values())


def test_no_interface_no_count(core):
    scene = mg.Scene(dim=2, dx=0.05, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), velocity_scale=1.0)
    scene.add_fluid(mg.Fluid("water", 1.0, 0.01))
    scene.add_region("water", mg.Box((0, 0), (1, 1)))
    sim = scene.build()
    assert sim.stray_particles() is None
    assert "stray_particles" not in sim.diagnostics()


def _disk_scene(radius_dx: float, interface: bool = True) -> mg.Scene:
    dx = 0.02
    scene = mg.Scene(dim=2, dx=dx, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), length_scale=0.2)
    scene.add_fluid(mg.Fluid("outer", 1.0, 0.05))
    scene.add_fluid(mg.Fluid("drop", 1.0, 0.05))
    scene.add_region("outer", mg.Box((0, 0), (1, 1)))
    scene.add_region("drop", mg.Disk((0.5, 0.5), radius_dx * dx))
    if interface:
        scene.add_interface(("outer", "drop"), 0.02)
    return scene


def test_a_drop_under_five_particles_per_radius_is_named():
    (msg,) = _disk_scene(4.0).resolution_warnings()
    assert "regions[1]" in msg and "fluid 'drop'" in msg and "radius = 4 dx" in msg and "dx <= 0.016 m" in msg
    assert _disk_scene(5.0).resolution_warnings() == []
    assert _disk_scene(4.0, interface=False).resolution_warnings() == []  # no curvature to resolve


def test_a_box_drop_is_checked_by_its_equivalent_radius_and_a_layer_is_not():
    def scene(lo, hi):
        sc = _disk_scene(6.0)
        sc.regions[1].shape = mg.Box(lo, hi)
        return sc

    dx = 0.02
    (msg,) = scene((0.4, 0.4), (0.4 + 8 * dx, 0.4 + 8 * dx)).resolution_warnings()  # R_eq = 8 / sqrt(pi) dx
    assert "Box of fluid 'drop'" in msg and "equivalent radius (of the same area) = 4.51 dx" in msg, msg
    assert scene((0.4, 0.4), (0.4 + 9 * dx, 0.4 + 9 * dx)).resolution_warnings() == []  # 5.08 dx
    assert scene((0.0, 0.4), (1.0, 0.4 + 2 * dx)).resolution_warnings() == []  # a flat layer: nothing to curve


def test_build_warns_for_an_under_resolved_drop(core):
    with pytest.warns(mg.ResolutionWarning, match="regions\\[1\\]"):
        _disk_scene(3.0).build()
    with warnings.catch_warnings():
        warnings.simplefilter("error", mg.ResolutionWarning)
        _disk_scene(6.0).build()
