"""Kill test (issue 22, item 5): a case run as a subprocess is killed with SIGKILL at seeded
random moments (several, so that some land while a snapshot or the XDMF sidecar is being
written: the run writes one every 8 steps), then the file must open, ``--restart`` must
continue it to t_end, and the end state must equal the uninterrupted run's bit for bit."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import marangoni as mg

pytest.importorskip("marangoni._core")

CASE = "poiseuille"
T_END = "0.06"  # 240 steps
EVERY = "0.002"  # a snapshot every 8 steps
def _cmd(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "marangoni", "run", CASE, "--out", str(out), "--t-end", T_END,
            "--every", EVERY, "--threads", "1", "--quiet", *extra]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(mg.__file__).parents[1]), env.get("PYTHONPATH", "")])
    env["MPLBACKEND"] = "Agg"
    return env


def _end_state(out: Path) -> mg.io.Frame:
    run = mg.load(out / f"{CASE}.h5")
    assert not run.failed and run.times[-1] == pytest.approx(float(T_END))
    return run.frame(-1)


def test_sigkill_at_random_moments_leaves_a_file_that_restarts_to_the_same_end(tmp_path):
    ref_dir = tmp_path / "straight"
    subprocess.run(_cmd(ref_dir), env=_env(), check=True, capture_output=True, timeout=120)
    ref = _end_state(ref_dir)
    rng = random.Random(22)
    killed_mid_run = 0
    for k in range(3):
        out = tmp_path / f"killed{k}"
        proc = subprocess.Popen(_cmd(out), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        h5, xdmf = out / f"{CASE}.h5", out / f"{CASE}.xdmf"
        # Kill after a seeded number of snapshots (the sidecar is rewritten after each, so its
        # <Time> count is the progress), plus a seeded fraction of one snapshot's interval:
        # the kill then lands mid-run whatever the machine's speed, sometimes inside a write.
        target, extra = rng.randint(2, 20), rng.uniform(0.0, 0.05)
        start = time.monotonic()
        while time.monotonic() - start < 90 and proc.poll() is None:
            if xdmf.exists() and xdmf.read_text(errors="replace").count("<Time ") >= target:
                break
            time.sleep(0.005)
        time.sleep(extra)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        run = mg.load(h5)  # opens: every snapshot flushed before the kill is readable
        if run.times[-1] < float(T_END):
            killed_mid_run += 1
        for f in run.frames():
            assert np.all(np.isfinite(f["position"]))
        done = subprocess.run(_cmd(out, "--restart"), env=_env(), capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        end = _end_state(out)
        assert end.step == ref.step
        # The snapshot's checkpoint holds everything the next step reads: bit for bit.
        differing = [name for name in ref if not np.array_equal(end[name], ref[name], equal_nan=True)]
        print(f"kill {k}: killed at t = {run.times[-1]:.4g} s ({len(run)} snapshots), fields differing: {differing}")
        assert not differing, (differing, done.stderr.splitlines()[:2])
    assert killed_mid_run >= 2  # the kills interrupted the run, not a finished one
