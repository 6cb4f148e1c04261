"""Quaternion conventions of eqs 2.10-2.15 and 2.46, against independent constructions."""

import math

import numpy as np
import pytest

from aresi_cosim.components.common import quaternion as Q


def test_initial_quaternion_from_euler_angles_of_section_227():
    """Section 2.2.7 / Figure 2.21: (89.9881, -28.6090, -90.2739) deg -> (0.3594, -0.6089, -0.3625, 0.6072)."""
    q = Q.quat_from_euler123(*np.radians([89.9881, -28.6090, -90.2739]))
    np.testing.assert_allclose(q, [0.3594, -0.6089, -0.3625, 0.6072], atol=1e-4)


@pytest.mark.parametrize("angles_deg", [(10, 20, 30), (-80, 45, 170), (89.9881, -28.609, -90.2739), (0, 0, 0)])
def test_dcm_of_quaternion_equals_euler_sequence(angles_deg):
    """Eq 2.14 of the 2.13 quaternion equals C1(t1) C2(t2) C3(t3) of eq 2.10, built here from
    elementary rotations written independently of the module."""
    t1, t2, t3 = np.radians(angles_deg)

    def r(axis, a):
        c, s = math.cos(a), math.sin(a)
        m = np.eye(3)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m[i, i] = m[j, j] = c
        m[i, j], m[j, i] = s, -s
        return m

    expected = r(0, t1) @ r(1, t2) @ r(2, t3)
    np.testing.assert_allclose(Q.dcm_from_quat(Q.quat_from_euler123(t1, t2, t3)), expected, atol=1e-14)
    back = Q.euler123_from_quat(Q.quat_from_euler123(t1, t2, t3))
    np.testing.assert_allclose(back, [t1, t2, t3], atol=1e-12)


def test_quat_from_dcm_inverts_eq_214_everywhere():
    rng = np.random.default_rng(1)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q2 = Q.quat_from_dcm(Q.dcm_from_quat(q))
        assert min(np.linalg.norm(q2 - q), np.linalg.norm(q2 + q)) < 1e-12


def test_error_quaternion_of_known_rotations():
    """Eq 2.46: a body rolled by phi about its x axis from the command gives q_e = (sin phi/2, 0, 0, cos phi/2);
    pitched by theta about y gives (0, sin theta/2, 0, cos theta/2). And q_e(q, q) = identity."""
    qc = Q.quat_from_euler123(0.3, -0.7, 1.9)
    cc = Q.dcm_from_quat(qc)
    for axis, rot in ((0, Q.rot1), (1, Q.rot2), (2, Q.rot3)):
        ang = 0.4
        q = Q.quat_from_dcm(rot(ang) @ cc)
        qe = np.array(Q.error_quaternion(qc, q))
        expected = np.zeros(4)
        expected[axis] = math.sin(ang / 2)
        expected[3] = math.cos(ang / 2)
        if qe[3] < 0:
            qe = -qe
        np.testing.assert_allclose(qe, expected, atol=1e-12)
    np.testing.assert_allclose(Q.error_quaternion(qc, qc), [0, 0, 0, 1], atol=1e-14)


def test_kinematics_eq_212_matches_dcm_derivative():
    """q_dot of 2.12 gives C_dot = -[w x] C, the kinematics of a frame turning at body rate w."""
    q = Q.normalize([0.2, -0.4, 0.5, 0.7])
    w = np.array([0.3, -0.2, 0.5])
    qd = np.array(Q.quat_derivative(q, *w))
    np.testing.assert_allclose(qd, 0.5 * Q.omega_matrix(*w) @ q, atol=1e-15)
    eps = 1e-7
    cdot = (Q.dcm_from_quat(q + eps * qd) - Q.dcm_from_quat(q - eps * qd)) / (2 * eps)
    wx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    np.testing.assert_allclose(cdot, -wx @ Q.dcm_from_quat(q), atol=1e-8)


def test_slerp_endpoints_and_midpoint_angle():
    qa = Q.quat_from_euler123(0, 0, 0)
    qb = Q.quat_from_euler123(0, 0.8, 0)
    np.testing.assert_allclose(Q.slerp(qa, qb, 0.0), qa, atol=1e-15)
    np.testing.assert_allclose(Q.slerp(qa, qb, 1.0), qb, atol=1e-15)
    mid = Q.slerp(qa, qb, 0.5)
    assert Q.rotation_angle(mid) == pytest.approx(0.4, abs=1e-12)
