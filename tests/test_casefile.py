"""TOML case files: shipped cases, unknown keys with their line, value ranges."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import marangoni as mg
from marangoni.casefile import CaseError, load_case_text, scene_to_toml
from marangoni.cases import case_dir, list_cases, resolve_case

BASE = textwrap.dedent(
    """\
    # a small test case
    [simulation]
    dim = 2
    dx = 0.1
    t_end = 1.0
    velocity_scale = 1.0

    [domain]
    min = [0.0, 0.0]
    max = [1.0, 1.0]
    periodic = [true, false]
    gravity = [0.0, -9.81]

    [[fluid]]
    name = "water"
    density = 1000.0
    viscosity = 1.0e-3

    [[fluid]]
    name = "oil"
    density = 800.0
    viscosity = 5.0e-3

    [[region]]
    fluid = "water"
    shape = { box = { min = [0.0, 0.0], max = [1.0, 1.0] } }

    [[region]]
    fluid = "oil"
    shape = { disk = { center = [0.5, 0.5], radius = 0.25 } }
    velocity = [0.0, 0.1]

    [[wall]]
    side = "bottom"
    """
)


def line_of(text: str, needle: str, occurrence: int = 0) -> int:
    hits = [i + 1 for i, line in enumerate(text.splitlines()) if needle in line]
    return hits[occurrence]


def replace_line(text: str, needle: str, new: str, occurrence: int = 0) -> str:
    lines = text.splitlines()
    idx = line_of(text, needle, occurrence) - 1
    lines[idx] = new
    return "\n".join(lines) + "\n"


def insert_after(text: str, needle: str, new: str, occurrence: int = 0) -> tuple[str, int]:
    lines = text.splitlines()
    idx = line_of(text, needle, occurrence)
    lines.insert(idx, new)
    return "\n".join(lines) + "\n", idx + 1


def test_base_case_builds():
    scene, opts = load_case_text(BASE, "base.toml")
    assert opts == {"t_end": 1.0, "output_every": 1.0 / 50}
    assert [f.name for f in scene.fluids] == ["water", "oil"]
    assert scene.case_text == BASE
    _, p = scene.arrays()
    assert (p["kind"] == 0).sum() == 100
    assert set(np.unique(p["phase"][p["kind"] == 0])) == {0, 1}


def test_laplace_gauge_key_reaches_the_scene_and_the_config():
    text, _ = insert_after(BASE, "velocity_scale = 1.0", "laplace_gauge = true")
    with_interface = text + '\n[[interface]]\nfluids = ["water", "oil"]\ntension = 0.07\n'
    scene, _ = load_case_text(with_interface, "g.toml")
    assert scene.laplace_gauge is True
    config, _ = scene.arrays()
    assert config["laplace_gauge"] is True
    assert load_case_text(BASE, "b.toml")[0].laplace_gauge is False
    with pytest.raises(CaseError, match="laplace_gauge"):
        load_case_text(replace_line(text, "laplace_gauge", "laplace_gauge = 1"), "c.toml")


def test_viscous_transpose_key_reaches_the_config_and_round_trips():
    text, _ = insert_after(BASE, "velocity_scale = 1.0", "viscous_transpose = true")
    scene, _ = load_case_text(text, "v.toml")
    assert scene.viscous_transpose is True
    assert scene.arrays()[0]["viscous_transpose"] is True
    assert load_case_text(scene_to_toml(scene), "w.toml")[0].viscous_transpose is True
    assert "viscous_transpose" not in load_case_text(BASE, "b.toml")[0].arrays()[0]
    with pytest.raises(CaseError, match="viscous_transpose"):
        load_case_text(replace_line(text, "viscous_transpose", "viscous_transpose = 1"), "c.toml")
    with pytest.raises(ValueError, match="viscous_transpose = 1.*True or False"):
        mg.Scene(dim=2, dx=0.1, domain_min=[0, 0], domain_max=[1, 1], viscous_transpose=1)


def test_transport_velocity_key_reaches_the_config_and_round_trips():
    text, _ = insert_after(BASE, "velocity_scale = 1.0", "transport_velocity = 0.3")
    scene, _ = load_case_text(text, "t.toml")
    assert scene.transport_velocity == 0.3
    assert scene.arrays()[0]["transport_velocity"] == 0.3
    assert load_case_text(scene_to_toml(scene), "w.toml")[0].transport_velocity == 0.3
    assert load_case_text(BASE, "b.toml")[0].transport_velocity is None
    assert load_case_text(replace_line(text, "transport_velocity", "transport_velocity = 0.0"), "o.toml")[0].arrays()[0].get("transport_velocity") is None
    for bad in ("-0.1", "1.5", "true"):
        with pytest.raises(CaseError, match="transport_velocity"):
            load_case_text(replace_line(text, "transport_velocity", f"transport_velocity = {bad}"), "c.toml")


def test_viscous_form_key_reaches_the_config_and_round_trips():
    text, _ = insert_after(BASE, "velocity_scale = 1.0", 'viscous_form = "central"')
    scene, _ = load_case_text(text, "v.toml")
    assert scene.viscous_form == "central" and scene.arrays()[0]["viscous_central"] is True
    assert load_case_text(scene_to_toml(scene), "w.toml")[0].viscous_form == "central"
    assert load_case_text(BASE, "b.toml")[0].viscous_form is None
    with pytest.raises(CaseError, match="viscous_form"):
        load_case_text(replace_line(text, "viscous_form", 'viscous_form = "stress"'), "c.toml")


@pytest.mark.parametrize("key, value, default, bad", [
    ("marangoni_split", "csf", "viscosity", "density"),
    ("marangoni_gradient", "local", "interface", "nearest"),
    ("csf_balance_traction", "uniform", "normal", "tangential"),
])
def test_interface_choice_keys_reach_the_scene_and_round_trip(key, value, default, bad):
    text, _ = insert_after(BASE, "velocity_scale = 1.0", f'{key} = "{value}"')
    scene, _ = load_case_text(text, "m.toml")
    assert getattr(scene, key) == value
    assert getattr(load_case_text(scene_to_toml(scene), "w.toml")[0], key) == value
    assert getattr(load_case_text(BASE, "b.toml")[0], key) == default
    with pytest.raises(CaseError, match=key):
        load_case_text(replace_line(text, key, f'{key} = "{bad}"'), "c.toml")


def test_shipped_cases_parse_and_are_small():
    names = dict(list_cases())
    assert {"poiseuille", "hydrostatic"} <= set(names)
    assert all(names[n] for n in ("poiseuille", "hydrostatic"))  # each has a description
    for name in ("poiseuille", "hydrostatic"):
        path = resolve_case(name)
        assert path.parent == case_dir() and path.suffix == ".toml"
        scene, opts = mg.load_case(path)
        _, p = scene.arrays()
        assert 100 < len(p["kind"]) < 5000
        assert opts["t_end"] > 0 and opts["output_every"] > 0


def test_poiseuille_case_geometry():
    scene, _ = mg.load_case("poiseuille")
    cfg, p = scene.arrays()
    assert scene.periodic == (True, False)
    fluid = p["position"][p["kind"] == 0]
    assert len(np.unique(np.round(fluid[:, 1], 12))) == 30  # 30 particles across
    assert {w.side for w in scene.walls} == {"bottom", "top"}
    assert cfg["wall_slip"] == "no_slip" and cfg["gravity"][0] > 0


def test_hydrostatic_case_starts_hydrostatic():
    scene, _ = mg.load_case("hydrostatic")
    _, p = scene.arrays()
    f = p["kind"] == 0
    y = p["position"][f, 1]
    rho = p["density"][f]
    assert rho[np.argmin(y)] > rho[np.argmax(y)] > 1000.0


@pytest.mark.parametrize(
    "table, anchor, occurrence, bad, dotted",
    [
        ("simulation", "dx = 0.1", 0, "dtt = 1.0", "simulation.dtt"),
        ("domain", "periodic =", 0, "origin = [0.0, 0.0]", "domain.origin"),
        ("fluid", 'name = "oil"', 0, "densty = 1.0", "fluid[1].densty"),
        ("region", 'fluid = "oil"', 0, "colour = 1", "region[1].colour"),
        ("wall", 'side = "bottom"', 0, "angle = 90.0", "wall[0].angle"),
    ],
)
def test_unknown_key_reports_name_and_line(table, anchor, occurrence, bad, dotted):
    text, line = insert_after(BASE, anchor, bad, occurrence)
    with pytest.raises(CaseError) as err:
        load_case_text(text, "case.toml")
    msg = str(err.value)
    assert err.value.line == line, msg
    assert f"case.toml:{line}:" in msg and dotted in msg and "unknown key" in msg


def test_unknown_nested_key_in_inline_shape():
    text = replace_line(BASE, "radius = 0.25", "shape = { disk = { center = [0.5, 0.5], radus = 0.25 } }")
    with pytest.raises(CaseError, match=r"region\[1\]\.shape\.disk\.radus") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line_of(text, "radus")


def test_unknown_table_and_cfl_key():
    text = BASE + "\n[output]\nfields = []\n"
    with pytest.raises(CaseError, match="unknown key") as err:
        load_case_text(text, "c.toml")
    assert err.value.key == "output" and err.value.line == line_of(text, "[output]")
    text, line = insert_after(BASE, "dx = 0.1", "cfl = { acoustic = 0.2, viscus = 0.1 }")
    with pytest.raises(CaseError, match=r"simulation\.cfl\.viscus") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line


def test_reserved_keys_are_refused_not_ignored():
    # heat transfer, wetting and buffers are implemented now; a restart is `run --restart`, not a case key
    text, line = insert_after(BASE, "t_end = 1.0", 'restart = "latest"')
    with pytest.raises(CaseError, match=r"simulation\.restart: not supported by this version") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line


@pytest.mark.parametrize(
    "needle, new, key, words",
    [
        ("dx = 0.1", "dx = -0.1", "simulation.dx", "> 0"),
        ("dx = 0.1", 'dx = "small"', "simulation.dx", "a number"),
        ("dim = 2", "dim = 4", "simulation.dim", "one of 2, 3"),
        ("t_end = 1.0", "t_end = 1.0\nh_factor = 3.0", "simulation.h_factor", "<= 2.0"),
        ("t_end = 1.0", 't_end = 1.0\nkernel = "quintic"', "simulation.kernel", "cubic_spline"),
        ("t_end = 1.0", 't_end = 1.0\nscheme = "fast"', "simulation.scheme", "paper"),
        ("t_end = 1.0", "t_end = 1.0\nthreads = 1.5", "simulation.threads", "integer"),
        ("max = [1.0, 1.0]", "max = [1.0, 1.0, 1.0]", "domain.max", "list of 2"),
        ("periodic =", "periodic = [1, 0]", "domain.periodic", "booleans"),
        ("density = 800.0", "density = 0.0", "fluid[1].density", "> 0"),
        ("viscosity = 5.0e-3", "viscosity = -5.0e-3", "fluid[1].viscosity", ">= 0"),
        ("viscosity = 5.0e-3", 'viscosity = { law = "arrhenius", mu0 = 5.92e-3 }', "fluid[1].viscosity", "must be one of"),
        ('fluid = "oil"', 'fluid = "air"', "region[1].fluid", "water, oil"),
        ("velocity = [0.0, 0.1]", "velocity = [0.0]", "region[1].velocity", "list of 2"),
        ('side = "bottom"', 'side = "front"', "wall[0].side", "left"),
        ('side = "bottom"', 'side = "left"', "wall[0]", "periodic"),
    ],
)
def test_bad_values_name_key_range_and_line(needle, new, key, words):
    text = replace_line(BASE, needle, new)
    with pytest.raises(CaseError) as err:
        load_case_text(text, "c.toml")
    msg = str(err.value)
    assert key in msg and words in msg, msg
    assert err.value.line is not None
    first_new_line = new.splitlines()[-1].split("=")[0].strip()
    assert first_new_line in text.splitlines()[err.value.line - 1] or key.startswith("wall"), msg


def test_region_outside_domain_is_located():
    text = replace_line(BASE, "center = [0.5, 0.5]", "shape = { disk = { center = [0.9, 0.5], radius = 0.25 } }")
    with pytest.raises(CaseError, match="inside the domain") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line_of(text, "center = [0.9")


def test_missing_tables_and_keys():
    with pytest.raises(CaseError, match=r"\[domain\].*missing"):
        load_case_text("[simulation]\ndim = 2\ndx = 0.1\n", "c.toml")
    text = replace_line(BASE, "dx = 0.1", "")
    with pytest.raises(CaseError, match="simulation.dx.*required"):
        load_case_text(text, "c.toml")
    text = replace_line(BASE, "density = 800.0", "")
    with pytest.raises(CaseError, match=r"fluid\[1\]\.density.*required") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line_of(text, "[[fluid]]", 1)


def test_toml_syntax_error_has_line():
    text = replace_line(BASE, "dx = 0.1", "dx = = 0.1")
    with pytest.raises(CaseError, match="TOML") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line_of(text, "dx = = 0.1")


def test_duplicate_fluid_and_mixed_slip():
    text = replace_line(BASE, 'name = "oil"', 'name = "water"')
    with pytest.raises(CaseError, match="already used") as err:
        load_case_text(text, "c.toml")
    assert err.value.line == line_of(text, 'name = "water"', 1)
    text = replace_line(BASE, "periodic =", "periodic = [false, false]")
    text += '\n[[wall]]\nside = "top"\nslip = "free_slip"\n'
    with pytest.raises(CaseError, match="same slip"):
        load_case_text(text, "c.toml")


def test_scheme_preset_and_override():
    text = replace_line(BASE, "t_end = 1.0", 't_end = 1.0\nscheme = "paper"\nkernel = "wendland_c2"')
    scene, _ = load_case_text(text, "c.toml")
    assert scene.smoothing == "grad_h" and scene.kernel == "wendland_c2" and scene.artificial_viscosity[0] > 0


def test_load_case_file_and_missing(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(BASE)
    scene, _ = mg.load_case(path)
    assert scene.case_path == str(path)
    with pytest.raises(FileNotFoundError, match="built-in"):
        mg.load_case(tmp_path / "nothing.toml")
