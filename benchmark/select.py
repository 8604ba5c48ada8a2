"""Pick the winner of a benchmark experiment and fetch a representative run's path.

The rule (stated in every report that uses it, see :data:`WINNER_RULE`): among planners
whose success rate on the experiment is at least ``min_success`` (95 %), the lowest
median final path length wins (a failed run counts as +inf, so a planner that fails
more cannot win by its successes alone); ties (equal medians within 1 mm) go to the
lower median time to first solution. If no planner reaches ``min_success``, the highest
success rate wins, then the same length and time rules. The representative run is the
winner's solved run whose length is the median of its solved runs' lengths (the lower
middle one for an even count).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["WINNER_RULE", "Winner", "median_run", "pick_winner", "run_path"]

WINNER_RULE = (
    "lowest median final path length among planners with at least {pct:.0f} % success "
    "(failed runs count as infinitely long); ties within 1 mm by lower median time to first "
    "solution; if no planner reaches {pct:.0f} %, the highest success rate first"
)
#: Medians closer than this (m) are a tie.
LENGTH_TIE_M = 1e-3


@dataclass(frozen=True)
class Winner:
    planner: str
    success: float
    median_length: float
    median_time: float
    qualified: bool  # reached the success threshold
    rule: str


def _censored(values: pd.Series, ok: pd.Series) -> np.ndarray:
    return np.where(ok.to_numpy(bool), values.to_numpy(float), np.inf)


def pick_winner(runs: pd.DataFrame, min_success: float = 0.95) -> Winner:
    """Apply the rule to one experiment's runs.

    ``runs`` needs columns ``planner``, ``solved`` (0/1 or bool), ``solution_length`` and
    ``first_solution_time`` (or ``time``).
    """
    if runs.empty:
        raise ValueError("no runs to pick a winner from")
    rows = []
    for planner, r in runs.groupby("planner", sort=False):
        ok = r["solved"].fillna(0).astype(bool)
        t = r["first_solution_time"] if "first_solution_time" in r else r["time"]
        t = t.where(t.notna(), r["time"]) if "time" in r else t
        rows.append(
            (
                planner,
                float(ok.mean()),
                float(np.median(_censored(r["solution_length"], ok))),
                float(np.median(_censored(t, ok))),
            )
        )
    qualified = [row for row in rows if row[1] >= min_success - 1e-12]
    pool = qualified or rows

    def key(row):
        planner, success, length, tfirst = row
        # bucket lengths so that near-equal medians compare by time
        lk = math.inf if math.isinf(length) else round(length / LENGTH_TIE_M)
        return (0.0 if qualified else -success, lk, tfirst, planner)

    best = min(pool, key=key)
    return Winner(
        planner=best[0],
        success=best[1],
        median_length=best[2],
        median_time=best[3],
        qualified=bool(qualified),
        rule=WINNER_RULE.format(pct=100 * min_success),
    )


def median_run(runs: pd.DataFrame, planner: str) -> tuple[int, pd.Series]:
    """(index among the planner's runs in run order, row) of its median-length solved run."""
    r = runs[runs["planner"] == planner].sort_values("id").reset_index(drop=True)
    solved = r[r["solved"].fillna(0).astype(bool)]
    if solved.empty:
        raise ValueError(f"planner {planner!r} solved no run")
    order = solved.sort_values(["solution_length", "id"])
    pick = order.iloc[(len(order) - 1) // 2]
    return int(pick.name), pick


def run_path(bench_out: str | Path, experiment: str, planner: str, index: int) -> list[list[float]]:
    """The final path of run ``index`` of ``planner`` on ``experiment`` (from its block)."""
    from .blocks import stored_path

    return stored_path(bench_out, experiment, planner, index)
