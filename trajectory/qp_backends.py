"""QP backends behind one interface: a direct sparse KKT solve, OSQP and Clarabel.

Each takes a :class:`~uavbench.trajectory.qp.HybridQP` (OSQP and Clarabel optionally
:class:`~uavbench.trajectory.qp.LinearInequalities`) and returns a
:class:`~uavbench.trajectory.qp.QPResult`; none raises on a numerical failure — the
status says what happened, and the caller (``generate``) treats anything but ``SOLVED``
as an error. The interface is the :class:`~uavbench.trajectory.qp.QPBackend` protocol;
to add a backend, implement it and register ``"name": "module:Class"`` in
:data:`uavbench.trajectory.qp.BACKENDS`.

Which one solves what (measured, ``benchmarks/bench_trajectory.py``; ``docs/trajectory.md``):
the equality-only QP by the direct KKT solve (exact, a few ms at 120 segments); the
corridor by Clarabel, an interior-point solver, inside the lazy row generation of
:mod:`uavbench.trajectory.corridor` — it reaches 1e-8 residuals in 10-20 iterations
whatever the conditioning and proves infeasibility with a certificate in as many, where
OSQP (ADMM) needs thousands of iterations for 1e-9 on these equality-heavy problems and
seconds to declare infeasibility.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.sparse as sp

from .constants import (
    CLARABEL_MAX_ITER,
    CLARABEL_SETTINGS,
    CLARABEL_TIME_LIMIT_S,
    EQUALITY_RESIDUAL_RTOL,
    INEQUALITY_VIOLATION_TOL,
    OSQP_EPS,
    OSQP_EPS_INFEASIBLE,
    OSQP_MAX_ITER,
    OSQP_TIME_LIMIT_S,
)
from .qp import HybridQP, LinearInequalities, QPResult, QPStatus, SplineSpace

__all__ = ["ClarabelBackend", "KKTBackend", "OSQPBackend"]


class KKTBackend:
    """Direct solve of the equality-constrained QP's KKT system (scipy SuperLU).

    ``[[H, A^T], [A, 0]] [x; nu] = [0; b]``, factorised once and solved for every axis at
    once (all axes share ``H`` and ``A``). ``FAILED`` if the matrix is singular (e.g.
    over-constrained or a cost that does not bind the free directions), ``INACCURATE`` if
    the equality residual exceeds ``EQUALITY_RESIDUAL_RTOL``. Cannot take inequalities.
    """

    name = "kkt"
    supports_inequalities = False

    def solve(
        self,
        qp: HybridQP,
        inequalities: LinearInequalities | None = None,
        warm_start: np.ndarray | None = None,
    ) -> QPResult:
        from scipy.sparse.linalg import splu

        if inequalities is not None and inequalities.n_rows > 0:
            raise ValueError(
                "solver: the kkt backend solves equality-constrained QPs only; "
                "use osqp for corridor or dynamic-limit constraints"
            )
        N, M = qp.n_vars, qp.A.shape[0]
        blocks: list[list[sp.spmatrix | None]] = [[qp.H, qp.A.T], [qp.A, None]]
        K = sp.bmat(blocks, format="csc")
        rhs = np.vstack([np.zeros((N, qp.dim)), qp.B])
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", sp.linalg.MatrixRankWarning)
                sol = splu(K).solve(rhs)
        except (RuntimeError, sp.linalg.MatrixRankWarning) as exc:
            return QPResult(
                None,
                QPStatus.FAILED,
                self.name,
                time.perf_counter() - t0,
                message=f"KKT system singular: {exc}",
            )
        dt = time.perf_counter() - t0
        X = sol[:N]
        if not np.all(np.isfinite(sol)):
            return QPResult(None, QPStatus.FAILED, self.name, dt, message="non-finite solution")
        res = qp.equality_residual(X)
        # stationarity H x + A^T nu = 0, relative to the size of the terms
        nu = sol[N : N + M]
        stat = np.max(np.abs(qp.H @ X + qp.A.T @ nu))
        scale = max(1.0, float(np.max(np.abs(qp.A.T @ nu))))
        status = QPStatus.SOLVED
        msg = ""
        if res > EQUALITY_RESIDUAL_RTOL or stat / scale > EQUALITY_RESIDUAL_RTOL:
            status = QPStatus.INACCURATE
            msg = f"KKT residuals: equality {res:.2e}, stationarity {stat / scale:.2e}"
        return QPResult(X, status, self.name, dt, equality_residual=res, message=msg)


_OSQP_STATUS = {
    "OSQP_SOLVED": QPStatus.SOLVED,
    "OSQP_SOLVED_INACCURATE": QPStatus.INACCURATE,
    "OSQP_PRIMAL_INFEASIBLE": QPStatus.INFEASIBLE,
    "OSQP_PRIMAL_INFEASIBLE_INACCURATE": QPStatus.INFEASIBLE,
}


class OSQPBackend:
    """OSQP on the stacked variable ``x = [a_x; a_y; a_z]`` with optional inequalities.

    Equalities become rows with ``l = u``. Sparse CSC, ``eps_abs = eps_rel = OSQP_EPS``
    (1e-9), polishing on, warm start from the KKT solution unless one is given.
    ``info.status`` is mapped to :class:`QPStatus` (``solved``, ``solved inaccurate`` ->
    ``INACCURATE``, primal infeasible -> ``INFEASIBLE``, anything else -> ``FAILED``), and
    a ``SOLVED`` answer is re-checked: equality residual and inequality violation must be
    within ``EQUALITY_RESIDUAL_RTOL`` / ``INEQUALITY_VIOLATION_TOL``, or it is
    ``INACCURATE``.

    Parameters
    ----------
    eps : float
        ``eps_abs`` and ``eps_rel``.
    max_iter : int
    warm_start_from_kkt : bool
        Warm start from the KKT solution of the equality part when no warm start is
        given (default). Tests switch it off to compare two independent solves.
    """

    name = "osqp"
    supports_inequalities = True

    def __init__(
        self,
        eps: float = OSQP_EPS,
        max_iter: int = OSQP_MAX_ITER,
        warm_start_from_kkt: bool = True,
    ) -> None:
        self.eps = eps
        self.max_iter = max_iter
        self.warm_start_from_kkt = warm_start_from_kkt

    def solve(
        self,
        qp: HybridQP,
        inequalities: LinearInequalities | None = None,
        warm_start: np.ndarray | None = None,
    ) -> QPResult:
        import osqp

        d, N = qp.dim, qp.n_vars
        P, Aeq, beq = _stacked(qp)
        if inequalities is not None and inequalities.n_rows > 0:
            A = sp.vstack([Aeq, inequalities.G], format="csc")
            lo = np.concatenate([beq, inequalities.lower])
            hi = np.concatenate([beq, inequalities.upper])
        else:
            A, lo, hi = Aeq, beq, beq
        A = sp.csc_matrix(A)
        P = sp.csc_matrix(P)
        if warm_start is None and self.warm_start_from_kkt:
            kkt = KKTBackend().solve(qp)
            warm_start = kkt.X if kkt.X is not None else None
        solver = osqp.OSQP()
        t0 = time.perf_counter()
        solver.setup(
            P,
            np.zeros(d * N),
            A,
            lo,
            hi,
            eps_abs=self.eps,
            eps_rel=self.eps,
            eps_prim_inf=OSQP_EPS_INFEASIBLE,
            eps_dual_inf=OSQP_EPS_INFEASIBLE,
            max_iter=self.max_iter,
            time_limit=OSQP_TIME_LIMIT_S,
            polishing=True,
            warm_starting=True,
            verbose=False,
        )
        if warm_start is not None:
            solver.warm_start(x=np.asarray(warm_start, dtype=float).T.ravel())
        res = solver.solve(raise_error=False)
        dt = time.perf_counter() - t0
        name = osqp.SolverStatus(res.info.status_val).name
        status = _OSQP_STATUS.get(name, QPStatus.FAILED)
        msg = f"OSQP status {res.info.status!r} after {res.info.iter} iterations"
        if res.x is None or not np.all(np.isfinite(res.x)):
            if status is QPStatus.SOLVED:
                status = QPStatus.FAILED
            return QPResult(None, status, self.name, dt, iterations=int(res.info.iter), message=msg)
        X = np.asarray(res.x, dtype=float).reshape(d, N).T.copy()
        status, msg, eq, viol = _rechecked(qp, X, inequalities, status, msg)
        return QPResult(
            X if status is not QPStatus.INFEASIBLE else None,
            status,
            self.name,
            dt,
            equality_residual=eq,
            inequality_violation=viol,
            iterations=int(res.info.iter),
            message=msg,
        )


def _rechecked(
    qp: HybridQP,
    X: np.ndarray,
    inequalities: LinearInequalities | None,
    status: QPStatus,
    msg: str,
) -> tuple[QPStatus, str, float, float]:
    """A solver's answer checked on our side: ``(status, msg, equality residual, inequality
    violation)``; a ``SOLVED`` answer beyond ``EQUALITY_RESIDUAL_RTOL`` or
    ``INEQUALITY_VIOLATION_TOL`` becomes ``INACCURATE``, saying which residuals."""
    eq = qp.equality_residual(X)
    viol = 0.0 if inequalities is None else inequalities.violation(X.T.ravel())
    if status is QPStatus.SOLVED and (
        eq > EQUALITY_RESIDUAL_RTOL or viol > INEQUALITY_VIOLATION_TOL
    ):
        status = QPStatus.INACCURATE
        msg += f"; residuals: equality {eq:.2e}, inequality {viol:.2e}"
    return status, msg, eq, viol


def _stacked(qp: HybridQP) -> tuple[sp.csc_matrix, sp.csc_matrix, np.ndarray]:
    """Upper triangle of ``2 H`` and the equality rows on the stacked variable (all axes)."""
    eye = sp.identity(qp.dim, format="csc")
    P = sp.triu(sp.kron(eye, 2.0 * qp.H), format="csc")
    Aeq = sp.kron(eye, qp.A, format="csc")
    return P, Aeq, qp.B.T.ravel()


class ClarabelBackend:
    """Clarabel (interior point) over the B-spline coordinates of the QP, all axes at once.

    The unknowns are the B-spline coefficients of :class:`~uavbench.trajectory.qp.SplineSpace`
    (continuity by construction), mapped back to the stacked ``x = [a_x; a_y; a_z]`` for
    the result and the checks. Equalities (joint positions, boundary rows) are a zero cone,
    ``lower <= G x`` and ``G x <= upper`` rows (the finite ones) a non-negative cone.
    Clarabel's own tolerances (1e-8 on gap and feasibility) are kept; its statuses map to
    :class:`QPStatus` (``Solved``; ``AlmostSolved`` -> ``INACCURATE``; ``PrimalInfeasible``
    and ``AlmostPrimalInfeasible`` -> ``INFEASIBLE``, each with a Farkas certificate;
    anything else -> ``FAILED``), and a ``SOLVED`` answer is re-checked against
    ``EQUALITY_RESIDUAL_RTOL`` (on all the rows of the QP, continuity included) and
    ``INEQUALITY_VIOLATION_TOL`` like OSQP's. There is no warm start for an interior-point
    method; ``warm_start`` is accepted and ignored.
    """

    name = "clarabel"
    supports_inequalities = True

    def __init__(
        self,
        max_iter: int = CLARABEL_MAX_ITER,
        time_limit_s: float = CLARABEL_TIME_LIMIT_S,
        **settings: object,
    ) -> None:
        self.max_iter = max_iter
        self.time_limit_s = time_limit_s
        self.settings = dict(CLARABEL_SETTINGS) | settings

    def solve(
        self,
        qp: HybridQP,
        inequalities: LinearInequalities | None = None,
        warm_start: np.ndarray | None = None,
    ) -> QPResult:
        d, N = qp.dim, qp.n_vars
        space = qp.spline_space()
        nb = space.M.shape[1]
        t0 = time.perf_counter()
        W = np.zeros((nb, d))
        iterations, messages = 0, []
        status = QPStatus.SOLVED
        for axes, rows in _axis_groups(inequalities, d, N):
            # no row touches these axes (always so without inequalities): the direct solve
            # is exact
            if rows.size == 0 or inequalities is None:
                Wg = space.unconstrained(axes)
                if Wg is None:
                    status = QPStatus.FAILED
                    messages.append(f"axes {list(axes)}: singular equality system")
                    break
            else:
                Wg, group_status, it, msg = self._solve_group(space, inequalities, rows, axes, N)
                iterations += it
                messages.append(f"axes {list(axes)}: {msg}")
                if group_status is not QPStatus.SOLVED:
                    status = group_status
                if Wg is None:
                    break
            W[:, list(axes)] = Wg
        dt = time.perf_counter() - t0
        msg = "; ".join(messages) if messages else "direct solve (no rows)"
        if status in (QPStatus.INFEASIBLE, QPStatus.FAILED):
            return QPResult(None, status, self.name, dt, iterations=iterations, message=msg)
        X = space.M @ W
        status, msg, eq, viol = _rechecked(qp, X, inequalities, status, msg)
        return QPResult(
            X,
            status,
            self.name,
            dt,
            equality_residual=eq,
            inequality_violation=viol,
            iterations=iterations,
            message=msg,
        )

    def _solve_group(
        self,
        space: SplineSpace,
        inequalities: LinearInequalities,
        rows: np.ndarray,
        axes: tuple[int, ...],
        N: int,
    ) -> tuple[np.ndarray | None, QPStatus, int, str]:
        """Clarabel on the axes ``axes`` and the rows ``rows`` that touch only them."""
        import clarabel

        g = len(axes)
        P, Aeq, Ms = space.stacked(g)
        cols = np.concatenate([np.arange(a * N, (a + 1) * N) for a in axes])
        G = sp.csr_matrix(inequalities.G[rows][:, cols] @ Ms)
        lower, upper = inequalities.lower[rows], inequalities.upper[rows]
        lo, hi = np.isfinite(lower), np.isfinite(upper)
        A = sp.vstack([Aeq, -G[lo], G[hi]], format="csc")
        b = np.concatenate([space.B[:, list(axes)].T.ravel(), -lower[lo], upper[hi]])
        cones = [clarabel.ZeroConeT(Aeq.shape[0])]
        if lo.sum() + hi.sum():
            cones.append(clarabel.NonnegativeConeT(int(lo.sum() + hi.sum())))
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = self.max_iter
        settings.time_limit = self.time_limit_s
        for key, value in self.settings.items():
            setattr(settings, key, value)
        nb = space.M.shape[1]
        sol = clarabel.DefaultSolver(P, np.zeros(g * nb), A, b, cones, settings).solve()
        name = str(sol.status)
        status = _CLARABEL_STATUS.get(name, QPStatus.FAILED)
        msg = f"Clarabel status {name} after {sol.iterations} iterations"
        w = np.asarray(sol.x, dtype=float)
        if status is QPStatus.INFEASIBLE or w.size != g * nb or not np.all(np.isfinite(w)):
            return None, QPStatus.FAILED if status is QPStatus.SOLVED else status, 0, msg
        return w.reshape(g, nb).T, status, int(sol.iterations), msg


def _axis_groups(
    inequalities: LinearInequalities | None, d: int, N: int
) -> list[tuple[tuple[int, ...], np.ndarray]]:
    """Axes that rows couple, and the rows of each group: ``[(axes, row indices), ...]``.

    The equality rows never couple axes; a half-plane couples the axes of its normal (x and
    y beside a vertical cylinder), a speed or acceleration box none. Axes in different
    groups are separate QPs, solved separately (smaller systems, the same optimum).
    """
    if inequalities is None or inequalities.n_rows == 0:
        return [((a,), np.zeros(0, dtype=int)) for a in range(d)]
    G = sp.csr_matrix(inequalities.G)
    counts = np.diff(G.indptr)
    mask = np.zeros(G.shape[0], dtype=np.int64)  # bit a set: the row touches axis a
    nonempty = counts > 0
    bits = np.left_shift(1, G.indices // N).astype(np.int64)
    mask[nonempty] = np.bitwise_or.reduceat(bits, G.indptr[:-1][nonempty])
    mask[~nonempty] = 1  # an empty row (constant) goes with the first axis
    parent = list(range(d))

    def root(a: int) -> int:
        while parent[a] != a:
            a = parent[a]
        return a

    for m in np.unique(mask).tolist():
        axes = [a for a in range(d) if m >> a & 1]
        for a in axes[1:]:
            ra, rb = root(a), root(axes[0])
            if ra != rb:
                parent[ra] = rb
    groups: dict[int, list[int]] = {}
    for a in range(d):
        groups.setdefault(root(a), []).append(a)
    lowest = np.array([next((a for a in range(d) if m >> a & 1), 0) for m in range(1 << d)])
    row_root = np.array([root(a) for a in range(d)])[lowest[mask]]
    return [(tuple(axes), np.flatnonzero(row_root == key)) for key, axes in groups.items()]


_CLARABEL_STATUS = {
    "Solved": QPStatus.SOLVED,
    "AlmostSolved": QPStatus.INACCURATE,
    "PrimalInfeasible": QPStatus.INFEASIBLE,
    "AlmostPrimalInfeasible": QPStatus.INFEASIBLE,
}
