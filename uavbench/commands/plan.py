"""``uavbench plan``: plan once on a world and write the verified path as JSON."""

from __future__ import annotations

import argparse
import sys

from ..errors import input_phase
from ._common import (
    add_budget_argument,
    add_world_arguments,
    check_plot,
    check_writable,
    parse_params,
    positive_float,
    seed_int,
    time_limit,
    world_from_args,
    world_label,
    write_json,
)

HELP = "plan once with a registered planner and write the exactly verified path as JSON"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_world_arguments(p)
    p.add_argument("--planner", required=True, help="registry name, X+greedy, or module:Class")
    p.add_argument("--time", type=time_limit, required=True, help="time limit, seconds")
    p.add_argument("--planner-seed", type=seed_int, help="seed for OMPL's RNG and our planners")
    add_budget_argument(p, "the run")
    p.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="planner parameter (repeatable)",
    )
    p.add_argument(
        "--goal-tolerance", type=positive_float, default=0.5, help="goal radius, m (0.5)"
    )
    p.add_argument("--out", required=True, help="output JSON file")
    p.add_argument("--plot", metavar="PNG", help="also draw the world, trees and paths")


def run(args: argparse.Namespace) -> int:
    from ..planners import registry
    from ..planning import plan_once

    world = world_from_args(args)
    with input_phase():
        out = check_writable(args.out)
        plot = check_plot(args.plot) if args.plot else None
        params = parse_params(args.param)
        registry.resolve(args.planner)
    label = world_label(args, world)
    with input_phase():  # bad parameter names or values surface while applying them
        res = plan_once(
            world,
            args.planner,
            args.time,
            planner_seed=args.planner_seed,
            params=params,
            goal_tolerance=args.goal_tolerance,
            world_label=label,
            keep_planner=plot is not None,
            budget_checks=args.budget_checks,
        )
    data = None
    if plot is not None:
        res, planner, problem = res
        data = res.to_dict()
        if problem is not None:  # None: the planner crashed before it could run
            try:
                from ..plotting import plot_plan

                data["plot_tree_nodes"] = plot_plan(world, res, planner, plot)
            finally:
                problem.close()
                del planner
    write_json(out, data if data is not None else res.to_dict())
    if res.stopped_by == "crash":
        print(f"uavbench plan: {res.planner} crashed: {res.error} -> {out}", file=sys.stderr)
        return 1
    state = "solved" if res.solved else "no exact solution"
    length = f", {res.length_m:.2f} m" if res.length_m is not None else ""
    effort = f", {res.state_checks + res.segment_checks} checks, stopped by {res.stopped_by}"
    print(f"{res.planner}: {state} in {res.planning_time_s:.3f} s{length}{effort} -> {out}")
    return 0 if res.solved else 1
