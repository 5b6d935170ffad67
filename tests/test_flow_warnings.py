"""Scenes whose flow the scheme cannot give say so at build time: a Marangoni flow weaker than
the spurious currents (UnresolvedFlowWarning), particles held in place where the interface
is not a steady solution of the held problem (HeldParticlesWarning), and a large density ratio
with fluids less viscous on the capillary scale than the scheme holds (LowOhnesorgeWarning)."""
import math
import warnings

import pytest

import marangoni as mg
from marangoni import scales
from marangoni.validate_thermal import _migration_scene


def migration_scene(sigma_T_G_R_over_sigma0, resolution=10, **kw):
    """A drop of R = 1 in a 6 R box, gradient G = 1 K per unit length, sigma_0 = 4: the
    capillary number of its Marangoni flow is |sigma_T| G R / sigma_0."""
    R, G, sigma0 = 1.0, 1.0, 4.0
    sigma_T = -sigma_T_G_R_over_sigma0 * sigma0 / (G * R)
    props = (1.0, 0.1, 0.1, 1.0)
    return _migration_scene(R / resolution, 6 * R, R, G, 10.0, {"outer": props, "drop": (1.0, 0.05, 0.3, 1.0)},
                            sigma0, sigma_T, **kw)


def test_the_measured_spurious_level_is_interpolated_between_its_resolutions():
    (r0, c0), (r1, c1) = scales.SPURIOUS_CA[0], scales.SPURIOUS_CA[1]
    assert scales.spurious_capillary_number(r0) == c0
    assert scales.spurious_capillary_number(0.5 * (r0 + r1)) == pytest.approx(0.5 * (c0 + c1))
    assert scales.spurious_capillary_number(1000.0) == scales.SPURIOUS_CA[-1][1]


def test_a_weak_gradient_is_flagged_with_both_numbers_and_the_gradient_that_would_resolve_it():
    # sigma_T G R / sigma_0 = 5e-4, the microfluidic example, at R = 10 dx
    msgs = scales.unresolved_flow_warnings(migration_scene(5e-4))
    assert len(msgs) == 1, msgs
    ca_s = scales.spurious_capillary_number(10.0)
    assert "= 0.0005 " in msgs[0] and f"{ca_s:.3g}" in msgs[0] and "R/dx = 10" in msgs[0], msgs[0]
    # the gradient it names does resolve the flow
    need = float(msgs[0].rsplit("|grad T| >= ", 1)[1].split(" ")[0])
    assert need == pytest.approx(scales.RESOLVED_FLOW_MULTIPLE * ca_s * 4.0 / (5e-4 * 4.0), rel=1e-2)
    with pytest.warns(mg.UnresolvedFlowWarning):
        migration_scene(5e-4).build()


def test_a_flow_ten_times_above_the_spurious_level_is_not_flagged():
    ca = 1.01 * scales.RESOLVED_FLOW_MULTIPLE * scales.spurious_capillary_number(10.0)
    assert scales.unresolved_flow_warnings(migration_scene(ca)) == []
    assert scales.unresolved_flow_warnings(migration_scene(0.99 * ca)) != []
    # no gradient, no Marangoni flow to resolve
    assert scales.unresolved_flow_warnings(migration_scene(0.0)) == []


def test_a_slow_flow_past_a_contact_line_is_flagged_and_a_fast_one_is_not():
    # The paper's case B: contact-line currents ~Ca 3e-3 sigma / mu_water, ~600 x its 400 um/s
    scene, _ = mg.load_case("microchannel-coalescence")
    msgs = scales.contact_line_warnings(scene)
    assert len(msgs) == 1 and "ends on a wall" in msgs[0] and "0.0004 m/s" in msgs[0], msgs
    u_s = float(msgs[0].split("spurious currents of ~", 1)[1].split(" ")[0])
    mu = min(scales.value_at(scene.fluid(n).viscosity, 313.0) for n in ("oil", "water"))
    assert u_s == pytest.approx(scales.CONTACT_LINE_SPURIOUS_CA * 0.052 / mu, rel=0.02)
    # the speed it names clears it; the same channel without walls' contact angle or caps has none
    scene.velocity_scale = 1.01 * u_s / scales.CONTACT_LINE_FLOW_MULTIPLE
    assert scales.contact_line_warnings(scene) == []
    scene.velocity_scale = 0.99 * u_s / scales.CONTACT_LINE_FLOW_MULTIPLE
    assert scales.contact_line_warnings(scene) != []
    # the channel-droplet case (1.7 x) is not flagged; a free drop has no contact line
    assert scales.contact_line_warnings(mg.load_case("channel-droplet")[0]) == []
    assert scales.contact_line_warnings(migration_scene(0.05)) == []


def test_a_held_drop_is_flagged():
    scene = migration_scene(0.05, formulation="paper", advection=False)
    msgs = scales.held_interface_warnings(scene)
    assert len(msgs) == 1 and "regions[1]" in msgs[0] and "advection = True" in msgs[0], msgs
    assert scales.held_interface_warnings(migration_scene(0.05)) == []


