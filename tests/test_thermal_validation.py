"""Heat-transfer and Marangoni validations with the engine, at CI-sized resolutions
(``marangoni validate NAME`` runs the finer ones; the issue's full tolerances for the
two-layer channel and drop migration are the ``slow`` tests)."""
import numpy as np
import pytest

pytest.importorskip("marangoni._core")

import marangoni as mg  # noqa: E402
from marangoni import thermal as th  # noqa: E402
from marangoni.validate_thermal import flat_interface_viscosity_ratio  # noqa: E402
from marangoni.validate_thermal import DropMigrationParams  # noqa: E402
from marangoni.validate_thermal import (  # noqa: E402
    run_drop_migration, run_ma_bothe, run_pendse_esmaeeli, run_thermocapillary_edge, run_two_slab, run_wall_conduction)


@pytest.mark.parametrize("variant", ["k4", "k0.25"])
def test_two_slab_interface_temperature(variant):
    row = run_two_slab(resolution=20, variant=variant)
    assert row["error"] < 0.005, row  # issue: within 0.5 % of the series-resistance value
    assert row["max_speed"] < 1e-12, row


def test_two_slab_at_an_odd_resolution_uses_the_lattice_interface():
    # 9 rows across: the phase boundary falls half a spacing off H/2 and the slabs are 4 and 5
    # rows thick; the exact series-resistance value follows (2.3 % off if H/2 were assumed)
    row = run_two_slab(resolution=9, variant="k4")
    assert row["T_exact"] != pytest.approx(302.0), row
    assert row["error"] < 0.005, row
    with pytest.raises(ValueError, match=r"resolution = 5 .*line fit needs 2 \(resolution >= 6\)"):
        run_two_slab(resolution=5, variant="k4")


def test_adiabatic_box_conserves_thermal_energy():
    row = run_wall_conduction(resolution=20, variant="adiabatic")
    assert row["error"] < 1e-3, row  # issue: sum m c_p T constant to 0.1 %
    assert row["spread"] < 0.05, row  # and the halves mix


def test_fixed_walls_give_a_linear_profile():
    row = run_wall_conduction(resolution=20, variant="fixed")
    assert row["linearity"] < 0.01, row
    # the mirrored dummy temperature 2 T_w - T_fluid puts the Dirichlet point at the wall
    # surface (holding T_w on the dummy layers put it ~0.56 dx outside; a 1D model of the
    # mirror predicts 0.009 dx)
    assert abs(row["wall_offset_dx"]) < 0.05, row
    assert row["error"] < 0.01, row


def test_pendse_esmaeeli_coarse_run_has_the_right_fields():
    row = run_pendse_esmaeeli(resolution=10, variant="k1")
    assert row["error_T_liu"] < 0.01, row  # Liu et al.'s norm ||T - T_ex|| / ||T_ex||
    assert row["error"] < 0.05, row  # relative to T - T_c
    # sign and size of the interface flow, over the last 30 % of the run as the migration
    # validations read their plateaus: on moving particles the samples at 0.7-1.0 t_end swing
    # by 10 % (0.80 / 0.74 / 0.74 / 0.70 of the exact value with the interface's gradient, the
    # default; 0.76 / 0.77 / 0.76 / 0.72 with each particle's own; mean 0.74 / 0.75)
    assert 0.7 < row["U_max_mean"] / row["U_max_exact"] < 1.1, row
    assert row["density_variation"] < 0.01, row
    # the per-sample errors end at the reported ones
    assert list(row["error_u_at"]) == ["0.7", "0.8", "0.9", "1"]
    assert row["error_u_at"]["1"] == pytest.approx(row["error_u"], rel=1e-12)
    assert row["error_Umax_at"]["1"] == pytest.approx(row["error_Umax"], rel=1e-12)


