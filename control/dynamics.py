"""Quadrotor rigid-body dynamics of the paper (§2, eqs. 1-2) as pure functions.

State and input layout (python-control style ``f(t, x, u, params)``):

- ``x`` (12,): position X = (x, y, z) m, velocity Ẋ m/s, Euler angles Θ = (φ, θ, ψ) rad
  (roll, pitch, yaw; Z-Y-X convention), Euler-angle rates Θ̇ rad/s.
- ``u`` (4,) or (10,): total thrust F (N), generalised torque τ (3,) N·m, and optionally the
  exogenous disturbances d_p (3,) N and d_a (3,) N·m (disturbances are extra inputs, as in
  python-control).

Model::

    m Ẍ + m g z_I = R(Θ) [0, 0, F]ᵀ + d_p
    J(Θ) Θ̈ + C(Θ, Θ̇) Θ̇ = τ + d_a

R(Θ) = R_z(ψ) R_y(θ) R_x(φ) is the paper's matrix (entries b_ij of §2, with the minus signs the
text extraction lost restored). J(Θ) = W(Θ)ᵀ I W(Θ), where ω = W(Θ) Θ̇ maps Euler rates to
body rates, W = [[1, 0, -sθ], [0, cφ, sφ cθ], [0, -sφ, cφ cθ]]. Its entries are the paper's
(J11 = I11, J22 = I22 c²φ + I33 s²φ, J23 = (I22 - I33) cφ sφ cθ,
J33 = I11 s²θ + I22 s²φ c²θ + I33 c²φ c²θ) except that J13 = -I11 sθ: the printed
"J13 = I11 Sθ" lost its minus sign (with +, J would not be WᵀIW for any Z-Y-X rate map; the
tests check J against the body-frame Newton-Euler equations). τ is therefore the
generalised torque conjugate to Θ; the body torque is M = W⁻ᵀ τ.

Coriolis matrix. The rotational kinetic energy is T = ½ Θ̇ᵀ J(Θ) Θ̇. The Euler-Lagrange
equations d/dt(∂T/∂Θ̇) - ∂T/∂Θ = τ give J Θ̈ + C Θ̇ = τ with the Christoffel form

    C_kj = Σ_i Γ_kij Θ̇_i,   Γ_kij = ½ (∂J_kj/∂Θ_i + ∂J_ki/∂Θ_j - ∂J_ij/∂Θ_k),

i.e. C = ½ (J̇ + M - Mᵀ) with column j of M equal to (∂J/∂Θ_j) Θ̇. This choice makes
J̇ - 2C skew-symmetric, so with τ = 0 the energy T is conserved exactly (tested). J does not
depend on ψ, so only ∂J/∂φ and ∂J/∂θ appear.

The scalar core (:func:`scalar_params`, :func:`scalar_inertia_coriolis`, :func:`scalar_rhs`)
is what the simulator integrates and the prescribed-time controller feeds forward: plain
floats, because a 12-state step then costs a few microseconds in CPython against tens with
small numpy arrays. The numpy functions are the readable, testable face of the same model, and
the tests check the two against each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .params import QuadrotorParams

__all__ = [
    "coriolis_matrix",
    "euler_rate_matrix",
    "inertia_matrix",
    "inertia_matrix_derivatives",
    "quadrotor_dynamics",
    "rotation_matrix",
    "rotational_kinetic_energy",
    "scalar_inertia_coriolis",
    "scalar_params",
    "scalar_rhs",
    "thrust_direction",
]


def rotation_matrix(angles: Sequence[float]) -> np.ndarray:
    """Body-to-inertial rotation R(Θ) = R_z(ψ) R_y(θ) R_x(φ) (paper §2).

    Parameters
    ----------
    angles : array_like, shape (3,)
        (φ, θ, ψ), rad.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    phi, theta, psi = (float(a) for a in angles)
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


def thrust_direction(angles: Sequence[float]) -> np.ndarray:
    """Third column of R(Θ): the body z axis in the inertial frame, shape (3,)."""
    return rotation_matrix(angles)[:, 2]


def euler_rate_matrix(angles: Sequence[float]) -> np.ndarray:
    """W(Θ) with body rates ω = W(Θ) Θ̇, shape (3, 3); singular at θ = ±π/2."""
    phi, theta = float(angles[0]), float(angles[1])
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    return np.array([[1.0, 0.0, -st], [0.0, cf, sf * ct], [0.0, -sf, cf * ct]])


