"""An axisymmetric rigid body turned by two gimbal-like torques (eqs 4.14-4.15, 5.1-5.2).

  p_dot = (Iy - Iz)/Ix q r + T_rcs/Ix
  q_dot = (Iz - Ix)/Iy r p + T_l delta_y / Iy
  r_dot = (Ix - Iy)/Iz p q + T_l delta_z / Iz
  quaternion kinematics 2.12 (5.2)

With Iy = Iz = I and T_l / I = M_delta of Table 3.1, the baseline gains of Table 4.1 give the
K_hat_p = 2 T_l Kp / I = 1.544 and K_hat_d = T_l Kd / I = 0.860 of Table 5.1. Its outputs carry
the vehicle's names (q1..q4, p, q, r), so the controller wires to it as to the vehicle.
"""

from __future__ import annotations

import math

import numpy as np

from ..common.interface import Interface, Var
from ..common.model import Model
from ..common.quaternion import quat_derivative

AXISYM = Interface(
    role="plant",
    description="Axisymmetric rigid body with two control torques about the transverse axes (4.14, 5.1-5.2).",
    variables=tuple(
        [
            Var("Ix", "parameter", "slug*ft2", 9.2356e5, "Moment of inertia about the symmetry axis (Table 4.1)",
                min=1e-9),
            Var("I", "parameter", "slug*ft2", 2.186e8, "Transverse moment of inertia Iy = Iz (Table 4.1)",
                min=1e-9),
            Var("T_l", "parameter", "ft*lbf", 0.5726 * 2.186e8, "Torque per radian of gimbal, T l "
                "(T_l / I = M_delta of Table 3.1)", min=0.0),
            Var("max_substep", "parameter", "s", 0.01, "Largest internal RK4 step", min=1e-6),
        ]
        + [Var(f"q{k}_0", "parameter", "1", 1.0 if k == 4 else 0.0, f"Initial quaternion q{k}") for k in (1, 2, 3, 4)]
        + [Var(f"{n}_0", "parameter", "rad/s", 0.0, f"Initial body rate {n}") for n in "pqr"]
        + [
            Var("delta_y_cmd", "input", "rad", 0.0, "Pitch control (torque T_l delta_y)"),
            Var("delta_z_cmd", "input", "rad", 0.0, "Yaw control (torque T_l delta_z)"),
            Var("T_rcs", "input", "ft*lbf", 0.0, "Torque about the symmetry axis"),
        ]
        + [Var(f"q{k}", "output", "1", 1.0 if k == 4 else 0.0, f"Attitude quaternion q{k}") for k in (1, 2, 3, 4)]
        + [Var(n, "output", "rad/s", 0.0, f"Body rate {n}") for n in "pqr"]
    ),
)


class AxisymmetricBody(Model):
    interface = AXISYM

    def _initialize(self, t0: float) -> None:
        q = np.array([self.q1_0, self.q2_0, self.q3_0, self.q4_0], dtype=float)
        n = math.sqrt(float(q @ q))
        if not n > 0:
            raise ValueError("plant: initial quaternion is zero")
        self.x = np.concatenate([q / n, [self.p_0, self.q_0, self.r_0]])
        self._publish()

    def _rhs(self, t, x, u):
        """dx/dt of 4.14-4.15 and 2.12 (the statement _step integrates in floats)."""
        dy, dz, t_rcs = u
        p, q, r = x[4], x[5], x[6]
        ix, i = self.Ix, self.I
        return np.array([*quat_derivative(x[:4], p, q, r),
                         t_rcs / ix,
                         (i - ix) / i * r * p + self.T_l * dy / i,
                         (ix - i) / i * p * q + self.T_l * dz / i])

    def _step(self, t: float, h: float) -> None:
        # The RK4 step of rigid_body.rk4_step over _rhs, written out in Python floats: the same
        # operations in the same order (so the same numbers to the last bit), without the numpy
        # call on a 7-element array at every stage; the tables of chapters 4 and 5 fly 240,000
        # of these steps. The quaternion's norm stays numpy's dot, whose summation order is BLAS's.
        n = max(1, math.ceil(h / self.max_substep - 1e-9))
        dt = h / n
        ix, i = self.Ix, self.I
        c_p = self.T_rcs / ix
        a_q, b_q = (i - ix) / i, self.T_l * self.delta_y_cmd / i
        a_r, b_r = (ix - i) / i, self.T_l * self.delta_z_cmd / i

        def f(q1, q2, q3, q4, p, q, r):
            return (*quat_derivative((q1, q2, q3, q4), p, q, r), c_p, a_q * r * p + b_q, a_r * p * q + b_r)

        x = tuple(self.x.tolist())
        half, sixth = 0.5 * dt, dt / 6.0
        for _ in range(n):
            k1 = f(*x)
            k2 = f(*[xi + half * ki for xi, ki in zip(x, k1)])
            k3 = f(*[xi + half * ki for xi, ki in zip(x, k2)])
            k4 = f(*[xi + dt * ki for xi, ki in zip(x, k3)])
            x = [xi + sixth * (a + 2.0 * b + 2.0 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
            quat = np.array(x[:4])
            norm = math.sqrt(float(quat @ quat))
            x = (*(v / norm for v in x[:4]), *x[4:])
        self.x = np.array(x)
        self._publish()

    def _publish(self) -> None:
        self.q1, self.q2, self.q3, self.q4 = (float(v) for v in self.x[:4])
        self.p, self.q, self.r = (float(v) for v in self.x[4:])
