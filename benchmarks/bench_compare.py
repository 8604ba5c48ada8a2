"""Wall time of ``uavbench compare`` on two 10-planner x 5-world x 50-run databases.

The databases are built cheaply and stated as such: synthetic OMPL benchmark *log files*
(OMPL's own text format, with our columns — first solution time, state and segment checks
— and progress rows of best cost, time and cumulative checks every 50 ms up to the 1 s
limit) are converted by OMPL's own ``ompl.tools.readBenchmarkLog``, exactly as the harness
converts real logs. Run times, lengths and checks are drawn from seeded log-normal models;
B differs from A in three planners (one faster, one with longer paths, one that fails
more), so every verdict path runs. Real runs of this size would take hours of planning;
the comparison's cost depends on the table sizes, not on where the numbers came from.

    python benchmarks/bench_compare.py [--planners 10 --worlds 5 --runs 50 --repeat 3]

Prints the time of each phase (read, statistics, figures and documents) and the total,
for the library call and for the ``uavbench compare`` command in a fresh process.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

STATUS = (
    "status|Unknown status|Invalid start|Invalid goal|Unrecognized goal type|Timeout|"
    "Approximate solution|Exact solution|Crash|Unknown status|Unknown status"
)
RUN_COLUMNS = [
    "approximate solution BOOLEAN",
    "first solution time REAL",
    "segment checks INTEGER",
    "solution length REAL",
    "solved BOOLEAN",
    "state checks INTEGER",
    "status ENUM",
    "time REAL",
]
TIME_LIMIT_S = 1.0
GRID_S = 0.05
STRAIGHT_M = 94.07


def _planner_model(i: int) -> dict[str, float]:
    """Per-planner parameters of the synthetic distributions (even index: anytime)."""
    return {
        "success": 0.75 + 0.025 * i,
        "t_mu": math.log(0.01 * (1 + i)),
        "stretch": 0.02 + 0.01 * i,
        "checks_mu": math.log(400.0 * (1 + i)),
        "anytime": i % 2 == 0,
    }


def _fmt(x: float | int | None) -> str:
    if x is None:
        return ""
    return repr(float(x)) if isinstance(x, float) else str(x)


def write_log(path: Path, world: int, n_planners: int, runs: int, seed: int, planted: bool):
    """One experiment's OMPL log, in the format ``ompl.tools.Benchmark`` writes."""
    rng = np.random.default_rng([seed, world])
    out = [
        "OMPL version 2.0.1",
        f"Experiment world{world}",
        "3 experiment properties",
        "cylinders INTEGER = 250",
        f"world_seed INTEGER = {world}",
        f"straight_line REAL = {STRAIGHT_M!r}",
        "Running on synthetic",
        "Starting at 2026-01-01 00:00:00",
        "<<<|",
        "synthetic setup",
        "|>>>",
        "<<<|",
        "Model name:                              Synthetic CPU",
        "|>>>",
        "1 is the random seed",
        f"{TIME_LIMIT_S!r} seconds per run",
        "4096 MB per run",
        f"{runs} runs per planner",
        "1.0 seconds spent to collect the data",
        "1 enum type",
        STATUS,
        f"{n_planners} planners",
    ]
    for i in range(n_planners):
        m = _planner_model(i)
        if planted and i == 0:
            m["t_mu"] -= math.log(2.0)  # twice as fast
        if planted and i == 1:
            m["stretch"] *= 3.0  # longer paths
        if planted and i == 2:
            m["success"] -= 0.3  # fails more
        out += [f"geometric_Planner{i}", "1 common properties", "language = Python"]
        out += [f"{len(RUN_COLUMNS)} properties for each run", *RUN_COLUMNS, f"{runs} runs"]
        progress = []
        for _ in range(runs):
            ok = rng.random() < m["success"]
            t1 = min(float(rng.lognormal(m["t_mu"], 0.5)), TIME_LIMIT_S)
            final = STRAIGHT_M * (1 + m["stretch"] * abs(rng.normal()) + 0.01)
            first = final * (1.1 if m["anytime"] else 1.0)
            solve = TIME_LIMIT_S if (m["anytime"] or not ok) else t1
            checks = float(rng.lognormal(m["checks_mu"], 0.3))
            vals = [
                0,
                t1 if ok else None,
                int(checks * 0.4),
                final if ok else None,
                int(ok),
                int(checks * 0.6),
                6 if ok else 4,
                solve,
            ]
            out.append("; ".join(_fmt(v) for v in vals) + "; ")
            grid = [k * GRID_S for k in range(int(solve / GRID_S) + 1)]
            samples = []
            for t in sorted({*grid, *([t1] if ok else [])}):
                if ok and t >= t1:
                    cost = final + (first - final) * (t1 / t) ** 0.7
                else:
                    cost = None
                samples.append(f"{_fmt(cost)},{int(checks * t / solve)},{t!r},")
            progress.append(";".join(samples) + ";")
        out += ["3 progress properties for each run", "best cost REAL", "checks INTEGER"]
        out += ["time REAL", f"{runs} runs", *progress, "."]
    path.write_text("\n".join(out) + "\n")


