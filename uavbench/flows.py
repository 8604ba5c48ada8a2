"""The library flow API: the steps of the main job as plain functions.

Each function takes data (a world, a path, a trajectory, a configuration) and returns a
result object; none of them parses command-line arguments or prints. The ``uavbench``
commands and the end-to-end pipeline (:mod:`uavbench.pipeline`) both call these, so every
default is defined once, here or in the room that owns the parameter:

- :func:`plan`: one planning run, exactly re-verified (:mod:`uavbench.planning`);
- :func:`bench`: a benchmark sweep through OMPL's Benchmark
  (:mod:`uavbench.benchmark.runner`).

Example::

    from uavbench import flows
    from uavbench.benchmark.world import default_world

    world = default_world("dense250")
    result = flows.plan(world, "BDIPRRTstar+greedy", time_s=1.0, planner_seed=3)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from .planning import PlanResult, plan_once, seed_ompl

if TYPE_CHECKING:
    from .benchmark.config import BenchConfig
    from .benchmark.runner import SweepResult

__all__ = ["PlanResult", "bench", "plan", "seed_ompl"]

#: One planning run (see :func:`uavbench.planning.plan_once` for every parameter).
plan = plan_once


def bench(
    cfg: BenchConfig,
    *,
    argv: Sequence[str] | None = None,
    show_progress: bool = True,
    worlds=None,
) -> SweepResult:
    """Validate and run (or resume) the sweep ``cfg`` into ``cfg.out``.

    Raises ``ValueError`` (a :class:`~uavbench.benchmark.config.ConfigError`) naming the
    bad key before anything is written. ``worlds`` (from
    :func:`~uavbench.benchmark.runner.validate_sweep`) skips validating twice.
    """
    from .benchmark.runner import run_sweep, validate_sweep

    if worlds is None:
        worlds = validate_sweep(cfg)
    return run_sweep(cfg, worlds=worlds, argv=list(argv or []), show_progress=show_progress)
