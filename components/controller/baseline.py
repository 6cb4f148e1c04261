"""The baseline attitude-error quaternion controller, eqs 2.46-2.47.

  T_rcs   = -Kpx (2 q1e) - Kdx p
  delta_y = -Kpy (2 q2e) - Kiy int(2 q2e) dt - Kdy q
  delta_z = -Kpz (2 q3e) - Kdz r

The pitch and yaw gains are those of Table 4.1 (t = 60 s); one set serves the
whole first-stage flight of the rigid vehicle (tests/system/test_nominal_ascent.py
checks the envelope). The roll gains are ours (the reference gives none): with
Ixx ~ 1.0e6 slug-ft^2 they give a roll loop of about 1.5 rad/s with damping near 1,
which tracks the 47 deg transition roll within about 6 deg and asks at most about
23,000 ft-lbf of the RCS.

Modes (parameter `mode`) for flight without roll control (chapters 4-5): 1 recomputes the
commanded quaternion with the actual roll angle (4.22-4.28, the dissertation's recommendation);
2 multiplies the derivative gains by gamma and the attitude errors by sgn(q4e) (4.30-4.31);
3 is the modified quaternion law 5.15 with lambda_dot = p. In these modes the pitch integral of
2.47b becomes a pitch/yaw pair that counter-rotates with the measured roll rate.

The NMP filters F1 F3 (3.42-3.43) act on the pitch and yaw commands before the
gimbal limit (Figure 3.5), discretised for the controller's sample time, which is
the communication step it is called with.

Angle-of-attack feedback (3.16, parameter K_alpha, off by default): -K_alpha alpha in pitch and
+K_alpha beta in yaw, from air-data inputs the Ares-I system wires from the vehicle's alpha, beta
and v_rel (an ideal air-data sensor: an assumption), faded in between alpha_feedback_speed and
twice that air speed.

Anti-windup: the integral is frozen while the pitch command is saturated in the
direction that integrating would deepen, and clamped to +-integral_limit.
"""

from __future__ import annotations

from ..common.model import Model
import math

from ..common.quaternion import error_quaternion, euler123_from_quat, quat_from_euler123
from .filters import DiscreteFilter, SecondOrderSection
from .interface import CONTROLLER

DEFAULT_SAMPLE_TIME = 0.01  # s; replaced by the first step's size


