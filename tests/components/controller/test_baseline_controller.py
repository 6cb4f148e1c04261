"""The baseline laws 2.47a-c on known attitude errors; limits and anti-windup."""

import math

import numpy as np
import pytest

from aresi_cosim.components.common.quaternion import dcm_from_quat, quat_from_dcm, quat_from_euler123, rot2
from aresi_cosim.components.controller.baseline import BaselineController


def controller_with(q_meas, q_cmd, rates=(0.0, 0.0, 0.0), **params):
    c = BaselineController(**params)
    c.set(q1m=q_meas[0], q2m=q_meas[1], q3m=q_meas[2], q4m=q_meas[3],
          q1c=q_cmd[0], q2c=q_cmd[1], q3c=q_cmd[2], q4c=q_cmd[3], pm=rates[0], qm=rates[1], rm=rates[2])
    c.initialize(0.0)
    return c


def test_pd_laws_for_a_pitch_error():
    """Body pitched up by 2 deg from the command, pitching at 0.01 rad/s:
    delta_y = -Kp (2 q2e) - Kd q with 2 q2e = 2 sin(1 deg) (2.47b)."""
    qc = quat_from_euler123(0.3, -0.5, 1.0)
    q = quat_from_dcm(rot2(math.radians(2.0)) @ dcm_from_quat(qc))
    c = controller_with(q, qc, rates=(0.0, 0.01, 0.0), Kiy=0.0, nmp_filters=0)
    e = 2 * math.sin(math.radians(1.0))
    assert c.q2e == pytest.approx(math.sin(math.radians(1.0)), abs=1e-12)
    assert c.delta_y_cmd == pytest.approx(-1.3484 * e - 1.5023 * 0.01, rel=1e-9)
    assert c.delta_z_cmd == pytest.approx(0.0, abs=1e-12)
    assert c.T_rcs_cmd == pytest.approx(0.0, abs=1e-6)


def test_roll_law_and_gimbal_limit():
    qc = np.array([0.0, 0.0, 0.0, 1.0])
    q = np.array([math.sin(0.1), 0.0, 0.0, math.cos(0.1)])  # rolled 0.2 rad
    c = controller_with(q, qc, rates=(0.02, 0.0, 0.0))
    assert c.T_rcs_cmd == pytest.approx(-2.5e6 * 2 * math.sin(0.1) - 3.0e6 * 0.02)
    big = np.array([0.0, math.sin(0.3), 0.0, math.cos(0.3)])
    c = controller_with(big, qc)
    assert c.delta_y_cmd == pytest.approx(-math.radians(10.0))


def test_integral_and_anti_windup():
    qc = np.array([0.0, 0.0, 0.0, 1.0])
    small = np.array([0.0, math.sin(0.005), 0.0, math.cos(0.005)])
    c = controller_with(small, qc, nmp_filters=0)
    for k in range(100):
        c.step(k * 0.01, 0.01)
    assert c.integral_y == pytest.approx(2 * math.sin(0.005) * 1.0, rel=1e-9)
    big = np.array([0.0, math.sin(0.3), 0.0, math.cos(0.3)])
    c = controller_with(big, qc, nmp_filters=0)
    for k in range(100):
        c.step(k * 0.01, 0.01)
    assert c.integral_y == 0.0  # saturated: integrating would deepen it


def test_filters_in_the_pitch_and_yaw_channels():
    """With the NMP filters on, a held error first gives the discrete filters' instantaneous gain
    (the product of their b0) times the PD command, and settles to the DC gain F1(0) F3(0) times it;
    roll is unfiltered."""
    from aresi_cosim.components.controller.filters import F1, F3, NMP_FILTERS, DiscreteFilter
    b0 = np.prod([b[0] for b, _ in DiscreteFilter(NMP_FILTERS, 0.01).coef])
    qc = np.array([0.0, 0.0, 0.0, 1.0])
    q = np.array([0.001, 0.002, -0.003, 1.0])
    q /= np.linalg.norm(q)
    c = controller_with(q, qc, Kiy=0.0)
    ref = controller_with(q, qc, Kiy=0.0, nmp_filters=0)
    assert c.delta_y_cmd == pytest.approx(ref.delta_y_cmd * b0, rel=1e-12)
    for k in range(3000):
        c.step(0.01 * k, 0.01)
    dc = (F1.response(0.0) * F3.response(0.0)).real
    assert c.delta_y_cmd == pytest.approx(ref.delta_y_cmd * dc, rel=1e-9)
    assert c.delta_z_cmd == pytest.approx(ref.delta_z_cmd * dc, rel=1e-9)
    assert c.T_rcs_cmd == pytest.approx(ref.T_rcs_cmd)
