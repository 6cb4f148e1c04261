"""An ideal roll control system: the commanded torque, limited to +-T_max (2.45)."""

from __future__ import annotations

from ..common.model import Model
from .interface import RCS


class IdealRCS(Model):
    interface = RCS

    def _initialize(self, t0: float) -> None:
        pass

    def evaluate(self) -> None:
        c = self.T_rcs_cmd
        lim = self.T_max
        self.T_rcs = (lim if c > lim else (-lim if c < -lim else c)) + self.T_disturbance

    def _step(self, t: float, h: float) -> None:
        pass
