"""Every planner inside a small ``ompl.tools.Benchmark`` (2 runs), with and without an
exception injected into a run: the benchmark must not abort, and the crashed run is recorded.

The benchmark runs in a child process (``benchmark_probe.py``): an escaped exception
aborts the process, which must show up as a failed test, not as a dead test session.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

PROBE = Path(__file__).with_name("benchmark_probe.py")

PYTHON_PLANNERS = (
    "PRRTstar",
    "BDIPRRTstar",
    "BiTRRT",
    "BiTRRTclearance",
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "RRTConnect+greedy",
)
#: AORRTC is run alone with one run: the wheel's AORRTC, reused for a second run inside
#: ompl.tools.Benchmark, always times out and segfaults in about a third of the processes
#: (measured: 4 of 8, with or without a cost threshold or progress polling). It is OMPL's
#: C++ code; our harness must give AORRTC one run per Benchmark (or a fresh allocation).
BUILTINS = ("RRTstar", "InformedRRTstar", "RRTConnect", "BITstar", "SORRTstar")


def _run(tmp_path, inject, names, runs=2):
    proc = subprocess.run(
        [sys.executable, str(PROBE), str(tmp_path), "1" if inject else "0", str(runs), *names],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, f"benchmark aborted ({proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


CRASH = "7"  # ob.PlannerStatus values in the log's status ENUM
EXACT = "6"


@pytest.mark.parametrize("inject", [False, True])
def test_python_planners_in_benchmark(tmp_path, inject):
    res = _run(tmp_path, inject, PYTHON_PLANNERS)
    for name in PYTHON_PLANNERS:
        r = res[name]
        assert r["runs"] == 2, name
        if inject:
            assert r["status"][0] == CRASH, (name, r)
            assert r["solved"][0] == "0"
            assert r["status"][1] == EXACT, (name, r)
        else:
            assert r["status"] == [EXACT, EXACT], (name, r)
        text = open(r["log"], encoding="utf-8").read()
        assert name in text


def test_builtins_in_benchmark(tmp_path):
    res = _run(tmp_path, False, BUILTINS)
    for name in BUILTINS:
        assert res[name]["runs"] == 2
        assert res[name]["solved"][0] == "1", (name, res[name])
        assert CRASH not in res[name]["status"], (name, res[name])


def test_aorrtc_in_benchmark_one_run(tmp_path):
    res = _run(tmp_path, False, ("AORRTC",), runs=1)
    assert res["AORRTC"]["runs"] == 1
    assert res["AORRTC"]["solved"] == ["1"]
