"""OMPL problem setup: exact checkers wired into OMPL; built-in planners on dense250."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from ompl import base as ob

from uavbench.benchmark.ompl_setup import build_problem
from uavbench.benchmark.world import Cylinder, CylinderWorld, default_world
from uavbench.planners import BUILTIN_PLANNERS

RUNS = 20


def test_checkers_are_wired_into_ompl():
    pb = build_problem(default_world())
    try:
        si = pb.si
        start = pb.state(pb.world.start)
        goal = pb.state(pb.world.goal)
        assert si.isValid(start) and si.isValid(goal)
        assert not si.checkMotion(start, goal)  # dense250's straight line is blocked
        assert pb.checker.counters() == {"state_checks": 2, "segment_checks": 1}
        vc = si.getStateValidityChecker()
        assert vc.clearance(start) == pytest.approx(pb.checker.clearance(pb.world.start))
        space = pb.space
        assert space.getDimension() == 3
        b = space.getBounds()
        assert (b.low[2], b.high[2]) == (0.0, 30.0)
    finally:
        pb.close()


def test_goal_tolerance_is_a_parameter():
    pb = build_problem(default_world(), goal_tolerance=1.5)
    try:
        goal = pb.ss.getProblemDefinition().getGoal()
        assert goal.getThreshold() == 1.5
    finally:
        pb.close()
    with pytest.raises(ValueError, match="goal_tolerance"):
        build_problem(default_world(), goal_tolerance=0.0)


def test_motion_validator_is_exact_not_discretised():
    """A thin obstacle between two states: OMPL's 1 % discretisation would step over it."""
    w = CylinderWorld(
        (0, 0, 0), (100, 100, 30), (Cylinder(50, 50, 0.05, 0, 30),), (10, 50, 5), (90, 50, 5)
    )
    pb = build_problem(w)
    try:
        a, b = pb.state((48.9, 50, 5)), pb.state((51.1, 50, 5))
        assert pb.si.isValid(a) and pb.si.isValid(b)
        assert not pb.si.checkMotion(a, b)
    finally:
        pb.close()


#: solves dense250 with one built-in, each run bounded by a check budget
_SCRIPT = Path(__file__).parent / "scripts" / "solve_builtin.py"


@pytest.mark.parametrize("name", BUILTIN_PLANNERS)
def test_builtin_planners_solve_dense250(name):
    proc = subprocess.run(
        [sys.executable, str(_SCRIPT), name, str(RUNS)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "leaked" not in proc.stderr
    runs = json.loads(proc.stdout.strip().splitlines()[-1])
    solved = [r for r in runs if r["solved"]]
    assert len(solved) >= 19, f"{name}: {len(solved)}/{RUNS}"
    assert all(r["fine_valid"] for r in solved), "a returned path fails the fcl reference check"


def test_planner_status_values_exist():
    # the statuses our Python planners and the harness rely on
    for s in ("EXACT_SOLUTION", "TIMEOUT", "CRASH", "APPROXIMATE_SOLUTION", "ABORT"):
        assert hasattr(ob.PlannerStatus, s)
