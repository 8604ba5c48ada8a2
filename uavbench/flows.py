"""The library flow API: the steps of the main job as plain functions.

Each function takes data (a world, a path, a trajectory, a configuration) and returns a
result object; none of them parses command-line arguments or prints. The ``uavbench``
commands and the end-to-end pipeline (:mod:`uavbench.pipeline`) both call these, so every
default is defined once, here or in the room that owns the parameter:

- :func:`plan`: one planning run, exactly re-verified (:mod:`uavbench.planning`);
- :func:`bench`: a benchmark sweep through OMPL's Benchmark
  (:mod:`uavbench.benchmark.runner`);
- :func:`make_trajectory` (and :func:`save_trajectory`): a planned path to a validated
  trajectory, with the world handed to the trajectory room as plain obstacle data and
  the exact checker's clearance (:func:`trajectory_environment`);
- :func:`track` (and :func:`save_tracking`): a trajectory flown by a controller, with or
  without the paper's disturbance.

Example::

    from uavbench import flows
    from uavbench.benchmark.world import default_world

    world = default_world("dense250")
    result = flows.plan(world, "BDIPRRTstar+greedy", time_s=1.0, planner_seed=3)
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .core.atomic import atomic_path
from .planning import PlanResult, plan_once, seed_ompl

if TYPE_CHECKING:
    from .benchmark.config import BenchConfig
    from .benchmark.runner import SweepResult
    from .benchmark.world import CylinderWorld

__all__ = [
    "PlanResult",
    "TrackParams",
    "TrajectoryParams",
    "bench",
    "check_flight",
    "check_waypoints",
    "make_trajectory",
    "plan",
    "save_tracking",
    "save_trajectory",
    "seed_ompl",
    "track",
    "trajectory_environment",
]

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


# ---------------------------------------------------------------------------- trajectory


@dataclass(frozen=True)
class TrajectoryParams:
    """How a path becomes a trajectory: the paper's parameters (§3.2, §4) by default.

    The defaults of ``uavbench trajectory`` and of the main job's trajectory stage.
    """

    lambda_snap: float = 1.0  # weight of the integral of snap squared
    lambda_jerk: float = 1.0  # weight of the integral of jerk squared
    speed_mps: float = 2.0  # average (average), cruise (trapezoid), per-axis limit (toppra)
    accel_mps2: float = 1.0  # trapezoid acceleration, per-axis limit (toppra)
    timing: str = "average"  # average | trapezoid | toppra
    solver: str | None = None  # None: kkt, or clarabel with the corridor
    constraints: str = "none"  # none | corridor
    order: int = 7  # polynomial order
    boundary_order: int | str = "auto"  # derivatives 1..B zero at both ends
    max_resolve: int = 10  # bound on collision re-solve rounds
    sample_dt_s: float = 0.01  # CSV sample step, s

    def config(self):
        """The trajectory room's :class:`~uavbench.trajectory.generate.TrajectoryConfig`."""
        from .trajectory.generate import TrajectoryConfig
        from .trajectory.qp import QPParams
        from .trajectory.timing import TimingParams

        if self.max_resolve < 0:
            raise ValueError("max_resolve: must be >= 0")
        solver = self.solver or ("clarabel" if self.constraints == "corridor" else "kkt")
        return TrajectoryConfig(
            qp=QPParams(
                order=self.order,
                lambda_snap=self.lambda_snap,
                lambda_jerk=self.lambda_jerk,
                boundary_order=None if self.boundary_order == "auto" else self.boundary_order,
            ),
            timing=TimingParams(speed_mps=self.speed_mps, accel_mps2=self.accel_mps2),
            timing_mode=self.timing,
            solver=solver,
            constraints=self.constraints,
            max_resolve_rounds=self.max_resolve,
        )


