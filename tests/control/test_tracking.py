"""Closed-loop tracking: prescribed-time convergence by t0 + T, the baseline, disturbances."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uavbench.control import (
    PAPER_QUADROTOR,
    GeometricController,
    LissajousReference,
    PaperDisturbance,
    PrescribedTimeController,
    PrescribedTimeGains,
    simulate,
)

REF = LissajousReference(duration=30.0)
T_S = 5.0
CONVERGED_M = 1e-3
#: actuator limits configured for the convergence tests: thrust-to-weight 2.5, 1 N·m
LIMITS = dataclasses.replace(
    PAPER_QUADROTOR, max_thrust_n=2.5 * PAPER_QUADROTOR.hover_thrust_n, max_torque_nm=1.0
)
#: ρ1p = 4 instead of the paper's 40: the paper's law starts as a PD of stiffness 73.6 s⁻²,
#: i.e. 7.5 g per metre of offset, which no limit above allows (see test_paper_gains_...)
GENTLE = PrescribedTimeGains(rho1p=4.0)


def _offsets(seed: int, n: int, r_min: float, r_max: float, angle: float):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        d = rng.normal(size=3)
        d *= rng.uniform(r_min, r_max) / np.linalg.norm(d)
        out.append([*d, 0, 0, 0, *rng.uniform(-angle, angle, 3), 0, 0, 0])
    return out


def _error_at(res, t):
    return float(np.linalg.norm(res.position_error[np.searchsorted(res.t, t - 1e-9)]))


def test_prescribed_time_converges_by_T_from_perturbed_states_within_limits():
    ctrl = PrescribedTimeController(gains=GENTLE)
    for off in _offsets(seed=0, n=20, r_min=0.5, r_max=1.0, angle=0.2):
        res = simulate(ctrl, REF, LIMITS, duration_s=T_S + 0.5, initial_offset=off)
        assert res.status.value == "completed", res.message  # no limit reached
        assert np.linalg.norm(off[:3]) > 0.49
        after = np.linalg.norm(res.position_error[res.t >= T_S], axis=1)
        assert after.max() < CONVERGED_M
        assert res.metrics()["position_error_at_T_m"] < CONVERGED_M


def test_baseline_converges_too_but_not_by_T():
    ctrl = GeometricController()
    for off in _offsets(seed=0, n=20, r_min=0.5, r_max=1.0, angle=0.2)[:8]:
        res = simulate(ctrl, REF, LIMITS, duration_s=12.0, initial_offset=off)
        assert res.status.value == "completed", res.message
        assert _error_at(res, T_S) > CONVERGED_M
        late = np.linalg.norm(res.position_error[res.t >= 11.0], axis=1)
        assert late.max() < CONVERGED_M


def test_paper_gains_converge_by_T_from_small_offsets():
    # paper §4: "the error between the initial state of the UAV and the initial state of the
    # reference trajectory is small"
    ctrl = PrescribedTimeController()
    limits = dataclasses.replace(LIMITS, max_torque_nm=5.0)
    for off in _offsets(seed=1, n=6, r_min=0.0, r_max=0.1, angle=0.2):
        res = simulate(ctrl, REF, limits, duration_s=T_S + 0.2, initial_offset=off)
        assert res.status.value == "completed", res.message
        assert np.linalg.norm(res.position_error[res.t >= T_S], axis=1).max() < 1e-6


def test_paper_gains_cannot_fly_a_large_upward_offset():
    # 1 m above the reference the law asks for 73.6 - 9.81 m/s² downwards: negative thrust
    res = simulate(
        PrescribedTimeController(), REF, duration_s=0.2, initial_offset=[0, 0, 1.0] + [0] * 9
    )
    assert res.status.value in ("saturated", "diverged")
    assert res.saturated[0]


def test_paper_disturbance_keeps_the_error_bounded_and_reports_the_bound():
    # the paper's disturbance from t = 10 s; the run stops at 15 s, before its vertical force
    # (10 sin 0.5t N against an 11 N weight) peaks near t = 15.7 s and asks for an 80° tilt
    res = simulate(PrescribedTimeController(), REF, duration_s=15.0, disturbance=PaperDisturbance())
    m = res.metrics()
    assert m["status"] == "completed", res.message
    bound = m["max_position_error_during_disturbance_m"]
    assert bound is not None and 1e-3 < bound < 0.1
    assert m["max_position_error_after_T_m"] < 1e-6  # window [T, disturbance start)
    during = res.t >= 10.0
    assert np.linalg.norm(res.position_error[during], axis=1).max() == pytest.approx(bound)
    assert np.linalg.norm(res.position_error[res.t < 10.0][-1]) < 1e-6


def test_model_feedforward_is_destabilised_by_the_paper_disturbance():
    # documented in prescribed.py: without the measured specific force Θ̇_d is biased by b·d/m
    dist = PaperDisturbance(start_s=10.0, duration_s=5.0)
    res = simulate(
        PrescribedTimeController(feedforward="model"), REF, duration_s=12.5, disturbance=dist
    )
    assert res.status.value == "diverged"


def test_rk4_step_is_converged_at_the_default_rate():
    off = [0.05, -0.05, 0.05, 0, 0, 0, 0.05, 0.0, 0.0, 0, 0, 0]
    coarse = simulate(PrescribedTimeController(), REF, duration_s=1.0, initial_offset=off)
    fine = simulate(
        PrescribedTimeController(), REF, duration_s=1.0, rate_hz=4000.0, initial_offset=off
    )
    # the command is held over a step (zero-order hold), so the error is first order in h
    np.testing.assert_allclose(coarse.state[-1, :3], fine.state[-1, :3], atol=1e-4)


def test_result_table_and_metrics():
    res = simulate(GeometricController(), REF, duration_s=1.0)
    df = res.to_pandas()
    for col in (
        "t",
        "x",
        "y",
        "z",
        "phi",
        "theta",
        "psi",
        "x_d",
        "y_d",
        "z_d",
        "phi_d",
        "theta_d",
        "psi_d",
        "F",
        "tau_x",
        "tau_y",
        "tau_z",
    ):
        assert col in df.columns
    assert len(df) == 1001
    m = res.metrics()
    assert m["controller"] == "baseline" and m["disturbance"] is False
    assert m["max_position_error_after_T_m"] is None  # 1 s run: no samples after T
