"""κ = (μ1 χ1)^(h+2): exact derivatives, continuity, and the gains equal the paper's ε, z form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from uavbench.control.timescale import PrescribedTimeScale, gain_schedule

SCALE = PrescribedTimeScale()  # paper §4: T = 5 s, h = 2, t1 = 0.5 s
FD_STEP = 1e-5
FD_RTOL = 1e-6


@pytest.mark.parametrize("t", [0.05, 0.3, 0.49, 0.51, 1.0, 2.5, 3.2, 3.4, 4.5, 4.95, 4.999])
def test_kappa_derivatives_match_central_differences(t):
    k = SCALE.kappa(t, 4)
    kp, km = SCALE.kappa(t + FD_STEP, 4), SCALE.kappa(t - FD_STEP, 4)
    for order in range(4):
        fd = (kp[order] - km[order]) / (2 * FD_STEP)
        assert fd == pytest.approx(k[order + 1], rel=FD_RTOL, abs=FD_RTOL)


def test_p_derivatives_match_central_differences_on_both_formula_branches():
    # y = a (T - s) crosses the series/direct switch at y = 0.3
    a = math.pi / (4 * (SCALE.T_s - SCALE.t1_s))
    for t in (SCALE.T_s - 0.3 / a - 1e-3, SCALE.T_s - 0.3 / a + 1e-3):
        p = SCALE.p(t)
        pp, pm = SCALE.p(t + FD_STEP), SCALE.p(t - FD_STEP)
        for order in range(4):
            assert (pp[order] - pm[order]) / (2 * FD_STEP) == pytest.approx(p[order + 1], rel=1e-6)


def test_kappa_is_continuous_and_bounded_by_the_tangent_segment():
    n = SCALE.h + 2
    c_star = math.pi * SCALE.T_s / (2 * (SCALE.T_s - SCALE.t1_s))
    assert SCALE.C_effective == pytest.approx(c_star)
    assert SCALE.kappa(SCALE.T_s - 1e-9, 0)[0] == pytest.approx(c_star**n, rel=1e-7)
    assert SCALE.kappa(SCALE.T_s, 0)[0] == pytest.approx(c_star**n)
    left = SCALE.kappa(SCALE.t1_s - 1e-12, 0)[0]
    assert SCALE.kappa(SCALE.t1_s, 0)[0] == pytest.approx(left, rel=1e-9)
    ts = np.linspace(0, 6, 2001)
    ks = np.array([SCALE.kappa(t, 0)[0] for t in ts])
    assert ks[0] == 1.0 and np.all(np.diff(ks) >= 0) and ks.max() <= c_star**n * (1 + 1e-12)
    # the product formula agrees with μ1·χ1 as printed in the paper
    for t in (0.7, 2.0, 4.0, 4.9):
        mu1 = SCALE.T_s / (SCALE.T_s - t)
        chi1 = 1 - math.tan(math.pi / 4 * (t - SCALE.t1_s) / (SCALE.T_s - SCALE.t1_s))
        assert SCALE.p(t, 0)[0] == pytest.approx(mu1 * chi1, rel=1e-12)


def test_integral_of_kappa_over_T_is_as_documented():
    total, _ = quad(lambda t: SCALE.kappa(t, 0)[0], 0, SCALE.T_s, points=[SCALE.t1_s], limit=200)
    assert total == pytest.approx(16.84, abs=0.01)


def test_gain_schedule_equals_the_papers_epsilon_and_z_terms():
    rng = np.random.default_rng(0)
    rho1, rho1p = 1.0, 40.0
    for t in (0.2, 1.3, 4.7):
        k = SCALE.kappa(t, 4)
        (a, *_), (b, *_) = gain_schedule(k, rho1, rho1p)
        for _ in range(5):
            x1, x2 = rng.normal(size=2)
            eps1 = 2 * k[1] * x2 / k[0] + k[2] * x1 / k[0]
            eps2 = rho1p * k[1] * x1 / k[0] + rho1p * x2
            z = k[1] * x1 + k[0] * x2 + rho1p * k[0] * x1  # ω̇ + ρ1p ω with ω = κ x1
            assert a * x1 + b * x2 == pytest.approx(-(eps1 + eps2) - rho1 * z, rel=1e-12)


def test_gain_schedule_derivatives_match_central_differences():
    t = 2.0
    (a, ad, add), (b, bd, bdd) = gain_schedule(SCALE.kappa(t, 4), 1.0, 40.0)
    (ap, adp, _), (bp, bdp, _) = gain_schedule(SCALE.kappa(t + FD_STEP, 4), 1.0, 40.0)
    (am, adm, _), (bm, bdm, _) = gain_schedule(SCALE.kappa(t - FD_STEP, 4), 1.0, 40.0)
    assert (ap - am) / (2 * FD_STEP) == pytest.approx(ad, rel=1e-6)
    assert (adp - adm) / (2 * FD_STEP) == pytest.approx(add, rel=1e-6)
    assert (bp - bm) / (2 * FD_STEP) == pytest.approx(bd, rel=1e-6)
    assert (bdp - bdm) / (2 * FD_STEP) == pytest.approx(bdd, rel=1e-6)


@pytest.mark.parametrize(
    "kwargs", [{"T_s": 0}, {"h": 0}, {"h": 1.5}, {"t1_s": 5.0}, {"t1_s": 0.0}, {"C": -1.0}]
)
def test_invalid_time_scale_parameters_are_rejected(kwargs):
    with pytest.raises(ValueError):
        PrescribedTimeScale(**kwargs)
