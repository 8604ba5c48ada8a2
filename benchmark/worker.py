"""One run block (one world x one planner x N runs) in its own process.

``python -m uavbench.benchmark.worker SPEC.json`` builds the OMPL problem, runs OMPL's
``ompl.tools.Benchmark`` with the planner wrapped in
:class:`~uavbench.benchmark.instrument.InstrumentedPlanner`, injects our metrics and
progress rows into the recorded experiment data (post-run callbacks only see copies;
docs/harness.md), and saves the OMPL log atomically, with a side file ``<log>.json``
holding the spec hash (for resume), per-run errors and every run's final path (exact
solutions only). A fresh process per block means OMPL's RNG can be seeded per block (it
takes one seed per process) and a segfault loses only this block.

The spec is the plain dict of :func:`uavbench.benchmark.blocks.block_spec`, plus ``log``
(where to write) and ``parent_pid``: the process exits by itself if that parent dies (a
Dask worker killed under it), instead of running on as an orphan. Progress is reported to
the parent on stdout: ``@@ready`` before the first run, ``@@run <j>`` after each run.
"""

from __future__ import annotations

import gc
import json
import math
import os
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from .collision import ExactChecker
from .config import split_variant
from .instrument import FailedPlanner, InstrumentedPlanner, RunRecord
from .world import world_from_dict

__all__ = ["MIN_GRID_STEPS", "PROGRESS_PREFIX", "READY_LINE", "run_shard"]

PROGRESS_PREFIX = "@@run "
#: printed once the problem is built, just before the first run (ends the start-up allowance)
READY_LINE = "@@ready"
#: progress times are written rounded to 1e-9 s; an event counts at its own (rounded) row
_TIME_EPS = 1e-9
#: slack (in grid steps) when counting steps: 0.3 / 0.05 is 5.999999999999999 in floating point
_GRID_EPS = 1e-9
#: Fewest steps of the progress grid every run shares, and fewest row times from a run's
#: first solution to the horizon (a run solved too late for the shared grid to give it
#: that many is topped up with evenly spaced times of its own, :func:`_top_up`). Planner Arena
#: smooths progress with loess (span 0.1, degree 2) over each planner's rows, and that fit
#: has three ways to fail on few rows: fewer than about 40 distinct times ("near
#: singularities", "svddc failed in l2fit"), fewer than about 50 rows after a lone run's
#: solution ("Chernobyl! trL>n"), and a k-d tree that needs more cells than its fixed room
#: of max(200, rows) ("k-d tree limited by memory. ncmax= 200": 150 to 199 rows with about
#: 100 distinct times, e.g. three runs on a 50-step grid, one of them with steps of its
#: own). With at least 200 rows from every run that has a cost, a fit always has 200 rows
#: or more, so the tree's room grows with the rows, and cells of floor(0.02 rows) >= 4
#: points keep it far below that room. Measured by ``benchmarks/bench_planner_arena.py``
#: (docs/planner-arena.md). 200 is also what OMPL's own 50 ms polling writes for a 10 s run.
MIN_GRID_STEPS = 200
MIN_SOLVED_TIMES = 200
#: finer even splits :func:`_top_up` tries when one falls partly on the grid
_TOP_UP_TRIES = 50
#: Most steps of the shared grid: a long time limit widens the grid instead of growing the
#: database (improvement rows are always kept).
MAX_GRID_STEPS = 2000

#: registry/stat keys mapped onto the harness's own columns (not repeated as extra columns)
_HANDLED_STATS = {
    "state_checks",
    "segment_checks",
    "first_solution_time",
    "first_solution_length",
    "graph_states",
    "graph_motions",
}


def _fmt(value: Any) -> str:
    """A log value: floats with repr (numpy scalars are converted), bools as 0/1."""
    if value is None:
        return ""
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value).replace(";", ",").replace("\n", " ")


def _column(key: str, value: Any) -> str:
    """An OMPL log property name ("name TYPE") for one of a planner's own statistics."""
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    typ = "BOOLEAN" if isinstance(value, bool) else "INTEGER" if isinstance(value, int) else "REAL"
    name = "".join(ch if ch.isalnum() else " " for ch in key).strip().lower()
    return f"{' '.join(name.split())} {typ}"


