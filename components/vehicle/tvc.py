"""Thrust-vector-control gimbal actuator (one per axis: pitch delta_y, yaw delta_z).

Position limit +-10 deg (section 2.3.3), an optional rate limit, and an
optional first- or second-order lag. Ideal by default (order 0, no rate limit):
the gimbal follows the command within the position limit.

Parameters (rad, rad/s, s):
- limit: position limit, default 10 deg.
- rate_limit: 0 means none. Large solid-motor TVC systems slew at roughly
  5-20 deg/s; the reference gives no value.
- order: 0 ideal, 1 first-order lag with time constant tau, 2 second-order
  with natural frequency wn and damping zeta.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ActuatorParams:
    limit: float = math.radians(10.0)
    rate_limit: float = 0.0
    order: int = 0
    tau: float = 0.05
    wn: float = 50.0
    zeta: float = 0.7

    def validate(self) -> None:
        if not self.limit > 0:
            raise ValueError(f"tvc_limit must be > 0 rad, got {self.limit}")
        if self.rate_limit < 0:
            raise ValueError(f"tvc_rate_limit must be >= 0 rad/s (0 = none), got {self.rate_limit}")
        if self.order not in (0, 1, 2):
            raise ValueError(f"tvc_order must be 0, 1 or 2, got {self.order}")
        if self.order == 1 and not self.tau > 0:
            raise ValueError(f"tvc_tau must be > 0 s, got {self.tau}")
        if self.order == 2 and not (self.wn > 0 and self.zeta > 0):
            raise ValueError(f"tvc_wn and tvc_zeta must be > 0, got {self.wn}, {self.zeta}")


def clip(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


def actuator_rates(p: ActuatorParams, cmd: float, delta: float, delta_dot: float) -> tuple[float, float]:
    """(d delta/dt, d delta_dot/dt) for the lagged actuators (order 1 and 2)."""
    c = clip(cmd, p.limit)
    if p.order == 1:
        rate = (c - delta) / p.tau
        if p.rate_limit > 0:
            rate = clip(rate, p.rate_limit)
        return rate, 0.0
    acc = p.wn * p.wn * (c - delta) - 2.0 * p.zeta * p.wn * delta_dot
    return delta_dot, acc


def ideal_update(p: ActuatorParams, cmd: float, delta: float, dt: float) -> float:
    """Order 0: the new position after dt, with the position and rate limits."""
    c = clip(cmd, p.limit)
    if p.rate_limit > 0:
        step = p.rate_limit * dt
        return delta + clip(c - delta, step)
    return c