def inertia_matrix(angles: Sequence[float], inertia_kgm2: Sequence[float]) -> np.ndarray:
    """The paper's J(Θ) = WᵀIW, kg·m², shape (3, 3) (symmetric; SPD for |θ| < π/2)."""
    i1, i2, i3 = inertia_kgm2
    phi, theta = float(angles[0]), float(angles[1])
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    j13 = -i1 * st
    j22 = i2 * cf * cf + i3 * sf * sf
    j23 = (i2 - i3) * cf * sf * ct
    j33 = i1 * st * st + i2 * sf * sf * ct * ct + i3 * cf * cf * ct * ct
    return np.array([[i1, 0.0, j13], [0.0, j22, j23], [j13, j23, j33]])


def inertia_matrix_derivatives(
    angles: Sequence[float], inertia_kgm2: Sequence[float]
) -> np.ndarray:
    """Partial derivatives ∂J/∂φ, ∂J/∂θ, ∂J/∂ψ (= 0), kg·m²/rad, shape (3, 3, 3), index [k]."""
    i1, i2, i3 = inertia_kgm2
    phi, theta = float(angles[0]), float(angles[1])
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    d = np.zeros((3, 3, 3))
    # ∂/∂φ
    d[0, 1, 1] = 2.0 * (i3 - i2) * sf * cf
    d[0, 1, 2] = d[0, 2, 1] = (i2 - i3) * (cf * cf - sf * sf) * ct
    d[0, 2, 2] = 2.0 * (i2 - i3) * sf * cf * ct * ct
    # ∂/∂θ
    d[1, 0, 2] = d[1, 2, 0] = -i1 * ct
    d[1, 1, 2] = d[1, 2, 1] = -(i2 - i3) * cf * sf * st
    d[1, 2, 2] = 2.0 * st * ct * (i1 - i2 * sf * sf - i3 * cf * cf)
    return d


def coriolis_matrix(
    angles: Sequence[float], rates: Sequence[float], inertia_kgm2: Sequence[float]
) -> np.ndarray:
    """C(Θ, Θ̇) from the Christoffel symbols of J, kg·m²/s, shape (3, 3).

    C = ½ (J̇ + M - Mᵀ), M[:, j] = (∂J/∂Θ_j) Θ̇ (see the module docstring).
    """
    qd = np.asarray(rates, dtype=float)
    dj = inertia_matrix_derivatives(angles, inertia_kgm2)
    jdot = np.einsum("kab,k->ab", dj, qd)
    m = np.einsum("jab,b->aj", dj, qd)
    return 0.5 * (jdot + m - m.T)


def rotational_kinetic_energy(
    angles: Sequence[float], rates: Sequence[float], inertia_kgm2: Sequence[float]
) -> float:
    """T = ½ Θ̇ᵀ J(Θ) Θ̇, J."""
    qd = np.asarray(rates, dtype=float)
    return 0.5 * float(qd @ inertia_matrix(angles, inertia_kgm2) @ qd)


def quadrotor_dynamics(
    t: float, x: Sequence[float], u: Sequence[float], params: QuadrotorParams
) -> np.ndarray:
    """ẋ = f(t, x, u, params) of the paper's model (time-invariant; ``t`` is for the API).

    Parameters
    ----------
    t : float
        Time, s (unused: the model is autonomous; disturbances come in through ``u``).
    x : array_like, shape (12,)
        State (see the module docstring).
    u : array_like, shape (4,) or (10,)
        [F (N), τ (3, N·m)] or [F, τ, d_p (3, N), d_a (3, N·m)]. Limits are not applied here
        (the simulator saturates commands before they reach the plant).
    params : QuadrotorParams

    Returns
    -------
    ndarray, shape (12,)
    """
    xs = [float(v) for v in x]
    us = [float(v) for v in u]
    if len(xs) != 12:
        raise ValueError(f"x must have 12 entries, got {len(xs)}")
    if len(us) == 4:
        us += [0.0] * 6
    elif len(us) != 10:
        raise ValueError(f"u must have 4 or 10 entries, got {len(us)}")
    return np.array(scalar_rhs(xs, us, scalar_params(params)))


def scalar_params(params: QuadrotorParams) -> tuple[float, float, float, float, float]:
    """The model constants as plain floats, in the order :func:`scalar_rhs` takes them.

    Parameters
    ----------
    params : QuadrotorParams

    Returns
    -------
    tuple of 5 float
        (m kg, g m/s², I11, I22, I33 kg·m²).
    """
    i1, i2, i3 = params.inertia_kgm2
    return (params.mass_kg, params.gravity_mps2, i1, i2, i3)


