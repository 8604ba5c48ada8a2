"""Shared fixtures of the control room's tests."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _quintic_traj(points, times) -> dict:
    """A traj.json dict: rest-to-rest quintic segments through ``points`` ([x, y, z, yaw])."""
    coefficients = {k: [] for k in ("x", "y", "z", "yaw")}
    for p0, p1, T in zip(points[:-1], points[1:], times, strict=True):
        for i, key in enumerate(("x", "y", "z", "yaw")):
            d = p1[i] - p0[i]
            coefficients[key].append(
                [p0[i], 0.0, 0.0, 10 * d / T**3, -15 * d / T**4, 6 * d / T**5, 0.0, 0.0]
            )
    return {"order": 7, "segment_times_s": list(times), "coefficients": coefficients}


@pytest.fixture
def quintic_traj():
    """Factory: ``quintic_traj(points, times) -> traj.json dict``."""
    return _quintic_traj


@pytest.fixture
def traj_file(tmp_path):
    data = _quintic_traj([[0, 0, 1, 0], [3, 2, 2, 0.5], [5, 5, 3, 1.0]], [6.0, 8.0])
    path = tmp_path / "traj.json"
    path.write_text(json.dumps(data))
    return path
