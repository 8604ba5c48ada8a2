"""The hybrid jerk/snap QP of paper §3.2.2, built in per-segment normalised time.

Decision variables, per axis: the normalised coefficients ``a_ij`` of every segment (see
:mod:`uavbench.core.polynomial`), ``m (n+1)`` of them. The cost is the paper's
``lambda_1 p^T Q_snap p + lambda_2 p^T Q_jerk p`` (eqs. 11-16). In normalised time the
paper's matrices become ``Q_r(T_i) = T_i^(1-2r) D^T Q_r(1) D`` with ``D = diag(T_i^-j)``
mapping ``a`` to ``c``, i.e. ``c^T Q_r(T_i) c = T_i^(1-2r) a^T Q_r(1) a``: every block is
a fixed, well-scaled matrix times one scalar. The whole Hessian is then divided by its
largest entry (the minimiser does not change).

Equality constraints (each row scaled to entries of order one):

- positions: segment ``i`` starts at control point ``i`` and ends at control point ``i+1``;
- rest-to-rest boundary conditions: derivatives ``1..b`` are zero at both ends, ``b`` the
  *boundary order* (default: up to snap where the order and the segment count allow it,
  :func:`boundary_order_for`);
- continuity of derivatives ``1..continuity_order`` at every joint (default 4).

*Decision (where the paper is silent):* continuity up to order 4, not 6, for order 7.
With C^6 joints and rest up to jerk a degree-7 spline has exactly as many equality
constraints as unknowns (``2m + 6(m-1) + 6 = 8m``), so the cost would no longer choose
anything and the hybrid weights would have no effect. C^4 leaves ``2m + 4 - 2b`` degrees
of freedom per axis for the cost (``2m - 4`` at the default ``b = 4``). With ``b <= 3``
the pure minimum-snap optimum is C^6 anyway (its Euler-Lagrange solution), which the
tests check against the square C^6 system. ``continuity_order`` is a parameter.

*Decision:* rest-to-rest up to snap by default (``b = 4``). The controllers' flatness
feed-forward turns snap into angular acceleration: a trajectory that starts or ends with
non-zero snap asks a hovering vehicle for an instantaneous angular acceleration, and the
reference held after the end (position, zero velocity, acceleration and jerk) would carry
a snap that is not the derivative of anything. Where the polynomial order or the number of
segments cannot meet ``b = 4`` the default falls back to the highest order they can meet
(:func:`boundary_order_for`: order 7 with one segment gives 3, order 5 gives 2).

*Decision:* positions are shifted by the mean of the control points before solving (and
back afterwards) so that absolute tolerances act on coordinates of the size of the path,
not of its distance from the origin.

Backends (strategies, chosen by name in :data:`BACKENDS`, imported lazily) live in
:mod:`uavbench.trajectory.qp_backends`.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol, cast, runtime_checkable

import numpy as np
import scipy.sparse as sp

from .polynomial import cost_matrix, falling_factorial

__all__ = [
    "BACKENDS",
    "DEFAULT_BOUNDARY_ORDER",
    "HybridQP",
    "LinearInequalities",
    "QPBackend",
    "QPError",
    "QPParams",
    "QPResult",
    "QPStatus",
    "SplineSpace",
    "boundary_order_for",
    "build_qp",
    "get_backend",
    "max_boundary_order",
]


#: Boundary order the default aims for: rest up to snap (module docstring).
DEFAULT_BOUNDARY_ORDER = 4


def max_boundary_order(order: int, continuity_order: int, n_segments: int) -> int:
    """Highest boundary order ``b`` a spline of ``n_segments`` segments can meet.

    Per axis there are ``(n+1) m`` coefficients and ``2m + 2b + c (m-1)`` equality rows
    (positions, boundary derivatives at both ends, continuity at the joints); a single
    segment carries both ends' conditions (``2 + 2b <= n + 1``), otherwise each end segment
    carries one end's (``b <= n - 1``).

    Parameters
    ----------
    order : int
        Polynomial order ``n``.
    continuity_order : int
        ``c``.
    n_segments : int
        ``m >= 1``.

    Returns
    -------
    int
        The largest admissible ``b >= 0``, or ``-1`` if even ``b = 0`` over-constrains.
    """
    n, c, m = order, continuity_order, n_segments
    if m == 1:
        return (n - 1) // 2
    free = (n + 1) * m - 2 * m - c * (m - 1)
    return min(n - 1, free // 2)


@dataclass(frozen=True)
class QPParams:
    """Hybrid QP parameters.

    Parameters
    ----------
    order : int
        Polynomial order ``n`` of every segment (paper: "nth-order", no value; ours 7, the
        lowest order whose snap cost leaves the C^4 spline free to choose).
    lambda_snap, lambda_jerk : float
        Weights ``lambda_1``, ``lambda_2`` of ``int snap^2`` and ``int jerk^2`` (paper
        eq. 9). The paper gives no values; ours are 1 and 1 (both terms matter at the
        paper's ~3 s segments: measured on dense250 paths, see the benchmark). Units are
        implied: the cost is a sum of m^2/s^7 and m^2/s^5 terms.
    continuity_order : int
        Derivatives ``1..continuity_order`` are continuous at joints (default 4; module
        docstring). Must be below ``order``.
    boundary_order : int or None
        Derivatives ``1..boundary_order`` vanish at the start and the goal. ``None``
        (default): ``min(4, max_boundary_order(...))`` for the number of segments being
        solved (:func:`boundary_order_for`). An explicit value the segment count cannot
        meet is refused when the QP is built.
    """

    order: int = 7
    lambda_snap: float = 1.0
    lambda_jerk: float = 1.0
    continuity_order: int = 4
    boundary_order: int | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.order, int) and 3 <= self.order <= 15):
            raise ValueError(f"order: must be an integer in [3, 15], got {self.order!r}")
        for name in ("lambda_snap", "lambda_jerk"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {v!r}")
        if self.lambda_snap == 0 and self.lambda_jerk == 0:
            raise ValueError("lambda_snap, lambda_jerk: at least one weight must be positive")
        if self.lambda_snap > 0 and self.order < 4:
            raise ValueError("order: a snap cost needs order >= 4")
        if not (0 <= self.continuity_order < self.order):
            raise ValueError(
                f"continuity_order: must be in [0, order-1] = [0, {self.order - 1}], "
                f"got {self.continuity_order!r}"
            )
        if self.boundary_order is None:
            return
        b = self.boundary_order
        # however many segments: the count of free coefficients grows by n - 1 - c per
        # segment, so with n = c + 1 it never catches up with a large boundary order
        limit = max(max_boundary_order(self.order, self.continuity_order, m) for m in (1, 2, 1000))
        if not (isinstance(b, int) and not isinstance(b, bool) and 0 <= b <= limit):
            raise ValueError(
                f"boundary_order: must be an integer in [0, {limit}] for order {self.order} "
                f"with continuity order {self.continuity_order}, got {b!r}"
            )


def boundary_order_for(params: QPParams, n_segments: int) -> int:
    """The boundary order solved for ``n_segments`` segments under ``params``.

    Raises
    ------
    ValueError
        An explicit ``params.boundary_order`` that this many segments cannot meet (the
        message gives the admissible range).
    """
    limit = max_boundary_order(params.order, params.continuity_order, n_segments)
    if params.boundary_order is None:
        return max(0, min(DEFAULT_BOUNDARY_ORDER, limit))
    if params.boundary_order > limit:
        raise ValueError(
            f"boundary_order: {params.boundary_order} cannot be met by {n_segments} "
            f"segment(s) of order {params.order} (allowed: 0..{max(limit, 0)}; "
            "'auto' picks the highest up to 4)"
        )
    return params.boundary_order


class QPStatus(StrEnum):
    """Outcome of a QP solve: a return code, never an exception (``QPError`` carries it)."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    INACCURATE = "inaccurate"
    FAILED = "failed"  # singular KKT system, iteration limit, non-convexity, ...


class QPError(RuntimeError):
    """A QP solve did not return ``SOLVED``; carries the :class:`QPResult`."""

    def __init__(self, message: str, result: QPResult | None = None) -> None:
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class LinearInequalities:
    """Rows ``lower <= G x <= upper`` on the *stacked* variable ``x = [a_x; a_y; a_z]``.

    Attributes
    ----------
    G : scipy.sparse matrix, shape (k, d * N)
    lower, upper : ndarray, shape (k,)
        ``-inf``/``inf`` for one-sided rows. Units per row: metres for corridor
        half-planes (in the shifted coordinates of :class:`HybridQP`), m/s, m/s^2.
    kinds : tuple of str
        A label per row (``corridor``, ``speed``, ``accel``) for reports.
    """

    G: sp.csr_matrix
    lower: np.ndarray
    upper: np.ndarray
    kinds: tuple[str, ...] = ()

    @property
    def n_rows(self) -> int:
        return self.G.shape[0]

    def slack(self, x: np.ndarray) -> np.ndarray:
        """Distance of each row from its nearer bound at ``x``, shape ``(k,)`` (< 0: violated)."""
        g = self.G @ x
        return np.minimum(g - self.lower, self.upper - g)

    def violation(self, x: np.ndarray) -> float:
        """Largest violation of any row by ``x`` (0 if all hold)."""
        if self.n_rows == 0:
            return 0.0
        return float(max(-np.min(self.slack(x)), 0.0))

    def subset(self, rows: np.ndarray) -> LinearInequalities:
        """The rows selected by a boolean mask or an index array."""
        idx = np.flatnonzero(rows) if np.asarray(rows).dtype == bool else np.asarray(rows)
        return LinearInequalities(
            self.G[idx],
            self.lower[idx],
            self.upper[idx],
            tuple(self.kinds[i] for i in idx) if self.kinds else (),
        )


@dataclass
class HybridQP:
    """The equality-constrained QP, shared by all axes: ``min x^T H x  s.t.  A x = B[:, axis]``.

    Attributes
    ----------
    params : QPParams
    times : ndarray, shape (m,)
        Segment durations, s.
    H : scipy.sparse.csc_matrix, shape (N, N)
        Hessian per axis, ``N = m (n+1)``, scaled by ``cost_scale``.
    A : scipy.sparse.csr_matrix, shape (M, N)
    B : ndarray, shape (M, d)
        Right-hand sides per axis (shifted positions; zeros for derivatives).
    offset : ndarray, shape (d,)
        Shift subtracted from the positions.
    cost_scale : float
        ``H = cost_scale * (true Hessian of the hybrid cost in normalised coefficients)``.
    row_kinds : list of str
        ``position``, ``boundary`` or ``continuity<k>`` per row of ``A``.
    boundary_order : int
        The boundary order this QP enforces (:func:`boundary_order_for`).
    """

    params: QPParams
    times: np.ndarray
    H: sp.csc_matrix
    A: sp.csr_matrix
    B: np.ndarray
    offset: np.ndarray
    cost_scale: float
    row_kinds: list[str] = field(default_factory=list)
    boundary_order: int = 0
    _spline: SplineSpace | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def n_segments(self) -> int:
        return self.times.size

    @property
    def n_coeffs(self) -> int:
        return self.params.order + 1

    @property
    def n_vars(self) -> int:
        return self.H.shape[0]

    @property
    def dim(self) -> int:
        return self.B.shape[1]

    def var_index(self, segment: int, power: int, axis: int = 0) -> int:
        """Index of ``a_{segment, power}`` of ``axis`` in the stacked variable."""
        return axis * self.n_vars + segment * self.n_coeffs + power

    def coefficients(self, X: np.ndarray) -> np.ndarray:
        """Normalised coefficients (shift undone) from solutions ``X`` of shape ``(N, d)``.

        Returns shape ``(m, n+1, d)``.
        """
        a = np.asarray(X, dtype=float).reshape(self.n_segments, self.n_coeffs, self.dim).copy()
        a[:, 0, :] += self.offset
        return a

    def spline_space(self) -> SplineSpace:
        """The same QP over a B-spline basis of its C^c splines (computed once, cached)."""
        if self._spline is None:
            self._spline = SplineSpace.of(self)
        return self._spline

    def equality_residual(self, X: np.ndarray) -> float:
        """``max |A x - b| / max(1, max |b|)`` over all axes for solutions ``X`` ``(N, d)``."""
        r = self.A @ X - self.B
        return float(np.max(np.abs(r)) / max(1.0, float(np.max(np.abs(self.B)))))

    def true_cost(self, a: np.ndarray) -> float:
        """Hybrid cost ``sum_axes lambda_1 int snap^2 + lambda_2 int jerk^2`` (shift-free)."""
        a = np.array(a, dtype=float)
        a[:, 0, :] -= self.offset  # the cost does not see constants, but keep it exact
        X = a.reshape(self.n_segments * self.n_coeffs, self.dim)
        return float(np.sum(X * (self.H @ X))) / self.cost_scale


@dataclass(frozen=True)
class SplineSpace:
    """The QP in the coordinates of a B-spline basis of its piecewise polynomials.

    Every piecewise polynomial of order ``n`` that is C^c at the joints is ``a = M w`` for
    one vector ``w`` of B-spline coefficients (knots at the joints with multiplicity
    ``n - c``, ``n + 1`` at both ends): continuity holds by construction, and only the
    positions at the ``m + 1`` joints and the boundary rows remain as equalities. For order
    7 with C^4 that is ``3m + 5`` unknowns and ``m + 1 + 2b`` rows per axis instead of
    ``8m`` and ``6m + 2b - 4``: the interior-point solver factorises a system about three
    times smaller (measured: 2x faster per solve at 60 and 120 segments).

    ``M`` maps ``w`` to the normalised coefficients of :class:`HybridQP`: B-spline values at
    ``n + 1`` Chebyshev points inside each segment (scipy's ``BSpline.design_matrix``),
    turned into monomial coefficients by the inverse Vandermonde matrix of those points.

    Attributes
    ----------
    M : scipy.sparse.csr_matrix, shape (N, nb)
    H : scipy.sparse.csc_matrix, shape (nb, nb)
        ``M^T H M`` (same scale as :attr:`HybridQP.H`).
    A : scipy.sparse.csc_matrix, shape (m + 1 + 2b, nb)
    B : ndarray, shape (m + 1 + 2b, d)
    """

    M: sp.csr_matrix
    H: sp.csc_matrix
    A: sp.csc_matrix
    B: np.ndarray
    _stacked: dict[Any, Any] = field(default_factory=dict, repr=False, compare=False)

    def stacked(self, d: int) -> tuple[sp.csc_matrix, sp.csc_matrix, sp.csr_matrix]:
        """For ``d`` axes at once: upper triangle of ``2 H``, the equality rows and the map
        from stacked B-spline coefficients to the stacked ``x`` (computed once)."""
        if d not in self._stacked:
            eye = sp.identity(d, format="csc")
            self._stacked[d] = (
                sp.triu(sp.kron(eye, 2.0 * self.H), format="csc"),
                sp.kron(eye, self.A, format="csc"),
                sp.kron(eye, self.M, format="csr"),
            )
        return self._stacked[d]

    def unconstrained(self, axes: tuple[int, ...]) -> np.ndarray | None:
        """B-spline coefficients of the equality-only optimum of ``axes``, ``(nb, len(axes))``.

        One direct solve of this space's KKT system (factorised once); None if singular.
        """
        if "kkt" not in self._stacked:
            from scipy.sparse.linalg import splu

            nb = self.M.shape[1]
            blocks: list[list[sp.spmatrix | None]] = [[2.0 * self.H, self.A.T], [self.A, None]]
            K = sp.bmat(blocks, format="csc")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("error", sp.linalg.MatrixRankWarning)
                    self._stacked["kkt"] = (splu(K), nb)
            except (RuntimeError, sp.linalg.MatrixRankWarning):
                self._stacked["kkt"] = (None, nb)
        lu, nb = self._stacked["kkt"]
        if lu is None:
            return None
        rhs = np.vstack([np.zeros((nb, len(axes))), self.B[:, list(axes)]])
        sol = lu.solve(rhs)[:nb]
        return sol if np.all(np.isfinite(sol)) else None

    @classmethod
    def of(cls, qp: HybridQP) -> SplineSpace:
        from scipy.interpolate import BSpline

        n, c = qp.params.order, qp.params.continuity_order
        T, m, n1 = qp.times, qp.n_segments, qp.n_coeffs
        breaks = np.concatenate([[0.0], np.cumsum(T)])
        knots = np.concatenate(
            [np.full(n1, breaks[0]), np.repeat(breaks[1:-1], n - c), np.full(n1, breaks[-1])]
        )
        nodes = 0.5 - 0.5 * np.cos(np.pi * (np.arange(n1) + 0.5) / n1)
        x = (breaks[:-1, None] + nodes[None, :] * T[:, None]).ravel()
        values = BSpline.design_matrix(x, knots, n).tocsr()
        vinv = np.linalg.inv(nodes[:, None] ** np.arange(n1)[None, :])
        M = (sp.kron(sp.identity(m), sp.csr_matrix(vinv)) @ values).tocsr()
        kinds = np.array(qp.row_kinds)
        position = np.flatnonzero(kinds == "position")
        # the start of every segment and the end of the last; the other ends are the
        # next starts, which the basis makes continuous already
        rows = np.concatenate([position[0::2], position[-1:], np.flatnonzero(kinds == "boundary")])
        A = (qp.A[rows] @ M).tocsc()
        return cls(M, (M.T @ qp.H @ M).tocsc(), A, qp.B[rows])


def _segment_hessian(params: QPParams, T: float) -> np.ndarray:
    """Hybrid cost matrix of one segment in normalised coefficients, shape ``(n+1, n+1)``."""
    n = params.order
    H = np.zeros((n + 1, n + 1))
    if params.lambda_snap > 0:
        H += params.lambda_snap * T ** (1 - 2 * 4) * _unit_cost_matrix(n, 4)
    if params.lambda_jerk > 0:
        H += params.lambda_jerk * T ** (1 - 2 * 3) * _unit_cost_matrix(n, 3)
    return H


@functools.lru_cache(maxsize=32)
def _unit_cost_matrix(order: int, r: int) -> np.ndarray:
    """``cost_matrix(order, r)`` for ``T = 1``, computed once per (order, r); read-only."""
    Q = cost_matrix(order, r)
    Q.setflags(write=False)
    return Q


def build_qp(points: np.ndarray, times: np.ndarray, params: QPParams) -> HybridQP:
    """Build the hybrid QP through ``points`` with segment ``times``.

    Parameters
    ----------
    points : ndarray, shape (m+1, d)
        Control points (positions in m, or yaw in rad as ``d = 1``).
    times : ndarray, shape (m,)
        Segment durations, s (positive).
    params : QPParams

    Returns
    -------
    HybridQP
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts[:, None]
    T = np.asarray(times, dtype=float).ravel()
    m = T.size
    if pts.shape[0] != m + 1 or m == 0:
        raise ValueError(f"points: need {m + 1} control points for {m} segment times")
    if not (np.all(np.isfinite(T)) and np.all(T > 0)):
        raise ValueError("segment times: must be positive and finite")
    boundary_order = boundary_order_for(params, m)
    n1 = params.order + 1
    N = m * n1
    blocks = [_segment_hessian(params, float(t)) for t in T]
    scale = 1.0 / max(float(np.max(np.abs(b))) for b in blocks)
    # dense blocks give a csc_matrix; scipy-stubs cannot tell a matrix from an array here
    H = cast(sp.csc_matrix, sp.block_diag([b * scale for b in blocks], format="csc"))

    offset = pts.mean(axis=0)
    shifted = pts - offset
    rows: list[int] = []
    cols: list[int] = []
    vals: list[float] = []
    rhs: list[np.ndarray] = []
    kinds: list[str] = []
    zero = np.zeros(pts.shape[1])

    def add_row(entries: list[tuple[int, float]], b: np.ndarray, kind: str) -> None:
        r = len(rhs)
        for c, v in entries:
            rows.append(r)
            cols.append(c)
            vals.append(v)
        rhs.append(b)
        kinds.append(kind)

    ones = [(j, 1.0) for j in range(n1)]
    for i in range(m):
        add_row([(i * n1, 1.0)], shifted[i], "position")
        add_row([(i * n1 + j, v) for j, v in ones], shifted[i + 1], "position")
    # rest-to-rest: d^k/ds^k at s = 0 is k! a_k; at s = 1 it is sum_j j!/(j-k)! a_j
    for k in range(1, boundary_order + 1):
        add_row([(k, 1.0)], zero, "boundary")
        last = (m - 1) * n1
        entries = [(last + j, falling_factorial(j, k) / math.factorial(k)) for j in range(k, n1)]
        add_row(entries, zero, "boundary")
    # continuity of d^k/dt^k at each joint, row scaled by Tbar^k / k!; rows ordered by
    # joint, then k (the arrays below are that order)
    c = params.continuity_order
    r0 = len(rhs)
    joints = np.arange(m - 1)
    Tb = 0.5 * (T[:-1] + T[1:])
    c_rows, c_cols, c_vals = [], [], []
    for k in range(1, c + 1):
        # scalar powers, element by element: numpy's array power takes other paths for
        # small exponents, and these rows should not depend on how they were assembled
        Tk = np.array([t**k for t in T])
        f = np.array([t**k for t in Tb]) / math.factorial(k)
        j = np.arange(k, n1)
        ff = np.array([falling_factorial(int(v), k) for v in j])
        row = r0 + joints * c + (k - 1)
        c_rows += [np.repeat(row, j.size), row]
        c_cols += [(joints[:, None] * n1 + j[None, :]).ravel(), (joints + 1) * n1 + k]
        c_vals += [(ff[None, :] * f[:, None] / Tk[:-1, None]).ravel()]
        c_vals += [-math.factorial(k) * f / Tk[1:]]
    kinds += [f"continuity{k}" for _ in joints for k in range(1, c + 1)]
    n_rows = r0 + c * (m - 1)
    A = sp.csr_matrix(
        (
            np.concatenate([np.asarray(vals, dtype=float), *c_vals]),
            (
                np.concatenate([np.asarray(rows, dtype=int), *c_rows]),
                np.concatenate([np.asarray(cols, dtype=int), *c_cols]),
            ),
        ),
        shape=(n_rows, N),
    )
    B = np.zeros((n_rows, pts.shape[1]))
    B[:r0] = np.array(rhs, dtype=float).reshape(r0, pts.shape[1])
    if A.shape[0] > N:
        raise ValueError(
            f"QP over-constrained: {A.shape[0]} equality rows for {N} unknowns per axis "
            "(lower continuity_order or boundary_order, or raise order)"
        )
    return HybridQP(params, T, H, A, B, offset, scale, kinds, boundary_order)


@dataclass
class QPResult:
    """What a backend returns.

    Attributes
    ----------
    X : ndarray, shape (N, d) or None
        Solution per axis (shifted normalised coefficients); None if none was found.
    status : QPStatus
    backend : str
    solve_time_s : float
        Wall time of the numerical solve (factorisation/iterations), s.
    equality_residual : float
        ``max |A x - b|`` over axes (shifted units: m or rad).
    inequality_violation : float
        Largest violated inequality (0 without inequalities).
    iterations : int
        Solver iterations (0 for the direct solve; summed over rounds for a lazy solve).
    message : str
    details : dict
        Backend- or formulation-specific numbers (e.g. the corridor's rows kept, rounds).
    """

    X: np.ndarray | None
    status: QPStatus
    backend: str
    solve_time_s: float
    equality_residual: float = math.nan
    inequality_violation: float = 0.0
    iterations: int = 0
    message: str = ""
    details: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class QPBackend(Protocol):
    """A QP backend strategy (registered by name in :data:`BACKENDS`).

    ``solve`` never raises on a numerical failure: it returns a :class:`QPResult` whose
    status says what happened (``INFEASIBLE`` only with a solver's certificate). It may
    raise ``ValueError`` for a problem it cannot take (inequalities for a backend that
    has ``supports_inequalities = False``).
    """

    name: str
    supports_inequalities: bool

    def solve(
        self,
        qp: HybridQP,
        inequalities: LinearInequalities | None = None,
        warm_start: np.ndarray | None = None,
    ) -> QPResult: ...


#: Backend name -> "module:Class" under uavbench.trajectory (imported on first use).
BACKENDS: dict[str, str] = {
    "kkt": "qp_backends:KKTBackend",
    "osqp": "qp_backends:OSQPBackend",
    "clarabel": "qp_backends:ClarabelBackend",
}


def get_backend(name: str) -> QPBackend:
    """Instantiate a QP backend strategy by name (lazy import)."""
    from .strategies import instantiate

    backend = instantiate(BACKENDS, name, "solver: unknown QP backend")
    if not isinstance(backend, QPBackend):
        raise TypeError(f"solver: {BACKENDS[name]} does not implement the QPBackend protocol")
    return backend
