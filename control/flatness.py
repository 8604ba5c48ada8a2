"""Desired roll and pitch from the commanded force and yaw (paper eqs. 19-20), with derivatives.

With the commanded acceleration u_a = u / m (m/s²) and the desired yaw ψ_d (symbols restored)::

    φ_d = arcsin((u_a1 sin ψ_d - u_a2 cos ψ_d) / ‖u_a‖)        (19)
    θ_d = arctan((u_a1 cos ψ_d + u_a2 sin ψ_d) / u_a3)          (20)

These invert u_a = (F/m) R(Θ_d) e3 exactly when u_a3 > 0 (R e3 = (cψ sθ cφ + sψ sφ,
sψ sθ cφ - cψ sφ, cθ cφ)). θ_d is computed with atan2, identical to (20) for u_a3 > 0.

The attitude law needs Θ̇_d and Θ̈_d. They are computed analytically by the chain rule from
(u_a, u̇_a, ü_a) and (ψ_d, ψ̇_d, ψ̈_d); the callers obtain u̇_a and ü_a analytically too (the
prescribed-time controller differentiates its own position law along the measured state), so
no finite differences or filters are involved.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["desired_roll_pitch"]


def desired_roll_pitch(
    ua: Sequence[float],
    ua_dot: Sequence[float],
    ua_ddot: Sequence[float],
    psi: float,
    psi_dot: float,
    psi_ddot: float,
) -> tuple[float, float, float, float, float, float]:
    """Desired roll and pitch (eqs. 19-20) and their first two time derivatives.

    Parameters
    ----------
    ua, ua_dot, ua_ddot : sequence of 3 float
        Commanded acceleration u/m (m/s²) and its first two time derivatives (m/s³, m/s⁴).
        Requires ‖u_a‖ > 0 and |φ_d| < π/2.
    psi, psi_dot, psi_ddot : float
        Desired yaw (rad) and its derivatives (rad/s, rad/s²).

    Returns
    -------
    phi, theta, phi_dot, theta_dot, phi_ddot, theta_ddot : float
        rad, rad/s, rad/s².
    """
    a1, a2, a3 = ua
    b1, b2, b3 = ua_dot
    c1, c2, c3 = ua_ddot
    sp, cp = math.sin(psi), math.cos(psi)
    # derivatives of sin ψ, cos ψ
    sp1, cp1 = cp * psi_dot, -sp * psi_dot
    w2 = psi_dot * psi_dot
    sp2 = -sp * w2 + cp * psi_ddot
    cp2 = -cp * w2 - sp * psi_ddot
    # n1 = a1 sψ - a2 cψ,  n2 = a1 cψ + a2 sψ
    n1 = a1 * sp - a2 * cp
    n1d = b1 * sp + a1 * sp1 - b2 * cp - a2 * cp1
    n1dd = c1 * sp + 2.0 * b1 * sp1 + a1 * sp2 - c2 * cp - 2.0 * b2 * cp1 - a2 * cp2
    n2 = a1 * cp + a2 * sp
    n2d = b1 * cp + a1 * cp1 + b2 * sp + a2 * sp1
    n2dd = c1 * cp + 2.0 * b1 * cp1 + a1 * cp2 + c2 * sp + 2.0 * b2 * sp1 + a2 * sp2
    # N = ‖u_a‖
    sq = a1 * a1 + a2 * a2 + a3 * a3
    nrm = math.sqrt(sq)
    sqd = 2.0 * (a1 * b1 + a2 * b2 + a3 * b3)
    sqdd = 2.0 * (b1 * b1 + b2 * b2 + b3 * b3 + a1 * c1 + a2 * c2 + a3 * c3)
    nd = sqd / (2.0 * nrm)
    ndd = (sqdd - 2.0 * nd * nd) / (2.0 * nrm)
    # φ = asin(s), s = n1 / N
    s = n1 / nrm
    sd = (n1d - s * nd) / nrm
    sdd = (n1dd - 2.0 * sd * nd - s * ndd) / nrm
    cphi = math.sqrt(max(1.0 - s * s, 0.0))
    phi = math.asin(max(-1.0, min(1.0, s)))
    phid = sd / cphi
    phidd = (sdd + s * phid * phid) / cphi
    # θ = atan2(n2, a3)
    den = n2 * n2 + a3 * a3
    num = a3 * n2d - n2 * b3
    numd = a3 * n2dd - n2 * c3
    dend = 2.0 * (n2 * n2d + a3 * b3)
    theta = math.atan2(n2, a3)
    thetad = num / den
    thetadd = (numd - thetad * dend) / den
    return phi, theta, phid, thetad, phidd, thetadd
