"""Identical runs under a collision-check budget, whatever the machine's speed, load or CPU.

Each of our planners runs in fresh processes with the same seed and a termination
condition that stops at N state + segment checks (``budget_probe.py``):

- once on a quiet machine,
- once with a CPU hog on every core (the runs get slower, never different),
- once with numpy's CPU-specific SIMD kernels disabled (``NPY_DISABLE_CPU_FEATURES``:
  what an older CPU would run),

and every non-time statistic, the progress costs and the path must be bit-identical.
Another seed must give other runs (the test can fail). The budgets bind for the
anytime planners and for the P-RRT* run cut before its first solution.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

PROBE = Path(__file__).with_name("budget_probe.py")
WORLDS = "dense250,dense2d"
SEED = 11
#: name[params]:budget (no budget: the planner returns at its first solution)
SPECS = (
    "PRRTstar",
    "BDIPRRTstar",
    "BiTRRT",
    "BiTRRTclearance",
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "RRTConnect+greedy",
    "PRRTstar:150",
    "PRRTstar[anytime=true]:3000",
    "BDIPRRTstar[anytime=true]:3000",
    "PRRTstar+greedy[anytime=true]:3000",
    "BDIPRRTstar+greedy[anytime=true]:3000",
)
BUDGET_BOUND = {s for s in SPECS if ":" in s}


def _probe(seed: int, env: dict[str, str] | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(PROBE), WORLDS, str(seed), *SPECS],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, **(env or {})},
    )


def _result(proc: subprocess.Popen) -> dict:
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-2000:]
    return json.loads(out.strip().splitlines()[-1])


def _no_simd_env() -> dict[str, str]:
    """Disable every numpy dispatch target this CPU would use (none: same as quiet)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    targets = [t for t in __cpu_dispatch__ if __cpu_features__.get(t)]
    return {"NPY_DISABLE_CPU_FEATURES": " ".join(targets)} if targets else {}


@pytest.fixture(scope="module")
def runs():
    quiet = _result(_probe(SEED))
    hogs = [
        subprocess.Popen([sys.executable, "-c", "while True: pass"])
        for _ in range(os.cpu_count() or 2)
    ]
    try:
        loaded = _result(_probe(SEED))
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    no_simd, other = _probe(SEED, _no_simd_env()), _probe(SEED + 1)
    return quiet, loaded, _result(no_simd), _result(other)


@pytest.mark.parametrize("world", WORLDS.split(","))
@pytest.mark.parametrize("spec", SPECS)
def test_same_seed_same_run(spec, world, runs):
    quiet, loaded, no_simd, other = (r[f"{spec}@{world}"] for r in runs)
    assert not quiet["time_cap_hit"]
    assert quiet["budget_bound"] == (spec in BUDGET_BOUND)
    if quiet["exact"] or spec in BUDGET_BOUND:
        assert quiet["path"], "nothing to compare"
    assert loaded == quiet, "a CPU hog changed the run"
    assert no_simd == quiet, "numpy's CPU-specific kernels changed the run"
    assert other["path"] != quiet["path"] or other["stats"] != quiet["stats"]
