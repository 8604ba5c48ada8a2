"""The controller contract: ``controller(t, state, reference) -> Command``.

- ``t``: time, s.
- ``state``: the measurement, a sequence of 15 floats: the 12-state of
  :mod:`uavbench.control.dynamics`, then the measured non-thrust specific force f_ext (3,) m/s²
  (accelerometer reading minus the commanded thrust's share; equals d_p/m). Controllers may
  read only the first 12; the simulator always passes 15.
- ``reference``: the flat outputs and their derivatives at ``t``, shape (5, 4): row k holds
  the k-th time derivative of (x, y, z, ψ) (RotorPy passes its ``flat_output`` the same way).
  The simulator samples the reference once on its time grid and passes the rows as lists.

A controller holds only its parameters (no state that changes between calls), so a call is
a pure function of its arguments.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol

__all__ = ["LIMIT_TILT", "LIMIT_VERTICAL_ACCEL", "Command", "Controller"]

#: Names of the limits a controller applies itself (``Command.limit``).
LIMIT_TILT = "tilt"
LIMIT_VERTICAL_ACCEL = "vertical_accel"


class Command(NamedTuple):
    """One control command.

    Attributes
    ----------
    thrust_n : float
        Total thrust F, N (before the simulator applies limits).
    torque_nm : tuple of 3 float
        Generalised torque τ conjugate to (φ, θ, ψ), N·m.
    attitude_d_rad : tuple of 3 float
        Desired attitude (φ_d, θ_d, ψ_d) the controller steered to, rad (logged).
    saturated : bool
        True when the controller itself had to clamp its demand.
    limit : str
        Which of the controller's own limits clamped it, when ``saturated``: ``"tilt"``
        (the commanded tilt beyond ``params.max_tilt_rad``), ``"vertical_accel"`` (a
        commanded vertical acceleration below
        :data:`~uavbench.control.params.MIN_VERTICAL_ACCEL_MPS2`: the vehicle would have to
        push downwards), or both joined by ``"+"``. Empty otherwise; a controller that sets
        ``saturated`` without naming a limit is recorded under ``"controller"``.
    """

    thrust_n: float
    torque_nm: tuple[float, float, float]
    attitude_d_rad: tuple[float, float, float]
    saturated: bool = False
    limit: str = ""


class Controller(Protocol):
    """Anything callable as ``controller(t, state, reference) -> Command``."""

    def __call__(
        self, t: float, state: Sequence[float], reference: Sequence[Sequence[float]]
    ) -> Command: ...
