"""A controller plug-in: uavbench's geometric baseline with stiffer, critically damped gains.

A controller factory is called as ``factory(params=QuadrotorParams, **options)`` and returns
``controller(t, state, reference) -> Command`` (see ``uavbench.control.base``).
"""

from __future__ import annotations

from uavbench.control.baseline import BaselineGains, GeometricController
from uavbench.control.params import PAPER_QUADROTOR, QuadrotorParams

__all__ = ["stiff_geometric"]

#: Position gains: s² + 4 s + 4 = (s + 2)², a critically damped double pole at -2 rad/s
#: (uavbench's baseline has k_p = 2 s⁻², k_d = 2.5 s⁻¹).
STIFF_KP_PER_S2 = 4.0
STIFF_KD_PER_S = 4.0


def stiff_geometric(
    params: QuadrotorParams = PAPER_QUADROTOR,
    kp_pos: float = STIFF_KP_PER_S2,
    kd_pos: float = STIFF_KD_PER_S,
) -> GeometricController:
    """The geometric PD + SO(3) controller with position gains ``kp_pos`` (1/s²), ``kd_pos`` (1/s).

    Parameters
    ----------
    params : QuadrotorParams
        The vehicle (mass, inertia, gravity).
    kp_pos : float
        Position stiffness, 1/s².
    kd_pos : float
        Position damping, 1/s.
    """
    gains = BaselineGains(kp_pos=kp_pos, kd_pos=kd_pos)
    return GeometricController(params=params, gains=gains, name="example_stiff")
