"""Per-pass timings and ``marangoni bench --passes`` / ``bench cases`` (issue 23, items 3 and 4).

Only logical facts are tested (which passes run, how often, what the rows hold): timing is
never pass/fail.
"""

from __future__ import annotations

import json
import math

import pytest

pytest.importorskip("marangoni._core")

from marangoni import bench  # noqa: E402

#: Passes only a scene with the matching model may enter.
OPTIONAL = ("buffer_state", "walls", "wall_temperature", "contact_angle", "temperature", "shifting", "transport", "buffer_transfer")
#: Passes of every two-phase step.
ALWAYS = ("neighbors", "density", "eos", "colour", "colour_gradient", "curvature", "momentum", "surface_force", "time_step", "integrate")


def _calls(name: str, steps: int = 3, particles: int = 1600) -> dict[str, int]:
    core = bench.CASES[name](particles, 1).core
    core.step(steps)
    t = core.timings()
    return {k[len("calls."):]: int(v) for k, v in t.items() if k.startswith("calls.")}


def test_bare_drop_skips_every_optional_pass():
    calls = _calls("two-phase")
    assert set(calls) >= set(OPTIONAL) | set(ALWAYS)
    assert {k: calls[k] for k in OPTIONAL} == dict.fromkeys(OPTIONAL, 0)
    assert all(calls[k] > 0 for k in ALWAYS)


def test_rate_passes_run_once_per_step_plus_the_initial_rates():
    calls = _calls("thermocapillary-wetting", steps=4)
    for k in ("neighbors", "density", "eos", "walls", "wall_temperature", "colour", "contact_angle", "curvature", "momentum", "surface_force"):
        assert calls[k] == 5, k
    # The initial rates set the properties without a temperature step: 4 steps + 1.
    assert calls["temperature"] == 5
    assert calls["time_step"] == calls["integrate"] == 4
    assert calls["shifting"] == calls["buffer_state"] == calls["buffer_transfer"] == 0


@pytest.mark.parametrize(
    "name, runs, skips",
    [
        ("two-phase-walls", ("walls",), ("wall_temperature", "contact_angle", "temperature")),
        ("thermocapillary", ("temperature",), ("walls", "wall_temperature", "contact_angle")),
        ("thermocapillary-walls", ("walls", "wall_temperature", "temperature"), ("contact_angle",)),
        ("two-phase-shifting", ("shifting",), ("walls", "temperature", "transport")),
        ("thermocapillary-transport", ("transport", "temperature"), ("walls", "shifting")),
        ("channel-buffers", ("buffer_state", "buffer_transfer", "walls"), ("colour", "curvature", "surface_force", "temperature")),
        ("channel", ("walls", "momentum"), ("buffer_state", "buffer_transfer", "colour", "colour_gradient", "surface_force")),
    ],
)
def test_a_pass_runs_only_with_its_model(name, runs, skips):
    calls = _calls(name)
    assert all(calls[k] > 0 for k in runs), calls
    assert all(calls[k] == 0 for k in skips), calls


def test_stage_keys_are_sums_of_their_passes():
    core = bench.CASES["thermocapillary-walls"](1600, 1).core
    core.step(3)
    t = core.timings()
    stages = {
        "neighbors": ("neighbors",),
        "rates": ("density", "eos", "buffer_state", "walls", "momentum", "transport", "surface_force"),
        "interface": ("colour", "colour_gradient", "contact_angle", "curvature"),
        "energy": ("wall_temperature", "temperature"),
        "integrate": ("shifting", "buffer_transfer", "time_step", "integrate"),
    }
    passes = [k for k in t if k.startswith("pass.")]
    assert sorted(f"pass.{p}" for ps in stages.values() for p in ps) == sorted(passes)
    for stage, ps in stages.items():
        assert t[stage] == pytest.approx(sum(t[f"pass.{p}"] for p in ps), rel=1e-12, abs=1e-15)
    assert t["steps"] == 3


