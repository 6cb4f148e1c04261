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

Anti-windup: the integral is frozen while the pitch command is saturated in the
direction that integrating would deepen, and clamped to +-integral_limit.
"""

from __future__ import annotations

from ..common.model import Model
from ..common.quaternion import error_quaternion
from .interface import CONTROLLER


def clip(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


class BaselineController(Model):
    interface = CONTROLLER

    def _initialize(self, t0: float) -> None:
        self.integral_y = 0.0

    def evaluate(self) -> None:
        qe = error_quaternion((self.q1c, self.q2c, self.q3c, self.q4c), (self.q1m, self.q2m, self.q3m, self.q4m))
        self.q1e, self.q2e, self.q3e, self.q4e = qe
        self._unsat_y = -self.Kpy * 2 * qe[1] - self.Kiy * self.integral_y - self.Kdy * self.qm
        self.delta_y_cmd = clip(self._unsat_y, self.gimbal_limit)
        self.delta_z_cmd = clip(-self.Kpz * 2 * qe[2] - self.Kdz * self.rm, self.gimbal_limit)
        self.T_rcs_cmd = -self.Kpx * 2 * qe[0] - self.Kdx * self.pm

    def _step(self, t: float, h: float) -> None:
        e = 2.0 * self.q2e
        saturated = abs(self._unsat_y) > self.gimbal_limit
        # integrating e moves the command by -Kiy*e*h: skip when that deepens saturation
        if not (saturated and (-e) * self._unsat_y > 0):
            self.integral_y = clip(self.integral_y + e * h, self.integral_limit)
