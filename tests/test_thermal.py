"""Heat transfer on the Python side: laws, plausibility warnings, thermal walls, groups,
scene and case-file parsing (no engine needed), and the analytical references."""

from __future__ import annotations

import math
import textwrap
import warnings

import numpy as np
import pytest

import marangoni as mg
from marangoni import thermal as th
from marangoni.casefile import CaseError, load_case_text, scene_to_toml
from marangoni.validate_thermal import flat_interface_viscosity_ratio, pendse_esmaeeli, ygb_2d_velocity


# ---- laws ------------------------------------------------------------------------------


def test_laws_evaluate_and_round_trip_through_config():
    laws = [th.Constant(2.0), th.Linear(1e-3, -2e-5, 293.0), th.Table([280, 300, 320], [3.0, 2.0, 1.0]),
            th.PaperViscosity(1.79e-3), th.Quadratic(1.0, 0.5, 0.25)]
    for law in laws:
        assert th.law_from_config(law.to_config()) == law
    T = np.array([270.0, 290.0, 330.0])
    assert np.allclose(laws[0](T), 2.0)
    assert laws[1](303.0) == pytest.approx(1e-3 - 2e-4)
    assert np.allclose(laws[2](T), [3.0, 2.5, 1.0])  # clamped at both ends
    assert laws[3](273.15) == pytest.approx(1.79e-3)
    t = 20.0
    assert laws[3](293.15) == pytest.approx(1.79e-3 / (1 + 0.0337 * t + 0.000221 * t * t))
    assert laws[4](2.0) == pytest.approx(1 + 1 + 1)
    assert th.law_to_config(th.Constant(3.0)) == 3.0
    assert th.law_to_config(5.0) == 5.0


def test_poiseuille_alias_and_table_shorthand():
    assert th.law_from_config({"law": "poiseuille", "mu0": 5.92e-3}) == th.PaperViscosity(5.92e-3)
    assert th.law_from_config({"table": {"T": [1, 2], "values": [3, 4]}}) == th.Table([1, 2], [3, 4])


@pytest.mark.parametrize("d, words", [
    ({"law": "arrhenius"}, "must be one of"),
    ({"law": "linear", "value": 1.0, "slope": 0.0}, "T_ref: missing"),
    ({"law": "constant", "value": 1.0, "slope": 2.0}, "unknown key"),
    ({"law": "table", "T": [2, 1], "values": [1, 2]}, "strictly increasing"),
    ({"law": "table", "T": [1, 2], "values": [1, {"a": 1}]}, r"values\[1\] = \{'a': 1\}: must be a number"),
    ({"law": "table", "T": [1, True], "values": [1, 2]}, r"T\[1\] = True: must be a number"),
    ({"law": "linear", "value": "1e-3", "slope": 0.0, "T_ref": 293.0}, "value = '1e-3': must be a number"),
    ({"law": "paper_viscosity", "mu0": -1.0}, "> 0"),
])
def test_bad_laws_are_refused(d, words):
    with pytest.raises(ValueError, match=words):
        th.law_from_config(d)


def test_paper_water_conductivity_is_warned_about():
    with pytest.warns(UserWarning) as rec:
        msgs = th.check_plausible("water", "conductivity", th.PAPER_WATER_CONDUCTIVITY, [293.0])
    text = str(rec[0].message)
    assert msgs and "water" in text and "conductivity" in text and "quadratic" in text and "293.00 K" in text
    assert float(th.PAPER_WATER_CONDUCTIVITY(293.0)) == pytest.approx(47.0, rel=0.02)


def test_plausible_values_do_not_warn_and_bad_ones_name_the_worst_temperature():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert th.check_plausible("water", "viscosity", th.PaperViscosity(1.79e-3), np.linspace(273, 373, 11)) == []
        assert th.check_plausible("oil", "heat_capacity", 1600.0, [300.0]) == []
    with pytest.warns(UserWarning, match=r"viscosity = 20 Pa s at T = 350.00 K"):
        th.check_plausible("tar", "viscosity", th.Linear(10.0, 0.2, 300.0), [300.0, 350.0])
    with pytest.warns(UserWarning, match="heat_capacity"):
        th.check_plausible("x", "heat_capacity", 5.0, [300.0])


# ---- profiles and walls ----------------------------------------------------------------


