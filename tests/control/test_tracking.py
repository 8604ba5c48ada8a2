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
from uavbench.control.params import with_limits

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
    assert res.saturation["vertical_accel"]["first_s"] == 0.0


def test_pulse_disturbance_is_rejected_and_the_windows_mean_what_they_say():
    # the paper's disturbance as the default 1 s pulse from t = 10 s, the paper's law
    res = simulate(PrescribedTimeController(), REF, duration_s=17.0, disturbance=PaperDisturbance())
    m = res.metrics()
    assert m["status"] == "completed" and m["reason"] == "", m["reason"]
    assert m["controller_params"]["feedforward"] == "model"
    w = m["windows_s"]
    assert w["after_T"] == [5.0, 17.0] and w["before_disturbance"] == [5.0, 10.0]
    assert w["during_disturbance"] == [10.0, 11.0] and w["recovery"] == [11.0, 16.0]
    assert w["after_recovery"] == [16.0, 17.0]
    ep = np.linalg.norm(res.position_error, axis=1)

    def window_max(lo, hi):
        return ep[(res.t >= lo) & (res.t < hi)].max()

    assert m["max_position_error_before_disturbance_m"] == pytest.approx(window_max(5, 10))
    assert m["max_position_error_during_disturbance_m"] == pytest.approx(window_max(10, 11))
    assert m["max_position_error_after_recovery_m"] == pytest.approx(ep[res.t >= 16].max())
    # after T means to the end, so it covers the disturbance's effect too
    assert m["max_position_error_after_T_m"] == pytest.approx(ep[res.t >= 5].max())
    assert m["max_position_error_before_disturbance_m"] < 1e-6
    assert 1e-3 < m["max_position_error_during_disturbance_m"] < 0.1
    # converged within T of the pulse's end, back to the undisturbed level
    assert m["max_position_error_after_recovery_m"] < 1e-6


def test_undisturbed_run_is_measured_over_the_same_windows():
    res = simulate(
        PrescribedTimeController(), REF, duration_s=17.0, disturbance_window_s=(10.0, 11.0)
    )
    m = res.metrics()
    assert m["disturbance"] is False and m["windows_s"]["after_recovery"] == [16.0, 17.0]
    assert m["max_position_error_during_disturbance_m"] < 1e-6


def test_persistent_disturbance_status_reasons():
    # the stress test: the paper's law diverges, and says which bound it crossed and when
    dist = PaperDisturbance.persistent()
    res = simulate(PrescribedTimeController(), REF, duration_s=17.0, disturbance=dist)
    m = res.metrics()
    assert m["status"] == "diverged"
    div = m["divergence"]
    assert div["bound"] == "tilt" and div["limit_deg"] == pytest.approx(85.0)
    assert abs(div["value_deg"]) > 85.0 and 10.0 < div["t_s"] < 17.0
    assert res.t[-1] == pytest.approx(div["t_s"] - 1e-3)  # stopped there
    assert f"t={div['t_s']:.4f} s" in m["reason"] and "85 deg bound" in m["reason"]
    assert m["max_position_error_after_recovery_m"] is None  # persistent: no such window
    # with the measured specific force it flies on, clamped where the vertical
    # disturbance nearly cancels the weight (t near 15.7 s)
    res = simulate(
        PrescribedTimeController(feedforward="measured"), REF, duration_s=17.0, disturbance=dist
    )
    m = res.metrics()
    assert m["status"] == "saturated" and m["divergence"] is None
    sat = m["saturation"]["vertical_accel"]
    assert sat["steps"] == int(res.saturated.sum()) > 0
    assert 15.0 < sat["first_s"] <= sat["last_s"] < 16.5
    assert f"on {sat['steps']} steps" in m["reason"] and "downwards" in m["reason"]


def test_realistic_limits_saturate_under_the_pulse_and_say_which():
    limits = with_limits("realistic")
    res = simulate(
        PrescribedTimeController(params=limits),
        REF,
        limits,
        duration_s=17.0,
        disturbance=PaperDisturbance(),
    )
    m = res.metrics()
    assert m["status"] == "saturated"
    assert m["limits"]["thrust_to_weight"] == pytest.approx(2.0)
    assert m["limits"]["max_tilt_deg"] == pytest.approx(45.0)
    thrust = m["saturation"]["thrust_max"]
    assert thrust["steps"] > 0 and 10.0 <= thrust["first_s"] < 11.0
    assert res.command[:, 0].max() <= limits.max_thrust_n * (1 + 1e-12)
    assert m["saturation"]["tilt"]["steps"] > 0
    assert "thrust clipped at 21.97 N" in m["reason"] and "tilt limited to 45 deg" in m["reason"]
    # clipped during the pulse only, and it still recovers
    assert m["max_position_error_after_recovery_m"] < 1e-6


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


def test_limit_sets_by_name():
    none, realistic = with_limits("none"), with_limits("realistic")
    assert not none.has_limits and realistic.has_limits
    assert realistic.max_thrust_n == pytest.approx(2.0 * PAPER_QUADROTOR.hover_thrust_n)
    assert np.degrees(realistic.max_tilt_rad) == pytest.approx(45.0)
    assert none.limits_dict()["max_thrust_n"] is None
    with pytest.raises(ValueError, match="limits 'tight'"):
        with_limits("tight")


def test_divergence_reason_names_the_bound_and_a_one_step_blow_up():
    from uavbench.control.simulate import _divergence

    x = [0.0] * 12
    x[7] = np.deg2rad(86.0)
    msg, rec = _divergence(x, 0.0, 12.5)
    assert msg.startswith("pitch 86.0 deg crossed the 85 deg bound at t=12.5000 s")
    assert rec["bound"] == "tilt" and rec["angle"] == "pitch"
    x[6] = np.deg2rad(-3017.8)  # one RK4 step near the Euler singularity
    msg, rec = _divergence(x, 0.0, 12.0)
    assert "roll -3017.8 deg (the attitude blew up within one step)" in msg
    x = [0.0] * 12
    msg, rec = _divergence(x, 30.0**2, 1.0)
    assert rec == {
        "bound": "position_error",
        "t_s": 1.0,
        "value_m": 30.0,
        "limit_m": rec["limit_m"],
    }
    x[9] = float("nan")
    assert _divergence(x, 0.0, 2.0)[1]["bound"] == "non_finite"
