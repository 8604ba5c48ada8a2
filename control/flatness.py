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

A tilt limit (:func:`limit_tilt`) acts on u_a before (19-20): the horizontal part is scaled
into the cone ‖u_h‖ ≤ tan(θ_max) u_a3, keeping the vertical part (what autopilots do: the
vehicle keeps its altitude and gives up horizontal acceleration), with the derivatives of
the scaled vector, again in closed form.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["desired_roll_pitch", "limit_tilt"]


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


def limit_tilt(
    ua: Sequence[float],
    ua_dot: Sequence[float],
    ua_ddot: Sequence[float],
    max_tilt_rad: float,
) -> tuple[list[float], list[float], list[float], bool]:
    """Scale the horizontal part of u_a into the tilt cone, with exact derivatives.

    The tilt of the thrust direction u_a/‖u_a‖ is atan(‖u_h‖ / u_a3), u_h = (u_a1, u_a2).
    Where it exceeds ``max_tilt_rad``, u_h becomes s·u_h with s = tan(θ_max) u_a3 / ‖u_h‖
    (u_a3 unchanged), and u̇_a, ü_a become the derivatives of that vector (the scaling is
    differentiated as a function of time along u_a, u̇_a, ü_a).

    Parameters
    ----------
    ua, ua_dot, ua_ddot : sequence of 3 float
        Commanded acceleration (m/s²) and its first two derivatives (m/s³, m/s⁴); u_a3 > 0.
    max_tilt_rad : float
        Largest tilt, rad, in (0, π/2); ``inf`` means no limit.

    Returns
    -------
    ua, ua_dot, ua_ddot : lists of 3 float
        The limited vector and its derivatives (the inputs, copied, when within the cone).
    limited : bool
        True when the cone was applied.
    """
    u, ud, udd = list(ua), list(ua_dot), list(ua_ddot)
    if not max_tilt_rad < math.pi / 2:
        return u, ud, udd, False
    c = math.tan(max_tilt_rad)
    r = math.hypot(u[0], u[1])
    if r <= c * u[2]:
        return u, ud, udd, False
    r1 = (u[0] * ud[0] + u[1] * ud[1]) / r
    r2 = (ud[0] * ud[0] + ud[1] * ud[1] + u[0] * udd[0] + u[1] * udd[1] - r1 * r1) / r
    # s = c u3 / r and its derivatives (quotient rule)
    s0 = c * u[2] / r
    s1 = (c * ud[2] - s0 * r1) / r
    s2 = (c * udd[2] - 2.0 * s1 * r1 - s0 * r2) / r
    for i in (0, 1):
        u[i], ud[i], udd[i] = (
            u[i] * s0,
            ud[i] * s0 + u[i] * s1,
            udd[i] * s0 + 2.0 * ud[i] * s1 + u[i] * s2,
        )
    return u, ud, udd, True
