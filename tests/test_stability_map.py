"""The stability map's knobs and classification (issue 23, item 1); the map itself is measured
by ``marangoni stability-map`` (docs/benchmarks.md), not in the default run."""

from __future__ import annotations

import pytest

import marangoni as mg
from marangoni import stability_map as sm
from marangoni.engine_config import DEFAULT_CFL
from marangoni.scene import Disk
from marangoni.validate import StaticDropletParams, _two_phase_scene
from marangoni.validation_params import ParameterError


def _drop(**step):
    # uncompressed start: the Laplace start's density would depend on the sound speed scaled below
    return _two_phase_scene(10, 1, "hu_adams", 1, Disk([0.5, 0.5], 0.25), inner_pressure=0.0, params=StaticDropletParams(**step))


def test_step_params_scale_the_limit_they_name_and_the_sound_speed():
    pytest.importorskip("marangoni._core")
    base = _drop().build().dt_limits()
    acoustic = _drop(cfl_limit="acoustic", cfl_scale=1.5).build().dt_limits()
    assert acoustic["acoustic"] == pytest.approx(1.5 * base["acoustic"], rel=1e-12)
    for k in ("viscous", "capillary", "force"):
        assert acoustic[k] == pytest.approx(base[k], rel=1e-12)
    # every factor at once (the acoustic one at 2 x 0.5 is the engine's cap, 1.0)
    every = _drop(cfl_scale=2.0).build().dt_limits()
    for k in ("acoustic", "viscous", "capillary", "force"):
        assert every[k] == pytest.approx(2 * base[k], rel=1e-12), k
    viscous = _drop(cfl_limit="viscous", cfl_scale=4.0).build().dt_limits()
    assert viscous["viscous"] == pytest.approx(4 * base["viscous"], rel=1e-12)
    # the acoustic step is ~ h / c: half the sound speed, twice the step
    slow = _drop(sound_speed_scale=0.5)
    assert slow.cfl == _drop().cfl
    assert slow.build().dt_limits()["acoustic"] == pytest.approx(2 * base["acoustic"], rel=1e-12)
    assert _drop().cfl == DEFAULT_CFL  # the defaults leave the scene untouched


def test_step_params_refuse_what_the_engine_would_not_take():
    with pytest.raises(ParameterError, match="cfl_scale"):
        StaticDropletParams(cfl_scale=8.0)
    # 4 x the acoustic 0.5 is above the engine's 1.0: refused naming the limit, before any run
    with pytest.raises(ParameterError, match=r"cfl_scale.*acoustic.*at most 2"):
        StaticDropletParams(cfl_limit="acoustic", cfl_scale=4.0)
    StaticDropletParams(cfl_limit="viscous", cfl_scale=4.0)  # 0.5: the viscous cap
    with pytest.raises(ParameterError, match="cfl_limit"):
        StaticDropletParams(cfl_limit="sonic")


def _row(params=None, **kw):
    row = {"case": "static-droplet", "variant": "ratio1", "resolution": 10, "status": "ok", "parameters": params or {},
           "error": 0.02, "density_variation": 0.006, "spurious_ca": 1.2e-3, "steps": 1000}
    row.update(kw)
    return row


def test_classification_against_the_default_step_run_of_the_same_physics():
    rows = sm.classify([
        _row(),
        _row({"cfl_scale": 2.0}, steps=500, error=0.025),                   # within 2 x + 1 point
        _row({"cfl_scale": 4.0}, steps=250, error=0.051),                   # 0.051 > 2 x 0.02 + 0.01
        _row({"cfl_limit": "acoustic", "cfl_scale": 2.0}, spurious_ca=2.5e-3),
        _row({"sound_speed_scale": 0.5}, density_variation=0.024),         # > 1 % and > 1.5 x
        _row({"sound_speed_scale": 0.71}, density_variation=0.0089),       # below 1 %: compressible but fine
        _row({"cfl_scale": 0.25}, status="failed", failed="InstabilityError: particle 3 ..."),
        _row({"cfl_limit": "viscous", "cfl_scale": 4.0}, status="failed", failed="KeyError: 'x'"),
        _row({"rho_drop": 10.0}, error=0.08),
        _row({"rho_drop": 10.0, "cfl_scale": 2.0}, error=0.09, steps=500),   # against the rho 10 run, not rho 1
        _row({"mu_drop": 0.5}, error=0.15),                                   # absolute bound, default step
        _row({"mu_drop": 0.5, "cfl_scale": 2.0}, error=0.16, density_variation=0.05),  # not fine against a bad default
    ])
    assert [r["map_class"] for r in rows] == ["stable", "stable", "noisy", "noisy", "noisy", "stable", "failed", "bug",
                                              "stable", "stable", "noisy", "noisy"]
    assert rows[1]["step_gain"] == 2.0 and rows[2]["step_gain"] == 4.0
    assert "spurious Ca" in rows[3]["map_reason"] and "density variation" in rows[4]["map_reason"]
    assert "error 0.15 > 0.1" in rows[10]["map_reason"]
    assert "density variation 0.05 > 0.03" in rows[11]["map_reason"]


def test_the_map_tasks_are_unique_and_valid():
    tasks = sm.map_tasks(10)
    assert len({t.key for t in tasks}) == len(tasks)
    names = {t.name for t in tasks}
    assert names == {c for c, _ in sm.MAP_CASES}
    assert all(isinstance(t.params, mg.validation_params.StepParams) for t in tasks)
    # every case has its default-step reference
    for case, variant in sm.MAP_CASES:
        assert any(t.name == case and t.variant == variant and not t.parameters for t in tasks)
