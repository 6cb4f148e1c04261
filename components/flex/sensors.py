"""The flex-mode and sensor component: bending modes plus the IMU model of 2.57-2.58.

The IMU at the instrument unit sees the rigid attitude rotated by the local bending
rotation theta_b = Psi eta (rad, body axes): C_meas = C(theta_b) C^{B/I}. For small
theta_b the measured error quaternion is then q_e + theta_b / 2, i.e. the attitude
error of 2.57, 2 q_e + Psi eta. The rate sensors see omega + Psi_r eta_dot (2.58),
Psi_r = Psi times the per-mode `rate_psi_scale_i` (1 = at the IU).
"""

from __future__ import annotations

import numpy as np

from ..common.model import Model
from ..common.quaternion import compose, small_rotation
from .interface import FLEX
from .modes import ModalDynamics, load_modes

_DATA = {}


def shared_modes():
    if "default" not in _DATA:
        _DATA["default"] = load_modes()
    return _DATA["default"]


class FlexSensors(Model):
    interface = FLEX
    state_classes = (ModalDynamics,)  # the modes' states

    def _initialize(self, t0: float) -> None:
        data = shared_modes()
        scale = np.array([getattr(self, f"omega_scale_{i}") for i in range(1, 7)])
        self.modes = ModalDynamics(data.frequency * scale, self.zeta, data.phi)
        self.psi = data.psi
        self.psi_rate = data.psi * np.array([getattr(self, f"rate_psi_scale_{i}") for i in range(1, 7)])
        self.rng = np.random.default_rng(int(self.noise_seed))
        self.att_noise = np.zeros(3)
        self.rate_noise_now = np.zeros(3)
        self._draw_noise()

    def _draw_noise(self) -> None:
        if self.attitude_noise > 0:
            self.att_noise = self.rng.normal(0.0, self.attitude_noise, 3)
        if self.rate_noise > 0:
            self.rate_noise_now = self.rng.normal(0.0, self.rate_noise, 3)

    def evaluate(self) -> None:
        if not self.initialized:
            return
        m = self.modes
        on = bool(self.modes_enabled)
        # Python floats from here on: the quaternion arithmetic below costs several times as much on
        # numpy scalars, for the same IEEE operations
        theta = ((self.psi @ m.eta if on else np.zeros(3)) + self.att_noise).tolist()
        rate_b = ((self.psi_rate @ m.eta_dot if on else np.zeros(3)) + self.rate_noise_now).tolist()
        self.theta_b_x, self.theta_b_y, self.theta_b_z = theta
        qm = compose(small_rotation(theta), (self.q1, self.q2, self.q3, self.q4))
        self.q1m, self.q2m, self.q3m, self.q4m = qm
        self.pm = self.p + rate_b[0]
        self.qm = self.q + rate_b[1]
        self.rm = self.r + rate_b[2]
        (self.eta_1, self.eta_2, self.eta_3, self.eta_4, self.eta_5, self.eta_6) = m.eta.tolist()
        (self.eta_dot_1, self.eta_dot_2, self.eta_dot_3, self.eta_dot_4, self.eta_dot_5,
         self.eta_dot_6) = m.eta_dot.tolist()

    def _step(self, t: float, h: float) -> None:
        if self.modes_enabled:
            self.modes.step((self.F_rkt_x, self.F_rkt_y, self.F_rkt_z), h)
        self._draw_noise()