def build(db: Path, n_planners: int, n_worlds: int, runs: int, seed: int, planted: bool):
    from ompl.tools import readBenchmarkLog

    logs = []
    for w in range(n_worlds):
        log = db.with_name(f"{db.stem}_world{w}.log")
        write_log(log, w, n_planners, runs, seed, planted)
        logs.append(str(log))
    with contextlib.redirect_stdout(io.StringIO()):
        readBenchmarkLog(str(db), logs, False)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--planners", type=int, default=10)
    p.add_argument("--worlds", type=int, default=5)
    p.add_argument("--runs", type=int, default=50)
    p.add_argument("--repeat", type=int, default=3, help="timed repetitions (median shown)")
    a = p.parse_args(argv)

    from uavbench.benchmark import compare as cmp

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "a").mkdir()
        (root / "b").mkdir()
        t0 = time.perf_counter()
        build(root / "a" / "benchmark.db", a.planners, a.worlds, a.runs, 1, planted=False)
        build(root / "b" / "benchmark.db", a.planners, a.worlds, a.runs, 2, planted=True)
        print(
            f"synthetic databases (OMPL log format -> readBenchmarkLog): {a.planners} planners"
            f" x {a.worlds} worlds x {a.runs} runs each, built in "
            f"{time.perf_counter() - t0:.1f} s; "
            f"{(root / 'a' / 'benchmark.db').stat().st_size / 1e6:.1f} MB each"
        )
        names = ("read", "statistics", "write", "total")
        wall: dict[str, list[float]] = {n: [] for n in names}
        cpu: dict[str, list[float]] = {n: [] for n in names}
        for k in range(a.repeat):
            marks = [(time.perf_counter(), time.process_time())]
            da = cmp.open_database(root / "a" / "benchmark.db")
            dbb = cmp.open_database(root / "b" / "benchmark.db")
            marks.append((time.perf_counter(), time.process_time()))
            res = cmp.compare_databases(da, dbb)
            marks.append((time.perf_counter(), time.process_time()))
            cmp.write_compare(res, root / f"out{k}")
            marks.append((time.perf_counter(), time.process_time()))
            spans = [(1, 0), (2, 1), (3, 2), (3, 0)]
            for name, (j, i) in zip(names, spans, strict=True):
                wall[name].append(marks[j][0] - marks[i][0])
                cpu[name].append(marks[j][1] - marks[i][1])
        verdicts = {v: sum(r.verdict == v for r in res.rows) for v in ("better", "worse")}
        print(
            f"rows: {len(res.rows)} ({verdicts['better']} better, {verdicts['worse']} worse); "
            f"figures: {len(list((root / 'out0').glob('*.png')))}; "
            f"compare.html {(root / 'out0' / 'compare.html').stat().st_size / 1e6:.1f} MB"
        )
        print(f"library call, median of {a.repeat} (wall / CPU of this process):")
        for name in names:
            print(
                f"  {name:10s} {np.median(wall[name]):6.2f} s wall / "
                f"{np.median(cpu[name]):6.2f} s CPU"
            )
        t0 = time.perf_counter()
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.run(
            [sys.executable, "-m", "uavbench", "compare", str(root / "a" / "benchmark.db")]
            + [str(root / "b" / "benchmark.db"), "--out", str(root / "cli")],
            capture_output=True,
            text=True,
        )
        elapsed = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        child_cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if proc.returncode != 0:
            print(proc.stderr, file=sys.stderr)
            return 1
        print(
            f"`uavbench compare` command, fresh process (imports included): {elapsed:.2f} s "
            f"wall / {child_cpu:.2f} s CPU"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
