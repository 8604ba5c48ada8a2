"""The traj.json adapter and the closed-form reference follow the reference contract."""

from __future__ import annotations

import json

import numpy as np
import pytest

from uavbench.control.reference import (
    LissajousReference,
    PolynomialReference,
    load_reference,
    sample_reference,
)


def test_polynomial_reference_evaluates_local_time_polynomials(quintic_traj):
    data = quintic_traj([[0, 0, 1, 0], [3, 2, 2, 0.5], [5, 5, 3, 1.0]], [6.0, 8.0])
    ref = PolynomialReference.from_dict(data)
    assert ref.duration == 14.0
    for t in (0.0, 2.0, 6.0, 9.5, 14.0):
        seg, tau = (0, t) if t < 6 else (1, t - 6)
        pos, yaw = ref.evaluate(t)
        assert pos.shape == (5, 3) and yaw.shape == (5,)
        for j, key in enumerate(("x", "y", "z", "yaw")):
            poly = np.polynomial.Polynomial(data["coefficients"][key][seg])
            for k in range(5):
                expected = poly.deriv(k)(tau) if k else poly(tau)
                got = pos[k, j] if j < 3 else yaw[k]
                assert got == pytest.approx(expected, abs=1e-12)
    # waypoints hit at the joints, rest at the ends, clamped outside [0, duration]
    np.testing.assert_allclose(ref.evaluate(6.0)[0][0], [3, 2, 2], atol=1e-12)
    np.testing.assert_allclose(ref.evaluate(-1.0)[0], ref.evaluate(0.0)[0])
    np.testing.assert_allclose(ref.evaluate(99.0)[0][0], [5, 5, 3], atol=1e-12)
    np.testing.assert_allclose(ref.evaluate(14.0)[0][1:3], 0.0, atol=1e-12)
    pos, yaw = ref.evaluate(3.0, order=2)
    assert pos.shape == (3, 3) and yaw.shape == (3,)


def test_load_reference_reads_traj_json(traj_file):
    ref = load_reference(traj_file)
    assert ref.duration == pytest.approx(14.0)


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.pop("coefficients"), "coefficients"),
        (lambda d: d["coefficients"].pop("yaw"), "yaw"),
        (lambda d: d.__setitem__("segment_times_s", [6.0, -1.0]), "segment_times_s"),
        (lambda d: d.__setitem__("segment_times_s", [6.0]), "coefficients.x"),
        (lambda d: d["coefficients"]["x"][0].__setitem__(0, "a"), "coefficients.x"),
        (lambda d: d.__setitem__("order", 3), "order"),
    ],
)
def test_bad_traj_json_names_the_field(quintic_traj, mutate, field):
    data = quintic_traj([[0, 0, 1, 0], [3, 2, 2, 0.5], [5, 5, 3, 1.0]], [6.0, 8.0])
    mutate(data)
    with pytest.raises(ValueError, match=field):
        PolynomialReference.from_dict(json.loads(json.dumps(data)))


def test_lissajous_derivatives_match_central_differences():
    ref = LissajousReference(duration=30.0)
    h = 1e-5
    for t in (1.0, 7.3, 20.0):
        pos, yaw = ref.evaluate(t)
        pp, yp = ref.evaluate(t + h)
        pm, ym = ref.evaluate(t - h)
        np.testing.assert_allclose((pp[:-1] - pm[:-1]) / (2 * h), pos[1:], rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose((yp[:-1] - ym[:-1]) / (2 * h), yaw[1:], rtol=1e-6, atol=1e-9)


class _OnlyEvaluate:
    """A reference with the bare contract (no evaluate_many)."""

    def __init__(self, inner):
        self.inner, self.duration = inner, inner.duration

    def evaluate(self, t, order=4):
        return self.inner.evaluate(t, order)


def test_sample_reference_uses_the_bare_contract_too():
    ref = LissajousReference(duration=5.0)
    ts = np.linspace(0, 5, 11)
    np.testing.assert_allclose(sample_reference(_OnlyEvaluate(ref), ts), sample_reference(ref, ts))