def test_held_unequal_layers_keep_the_fluid_on_its_side():
    # 'unequal': b = 1.5 a, k_top/k_bottom = 0.5 and mu_top/mu_bottom = 0.292, the ratio at which
    # the flat interface balances the normal stress, so held particles are a valid model.
    # The interface carries the normal viscous stress jump 2[mu] dv/dy only with the
    # (grad v)^T grad mu term (the variant's viscous_transpose; the central viscous form, the
    # Scene's default for moving particles, carries it too): without it the cos mode of v beside
    # the interface was -0.10 U_max off the exact field (fluid crossing the interface), with it
    # 0.003 (0.004 with the central form).
    row = run_pendse_esmaeeli(resolution=10, variant="unequal/eulerian")
    assert row["b_over_a"] == 1.5 and row["mu_top_over_bottom"] == pytest.approx(0.2922, abs=1e-4), row
    assert abs(row["interface_crossing"]) < 0.03, row
    assert row["error"] < 0.01, row
    # first order from the CSF band as for k1/eulerian (|u| 10.8 %, U_max 10.6 % at 10 across);
    # measured 12.5 / 9.1 % here, 7.6 / 4.3 % at 20 across (central form: 13.7 / 8.9, 9.3 / 2.1 %)
    assert row["error_u"] < 0.15 and row["error_Umax"] < 0.12, row


def test_the_unequal_case_rounds_the_bottom_layer_and_keeps_the_balance():
    # at an odd resolution 1.5 a is not a whole number of spacings: b is rounded and the
    # viscosity ratio follows the rounded layers, so the reference stays exact
    row = run_pendse_esmaeeli(resolution=5, variant="unequal/eulerian", t_end=0.01)
    assert row["b_over_a"] == pytest.approx(8 / 5), row  # 7.5 -> 8 spacings
    assert row["mu_top_over_bottom"] == pytest.approx(flat_interface_viscosity_ratio(1.0, 1.6, 2.0)), row


def test_drop_migration_sign_switch_and_force_balance():
    on = run_drop_migration(resolution=8, variant="box6")
    assert on["moves_to_hot"] and on["interface_flow_hot_to_cold"], on
    assert 0.6 < on["U_over_U2D"] < 1.1, on  # confined box of 6 R at R = 8 dx
    # closed interface: force-free. The engine removes the CSF's own net force each step
    # (Config.csf_balance); what it removed is reported, and at this Ca it is small anyway.
    assert on["surface_force_ratio"] < 1e-9, on
    assert on["surface_force_removed_ratio"] < 0.05, on
    off = run_drop_migration(resolution=8, variant="box6/no_marangoni", surface_force=False)
    assert abs(off["U"]) < 0.02 * on["U"], (on["U"], off["U"])


def test_drop_migration_with_the_laplace_gauge_box_study():
    # With the Laplace-pressure gauge the drop's inner pressure sigma/R no longer acts on the
    # deforming arrangement and resists the circulation (U/U_2D 0.82 -> 1.05 in the 10 R box
    # at R = 8 dx). Box-size study: the confined box is the slower one.
    small = run_drop_migration(resolution=8, variant="box6/gauge", surface_force=False)
    large = run_drop_migration(resolution=8, variant="box10/gauge", surface_force=False)
    assert large["moves_to_hot"] and large["interface_flow_hot_to_cold"], large
    assert abs(large["U_over_U2D"] - 1.0) < 0.10, large
    assert small["U"] < large["U"], (small["U_over_U2D"], large["U_over_U2D"])


def test_ma_bothe_drop_reaches_a_steady_plateau():
    # Herrmann / Ma & Bothe: Re = Ma = 0.72, property ratios 0.5. The terminal velocity is
    # steady; before the closed-interface balance the CSF's own net force swung it by +-50 %
    # (0.166-0.258 U_ref at this size), with it the plateau holds within 13 % (measured; 10 %
    # and 0.205 U_ref with the Marangoni drop's default transport velocity, 0.185 without).
    row = run_ma_bothe(resolution=6, variant="box8")
    t = np.asarray(row["time_history_over_t_ref"])
    v = np.asarray(row["velocity_history_over_U_ref"])[t >= 1.5]
    assert v.min() > 0, row  # towards the hot wall throughout
    assert (v.max() - v.min()) / v.mean() < 0.2, v
    # a confined box of 8 R at R = 6 dx: below the unbounded 0.2222 U_ref, not far below
    assert 0.7 < row["U_over_U_ref"] / row["U_2D_over_U_ref"] < 1.05, row


