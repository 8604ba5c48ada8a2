"""Vehicle parameters, actuator limits and named tolerances of the control room.

Every number cites its source: *paper* is Zhu, Gao, Li, Li, Actuators 2025, 14(5), 211, §4;
*SPEC* is ``shared/SPEC.md`` §6; *ours* is a decision of this room, explained where it is made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "DIVERGENCE_POSITION_ERROR_M",
    "DIVERGENCE_TILT_RAD",
    "LIMIT_TOLERANCE",
    "MIN_VERTICAL_ACCEL_MPS2",
    "PAPER_QUADROTOR",
    "QuadrotorParams",
]

#: A run is *diverged* once |roll| or |pitch| exceeds this (ours: 80 deg; the Euler-angle model
#: is singular at pitch = ±90 deg, where J(Θ) loses rank).
DIVERGENCE_TILT_RAD = math.radians(85.0)
#: A run is *diverged* once the position error exceeds this (ours).
DIVERGENCE_POSITION_ERROR_M = 100.0
#: Relative slack before a command counts as clipped by a limit (ours; absorbs round-off).
LIMIT_TOLERANCE = 1e-9
#: The desired-attitude formulas (paper eqs. 19-20) need an upward commanded acceleration;
#: below this floor the command is clamped and the step counts as saturated (ours).
MIN_VERTICAL_ACCEL_MPS2 = 0.05


@dataclass(frozen=True)
class QuadrotorParams:
    """Rigid-body quadrotor of the paper's model (eqs. 1-2) with optional actuator limits.

    Attributes
    ----------
    mass_kg : float
        Total mass m (paper §4: 1.12 kg).
    inertia_kgm2 : tuple of 3 float
        Principal moments (I11, I22, I33) (paper §4: 0.01, 0.0082, 0.0148 kg·m²).
    gravity_mps2 : float
        g (paper §4: 9.81 m/s²). Set to 0 for the energy-conservation test.
    min_thrust_n, max_thrust_n : float
        Range of the total thrust F (ours: rotors only push, F ≥ 0; no upper limit by
        default since the paper states none).
    max_torque_nm : float
        Bound on each component of the generalised torque τ (paper's τ, conjugate to the
        Euler angles). ``inf`` (default): no limit, as in the paper.
    """

    mass_kg: float = 1.12
    inertia_kgm2: tuple[float, float, float] = (0.01, 0.0082, 0.0148)
    gravity_mps2: float = 9.81
    min_thrust_n: float = 0.0
    max_thrust_n: float = math.inf
    max_torque_nm: float = math.inf

    def __post_init__(self) -> None:
        if not (self.mass_kg > 0 and math.isfinite(self.mass_kg)):
            raise ValueError(f"mass_kg must be positive and finite, got {self.mass_kg}")
        if len(self.inertia_kgm2) != 3 or not all(
            i > 0 and math.isfinite(i) for i in self.inertia_kgm2
        ):
            raise ValueError(f"inertia_kgm2 must be 3 positive numbers, got {self.inertia_kgm2}")
        if not (self.gravity_mps2 >= 0 and math.isfinite(self.gravity_mps2)):
            raise ValueError(f"gravity_mps2 must be >= 0, got {self.gravity_mps2}")
        if not (0 <= self.min_thrust_n < self.max_thrust_n):
            raise ValueError(
                f"need 0 <= min_thrust_n < max_thrust_n, got {self.min_thrust_n}, "
                f"{self.max_thrust_n}"
            )
        if not self.max_torque_nm > 0:
            raise ValueError(f"max_torque_nm must be positive, got {self.max_torque_nm}")
        object.__setattr__(self, "inertia_kgm2", tuple(float(i) for i in self.inertia_kgm2))

    @property
    def hover_thrust_n(self) -> float:
        """m·g, N."""
        return self.mass_kg * self.gravity_mps2


#: The paper's quadrotor (§4), no actuator limits other than F ≥ 0.
PAPER_QUADROTOR = QuadrotorParams()
