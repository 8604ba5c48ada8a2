"""Desired roll/pitch (paper eqs. 19-20) invert the thrust direction; derivatives are exact."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.control.dynamics import thrust_direction
from uavbench.control.flatness import desired_roll_pitch, limit_tilt


def test_eqs_19_20_invert_the_thrust_direction():
    rng = np.random.default_rng(0)
    for _ in range(100):
        phi, theta = rng.uniform(-1.4, 1.4, 2)
        psi = rng.uniform(-np.pi, np.pi)
        ua = rng.uniform(1, 30) * thrust_direction([phi, theta, psi])
        out = desired_roll_pitch(ua, [0, 0, 0], [0, 0, 0], psi, 0.0, 0.0)
        assert out[0] == pytest.approx(phi, abs=1e-9)
        assert out[1] == pytest.approx(theta, abs=1e-9)


def _curve(t):
    ua = np.array([2 * np.sin(1.3 * t), -1.5 * np.cos(0.7 * t), 9.81 + np.sin(2.1 * t)])
    ua_d = np.array([2.6 * np.cos(1.3 * t), 1.05 * np.sin(0.7 * t), 2.1 * np.cos(2.1 * t)])
    ua_dd = np.array([-3.38 * np.sin(1.3 * t), 0.735 * np.cos(0.7 * t), -4.41 * np.sin(2.1 * t)])
    psi = 0.8 * np.sin(0.5 * t), 0.4 * np.cos(0.5 * t), -0.2 * np.sin(0.5 * t)
    return ua, ua_d, ua_dd, psi


def test_derivatives_match_central_differences_along_a_curve():
    h = 1e-5
    for t in np.linspace(0, 6, 13):
        ua, ua_d, ua_dd, psi = _curve(t)
        out = desired_roll_pitch(ua, ua_d, ua_dd, *psi)
        plus = desired_roll_pitch(*_curve(t + h)[:3], *_curve(t + h)[3])
        minus = desired_roll_pitch(*_curve(t - h)[:3], *_curve(t - h)[3])
        for i in range(4):  # φ, θ -> φ̇, θ̇ -> φ̈, θ̈
            assert (plus[i] - minus[i]) / (2 * h) == pytest.approx(out[i + 2], rel=1e-6, abs=1e-8)


def test_tilt_limit_keeps_the_vertical_part_and_its_derivatives_are_exact():
    max_tilt = np.radians(10.0)  # the curve's tilt exceeds 10 deg at most times
    h = 1e-5
    limited_somewhere = False
    for t in np.linspace(0, 6, 13):
        ua, ua_d, ua_dd, _ = _curve(t)
        out, out_d, out_dd, limited = limit_tilt(ua, ua_d, ua_dd, max_tilt)
        tilt = np.arctan2(np.hypot(out[0], out[1]), out[2])
        assert tilt <= max_tilt + 1e-12 and out[2] == ua[2]
        if not limited:
            assert np.array_equal(out, ua)
            continue
        limited_somewhere = True
        assert tilt == pytest.approx(max_tilt)
        plus = limit_tilt(*_curve(t + h)[:3], max_tilt)
        minus = limit_tilt(*_curve(t - h)[:3], max_tilt)
        np.testing.assert_allclose((np.array(plus[0]) - minus[0]) / (2 * h), out_d, rtol=1e-6)
        np.testing.assert_allclose((np.array(plus[1]) - minus[1]) / (2 * h), out_dd, rtol=1e-5)
    assert limited_somewhere
    assert limit_tilt([5.0, 0.0, 1.0], [1, 1, 1], [0, 0, 0], np.inf)[3] is False
