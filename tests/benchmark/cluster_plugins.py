"""Planners that misbehave on purpose, for the sweep engine's failure tests."""

import time

from ompl import base as ob


class SleepsThroughItsLimit(ob.Planner):
    """Ignores its termination condition (a hung planner): only the block timeout ends it."""

    def __init__(self, si):
        super().__init__(si, "SleepsThroughItsLimit")

    def solve(self, ptc):
        time.sleep(600)
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)  # pragma: no cover
