"""Bending-mode integration and the IMU model: analytic free response, exact discretisation against a
fine-step integration, sensor outputs of 2.57-2.58 for known modal states."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aresi_cosim.components.common.quaternion import error_quaternion, quat_from_euler123
from aresi_cosim.components.flex.modes import ModalDynamics, load_modes
from aresi_cosim.components.flex.sensors import FlexSensors


def test_free_response_is_the_damped_oscillation():
    """eta(0) = 1, eta_dot(0) = 0, no force: eta = e^{-zeta w t}(cos wd t + zeta w / wd sin wd t)."""
    w, z = 6.0469, 0.005
    m = ModalDynamics(np.full(6, w), z, np.zeros((3, 6)))
    m.eta[:] = 1.0
    wd = w * math.sqrt(1 - z * z)
    for k in range(1, 501):
        m.step((0.0, 0.0, 0.0), 0.01)
        t = 0.01 * k
        exact = math.exp(-z * w * t) * (math.cos(wd * t) + z * w / wd * math.sin(wd * t))
        assert m.eta[0] == pytest.approx(exact, abs=1e-12)


def test_zoh_update_is_exact_for_a_held_force():
    """One 0.1 s step with the force held equals a tight-tolerance ODE integration of 2.56."""
    d = load_modes()
    m = ModalDynamics(d.frequency, d.zeta, d.phi)
    m.eta[:] = np.linspace(-1, 1, 6)
    m.eta_dot[:] = np.linspace(2, -2, 6)
    x0 = np.concatenate([m.eta, m.eta_dot])
    force = np.array([3.0e6, -2.0e4, 5.0e4])
    u = d.phi.T @ force
    w2 = d.frequency**2
    c = 2 * d.zeta * d.frequency

    def rhs(t, x):
        return np.concatenate([x[6:], u - w2 * x[:6] - c * x[6:]])

    sol = solve_ivp(rhs, (0, 0.1), x0, rtol=1e-12, atol=1e-12)
    m.step(force, 0.1)
    np.testing.assert_allclose(np.concatenate([m.eta, m.eta_dot]), sol.y[:, -1], rtol=1e-9, atol=1e-10)


def sensors_with(eta, eta_dot, q, rates, **params):
    s = FlexSensors(**params)
    s.set(q1=q[0], q2=q[1], q3=q[2], q4=q[3], p=rates[0], q=rates[1], r=rates[2])
    s.initialize(0.0)
    s.modes.eta[:] = eta
    s.modes.eta_dot[:] = eta_dot
    s.evaluate()
    return s


def test_sensor_outputs_follow_257_258():
    """For known modal states: 2 q_e(measured) = 2 q_e(true) + Psi eta to first order, and the rates
    are omega + Psi eta_dot, with the command equal to the true attitude (q_e(true) = identity)."""
    d = load_modes()
    q = quat_from_euler123(0.4, -0.3, 1.2)
    eta = np.array([2.0, -1.0, 0.5, 0.3, -0.8, 0.1])
    eta_dot = np.array([-5.0, 3.0, 1.0, -2.0, 4.0, 0.5])
    s = sensors_with(eta, eta_dot, q, (0.01, -0.02, 0.03))
    qe = error_quaternion(q, (s.q1m, s.q2m, s.q3m, s.q4m))
    np.testing.assert_allclose(2 * np.array(qe[:3]), d.psi @ eta, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose([s.pm, s.qm, s.rm], np.array([0.01, -0.02, 0.03]) + d.psi @ eta_dot, rtol=1e-12)
    assert s.qm != pytest.approx(-0.02)  # the bending term is really there


def test_ideal_sensors_and_rate_gyro_location():
    q = quat_from_euler123(0.1, 0.2, 0.3)
    eta = np.ones(6)
    s = sensors_with(eta, eta, q, (0.0, 0.0, 0.0), modes_enabled=0)
    np.testing.assert_allclose([s.q1m, s.q2m, s.q3m, s.q4m], q, atol=1e-15)
    s2 = sensors_with(np.zeros(6), eta, q, (0.0, 0.0, 0.0), rate_psi_scale_1=-2.0)
    d = load_modes()
    np.testing.assert_allclose([s2.pm, s2.qm, s2.rm], d.psi @ (eta * np.array([-2, 1, 1, 1, 1, 1])), rtol=1e-12)


def test_seeded_noise_is_reproducible():
    q = quat_from_euler123(0.1, 0.2, 0.3)

    def series(seed):
        s = sensors_with(np.zeros(6), np.zeros(6), q, (0, 0, 0), noise_seed=seed, rate_noise=1e-3,
                         attitude_noise=1e-4)
        out = []
        for k in range(20):
            s.step(0.01 * k, 0.01)
            out.append((s.qm, s.q2m))
        return np.array(out)

    np.testing.assert_array_equal(series(7), series(7))
    assert not np.array_equal(series(7), series(8))
    assert series(7)[:, 0].std() == pytest.approx(1e-3, rel=0.5)
