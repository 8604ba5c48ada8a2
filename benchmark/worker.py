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
from .instrument import InstrumentedPlanner, RunRecord
from .world import world_from_dict

__all__ = ["PROGRESS_PREFIX", "READY_LINE", "run_shard"]

PROGRESS_PREFIX = "@@run "
#: printed once the problem is built, just before the first run (ends the start-up allowance)
READY_LINE = "@@ready"
#: progress times are written rounded to 1e-9 s; an event counts at its own (rounded) row
_TIME_EPS = 1e-9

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


def _progress_rows(rec: RunRecord, interval: float, horizon: float) -> list[dict[str, str]]:
    """Best cost over time: every improvement (exact times) plus a regular grid."""
    events = rec.planner_progress or rec.events
    events = sorted((float(t), float(c)) for t, c in events if math.isfinite(t))
    times = {round(i * interval, 9) for i in range(int(horizon / interval) + 1)}
    times.update(round(t, 9) for t, _ in events)
    rows = []
    best = math.inf
    k = 0
    for t in sorted(times):
        while k < len(events) and events[k][0] <= t + _TIME_EPS:
            best = min(best, events[k][1])
            k += 1
        cost = _fmt(best) if math.isfinite(best) else ""
        rows.append({"best cost REAL": cost, "time REAL": repr(t)})
    return rows


def run_shard(spec: dict[str, Any]) -> None:
    """Run the block described by ``spec`` (see ``blocks.block_spec``) and save its log."""
    from ompl import tools as ot

    from ..planners import registry
    from .ompl_setup import build_problem, quiet_ompl

    quiet_ompl("error")
    if spec.get("ompl_seed"):
        from ompl import util as ou

        ou.RNG.setSeed(int(spec["ompl_seed"]))
    world = world_from_dict(spec["world"], name=spec["experiment"])
    problem = build_problem(world, checker=spec["checker"], goal_tolerance=spec["goal_tolerance"])
    verifier = ExactChecker(world)  # independent counts: never pollutes the planner's effort
    base, vparams = split_variant(spec["planner"])
    entry = registry.resolve(base)
    inner = entry.allocate(problem.si)
    params = {**vparams, **(spec.get("params") or {})}
    if params:
        registry.apply_params(inner, params)
    if spec["planner"] != base:
        inner.setName(spec["planner"])  # the variant's label is its name in the log
    wrapped = InstrumentedPlanner(problem.si, inner, problem.checker, world.dim)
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
            pts = rec.points
            row: dict[str, Any] = {}
            states, motions = wrapped.graph_size()
            row["graph states INTEGER"] = states
            row["graph motions INTEGER"] = motions
            if pts:
                row["exact clearance REAL"] = verifier.path_clearance(pts)
                row["exactly valid BOOLEAN"] = verifier.path_valid(pts)
            else:
                row["exact clearance REAL"] = None
                row["exactly valid BOOLEAN"] = False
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
        stats = rec.planner_stats
        row["state checks INTEGER"] = rec.state_checks
        row["segment checks INTEGER"] = rec.segment_checks
        fst = stats.get("first_solution_time", rec.first_solution_time)
        fsl = stats.get("first_solution_length", rec.first_solution_length)
        if not rec.exact:
            fst = fsl = None
        row["first solution time REAL"] = fst
        row["first solution length REAL"] = fsl
        ompl_columns = set(run.to_dict())
        for key, value in sorted(stats.items()):
            if key in _HANDLED_STATS or isinstance(value, str):
                continue
            col = _column(key, value)
            if col in ompl_columns:  # never overwrite what OMPL measured itself
                col = "planner " + col
            row[col] = value
        row["crashed BOOLEAN"] = rec.error is not None
        for key, value in row.items():
            run[key] = _fmt(value)
    pe.common["language"] = entry.language
    for key, value in sorted(wrapped.settings().items()):
        pe.common[key] = _fmt(value)
    pe.progressPropertyNames = ["best cost REAL", "time REAL"]
    pe.runsProgressData = [
        _progress_rows(records[j], spec["progress_interval"], max(records[j].solve_time, 0.0))
        if j < len(records)
        else []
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