def test_a_viscous_drop_migrates_at_the_newtonian_stress_balance():
    # The Laplacian viscous form's jump condition [mu dv/dn] = -f leaves out [mu] kappa u_t of
    # the Newtonian tangential stress; in the 2D stream-function solution that slows a drop of
    # viscosity ratio lam to 4 (1 + lam) / (2 + 6 lam) = 0.80 of U_2D at lam = 3 (docs/physics.md).
    # The Scene's default for unequal viscosities, the central form, carries it. Measured at
    # R = 8 dx (10 R box, 4 R^2/nu, the viscosity split of the Marangoni traction): central
    # 0.849 U_2D, Laplacian 0.715, a ratio of 0.842 (0.863 with the CSF's split).
    P = DropMigrationParams(viscosity_ratio=3.0)
    central = run_drop_migration(resolution=8, variant="box10", surface_force=False, params=P)
    laplacian = run_drop_migration(resolution=8, variant="box10", surface_force=False,
                                   params=P.replace(viscous_form="laplacian"))
    assert abs(laplacian["U"] / central["U"] - 0.80) < 0.08, (laplacian["U_over_U2D"], central["U_over_U2D"])
    # U_2D's dependence on lam is the drop's: split by viscosity, the Marangoni traction spread
    # over the band opens no velocity jump across it, whose slip made a drop move at
    # 1 + (w / 2R)(lam - 1) of its speed (w ~ 2 dx). Measured U/U_2D at lam = 3 and 1/3:
    # 0.849 and 0.858 (1.097 and 0.721, a ratio of 1.52, with the CSF's equal split). What is
    # left, common to both, is the pressure level's error (~15 %, removed by the Laplace gauge).
    thin = run_drop_migration(resolution=8, variant="box10", surface_force=False, params=P.replace(viscosity_ratio=1.0 / 3.0))
    assert abs(central["U_over_U2D"] / thin["U_over_U2D"] - 1.0) < 0.08, (central["U_over_U2D"], thin["U_over_U2D"])
    assert min(central["U_over_U2D"], thin["U_over_U2D"]) > 0.75, (central["U_over_U2D"], thin["U_over_U2D"])


def test_a_drop_migrates_at_its_ygb_fraction_whatever_its_conductivity():
    # The conductivity ratio should enter only through U_2D. Each band particle taking the
    # Marangoni stress with its own grad T gave the band the outer side's tangential gradient
    # G (1 + B R^2 / r^2) off the interface, B = (k_o - k_d) / (k_o + k_d): measured at 8 dx
    # (10 R box, 4 R^2/nu, lam = 1) U/U_2D = 0.999 / 0.849 / 0.771 at conductivity ratio 3 / 1 /
    # 1/3, +17.7 and -9.2 % off the equal-conductivity drop. With the interface's gradient
    # (Scene.marangoni_gradient, default): 0.897 / 0.849 / 0.803, +5.6 and -5.5 %.
    P = DropMigrationParams()
    runs = {k: run_drop_migration(resolution=8, variant="box10", surface_force=False, params=P.replace(conductivity_ratio=k))["U_over_U2D"]
            for k in (1.0, 3.0, 1.0 / 3.0)}
    for k in (3.0, 1.0 / 3.0):
        assert abs(runs[k] / runs[1.0] - 1.0) < 0.08, runs


def test_the_closed_interface_balance_adds_no_marangoni_drive():
    # The balance removes the CSF's net force (from curvature errors, which grow as a
    # migrating drop's poles part). Taken out as a uniform traction, that force's tangential
    # part has the angular mode of the Marangoni stress and drives the drop like one: the
    # cos mode of the tangential surface force, pi |sigma_T| G R for this drop, grew from 1.032
    # at 1 R^2/nu to 1.085 at 4 (here: 8 dx, lam = 3, gauge) and the drop sped up. The normal
    # traction (the default) holds it: 0.996 -> 0.999 (T stays linear, so the exact mode is fixed).
    from marangoni.validate_thermal import _advance, _build, _migration_scene

    P = DropMigrationParams(viscosity_ratio=3.0)
    R, Lb, res = P.R, 10.0 * P.R, 8
    scene = _migration_scene(R / res, Lb, R, P.G, P.T_mid, {"outer": (1, 1, 1, 1), "drop": (1, 3.0, 1, 1)},
                             P.sigma_0, P.sigma_T, threads=1, velocity_scale=abs(P.sigma_T) * P.G * R, laplace_gauge=True)
    core = _build(scene).core
    fluid = core.kind == 0
    drop = fluid & (core.phase == 1)

    def mode() -> float:
        x, m = core.position, core.mass
        yc = float(np.sum(m[drop] * x[drop, 1]) / m[drop].sum())
        rel = x - np.array([0.5 * Lb, yc])
        r = np.linalg.norm(rel, axis=1)
        et = np.stack([-rel[:, 1], rel[:, 0]], axis=1) / np.maximum(r, 1e-300)[:, None]
        a_t = np.sum(core.get_field("surface_acceleration") * et, axis=1)
        return float(np.sum((m * a_t * rel[:, 0] / np.maximum(r, 1e-300))[fluid])) / (abs(P.sigma_T) * P.G * R * np.pi)

    _advance(core, 1.0)
    early = mode()
    _advance(core, 4.0)
    late = mode()
    assert abs(early - 1.0) < 0.05, early
    assert abs(late / early - 1.0) < 0.02, (early, late)


