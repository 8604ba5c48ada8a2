"""Shared fixtures of the trajectory room's tests."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.trajectory.interpolation import ControlPoints, Polyline
from uavbench.trajectory.obstacles import CylinderSet, Environment


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _env_from_world(world, *, exact: bool = True) -> Environment:
    """The environment the CLI builds: plain cylinders and the exact checker's clearance."""
    from uavbench.benchmark.collision import ExactChecker

    rows = [[c.x, c.y, c.radius, c.z_min, c.z_max] for c in world.cylinders]
    clearance = ExactChecker(world).clearance if exact else None
    return Environment(CylinderSet(rows), world.uav_radius, world.inflation, clearance)


@pytest.fixture(scope="session")
def dense250():
    from uavbench.benchmark.world import default_world

    return default_world("dense250")


def _random_control_points(rng: np.random.Generator, m: int, dim: int = 3) -> np.ndarray:
    """``m`` segments of realistic length (6-12 m, as adaptive interpolation yields)."""
    d = rng.normal(size=(m, dim))
    d /= np.linalg.norm(d, axis=1)[:, None]
    d *= rng.uniform(6.0, 12.0, size=(m, 1))
    return np.vstack([np.zeros(dim), np.cumsum(d, axis=0)]) + 50.0


def _corner_world():
    """An L-shaped path around a cylinder inside the bend: rounding the corner cuts it.

    Path (0,0,5) -> (20,0,5) -> (20,20,5); cylinder at (18.2, 1.8), radius 1.0, is
    0.8 m from both legs (>= the 0.75 m inflation: the path is valid) but the chord
    between tp_b = (16,0) and tp_f = (20,4) passes through it.
    """
    from uavbench.benchmark.world import Cylinder, CylinderWorld

    return CylinderWorld(
        low=(-5.0, -5.0, 0.0),
        high=(30.0, 30.0, 10.0),
        cylinders=(Cylinder(18.2, 1.8, 1.0, 0.0, 10.0),),
        start=(0.0, 0.0, 5.0),
        goal=(20.0, 20.0, 5.0),
        name="corner",
    )


CORNER_PATH = np.array([[0.0, 0.0, 5.0], [20.0, 0.0, 5.0], [20.0, 20.0, 5.0]])


def _corner_control_points() -> tuple[ControlPoints, Polyline]:
    path = Polyline(CORNER_PATH)
    pts = [CORNER_PATH[0], np.array([16.0, 0, 5]), np.array([20.0, 4, 5]), CORNER_PATH[2]]
    cps = ControlPoints.build(
        pts, [0.0, 16.0, 24.0, 40.0], ["start", "before", "after", "goal"], path
    )
    return cps, path


@pytest.fixture
def env_from_world():
    return _env_from_world


@pytest.fixture
def random_points():
    return _random_control_points


@pytest.fixture
def corner():
    """``(world, env, path_points, control_points, polyline)`` of the L-shaped case."""
    world = _corner_world()
    cps, path = _corner_control_points()
    return world, _env_from_world(world), CORNER_PATH.copy(), cps, path


@pytest.fixture(scope="session")
def planned_dense250(tmp_path_factory):
    """``(folder, path_dict)``: dense250 saved as world.json and an RRTConnect path.json.

    Planned in a subprocess with a fixed planner seed: OMPL takes one seed per process
    (``uavbench.planning.seed_ompl``), and other tests may seed this one.
    """
    import json
    import subprocess
    import sys

    from uavbench.benchmark.world import default_world, save_world

    d = tmp_path_factory.mktemp("dense250_plan")
    save_world(default_world("dense250"), d / "world.json")
    cmd = [
        sys.executable,
        "-m",
        "uavbench",
        "plan",
        "--world",
        str(d / "world.json"),
        "--planner",
        "RRTConnect",
        "--time",
        "1",
        "--planner-seed",
        "5",
        "--out",
        str(d / "path.json"),
    ]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    data = json.loads((d / "path.json").read_text())
    assert data["solved"]
    return d, data
