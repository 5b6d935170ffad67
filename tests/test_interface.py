"""Two-phase scenes and case files: interfaces, formulation, CSF threshold, default sound
speeds with a capillary scale (no engine needed)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

import marangoni as mg
from marangoni.casefile import CaseError, load_case_text, scene_to_toml
from marangoni.cases import resolve_case


def drop_scene(rho_drop=1000.0, rho_out=1.0, sigma=1.0, radius=0.25, n=20, **kw):
    scene = mg.Scene(dim=2, dx=1.0 / n, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), **kw)
    scene.add_fluid(mg.Fluid("air", rho_out, 0.01))
    scene.add_fluid(mg.Fluid("water", rho_drop, 1.0))
    scene.add_region("air", mg.Box((0, 0), (1, 1)))
    scene.add_region("water", mg.Disk((0.5, 0.5), radius))
    scene.add_interface(("water", "air"), sigma)
    return scene


def test_interface_goes_to_the_engine_config_by_fluid_index():
    scene = drop_scene(formulation="hu_adams", csf_threshold=2e-4, cfl={"capillary": 0.2})
    cfg = scene.config()
    assert cfg["interfaces"] == [{"fluids": [1, 0], "tension": 1.0}]
    assert cfg["formulation"] == "hu_adams"
    assert cfg["csf_threshold"] == 2e-4
    assert cfg["cfl"]["capillary"] == 0.2


def test_single_phase_config_has_no_two_phase_keys(channel):
    cfg = channel().config()
    assert "interfaces" not in cfg and "csf_threshold" not in cfg and "formulation" not in cfg
    assert "capillary" not in cfg["cfl"]
    assert channel(formulation="hu_adams").config()["formulation"] == "hu_adams"


def test_default_sound_speed_from_capillary_pressure_with_common_stiffness():
    sigma, radius = 2.0, 0.25
    scene = drop_scene(sigma=sigma, radius=radius)
    air, water = scene.config()["fluids"]
    # ratio 1000, curvature averaged across the band by default: every phase has
    # rho c^2 = 15^2 sigma / R (the Laplace jump compresses by 0.44 %)
    for f in (air, water):
        assert f["density"] * f["sound_speed"] ** 2 == pytest.approx(225 * sigma / radius)
    assert water["sound_speed"] == pytest.approx(15 * math.sqrt(sigma / (1000.0 * radius)))
    assert air["sound_speed"] == pytest.approx(15 * math.sqrt(sigma / (1.0 * radius)))
    # eq 16's curvature as printed (ratio 1 by default, or asked for): 18^2 sigma / R
    for scene in (drop_scene(rho_drop=1.0, sigma=sigma, radius=radius), drop_scene(sigma=sigma, radius=radius, curvature_passes=0)):
        for f in scene.config()["fluids"]:
            assert f["density"] * f["sound_speed"] ** 2 == pytest.approx(324 * sigma / radius)
    # the band average asked for at ratio 1: back to 15^2
    for f in drop_scene(rho_drop=1.0, sigma=sigma, radius=radius, curvature_passes=3).config()["fluids"]:
        assert f["density"] * f["sound_speed"] ** 2 == pytest.approx(225 * sigma / radius)


def test_velocity_scale_binds_the_heaviest_phase_when_larger():
    scene = drop_scene(sigma=1e-6, velocity_scale=2.0)
    air, water = scene.config()["fluids"]
    assert water["sound_speed"] == pytest.approx(20.0)
    assert air["sound_speed"] == pytest.approx(20.0 * math.sqrt(1000.0))


def test_length_scale_overrides_disk_radius_and_is_needed_without_disk():
    scene = drop_scene(length_scale=0.1)
    air = scene.config()["fluids"][0]
    assert air["sound_speed"] == pytest.approx(15 * math.sqrt(1.0 / 0.1))
    sq = mg.Scene(dim=2, dx=0.05, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True))
    sq.add_fluid(mg.Fluid("a", 1.0, 0.1))
    sq.add_fluid(mg.Fluid("b", 1.0, 0.1))
    sq.add_region("a", mg.Box((0, 0), (1, 1)))
    sq.add_region("b", mg.Box((0.25, 0.25), (0.75, 0.75)))
    sq.add_interface(("a", "b"), 1.0)
    with pytest.raises(ValueError, match="length_scale"):
        sq.config()
    sq.length_scale = 0.25
    assert sq.config()["fluids"][0]["sound_speed"] == pytest.approx(36.0)  # 18 sqrt(1 / 0.25)
    # explicit sound speeds need no length scale
    sq.length_scale = None
    for f in sq.fluids:
        f.sound_speed = 5.0
    assert [f["sound_speed"] for f in sq.config()["fluids"]] == [5.0, 5.0]


def test_multiphase_without_interface_shares_the_stiffness(channel):
    scene = channel(velocity_scale=1e-3)
    scene.add_fluid(mg.Fluid("oil", 250.0, 1e-3))
    water, oil = scene.config()["fluids"]
    assert water["sound_speed"] == pytest.approx(1e-2)
    assert oil["sound_speed"] == pytest.approx(2e-2)


@pytest.mark.parametrize(
    "fluids, tension, field, words",
    [
        (("water", "water"), 1.0, r"interface\[0\]\.fluids", "two different fluids"),
        (("water", "oil"), 1.0, r"interface\[0\]\.fluids\[1\]", "name of a fluid"),
        ("water", 1.0, r"interface\[0\]\.fluids", "pair of fluid names"),
        (("water", "air", "x"), 1.0, r"interface\[0\]\.fluids", "pair"),
        (("water", "air"), 0.0, r"interface\[0\]\.tension", "> 0"),
        (("water", "air"), -1.0, r"interface\[0\]\.tension", "> 0"),
        (("water", "air"), float("inf"), r"interface\[0\]\.tension", "finite"),
        (("water", "air"), "strong", r"interface\[0\]\.tension", "a number"),
    ],
)
def test_add_interface_errors_name_the_field(fluids, tension, field, words):
    scene = mg.Scene(dim=2, dx=0.1, domain_min=(0, 0), domain_max=(1, 1))
    scene.add_fluid(mg.Fluid("air", 1.0, 0.0))
    scene.add_fluid(mg.Fluid("water", 1000.0, 1e-3))
    with pytest.raises(ValueError, match=field) as err:
        scene.add_interface(fluids, tension)
    assert words in str(err.value)


def test_duplicate_interface_and_fluid_objects():
    scene = drop_scene()
    with pytest.raises(ValueError, match=r"interface\[1\]\.fluids.*interface\[0\]"):
        scene.add_interface(("air", "water"), 2.0)
    third = scene.add_fluid(mg.Fluid("oil", 800.0, 1e-2))
    it = scene.add_interface((third, scene.fluid("water")), 0.5)
    assert it.fluids == ("oil", "water") and it.tension == 0.5


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"formulation": "sph"}, "formulation"),
        ({"csf_threshold": 0.0}, "csf_threshold"),
        ({"csf_threshold": float("nan")}, "csf_threshold"),
        ({"length_scale": -1.0}, "length_scale"),
        ({"cfl": {"capillary": 2.0}}, "cfl.capillary"),
    ],
)
def test_scene_two_phase_option_errors(kwargs, field):
    with pytest.raises(ValueError, match=field):
        mg.Scene(dim=2, dx=0.1, domain_min=(0, 0), domain_max=(1, 1), **kwargs)


# --------------------------------------------------------------------------------------
# Case files
# --------------------------------------------------------------------------------------

CASE = textwrap.dedent(
    """\
    # a drop
    [simulation]
    dim = 2
    dx = 0.05
    t_end = 1.0
    formulation = "hu_adams"
    csf_threshold = 1.0e-3
    cfl = { capillary = 0.2 }

    [domain]
    min = [0.0, 0.0]
    max = [1.0, 1.0]
    periodic = [true, true]

    [[fluid]]
    name = "oil"
    density = 1.0
    viscosity = 0.05

    [[fluid]]
    name = "water"
    density = 1.0
    viscosity = 0.05

    [[region]]
    fluid = "oil"
    shape = { box = { min = [0.0, 0.0], max = [1.0, 1.0] } }

    [[region]]
    fluid = "water"
    shape = { disk = { center = [0.5, 0.5], radius = 0.25 } }

    [[interface]]
    fluids = ["oil", "water"]
    tension = 0.5
    """
)


def line_of(text, needle, occurrence=0):
    return [i + 1 for i, line in enumerate(text.splitlines()) if needle in line][occurrence]


def test_case_interface_and_two_phase_keys():
    scene, _ = load_case_text(CASE, "drop.toml")
    assert scene.formulation == "hu_adams" and scene.csf_threshold == 1e-3
    assert [(i.fluids, i.tension) for i in scene.interfaces] == [(("oil", "water"), 0.5)]
    cfg = scene.config()
    assert cfg["interfaces"] == [{"fluids": [0, 1], "tension": 0.5}]
    assert cfg["cfl"]["capillary"] == 0.2
    # default sound speed: 18 sqrt(sigma / (rho R)) with R the disk radius
    assert cfg["fluids"][0]["sound_speed"] == pytest.approx(18 * math.sqrt(0.5 / 0.25))


def test_case_round_trip_keeps_interfaces():
    scene, opts = load_case_text(CASE, "drop.toml")
    again, _ = load_case_text(scene_to_toml(scene, opts))
    assert again.config() == scene.config()
    assert again.to_dict()["interfaces"] == scene.to_dict()["interfaces"]


def test_curvature_passes_default_follows_the_density_ratio():
    scene, _ = load_case_text(CASE, "drop.toml")
    rho = {f.name: f.density for f in scene.fluids}
    assert max(rho.values()) / min(rho.values()) < 10
    assert scene.curvature_passes is None and scene.config()["curvature_passes"] == 0
    for f in scene.fluids:  # make the ratio 1000
        f.density = 1000.0 if f.name == "water" else 1.0
        f.sound_speed = None
    assert scene.config()["curvature_passes"] == 3
    text = CASE.replace('formulation = "hu_adams"', 'formulation = "hu_adams"\ncurvature_passes = 2')
    assert text != CASE
    explicit, opts = load_case_text(text, "drop.toml")
    assert explicit.config()["curvature_passes"] == 2
    again, _ = load_case_text(scene_to_toml(explicit, opts))
    assert again.config()["curvature_passes"] == 2
    with pytest.raises(ValueError, match=r"simulation\.curvature_passes"):
        load_case_text(text.replace("curvature_passes = 2", "curvature_passes = 11"), "drop.toml")
    with pytest.raises(ValueError, match=r"curvature_passes = -1.*integer in \[0, 10\]"):
        mg.Scene(dim=2, dx=0.1, domain_min=[0, 0], domain_max=[1, 1], curvature_passes=-1)


def test_case_region_pressure_round_trips():
    text = CASE.replace('fluid = "water"\nshape = { disk', 'fluid = "water"\npressure = 2.0\nshape = { disk')
    assert text != CASE
    scene, opts = load_case_text(text, "drop.toml")
    assert [r.pressure for r in scene.regions] == [None, 2.0]
    again, _ = load_case_text(scene_to_toml(scene, opts))
    assert [r.pressure for r in again.regions] == [None, 2.0]
    bad = text.replace("pressure = 2.0", 'pressure = "high"')
    with pytest.raises(ValueError, match=r"region\[1\]\.pressure.*must be a number"):
        load_case_text(bad, "drop.toml")


@pytest.mark.parametrize(
    "old, new, key, words",
    [
        ('fluids = ["oil", "water"]', 'fluids = ["oil", "air"]', "interface[0].fluids", "'air' is not a [[fluid]] name"),
        ('fluids = ["oil", "water"]', 'fluids = ["oil", "oil"]', "interface[0].fluids", "two different fluids"),
        ('fluids = ["oil", "water"]', 'fluids = "oil"', "interface[0].fluids", "list of two"),
        ("tension = 0.5", "tension = -0.5", "interface[0].tension", "must be > 0"),
        ("tension = 0.5", 'tension = "high"', "interface[0].tension", "must be a number"),
        ("tension = 0.5", "tension = 0.5\ntemperature = 3.0", "interface[0].temperature", "unknown key"),
        ("tension = 0.5", "tension = 0.5\nT_ref = -1.0", "interface[0].T_ref", "must be >= 0"),
        ('formulation = "hu_adams"', 'formulation = "adami"', "simulation.formulation", "must be one of"),
        ("csf_threshold = 1.0e-3", "csf_threshold = 0.0", "simulation.csf_threshold", "must be >"),
        ("cfl = { capillary = 0.2 }", "cfl = { capillary = 3.0 }", "simulation.cfl.capillary", "<= 1.0"),
    ],
)
def test_case_interface_errors_name_key_and_line(old, new, key, words):
    text = CASE.replace(old, new)
    with pytest.raises(CaseError) as err:
        load_case_text(text, "drop.toml")
    e = err.value
    assert e.key == key, str(e)
    assert words in str(e), str(e)
    first = new.splitlines()[-1].split("=")[0].strip()
    assert e.line == line_of(text, first + " =", -1 if first in ("tension", "fluids") else 0), str(e)


def test_case_interface_missing_keys():
    text = CASE.replace("tension = 0.5\n", "")
    with pytest.raises(CaseError, match=r"interface\[0\]\.tension: missing"):
        load_case_text(text, "drop.toml")


def test_case_without_disk_needs_length_scale():
    text = CASE.replace("shape = { disk = { center = [0.5, 0.5], radius = 0.25 } }",
                        "shape = { box = { min = [0.25, 0.25], max = [0.75, 0.75] } }")
    with pytest.raises(CaseError, match="simulation.length_scale") as err:
        load_case_text(text, "drop.toml")
    assert err.value.line == line_of(text, "[simulation]")
    scene, _ = load_case_text(text.replace("dim = 2\n", "dim = 2\nlength_scale = 0.25\n"), "drop.toml")
    assert scene.config()["fluids"][0]["sound_speed"] == pytest.approx(18 * math.sqrt(0.5 / 0.25))


def test_square_droplet_case_is_small_and_two_phase():
    path = resolve_case("square_droplet")
    assert path is not None, "the built-in square_droplet case"
    scene, opts = mg.load_case(path)
    cfg, p = scene.arrays()
    fluid = p["kind"] == 0
    assert 2000 <= fluid.sum() <= 4000
    assert set(np.unique(p["phase"][fluid])) == {0, 1}
    assert cfg["interfaces"] and opts["t_end"] > 0


def test_transport_velocity_goes_to_the_engine_and_bad_settings_are_refused():
    assert "transport_velocity" not in drop_scene().config()
    assert drop_scene(transport_velocity=0.1).config()["transport_velocity"] == 0.1
    assert "transport_velocity" not in drop_scene(transport_velocity=0.0).config()
    for bad in (1.5, -0.1, "0.1", True, float("nan")):
        with pytest.raises(ValueError, match="transport_velocity"):
            drop_scene(transport_velocity=bad)
    with pytest.raises(ValueError, match="transport_velocity"):
        drop_scene(formulation="paper", advection=False, transport_velocity=0.1)
    sim = drop_scene(transport_velocity=0.1).build()
    mass = sim.core.mass.sum()
    sim.core.run_until(sim.core.time + 1e-6)
    assert sim.core.mass.sum() == mass and np.isfinite(sim.core.position).all()


def _marangoni_scene(shape, **kw):
    scene = mg.Scene(dim=2, dx=1.0 / 20, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, shape != "cap"),
                     length_scale=0.25, **kw)
    if shape == "cap":
        scene.add_wall("bottom", contact_angle=90.0)
        scene.add_wall("top")
    scene.add_fluid(mg.Fluid("air", 1.0, 0.1, conductivity=1.0, heat_capacity=1.0))
    scene.add_fluid(mg.Fluid("oil", 1.0, 0.1, conductivity=1.0, heat_capacity=1.0))
    scene.add_region("air", mg.Box((0, 0), (1, 1)), temperature=lambda x: 300.0 + x[:, 1])
    drop = {"disk": mg.Disk((0.5, 0.5), 0.25), "cap": mg.Cap("bottom", [0.5], 0.25, 90.0),
            "layer": mg.Box((0, 0), (1, 0.5))}[shape]
    scene.add_region("oil", drop, temperature=lambda x: 300.0 + x[:, 1])
    scene.add_interface(("air", "oil"), 1.0, dtension_dT=-0.01, T_ref=300.5)
    return scene


def test_a_marangoni_drop_gets_the_transport_velocity_by_default_and_says_so():
    from marangoni.scales import MARANGONI_DROP_TRANSPORT_VELOCITY, derived_defaults, format_derived_defaults

    scene = _marangoni_scene("disk")
    assert scene.config()["transport_velocity"] == MARANGONI_DROP_TRANSPORT_VELOCITY == 0.3
    d = derived_defaults(scene)
    assert d["transport_velocity"] == 0.3 and d["transport_velocity_drops"] == ["oil"]
    assert "beta = 0.3" in format_derived_defaults(d) and "'oil'" in format_derived_defaults(d)
    # the user's value wins, 0 turns it off, and neither is reported as derived
    for beta, expect in ((0.05, 0.05), (0.0, None)):
        s = _marangoni_scene("disk", transport_velocity=beta)
        assert s.config().get("transport_velocity") == expect and "transport_velocity" not in derived_defaults(s)
    # off where it was measured to hurt or cannot act: a flat layer, a wall-bound cap, a drop
    # without a Marangoni stress, held particles
    assert "transport_velocity" not in _marangoni_scene("layer").config()
    assert "transport_velocity" not in _marangoni_scene("cap").config()
    assert "transport_velocity" not in drop_scene().config()
    assert "transport_velocity" not in _marangoni_scene("disk", formulation="paper", advection=False).config()


def _two_viscosity_scene(mu_oil, **kw):
    scene = mg.Scene(dim=2, dx=1.0 / 20, domain_min=(0, 0), domain_max=(1, 1), periodic=(True, True), **kw)
    scene.add_fluid(mg.Fluid("air", 1.0, 0.1))
    scene.add_fluid(mg.Fluid("oil", 1.0, mu_oil))
    scene.add_region("air", mg.Box((0, 0), (1, 1)))
    scene.add_region("oil", mg.Disk((0.5, 0.5), 0.25))
    scene.add_interface(("air", "oil"), 1.0)
    return scene


def test_a_viscosity_jump_gets_the_central_viscous_form_by_default_and_says_so():
    from marangoni.scales import derived_defaults, format_derived_defaults

    scene = _two_viscosity_scene(0.3)
    assert scene.config()["viscous_central"] is True
    d = derived_defaults(scene)
    assert d["viscous_form"] == "central" and d["viscous_form_jumps"] == [["air", "oil", pytest.approx(3.0)]]
    assert "'oil'/'air' mu ratio 3" in format_derived_defaults(d) and "viscous_form = 'laplacian'" in format_derived_defaults(d)
    # equal viscosities: the Laplacian form, which has the same divergence there
    assert "viscous_central" not in _two_viscosity_scene(0.1).config()
    assert "viscous_form" not in derived_defaults(_two_viscosity_scene(0.1))
    # the user's choice wins and is not reported as derived
    for form, expect in (("laplacian", None), ("central", True)):
        s = _two_viscosity_scene(0.3, viscous_form=form)
        assert s.config().get("viscous_central") == expect and "viscous_form" not in derived_defaults(s)
    assert _two_viscosity_scene(0.1, viscous_form="central").config()["viscous_central"] is True
    # the older correction asked for explicitly: it is kept and the central form is not added
    # on top of it (both carry (grad v)^T grad mu); asking for both is refused
    s = _two_viscosity_scene(0.3, viscous_transpose=True)
    assert s.config()["viscous_transpose"] is True and "viscous_central" not in s.config()
    with pytest.raises(ValueError, match="viscous_transpose = True: must be False with viscous_form = 'central'"):
        _two_viscosity_scene(0.3, viscous_transpose=True, viscous_form="central")
    with pytest.raises(ValueError, match="viscous_form = 'stress': must be one of laplacian, central"):
        _two_viscosity_scene(0.3, viscous_form="stress")


def test_the_marangoni_traction_is_split_by_viscosity_unless_asked_otherwise():
    assert _two_viscosity_scene(0.3).config()["marangoni_viscosity_split"] is True
    assert _two_viscosity_scene(0.3, marangoni_split="csf").config()["marangoni_viscosity_split"] is False
    with pytest.raises(ValueError, match="marangoni_split = 'density': must be one of viscosity, csf"):
        _two_viscosity_scene(0.3, marangoni_split="density")


def test_the_marangoni_stress_takes_the_interface_gradient_unless_asked_otherwise():
    assert _two_viscosity_scene(0.3).config()["marangoni_interface_gradient"] is True
    assert _two_viscosity_scene(0.3, marangoni_gradient="local").config()["marangoni_interface_gradient"] is False
    with pytest.raises(ValueError, match="marangoni_gradient = 'nearest': must be one of interface, local"):
        _two_viscosity_scene(0.3, marangoni_gradient="nearest")


def test_the_closed_interface_balance_is_a_normal_traction_unless_asked_otherwise():
    assert _two_viscosity_scene(0.3).config()["csf_balance_normal"] is True
    assert _two_viscosity_scene(0.3, csf_balance_traction="uniform").config()["csf_balance_normal"] is False
    with pytest.raises(ValueError, match="csf_balance_traction = 'radial': must be one of normal, uniform"):
        _two_viscosity_scene(0.3, csf_balance_traction="radial")


def test_particle_shifting_goes_to_the_engine_and_bad_settings_are_refused():
    assert "particle_shifting" not in drop_scene().config()
    scene = drop_scene(particle_shifting={"density_gradient": 1.0})
    assert scene.config()["particle_shifting"] == {"density_gradient": 1.0, "concentration": 0.0}
    with pytest.raises(ValueError, match="particle_shifting"):
        drop_scene(particle_shifting={"strength": 1.0})
    with pytest.raises(ValueError, match="advection"):
        drop_scene(formulation="paper", advection=False, particle_shifting={"concentration": 0.003})
    sim = drop_scene(particle_shifting={"density_gradient": 1.0, "concentration": 0.003}).build()
    sim.core.run_until(sim.core.time + 1e-6)
    with pytest.raises(ValueError, match="particle_shifting.density_gradient"):
        drop_scene(particle_shifting={"density_gradient": 3.0}).build()