def test_profiles_and_wall_normals():
    s = th.Sinusoidal(20.0, 4.0, 2.0)
    assert np.allclose(s(np.array([[0.0, 5.0], [1.0, 0.0], [0.5, 1.0]])), [24.0, 16.0, 20.0])
    lp = th.LinearProfile(300.0, [0.0, -10.0])
    assert np.allclose(lp(np.array([[3.0, 2.0]])), [280.0])
    assert th.profile_from_config(s.to_config()) == s
    assert th.profile_from_config(lp.to_config()) == lp
    assert np.allclose(th.wall_normal("bottom", 2), [0, 1])
    assert np.allclose(th.wall_normal("top", 2), [0, -1])
    assert np.allclose(th.wall_normal("left", 3), [1, 0, 0])
    assert np.allclose(th.wall_normal("bottom", 3), [0, 0, 1])


def thermal_scene(**kw):
    scene = mg.Scene(dim=2, dx=1e-4, domain_min=(0, 0), domain_max=(1e-3, 1e-3), periodic=(True, False), **kw)
    scene.add_fluid(mg.Fluid("oil", density=900.0, viscosity=th.PaperViscosity(5.92e-3), conductivity=0.15,
                             heat_capacity=1600.0, sound_speed=1.0))
    scene.add_fluid(mg.Fluid("water", density=1000.0, viscosity=1e-3, conductivity=0.6, heat_capacity=4180.0,
                             sound_speed=1.0, heat_source=5.0))
    scene.add_region("oil", mg.Box((0, 0), (1e-3, 1e-3)), temperature=300.0)
    scene.add_region("water", mg.Disk((5e-4, 5e-4), 2e-4), temperature=300.0)
    scene.add_wall("bottom", thermal="fixed", temperature=th.Sinusoidal(310.0, 2.0, 1e-3))
    scene.add_wall("top", thermal="flux", flux=-50.0)
    scene.add_interface(("oil", "water"), 0.03, dtension_dT=-1e-4, T_ref=300.0)
    return scene


def test_scene_config_and_particles_carry_the_thermal_model():
    scene = thermal_scene(pressure_work=True)
    cfg, parts = scene.arrays()
    assert cfg["energy"] is True
    assert cfg["energy_terms"] == {"pressure_work": True, "viscous_dissipation": False}
    oil, water = cfg["fluids"]
    assert oil["viscosity"] == {"law": "paper_viscosity", "mu0": 5.92e-3}
    assert oil["conductivity"] == 0.15 and water["heat_capacity"] == 4180.0 and water["heat_source"] == 5.0
    assert "heat_source" not in oil
    assert cfg["interfaces"][0]["dtension_dT"] == -1e-4 and cfg["interfaces"][0]["T_ref"] == 300.0
    assert cfg["cfl"]["thermal"] == 0.125
    kind, y = parts["kind"], parts["position"][:, 1]
    bottom, top = (kind == 1) & (y < 0), (kind == 1) & (y > 1e-3)
    assert np.all(parts["wall_thermal"][bottom] == 1) and np.all(parts["wall_thermal"][top] == 2)
    assert np.all(parts["wall_thermal"][kind == 0] == 0)
    assert np.allclose(parts["wall_normal"][bottom], [0, 1]) and np.allclose(parts["wall_normal"][top], [0, -1])
    assert np.allclose(parts["wall_flux"][top], -50.0) and np.all(parts["wall_flux"][bottom] == 0)
    x = parts["position"][bottom, 0]
    assert np.allclose(parts["temperature"][bottom], 310.0 + 2.0 * np.cos(2 * math.pi * x / 1e-3))
    assert np.all(parts["temperature"][kind == 0] == 300.0)


def test_isothermal_scenes_send_no_thermal_keys(channel):
    cfg, parts = channel().arrays()
    assert "energy" not in cfg and "thermal" not in cfg["cfl"]
    assert "wall_thermal" not in parts and "temperature" not in parts


def test_energy_scene_errors():
    scene = mg.Scene(dim=2, dx=1e-4, domain_min=(0, 0), domain_max=(1e-3, 1e-3), periodic=(True, False))
    scene.add_fluid(mg.Fluid("w", density=1000.0, viscosity=1e-3, conductivity=0.6, sound_speed=1.0))
    scene.add_region("w", mg.Box((0, 0), (1e-3, 1e-3)), temperature=300.0)
    with pytest.raises(ValueError, match="heat_capacity = None"):
        scene.config()
    with pytest.raises(ValueError, match="temperature.*fixed"):
        scene.add_wall("bottom", thermal="adiabatic", temperature=300.0)
    with pytest.raises(ValueError, match="must be given for a fixed"):
        scene.add_wall("bottom", thermal="fixed")
    with pytest.raises(ValueError, match="must be one of"):
        scene.add_wall("bottom", thermal="hot")
    iso = mg.Scene(dim=2, dx=1e-4, domain_min=(0, 0), domain_max=(1e-3, 1e-3), periodic=(True, True))
    iso.add_fluid(mg.Fluid("w", density=1000.0, viscosity=th.PaperViscosity(1.79e-3), sound_speed=1.0))
    iso.add_region("w", mg.Box((0, 0), (1e-3, 1e-3)))
    with pytest.raises(ValueError, match="needs the energy equation"):
        iso.config()


