"""The winner rule on hand-made result tables."""

import math

import pandas as pd
import pytest

from uavbench.benchmark.select import median_run, pick_winner


def table(spec):
    """spec: planner -> list of (solved, length, first_time)."""
    rows, rid = [], 0
    for planner, runs in spec.items():
        for solved, length, t in runs:
            rid += 1
            rows.append(
                {
                    "id": rid,
                    "planner": planner,
                    "solved": int(solved),
                    "solution_length": length if solved else math.nan,
                    "first_solution_time": t if solved else math.nan,
                    "time": 1.0,
                }
            )
    return pd.DataFrame(rows)


def test_shortest_median_among_reliable_planners_wins():
    df = table(
        {
            "A": [(1, 100, 0.1)] * 20,
            "B": [(1, 98, 0.5)] * 20,
            "C": [(1, 90, 0.01)] * 18 + [(0, 0, 0)] * 2,  # 90 %: not qualified though shortest
        }
    )
    w = pick_winner(df)
    assert w.planner == "B" and w.qualified and w.median_length == 98


def test_ties_go_to_the_faster_planner():
    df = table({"slow": [(1, 97.0, 0.9)] * 10, "fast": [(1, 97.0004, 0.1)] * 10})
    assert pick_winner(df).planner == "fast"
    df2 = table({"slow": [(1, 97.0, 0.9)] * 10, "fast": [(1, 97.01, 0.1)] * 10})
    assert pick_winner(df2).planner == "slow"  # 1 cm is not a tie


def test_failures_count_against_the_median():
    # exactly 95 % success qualifies; its failure counts as an infinitely long path
    df = table({"X": [(1, 95, 0.1)] * 19 + [(0, 0, 0)], "Y": [(1, 96, 0.1)] * 20})
    assert pick_winner(df).planner == "X"
    df = table(
        {"X": [(1, 95, 0.1)] * 10 + [(0, 0, 0)] * 11, "Y": [(1, 130, 0.1)] * 10 + [(0, 0, 0)] * 11}
    )
    w = pick_winner(df)  # nobody qualifies: highest success first (a tie), then length
    assert not w.qualified and w.planner in ("X", "Y") and math.isinf(w.median_length)


def test_no_one_qualifies_highest_success_wins():
    df = table({"P": [(1, 90, 0.1)] * 8 + [(0, 0, 0)] * 2, "Q": [(1, 99, 0.1)] * 9 + [(0, 0, 0)]})
    w = pick_winner(df)
    assert w.planner == "Q" and not w.qualified


def test_median_run_picks_the_lower_middle_solved_run():
    df = table({"A": [(1, 103, 0.1), (0, 0, 0), (1, 101, 0.1), (1, 102, 0.1), (1, 104, 0.1)]})
    idx, row = median_run(df, "A")
    assert row["solution_length"] == 102 and idx == 3  # run order among A's runs
    with pytest.raises(ValueError):
        median_run(table({"B": [(0, 0, 0)]}), "B")
    with pytest.raises(ValueError):
        pick_winner(df.iloc[0:0])