def trajectory_environment(world: CylinderWorld):
    """The world as the trajectory room sees it: cylinders, radii, the exact clearance."""
    from .benchmark.collision import ExactChecker
    from .trajectory.obstacles import CylinderSet, Environment

    if world.dim == 3:
        rows = [[c.x, c.y, c.radius, c.z_min, c.z_max] for c in world.cylinders]
    else:
        rows = [[c.x, c.y, c.radius] for c in world.cylinders]
    checker = ExactChecker(world)
    if world.dim == 3:
        clearance = checker.clearance
    else:  # the room embeds 2-D paths at z = 0; the checker wants 2-vectors

        def clearance(p):
            return checker.clearance((p[0], p[1]))

    return Environment(CylinderSet(rows), world.uav_radius, world.inflation, clearance=clearance)


def check_waypoints(waypoints, world: CylinderWorld, params: TrajectoryParams):
    """Validate a path for :func:`make_trajectory` before any work (``ValueError``)."""
    import numpy as np

    from .trajectory.generate import check_path
    from .trajectory.interpolation import clean_waypoints

    raw = np.asarray(waypoints, dtype=float)
    if raw.ndim != 2 or raw.shape[1] != world.dim:
        raise ValueError(f"path: waypoints must be {world.dim}-D points like the world")
    clean_waypoints(raw)  # at least two distinct, finite points
    lo = np.array(world.low, dtype=float)
    hi = np.array(world.high, dtype=float)
    if np.any(raw < lo - 1e-9) or np.any(raw > hi + 1e-9):
        raise ValueError("path: waypoints outside the world's bounds")
    config = params.config()
    check_path(raw, config)
    return raw, config


def make_trajectory(waypoints, world: CylinderWorld, params: TrajectoryParams | None = None):
    """The hybrid jerk/snap trajectory of ``waypoints`` in ``world``, validated.

    Returns the trajectory room's result (``.trajectory``, ``.status``, ``.report``,
    ``.error``); an infeasible or colliding trajectory is a result, not an exception.
    Bad input (a path that does not fit the world) raises ``ValueError``.
    """
    from .trajectory.generate import generate_trajectory

    params = params or TrajectoryParams()
    raw, config = check_waypoints(waypoints, world, params)
    return generate_trajectory(raw, trajectory_environment(world), config)


def save_trajectory(
    result,
    world: CylinderWorld,
    waypoints,
    out: str | os.PathLike,
    *,
    params: TrajectoryParams | None = None,
    samples: str | os.PathLike | None = None,
    plot: str | os.PathLike | None = None,
    path_file: str | None = None,
    planner: str | None = None,
) -> list[Path]:
    """Write ``traj.json`` (and the CSV samples and figures); returns what was written.

    ``path_file`` is recorded as given (pass it relative to the output's folder to keep
    the folder relocatable).
    """
    import numpy as np

    from .commands._common import write_json
    from .trajectory.files import result_to_dict, sample_count, write_samples_csv

    params = params or TrajectoryParams()
    if samples is not None and result.trajectory is not None:
        sample_count(result.trajectory.duration, params.sample_dt_s)  # before any write
    data = result_to_dict(
        result, params.config(), path_file=path_file, world=world.name, planner=planner
    )
    write_json(out, data)
    wrote = [Path(out)]
    if result.trajectory is None:
        return wrote
    if samples is not None:
        with atomic_path(samples) as tmp:
            write_samples_csv(result.trajectory, tmp, dt_s=params.sample_dt_s)
        wrote.append(Path(samples))
    if plot is not None:
        import matplotlib.pyplot as plt

        from .trajectory.plots import plot_summary

        cyl = [[c.x, c.y, c.radius, c.z_min, c.z_max] for c in world.cylinders]
        if world.dim == 2:
            cyl = [row[:3] for row in cyl]
        fig = plot_summary(
            result.trajectory,
            plot,
            cylinders=np.asarray(cyl, dtype=float),
            path=np.asarray(waypoints, dtype=float),
            title=f"{world.name}: {result.status.value}, {params.timing} timing",
        )
        plt.close(fig)
        wrote.append(Path(plot))
    return wrote


# ---------------------------------------------------------------------------- tracking