def test_dimensionless_groups_follow_the_reference_conventions():
    # Ma & Bothe (2011) / Herrmann et al. (2008) benchmark: U_ref = 0.024, Re = Ma = 0.72, Ca = 0.0576
    R = 1.44e-3
    scene = mg.Scene(dim=2, dx=R / 20, domain_min=(0, 0), domain_max=(4 * R, 4 * R), periodic=(True, False))
    scene.add_fluid(mg.Fluid("ambient", density=500.0, viscosity=0.024, conductivity=2.4e-6, heat_capacity=1e-4, sound_speed=1.0))
    scene.add_fluid(mg.Fluid("drop", density=250.0, viscosity=0.012, conductivity=1.2e-6, heat_capacity=5e-5, sound_speed=1.0))
    scene.add_region("ambient", mg.Box((0, 0), (4 * R, 4 * R)), temperature=290.0)
    scene.add_region("drop", mg.Disk((2 * R, 2 * R), R), temperature=290.0)
    scene.add_wall("bottom", thermal="fixed", temperature=290.0)
    scene.add_wall("top", thermal="fixed", temperature=290.0 + 4 * R * 200.0)
    scene.add_interface(("ambient", "drop"), 0.01, dtension_dT=-0.002, T_ref=290.0)
    g = th.dimensionless_groups(scene)
    assert g["gradient"] == pytest.approx(200.0)
    assert g["U_ref"] == pytest.approx(0.024)
    assert g["Re"] == pytest.approx(0.72) and g["Ma"] == pytest.approx(0.72) and g["Pr"] == pytest.approx(1.0)
    assert g["Ca"] == pytest.approx(0.0576)
    assert g["density_ratio"] == g["viscosity_ratio"] == g["conductivity_ratio"] == pytest.approx(0.5)
    assert g["R_over_dx"] == pytest.approx(20.0) and g["Bo"] == 0.0
    text = th.format_groups(g)
    assert "Re = 0.72" in text and "U_ref" in text and "R/dx = 20" in text


def test_groups_without_conductivity_leave_thermal_groups_empty():
    scene = mg.Scene(dim=2, dx=0.05, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True))
    scene.add_fluid(mg.Fluid("a", density=1.0, viscosity=0.05))
    scene.add_fluid(mg.Fluid("b", density=1.0, viscosity=0.05))
    scene.add_region("a", mg.Box((0, 0), (1, 1)))
    scene.add_region("b", mg.Disk((0.5, 0.5), 0.25))
    scene.add_interface(("a", "b"), 1.0)
    g = th.dimensionless_groups(scene)
    assert g["Ma"] is None and g["Pr"] is None and g["U_ref"] == 0.0


# ---- case files ------------------------------------------------------------------------

CASE = textwrap.dedent(
    """\
    [simulation]
    dim = 2
    dx = 1.0e-4
    t_end = 1.0
    pressure_work = true

    [domain]
    min = [0.0, 0.0]
    max = [1.0e-3, 1.0e-3]
    periodic = [true, false]

    [[fluid]]
    name = "oil"
    density = 890.0
    viscosity = { law = "poiseuille", mu0 = 5.92e-3 }
    conductivity = 0.15
    heat_capacity = { law = "table", T = [280.0, 320.0], values = [1500.0, 1700.0] }
    sound_speed = 1.0

    [[fluid]]
    name = "water"
    density = 1000.0
    viscosity = 1.0e-3
    conductivity = { law = "quadratic", c0 = -1.95626, c1 = 0.178, c2 = -3.95068e-5 }
    heat_capacity = 4180.0
    heat_source = 10.0
    sound_speed = 1.0

    [[region]]
    fluid = "oil"
    shape = { box = { min = [0.0, 0.0], max = [1.0e-3, 1.0e-3] } }
    temperature = { profile = "linear", value = 300.0, gradient = [0.0, -1.0e4] }

    [[region]]
    fluid = "water"
    shape = { disk = { center = [5.0e-4, 5.0e-4], radius = 2.0e-4 } }
    temperature = 295.0

    [[wall]]
    side = "bottom"
    thermal = "fixed"
    temperature = { profile = "sinusoidal", mean = 300.0, amplitude = 2.0, wavelength = 1.0e-3 }

    [[wall]]
    side = "top"
    thermal = "flux"
    flux = 25.0

    [[interface]]
    fluids = ["oil", "water"]
    tension = 0.03
    dtension_dT = -1.0e-4
    T_ref = 293.0
    """
)