def test_pass_rows_and_table():
    rows = bench.run(["two-phase", "two-phase-walls"], 1600, [1], steps=2, warmup=1)
    bare, walls = rows
    assert "walls" in bare["skipped"] and "walls" not in walls["skipped"]
    assert bare["pass_calls"]["walls"] == 0 and walls["pass_calls"]["walls"] == 2
    assert set(bare["passes_ms_per_step"]) == set(bare["pass_calls"])
    saving = bench.skip_saving(bare, walls)
    assert saving["skipped"] == ["walls"]
    assert saving["saved_ms_per_step"] == pytest.approx(walls["passes_ms_per_step"]["walls"], abs=1e-4)
    text = bench.format_passes(rows)
    assert "two-phase/1t" in text and "two-phase-walls/1t" in text and "saved ms/step" in text


def test_variants_cover_every_skip_pair():
    assert set(bench.VARIANTS) == {n for pair in bench.SKIP_PAIRS for n in pair}
    assert set(bench.VARIANTS) <= set(bench.CASES)
    assert set(bench.MAIN_CASES) <= set(bench.CASES)


def test_bench_cases_rows(capsys):
    assert bench.main(["cases", "--wall", "0.05", "--warmup", "1", "--json", "--threads", "1"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["case"] for r in rows] == list(bench.PAPER_CASES)
    t_end = {"droplet-migration": 4.0, "microchannel-coalescence": 1.6}
    for r in rows:
        assert r["particles"] > 0 and r["threads"] == 1 and r["steps"] >= 1
        assert r["t_end_s"] == t_end[r["case"]]
        assert r["sim_time_start_s"] > 0  # after the warm-up step
        assert 0 < r["sim_time_advanced_s"] < r["t_end_s"]
        assert r["physical_s_per_wall_hour"] == pytest.approx(3600 * r["sim_time_advanced_s"] / r["wall_s"], rel=1e-3)
        assert r["projected_wall_hours_to_t_end"] == pytest.approx(r["t_end_s"] / r["physical_s_per_wall_hour"])
        assert r["mean_dt_s"] == pytest.approx(r["sim_time_advanced_s"] / r["steps"])
        assert math.isfinite(r["ms_per_step"]) and r["ms_per_step"] > 0
        assert r["failed"] is None  # 0.05 s is far from any known failure of the cases
        assert {"nproc", "loadavg", "other_cpu_load", "cpu_model"} <= set(r["machine"])


def test_bench_cases_rejects_bad_input(capsys):
    assert bench.main(["cases", "--wall", "0"]) == 2
    assert bench.main(["cases", "no-such-case", "--wall", "0.05"]) == 2
    capsys.readouterr()


def test_bench_cases_pass_split():
    r = bench.run_case("microchannel-coalescence", wall_s=0.05, warmup=1, threads=1)
    # Case B needs every model but shifting and the transport velocity: wetting walls, energy, an inlet and an outlet.
    for k in ("contact_angle", "wall_temperature", "temperature", "buffer_state", "buffer_transfer"):
        assert r["pass_calls"][k] == r["steps"], k
    assert r["skipped"] == ["transport", "shifting"]
    assert "microchannel-coalescence/1t" in bench.format_passes([r])


def test_the_yardstick_ratio_is_read_from_its_f64_two_thread_line():
    from marangoni import bench

    out = ("  f32 thr=2 N=40000 | ms/step: total 30.8 | 1.30 Mparticle-steps/s | 107.9 M real-pair-evals/s\n"
           "  f64 thr=1 N=40000 | ms/step: total 51.1 | 0.78 Mparticle-steps/s | 65.0 M\n"
           "  f64 thr=2 N=40000 nb_real=20.8 | ms/step: sort 0.616 total 34.476 | 1.16 Mparticle-steps/s | 96.4 M\n")
    assert bench.parse_yardstick(out) == 1.16
    assert bench.parse_yardstick("no such line") is None
    rows = bench.with_yardstick([{"particle_steps_per_s": 2.32e6}], 1.2, 1.0)
    assert rows[0]["yardstick_ratio"] == pytest.approx(2.32 / 1.1)
    assert bench.with_yardstick([{"particle_steps_per_s": 1e6}], None, None)[0]["yardstick_ratio"] is None
    assert bench.main(["--yardstick", "/nonexistent/yardstick", "--steps", "1"]) == 2
