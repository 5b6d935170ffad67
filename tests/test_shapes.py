"""Regions of any shape: mg.Shape (a signed distance or a mask) and mg.Polar (R(theta))."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import marangoni as mg
from marangoni.casefile import load_case_text, scene_to_toml

R0, A2 = 0.25, 0.05  # a mode-2 perturbed drop, R = R0 (1 + A2 cos 2 theta)


def _scene(dx: float = 0.02, interface: bool = True, temperature: float | None = None) -> mg.Scene:
    scene = mg.Scene(dim=2, dx=dx, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), velocity_scale=0.1)
    scene.add_fluid(mg.Fluid("ambient", density=1.0, viscosity=0.01))
    scene.add_fluid(mg.Fluid("drop", density=1.0, viscosity=0.01))
    scene.add_region("ambient", mg.Box((0, 0), (1, 1)), temperature=temperature)
    if interface:
        scene.add_interface(("ambient", "drop"), 1.0)
    return scene


def _drop(scene: mg.Scene) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    particles = scene.particles()
    return (particles["phase"] == 1) & (particles["kind"] == 0), particles


def test_polar_contains_and_bounds():
    p = mg.Polar((0.5, 0.5), lambda th: R0 * (1 + A2 * np.cos(2 * th)))
    pts = np.array([[0.5 + 0.26, 0.5], [0.5 + 0.24, 0.5], [0.5, 0.5 + 0.24], [0.5, 0.5 + 0.23]])
    # along x the radius is 0.2625, along y 0.2375
    assert p.contains(pts).tolist() == [True, True, False, True]
    lo, hi = p.bounds()
    assert lo == pytest.approx([0.5 - R0 * (1 + A2), 0.5 - R0 * (1 - A2)], abs=1e-6)
    assert hi == pytest.approx([0.5 + R0 * (1 + A2), 0.5 + R0 * (1 - A2)], abs=1e-6)
    # the mode form is the same shape
    modes = mg.Polar((0.5, 0.5), R0, modes=[(2, A2)])
    th = np.linspace(-math.pi, math.pi, 17)
    assert modes.radius_at(th) == pytest.approx(p.radius_at(th), rel=1e-12)
    assert modes.equivalent_radius() == pytest.approx(R0 * math.sqrt(1 + A2**2 / 2), rel=1e-9)


def test_shape_signed_distance_and_mask():
    dist = mg.Shape(lambda p: np.hypot(p[:, 0] - 0.5, p[:, 1] - 0.5) - 0.2)
    mask = mg.Shape(lambda p: p[:, 0] < 0.3)
    pts = np.array([[0.5, 0.5], [0.5, 0.69], [0.5, 0.71], [0.29, 0.9], [0.31, 0.9]])
    assert dist.contains(pts).tolist() == [True, True, False, False, False]
    assert mask.contains(pts).tolist() == [False, False, False, True, False]
    assert dist.bounds() is None


def test_perturbed_drop_through_add_region():
    dx = 0.01
    scene = _scene(dx, temperature=290.0)
    region = scene.add_region("drop", mg.Polar((0.5, 0.5), lambda th: R0 * (1 + A2 * np.cos(2 * th))),
                              velocity=(0.1, 0.0), temperature=300.0, pressure=4.0)
    assert region.temperature == 300.0 and scene.regions[-1] is region
    drop, particles = _drop(scene)
    pos = particles["position"]
    d = pos - 0.5
    expect = np.hypot(d[:, 0], d[:, 1]) <= R0 * (1 + A2 * np.cos(2 * np.arctan2(d[:, 1], d[:, 0]))) + 1e-9 * dx
    assert np.array_equal(drop, expect & (particles["kind"] == 0))
    area = math.pi * R0**2 * (1 + A2**2 / 2)
    assert drop.sum() * dx**2 == pytest.approx(area, rel=0.01)
    # elongated along x, squeezed along y, to within a lattice spacing
    assert np.abs(d[drop, 0]).max() == pytest.approx(R0 * (1 + A2), abs=dx)
    assert np.abs(d[drop, 1]).max() == pytest.approx(R0 * (1 - A2), abs=dx)
    # the region's initial fields are on its particles only
    assert np.all(particles["velocity"][drop] == [0.1, 0.0]) and np.all(particles["velocity"][~drop] == 0.0)
    assert np.all(particles["temperature"][drop] == 300.0) and np.all(particles["temperature"][~drop] == 290.0)
    assert np.all(particles["density"][drop] > 1.0) and np.all(particles["density"][~drop] == 1.0)


def test_shape_from_the_disk_distance_fills_the_disk_sites():
    a, b = _scene(temperature=290.0), _scene(temperature=290.0)
    a.length_scale = b.length_scale = 0.2  # a Shape gives no drop radius for the sound speed
    # pressure 0: a Disk drop would otherwise start at its Laplace pressure (a Shape has no radius)
    a.add_region("drop", mg.Disk((0.5, 0.5), 0.2), temperature=310.0, pressure=0.0)
    b.add_region("drop", mg.Shape(lambda p: np.hypot(p[:, 0] - 0.5, p[:, 1] - 0.5) - 0.2), temperature=310.0)
    pa, pb = a.particles(), b.particles()
    assert (pa["phase"] == 1).sum() > 100
    for key in ("position", "phase", "mass", "density", "temperature"):
        assert np.array_equal(pa[key], pb[key]), key


def test_shape_errors():
    scene = _scene()
    with pytest.raises(ValueError, match=r"region\[1\]\.shape = .*inside the domain"):
        scene.add_region("drop", mg.Shape(lambda p: p[:, 0] < 0.3, bounds=((-0.5, 0), (0.3, 1))))
    with pytest.raises(ValueError, match=r"region\[1\]\.shape\.fn"):
        scene.add_region("drop", mg.Shape("not a function"))
    scene.add_region("drop", mg.Shape(lambda p: np.zeros(3)))
    with pytest.raises(ValueError, match=r"shape\.fn\(points\)"):
        scene.particles()
    with pytest.raises(ValueError, match="used in 2D"):
        s3 = mg.Scene(dim=3, dx=0.1, domain_min=(0, 0, 0), domain_max=(1, 1, 1))
        s3.add_fluid(mg.Fluid("a", density=1.0, viscosity=0.0))
        s3.add_region("a", mg.Polar((0.5, 0.5, 0.5), 0.2))
    with pytest.raises(ValueError, match=r"modes\[0\]"):
        _scene().add_region("drop", mg.Polar((0.5, 0.5), 0.2, modes=[(2.5, 0.1)]))


def test_to_dict_refuses_a_python_function_shape_naming_the_region():
    scene = _scene()
    scene.add_region("drop", mg.Shape(lambda p: p[:, 0] < 0.3))
    with pytest.raises(ValueError, match=r"regions\[1\]\.shape"):
        scene.to_dict()
    with pytest.raises(ValueError, match=r"regions\[1\]\.shape"):
        scene_to_toml(scene)
    assert scene.to_dict(strict=False)["regions"][1]["shape"].startswith("<Shape(")
    callable_polar = _scene()
    callable_polar.add_region("drop", mg.Polar((0.5, 0.5), lambda th: 0.2 + 0 * th))
    with pytest.raises(ValueError, match=r"regions\[1\]\.shape"):
        callable_polar.to_dict()


def test_polar_with_modes_round_trips_through_toml():
    scene = _scene()
    scene.add_region("drop", mg.Polar((0.5, 0.5), R0, modes=[(2, A2), (3, -0.02)]), pressure=4.0)
    text = scene_to_toml(scene)
    assert "polar = { center = [0.5, 0.5], radius = 0.25, modes = [[2, 0.05], [3, -0.02]] }" in text
    again, _ = load_case_text(text)
    assert again.to_dict() == scene.to_dict()
    (ca, pa), (cb, pb) = scene.arrays(), again.arrays()
    assert ca == cb
    for key in pa:
        assert np.array_equal(pa[key], pb[key]), key


def test_polar_case_file_errors_are_located():
    text = scene_to_toml(_scene()) + '\n[[region]]\nfluid = "drop"\nshape = { polar = { center = [0.5, 0.5], radius = 0.2, modes = [2, 0.1] } }\n'
    with pytest.raises(mg.CaseError, match=r"region\[1\]\.shape\.polar\.modes"):
        load_case_text(text)


def test_resolution_warnings_and_capillary_length_of_free_shapes():
    dx = 0.02
    scene = _scene(dx)
    scene.add_region("drop", mg.Polar((0.3, 0.5), 3 * dx, modes=[(2, 0.05)]))
    scene.add_region("drop", mg.Shape(lambda p: np.hypot(p[:, 0] - 0.7, p[:, 1] - 0.5) - 3 * dx))
    # a layer reaching the sides is no drop
    scene.add_region("drop", mg.Shape(lambda p: p[:, 1] < 0.1))
    msgs = scene.resolution_warnings()
    assert len(msgs) == 2
    assert msgs[0].startswith("regions[1] (Polar of fluid 'drop'): equivalent radius (of the same area) = 3")
    assert msgs[1].startswith("regions[2] (Shape of fluid 'drop'): equivalent radius (of the enclosed lattice area) = ")
    per = float(msgs[1].split(" = ")[1].split(" dx")[0])
    assert per == pytest.approx(3.0, abs=0.3)
    # the Polar drop sets the capillary length (a Shape says nothing about a radius)
    assert scene.capillary_length() == pytest.approx(scene.regions[1].shape.equivalent_radius())
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        assert _scene().add_region("drop", mg.Polar((0.5, 0.5), 0.2)) is not None


def test_a_scene_with_a_function_shape_builds_and_writes_its_output(tmp_path):
    pytest.importorskip("marangoni._core")
    scene = _scene(dx=0.05)
    scene.length_scale = 0.25
    scene.add_region("drop", mg.Shape(lambda p: np.hypot(p[:, 0] - 0.5, p[:, 1] - 0.5) - 0.25))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = scene.build()
    sim.run(t_end=0.0, output=tmp_path / "run.h5", progress=False)
    run = mg.load(tmp_path / "run.h5")
    assert sim.scene is scene
    assert run.meta["scene"]["regions"][1]["shape"].startswith("<Shape(")  # described, not refused