def test_case_file_reads_laws_walls_and_sigma_T():
    scene, run = load_case_text(CASE, "t.toml")
    oil, water = scene.fluids
    assert oil.viscosity == th.PaperViscosity(5.92e-3)
    assert isinstance(oil.heat_capacity, th.Table) and water.heat_source == 10.0
    assert scene.pressure_work is True and scene.viscous_dissipation is False
    assert scene.walls[0].thermal == "fixed" and isinstance(scene.walls[0].temperature, th.Sinusoidal)
    assert scene.walls[1].thermal == "flux" and scene.walls[1].flux == 25.0
    assert scene.interfaces[0].dtension_dT == -1e-4 and scene.interfaces[0].T_ref == 293.0
    with pytest.warns(UserWarning, match="water.*conductivity"):
        cfg, parts = scene.arrays()
    assert cfg["energy"] is True and cfg["fluids"][1]["conductivity"]["law"] == "quadratic"
    assert np.any(parts["temperature"][parts["kind"] == 0] > 299.0)


def test_case_file_round_trips_through_scene_to_toml():
    scene, run = load_case_text(CASE, "t.toml")
    again, _ = load_case_text(scene_to_toml(scene, run), "again.toml")
    assert again.to_dict() == scene.to_dict()


@pytest.mark.parametrize("old, new, key, words", [
    ('thermal = "flux"', 'thermal = "warm"', "wall[1].thermal", "must be one of"),
    ("flux = 25.0", 'flux = "big"', "wall[1].flux", "a number"),
    ("dtension_dT = -1.0e-4", 'dtension_dT = "x"', "interface[0].dtension_dT", "a number"),
    ("T_ref = 293.0", "T_ref = -3.0", "interface[0].T_ref", ">= 0"),
    ('{ law = "poiseuille", mu0 = 5.92e-3 }', '{ law = "poiseuille", mu = 5.92e-3 }', "fluid[0].viscosity", "unknown key"),
    ("conductivity = 0.15", "conductivity = -0.15", "fluid[0].conductivity", ">= 0"),
    ('profile = "sinusoidal", mean', 'profile = "square", mean', "wall[0].temperature", "must be one of"),
])
def test_case_file_thermal_errors_name_key_and_line(old, new, key, words):
    text = CASE.replace(old, new, 1)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if new.split("=")[0].strip() in l and new.split("=")[-1].strip()[:3] in l)
    with pytest.raises(CaseError) as err:
        load_case_text(text, "t.toml")
    assert key in str(err.value) and words in str(err.value), str(err.value)
    assert err.value.line == line, str(err.value)


# ---- analytical references ---------------------------------------------------------------


def test_pendse_esmaeeli_reference_values():
    kw = dict(a=128.0, b=128.0, L=256.0, k2=0.2, mu1=0.2, mu2=0.2, T_h=20.0, T_c=10.0, T_0=4.0, sigma_T=-5e-4)
    for lam, ref, t00 in ((1.0, 0.033522, 15.7971), (0.2, 0.055870, 19.6618)):
        T, u, v, U = pendse_esmaeeli(np.array([0.0, 64.0]), np.array([0.0, 0.0]), k1=0.2 * lam, **kw)
        assert U * 0.2 / (4.0 * 5e-4) == pytest.approx(ref, abs=2e-6)
        assert T[0] == pytest.approx(t00, abs=1e-4)
        assert u[1] == pytest.approx(U * math.sin(math.pi * 64 / 256))  # u(x, 0) = U_max sin(wx)
    # walls: T and no-slip; equal viscosities with a = b enter only via 2/(1 + mu)
    x = np.linspace(-256, 256, 9)
    T, u, v, U = pendse_esmaeeli(x, np.full(9, -128.0), k1=0.2, **kw)
    assert np.allclose(T, 20 + 4 * np.cos(math.pi * x / 256)) and np.allclose(u, 0, atol=1e-18) and np.allclose(v, 0, atol=1e-18)
    _, _, _, U2 = pendse_esmaeeli(x, x * 0, k1=0.2, **{**kw, "mu1": 0.6})
    assert U2 == pytest.approx(U * 2 / (1 + 3.0))


