"""Start-up cost of the command line and of entry-point discovery.

Prints, each in fresh processes (the median of ``--repeat`` runs):

- the wall time of ``uavbench --help`` (goal: under 1 s), and how many times it read the
  installed distributions' entry points (goal: never; discovery is lazy);
- the cost of one discovery of the ``uavbench.planners`` group in a fresh process, cold
  (``importlib.metadata`` imported by it) and warm (a second scan), with the number of
  distributions on ``sys.path``, as a fraction of ``uavbench --help``, and against reading
  every distribution's METADATA (what discovery avoids);
- resolving a plug-in by name (discovery plus importing it) against resolving a built-in,
  with the example plug-in package (``examples/plugin``) installed into a temporary folder.

Usage: ``python benchmarks/bench_cli.py [--repeat 5]``
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Counts discover() calls while ``uavbench --help`` runs, in the child process.
_HELP_PROBE = """
import json, sys, time
t0 = time.perf_counter()
import uavbench.core.loader as loader
calls = []
real = loader.discover
loader.discover = lambda *a, **k: calls.append(a) or real(*a, **k)
from uavbench.cli import main
try:
    main(["--help"])
except SystemExit:
    pass
print(json.dumps({"discover_calls": len(calls), "in_process_s": time.perf_counter() - t0}),
      file=sys.stderr)
"""

_DISCOVER_PROBE = """
import json, sys, time
t0 = time.perf_counter()
from uavbench.core.loader import discover
t1 = time.perf_counter()
import importlib.metadata
tm = time.perf_counter()
scan = discover("uavbench.planners")
t2 = time.perf_counter()
discover("uavbench.planners")
t3 = time.perf_counter()
from importlib import metadata
t4 = time.perf_counter()
n = sum(1 for d in metadata.distributions() if d.metadata["Name"])  # what discovery avoids
t5 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "metadata_import_s": tm - t1, "cold_s": t2 - tm,
                  "warm_s": t3 - t2,
                  "every_metadata_s": t5 - t4, "distributions": n,
                  "plugins": sorted(scan.plugins)}))
"""

_RESOLVE_PROBE = """
import json, sys, time
from uavbench.planners import registry
t0 = time.perf_counter()
registry.resolve(sys.argv[1])
print(json.dumps({"resolve_s": time.perf_counter() - t0}))
"""


def _run(code: str, *args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=300
    )


def _median(values: list[float]) -> float:
    return statistics.median(values)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="fresh processes per figure")
    args = ap.parse_args()
    exe = shutil.which("uavbench") or "uavbench"

    walls, calls = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        subprocess.run([exe, "--help"], capture_output=True, check=True, timeout=120)
        walls.append(time.perf_counter() - t0)
        probe = _run(_HELP_PROBE)
        calls.append(json.loads(probe.stderr.strip().splitlines()[-1])["discover_calls"])
    help_s = _median(walls)
    print(f"uavbench --help: {help_s * 1e3:.0f} ms median wall (min {min(walls) * 1e3:.0f} ms)")
    print(f"  entry-point discoveries during --help: {max(calls)} (goal 0)")

    rows = [json.loads(_run(_DISCOVER_PROBE).stdout) for _ in range(args.repeat)]
    meta = _median([r["metadata_import_s"] for r in rows])
    cold = _median([r["cold_s"] for r in rows])
    warm = _median([r["warm_s"] for r in rows])
    print(
        f"discovery of uavbench.planners over {rows[0]['distributions']} distributions:"
        f" import importlib.metadata {meta * 1e3:.1f} ms, then {cold * 1e3:.1f} ms cold,"
        f" {warm * 1e3:.1f} ms warm (all of it {(meta + cold) / help_s:.1%} of uavbench --help)"
    )
    every = _median([r["every_metadata_s"] for r in rows])
    print(
        f"  parsing every distribution's METADATA instead: {every * 1e3:.1f} ms"
        f" ({every / warm:.1f}x the warm discovery)"
    )

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        shutil.copytree(ROOT / "examples" / "plugin", src)
        site = Path(tmp) / "site"
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index"]
            + ["--no-build-isolation", "--target", str(site), str(src)],
            check=True,
            capture_output=True,
            timeout=300,
        )
        env = {**os.environ, "PYTHONPATH": str(site)}
        times = {}
        for name in ("RRTConnect", "ExampleRRT", "ExampleRRT+greedy"):
            times[name] = _median(
                [
                    json.loads(_run(_RESOLVE_PROBE, name, env=env).stdout)["resolve_s"]
                    for _ in range(args.repeat)
                ]
            )
        print(
            "resolve (after importing the registry): "
            + ", ".join(f"{n} {t * 1e3:.1f} ms" for n, t in times.items())
            + f"; plug-in / built-in {times['ExampleRRT'] / times['RRTConnect']:.0f}x"
        )


if __name__ == "__main__":
    main()
