"""Surface-tension validations (issue 3) at one coarse resolution (R = 12 dx).

Tolerances are the issue's; finer resolutions run with ``pytest -m slow`` or
``marangoni validate static-droplet square-droplet oscillating-droplet stability-edge``.
Measured values and their trends with resolution are in docs/validation.md.
"""
import math

import numpy as np
import pytest

pytest.importorskip("marangoni._core")

import marangoni as mg  # noqa: E402
from marangoni import validate as v  # noqa: E402

COARSE = 12


@pytest.fixture(scope="module")
def static_ratio1():
    return v.run_static_droplet(COARSE, "ratio1")


def test_static_droplet_laplace_jump_and_bounded_spurious_currents(static_ratio1):
    row = static_ratio1
    # Laplace: dp = sigma / R (2D), mean p at r < R/2 minus r > 3R/2, time-averaged
    assert row["error"] < 0.03, row
    # over the whole run the spurious currents stay bounded (no slow blow-up): 6.6k steps at the
    # acoustic factor 0.5 (13k at the 0.25 before the stability map), the same simulated time
    assert row["steps"] >= 5_000, row
    assert row["spurious_growth"] < 1.5, row
    assert row["spurious_ca"] < 1e-2, row
    assert row["density_variation"] < 0.01, row


def test_paper_formulation_fails_loudly_at_density_ratio_1000():
    # Eqs 5-6 weight neighbours by mass: across a 1000x mass jump the light particles' density
    # rate explodes within a step or two. The engine must say so, not write NaNs; the Hu & Adams
    # formulation (default for two-phase scenes) runs the same case.
    with pytest.raises(mg.InstabilityError, match="step") as err:
        v.run_static_droplet(COARSE, "ratio1000")
    assert "particle" in str(err.value) and ("time step" in str(err.value) or "sound speed" in str(err.value))


@pytest.mark.slow
def test_static_droplet_density_ratio_1000_hu_adams():
    # Measured (Laplace start, curvature averaged across the band): dp error 2.66 / 0.79 /
    # 1.36 % at R = 10 / 15 / 20 dx, density variation 0.63-0.90 %. Without the band average
    # 10.9 / 7.2 / 5.6 %; the uncompressed start's 5.0 / 0.24 / 0.67 % were means of a ringing
    # of +-90 % of sigma/R. Issue 3 tolerance at the coarse size.
    row = v.run_static_droplet(COARSE, "ratio1000/hu_adams")
    assert row["error"] < 0.03, row
    assert row["spurious_growth"] < 1.5, row
    assert row["density_variation"] < 0.01, row


def test_square_droplet_relaxes_to_a_circle():
    row = v.run_square_droplet(COARSE, "ratio1/hu_adams")
    assert row["circularity"] < 0.02, row
    assert row["error"] < 0.05, row  # dp vs sigma / R_eq, R_eq = side / sqrt(pi)
    assert row["ke_ratio"] < 1e-3, row
    assert row["density_variation"] < 0.01, row


@pytest.mark.slow
def test_square_droplet_paper_formulation():
    # Measured (2026-12-18, background 2 sigma / R0, capillary sound-speed factor 18): dp error
    # 1.3, 0.4, 3.5, 3.5 % at R0 = 10, 12, 15, 20 dx; Hu & Adams 1.4, 0.7, 3.6, 3.8 %.
    row = v.run_square_droplet(COARSE, "ratio1")
    assert row["circularity"] < 0.02 and row["error"] < 0.05 and row["ke_ratio"] < 1e-3, row