def test_ma_bothe_plateau_holds_to_ten_reference_times_with_the_defaults():
    # Issue 19 items 6 and 9: on moving particles the drop used to decay to half its speed by
    # 10 t_ref (0.106 U_ref here, 6 dx, 12 R box, with transport_velocity = 0). The Scene's
    # default transport velocity for a Marangoni drop holds it: measured 0.190 U_ref (0.85 of
    # the creeping-flow 0.2222) over the last 30 %, 0.89 of its 1.5-4 t_ref mean (0.54 without);
    # 0.212 / 0.220 at 8 / 12 dx. 6 dx is the coarsest drop the scheme resolves; its 4 t_ref
    # plateau is 0.83-0.92 of the reference.
    row = run_ma_bothe(resolution=6, variant="box12", t_end=10.0)
    t = np.asarray(row["time_history_over_t_ref"])
    v = np.asarray(row["velocity_history_over_U_ref"])
    early = v[(t >= 1.5) & (t <= 4.0)].mean()
    assert row["U"] / row["U_2D"] > 0.75, row["U_over_U_ref"]
    assert row["U_over_U_ref"] > 0.8 * early, (row["U_over_U_ref"], early)  # no decay (0.54 of it without)


def test_simulation_prints_and_stores_dimensionless_groups(tmp_path, capsys):
    scene = mg.Scene(dim=2, dx=0.125, domain_min=(0, 0), domain_max=(3, 3), periodic=(True, False))
    for name in ("outer", "drop"):
        scene.add_fluid(mg.Fluid(name, density=1.0, viscosity=1.0, conductivity=1.0, heat_capacity=1.0, sound_speed=20.0))
    scene.add_region("outer", mg.Box((0, 0), (3, 3)), temperature=11.5)
    scene.add_region("drop", mg.Disk((1.5, 1.5), 0.75), temperature=11.5)
    scene.add_wall("bottom", thermal="fixed", temperature=13.0)
    scene.add_wall("top", thermal="fixed", temperature=10.0)
    scene.add_interface(("outer", "drop"), 4.0, dtension_dT=-0.1, T_ref=11.5)
    with pytest.warns(UserWarning):  # non-SI property values
        sim = scene.build()
    assert sim.dimensionless["U_ref"] == pytest.approx(0.1 * 1.0 * 0.75)
    sim.run(t_end=sim.dt_limits()["dt"] * 2.5, output=tmp_path / "run.h5", progress=True)
    assert "Re =" in capsys.readouterr().err
    run = mg.load(tmp_path / "run.h5")
    assert run.meta["dimensionless"]["Ma"] == pytest.approx(sim.dimensionless["Ma"])
    assert np.isfinite(sim.temperature).all()


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known limit: on moving particles the |u| and U_max errors are 22-37 % at 20 "
                   "across (k1, k0.2; 'unequal' far more) and grow with the run length; the reference's Re = Ma = 0 "
                   "flat-interface problem is validated on held particles (docs/validation.md)")
@pytest.mark.parametrize("variant", ["k1", "k0.2", "unequal"])
def test_pendse_esmaeeli_issue_tolerances(variant):
    row = run_pendse_esmaeeli(resolution=20, variant=variant)
    assert row["error"] < 0.01 and row["error_u"] < 0.05 and row["error_Umax"] < 0.03, row


@pytest.mark.slow
def test_drop_migration_issue_tolerance_at_the_larger_box():
    # measured: U/U_2D = 1.002 (box 10 R; 1.001 with the capillary sound-speed factor 15) and
    # 0.971 (6 R, factor 15) at R = 12 dx with the gauge;
    # 0.78 without it (docs/validation.md)
    row = run_drop_migration(resolution=12, variant="box10/gauge")
    assert row["error"] < 0.10, row