def _top_up(times: set[float], first: float, horizon: float) -> None:
    """Add evenly spaced times between ``first`` and ``horizon`` until at least
    :data:`MIN_SOLVED_TIMES` row times lie from ``first`` on (a run solved late has few
    shared grid rows after its solution).

    The fewest interior times that reach the count: an even split can fall on grid times
    (a first solution at half the horizon puts 99 of them exactly on a 200-step grid), so a
    split that leaves the run short is replaced by the next finer one. Times are rounded to
    1e-9 s; a span too short to hold that many distinct times keeps what the last split
    gives.
    """
    have = sum(t >= first for t in times)
    if have >= MIN_SOLVED_TIMES:
        return
    span, new = horizon - first, set()
    for steps in range(MIN_SOLVED_TIMES - have, MIN_SOLVED_TIMES - have + _TOP_UP_TRIES):
        new = {round(first + span * i / (steps + 1), 9) for i in range(1, steps + 1)} - times
        if have + len(new) >= MIN_SOLVED_TIMES:
            break
    times.update(new)


def _progress_rows(rec: RunRecord, interval: float, horizon: float) -> list[dict[str, str]]:
    """Best cost and cumulative checks on an even grid from 0 to ``horizon``, plus every
    improvement and the run's end.

    Parameters
    ----------
    rec : RunRecord
        The run's solution events (the wrapper's, and a Python planner's own progress if
        it reports one).
    interval : float
        Largest grid step, s; the grid has ``ceil(horizon / interval)`` even steps, at
        least :data:`MIN_GRID_STEPS` and at most :data:`MAX_GRID_STEPS`. A run solved too
        late for :data:`MIN_SOLVED_TIMES` grid rows to follow its first solution gets
        evenly spaced times of its own after it, up to that many (:func:`_top_up`).
    horizon : float
        Where the grid ends, s (the last row). Pass the run's time limit: a planner that
        stops early (first-solution planners stop within milliseconds) keeps its best cost
        to the horizon, so every run of an experiment covers the same grid and Planner
        Arena's loess smoothing has data across the whole time axis.

    Returns
    -------
    list of dict
        Rows ``{"best cost REAL", "checks INTEGER", "time REAL"}`` in time order; best cost
        is empty before the first exact solution. ``checks`` is the run's state + segment
        checks at the first moment at or after the row's time that the wrapper sampled them
        (at each improvement it saw, about every ``interval``, and at the end): exact at the
        wrapper's own improvement rows, otherwise an upper bound, so "cost c by N checks"
        never flatters a planner.
    """
    events = sorted(
        (float(t), float(c)) for t, c in [*rec.events, *rec.planner_progress] if math.isfinite(t)
    )
    stamped = zip(rec.events, rec.event_checks, strict=False)
    samples = sorted(
        [(0.0, 0), *((float(t), int(n)) for t, n in rec.effort)]
        + [(float(t), int(n)) for (t, _), n in stamped]
    )
    final = samples[-1][1] if samples else rec.checks
    horizon = horizon if math.isfinite(horizon) and horizon > 0 else 0.0
    steps = max(math.ceil(horizon / interval - _GRID_EPS), MIN_GRID_STEPS) if horizon else 0
    steps = min(steps, MAX_GRID_STEPS)
    times = {round(horizon * i / steps, 9) for i in range(steps + 1)} if steps else {0.0}
    times.update(round(t, 9) for t, _ in events)
    if math.isfinite(rec.solve_time):  # the run's end: its final effort
        times.add(round(rec.solve_time, 9))
    first = next((t for t, c in events if math.isfinite(c)), math.inf)
    if first < horizon:
        _top_up(times, round(first, 9), horizon)
    rows = []
    best = math.inf
    k = m = 0
    for t in sorted(times):
        while k < len(events) and events[k][0] <= t + _TIME_EPS:
            best = min(best, events[k][1])
            k += 1
        while m < len(samples) and samples[m][0] < t - _TIME_EPS:
            m += 1
        checks = samples[m][1] if m < len(samples) else final
        cost = _fmt(best) if math.isfinite(best) else ""
        rows.append({"best cost REAL": cost, "checks INTEGER": str(checks), "time REAL": _fmt(t)})
    return rows


