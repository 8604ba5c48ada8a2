"""Planners that misbehave on purpose, for the harness's robustness tests."""

import os
import signal

from ompl import base as ob

from examples.simple_rrt import SimpleRRT


class RaisesOnSecondRun(SimpleRRT):
    """Lets an exception escape ``solve`` on its second run (no try/except of its own)."""

    def __init__(self, si):
        super().__init__(si)
        self.calls = 0

    def solve(self, ptc):
        self.calls += 1
        if self.calls == 2:
            raise RuntimeError("injected failure")
        return super().solve(ptc)


class KillsItsWorker(ob.Planner):
    """Kills its own process, as a segfault would."""

    def __init__(self, si):
        super().__init__(si, "KillsItsWorker")

    def solve(self, ptc):
        os.kill(os.getpid(), signal.SIGKILL)
        return ob.PlannerStatus(ob.PlannerStatus.CRASH)  # pragma: no cover
