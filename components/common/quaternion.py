"""Quaternions, direction cosine matrices and Euler angles: the one place they are written.

Convention (dissertation eqs 2.10-2.15, 2.46, DESIGN.md):
- q = (q1, q2, q3, q4): vector part first, scalar last.
- C^{B/I}(q) of eq 2.14 maps inertial components to body components: v_B = C v_I.
- Euler sequence C1(theta1) <- C2(theta2) <- C3(theta3): C^{B/I} = C1(th1) C2(th2) C3(th3) (2.10).
- Kinematics q_dot = 1/2 Omega(p, q, r) q (2.12).
- Error quaternion q_e = Q(q_c) q (2.46); C(q_e) = C^{B/I} (C^{C/I})^T, the body attitude
  relative to the commanded frame.
"""

from __future__ import annotations

import math

import numpy as np


def rot1(angle: float) -> np.ndarray:
    """C1(angle): frame rotation about axis 1 (a DCM, new-from-old)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rot2(angle: float) -> np.ndarray:
    """C2(angle): frame rotation about axis 2."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot3(angle: float) -> np.ndarray:
    """C3(angle): frame rotation about axis 3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def dcm_from_euler123(theta1: float, theta2: float, theta3: float) -> np.ndarray:
    """C^{B/I} for the sequence C1(theta1) <- C2(theta2) <- C3(theta3) (eq 2.10)."""
    return rot1(theta1) @ rot2(theta2) @ rot3(theta3)


def quat_from_euler123(theta1: float, theta2: float, theta3: float) -> np.ndarray:
    """Quaternion (q1, q2, q3, q4) of the Euler angles (eq 2.13, also 4.22, 4.27)."""
    s1, c1 = math.sin(theta1 / 2), math.cos(theta1 / 2)
    s2, c2 = math.sin(theta2 / 2), math.cos(theta2 / 2)
    s3, c3 = math.sin(theta3 / 2), math.cos(theta3 / 2)
    return np.array([
        s1 * c2 * c3 - c1 * s2 * s3,
        c1 * s2 * c3 + s1 * c2 * s3,
        c1 * c2 * s3 - s1 * s2 * c3,
        c1 * c2 * c3 + s1 * s2 * s3,
    ])


def euler123_from_quat(q) -> tuple[float, float, float]:
    """(theta1, theta2, theta3) from a quaternion (eqs 5.4a-c, 4.24-4.26).

    Written with atan2 of the same DCM elements as 5.4, which equals the
    sgn(.)*acos(.) form of the reference for |theta2| < 90 deg and stays accurate
    near theta = 0 and 180 deg.
    """
    q1, q2, q3, q4 = q
    c12 = 2 * (q1 * q2 + q3 * q4)
    c11 = 1 - 2 * (q2 * q2 + q3 * q3)
    c13 = 2 * (q1 * q3 - q2 * q4)
    c23 = 2 * (q2 * q3 + q1 * q4)
    c33 = 1 - 2 * (q1 * q1 + q2 * q2)
    theta2 = math.asin(max(-1.0, min(1.0, -c13)))
    return math.atan2(c23, c33), theta2, math.atan2(c12, c11)


def dcm_from_quat(q) -> np.ndarray:
    """C^{B/I}(q) of eq 2.14."""
    q1, q2, q3, q4 = q
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 + q3 * q4), 2 * (q1 * q3 - q2 * q4)],
        [2 * (q1 * q2 - q3 * q4), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 + q1 * q4)],
        [2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4), 1 - 2 * (q1 * q1 + q2 * q2)],
    ])


def quat_from_dcm(c: np.ndarray) -> np.ndarray:
    """Quaternion of a DCM (inverse of eq 2.14), by the largest-diagonal method
    so that it is accurate for every attitude. The scalar part is >= 0."""
    return np.array(quat_from_dcm_rows(c[0, 0], c[0, 1], c[0, 2], c[1, 0], c[1, 1], c[1, 2], c[2, 0], c[2, 1], c[2, 2]))


def quat_from_dcm_rows(c11, c12, c13, c21, c22, c23, c31, c32, c33) -> tuple[float, float, float, float]:
    """quat_from_dcm on the nine elements as floats: the guidance calls it at every output
    evaluation, where building and indexing a numpy matrix cost more than the arithmetic."""
    tr = c11 + c22 + c33
    m = max(tr, c11, c22, c33)
    if m == tr:
        q4 = 0.5 * math.sqrt(1.0 + tr)
        f = 0.25 / q4
        q = ((c23 - c32) * f, (c31 - c13) * f, (c12 - c21) * f, q4)
    elif m == c11:
        q1 = 0.5 * math.sqrt(1.0 + 2 * c11 - tr)
        f = 0.25 / q1
        q = (q1, (c12 + c21) * f, (c13 + c31) * f, (c23 - c32) * f)
    elif m == c22:
        q2 = 0.5 * math.sqrt(1.0 + 2 * c22 - tr)
        f = 0.25 / q2
        q = ((c12 + c21) * f, q2, (c23 + c32) * f, (c31 - c13) * f)
    else:
        q3 = 0.5 * math.sqrt(1.0 + 2 * c33 - tr)
        f = 0.25 / q3
        q = ((c13 + c31) * f, (c23 + c32) * f, q3, (c12 - c21) * f)
    return q if q[3] >= 0 else (-q[0], -q[1], -q[2], -q[3])


def omega_matrix(p: float, q: float, r: float) -> np.ndarray:
    """Omega of eq 2.12 / D.3, so that q_dot = 1/2 Omega q."""
    return np.array([
        [0.0, r, -q, p],
        [-r, 0.0, p, q],
        [q, -p, 0.0, r],
        [-p, -q, -r, 0.0],
    ])


def quat_derivative(quat, p: float, q: float, r: float) -> tuple[float, float, float, float]:
    """q_dot of eq 2.12, in scalar arithmetic (called on every integrator stage)."""
    q1, q2, q3, q4 = quat
    return (
        0.5 * (r * q2 - q * q3 + p * q4),
        0.5 * (-r * q1 + p * q3 + q * q4),
        0.5 * (q * q1 - p * q2 + r * q4),
        0.5 * (-p * q1 - q * q2 - r * q3),
    )


def error_quaternion(qc, q) -> tuple[float, float, float, float]:
    """Attitude-error quaternion q_e = Q(q_c) q of eq 2.46."""
    q1c, q2c, q3c, q4c = qc
    q1, q2, q3, q4 = q
    return (
        q4c * q1 + q3c * q2 - q2c * q3 - q1c * q4,
        -q3c * q1 + q4c * q2 + q1c * q3 - q2c * q4,
        q2c * q1 - q1c * q2 + q4c * q3 - q3c * q4,
        q1c * q1 + q2c * q2 + q3c * q3 + q4c * q4,
    )


def normalize(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q / math.sqrt(float(q @ q))


def slerp(qa, qb, s: float) -> np.ndarray:
    """Spherical interpolation from qa (s=0) to qb (s=1) along the short path."""
    qa = np.asarray(qa, dtype=float)
    qb = np.asarray(qb, dtype=float)
    d = float(qa @ qb)
    if d < 0.0:
        qb, d = -qb, -d
    if d > 0.9999995:
        return normalize(qa + s * (qb - qa))
    ang = math.acos(min(1.0, d))
    sa = math.sin(ang)
    return (math.sin((1 - s) * ang) * qa + math.sin(s * ang) * qb) / sa


def rotation_angle(q) -> float:
    """Principal rotation angle (rad, 0..pi) of a quaternion."""
    return 2.0 * math.acos(min(1.0, abs(float(q[3])) / math.sqrt(float(np.dot(q, q)))))


def compose(a, b) -> tuple[float, float, float, float]:
    """Quaternion of C(a) C(b): rotate by b, then by a (both in this module's convention).

    From 2.46, C(Q(c) q) = C(q) C(c)^T; hence C(a) C(b) = C(Q(b)^T a).
    """
    a1, a2, a3, a4 = a
    b1, b2, b3, b4 = b
    return (
        b4 * a1 - b3 * a2 + b2 * a3 + b1 * a4,
        b3 * a1 + b4 * a2 - b1 * a3 + b2 * a4,
        -b2 * a1 + b1 * a2 + b4 * a3 + b3 * a4,
        -b1 * a1 - b2 * a2 - b3 * a3 + b4 * a4,
    )


def small_rotation(theta) -> tuple[float, float, float, float]:
    """Unit quaternion of a frame rotation by the rotation vector theta (rad)."""
    t1, t2, t3 = theta
    ang = math.sqrt(t1 * t1 + t2 * t2 + t3 * t3)
    if ang < 1e-12:
        return (0.5 * t1, 0.5 * t2, 0.5 * t3, 1.0)
    s = math.sin(0.5 * ang) / ang
    return (s * t1, s * t2, s * t3, math.cos(0.5 * ang))