@dataclass(frozen=True)
class TrackParams:
    """How a trajectory is flown; the defaults of ``uavbench track``.

    ``disturbance_duration_s``: the paper's "instantaneous" disturbance read as a pulse of
    this length from its start (``math.inf``: on to the end, a stress test).
    """

    controller: str = "prescribed"
    disturbance: bool = True
    disturbance_duration_s: float | None = None  # None: the control room's default pulse
    limits: str = "none"  # none (the paper's model) | realistic
    feedforward: str | None = None  # prescribed only: model (default) | measured
    duration_s: float | None = None  # None: the trajectory's duration
    rate_hz: float = 1000.0


#: accepted control rates, Hz: below, RK4 and the 40 rad/s loops are not resolved; above,
#: the run is needlessly long
RATE_RANGE_HZ = (100.0, 100_000.0)
#: largest number of steps a flight may take
MAX_STEPS = 20_000_000


def check_flight(reference, params: TrackParams) -> None:
    """Validate a flight before any work (``ValueError`` naming the parameter)."""
    _flight(reference, params)


def _flight(reference, params: TrackParams):
    """Validate ``params`` against ``reference``; the controller, plant and disturbance."""
    from .control.disturbance import DEFAULT_PULSE_S, DEFAULT_START_S, PaperDisturbance
    from .control.params import with_limits
    from .control.registry import make_controller

    lo, hi = RATE_RANGE_HZ
    if not lo <= params.rate_hz <= hi:
        raise ValueError(f"rate: {params.rate_hz:g} Hz must be in [{lo:g}, {hi:g}] Hz")
    duration = params.duration_s if params.duration_s is not None else reference.duration
    if not math.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration: {duration} s must be positive")
    if duration * params.rate_hz > MAX_STEPS:
        raise ValueError(
            f"duration: {duration:g} s at {params.rate_hz:g} Hz exceeds {MAX_STEPS} steps"
        )
    plant = with_limits(params.limits)
    options: dict[str, Any] = {}
    if params.feedforward is not None:
        if params.controller != "prescribed":
            raise ValueError(
                f"feedforward: only the prescribed controller has one, not {params.controller}"
            )
        options["feedforward"] = params.feedforward
    controller = make_controller(params.controller, params=plant, **options)
    pulse = (
        DEFAULT_PULSE_S if params.disturbance_duration_s is None else params.disturbance_duration_s
    )
    # the windows of the metrics are those of the configured disturbance, flown or not
    schedule = PaperDisturbance(DEFAULT_START_S, pulse)
    return controller, plant, duration, schedule


def track(reference, params: TrackParams | None = None):
    """Fly ``reference`` (a traj.json path or anything with ``duration``/``evaluate``).

    Returns ``(result, metrics)``: the control room's simulation result and its metrics
    dictionary (status with its reason, errors over stated windows, the disturbance and
    limits used). A flight that diverges or saturates is a result; bad parameters raise
    ``ValueError`` before any work.
    """
    from .control.reference import load_reference
    from .control.simulate import simulate

    params = params or TrackParams()
    if isinstance(reference, str | os.PathLike):
        reference = load_reference(reference)
    controller, plant, duration, schedule = _flight(reference, params)
    result = simulate(
        controller,
        reference,
        plant,
        duration_s=duration,
        rate_hz=params.rate_hz,
        disturbance=schedule if params.disturbance else None,
        disturbance_window_s=(schedule.start_s, schedule.end_s),
    )
    metrics = result.metrics()
    metrics["limits_name"] = params.limits
    metrics["disturbance_label"] = schedule.label if params.disturbance else "off"
    return result, metrics


def save_tracking(
    result, metrics: dict[str, Any], out: str | os.PathLike, *, trajectory_file: str | None
) -> Path:
    """Write ``track.csv``, ``metrics.json`` and ``tracking.png`` into ``out``.

    ``trajectory_file`` is recorded relative to ``out`` (the folder stays relocatable).
    """
    import matplotlib.pyplot as plt

    from .commands._common import write_json
    from .control.plotting import plot_tracking

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "track.csv") as tmp:
        result.to_pandas().to_csv(tmp, index=False, float_format="%.9g")
    if trajectory_file is not None:
        metrics = {**metrics, "trajectory": os.path.relpath(trajectory_file, out)}
    write_json(out / "metrics.json", metrics)
    fig = plot_tracking(result, out / "tracking.png")
    plt.close(fig)
    return out / "metrics.json"
