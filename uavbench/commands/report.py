"""``uavbench report``: the statistical report of a benchmark database."""

from __future__ import annotations

import argparse
import sqlite3
from pathlib import Path

from ..errors import InputError, input_phase
from ._common import check_out_dir

HELP = "write report.md, report.html and PNG figures from a benchmark database"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("db", help="benchmark.db written by `uavbench bench`")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--config", help="config.json for the methods paragraph (default: beside DB)")
    p.add_argument(
        "--at-effort",
        metavar="N|auto",
        type=_effort,
        help="compute the tables at equal effort: every run as it stood after N collision "
        "checks (auto: the sweep's budget, or the effort every time-limited planner reached)",
    )


def _effort(text: str) -> int | str:
    if text == "auto":
        return text
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or an integer, got {text!r}") from None
    if n <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {n}")
    return n


def run(args: argparse.Namespace) -> int:
    from ..benchmark.report import write_report

    check_out_dir(args.out)
    db = Path(args.db)
    if not db.is_file():
        raise InputError(f"{db}: no such database file")
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master")}
            n = conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] if "runs" in tables else 0
    except sqlite3.DatabaseError as exc:
        raise InputError(f"{db}: not an SQLite database ({exc})") from None
    if not {"runs", "experiments", "plannerConfigs"} <= tables:
        raise InputError(f"{db}: not an OMPL benchmark database (missing tables)")
    if n == 0:
        raise InputError(f"{db}: the database holds no runs")
    config = Path(args.config) if args.config else db.parent / "config.json"
    if args.config and not config.is_file():
        raise InputError(f"--config {config}: no such file")
    if args.at_effort is not None:
        from ..benchmark.results import load_progress, load_runs, resolve_effort

        with input_phase():
            resolve_effort(args.at_effort, load_runs(db), load_progress(db))
    md = write_report(
        db,
        args.out,
        config=config if config.is_file() else None,
        effort=getattr(args, "at_effort", None),
    )
    print(f"report: {md}")
    return 0
