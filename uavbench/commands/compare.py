"""``uavbench compare A.db B.db --out DIR``: did B (the candidate) improve on A (the baseline)?"""

from __future__ import annotations

import argparse
import sys

from ..errors import input_phase
from ._common import nonneg_int

HELP = "compare two benchmark databases (B against A): verdicts, intervals, figures"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("a", metavar="A.db", help="baseline database (ours or plain OMPL's)")
    p.add_argument("b", metavar="B.db", help="candidate database, compared against A")
    p.add_argument("--out", required=True, help="output folder (compare.md, .html, .json)")
    p.add_argument(
        "--map",
        action="append",
        default=[],
        metavar="OLD=NEW",
        help="pair planner OLD of A with planner NEW of B (renamed planners; repeatable)",
    )
    p.add_argument(
        "--seed", type=nonneg_int, default=0, help="seed of the bootstrap intervals (default 0)"
    )


def run(args: argparse.Namespace) -> int:
    from ..benchmark import compare as cmp

    with input_phase():
        out = cmp.check_out_dir(args.out)
        mapping = cmp.parse_mapping(args.map)
        res = cmp.compare_databases(args.a, args.b, mapping=mapping, seed=args.seed)
    for line in res.warnings:
        print(f"uavbench compare: warning: {line}", file=sys.stderr)
    md = cmp.write_compare(res, out)
    better = sum(r.verdict == "better" for r in res.rows)
    worse = sum(r.verdict == "worse" for r in res.rows)
    print(f"compare: {len(res.rows)} comparisons, {better} better, {worse} worse; {md}")
    return 0
