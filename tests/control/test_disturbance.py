"""The paper's disturbance (§4) as a pulse: zero outside its window, the paper's values inside."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavbench.control import PaperDisturbance
from uavbench.control.disturbance import DEFAULT_PULSE_S, DEFAULT_START_S


def _paper(t: float) -> list[float]:
    """d_p, d_a of paper §4 written out independently of the class."""
    return [
        10 * math.sin(t),
        10 * math.sin(t),
        10 * math.sin(0.5 * t),
        0.1 * math.sin(t),
        0.1 * math.cos(t),
        0.2 * math.sin(0.5 * t),
    ]


def test_default_is_a_one_second_pulse_from_ten_seconds():
    d = PaperDisturbance()
    assert (d.start_s, d.duration_s, d.end_s) == (DEFAULT_START_S, DEFAULT_PULSE_S, 11.0)
    assert (DEFAULT_START_S, DEFAULT_PULSE_S) == (10.0, 1.0)
    assert not d.is_persistent and d.label == "pulse 10-11 s"
    info = d.to_dict()
    assert info["reading"] == "pulse" and info["end_s"] == 11.0 and info["duration_s"] == 1.0


def test_pulse_is_zero_outside_its_window_and_the_papers_values_inside():
    d = PaperDisturbance()
    ts = np.linspace(0.0, 30.0, 30001)  # 1 ms grid, both edges on it
    out = d(ts)
    assert out.shape == (ts.size, 6)
    inside = (ts >= 10.0) & (ts < 11.0)
    assert inside.sum() == 1000
    assert not out[~inside].any()  # exactly zero, every component
    expected = np.array([_paper(t) for t in ts[inside]])
    np.testing.assert_allclose(out[inside], expected, rtol=0, atol=1e-12)
    # the signals use absolute time: no restart at the switch-on
    np.testing.assert_allclose(d([10.0])[0, :3], [-5.4402, -5.4402, -9.5892], atol=1e-4)
    assert not d([11.0]).any() and d([10.999]).any()


def test_persistent_stress_case_never_switches_off():
    d = PaperDisturbance.persistent()
    assert d.is_persistent and math.isinf(d.end_s)
    assert "stress test" in d.label and d.to_dict()["duration_s"] is None
    ts = np.array([9.999, 10.0, 25.0, 1000.0])
    out = d(ts)
    assert not out[0].any()
    np.testing.assert_allclose(out[1:], [_paper(t) for t in ts[1:]], atol=1e-12)


@pytest.mark.parametrize("kwargs", [{"duration_s": 0.0}, {"duration_s": -1}, {"start_s": -1}])
def test_bad_window_is_rejected_naming_the_field(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        PaperDisturbance(**kwargs)
