"""The shared traj.json schema and trajectory evaluation (``uavbench.core``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from uavbench.core.polynomial import PiecewisePolynomial, Trajectory
from uavbench.core.trajfile import (
    FORMAT,
    read_trajectory,
    trajectory_fields,
    trajectory_from_dict,
)


def _random_trajectory(rng: np.random.Generator, m: int = 4, order: int = 7) -> Trajectory:
    T = rng.uniform(0.5, 6.0, size=m)
    pos = PiecewisePolynomial(rng.normal(size=(m, order + 1, 3)), T)
    yaw = PiecewisePolynomial(rng.normal(size=(m, order + 1, 1)), T)
    cp = rng.normal(size=(m + 1, 4))
    return Trajectory(pos, yaw, control_points=cp)


def test_evaluation_matches_numpy_polynomials_in_local_time():
    """Independent check: numpy's Polynomial in un-normalised local time, derivatives too."""
    rng = np.random.default_rng(11)
    traj = _random_trajectory(rng)
    local = traj.position.local_coefficients()
    ts = rng.uniform(0.0, traj.duration, size=200)
    P, Y = traj.sample(ts, 4)
    yaw_local = traj.yaw.local_coefficients()[:, :, 0]
    for t, p, y in zip(ts, P, Y, strict=True):
        i = int(np.searchsorted(traj.breaks, t, side="right") - 1)
        tau = t - traj.breaks[i]
        for k in range(5):
            for d in range(3):
                poly = np.polynomial.Polynomial(local[i, :, d]).deriv(k)
                assert p[k, d] == pytest.approx(poly(tau), rel=1e-9, abs=1e-9)
            assert y[k] == pytest.approx(
                np.polynomial.Polynomial(yaw_local[i]).deriv(k)(tau), rel=1e-9, abs=1e-9
            )
    # evaluate, evaluate_many and sample agree; times are clamped
    p0, y0 = traj.evaluate(ts[0])
    np.testing.assert_array_equal(p0, P[0])
    np.testing.assert_array_equal(traj.evaluate_many(ts)[0], P)
    np.testing.assert_array_equal(traj.evaluate(-3.0)[0], traj.evaluate(0.0)[0])
    np.testing.assert_array_equal(
        traj.evaluate(traj.duration + 3)[0], traj.evaluate(traj.duration)[0]
    )


def test_written_fields_read_back_to_the_same_trajectory(tmp_path):
    rng = np.random.default_rng(12)
    traj = _random_trajectory(rng)
    fields = trajectory_fields(traj, order=7)
    assert fields["format"] == FORMAT
    assert fields["duration_s"] == pytest.approx(traj.duration)
    path = tmp_path / "traj.json"
    path.write_text(json.dumps(fields))
    back = read_trajectory(path)
    ts = np.linspace(0, traj.duration, 999)
    for a, b in zip(back.sample(ts, 4), traj.sample(ts, 4), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-9)
    np.testing.assert_array_equal(back.control_points, traj.control_points)


def test_no_trajectory_is_written_as_empty_lists_and_refused_on_reading():
    fields = trajectory_fields(None, order=7)
    assert fields["segment_times_s"] == [] and fields["coefficients"]["yaw"] == []
    with pytest.raises(ValueError, match="no trajectory"):
        trajectory_from_dict({**fields, "status": "solver-failure"})


def _valid() -> dict:
    traj = _random_trajectory(np.random.default_rng(13), m=2)
    return json.loads(json.dumps(trajectory_fields(traj, order=7)))


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.__setitem__("format", "other/2"), "^format"),
        (lambda d: d.__setitem__("order", 6), "^order"),
        (lambda d: d.__setitem__("order", True), "^order"),
        (lambda d: d.__setitem__("segment_times_s", "1.0"), "^segment_times_s"),
        (lambda d: d.__setitem__("segment_times_s", [1.0, float("nan")]), "^segment_times_s"),
        (lambda d: d["coefficients"].__setitem__("x", [[0.0] * 8]), r"^coefficients\.x"),
        (lambda d: d["coefficients"]["z"][1].__setitem__(2, float("inf")), r"^coefficients\.z"),
        (lambda d: d["coefficients"].__setitem__("yaw", 3), r"^coefficients\.yaw"),
        (lambda d: d.__setitem__("control_points", [[0, 0, 0, 0]]), "^control_points"),
        (lambda d: d.__setitem__("coefficients", []), "^coefficients"),
    ],
)
def test_refusals_name_the_field(mutate, field):
    data = _valid()
    trajectory_from_dict(data)  # the unmutated file is valid
    mutate(data)
    with pytest.raises(ValueError, match=field):
        trajectory_from_dict(data)


def test_both_rooms_read_one_file_to_identical_numbers(tmp_path):
    """The control room's reference and the trajectory room's loader share one evaluation."""
    from uavbench.control.reference import load_reference
    from uavbench.trajectory.files import load_trajectory

    path = tmp_path / "traj.json"
    path.write_text(json.dumps(_valid()))
    ref, traj = load_reference(path), load_trajectory(path)
    ts = np.linspace(-1.0, traj.duration + 1.0, 501)
    for a, b in zip(ref.evaluate_many(ts), traj.sample(ts, 4), strict=True):
        np.testing.assert_array_equal(a, b)