def test_viscous_drop_theory_has_lambs_and_the_vacuum_limits():
    # the reference of the oscillating droplet: inviscid limit -> Lamb's omega_0 ...
    R, n = 0.25, 2
    w0 = 2 * math.pi / v.lamb_period_2d(n, 1.0, 1.0, 1.0, R)
    s = v.viscous_drop_mode_2d(n, 1.0, 1.0, 1e-6, 1.0, 1e-6, R)
    assert abs(s.imag / w0 - 1) < 2e-3 and 0 < -s.real < 2e-3 * w0, s
    # ... and a drop in a vacuum (outer fluid 1e-6 as dense) damps at 2 n (n - 1) nu / R^2
    # (Lamb's dissipation method; exact as nu -> 0)
    nu = 1e-3
    s = v.viscous_drop_mode_2d(n, 1.0, 1.0, nu, 1e-6, 1e-9, R)
    assert abs(-s.real / (4 * nu / R**2) - 1) < 0.03, s
    # two equal viscous fluids: the interfacial boundary layer lowers omega by about as much
    # as it damps (its sqrt(i omega) response), the leading behaviour for small nu
    mu = math.sqrt(2 * R / 1e7)
    s = v.viscous_drop_mode_2d(n, 1.0, 1.0, mu, 1.0, mu, R)
    assert abs((w0 - s.imag) / -s.real - 1) < 0.1, s


def test_released_drop_follows_its_normal_mode():
    # The validation releases the drop from rest; the initial-value solution (Talbot inversion)
    # starts at eta(0) and, fitted like the SPH signal, has the normal mode's period (the
    # non-modal start-up shifts the fitted damping by ~2 %, the period by ~0.03 %).
    R, mu = 0.25, math.sqrt(2 * 0.25 / 1000)
    s = v.viscous_drop_mode_2d(2, 1.0, 1.0, mu, 1.0, mu, R)
    t = np.linspace(0.0, 3 * v.lamb_period_2d(2, 1.0, 1.0, 1.0, R), 31)
    y = v.drop_release_2d(t, 2, 1.0, 1.0, mu, 1.0, mu, R)
    assert abs(v.drop_release_2d([1e-4], 2, 1.0, 1.0, mu, 1.0, mu, R)[0] - 1) < 1e-3
    fit = v.fit_damped_cosine(t, y)
    assert abs(fit["omega"] / s.imag - 1) < 2e-3, (fit, s)
    assert abs(fit["gamma"] / -s.real - 1) < 0.05, (fit, s)


def test_oscillating_droplet_period_and_decay():
    row = v.run_oscillating_droplet(COARSE, "ratio1")
    # damped mode-2 period against the viscous linear theory (Lamb's omega_0 in the inviscid
    # limit; at La = 1000 viscosity lengthens the period by 13 %)
    assert row["error"] < 0.05, row
    assert row["damping_rate"] > 0 and row["decay"] < 1.0, row
    assert row["density_variation"] < 0.01, row


@pytest.mark.parametrize("variant", ["ratio1", "ratio1000/hu_adams"])
def test_stability_edge_bounded_inside_the_limit_and_loud_outside(variant):
    rows = v.run_stability_edge(COARSE, variant)
    assert [r["dt_factor"] for r in rows] == [0.5, 1.0, 2.0, 4.0]
    for r in rows:
        if r["status"] == "unstable":
            msg = r["message"]
            assert "step" in msg and "particle" in msg, msg
            assert any(f in msg for f in ("velocity", "position", "density", "speed", "pressure")), msg
            assert "time step" in msg or "sound speed" in msg, msg  # the likely cause
        assert r["status"] != "unbounded", r
    for r in rows:
        if r["dt_factor"] <= 1.0:  # inside the capillary limit: bounded
            assert r["status"] == "stable", r
            assert math.isfinite(r["max_speed"]), r


def test_unstable_run_stops_with_instability_error_not_nan(tmp_path):
    scene = v._two_phase_scene(10, 1, "paper", 0, mg.Disk([0.5, 0.5], 0.25))
    dt_cap = scene.build().dt_limits()["capillary"]
    scene.dt, scene.dt_override = 8 * dt_cap, True
    sim = scene.build()
    out = tmp_path / "blowup.h5"
    with pytest.raises(mg.InstabilityError, match="step"):
        sim.run(5000 * scene.dt, output=out, progress=False)
    run = mg.load(out)
    assert run.failed and "InstabilityError" in run.meta["error"]
    for k in range(len(run) - 1):  # every snapshot before the failure is finite
        frame = run.frame(k)
        assert all(np.all(np.isfinite(frame[f])) for f in ("position", "velocity", "pressure")), k


