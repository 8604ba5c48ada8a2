"""The hybrid QP: backends against each other and against independent closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy import integrate

from uavbench.trajectory.polynomial import PiecewisePolynomial, cost_matrix
from uavbench.trajectory.qp import (
    LinearInequalities,
    QPParams,
    QPStatus,
    boundary_order_for,
    build_qp,
    get_backend,
)
from uavbench.trajectory.qp_backends import OSQPBackend


def solve(points, times, params=None, backend="kkt"):
    qp = build_qp(points, times, params or QPParams())
    b = OSQPBackend(warm_start_from_kkt=False) if backend == "osqp-cold" else get_backend(backend)
    res = b.solve(qp)
    assert res.status is QPStatus.SOLVED, res.message
    return PiecewisePolynomial(qp.coefficients(res.X), times), qp, res


def times_for(points, speed=2.0):
    p = np.asarray(points, dtype=float).reshape(len(points), -1)
    return np.linalg.norm(np.diff(p, axis=0), axis=1) / speed


@pytest.mark.parametrize("m, atol", [(1, 1e-6), (10, 1e-6), (50, 1e-4)])
@pytest.mark.parametrize("dim", [1, 3])
def test_osqp_without_inequalities_matches_kkt(m, atol, dim, random_points):
    rng = np.random.default_rng(100 + m + dim)
    pts = random_points(rng, m, dim)
    T = times_for(pts)
    kkt, _, _ = solve(pts, T, backend="kkt")
    osq, _, res = solve(pts, T, backend="osqp-cold")  # cold start: an independent solve
    assert res.iterations > 0
    ts = np.linspace(0, kkt.duration, 4000)
    np.testing.assert_allclose(osq.sample(ts, 0), kkt.sample(ts, 0), rtol=0, atol=atol)


def _square_spline(points, T, order, cont, bnd):
    """Independent dense solve of the square system: positions, zero boundary derivatives
    up to ``bnd`` and C^cont joints, un-normalised coefficients in local time."""
    pts = np.asarray(points, dtype=float)
    m, n1 = len(T), order + 1
    rows, rhs = [], []

    def drow(i, tau, k):
        r = np.zeros(m * n1)
        for j in range(k, n1):
            r[i * n1 + j] = math.perm(j, k) * tau ** (j - k)
        return r

    for i in range(m):
        rows += [drow(i, 0.0, 0), drow(i, T[i], 0)]
        rhs += [pts[i], pts[i + 1]]
    for k in range(1, bnd + 1):
        rows += [drow(0, 0.0, k), drow(m - 1, T[-1], k)]
        rhs += [np.zeros(pts.shape[1])] * 2
    for i in range(m - 1):
        for k in range(1, cont + 1):
            rows.append(drow(i, T[i], k) - drow(i + 1, 0.0, k))
            rhs.append(np.zeros(pts.shape[1]))
    A = np.array(rows)
    assert A.shape == (m * n1, m * n1)
    c = np.linalg.solve(A, np.array(rhs))
    return PiecewisePolynomial.from_local(c.reshape(m, n1, -1), T)


def test_lambda_jerk_zero_is_pure_minimum_snap(random_points):
    pts = random_points(np.random.default_rng(3), 8, 3)
    T = times_for(pts)
    ours, _, _ = solve(pts, T, QPParams(lambda_snap=1.0, lambda_jerk=0.0, boundary_order=3))
    ref = _square_spline(pts, T, order=7, cont=6, bnd=3)  # the min-snap optimum is C^6
    ts = np.linspace(0, ours.duration, 3000)
    np.testing.assert_allclose(ours.sample(ts, 4), ref.sample(ts, 4), rtol=0, atol=1e-6)
    # and the hybrid default differs from it (the jerk term is not inert)
    hybrid, _, _ = solve(pts, T, QPParams(boundary_order=3))
    assert np.max(np.abs(hybrid.sample(ts, 0) - ref.sample(ts, 0))) > 1e-3


def test_lambda_snap_zero_is_pure_minimum_jerk(random_points):
    pts = random_points(np.random.default_rng(4), 8, 3)
    T = times_for(pts)
    params = QPParams(lambda_snap=0.0, lambda_jerk=1.0, boundary_order=2)
    ours, _, _ = solve(pts, T, params)
    ref = _square_spline(pts, T, order=5, cont=4, bnd=2)  # the quintic C^4 spline
    ts = np.linspace(0, ours.duration, 3000)
    np.testing.assert_allclose(ours.sample(ts, 3), ref.sample(ts, 3), rtol=0, atol=1e-6)


def test_single_rest_to_rest_minimum_jerk_is_the_quintic():
    T = 3.0
    params = QPParams(lambda_snap=0.0, lambda_jerk=1.0, boundary_order=2)
    pp, _, _ = solve(np.array([[0.0], [1.0]]), np.array([T]), params)
    s = np.linspace(0, 1, 501)
    expected = 10 * s**3 - 15 * s**4 + 6 * s**5
    np.testing.assert_allclose(pp.sample(s * T, 0)[:, 0, 0], expected, atol=1e-9)
    c = pp.local_coefficients()[0, :, 0]
    np.testing.assert_allclose(c[6:], 0.0, atol=1e-9)
    np.testing.assert_allclose(c[3:6] * T ** np.arange(3, 6), [10, -15, 6], atol=1e-8)


def test_cost_equals_integrated_squared_derivatives(random_points):
    pts = random_points(np.random.default_rng(5), 6, 3)
    T = times_for(pts)
    params = QPParams(lambda_snap=0.7, lambda_jerk=1.9)
    pp, qp, _ = solve(pts, T, params)
    c = pp.local_coefficients()
    # the paper's Q matrices in local time on the un-normalised coefficients
    paper = 0.0
    for i, Ti in enumerate(T):
        Q = params.lambda_snap * cost_matrix(7, 4, Ti) + params.lambda_jerk * cost_matrix(7, 3, Ti)
        paper += sum(c[i, :, d] @ Q @ c[i, :, d] for d in range(3))
    numeric = 0.0
    for i, Ti in enumerate(T):
        t0 = pp.breaks[i]
        for d in range(3):

            def f(t, i=i, d=d, t0=t0):
                v = pp.evaluate_segment(i, np.array([(t - t0) / T[i]]), 4)[0, d]
                w = pp.evaluate_segment(i, np.array([(t - t0) / T[i]]), 3)[0, d]
                return params.lambda_snap * v * v + params.lambda_jerk * w * w

            numeric += integrate.quad(f, t0, t0 + Ti, epsabs=0, epsrel=1e-10, limit=200)[0]
    assert paper == pytest.approx(numeric, rel=1e-4)
    assert qp.true_cost(pp.a) == pytest.approx(numeric, rel=1e-4)


def test_continuity_boundary_and_control_points(random_points):
    pts = random_points(np.random.default_rng(6), 12, 3)
    T = times_for(pts)
    pp, _, _ = solve(pts, T)
    for i in range(pp.n_segments - 1):
        left = np.stack([pp.evaluate_segment(i, np.array([1.0]), k)[0] for k in range(5)])
        right = np.stack([pp.evaluate_segment(i + 1, np.array([0.0]), k)[0] for k in range(5)])
        np.testing.assert_allclose(left, right, atol=1e-6)
    for k in (1, 2, 3):
        np.testing.assert_allclose(pp.evaluate_segment(0, np.array([0.0]), k), 0, atol=1e-9)
        np.testing.assert_allclose(pp.evaluate_segment(11, np.array([1.0]), k), 0, atol=1e-9)
    np.testing.assert_allclose(pp.sample(pp.breaks, 0)[:, 0, :], pts, atol=1e-9)


def test_kkt_refuses_inequalities_and_osqp_reports_infeasible():
    pts = np.array([[0.0], [10.0], [12.0]])
    T = np.array([5.0, 1.0])
    qp = build_qp(pts, T, QPParams())
    # x(0) >= 1 contradicts the start position x(0) = 0
    G = sp.csr_matrix(([1.0], ([0], [qp.var_index(0, 0)])), shape=(1, qp.n_vars))
    ineq = LinearInequalities(G, np.array([1.0 - qp.offset[0]]), np.array([np.inf]), ("test",))
    with pytest.raises(ValueError, match="equality-constrained"):
        get_backend("kkt").solve(qp, ineq)
    res = get_backend("osqp").solve(qp, ineq)
    assert res.status is QPStatus.INFEASIBLE
    assert res.X is None


def test_params_and_registry_validated():
    with pytest.raises(ValueError, match="lambda"):
        QPParams(lambda_snap=0, lambda_jerk=0)
    with pytest.raises(ValueError, match="continuity_order"):
        QPParams(continuity_order=7)
    with pytest.raises(ValueError, match="boundary_order"):
        QPParams(order=5, boundary_order=3)
    with pytest.raises(ValueError, match="unknown QP backend"):
        get_backend("cvxpy")
    with pytest.raises(ValueError, match="segment times"):
        build_qp(np.zeros((3, 1)), np.array([1.0, 0.0]), QPParams())


def _end_derivatives(pp, k):
    """k-th time derivative at the start and at the end, shape (2, d)."""
    return np.vstack(
        [
            pp.evaluate_segment(0, np.array([0.0]), k),
            pp.evaluate_segment(pp.n_segments - 1, np.array([1.0]), k),
        ]
    )


@pytest.mark.parametrize(
    "order, boundary, m, expected",
    [
        (7, None, 6, 4),  # the default: rest up to snap
        (7, None, 1, 3),  # one segment of order 7 cannot also hold snap at both ends
        (7, 2, 6, 2),
        (5, None, 6, 2),  # quintic C^4: boundary rows beyond acceleration over-constrain
        (9, None, 1, 4),
        (6, None, 4, 4),
    ],
)
def test_boundary_derivatives_zero_up_to_the_configured_order(
    order, boundary, m, expected, random_points
):
    rng = np.random.default_rng(200 + order + m)
    pts = random_points(rng, m, 3)
    T = times_for(pts)
    params = QPParams(order=order, boundary_order=boundary)
    assert boundary_order_for(params, m) == expected
    pp, qp, _ = solve(pts, T, params)
    assert qp.boundary_order == expected
    scale = [np.abs(pp.sample(np.linspace(0, pp.duration, 2001), k)).max() for k in range(6)]
    for k in range(1, expected + 1):
        np.testing.assert_allclose(_end_derivatives(pp, k), 0.0, atol=1e-9 * max(1.0, scale[k]))
    # the order is exactly the configured one: the next derivative is free and not zero
    assert np.abs(_end_derivatives(pp, expected + 1)).max() > 1e-6 * scale[expected + 1]
    np.testing.assert_allclose(pp.sample(pp.breaks, 0)[:, 0, :], pts, atol=1e-9)


def test_boundary_order_the_segments_cannot_meet_is_refused():
    with pytest.raises(ValueError, match=r"boundary_order: 4 cannot be met by 1 segment"):
        build_qp(np.array([[0.0], [5.0]]), np.array([2.0]), QPParams(boundary_order=4))
    with pytest.raises(ValueError, match=r"boundary_order: must be an integer in \[0, 2\]"):
        QPParams(order=5, boundary_order=4)
    # two segments of order 7 can hold rest up to snap (a square system)
    pp, _, _ = solve(
        np.array([[0.0], [5.0], [7.0]]), np.array([2.0, 1.0]), QPParams(boundary_order=4)
    )
    np.testing.assert_allclose(_end_derivatives(pp, 4), 0.0, atol=1e-8)


@pytest.mark.parametrize("m", [1, 10, 50])
def test_clarabel_in_the_spline_basis_matches_kkt(m, random_points):
    """Clarabel solves in B-spline coordinates; the equality-only optimum is the KKT one."""
    rng = np.random.default_rng(300 + m)
    pts = random_points(rng, m, 3)
    T = times_for(pts)
    kkt, qp, _ = solve(pts, T, backend="kkt")
    direct, _, res = solve(pts, T, backend="clarabel")  # no rows: the spline-space solve
    assert res.iterations == 0 and res.equality_residual < 1e-9
    ts = np.linspace(0, kkt.duration, 4000)
    np.testing.assert_allclose(direct.sample(ts, 4), kkt.sample(ts, 4), rtol=0, atol=1e-7)
    # a row coupling the three axes that never binds: the interior-point path, same optimum
    row = np.zeros(3 * qp.n_vars)
    row[[qp.var_index(0, 1, a) for a in range(3)]] = 1.0
    loose = LinearInequalities(sp.csr_matrix(row), np.array([-1e6]), np.array([1e6]), ("test",))
    res = get_backend("clarabel").solve(qp, loose)
    assert res.status is QPStatus.SOLVED and res.iterations > 0, res.message
    cla = PiecewisePolynomial(qp.coefficients(res.X), T)
    np.testing.assert_allclose(cla.sample(ts, 4), kkt.sample(ts, 4), rtol=0, atol=1e-5)
    # the basis spans exactly the C^c splines: its images meet every continuity row
    space = qp.spline_space()
    assert space.M.shape == (m * 8, 8 + 3 * (m - 1))
    kinds = np.array(qp.row_kinds)
    cont = np.flatnonzero(np.char.startswith(kinds.astype(str), "continuity"))
    if cont.size:
        assert np.abs(qp.A[cont] @ space.M).max() < 1e-8


def test_clarabel_reports_infeasible():
    pts = np.array([[0.0], [10.0], [12.0]])
    qp = build_qp(pts, np.array([5.0, 1.0]), QPParams())
    G = sp.csr_matrix(([1.0], ([0], [qp.var_index(0, 0)])), shape=(1, qp.n_vars))
    ineq = LinearInequalities(G, np.array([1.0 - qp.offset[0]]), np.array([np.inf]), ("test",))
    res = get_backend("clarabel").solve(qp, ineq)
    assert res.status is QPStatus.INFEASIBLE
    assert res.X is None


def test_every_registered_strategy_meets_its_protocol():
    from uavbench.trajectory.qp import BACKENDS, QPBackend
    from uavbench.trajectory.timing import TIMING_MODES, TimingMode, get_timing

    for name in BACKENDS:
        backend = get_backend(name)
        assert isinstance(backend, QPBackend) and backend.name == name
    assert not get_backend("kkt").supports_inequalities
    assert get_backend("clarabel").supports_inequalities
    for name in TIMING_MODES:
        mode = get_timing(name)
        assert isinstance(mode, TimingMode) and mode.name == name


def test_axes_coupled_by_rows_are_solved_together_and_the_others_apart():
    from uavbench.trajectory.qp_backends import _axis_groups

    N = 8
    G = sp.csr_matrix(
        np.array(
            [
                [1.0] + [0.0] * (N - 1) + [2.0] + [0.0] * (2 * N - 1),  # x and y
                [0.0] * (2 * N) + [1.0] + [0.0] * (N - 1),  # z alone
                [0.0] * N + [1.0] + [0.0] * (2 * N - 1),  # y alone
            ]
        )
    )
    ineq = LinearInequalities(G, np.zeros(3), np.ones(3), ("a", "b", "c"))
    groups = {axes: rows.tolist() for axes, rows in _axis_groups(ineq, 3, N)}
    assert groups == {(0, 1): [0, 2], (2,): [1]}
    assert {axes for axes, _ in _axis_groups(None, 3, N)} == {(0,), (1,), (2,)}
