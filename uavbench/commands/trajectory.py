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
import os
import sys
from pathlib import Path

from ..errors import InputError, input_phase
from ._common import (
    add_world_arguments,
    check_plot,
    check_writable,
    nonneg_int,
    positive_float,
    world_from_args,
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
    from ..flows import TrajectoryParams
    from ..trajectory.generate import CONSTRAINT_MODES
    from ..trajectory.qp import BACKENDS
    from ..trajectory.timing import TIMING_MODES

    d = TrajectoryParams()  # every default is defined there, once

    p.add_argument("--path", required=True, metavar="FILE", help="path JSON from `uavbench plan`")
    add_world_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE", help="output traj.json")
    p.add_argument("--samples", metavar="CSV", help="also write samples (t, x, y, z, yaw, d1..d4)")
    p.add_argument(
        "--sample-dt",
        type=positive_float,
        default=d.sample_dt_s,
        help=f"CSV sample step, s ({d.sample_dt_s:g}; at most 10 million rows are written)",
    )
    p.add_argument("--plot", metavar="PNG", help="also draw the paper's Figures 10-12")
    p.add_argument(
        "--lambda-snap",
        type=_nonneg_float,
        default=d.lambda_snap,
        help=f"weight of int snap^2 ({d.lambda_snap:g})",
    )
    p.add_argument(
        "--lambda-jerk",
        type=_nonneg_float,
        default=d.lambda_jerk,
        help=f"weight of int jerk^2 ({d.lambda_jerk:g})",
    )
    p.add_argument(
        "--speed",
        type=positive_float,
        default=d.speed_mps,
        help="average speed (average), cruise speed (trapezoid), per-axis limit (toppra), "
        f"m/s ({d.speed_mps:g})",
    )
    p.add_argument(
        "--accel",
        type=positive_float,
        default=d.accel_mps2,
        help=f"acceleration for trapezoid, per-axis limit for toppra, m/s^2 ({d.accel_mps2:g})",
    )
    p.add_argument("--timing", choices=tuple(TIMING_MODES), default=d.timing)
    p.add_argument(
        "--solver",
        choices=tuple(BACKENDS),
        default=d.solver,
        help="QP backend (default: kkt; clarabel with --constraints corridor)",
    )
    p.add_argument(
        "--constraints",
        choices=CONSTRAINT_MODES,
        default=d.constraints,
        help="corridor: half-plane corridor and speed/accel bounds, rows generated lazily",
    )
    p.add_argument("--order", type=int, default=d.order, help=f"polynomial order ({d.order})")
    p.add_argument(
        "--boundary-order",
        type=_boundary_order,
        default=d.boundary_order,
        metavar="auto|B",
        help="derivatives 1..B are zero at start and goal; auto: up to snap (4) where the "
        "order and the segment count allow it, else the highest they allow (auto)",
    )
    p.add_argument(
        "--max-resolve",
        type=int,
        default=d.max_resolve,
        help=f"bound on collision re-solve rounds ({d.max_resolve})",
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


def params_from_args(args: argparse.Namespace):
    """The trajectory parameters of the command line (defaults: :class:`TrajectoryParams`)."""
    from ..flows import TrajectoryParams

    return TrajectoryParams(
        lambda_snap=args.lambda_snap,
        lambda_jerk=args.lambda_jerk,
        speed_mps=args.speed,
        accel_mps2=args.accel,
        timing=args.timing,
        solver=args.solver,
        constraints=args.constraints,
        order=args.order,
        boundary_order=args.boundary_order,
        max_resolve=args.max_resolve,
        sample_dt_s=args.sample_dt,
    )


def run(args: argparse.Namespace) -> int:
    from .. import flows
    from ..trajectory.files import sample_count
    from ..trajectory.generate import duration_lower_bound

    world = world_from_args(args)
    with input_phase():
        out = check_writable(args.out)
        samples = check_writable(args.samples) if args.samples else None
        plot = check_plot(args.plot) if args.plot else None
        if len({str(Path(p).resolve()) for p in (out, samples, plot) if p is not None}) < sum(
            p is not None for p in (out, samples, plot)
        ):
            raise InputError("--out, --samples and --plot must be different files")
        path_data, wps = _read_path(args.path)
        planned_on = path_data.get("world_name")
        if planned_on is not None and planned_on != world.name:
            raise InputError(
                f"--path was planned on world {planned_on!r}, but the world given is "
                f"{world.name!r} (pass the same --world)"
            )
        params = params_from_args(args)
        raw, config = flows.check_waypoints(wps, world, params)
        if samples is not None:  # refuse a hopeless CSV before the work
            sample_count(duration_lower_bound(raw, config), params.sample_dt_s, at_least=True)
    result = flows.make_trajectory(wps, world, params)
    if samples is not None and result.trajectory is not None:
        with input_phase():  # the exact count, before anything is written
            sample_count(result.trajectory.duration, params.sample_dt_s)
    wrote = flows.save_trajectory(
        result,
        world,
        wps,
        out,
        params=params,
        samples=samples,
        plot=plot,
        path_file=os.path.relpath(args.path, Path(out).parent),
        planner=path_data.get("planner"),
    )
    where = ", ".join(str(p) for p in wrote)
    if result.trajectory is not None:
        rep = result.report.summary()
        print(
            f"trajectory {result.status.value}: {result.trajectory.duration:.2f} s, "
            f"{result.trajectory.position.n_segments} segments, clearance "
            f"{rep['min_clearance_m']:.3f} m (need {rep['required_clearance_m']:.2f}), "
            f"max speed {rep['max_speed_mps']:.2f} m/s -> {where}"
        )
    else:
        print(f"trajectory {result.status.value}: {result.error} -> {where}")
    if result.error:
        print(f"uavbench trajectory: {result.error}", file=sys.stderr)
    return 0 if result.status.value == "feasible" else 1