def test_interface_fields_are_written(tmp_path):
    scene = v._two_phase_scene(10, 1, "paper", 0, mg.Disk([0.5, 0.5], 0.25))
    sim = scene.build()
    out = tmp_path / "drop.h5"
    sim.run(2e-3, every=1e-3, output=out, progress=False)
    frame = mg.load(out).frame(-1)
    for name in ("colour", "normal", "curvature", "surface_delta"):
        assert name in frame, name
    assert frame["normal"].shape == frame["position"].shape
    band = frame["surface_delta"] > 1e-4 / scene.h
    kappa = np.sum(frame["curvature"] * frame["surface_delta"]) / np.sum(frame["surface_delta"])
    assert band.any() and 0.8 < kappa * 0.25 < 1.2  # |n|-weighted curvature ~ 1/R
    text = out.with_suffix(".xdmf").read_text()
    assert 'Name="curvature"' in text and 'Name="normal"' in text


# Finer resolutions at the tolerances: measured shortfalls are stated at each test and
# in docs/validation.md; these fail until the engine meets them.
@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ratio1", "ratio1/hu_adams", "ratio1000/hu_adams"])
def test_static_droplet_3_percent_at_20_across(variant):
    # measured (Laplace start; background 4 sigma/R at ratio 1): paper 1.24 %, hu_adams 0.76 %,
    # ratio 1000 / hu_adams (band-averaged curvature) 1.36 % (docs/validation.md)
    row = v.run_static_droplet(20, variant)
    assert row["error"] < 0.03, row
    assert row["spurious_growth"] < 1.5, row


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ratio1", "ratio1/hu_adams", "ratio1000/hu_adams"])
def test_static_droplet_error_falls_with_resolution(variant):
    # Measured (Laplace start): dp error paper 1.98 / 0.93 / 1.24 %, Hu & Adams 2.12 / 1.01 /
    # 0.76 %, ratio 1000 (band-averaged curvature) 2.66 / 0.79 / 1.36 % at 10 / 15 / 20 dx;
    # at 20 dx it is mostly the curvature's own (kappa_eff R = 0.987-0.991). What the
    # discretisation must do is converge its pressure-CSF balance: |dp - sigma kappa_eff| /
    # (sigma / R) = 2.11 -> 0.18 % (paper), 2.23 -> 0.14 % (Hu & Adams), 2.59 -> 0.50 % (1000).
    coarse, fine = (v.run_static_droplet(r, variant) for r in (10, 20))
    assert fine["error"] < coarse["error"], (coarse["error"], fine["error"])
    assert fine["balance_error"] < 0.5 * coarse["balance_error"], (coarse["balance_error"], fine["balance_error"])
    assert fine["density_variation"] < 0.01, fine


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ratio1", "ratio1/hu_adams"])
def test_square_droplet_fine(variant):
    sq = v.run_square_droplet(20, variant)
    assert sq["circularity"] < 0.02 and sq["error"] < 0.05 and sq["ke_ratio"] < 1e-3, sq


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ratio1", "ratio1/hu_adams"])
def test_oscillating_droplet_fine(variant):
    # measured errors vs resolution: docs/validation.md. The density variation is the largest
    # single-particle |rho/rho0 - 1| over the run: 0.93 / 0.92 % here (paper / Hu & Adams;
    # 1.18-1.23 % with the capillary sound-speed factor 15 instead of 18). A single-particle
    # extreme: its margin, 7 %, is the smallest of these tests.
    osc = v.run_oscillating_droplet(20, variant)
    assert osc["error"] < 0.05, osc
    assert osc["density_variation"] < 0.01, osc
