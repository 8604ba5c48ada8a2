"""Vehicle parameters, actuator limits and named tolerances of the control room.

Every number cites its source: *paper* is Zhu, Gao, Li, Li, Actuators 2025, 14(5), 211, §4;
*ours* is a decision of this room, explained where it is made and in ``docs/control.md``.

Limits. The paper's Simulink model states no actuator limits, so :data:`PAPER_QUADROTOR` has
none beyond F ≥ 0 (rotors only push). :func:`with_limits` gives the two named sets the
command line offers: ``none`` (the paper's case) and ``realistic`` (thrust-to-weight
:data:`REALISTIC_THRUST_TO_WEIGHT`, tilt :data:`REALISTIC_MAX_TILT_RAD`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

__all__ = [
    "DIVERGENCE_POSITION_ERROR_M",
    "DIVERGENCE_TILT_RAD",
    "LIMITS",
    "LIMIT_TOLERANCE",
    "MIN_VERTICAL_ACCEL_MPS2",
    "PAPER_QUADROTOR",
    "REALISTIC_MAX_TILT_RAD",
    "REALISTIC_THRUST_TO_WEIGHT",
    "QuadrotorParams",
    "UnknownLimitsError",
    "with_limits",
]

#: A run is *diverged* once |roll| or |pitch| exceeds this (ours: 85 deg; the Euler-angle model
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
    max_tilt_rad : float
        Largest tilt of the commanded thrust direction, rad, in (0, π/2). The controllers
        apply it to their commanded acceleration (:func:`~uavbench.control.flatness.limit_tilt`)
        as an autopilot's tilt limit does; ``inf`` (default): none, as in the paper.
    """

    mass_kg: float = 1.12
    inertia_kgm2: tuple[float, float, float] = (0.01, 0.0082, 0.0148)
    gravity_mps2: float = 9.81
    min_thrust_n: float = 0.0
    max_thrust_n: float = math.inf
    max_torque_nm: float = math.inf
    max_tilt_rad: float = math.inf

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
        if not (0 < self.max_tilt_rad < math.pi / 2 or self.max_tilt_rad == math.inf):
            raise ValueError(f"max_tilt_rad must be in (0, pi/2) or inf, got {self.max_tilt_rad}")
        object.__setattr__(self, "inertia_kgm2", tuple(float(i) for i in self.inertia_kgm2))

    @property
    def hover_thrust_n(self) -> float:
        """m·g, N."""
        return self.mass_kg * self.gravity_mps2

    @property
    def has_limits(self) -> bool:
        """True when any limit other than F ≥ 0 is finite."""
        return bool(
            math.isfinite(self.max_thrust_n)
            or math.isfinite(self.max_torque_nm)
            or math.isfinite(self.max_tilt_rad)
            or self.min_thrust_n > 0
        )

    def limits_dict(self) -> dict[str, float | None]:
        """The limits as recorded in ``metrics.json`` (None where there is no limit)."""

        def fin(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        hover = self.hover_thrust_n
        return {
            "min_thrust_n": float(self.min_thrust_n),
            "max_thrust_n": fin(self.max_thrust_n),
            "thrust_to_weight": fin(self.max_thrust_n / hover) if hover > 0 else None,
            "max_torque_nm": fin(self.max_torque_nm),
            "max_tilt_deg": fin(math.degrees(self.max_tilt_rad)),
        }


#: The paper's quadrotor (§4), no actuator limits other than F ≥ 0.
PAPER_QUADROTOR = QuadrotorParams()

#: Thrust-to-weight ratio of the ``realistic`` limits (ours): the floor that autopilot
#: developers require for attitude authority (below 2, ArduCopter gives up altitude to keep
#: attitude) and the low end of the 2-3 of camera and heavy-lift multirotors in this mass
#: class. 2.0 x 1.12 kg x 9.81 = 21.97 N.
REALISTIC_THRUST_TO_WEIGHT = 2.0
#: Largest tilt of the ``realistic`` limits, rad (ours): PX4's stock position-control tilt
#: limit (MPC_TILTMAX_AIR = 45 deg).
REALISTIC_MAX_TILT_RAD = math.radians(45.0)
#: Names accepted by :func:`with_limits` (and ``uavbench track --limits``).
LIMITS = ("none", "realistic")


class UnknownLimitsError(ValueError):
    """A limits name that :func:`with_limits` does not know."""


def with_limits(name: str, params: QuadrotorParams = PAPER_QUADROTOR) -> QuadrotorParams:
    """``params`` with the named limits set.

    Parameters
    ----------
    name : {"none", "realistic"}
        ``none``: the paper's case (no limits besides F ≥ 0). ``realistic``: thrust at most
        :data:`REALISTIC_THRUST_TO_WEIGHT` × m g, commanded tilt at most
        :data:`REALISTIC_MAX_TILT_RAD`; torque stays unlimited (the paper gives neither the
        arm length nor the rotor drag coefficient that would bound it; the torques flown are
        recorded instead).
    params : QuadrotorParams
        The vehicle (mass, inertia, g are kept).

    Returns
    -------
    QuadrotorParams

    Raises
    ------
    UnknownLimitsError
    """
    if name == "none":
        return replace(
            params, min_thrust_n=0.0, max_thrust_n=math.inf, max_torque_nm=math.inf,
            max_tilt_rad=math.inf,
        )  # fmt: skip
    if name == "realistic":
        return replace(
            params,
            min_thrust_n=0.0,
            max_thrust_n=REALISTIC_THRUST_TO_WEIGHT * params.hover_thrust_n,
            max_torque_nm=math.inf,
            max_tilt_rad=REALISTIC_MAX_TILT_RAD,
        )
    raise UnknownLimitsError(f"limits {name!r}: must be one of {', '.join(LIMITS)}")