def clip(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


class BaselineController(Model):
    interface = CONTROLLER
    state_classes = (DiscreteFilter, SecondOrderSection)  # the bending filters' memory

    def _initialize(self, t0: float) -> None:
        self.integral_y = 0.0
        self.integral_z = 0.0
        # mode 3: lambda(0) = theta1 of the attitude error (5.16), then lambda_dot = p
        qe = error_quaternion((self.q1c, self.q2c, self.q3c, self.q4c), (self.q1m, self.q2m, self.q3m, self.q4m))
        self.lam = euler123_from_quat(qe)[0]
        sections = self.nmp_sections()
        self.filter_y = DiscreteFilter(sections, DEFAULT_SAMPLE_TIME) if self.nmp_filters else None
        self.filter_z = DiscreteFilter(sections, DEFAULT_SAMPLE_TIME) if self.nmp_filters else None

    def nmp_sections(self) -> tuple:
        """The two bending-filter sections of the parameters (3.42 and 3.43 unless redesigned)."""
        return tuple(SecondOrderSection(*(float(getattr(self, f"nmp{n}_{c}")) for c in ("k", "b1", "b0", "a1", "a0")))
                     for n in (1, 3))

    def _laws(self):
        """The error quaternion, the pitch error that is integrated, and the unfiltered pitch and
        yaw commands of the selected law."""
        qm = (self.q1m, self.q2m, self.q3m, self.q4m)
        qc = (self.q1c, self.q2c, self.q3c, self.q4c)
        self._roll = 0.0
        if self.mode == 1:
            # roll of the body from the original command: where the trajectory's pitch plane lies
            qe0 = error_quaternion(qc, qm)
            self._roll = 2.0 * math.atan2(qe0[0], qe0[3])
            # 4.24-4.27: keep the commanded direction of the axis (theta2c, theta3c) and accept the
            # actual roll theta1, so that an uncontrolled roll leaves no error to chase
            th1 = euler123_from_quat(qm)[0]
            _, th2c, th3c = euler123_from_quat(qc)
            qc = quat_from_euler123(th1, th2c, th3c)
            # Rebuilt from Euler angles, qc has lost its sign: take the one nearest qm, else the
            # error quaternion flips to q4e = -1 when theta1 wraps past 180 deg and the pitch/yaw
            # error reverses (seen at 115 s of roll-drift-modified-command).
            if qc[0] * qm[0] + qc[1] * qm[1] + qc[2] * qm[2] + qc[3] * qm[3] < 0.0:
                qc = tuple(-x for x in qc)
        qe = error_quaternion(qc, qm)
        e_y, e_z = 2 * qe[1], 2 * qe[2]
        kd_y, kd_z = self.Kdy, self.Kdz
        if self.mode == 2:  # 4.30-4.31
            sgn = 1.0 if qe[3] >= 0 else -1.0
            e_y, e_z = sgn * e_y, sgn * e_z
            kd_y, kd_z = self.gamma * kd_y, self.gamma * kd_z
        elif self.mode == 3:  # 5.15
            c, s = math.cos(0.5 * self.lam), math.sin(0.5 * self.lam)
            e_y, e_z = 2 * (c * qe[1] + s * qe[2]), 2 * (-s * qe[1] + c * qe[2])
        if self.mode == 0:
            u_y = -self.Kpy * e_y - self.Kiy * self.integral_y - kd_y * self.qm
            u_z = -self.Kpz * e_z - kd_z * self.rm
        elif self.mode == 1:
            # The baseline's pitch integral (2.47b), kept in the trajectory's pitch plane: the body
            # error is resolved into that plane (rotated by the roll from the original command), only
            # its pitch part is integrated, and the integral acts back along the same direction. With
            # no roll error this is mode 0 exactly; a body-axis pair integrating yaw as well flew a
            # trajectory 2,400 ft from the nominal one by 120 s, with or without the RCS.
            c, s = math.cos(self._roll), math.sin(self._roll)
            self._e_pitch = c * e_y - s * e_z
            u_y = -self.Kpy * e_y - self.Kiy * c * self.integral_y - kd_y * self.qm
            u_z = -self.Kpz * e_z + self.Kiy * s * self.integral_y - kd_z * self.rm
        else:
            # Without roll control the body rolls under the pitch-plane command, so the integral
            # (2.47b) is kept as a pitch/yaw pair that counter-rotates with the roll: it holds the
            # trim the gravity turn needs in a fixed direction, wherever the body has rolled to.
            u_y = -self.Kpy * e_y - self.Kiy * self.integral_y - kd_y * self.qm
            u_z = -self.Kpz * e_z - self.Kiy * self.integral_z - kd_z * self.rm
        if self.K_alpha:
            # 3.16: delta = ... - K3 alpha. Body-y rotation raises alpha and body-z rotation lowers beta
            # (alpha = atan(w/u), beta = asin(v/V)), hence the opposite signs. Faded in with the air
            # speed: at liftoff a crosswind makes alpha up to 90 deg at a few ft/s of air speed.
            v0 = self.alpha_feedback_speed
            k = self.K_alpha * min(1.0, max(0.0, (self.v_rel_m - v0) / v0))
            u_y -= k * self.alpha_m
            u_z += k * self.beta_m
        self._e_y, self._e_z = e_y, e_z
        return qe, u_y, u_z

    def evaluate(self) -> None:
        qe, u_y, u_z = self._laws()
        self.q1e, self.q2e, self.q3e, self.q4e = qe
        if self.filter_y is not None:
            u_y, u_z = self.filter_y.output(u_y), self.filter_z.output(u_z)
        self._unsat_y, self._unsat_z = u_y, u_z
        self.delta_y_cmd = clip(u_y, self.gimbal_limit)
        self.delta_z_cmd = clip(u_z, self.gimbal_limit)
        self.T_rcs_cmd = -self.Kpx * 2 * qe[0] - self.Kdx * self.pm

    def _step(self, t: float, h: float) -> None:
        if self.filter_y is not None:
            _, u_y, u_z = self._laws()
            for f, u in ((self.filter_y, u_y), (self.filter_z, u_z)):
                f.set_sample_time(h)
                f.update(u)
        self.lam += self.pm * h
        if self.mode == 1:
            saturated = max(abs(self._unsat_y), abs(self._unsat_z)) > self.gimbal_limit
            if not saturated:
                self.integral_y = clip(self.integral_y + self._e_pitch * h, self.integral_limit)
            return
        if self.mode != 0:
            c, s = math.cos(self.pm * h), math.sin(self.pm * h)
            iy, iz = self.integral_y, self.integral_z
            # anti-windup: while either channel is saturated the pair only turns with the roll
            grow = h if max(abs(self._unsat_y), abs(self._unsat_z)) <= self.gimbal_limit else 0.0
            self.integral_y = clip(c * iy + s * iz + self._e_y * grow, self.integral_limit)
            self.integral_z = clip(-s * iy + c * iz + self._e_z * grow, self.integral_limit)
            return
        e = self._e_y
        saturated = abs(self._unsat_y) > self.gimbal_limit
        # integrating e moves the command by -Kiy*e*h: skip when that deepens saturation
        if not (saturated and (-e) * self._unsat_y > 0):
            self.integral_y = clip(self.integral_y + e * h, self.integral_limit)
