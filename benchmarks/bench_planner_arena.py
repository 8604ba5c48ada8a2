"""Progress rows for Planner Arena: what its smoothing needs, and what the rows cost.

Prints:

- **loess robustness**: how many of Planner Arena's progress fits (plotnine's
  ``geom_smooth(method="loess", span=0.1)``, i.e. scikit-misc's loess, one fit per
  planner over all its runs) fail on progress rows built by the harness's own
  ``_progress_rows``, and the largest share of loess's k-d tree room any fit used (the
  tree has room for max(200, rows) cells; past it the fit fails with "k-d tree limited by
  memory"). Three rules on the same planners: the one before (50-row minimums, a whole
  50-step grid of its own for a run short of rows), the top-up at 50 rows, and the
  harness's (``MIN_GRID_STEPS``, ``MIN_SOLVED_TIMES``, topped up). Planners: random ones
  of every shape (1 to 30 runs; time limits of 0.3, 1 and 10 s; first solutions from the
  first millisecond to the end of the run, log-uniform, or for half of them all within
  the first 8 % of it; some runs unsolved; first-solution planners with one event and
  optimising ones with up to 30 improvements; both progress attributes, best cost and
  checks), then the shape that failed before (every run solved early), and the recorded
  case (a sweep of 3 x 0.3 s runs whose first solutions came at 7, 11 and 16 ms). The
  tree's size is computed by :func:`_kd_cells`, which rebuilds loess's 1-D k-d tree as
  its Fortran does (scikit-misc does not expose it); every fit checks that it predicts
  the "limited by memory" failure exactly when loess raises it;
- **database size** on the quick shape (the default 7 planners x 20 runs x 1 s on
  dense250): the sweep's ``benchmark.db`` with its progress rows rebuilt from each run's
  events by ``_progress_rows`` at 50 rows and at the harness's minimum, both vacuumed; one
  sweep, so the ratio is not disturbed by machine load.

Usage: ``python benchmarks/bench_planner_arena.py [--trials 200] [--skip-size] [--out DIR]``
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
from collections import Counter
from pathlib import Path

INTERVAL = 0.05  # s, the config's default progress_interval
HORIZONS = (0.3, 1.0, 10.0)  # s
RUNS = (1, 2, 3, 5, 10, 30)
KINDS = ("first-solution", "optimising")
OLD_MINIMUM = 50  # rows: the rule before (too few for loess's k-d tree, see docs)
#: the recorded failure at 50 rows: (first solution, cost) of three 0.3 s runs
RECORDED = [(0.011370, 101.2), (0.007173, 99.7), (0.016174, 104.9)]
#: loess's k-d tree: cells hold up to floor(rows * SPAN * CELL) points (plotnine's span,
#: loess's default cell), and there is room for max(ROOM, rows) cells
SPAN, CELL, ROOM = 0.1, 0.2, 200
MEMORY = "k-d tree limited by memory"


def _kd_cells(x) -> tuple[int, int]:
    """Cells of loess's k-d tree over the times ``x``, and the tree's room.

    loess (Cleveland's dloess, ehg126/ehg124) splits a cell at its median point along x,
    moved to the nearest gap between distinct values (ties go with the upper half), until
    the cell holds at most floor(n * span * cell) points or cannot split; it fails when
    the cells reach the room less two. Rebuilt here only to measure the margin.
    """
    xs = sorted(x)
    n = len(xs)
    room, fc = max(ROOM, n), math.floor(n * SPAN * CELL)
    pad = 0.005 * max(xs[-1] - xs[0], 1e-10 * max(abs(xs[0]), abs(xs[-1])) + 1e-30)
    queue, p = [(0, n - 1, xs[0] - pad, xs[-1] + pad)], 0
    while p < len(queue):
        lo, hi, left, right = queue[p]
        p += 1
        if hi - lo + 1 <= fc or right <= left or room < len(queue) + 2:
            continue
        m, offset = (lo + hi + 2) // 2 - 1, 0  # Fortran's int((l+u)/2), 0-based
        while lo <= m + offset < hi:  # offsets 0, 1, -1, 2, -2, ...
            if xs[m + offset] != xs[m + offset + 1]:
                m += offset
                break
            offset = -offset + (offset <= 0)
        if xs[m] in (left, right):
            continue  # every point ties with an edge: a leaf
        queue += [(lo, m, left, xs[m]), (m + 1, hi, xs[m], right)]
    return len(queue), room


def _fits(cell: dict) -> tuple[Counter, float]:
    """Failed fits by message and the largest room share, for one cell of planners (run
    in a child: scikit-misc can segfault)."""
    res = subprocess.run(
        [sys.executable, __file__, "--fits-child", json.dumps(cell)],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        return Counter({f"child crashed ({res.returncode})": 2 * cell["trials"]}), math.nan
    got = json.loads(res.stdout.strip().splitlines()[-1])
    return Counter(got["failed"]), got["room"]


def _random_runs(rng, runs: int, kind: str, horizon: float):
    """One random planner: a RunRecord per run (events, end, effort samples)."""
    from uavbench.benchmark.instrument import RunRecord

    typical = math.exp(rng.uniform(math.log(1e-3), math.log(0.98)))  # first solution / limit
    early = rng.random() < 0.5  # every run solved within the first 8 % of the limit
    solved_share = rng.uniform(0.3, 1.0)
    records = []
    for j in range(runs):
        rate = rng.uniform(2e3, 2e4) * horizon  # checks per horizon
        if j > 0 and rng.random() > solved_share:  # unsolved: runs to the limit
            end, events = horizon, []
        else:
            share = rng.uniform(0.0, 0.08) if early else typical * rng.uniform(0.5, 1.5)
            t0 = horizon * min(0.999, share)
            cost = 100.0 + rng.uniform(0.0, 50.0)
            events = [(t0, cost)]
            if kind == "optimising":
                for t in sorted(rng.uniform(t0, horizon, rng.integers(0, 31))):
                    cost *= rng.uniform(0.95, 1.0)
                    events.append((float(t), cost))
            end = horizon if kind == "optimising" else t0
        samples = [i * INTERVAL for i in range(1, int(end / INTERVAL) + 1)] + [end]
        effort = [(t, int(rate * t / horizon)) for t in samples]
        records.append(RunRecord(events=events, solve_time=end, effort=effort))
    return records


def _early_runs(rng, runs: int, horizon: float):
    """Every run solved (first-solution planner), each within the first 8 % of the limit."""
    from uavbench.benchmark.instrument import RunRecord

    records = []
    for _ in range(runs):
        t0 = horizon * rng.uniform(0.0, 0.08)
        cost = 100.0 + rng.uniform(0.0, 50.0)
        records.append(RunRecord(events=[(t0, cost)], solve_time=t0, effort=[(t0, 900)]))
    return records


def _fit_all(records, horizon: float, failed: Counter) -> float:
    """Planner Arena's two fits (best cost, checks) over one planner's runs: count the
    errors by message in ``failed``; return the larger share of the k-d tree room used."""
    import numpy as np
    from skmisc.loess import loess

    from uavbench.benchmark import worker

    used = 0.0
    for attr in ("best cost REAL", "checks INTEGER"):
        xs, ys = [], []
        for rec in records:
            for row in worker._progress_rows(rec, INTERVAL, horizon):
                if row[attr]:
                    xs.append(float(row["time REAL"]))
                    ys.append(float(row[attr]))
        cells, room = _kd_cells(xs)
        used = max(used, (cells + 2) / room)
        x, y = np.asarray(xs), np.asarray(ys)
        error = ""
        try:
            fit = loess(x, y, span=SPAN)
            fit.fit()
            fit.predict(np.linspace(x.min(), x.max(), 80))
        except Exception as exc:  # the message is the measurement
            error = str(exc).removeprefix("b'").removesuffix("'").split(".")[0].split(";")[0]
            failed[error.strip()] += 1
        if (MEMORY in error) != (cells + 2 > room):
            failed["k-d tree rebuilt here disagrees with loess"] += 1
    return used


def _top_up_before(times: set[float], first: float, horizon: float) -> None:
    """The rule before: a run short of rows after its first solution got a whole even
    grid of its own (``MIN_SOLVED_TIMES`` steps) from the first solution on."""
    from uavbench.benchmark import worker

    n = worker.MIN_SOLVED_TIMES
    if sum(t >= first for t in times) < n:
        times.update(round(first + (horizon - first) * i / n, 9) for i in range(1, n + 1))


def _fits_child(cell_json: str) -> None:
    import warnings

    import numpy as np

    from uavbench.benchmark import worker
    from uavbench.benchmark.instrument import RunRecord

    warnings.filterwarnings("ignore")  # loess's own "pseudoinverse used" warnings
    cell = json.loads(cell_json)
    worker.MIN_GRID_STEPS = worker.MIN_SOLVED_TIMES = int(cell["minimum"])
    if cell["rule"] == "before":
        worker._top_up = _top_up_before
    failed: Counter = Counter()
    rng = np.random.default_rng(int(cell.get("seed", 0)))
    if cell["shape"] == "recorded":
        records = [RunRecord(events=[e], solve_time=e[0]) for e in RECORDED]
        used = _fit_all(records, 0.3, failed)
    elif cell["shape"] == "early":
        horizons = rng.choice(HORIZONS[:2], int(cell["trials"]))
        used = max(
            _fit_all(_early_runs(rng, cell["runs"], h), h, failed) for h in map(float, horizons)
        )
    else:
        horizons = rng.choice(HORIZONS, int(cell["trials"]))
        used = max(
            _fit_all(_random_runs(rng, cell["runs"], cell["shape"], h), h, failed) for h in horizons
        )
    print(json.dumps({"failed": dict(failed), "room": used}))


def _record(rows, stop: float):
    """A run's RunRecord rebuilt from its progress rows: improvements, end, effort."""
    from uavbench.benchmark.instrument import RunRecord

    events, best = [], math.inf
    for t, cost, _ in rows:
        if cost is not None and cost < best:
            best = cost
            events.append((t, cost))
    return RunRecord(events=events, solve_time=stop, effort=[(t, n) for t, _, n in rows])


def _rebuild(db: Path, minimum: int) -> int:
    """Replace the progress rows with ``_progress_rows`` at ``minimum``; vacuum; rows."""
    from uavbench.benchmark import worker

    saved = worker.MIN_GRID_STEPS, worker.MIN_SOLVED_TIMES
    worker.MIN_GRID_STEPS = worker.MIN_SOLVED_TIMES = minimum
    try:
        with sqlite3.connect(db) as conn:
            (limit,) = conn.execute("SELECT timelimit FROM experiments").fetchone()
            new = []
            for rid, stop in conn.execute("SELECT id, time FROM runs").fetchall():
                got = conn.execute(
                    "SELECT time, best_cost, checks FROM progress WHERE runid = ? ORDER BY time",
                    (rid,),
                ).fetchall()
                for row in worker._progress_rows(_record(got, stop), INTERVAL, limit):
                    cost = row["best cost REAL"]
                    t, n = float(row["time REAL"]), int(row["checks INTEGER"])
                    new.append((rid, t, float(cost) if cost else None, n))
            conn.execute("DELETE FROM progress")
            conn.executemany("INSERT INTO progress VALUES (?, ?, ?, ?)", new)
        with sqlite3.connect(db) as conn:
            conn.execute("VACUUM")
        return len(new)
    finally:
        worker.MIN_GRID_STEPS, worker.MIN_SOLVED_TIMES = saved


def _size(out: Path) -> None:
    from uavbench.benchmark import worker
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
    now = worker.MIN_SOLVED_TIMES
    dbs = {m: out / f"rows{m}.db" for m in (OLD_MINIMUM, now)}
    counts = {}
    for m, db in dbs.items():
        shutil.copy(res.db, db)
        counts[m] = _rebuild(db, m)
    old, new = (dbs[m].stat().st_size for m in (OLD_MINIMUM, now))
    print(f"\nquick shape: {len(DEFAULT_PLANNERS)} planners x 20 runs x 1 s on dense250")
    print(
        f"  progress rows: {counts[OLD_MINIMUM]} (minimum {OLD_MINIMUM}) -> {counts[now]} ({now})"
    )
    print(f"  benchmark.db:  {old / 1024:.0f} KiB -> {new / 1024:.0f} KiB (x{new / old:.2f})")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="random planners per cell")
    ap.add_argument("--skip-size", action="store_true", help="skip the quick sweep")
    ap.add_argument("--out", type=Path, help="keep the sweep here (default: a temp dir)")
    ap.add_argument("--fits-child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.fits_child:
        _fits_child(args.fits_child)
        return 0

    from uavbench.benchmark.worker import MIN_SOLVED_TIMES

    rules = (
        ("before", OLD_MINIMUM, f"before: {OLD_MINIMUM}, own grid"),
        ("top-up", OLD_MINIMUM, f"{OLD_MINIMUM}, topped up"),
        ("top-up", MIN_SOLVED_TIMES, f"now: {MIN_SOLVED_TIMES}, topped up"),
    )
    n_fits = 2 * args.trials
    print("Planner Arena's progress fits (loess, span 0.1): failed / fits, most k-d tree room used")
    print(f"{'planners':>34} | " + " | ".join(f"{r[2]:>22}" for r in rules))
    cells = [(kind, runs, kind) for kind in KINDS for runs in RUNS]
    cells += [("early", runs, "first-solution, all early") for runs in (2, 3, 4)]
    totals: list[Counter] = [Counter() for _ in rules]
    for shape, runs, label in [*cells, ("recorded", 3, "recorded")]:
        trials = 1 if shape == "recorded" else args.trials
        row = []
        for (rule, minimum, _), total in zip(rules, totals, strict=True):
            cell = {"rule": rule, "minimum": minimum, "shape": shape, "runs": runs}
            got, used = _fits({**cell, "trials": trials, "seed": 1000 * runs + len(shape)})
            total.update(got)
            row.append(f"{sum(got.values())}/{2 * trials}, {used:.0%}")
        print(f"{label + f', {runs} runs':>34} | " + " | ".join(f"{c:>22}" for c in row))
    print(f"({n_fits} fits per cell of random planners: their best cost and checks)")
    for (_, _, label), total in zip(rules, totals, strict=True):
        print(f"  {label}: {dict(total) or 'none failed'}")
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