def test_marangoni_operators_converge_on_fixed_particles():
    # Held particles (Re = Ma = 0, flat interface): the discrete Marangoni stress, viscous and
    # conduction operators alone. Measured U_max error 10.6 / 7.2 / 5.3 % at 10 / 15 / 20
    # across; the Lagrangian run's 28 % is particle disorder (docs/validation.md).
    coarse = run_pendse_esmaeeli(resolution=10, variant="k1/eulerian")
    fine = run_pendse_esmaeeli(resolution=15, variant="k1/eulerian")
    assert fine["error"] < 0.01, fine  # temperature
    assert fine["error_Umax"] < 0.8 * coarse["error_Umax"], (coarse["error_Umax"], fine["error_Umax"])
    assert fine["error_u"] < 0.8 * coarse["error_u"], (coarse["error_u"], fine["error_u"])
    assert fine["error_Umax"] < 0.09, fine


@pytest.mark.slow
def test_marangoni_operators_fixed_particles_issue_tolerance():
    # first order: U_max error 10.6 / 5.3 / 3.3 / 2.3 % at 10 / 20 / 30 / 40 across, |u| 10.8 /
    # 3.9 / 2.2 / 1.6 %, T 0.07 / 0.03 / 0.02 / 0.01 % (k1; k0.2 at 40: U_max 3.6 %); about 9 min
    row = run_pendse_esmaeeli(resolution=40, variant="k1/eulerian")
    assert row["error"] < 0.01 and row["error_u"] < 0.05 and row["error_Umax"] < 0.03, row


@pytest.mark.slow
def test_held_k02_layers_issue_tolerance():
    # k_top/k_bottom = 0.2 converges like k1 but its U_max error is still 3.6 % at 40 across;
    # at 50 across measured T 0.033 %, |u| 1.0 %, U_max 2.7 %; about 75 min, 1 thread
    row = run_pendse_esmaeeli(resolution=50, variant="k0.2/eulerian")
    assert row["error"] < 0.01 and row["error_u"] < 0.05 and row["error_Umax"] < 0.03, row


@pytest.mark.slow
def test_held_unequal_layers_issue_tolerance():
    # measured T 0.071 / 0.030 / 0.019 / 0.013 %, |u| 12.5 / 7.6 / 5.5 / 4.4 %, U_max 9.1 / 4.3 /
    # 2.5 / 1.6 % at 10 / 20 / 30 / 40 across (b = 1.5 a, mu ratio 0.292), crossing 0.003 U_max
    # at 10 across; about 55 min, 1 thread
    row = run_pendse_esmaeeli(resolution=40, variant="unequal/eulerian")
    assert abs(row["interface_crossing"]) < 0.03, row
    assert row["error"] < 0.01 and row["error_u"] < 0.05 and row["error_Umax"] < 0.03, row


@pytest.mark.parametrize("bad", ["box7", "box6/gauge/gauge", "box8/fast", "gauge"])
def test_migration_variants_are_checked_before_any_run(bad):
    with pytest.raises(ValueError, match=r"variant = .*must be one of box6, box10, optionally followed by '/gauge'"):
        run_drop_migration(resolution=8, variant=bad)
    with pytest.raises(ValueError, match=r"variant = .*must be one of box8, box12, optionally followed by '/gauge'"):
        run_ma_bothe(resolution=6, variant=bad.replace("box6", "box8"))


def test_thermocapillary_channel_at_re_ma_10_stays_finite_and_is_classified():
    # issue 19 item 8: the Lagrangian two-layer channel with sigma_T x 100 (Re = Ma = 10) at the
    # automatic step; a short window (0.02 thermal times) in the default run. Whatever happens,
    # the state is finite and the row says which of stable / breakdown / unstable it is.
    row = run_thermocapillary_edge(10, threads=1, duration=0.02)
    assert row["Re"] == pytest.approx(10.0, rel=0.02) and row["Ma"] == pytest.approx(10.0, rel=0.02), row
    assert row["status"] in ("stable", "breakdown", "unstable"), row
    assert row["finite"], row
    assert row["time"] == pytest.approx(row["t_run"]) or row["status"] == "unstable", row


@pytest.mark.slow
def test_thermocapillary_channel_at_re_ma_10_over_its_growth_time():
    # 0.25 thermal times = 2.5 viscous times a^2/nu: the flow reaches its Re = 10 level
    row = run_thermocapillary_edge(10, threads=1)
    assert row["finite"], row
    assert row["status"] in ("stable", "breakdown", "unstable"), row
    assert row["max_speed"] > 0.1 * row["U_max_reference"], row
