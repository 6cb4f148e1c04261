"""Torque-free rigid-body motion (A.4, 2.12) conserves angular momentum and energy; the vehicle's
integration does not depend on the communication step beyond sub-stepping."""

import numpy as np
import pytest

from aresi_cosim.components.common.quaternion import dcm_from_quat, normalize, quat_derivative
from aresi_cosim.components.vehicle.dynamics import VehicleDynamics
from aresi_cosim.components.vehicle.rigid_body import body_rate_derivative, rk4_step

INERTIA = np.array([[1.2634e6, -1.5925e3, 5.5250e4], [-1.5925e3, 2.8797e8, -1.5263e3],
                    [5.5250e4, -1.5263e3, 2.8798e8]])  # eq 2.59


def f(t, x):
    w = x[4:]
    return np.concatenate([quat_derivative(x[:4], *w), body_rate_derivative(INERTIA, w, (0.0, 0.0, 0.0))])


def test_torque_free_motion_conserves_momentum_and_energy():
    """A tumbling body with the liftoff inertia (a near-axisymmetric, strongly prolate body) for 200 s:
    the inertial angular momentum C^T I w and the kinetic energy w.I w / 2 stay constant. RK4 at
    0.02 s keeps them to 2.4e-10 and 2.3e-11 of their values, far inside the bounds below, which an
    error in the equations of motion breaks whatever the step."""
    x = np.concatenate([normalize([0.1, -0.3, 0.2, 0.9]), [0.4, 0.02, -0.03]])
    h0 = dcm_from_quat(x[:4]).T @ (INERTIA @ x[4:])
    e0 = 0.5 * x[4:] @ INERTIA @ x[4:]
    dt = 0.02
    for k in range(10_000):
        x = rk4_step(f, k * dt, x, dt)
        x[:4] /= np.linalg.norm(x[:4])
    h1 = dcm_from_quat(x[:4]).T @ (INERTIA @ x[4:])
    e1 = 0.5 * x[4:] @ INERTIA @ x[4:]
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-8 * np.linalg.norm(h0))
    assert e1 == pytest.approx(e0, rel=1e-9)
    # the motion is not trivial: the body axes really precess
    assert abs(x[5]) > 1e-3


def run_vehicle(h, t_end=4.0, max_substep=0.01):
    v = VehicleDynamics(max_substep=max_substep, delta_y_cmd=0.01, delta_z_cmd=-0.005, T_rcs=2.0e4)
    v.initialize(0.0)
    n = int(round(t_end / h))
    for k in range(n):
        v.step(k * h, h)
    return v.x.copy()


def test_result_does_not_depend_on_the_communication_step():
    """With the same max_substep, 400 steps of 0.01 s and 40 steps of 0.1 s give the same state
    (constant inputs); only the time values of the sub-steps differ in the last bits."""
    a = run_vehicle(0.01)
    b = run_vehicle(0.1)
    np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-9)


def test_substep_convergence_and_default_accuracy():
    """From the state at 10 s, 4 s of powered flight in steps that end on the thrust table's knots
    (every 0.5 s): the error falls about 16x per halving of the internal step (RK4 is fourth-order
    inside each linear piece of the table; a knot inside a step would bring the global order down to
    two; measured 15.2x and 15.6x), and the default 0.01 s is within 1e-6 ft and 1e-12 of an 8x finer
    run (measured 3.4e-8 ft and 7.8e-14 in the quaternion)."""
    v = VehicleDynamics(delta_y_cmd=0.01, delta_z_cmd=-0.005, T_rcs=2.0e4)
    v.initialize(0.0)
    for k in range(100):
        v.step(k * 0.1, 0.1)
    s10 = v.get_state()

    def go(ms):
        w = VehicleDynamics()
        w.set_state(s10)
        w.max_substep = ms
        for k in range(8):
            w.step(10.0 + k * 0.5, 0.5)
        return w.x.copy()

    ref = go(0.00125)
    errs = [np.abs(go(ms) - ref) for ms in (0.5, 0.25, 0.125)]
    for a, b in zip(errs, errs[1:]):
        assert a[3:6].max() / b[3:6].max() > 12.0
    assert np.abs(go(0.01) - ref)[0:6].max() < 1e-6
    assert np.abs(go(0.01) - ref)[6:10].max() < 1e-12
