"""Validations against analytical solutions at coarse, CI-sized resolutions.

Finer resolutions run with ``marangoni validate NAME`` or ``pytest -m slow``.
"""
import pytest

pytest.importorskip("marangoni._core")

from marangoni.validate import run_hydrostatic, run_poiseuille  # noqa: E402


def test_poiseuille_matches_series_solution_at_30_across():
    row = run_poiseuille(resolution=30)
    # L2 error against Morris et al. (1997) eq 21 at t/(L^2/nu) = 0.0225, 0.1125, 0.5.
    assert row["error"] < 0.02, row
    assert all(e < 0.02 for e in row["errors_at_times"].values()), row
    assert row["density_variation"] < 0.01, row


def test_poiseuille_error_falls_with_resolution():
    coarse = run_poiseuille(resolution=15)
    fine = run_poiseuille(resolution=30)
    assert fine["error"] < 0.6 * coarse["error"], (coarse["error"], fine["error"])


def test_poiseuille_grad_h_variant_agrees():
    row = run_poiseuille(resolution=30, variant="grad_h")
    assert row["error"] < 0.02, row


def test_hydrostatic_pressure_matches_rho_g_depth():
    row = run_hydrostatic(resolution=20)
    # p vs rho0 g (eta - y) below the top 3 layers, after 1 s (~10 sloshing periods sqrt(H/g)).
    assert row["error"] < 0.02, row
    # at rest: residual motion far below the gravity-wave speed sqrt(g H)
    assert row["max_speed_over_sqrt_gH"] < 0.05, row


@pytest.mark.slow
@pytest.mark.parametrize("res", [30, 40])
def test_hydrostatic_fine(res):
    assert run_hydrostatic(resolution=res)["error"] < 0.02


@pytest.mark.slow
def test_poiseuille_fine():
    assert run_poiseuille(resolution=45)["error"] < 0.01
