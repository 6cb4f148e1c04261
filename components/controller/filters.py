"""Structural filters: the non-minimum-phase bending filters F1 (3.42) and F3 (3.43).

The continuous designs are the source of truth; each second-order section is
discretised for the controller's sample time by Tustin's method prewarped at the
section's pole frequency sqrt(a0), where the filter's phase changes fastest, and
run in transposed direct form II. A change of sample time re-discretises it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SecondOrderSection:
    """H(s) = k (s^2 + b1 s + b0) / (s^2 + a1 s + a0)."""

    k: float
    b1: float
    b0: float
    a1: float
    a0: float

    def response(self, w: float) -> complex:
        s = 1j * w
        return self.k * (s * s + self.b1 * s + self.b0) / (s * s + self.a1 * s + self.a0)

    def discretize(self, dt: float) -> tuple[tuple[float, float, float], tuple[float, float]]:
        """(b0, b1, b2), (a1, a2) of H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)."""
        w0 = math.sqrt(self.a0)
        c = w0 / math.tan(w0 * dt / 2.0)  # prewarped s = c (z - 1) / (z + 1)
        n2, n1, n0 = c * c + self.b1 * c + self.b0, 2.0 * (self.b0 - c * c), c * c - self.b1 * c + self.b0
        d2, d1, d0 = c * c + self.a1 * c + self.a0, 2.0 * (self.a0 - c * c), c * c - self.a1 * c + self.a0
        return (self.k * n2 / d2, self.k * n1 / d2, self.k * n0 / d2), (d1 / d2, d0 / d2)


F1 = SecondOrderSection(1.0036, -4.295, 48.76, 11.9, 48.94)  # eq 3.42, first bending mode
F3 = SecondOrderSection(0.91123, -19.48, 708.7, 17.93, 645.8)  # eq 3.43, third bending mode
NMP_FILTERS = (F1, F3)


class DiscreteFilter:
    """A cascade of second-order sections run at a sample time dt (transposed direct form II)."""

    def __init__(self, sections, dt: float):
        self.sections = tuple(sections)
        self.state = [[0.0, 0.0] for _ in self.sections]
        self.dt = None
        self.set_sample_time(dt)

    def set_sample_time(self, dt: float) -> None:
        if dt != self.dt:
            if not dt > 0:
                raise ValueError(f"filter sample time must be > 0 s, got {dt}")
            self.coef = [s.discretize(dt) for s in self.sections]
            self.dt = dt

    def output(self, u: float) -> float:
        """y at this sample for input u (no state change): direct feedthrough."""
        x = u
        for (b, _), st in zip(self.coef, self.state):
            x = b[0] * x + st[0]
        return x

    def update(self, u: float) -> None:
        """Advance the states with input u held over the sample."""
        x = u
        for (b, a), st in zip(self.coef, self.state):
            y = b[0] * x + st[0]
            st[0] = b[1] * x - a[0] * y + st[1]
            st[1] = b[2] * x - a[1] * y
            x = y

    def response(self, w: float) -> complex:
        """Frequency response of the discrete cascade at w rad/s."""
        z = complex(math.cos(w * self.dt), math.sin(w * self.dt))
        h = 1.0 + 0j
        for b, a in self.coef:
            zi = 1 / z
            h *= (b[0] + b[1] * zi + b[2] * zi * zi) / (1 + a[0] * zi + a[1] * zi * zi)
        return h
