"""The roll control system hardware: pulsed thrusters with pulse-width modulation.

Ares I-X flew a pulsed roll control system of four Peacekeeper-derived thrusters
(public-facts.md); Ares-I's first-stage RCS sits in the interstage (section 1.2). The
numbers below are assumptions (the reference gives none), chosen for a realistic
authority: two thrusters fire per roll direction at a 9 ft arm (the 18 ft interstage).

Operation: the torque command is sampled at the start of each PWM period; the on-time
is |command| / T_max of the period, raised to the minimum impulse bit when the command
is above the deadband and below that bit, and zero inside the deadband. The output is
the torque averaged over the communication step that follows (impulse-preserving for a
vehicle that holds it over the step), so the delivered impulse does not depend on the
step. Failure modes: degraded authority (a fraction of the thrust), all thrusters
failed from a given time, one thruster stuck on from a given time. An external roll
disturbance torque adds to the output.
"""

from __future__ import annotations

import math

from ..common.model import Model
from .interface_hw import RCS_HW


class PulsedRCS(Model):
    interface = RCS_HW

    def _initialize(self, t0: float) -> None:
        self.period_start = t0
        self.on_time = 0.0
        self.direction = 0.0
        self.propellant_used = 0.0
        self.fail_latched = False
        self._period_sampled = False
        self._h_last = 0.01  # the step size a torque is averaged over before the first step

    @property
    def t_max_nominal(self) -> float:
        return self.thrusters_per_direction * self.thrust_per_thruster * self.moment_arm

    def _authority(self, t: float) -> float:
        if t >= self.fail_time - 1e-9:
            self.fail_latched = True
        return 0.0 if self.fail_latched else self.authority

    def _sample(self, t: float) -> None:
        """Latch a new PWM period's on-time and direction from the present command."""
        tmax = self.t_max_nominal * self._authority(t)
        c = self.T_rcs_cmd
        if tmax <= 0.0 or abs(c) <= self.deadband:
            self.on_time, self.direction = 0.0, 0.0
        else:
            on = min(1.0, abs(c) / tmax) * self.pwm_period
            self.on_time = max(on, self.min_on_time)
            self.direction = math.copysign(1.0, c)
        self.period_start = t
        self._period_sampled = True

    def _torque_over(self, t: float, h: float) -> tuple[float, float]:
        """(average torque over [t, t+h], thruster-seconds fired) from the latched pulse."""
        # A failure due inside a PWM period cuts the pulse at once, not at the next period's start.
        self._authority(t)
        tmax = self.t_max_nominal * (0.0 if self.fail_latched else self.authority)
        a = max(t, self.period_start)
        b = min(t + h, self.period_start + self.on_time)
        overlap = max(0.0, b - a)
        torque = self.direction * tmax * overlap / h
        fired = self.thrusters_per_direction * overlap * (1.0 if self.direction else 0.0) * \
            (0.0 if self.fail_latched else self.authority)
        stuck = 0.0
        if self.stuck_thruster != 0 and t + h > self.stuck_time + 1e-9:  # schedule times within 1 ns are equal
            s_overlap = min(h, t + h - max(t, self.stuck_time))
            stuck = math.copysign(1.0, self.stuck_thruster) * self.thrust_per_thruster * self.moment_arm * \
                s_overlap / h
            fired += s_overlap
        return torque + stuck, fired

    def _step_size_hint(self) -> float:
        return self._h_last

    def evaluate(self) -> None:
        if not self.initialized:
            return
        t = self.time
        # A period's pulse is set by the command at its start instant: re-sample while still at it.
        if (t >= self.period_start + self.pwm_period - 1e-9 or not self._period_sampled
                or abs(t - self.period_start) < 1e-9):
            self._sample(t)
        torque, _ = self._torque_over(t, self._step_size_hint())
        self.T_rcs = torque + self.T_disturbance
        self.propellant = self.propellant_used
        self.failed = 1 if self.fail_latched else 0

    def _step(self, t: float, h: float) -> None:
        self._h_last = h
        if t >= self.period_start + self.pwm_period - 1e-9 or not self._period_sampled:
            self._sample(t)
        _, fired = self._torque_over(t, h)
        self.propellant_used += fired * self.thrust_per_thruster / self.isp  # lb: F t / Isp
