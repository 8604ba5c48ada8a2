"""``uavbench trajectory``: turn a planned path into a validated trajectory (``traj.json``).

The root wires the rooms: it loads the world (benchmark room), builds the exact collision
checker and hands the trajectory room plain cylinder data plus the checker's
``clearance`` callable. Exit codes as for ``plan``: 0 feasible, 1 written but not
feasible (collision, infeasible dynamics or solver failure, status in the file), 2 bad
input (nothing written).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..errors import InputError, input_phase
from ._common import (
    add_world_arguments,
    check_writable,
    nonneg_int,
    positive_float,
    world_from_args,
    write_json,
)

HELP = "turn a planned path into a smooth, validated trajectory (traj.json, traj.csv, plots)"


def _nonneg_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v >= 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text}")
    return v


def _boundary_order(text: str) -> str | int:
    return text if text == "auto" else nonneg_int(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..trajectory.generate import CONSTRAINT_MODES
    from ..trajectory.qp import BACKENDS
    from ..trajectory.timing import TIMING_MODES

    p.add_argument("--path", required=True, metavar="FILE", help="path JSON from `uavbench plan`")
    add_world_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE", help="output traj.json")
    p.add_argument("--samples", metavar="CSV", help="also write samples (t, x, y, z, yaw, d1..d4)")
    p.add_argument(
        "--sample-dt",
        type=positive_float,
        default=0.01,
        help="CSV sample step, s (0.01; at most 10 million rows are written)",
    )
    p.add_argument("--plot", metavar="PNG", help="also draw the paper's Figures 10-12")
    p.add_argument(
        "--lambda-snap", type=_nonneg_float, default=1.0, help="weight of int snap^2 (1)"
    )
    p.add_argument(
        "--lambda-jerk", type=_nonneg_float, default=1.0, help="weight of int jerk^2 (1)"
    )
    p.add_argument(
        "--speed",
        type=positive_float,
        default=2.0,
        help="average speed (average), cruise speed (trapezoid), per-axis limit (toppra), m/s (2)",
    )
    p.add_argument(
        "--accel",
        type=positive_float,
        default=1.0,
        help="acceleration for trapezoid, per-axis limit for toppra, m/s^2 (1)",
    )
    p.add_argument("--timing", choices=tuple(TIMING_MODES), default="average")
    p.add_argument(
        "--solver",
        choices=tuple(BACKENDS),
        default=None,
        help="QP backend (default: kkt; clarabel with --constraints corridor)",
    )
    p.add_argument(
        "--constraints",
        choices=CONSTRAINT_MODES,
        default="none",
        help="corridor: half-plane corridor and speed/accel bounds, rows generated lazily",
    )
    p.add_argument("--order", type=int, default=7, help="polynomial order (7)")
    p.add_argument(
        "--boundary-order",
        type=_boundary_order,
        default="auto",
        metavar="auto|B",
        help="derivatives 1..B are zero at start and goal; auto: up to snap (4) where the "
        "order and the segment count allow it, else the highest they allow (auto)",
    )
    p.add_argument(
        "--max-resolve", type=int, default=10, help="bound on collision re-solve rounds (10)"
    )


def _read_path(path: str) -> tuple[dict, list]:
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    if not isinstance(data, dict) or "waypoints" not in data:
        raise InputError(f"--path {path}: not a path JSON (no 'waypoints')")
    wps = data["waypoints"]
    if not isinstance(wps, list) or len(wps) < 2:
        state = data.get("status", "unknown")
        raise InputError(f"--path {path}: fewer than two waypoints (planner status: {state})")
    return data, wps


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from ..benchmark.collision import ExactChecker
    from ..trajectory.files import result_to_dict, sample_count, write_samples_csv
    from ..trajectory.generate import (
        TrajectoryConfig,
        check_path,
        duration_lower_bound,
        generate_trajectory,
    )
    from ..trajectory.interpolation import clean_waypoints
    from ..trajectory.obstacles import CylinderSet, Environment
    from ..trajectory.qp import QPParams
    from ..trajectory.timing import TimingParams

    world = world_from_args(args)
    with input_phase():
        out = check_writable(args.out)
        samples = check_writable(args.samples) if args.samples else None
        plot = check_writable(args.plot) if args.plot else None
        if len({str(Path(p).resolve()) for p in (out, samples, plot) if p is not None}) < sum(
            p is not None for p in (out, samples, plot)
        ):
            raise InputError("--out, --samples and --plot must be different files")
        path_data, wps = _read_path(args.path)
        raw = np.asarray(wps, dtype=float)
        if raw.ndim != 2 or raw.shape[1] != world.dim:
            raise InputError(f"--path: waypoints must be {world.dim}-D points like the world")
        clean_waypoints(raw)  # at least two distinct, finite points
        planned_on = path_data.get("world_name")
        if planned_on is not None and planned_on != world.name:
            raise InputError(
                f"--path was planned on world {planned_on!r}, but the world given is "
                f"{world.name!r} (pass the same --world)"
            )
        lo = np.array(world.low, dtype=float)
        hi = np.array(world.high, dtype=float)
        if np.any(raw < lo - 1e-9) or np.any(raw > hi + 1e-9):
            raise InputError("--path: waypoints outside the world's bounds")
        if args.max_resolve < 0:
            raise InputError("--max-resolve: must be >= 0")
        solver = args.solver or ("clarabel" if args.constraints == "corridor" else "kkt")
        boundary = getattr(args, "boundary_order", "auto")
        config = TrajectoryConfig(
            qp=QPParams(
                order=args.order,
                lambda_snap=args.lambda_snap,
                lambda_jerk=args.lambda_jerk,
                boundary_order=None if boundary == "auto" else boundary,
            ),
            timing=TimingParams(speed_mps=args.speed, accel_mps2=args.accel),
            timing_mode=args.timing,
            solver=solver,
            constraints=args.constraints,
            max_resolve_rounds=args.max_resolve,
        )
        check_path(raw, config)
        if samples is not None:  # refuse a hopeless CSV before the work
            sample_count(duration_lower_bound(raw, config), args.sample_dt, at_least=True)
    if world.dim == 3:
        cyl_rows = [[c.x, c.y, c.radius, c.z_min, c.z_max] for c in world.cylinders]
    else:
        cyl_rows = [[c.x, c.y, c.radius] for c in world.cylinders]
    checker = ExactChecker(world)
    if world.dim == 3:
        clearance = checker.clearance
    else:  # the room embeds 2-D paths at z = 0; the checker wants 2-vectors

        def clearance(p):
            return checker.clearance((p[0], p[1]))

    env = Environment(CylinderSet(cyl_rows), world.uav_radius, world.inflation, clearance=clearance)
    result = generate_trajectory(wps, env, config)
    if samples is not None and result.trajectory is not None:
        with input_phase():  # the exact count, before anything is written
            sample_count(result.trajectory.duration, args.sample_dt)
    data = result_to_dict(
        result, config, path_file=str(args.path), world=world.name, planner=path_data.get("planner")
    )
    write_json(out, data)
    wrote = [str(out)]
    if result.trajectory is not None:
        if samples is not None:
            write_samples_csv(result.trajectory, samples, dt_s=args.sample_dt)
            wrote.append(str(samples))
        if plot is not None:
            import matplotlib.pyplot as plt

            from ..trajectory.plots import plot_summary

            fig = plot_summary(
                result.trajectory,
                plot,
                cylinders=np.asarray(cyl_rows, dtype=float),
                path=np.asarray(wps, dtype=float),
                title=f"{world.name}: {result.status.value}, {args.timing} timing",
            )
            plt.close(fig)
            wrote.append(str(plot))
    if result.trajectory is not None:
        rep = result.report.summary()
        print(
            f"trajectory {result.status.value}: {result.trajectory.duration:.2f} s, "
            f"{result.trajectory.position.n_segments} segments, clearance "
            f"{rep['min_clearance_m']:.3f} m (need {rep['required_clearance_m']:.2f}), "
            f"max speed {rep['max_speed_mps']:.2f} m/s -> {', '.join(wrote)}"
        )
    else:
        print(f"trajectory {result.status.value}: {result.error} -> {', '.join(wrote)}")
    if result.error:
        print(f"uavbench trajectory: {result.error}", file=sys.stderr)
    return 0 if result.status.value == "feasible" else 1
