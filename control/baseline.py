"""Baseline: PD position loop and geometric SO(3) attitude loop (Lee, Leok, McClamroch 2010).

The comparison controller on the same dynamics. It shares only the desired-attitude
construction with the prescribed-time law (paper eqs. 19-20, so both steer to the same kind of
Θ_d); everything else is the standard geometric tracking controller, as in RotorPy's
``SE3Control``:

    u_a = g z_I + Ẍ_d - k_p e - k_d ė                     (m/s²)
    F   = m u_a · R(Θ) e3                                (projection on the body axis)
    R_d = R(φ_d, θ_d, ψ_d)
    e_R = ½ vee(R_dᵀ R - Rᵀ R_d),   e_Ω = Ω - Rᵀ R_d Ω_d   (Ω = W(Θ) Θ̇, body rates)
    M   = I (-k_R e_R - k_Ω e_Ω) + Ω × I Ω                (body torque)
    τ   = W(Θ)ᵀ M                                         (generalised torque of the model)

The desired body rate Ω_d = W(Θ_d) Θ̇_d,ff is fed forward from the reference alone (Θ̇_d,ff
from eqs. 19-20 differentiated with the reference's jerk, as in Mellinger & Kumar 2011); the
motion of Θ_d caused by the feedback is not, and Ω̇_d is not fed forward either: what makes it
a baseline. A tilt limit (``params.max_tilt_rad``) scales the horizontal part of u_a into
the tilt cone (:func:`~uavbench.control.flatness.limit_tilt`) before Θ_d is formed.

Gains (ours; no source gives gains for this vehicle): position k_p = 2 s⁻², k_d = 2.5 s⁻¹
(poles -1.25 ± 0.66i: the error decays like e^(-1.25 t), about 1 % of an initial offset left
after 5 s, so this baseline converges, but not within the paper's T = 5 s); attitude
k_R = 100 s⁻², k_Ω = 20 s⁻¹ (critically damped, 10 rad/s). A stiffer PD would converge by T
too: the comparison is against this tuning, not against PD control in general.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

from .base import LIMIT_TILT, LIMIT_VERTICAL_ACCEL, Command
from .flatness import desired_roll_pitch, limit_tilt
from .params import MIN_VERTICAL_ACCEL_MPS2, PAPER_QUADROTOR, QuadrotorParams

__all__ = ["BaselineGains", "GeometricController"]

_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BaselineGains:
    """Gains of :class:`GeometricController` (ours, see the module docstring).

    Attributes
    ----------
    kp_pos : float
        Position stiffness, 1/s².
    kd_pos : float
        Position damping, 1/s.
    k_rot : float
        Attitude stiffness (scaled by the inertia), 1/s².
    k_omega : float
        Body-rate damping (scaled by the inertia), 1/s.
    """

    kp_pos: float = 2.0
    kd_pos: float = 2.5
    k_rot: float = 100.0
    k_omega: float = 20.0

    def __post_init__(self) -> None:
        for name in ("kp_pos", "kd_pos", "k_rot", "k_omega"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{name} must be positive and finite, got {v}")


def _rot(sf: float, cf: float, st: float, ct: float, sp: float, cp: float) -> tuple:
    return (
        (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
        (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
        (-st, ct * sf, ct * cf),
    )


@dataclass(frozen=True)
class GeometricController:
    """PD + SO(3) baseline controller; ``controller(t, state, reference) -> Command``.

    Parameters
    ----------
    params : QuadrotorParams
    gains : BaselineGains
    """

    params: QuadrotorParams = PAPER_QUADROTOR
    gains: BaselineGains = field(default_factory=BaselineGains)
    name: str = "baseline"

    def describe(self) -> dict:
        """What ``metrics.json`` records of this controller: its law and gains."""
        return {
            "law": "PD position loop and geometric SO(3) attitude loop (Lee et al. 2010)",
            "gains": asdict(self.gains),
        }

    def __call__(
        self, t: float, state: Sequence[float], reference: Sequence[Sequence[float]]
    ) -> Command:
        p, gn = self.params, self.gains
        m, g = p.mass_kg, p.gravity_mps2
        i1, i2, i3 = p.inertia_kgm2
        r0, r1, r2 = reference[0], reference[1], reference[2]
        x = state
        kp, kd = gn.kp_pos, gn.kd_pos
        ua = [r2[i] - kp * (x[i] - r0[i]) - kd * (x[3 + i] - r1[i]) for i in range(3)]
        ua[2] += g
        limits = []
        if ua[2] < MIN_VERTICAL_ACCEL_MPS2:
            ua[2] = MIN_VERTICAL_ACCEL_MPS2
            limits.append(LIMIT_VERTICAL_ACCEL)
        if math.isfinite(p.max_tilt_rad):
            ua, _, _, tilted = limit_tilt(ua, _ZERO3, _ZERO3, p.max_tilt_rad)
            if tilted:
                limits.append(LIMIT_TILT)
        psi_d = r0[3]
        # Θ_d from eqs. (19-20); its rates from the reference's jerk only (feedforward)
        phi_d, theta_d, dphi_d, dtheta_d, _, _ = desired_roll_pitch(
            ua, reference[3][:3], reference[4][:3], psi_d, r1[3], r2[3]
        )
        sfd, cfd = math.sin(phi_d), math.cos(phi_d)
        std, ctd = math.sin(theta_d), math.cos(theta_d)
        rd = _rot(sfd, cfd, std, ctd, math.sin(psi_d), math.cos(psi_d))
        yr = r1[3]
        wd = (dphi_d - std * yr, cfd * dtheta_d + sfd * ctd * yr, -sfd * dtheta_d + cfd * ctd * yr)

        phi, theta, psi = x[6], x[7], x[8]
        dphi, dtheta, dpsi = x[9], x[10], x[11]
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        r = _rot(sf, cf, st, ct, sp, cp)
        thrust = m * (ua[0] * r[0][2] + ua[1] * r[1][2] + ua[2] * r[2][2])

        # E = Rᵀ R_d (columns of R dotted with columns of R_d); e_R = ½ vee(Eᵀ - E)
        (ra, rb, rc), (rd_, re, rf), (rg, rh, ri) = r
        (da, db, dc), (dd, de, df), (dg, dh, di) = rd
        e00, e01, e02 = (
            ra * da + rd_ * dd + rg * dg,
            ra * db + rd_ * de + rg * dh,
            ra * dc + rd_ * df + rg * di,
        )
        e10, e11, e12 = (
            rb * da + re * dd + rh * dg,
            rb * db + re * de + rh * dh,
            rb * dc + re * df + rh * di,
        )
        e20, e21, e22 = (
            rc * da + rf * dd + ri * dg,
            rc * db + rf * de + ri * dh,
            rc * dc + rf * df + ri * di,
        )
        er = (0.5 * (e12 - e21), 0.5 * (e20 - e02), 0.5 * (e01 - e10))
        # body rates Ω = W Θ̇; e_Ω = Ω - E Ω_d
        w = (dphi - st * dpsi, cf * dtheta + sf * ct * dpsi, -sf * dtheta + cf * ct * dpsi)
        eo = (
            w[0] - (e00 * wd[0] + e01 * wd[1] + e02 * wd[2]),
            w[1] - (e10 * wd[0] + e11 * wd[1] + e12 * wd[2]),
            w[2] - (e20 * wd[0] + e21 * wd[1] + e22 * wd[2]),
        )
        kr, ko = gn.k_rot, gn.k_omega
        iw = (i1 * w[0], i2 * w[1], i3 * w[2])
        mb = (
            i1 * (-kr * er[0] - ko * eo[0]) + (w[1] * iw[2] - w[2] * iw[1]),
            i2 * (-kr * er[1] - ko * eo[1]) + (w[2] * iw[0] - w[0] * iw[2]),
            i3 * (-kr * er[2] - ko * eo[2]) + (w[0] * iw[1] - w[1] * iw[0]),
        )
        # τ = Wᵀ M, W = [[1, 0, -sθ], [0, cφ, sφ cθ], [0, -sφ, cφ cθ]]
        tau = (
            mb[0],
            cf * mb[1] - sf * mb[2],
            -st * mb[0] + sf * ct * mb[1] + cf * ct * mb[2],
        )
        return Command(thrust, tau, (phi_d, theta_d, psi_d), bool(limits), "+".join(limits))
