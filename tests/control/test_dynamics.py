"""Rigid-body model: J and C (Christoffel) vs Euler-Lagrange and Newton-Euler; energy; hover."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uavbench.control import (
    PAPER_QUADROTOR,
    coriolis_matrix,
    euler_rate_matrix,
    inertia_matrix,
    quadrotor_dynamics,
    rotation_matrix,
    rotational_kinetic_energy,
    scalar_inertia_coriolis,
    simulate,
)
from uavbench.control.base import Command
from uavbench.control.reference import LissajousReference

INERTIA = PAPER_QUADROTOR.inertia_kgm2
#: central-difference step and the agreement it allows
FD_STEP = 1e-6
FD_ATOL = 1e-9


def _random_states(seed: int, n: int = 25):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform([-1.2, -1.2, -np.pi], [1.2, 1.2, np.pi])
        qd = rng.uniform(-3.0, 3.0, 3)
        yield q, qd


def test_coriolis_matches_euler_lagrange_by_finite_differences():
    # d/dt(∂T/∂q̇) - ∂T/∂q at q̈ = 0 is J̇ q̇ - ∂T/∂q; it must equal C q̇
    for q, qd in _random_states(0):
        jdot = (
            inertia_matrix(q + FD_STEP * qd, INERTIA) - inertia_matrix(q - FD_STEP * qd, INERTIA)
        ) / (2 * FD_STEP)
        dT = np.array(
            [
                (
                    rotational_kinetic_energy(q + FD_STEP * e, qd, INERTIA)
                    - rotational_kinetic_energy(q - FD_STEP * e, qd, INERTIA)
                )
                / (2 * FD_STEP)
                for e in np.eye(3)
            ]
        )
        c = coriolis_matrix(q, qd, INERTIA)
        np.testing.assert_allclose(c @ qd, jdot @ qd - dT, atol=FD_ATOL)
        # the Christoffel choice makes J̇ - 2C skew-symmetric
        s = jdot - 2 * c
        np.testing.assert_allclose(s, -s.T, atol=FD_ATOL)


def test_rotational_dynamics_match_body_frame_newton_euler():
    # independent model: I ω̇ + ω × I ω = M with ω = W Θ̇ and M = W⁻ᵀ τ
    rng = np.random.default_rng(1)
    inertia = np.diag(INERTIA)
    for q, qd in _random_states(2):
        tau = rng.uniform(-0.05, 0.05, 3)
        x = np.concatenate([np.zeros(6), q, qd])
        qdd = quadrotor_dynamics(0.0, x, [0.0, *tau], PAPER_QUADROTOR)[9:]
        w_mat = euler_rate_matrix(q)
        wdot = (euler_rate_matrix(q + FD_STEP * qd) - euler_rate_matrix(q - FD_STEP * qd)) / (
            2 * FD_STEP
        )
        omega = w_mat @ qd
        moment = np.linalg.solve(w_mat.T, tau)
        omega_dot = np.linalg.solve(inertia, moment - np.cross(omega, inertia @ omega))
        expected = np.linalg.solve(w_mat, omega_dot - wdot @ qd)
        np.testing.assert_allclose(qdd, expected, rtol=1e-6, atol=1e-7)


def test_inertia_matrix_is_symmetric_positive_definite_away_from_gimbal_lock():
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.uniform([-np.pi, -np.pi / 2 + 0.05, -np.pi], [np.pi, np.pi / 2 - 0.05, np.pi])
        j = inertia_matrix(q, INERTIA)
        assert np.array_equal(j, j.T)
        assert np.linalg.eigvalsh(j).min() > 0
        # J = WᵀIW, so det J = I11 I22 I33 cos²θ
        assert np.linalg.det(j) == pytest.approx(np.prod(INERTIA) * np.cos(q[1]) ** 2, rel=1e-9)
    assert np.linalg.eigvalsh(inertia_matrix([0.3, np.pi / 2, 0.0], INERTIA)).min() < 1e-12


def test_scalar_core_matches_the_matrix_functions():
    # the simulator and the prescribed-time law use the scalar core; the tests above check
    # the matrix functions, so the two must agree
    for q, qd in _random_states(5):
        sf, cf, st, ct = np.sin(q[0]), np.cos(q[0]), np.sin(q[1]), np.cos(q[1])
        j13, j22, j23, j33, *cqd = scalar_inertia_coriolis(sf, cf, st, ct, *qd, *INERTIA)
        j = inertia_matrix(q, INERTIA)
        np.testing.assert_allclose([j[0, 2], j[1, 1], j[1, 2], j[2, 2]], [j13, j22, j23, j33])
        np.testing.assert_allclose(cqd, coriolis_matrix(q, qd, INERTIA) @ qd, atol=1e-13)


def test_rotation_matrix_is_a_rotation():
    for q, _ in _random_states(4):
        r = rotation_matrix(q)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)


class _Constant:
    """Open-loop command (for the energy and hover tests)."""

    name = "constant"

    def __init__(self, thrust_n: float):
        self.thrust_n = thrust_n

    def __call__(self, t, state, reference):
        return Command(self.thrust_n, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_simulator_conserves_rotational_energy_without_torque_and_gravity():
    params = dataclasses.replace(PAPER_QUADROTOR, gravity_mps2=0.0)
    # spin mostly about the major axis (stable), with nutation, so the Euler angles stay regular
    q0, qd0 = np.array([0.2, -0.3, 0.5]), np.array([0.8, -0.6, 4.0])
    x0 = np.concatenate([np.zeros(6), q0, qd0])
    res = simulate(
        _Constant(0.0), LissajousReference(duration=5.0), params, initial_state=x0, duration_s=5.0
    )
    assert res.status.value == "completed"
    energy = [rotational_kinetic_energy(s[6:9], s[9:12], INERTIA) for s in res.state[::100]]
    np.testing.assert_allclose(energy, energy[0], rtol=1e-6)
    # the attitude really moved (the test is not trivially satisfied)
    assert np.ptp(res.state[:, 6]) > 0.5


def test_hover_holds_position_with_zero_drift():
    x0 = np.array([1.0, -2.0, 5.0, 0, 0, 0, 0, 0, 0.7, 0, 0, 0])
    res = simulate(
        _Constant(PAPER_QUADROTOR.hover_thrust_n),
        LissajousReference(duration=10.0),
        initial_state=x0,
        duration_s=10.0,
    )
    drift = np.abs(res.state[:, :6] - x0[:6]).max()
    assert drift < 1e-9
    assert np.abs(res.state[:, 6:] - x0[6:]).max() < 1e-12


@pytest.mark.parametrize("name", ["prescribed", "baseline"])
def test_controllers_hover_on_a_constant_reference(name):
    from uavbench.control import make_controller

    ref = LissajousReference(duration=10.0, amplitude_m=(0, 0, 0), yaw_amplitude_rad=0.0)
    res = simulate(make_controller(name), ref, duration_s=10.0)
    assert res.status.value == "completed"
    assert np.abs(res.position_error).max() < 1e-9
    np.testing.assert_allclose(res.command[:, 0], PAPER_QUADROTOR.hover_thrust_n, rtol=1e-12)
