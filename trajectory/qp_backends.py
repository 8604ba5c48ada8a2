"""QP backends behind one interface: a direct sparse KKT solve and OSQP.

Both take a :class:`~uavbench.trajectory.qp.HybridQP` (and OSQP optionally
:class:`~uavbench.trajectory.qp.LinearInequalities`) and return a
:class:`~uavbench.trajectory.qp.QPResult`; neither raises on a numerical failure — the
status says what happened, and the caller (``generate``) treats anything but ``SOLVED``
as an error. To add a backend: a class with ``name`` and ``solve(qp, inequalities=None,
warm_start=None) -> QPResult``, registered in :data:`uavbench.trajectory.qp.BACKENDS`.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.sparse as sp

from .constants import (
    EQUALITY_RESIDUAL_RTOL,
    INEQUALITY_VIOLATION_TOL,
    OSQP_EPS,
    OSQP_EPS_INFEASIBLE,
    OSQP_MAX_ITER,
    OSQP_TIME_LIMIT_S,
)
from .qp import HybridQP, LinearInequalities, QPResult, QPStatus

__all__ = ["KKTBackend", "OSQPBackend"]


def _equality_residual(qp: HybridQP, X: np.ndarray) -> float:
    """``max |A x - b| / max(1, |b|)`` over all axes."""
    r = qp.A @ X - qp.B
    return float(np.max(np.abs(r)) / max(1.0, float(np.max(np.abs(qp.B)))))


class KKTBackend:
    """Direct solve of the equality-constrained QP's KKT system (scipy SuperLU).

    ``[[H, A^T], [A, 0]] [x; nu] = [0; b]``, factorised once and solved for every axis at
    once (all axes share ``H`` and ``A``). ``FAILED`` if the matrix is singular (e.g.
    over-constrained or a cost that does not bind the free directions), ``INACCURATE`` if
    the equality residual exceeds ``EQUALITY_RESIDUAL_RTOL``. Cannot take inequalities.
    """

    name = "kkt"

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
        K = sp.bmat([[qp.H, qp.A.T], [qp.A, None]], format="csc")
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
        res = _equality_residual(qp, X)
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
        eye = sp.identity(d, format="csc")
        P = sp.triu(sp.kron(eye, 2.0 * qp.H), format="csc")
        Aeq = sp.kron(eye, qp.A, format="csc")
        beq = qp.B.T.ravel()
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
        eq = _equality_residual(qp, X)
        viol = 0.0 if inequalities is None else inequalities.violation(X.T.ravel())
        if status is QPStatus.SOLVED and (
            eq > EQUALITY_RESIDUAL_RTOL or viol > INEQUALITY_VIOLATION_TOL
        ):
            status = QPStatus.INACCURATE
            msg += f"; residuals: equality {eq:.2e}, inequality {viol:.2e}"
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
