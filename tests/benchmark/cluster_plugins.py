"""Planners that misbehave on purpose, for the sweep engine's failure tests."""

import os
import signal
import time

from ompl import base as ob


class SleepsThroughItsLimit(ob.Planner):
    """Ignores its termination condition (a hung planner): only the block timeout ends it."""

    def __init__(self, si):
        super().__init__(si, "SleepsThroughItsLimit")

    def solve(self, ptc):
        time.sleep(600)
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)  # pragma: no cover


class KillsItsDaskWorker(ob.Planner):
    """SIGKILLs the Dask worker process that started its block (a node lost mid-task)."""

    def __init__(self, si):
        super().__init__(si, "KillsItsDaskWorker")

    def solve(self, ptc):
        os.kill(os.getppid(), signal.SIGKILL)
        time.sleep(600)  # the block's process exits once it sees its parent gone
        return ob.PlannerStatus(ob.PlannerStatus.CRASH)  # pragma: no cover