def test_pendse_esmaeeli_satisfies_the_interface_conditions_for_unequal_layers():
    kw = dict(a=1.0, b=2.0, L=2.0, k1=0.5, k2=1.0, mu1=2.0, mu2=1.0, T_h=20.0, T_c=10.0, T_0=4.0, sigma_T=-0.1)
    x = np.linspace(-1.9, 1.9, 7)
    e = 1e-6
    Tp, up, _, _ = pendse_esmaeeli(x, np.full(7, e), **kw)
    Tm, um, _, _ = pendse_esmaeeli(x, np.full(7, -e), **kw)
    T0p, u0p, _, _ = pendse_esmaeeli(x, np.full(7, 0.0), **kw)
    T0m, u0m, _, _ = pendse_esmaeeli(x, np.full(7, -1e-300), **kw)
    assert np.allclose(T0p, T0m) and np.allclose(u0p, u0m)
    dTp, dTm = (Tp - T0p) / e, (T0m - Tm) / e
    assert np.allclose(0.5 * dTp, 1.0 * dTm, rtol=1e-4)  # k1 dT1/dy = k2 dT2/dy
    dup, dum = (up - u0p) / e, (u0m - um) / e
    Ts = pendse_esmaeeli(x + 1e-6, np.zeros(7), **kw)[0]
    dsigma_dx = -0.1 * (Ts - T0p) / 1e-6
    assert np.allclose(2.0 * dup - 1.0 * dum, -dsigma_dx, rtol=1e-3, atol=1e-6)


def _normal_stress(kw: dict, side: float) -> float:
    """sigma_yy = -p + 2 mu dv/dy of the reference just above (side = 1) or below (-1) the
    interface at x = 0, the pressure's cos mode from the x-momentum balance
    p_x = mu (u_xx + u_yy) of the mode u = F(y) sin(w x): p = -(mu/w)(F'' - w^2 F) cos(w x)."""
    L, w = kw["L"], math.pi / kw["L"]
    mu = kw["mu1"] if side > 0 else kw["mu2"]
    e = 1e-4 * L
    y = side * (1e-9 * L + e * np.arange(4))
    _, F, v, _ = pendse_esmaeeli(np.full(4, L / 2), y, **kw)  # sin = 1 at x = L/2
    _, _, v0, _ = pendse_esmaeeli(np.zeros(4), y, **kw)  # cos = 1 at x = 0
    d2 = (2 * F[0] - 5 * F[1] + 4 * F[2] - F[3]) / e**2  # one-sided, second order
    p = -(mu / w) * (d2 - w * w * F[0])
    dvdy = side * (-3 * v0[0] + 4 * v0[1] - v0[2]) / (2 * e)
    return -p + 2 * mu * dvdy


@pytest.mark.parametrize("b", [1.0, 1.5, 1.46667, 2.0])
def test_the_flat_interface_viscosity_ratio_balances_the_normal_stress(b):
    # at mu_top/mu_bottom = flat_interface_viscosity_ratio the flat-interface solution is exact
    # at any Ca (no normal-stress jump for the interface to carry); at twice it, it is not
    kw = dict(a=1.0, b=b, L=2.0, k1=0.5, k2=1.0, mu2=1.0, T_h=20.0, T_c=10.0, T_0=4.0, sigma_T=-0.1)
    mur = flat_interface_viscosity_ratio(1.0, b, 2.0)
    balanced = {**kw, "mu1": mur}
    scale = abs(_normal_stress(balanced, -1.0))
    assert scale > 0
    assert abs(_normal_stress(balanced, 1.0) - _normal_stress(balanced, -1.0)) < 1e-5 * scale
    off = {**kw, "mu1": 2 * mur}
    assert abs(_normal_stress(off, 1.0) - _normal_stress(off, -1.0)) > 0.1 * abs(_normal_stress(off, -1.0))
    if b == 1.0:
        assert mur == pytest.approx(1.0)  # equal layers: equal viscosities


def test_ygb_2d_limits():
    # beta = lambda = 1: U_ref / 8; ratios 0.5: 0.2222 U_ref (physics-references §1.2)
    assert ygb_2d_velocity(-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0) == pytest.approx(0.125)
    assert ygb_2d_velocity(-1.0, 1.0, 1.0, 1.0, 0.5, 1.0, 0.5) == pytest.approx(2 / 9)
