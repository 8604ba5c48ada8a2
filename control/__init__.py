"""Control room: quadrotor dynamics, prescribed-time and baseline controllers, tracking.

Paper §2, §3.3, §4 (Zhu et al., Actuators 2025); the decisions and their measurements are in
``docs/control.md``. See README.md in this folder.
Tracks any reference with ``duration`` and ``evaluate(t, order)``; never imports the
trajectory room (``traj.json`` is read by :func:`load_reference`).
"""

from .base import Command, Controller
from .baseline import BaselineGains, GeometricController
from .disturbance import PaperDisturbance
from .dynamics import (
    coriolis_matrix,
    euler_rate_matrix,
    inertia_matrix,
    quadrotor_dynamics,
    rotation_matrix,
    rotational_kinetic_energy,
    scalar_inertia_coriolis,
    scalar_params,
    scalar_rhs,
)
from .params import PAPER_QUADROTOR, QuadrotorParams
from .prescribed import PrescribedTimeController, PrescribedTimeGains
from .reference import LissajousReference, PolynomialReference, load_reference
from .registry import UnknownControllerError, known_controllers, make_controller
from .simulate import TrackingResult, TrackingStatus, simulate
from .timescale import PrescribedTimeScale

__all__ = [
    "PAPER_QUADROTOR",
    "BaselineGains",
    "Command",
    "Controller",
    "GeometricController",
    "LissajousReference",
    "PaperDisturbance",
    "PolynomialReference",
    "PrescribedTimeController",
    "PrescribedTimeGains",
    "PrescribedTimeScale",
    "QuadrotorParams",
    "TrackingResult",
    "TrackingStatus",
    "UnknownControllerError",
    "coriolis_matrix",
    "euler_rate_matrix",
    "inertia_matrix",
    "known_controllers",
    "load_reference",
    "make_controller",
    "quadrotor_dynamics",
    "rotation_matrix",
    "rotational_kinetic_energy",
    "scalar_inertia_coriolis",
    "scalar_params",
    "scalar_rhs",
    "simulate",
]
