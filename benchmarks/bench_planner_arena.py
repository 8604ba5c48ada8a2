"""Progress rows for Planner Arena: what its smoothing needs, and what the rows cost.

Prints:

- **loess robustness**: the share of Planner Arena's progress fits (plotnine's
  ``geom_smooth(method="loess", span=0.1)``, i.e. scikit-misc's loess) that fail on
  progress rows built by the harness's own ``_progress_rows`` for random runs, as a
  function of the number of rows from a run's first solution to the horizon and of the
  runs per planner, for first-solution planners (one event) and optimising ones (several);
- **database size** on the quick preset's shape (the default 7 planners x 20 runs x 1 s
  on dense250): the sweep's ``benchmark.db`` (progress to the time limit), against the
  same database with each run's progress cut back to the old rule (the 50 ms grid only up
  to where the run stopped, plus every improvement), both vacuumed; one sweep, so the
  ratio is not disturbed by machine load.

Usage: ``python benchmarks/bench_planner_arena.py [--trials 500] [--skip-size] [--out DIR]``
(the size part runs the quick sweep: about 70 s of planning on 2 workers).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sqlite3
import subprocess
import sys
import tempfile
from pathlib import Path

OLD_INTERVAL = 0.05  # s, the old grid step (the config's default progress_interval)


def _fits(solved_rows: int, kind: str, runs: int, trials: int, seed: int) -> int:
    """Failed loess fits out of ``trials`` (run in a child: scikit-misc can segfault)."""
    cell = json.dumps([solved_rows, kind, runs, trials, seed])
    res = subprocess.run(
        [sys.executable, __file__, "--fits-child", cell], capture_output=True, text=True
    )
    if res.returncode != 0:
        return trials  # a crashed fit counts as failures for every trial in the batch
    return int(res.stdout.strip().splitlines()[-1])


def _fits_child(cell: str) -> None:
    import numpy as np
    from skmisc.loess import loess

    from uavbench.benchmark import worker
    from uavbench.benchmark.instrument import RunRecord

    solved_rows, kind, runs, trials, seed = json.loads(cell)
    worker.MIN_SOLVED_TIMES = int(solved_rows)
    rng = np.random.default_rng(int(seed))
    failed = 0
    for _ in range(int(trials)):
        xs, ys = [], []
        typical = rng.uniform(0.0, 0.98)  # the planner's first-solution time / horizon
        for _ in range(int(runs)):
            t0 = min(0.999, max(1e-4, typical * rng.uniform(0.5, 1.5)))
            cost = 100.0 + rng.uniform(0.0, 50.0)
            events = [(t0, cost)]
            if kind == "optimising":
                for t in np.sort(rng.uniform(t0, 1.0, rng.integers(0, 30))):
                    cost *= rng.uniform(0.95, 1.0)
                    events.append((float(t), cost))
            for row in worker._progress_rows(RunRecord(events=events), OLD_INTERVAL, 1.0):
                if row["best cost REAL"]:
                    xs.append(float(row["time REAL"]))
                    ys.append(float(row["best cost REAL"]))
        x, y = np.asarray(xs), np.asarray(ys)
        try:
            fit = loess(x, y, span=0.1)
            fit.fit()
            fit.predict(np.linspace(x.min(), x.max(), 80))
        except Exception:
            failed += 1
    print(failed)


def _old_rows(times, costs, stop: float) -> list[tuple[float, float | None]]:
    """The old rule from a run's rows: improvements + the 50 ms grid up to ``stop``."""
    events, best = [], math.inf
    for t, c in zip(times, costs, strict=True):
        if c is not None and c < best:
            best = c
            events.append((t, c))
    grid = {round(i * OLD_INTERVAL, 9) for i in range(int(stop / OLD_INTERVAL) + 1)}
    grid.update(t for t, _ in events)
    out, best, k = [], None, 0
    for t in sorted(grid):
        while k < len(events) and events[k][0] <= t + 1e-9:
            best = events[k][1]
            k += 1
        out.append((t, best))
    return out


def _size(out: Path) -> None:
    from uavbench.benchmark.config import DEFAULT_PLANNERS, load_config
    from uavbench.benchmark.runner import run_sweep

    cfg = load_config(
        planners=list(DEFAULT_PLANNERS),
        runs=20,
        time=1.0,
        workers=2,
        worlds=["dense250"],
        out=str(out / "quick"),
    )
    res = run_sweep(cfg, show_progress=True)
    new, old = out / "new.db", out / "old.db"
    shutil.copy(res.db, new)
    shutil.copy(res.db, old)
    with sqlite3.connect(old) as conn:
        stops = dict(conn.execute("SELECT id, time FROM runs"))
        rows = []
        for rid, stop in stops.items():
            got = conn.execute(
                "SELECT time, best_cost FROM progress WHERE runid = ? ORDER BY time", (rid,)
            ).fetchall()
            old_rows = _old_rows([t for t, _ in got], [c for _, c in got], stop)
            rows += [(rid, t, c) for t, c in old_rows]
        conn.execute("DELETE FROM progress")
        conn.executemany("INSERT INTO progress (runid, time, best_cost) VALUES (?, ?, ?)", rows)
    counts = {}
    for db in (new, old):
        with sqlite3.connect(db) as conn:
            conn.execute("VACUUM")
            counts[db] = conn.execute("SELECT COUNT(*) FROM progress").fetchone()[0]
    n_new, n_old = new.stat().st_size, old.stat().st_size
    print(f"\nquick preset shape: {len(DEFAULT_PLANNERS)} planners x 20 runs x 1 s on dense250")
    print(f"  progress rows: {counts[old]} (to where each run stopped) -> {counts[new]} (to 1 s)")
    print(
        f"  benchmark.db:  {n_old / 1024:.0f} KiB -> {n_new / 1024:.0f} KiB "
        f"(+{(n_new - n_old) / 1024:.0f} KiB, x{n_new / n_old:.2f})"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=500, help="random planners per cell")
    ap.add_argument("--skip-size", action="store_true", help="skip the quick sweep")
    ap.add_argument("--out", type=Path, help="keep the sweep here (default: a temp dir)")
    ap.add_argument("--fits-child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.fits_child:
        _fits_child(args.fits_child)
        return 0

    print("failed Planner Arena progress fits (loess, span 0.1) on random planners")
    print("rows after first solution | runs | first-solution | optimising")
    for solved_rows in (40, 45, 48, 50):
        for runs in (1, 3):
            cells = [
                _fits(solved_rows, kind, runs, args.trials, seed=solved_rows * 10 + runs)
                for kind in ("first-solution", "optimising")
            ]
            print(
                f"{solved_rows:>25} | {runs:>4} | "
                + " | ".join(f"{c:>4}/{args.trials}" for c in cells)
            )
    if not args.skip_size:
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            _size(args.out)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                _size(Path(tmp))
    return 0


if __name__ == "__main__":
    sys.exit(main())