def _allocate(spec: dict[str, Any], si):
    """The block's registry entry and planner, parameters applied, named by its label.

    A planner that cannot be constructed is replaced by a :class:`FailedPlanner`, so every
    run is recorded as a crash with the reason and the sweep goes on.
    """
    from ..planners import registry

    base, vparams = split_variant(spec["planner"])
    entry = registry.resolve(base)
    params = {**vparams, **(spec.get("params") or {})}
    try:
        inner = entry.allocate(si)
        if params:
            registry.apply_params(inner, params)
    except Exception as exc:  # every run of this planner is then a recorded crash
        inner = FailedPlanner(si, base, f"allocate: {type(exc).__name__}: {exc}")
    if spec["planner"] != base:
        inner.setName(spec["planner"])  # the variant's label is its name in the log
    return entry, inner


def _post_run_columns(wrapped, verifier, problem, simplify: bool) -> dict[str, Any]:
    """Columns measured right after a run: graph size and the exact path checks."""
    rec = wrapped.record
    pts = rec.points
    row: dict[str, Any] = {}
    states, motions = wrapped.graph_size()
    row["graph states INTEGER"] = states
    row["graph motions INTEGER"] = motions
    row["exact clearance REAL"] = verifier.path_clearance(pts) if pts else None
    row["exactly valid BOOLEAN"] = verifier.path_valid(pts) if pts else False
    if simplify and pts and problem.ss.haveSolutionPath():
        # OMPL simplified the solution in place before this event and wrote its
        # "simplified ..." columns; ours follow its naming (Planner Arena pairs them)
        dim = problem.world.dim
        simple = [tuple(s[i] for i in range(dim)) for s in problem.ss.getSolutionPath().getStates()]
        row["simplified exact clearance REAL"] = verifier.path_clearance(simple)
        row["simplified exactly valid BOOLEAN"] = verifier.path_valid(simple)
    return row


def _run_columns(rec: RunRecord, ompl_columns: set[str]) -> dict[str, Any]:
    """The harness's per-run columns and a Python planner's own statistics."""
    stats = rec.planner_stats
    row: dict[str, Any] = {
        "state checks INTEGER": rec.state_checks,
        "segment checks INTEGER": rec.segment_checks,
        # comparable across planners: OMPL's RRT* family checks samples through the motion
        # validator only (state checks stay near 1), our planners call both
        "checks INTEGER": rec.state_checks + rec.segment_checks,
    }
    exact = rec.exact
    row["first solution time REAL"] = (
        stats.get("first_solution_time", rec.first_solution_time) if exact else None
    )
    row["first solution length REAL"] = (
        stats.get("first_solution_length", rec.first_solution_length) if exact else None
    )
    row["first solution checks INTEGER"] = (
        rec.event_checks[0] if exact and rec.event_checks else None
    )
    for key, value in sorted(stats.items()):
        if key in _HANDLED_STATS or isinstance(value, str):
            continue
        col = _column(key, value)
        if col in ompl_columns:  # never overwrite what OMPL measured itself
            col = "planner " + col
        row[col] = value
    row["crashed BOOLEAN"] = rec.error is not None
    row["stopped by VARCHAR(16)"] = rec.stopped_by or "crash"
    row["error VARCHAR(256)"] = (rec.error or "")[:256]
    return row


