"""Trajectory generation: planned path -> smooth, validated, time-parameterised trajectory.

Paper §3.2 (adaptive distance interpolation + hybrid jerk/snap QP). ``docs/trajectory.md``
records every decision where the paper is silent; ``trajectory/README.md`` lists the
modules, the output formats and how to extend the room.
"""

from .files import load_trajectory, write_samples_csv
from .generate import TrajectoryConfig, TrajectoryResult, generate_trajectory, solve_trajectory
from .interpolation import InterpolationParams, adaptive_control_points, waypoint_yaw
from .obstacles import CylinderSet, Environment
from .polynomial import PiecewisePolynomial, Trajectory
from .qp import QPParams, QPStatus
from .timing import TimingParams
from .validation import TrajectoryStatus, VehicleLimits, validate

__all__ = [
    "CylinderSet",
    "Environment",
    "InterpolationParams",
    "PiecewisePolynomial",
    "QPParams",
    "QPStatus",
    "TimingParams",
    "Trajectory",
    "TrajectoryConfig",
    "TrajectoryResult",
    "TrajectoryStatus",
    "VehicleLimits",
    "adaptive_control_points",
    "generate_trajectory",
    "load_trajectory",
    "solve_trajectory",
    "validate",
    "waypoint_yaw",
    "write_samples_csv",
]