def scalar_inertia_coriolis(
    sf: float,
    cf: float,
    st: float,
    ct: float,
    dphi: float,
    dtheta: float,
    dpsi: float,
    i1: float,
    i2: float,
    i3: float,
) -> tuple[float, float, float, float, float, float, float]:
    """J(Θ) and the vector C(Θ, Θ̇) Θ̇ from plain floats (see :func:`inertia_matrix`).

    Parameters
    ----------
    sf, cf, st, ct : float
        sin φ, cos φ, sin θ, cos θ (the callers have them already).
    dphi, dtheta, dpsi : float
        Euler-angle rates Θ̇, rad/s.
    i1, i2, i3 : float
        Principal moments, kg·m².

    Returns
    -------
    j13, j22, j23, j33 : float
        The entries of J(Θ) other than J11 = I11 and J12 = 0, kg·m².
    c0, c1, c2 : float
        C(Θ, Θ̇) Θ̇, N·m (kg·m²/s²).
    """
    sf2, cf2, ct2 = sf * sf, cf * cf, ct * ct
    j13 = -i1 * st
    j22 = i2 * cf2 + i3 * sf2
    j23 = (i2 - i3) * cf * sf * ct
    j33 = i1 * st * st + i2 * sf2 * ct2 + i3 * cf2 * ct2
    # nonzero entries of ∂J/∂φ (f..) and ∂J/∂θ (t..)
    f22 = 2.0 * (i3 - i2) * sf * cf
    f23 = (i2 - i3) * (cf2 - sf2) * ct
    f33 = 2.0 * (i2 - i3) * sf * cf * ct2
    t13 = -i1 * ct
    t23 = -(i2 - i3) * cf * sf * st
    t33 = 2.0 * st * ct * (i1 - i2 * sf2 - i3 * cf2)
    # C Θ̇ = J̇ Θ̇ - ½ [Θ̇ᵀ (∂J/∂Θ_k) Θ̇]_k
    d13 = dtheta * t13
    d22 = dphi * f22
    d23 = dphi * f23 + dtheta * t23
    d33 = dphi * f33 + dtheta * t33
    c0 = d13 * dpsi - 0.5 * (f22 * dtheta * dtheta + 2.0 * f23 * dtheta * dpsi + f33 * dpsi * dpsi)
    c1 = (
        d22 * dtheta
        + d23 * dpsi
        - 0.5 * (2.0 * t13 * dphi * dpsi + 2.0 * t23 * dtheta * dpsi + t33 * dpsi * dpsi)
    )
    c2 = d13 * dphi + d23 * dtheta + d33 * dpsi
    return j13, j22, j23, j33, c0, c1, c2


def scalar_rhs(x: list[float], u: list[float], p: tuple[float, ...]) -> list[float]:
    """ẋ of :func:`quadrotor_dynamics` on plain floats (the simulator's inner loop).

    Parameters
    ----------
    x : list of 12 float
        State (module docstring).
    u : list of 10 float
        [F N, τ (3) N·m, d_p (3) N, d_a (3) N·m]; no limits are applied.
    p : tuple of 5 float
        :func:`scalar_params` of the vehicle.

    Returns
    -------
    list of 12 float
    """
    m, g, i1, i2, i3 = p
    f = u[0]
    phi, theta, psi = x[6], x[7], x[8]
    dphi, dtheta, dpsi = x[9], x[10], x[11]
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    fm = f / m
    ax = fm * (cp * st * cf + sp * sf) + u[4] / m
    ay = fm * (sp * st * cf - cp * sf) + u[5] / m
    az = fm * (ct * cf) - g + u[6] / m

    j13, j22, j23, j33, c0, c1, c2 = scalar_inertia_coriolis(
        sf, cf, st, ct, dphi, dtheta, dpsi, i1, i2, i3
    )
    r0 = u[1] + u[7] - c0
    r1 = u[2] + u[8] - c1
    r2 = u[3] + u[9] - c2
    # J Θ̈ = r by the symmetric adjugate (J12 = 0)
    a11 = j22 * j33 - j23 * j23
    a12 = j13 * j23
    a13 = -j13 * j22
    a22 = i1 * j33 - j13 * j13
    a23 = -i1 * j23
    a33 = i1 * j22
    det = i1 * a11 + j13 * a13
    return [
        x[3],
        x[4],
        x[5],
        ax,
        ay,
        az,
        dphi,
        dtheta,
        dpsi,
        (a11 * r0 + a12 * r1 + a13 * r2) / det,
        (a12 * r0 + a22 * r1 + a23 * r2) / det,
        (a13 * r0 + a23 * r1 + a33 * r2) / det,
    ]