def layers(mu_top, a=1.0e-3, b=1.5e-3, L=2.0e-3):
    """Two layers of the Pendse & Esmaeeli kind, held in place."""
    dx = 0.25e-3
    scene = mg.Scene(dim=2, dx=dx, domain_min=[0, 0], domain_max=[2 * L, a + b], periodic=[True, False],
                     formulation="paper", advection=False, length_scale=a)
    for name, mu in (("bottom", 1e-2), ("top", mu_top)):
        scene.add_fluid(mg.Fluid(name, density=1000.0, viscosity=mu, conductivity=1.0, heat_capacity=1.0))
    scene.add_region("bottom", mg.Box([0, 0], [2 * L, a + b]), temperature=288.0)
    scene.add_region("top", mg.Box([0, b], [2 * L, a + b]), temperature=288.0)
    scene.add_wall("bottom", thermal="fixed", temperature=mg.Sinusoidal(293.0, 4.0, 2 * L))
    scene.add_wall("top", thermal="fixed", temperature=283.0)
    scene.add_interface(("bottom", "top"), 2e-3, dtension_dT=-7.5e-5, T_ref=283.0)
    return scene


def test_held_layers_are_flagged_unless_the_flat_interface_balances_the_normal_stress():
    need = scales.flat_interface_viscosity_ratio(1.0e-3, 1.5e-3, 2.0e-3)
    assert 0.2 < need < 0.4  # 0.292 at b = 1.5 a (docs/validation.md)
    assert scales.held_interface_warnings(layers(need * 1e-2)) == []
    msgs = scales.held_interface_warnings(layers(1e-2))
    assert len(msgs) == 1 and f"{need:.4g}" in msgs[0] and "= 1 " in msgs[0], msgs
    with pytest.warns(mg.HeldParticlesWarning):
        layers(1e-2).build()


def drop_in(outer, drop, sigma, R=2e-4, res=10):
    """A Disk drop of radius R in a 4 R periodic box: ``outer`` and ``drop`` are (rho, mu)."""
    L = 4 * R
    scene = mg.Scene(dim=2, dx=R / res, domain_min=(0, 0), domain_max=(L, L), periodic=(True, True), threads=1)
    scene.plausibility_warnings = False
    scene.add_fluid(mg.Fluid("outer", *outer))
    scene.add_fluid(mg.Fluid("drop", *drop))
    scene.add_region("outer", mg.Box((0, 0), (L, L)))
    scene.add_region("drop", mg.Disk((L / 2, L / 2), R))
    scene.add_interface(("outer", "drop"), sigma)
    return scene


AIR, WATER = (1.2, 1.8e-5), (1000.0, 1.0e-3)


def test_water_in_air_warns_with_both_ohnesorge_numbers_and_the_viscosities_that_would_hold():
    scene = drop_in(AIR, WATER, 0.07)
    (msg,) = scales.low_ohnesorge_warnings(scene)
    # Oh = mu / sqrt(rho sigma R): air 1.8e-5 / sqrt(1.2 * 0.07 * 2e-4), water 1e-3 / sqrt(1000 * 0.07 * 2e-4)
    assert "density ratio 833" in msg and "'outer' 0.00439" in msg and "'drop' 0.00845" in msg
    assert "'outer' mu >= 6.15e-05 Pa s" in msg and "'drop' mu >= 0.00177 Pa s" in msg
    with pytest.warns(mg.LowOhnesorgeWarning, match="Ohnesorge"):
        scene.build()


def test_viscous_enough_or_low_density_ratio_scenes_do_not_warn():
    # the ratio-1000 validation's fluids (Oh 0.02 / 0.063) and water in oil (ratio 1.25, Oh 0.008)
    assert scales.low_ohnesorge_warnings(drop_in((1.0, 0.01), (1000.0, 1.0), 1.0, R=0.25)) == []
    assert scales.low_ohnesorge_warnings(drop_in((800.0, 5e-3), WATER, 0.03, R=5e-4)) == []
    # ratio 10 exactly is not above the threshold
    assert scales.low_ohnesorge_warnings(drop_in((100.0, 1.8e-5), WATER, 0.07)) == []


@pytest.mark.xfail(strict=True, raises=(mg.InstabilityError, AssertionError),
                   reason="issue 19 item 1: a low-viscosity drop at density ratio ~1000 (water in air) is not held")
def test_water_in_air_runs_one_millisecond_within_one_percent_density_variation():
    # Measured with the defaults: the Laplacian viscous form stopped with InstabilityError at
    # t = 0.43 ms (step 8 803); the central form, the default here since the thirty-third stop
    # (viscosity ratio 56), reaches 1 ms at 9.1 % density variation (max |u| 4.4 m/s) and
    # stops at 1.21 ms. Both stop with a named error, not NaNs. When this passes,
    # LowOhnesorgeWarning's threshold is to be re-measured.
    pytest.importorskip("marangoni._core")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mg.LowOhnesorgeWarning)
        sim = drop_in(AIR, WATER, 0.07).build()
    sim.core.run_until(1e-3)
    assert math.isfinite(sim.diagnostics()["kinetic_energy"])
    assert sim.diagnostics()["density_variation"] <= 0.01