def run_shard(spec: dict[str, Any]) -> None:
    """Run the block described by ``spec`` (see ``blocks.block_spec``) and save its log."""
    from ompl import tools as ot

    from .ompl_setup import build_problem, quiet_ompl

    quiet_ompl("error")
    if spec.get("ompl_seed"):
        from ompl import util as ou

        ou.RNG.setSeed(int(spec["ompl_seed"]))
    world = world_from_dict(spec["world"], name=spec["experiment"])
    problem = build_problem(world, checker=spec["checker"], goal_tolerance=spec["goal_tolerance"])
    verifier = ExactChecker(world)  # independent counts: never pollutes the planner's effort
    entry, inner = _allocate(spec, problem.si)
    wrapped = InstrumentedPlanner(
        problem.si,
        inner,
        problem.checker,
        world.dim,
        budget_checks=spec.get("budget_checks"),
        effort_sample_s=spec["progress_interval"],
    )
    records: list[RunRecord] = []
    extra: list[dict[str, Any]] = []

    bench = ot.Benchmark(problem.ss, spec["experiment"])
    for name, typ, value in spec["experiment_parameters"]:
        bench.addExperimentParameter(name, typ, str(value))
    bench.addPlanner(wrapped)

    def post_run(_planner, _run) -> None:
        # exceptions must not cross into C++ (they would abort the whole benchmark)
        try:
            wrapped.collect()
            rec = wrapped.record
            row = _post_run_columns(wrapped, verifier, problem, bool(spec["simplify"]))
            records.append(rec)
            extra.append(row)
        except Exception as exc:  # pragma: no cover - defensive
            records.append(RunRecord(error=f"harness post-run failed: {exc!r}"))
            extra.append({})
        print(f"{PROGRESS_PREFIX}{len(records)}", flush=True)

    bench.setPostRunEvent(post_run)
    print(READY_LINE, flush=True)
    req = ot.Request(
        float(spec["time"]),
        float(spec["memory_mb"]),
        int(spec["runs"]),
        0.05,
        False,  # displayProgress: our own progress bar
        False,  # saveConsoleOutput: no .console files
        bool(spec["simplify"]),
    )
    bench.benchmark(req)
    bench.setPostRunEvent(lambda p, r: None)

    data = bench.getRecordedExperimentData()
    pe = data.planners[0]
    runs = pe.runs
    for j, run in enumerate(runs):
        rec = records[j] if j < len(records) else RunRecord(error="no record")
        row = extra[j] if j < len(extra) else {}
        row.update(_run_columns(rec, set(run.to_dict())))
        for key, value in row.items():
            run[key] = _fmt(value)
    pe.common["language"] = entry.language_text
    for key, value in sorted(wrapped.settings().items()):
        pe.common[key] = _fmt(value)
    pe.progressPropertyNames = ["best cost REAL", "checks INTEGER", "time REAL"]
    # every run's progress spans the same grid, to the time limit (not to where it stopped)
    horizon = float(spec["time"])
    pe.runsProgressData = [
        _progress_rows(records[j], spec["progress_interval"], horizon) if j < len(records) else []
        for j in range(len(runs))
    ]
    errors = [{"run": j, "error": r.error} for j, r in enumerate(records) if r.error is not None]
    out = Path(spec["log"])
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    if not bench.saveResultsToFile(str(tmp)):
        raise RuntimeError(f"OMPL could not write {tmp}")
    side = out.with_suffix(".json")
    side_tmp = side.with_name(side.name + ".tmp")
    paths = [[list(map(float, p)) for p in r.points] if r.exact else None for r in records]
    side_tmp.write_text(
        json.dumps(
            {"spec_hash": spec["spec_hash"], "errors": errors, "runs": len(runs), "paths": paths}
        )
        + "\n"
    )
    os.replace(side_tmp, side)
    os.replace(tmp, out)  # the log last: its presence marks the shard complete
    problem.close()


#: how often the orphan watchdog looks at the parent, s
_WATCH_S = 0.5


def _watch_parent(pid: int) -> None:
    """Exit at once when the parent process is gone (we were re-parented)."""

    def watch() -> None:
        while os.getppid() == pid:
            time.sleep(_WATCH_S)
        os._exit(3)

    threading.Thread(target=watch, daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    # user planners (module.path:ClassName) import from the working directory, as in the
    # CLI; appended, so it never shadows the installed package
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    spec = json.loads(Path(argv[0]).read_text())
    if spec.get("parent_pid"):
        _watch_parent(int(spec["parent_pid"]))
    # Ctrl-C reaches the whole terminal group; the parent decides, this process just ends
    signal.signal(signal.SIGINT, lambda *_: os._exit(130))
    run_shard(spec)
    gc.collect()  # OMPL objects die before interpreter exit: no nanobind leak warnings
    return 0


if __name__ == "__main__":
    sys.exit(main())
