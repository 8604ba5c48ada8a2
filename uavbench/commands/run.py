"""``uavbench run``: the main job (benchmark → winner → trajectory → tracking → report)."""

from __future__ import annotations

import argparse
import contextlib

from ..errors import input_phase
from ._common import check_out_dir, command_line

HELP = "the main job: benchmark the planners, fly the winner's path, write one report"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..pipeline import PRESETS

    p.add_argument("--out", help="output folder (default reports/<preset>)")
    p.add_argument(
        "--preset",
        choices=tuple(PRESETS),
        default="quick",
        help="quick: dense250, 7 planners x 20 runs x 50,000 collision checks (default)",
    )
    p.add_argument(
        "--config", metavar="FILE", help="a bench TOML/config.json replacing the preset's sweep"
    )
    p.add_argument(
        "--wait",
        action="store_true",
        help="if another process is writing --out, wait for it instead of exiting",
    )


def run(args: argparse.Namespace) -> int:
    from ..benchmark.lock import check_unlocked, output_lock
    from ..pipeline import execute, prepare

    out = args.out or f"reports/{args.preset}"
    with input_phase():
        check_out_dir(out)
        plan = prepare(out, args.preset, args.config)
        check_unlocked(out, wait=args.wait)
    with contextlib.ExitStack() as held:
        with input_phase():  # another writer: one line, exit 2, nothing written
            held.enter_context(output_lock(out, wait=args.wait, command=command_line()))
        code = execute(plan, argv=command_line())
    print(f"report: {out}/index.md and {out}/index.html")
    return code
