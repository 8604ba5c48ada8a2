"""Run planners under a collision-check budget in a fresh process; print what they did.

Used by ``test_determinism.py``: the same command run twice (under CPU load, or with
numpy's CPU-specific kernels disabled) must print the same JSON. Usage::

    python budget_probe.py WORLD[,WORLD...] SEED SPEC [SPEC ...]

``SPEC`` is ``name[:budget]`` with ``name`` a registry name, optionally followed by
``[k=v,...]`` parameters (``BDIPRRTstar+greedy[anytime=true]:4000``). The run ends when the
problem's checker has counted ``budget`` state + segment checks (checked once per
planner iteration through the termination condition), or at the planner's own return;
a generous time cap only guards against a hang (it must never bind).

Printed per spec: status, the path (repr of every float), the planner's ``stats()``
without its wall-time keys, the costs of its progress rows, the checker's counts, and
whether the budget ended the run.
"""

from __future__ import annotations

import json
import sys
import time

#: Safety cap (s): far beyond any budget used by the tests.
TIME_CAP_S = 120.0


def _parse(spec: str) -> tuple[str, dict[str, str], int | None]:
    head, sep, tail = spec.rpartition(":")
    name, budget = (head, int(tail)) if sep and tail.isdigit() else (spec, None)
    params: dict[str, str] = {}
    if name.endswith("]") and "[" in name:
        name, _, inner = name[:-1].partition("[")
        params = dict(kv.split("=", 1) for kv in inner.split(",") if kv)
    return name, params, budget


def main(argv: list[str]) -> dict:
    world_names, seed, specs = argv[0].split(","), int(argv[1]), argv[2:]
    from ompl import util as ou

    ou.RNG.setSeed(seed)  # first thing: OMPL takes one seed per process (C++ inners)
    from ompl import base as ob

    from uavbench.benchmark.ompl_setup import build_problem, path_points, quiet_ompl
    from uavbench.benchmark.world import default_world
    from uavbench.planners import TIME_STAT_KEYS, HasProgress, HasStats, allocate

    quiet_ompl("none")
    out: dict = {}
    for world_name in world_names:
        problem = build_problem(default_world(world_name))
        chk = problem.checker
        for spec in specs:
            name, params, budget = _parse(spec)
            planner = allocate(name, problem.si, {"seed": seed, **params})
            ss = problem.ss
            ss.clear()
            ss.setPlanner(planner)
            ss.setup()
            chk.reset_counters()
            limit = budget if budget is not None else 1 << 62
            deadline = time.monotonic() + TIME_CAP_S

            def stop(chk=chk, limit=limit, deadline=deadline) -> bool:
                return chk.state_checks + chk.segment_checks >= limit or time.monotonic() > deadline

            status = planner.solve(ob.PlannerTerminationCondition(stop))
            pdef = ss.getProblemDefinition()
            points = []
            if pdef.hasSolution():
                points = path_points(pdef.getSolutionPath(), problem.world.dim)
            stats = dict(planner.stats()) if isinstance(planner, HasStats) else {}
            progress = planner.progress() if isinstance(planner, HasProgress) else []
            checks = chk.state_checks + chk.segment_checks
            out[f"{spec}@{world_name}"] = {
                "status": str(status),
                "exact": bool(pdef.hasExactSolution()),
                "path": [[repr(v) for v in p] for p in points],
                "stats": {k: repr(v) for k, v in sorted(stats.items()) if k not in TIME_STAT_KEYS},
                "progress_costs": [repr(c) for _, c in progress],
                "checks": checks,
                "budget_bound": budget is not None and checks >= budget,
                "time_cap_hit": time.monotonic() > deadline,
            }
            ss.clear()
            del planner
        problem.close()
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1:])))
