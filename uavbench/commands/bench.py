"""``uavbench bench``: planners x runs x worlds through OMPL's Benchmark → logs, DB, report."""

from __future__ import annotations

import argparse
import contextlib
import sys

from ..errors import InputError, input_phase
from ._common import (
    add_budget_argument,
    check_out_dir,
    command_line,
    nonneg_int,
    positive_int,
    seed_int,
    time_limit,
)

HELP = "benchmark planners with OMPL's Benchmark: logs, benchmark.db (Planner Arena), report"


def _csv_ints(text: str) -> list[int]:
    try:
        vals = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers, got {text!r}"
        ) from None
    if not vals or any(v < 0 or v >= 2**64 for v in vals):
        raise argparse.ArgumentTypeError(f"expected integers in [0, 2^64 - 1], got {text!r}")
    return vals


def _planner_list(text: str) -> list[str]:
    # split on top-level commas only: Name[k=1,j=2],Other is two planners
    from ..benchmark.variants import VariantError, split_planner_list

    try:
        vals = split_planner_list(text)
    except VariantError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if not vals:
        raise argparse.ArgumentTypeError("expected at least one name")
    return vals


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE", help="TOML config (or a previous config.json)")
    p.add_argument(
        "--world", action="append", metavar="FILE", help="world file or built-in name (repeatable)"
    )
    p.add_argument("--seeds", type=_csv_ints, help="generated worlds, e.g. 0,1,2")
    p.add_argument("--cylinders", type=nonneg_int, help="cylinder count for --seeds")
    p.add_argument("--dim", type=int, choices=(2, 3), help="dimension for --seeds")
    p.add_argument(
        "--planners",
        type=_planner_list,
        help="comma-separated planner names; variants Name[k=v,...], ranges Name[k=a:b:step]",
    )
    p.add_argument("--runs", type=positive_int, help="runs per planner and world")
    p.add_argument("--time", type=time_limit, help="time limit per run, seconds")
    add_budget_argument(p)
    g = p.add_argument_group("where the runs go (default: a local Dask cluster)")
    g.add_argument("--workers", type=positive_int, help="local Dask worker processes")
    g.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler's address"
    )
    g.add_argument(
        "--scheduler-file", metavar="FILE", help="an existing Dask scheduler's JSON file"
    )
    p.add_argument(
        "--runs-per-shard",
        type=positive_int,
        metavar="R",
        help="runs per block (one task, one process, one seed; default 10)",
    )
    p.add_argument("--out", help="output folder (rerun with the same folder to resume)")
    p.add_argument(
        "--wait",
        action="store_true",
        help="if another process is writing --out, wait for it instead of exiting",
    )
    p.add_argument(
        "--seed", type=seed_int, help="base seed; every block's OMPL seed derives from it"
    )
    p.add_argument(
        "--param",
        action="append",
        metavar="PLANNER.NAME=VALUE",
        help="planner parameter, e.g. BDIPRRTstar.k_e=1.5 (repeatable)",
    )
    p.add_argument("--no-report", action="store_true", help="skip the report")


def config_from_args(args: argparse.Namespace):
    from ..benchmark.config import load_config

    params: dict[str, dict[str, str]] = {}
    for item in args.param or []:
        key, sep, value = item.partition("=")
        planner, dot, name = key.rpartition(".")
        if not sep or not dot or not planner or not name:
            raise InputError(f"--param {item!r}: expected PLANNER.NAME=VALUE")
        params.setdefault(planner, {})[name] = value
    overrides = dict(
        worlds=args.world,
        seeds=args.seeds,
        cylinders=args.cylinders,
        dim=args.dim,
        planners=args.planners,
        runs=args.runs,
        time=args.time,
        budget_checks=args.budget_checks,
        workers=args.workers,
        scheduler=args.scheduler,
        scheduler_file=args.scheduler_file,
        runs_per_shard=args.runs_per_shard,
        out=args.out,
        seed=args.seed,
    )
    cfg = load_config(args.config, **overrides)
    if params:
        from dataclasses import replace

        merged = {k: dict(v) for k, v in cfg.params.items()}
        for k, v in params.items():
            merged.setdefault(k, {}).update(v)
        cfg = replace(cfg, params=merged)
        cfg.validate()
    return cfg


def run(args: argparse.Namespace) -> int:
    from ..benchmark.runner import SweepError, open_sweep, validate_sweep

    def notify(msg: str) -> None:
        print(f"uavbench bench: {msg}", file=sys.stderr, flush=True)

    with input_phase():
        cfg = config_from_args(args)
        check_out_dir(cfg.out)
        worlds = validate_sweep(cfg)
    with contextlib.ExitStack() as stack:
        with input_phase():  # unreachable scheduler, locked or unwritable --out: exit 2
            sweep = stack.enter_context(
                open_sweep(cfg, worlds=worlds, argv=command_line(), wait=args.wait, notify=notify)
            )
        try:
            res = sweep.run()
        except SweepError as exc:
            notify(str(exc))
            return 1
    for s in res.failed_shards:
        notify(f"block {s.label} failed: {s.message}")
    crashed = sum(len(s.errors) for s in res.shards)
    print(
        f"{res.runs_done} runs in {res.wall_time_s:.1f} s; "
        f"{len(res.complete)}/{len(res.experiments)} experiments complete"
        + (f"; {crashed} runs crashed (recorded)" if crashed else "")
        + (f"; {len(res.hosts)} hosts" if len(res.hosts) > 1 else "")
        + (f"; database {res.db}" if res.db else "")
    )
    if res.db is not None and not args.no_report:
        report = res.write_report()
        print(f"report: {report}")
    return 0 if not res.failed_shards and res.db is not None else 1
