"""The paper's cost matrices, and the piecewise polynomials the room builds.

Evaluation (:class:`PiecewisePolynomial`, :class:`Trajectory`) lives in the shared core,
:mod:`uavbench.core.polynomial`, so that the control room evaluates exactly what this room
wrote; it is re-exported here for the room's own modules.
"""

from __future__ import annotations

import numpy as np

from ..core.polynomial import (
    PiecewisePolynomial,
    Trajectory,
    derivative_matrix,
    falling_factorial,
)

__all__ = [
    "PiecewisePolynomial",
    "Trajectory",
    "cost_matrix",
    "derivative_matrix",
    "falling_factorial",
]


def cost_matrix(order: int, r: int, T: float = 1.0) -> np.ndarray:
    """The paper's Q matrix for ``int_0^T (p^(r)(tau))^2 dtau = c^T Q c`` (eqs. 12, 15).

    ``Q[l, q] = l! q! / ((l-r)! (q-r)!) * T^(l+q-2r+1) / (l+q-2r+1)`` for ``l, q >= r``
    (zero otherwise), indices from 0, ``c`` ascending coefficients in local time ``tau``.
    With ``r = 4`` this is ``Q_snap`` (exponent ``l+q-7``), with ``r = 3`` ``Q_jerk``
    (``l+q-5``). The paper writes ``t_i^e - t_{i-1}^e`` in global time; we use local time,
    so it is ``T_i^e``.

    Parameters
    ----------
    order : int
        Polynomial order ``n``.
    r : int
        Derivative order (3 jerk, 4 snap).
    T : float
        Segment duration, s.
    """
    n1 = order + 1
    Q = np.zeros((n1, n1))
    for l in range(r, n1):
        for q in range(r, n1):
            e = l + q - 2 * r + 1
            Q[l, q] = falling_factorial(l, r) * falling_factorial(q, r) * T**e / e
    return Q
