"""First-stage SRB propulsion: vacuum thrust and mass flow vs time, eqs 2.41-2.44.

T = T_vac(t) - p0 A_e (2.42); body force (T, -T delta_z, T delta_y) (2.43, small
gimbal angles); torque about the cg from the gimbal point's lever arm (2.44).
"""

from __future__ import annotations

import numpy as np

from ..common.tables import Table1D


class SolidRocketMotor:
    def __init__(self, time_s, vacuum_thrust_lbf, mass_flow_slug_s, exit_area_ft2: float, thrust_scale: float = 1.0):
        self.t_vac = Table1D(time_s, vacuum_thrust_lbf, name="vacuum_thrust")
        self.mdot = Table1D(time_s, mass_flow_slug_s, name="mass_flow")
        self.exit_area = exit_area_ft2
        self.burnout_time = float(time_s[-1])
        self.thrust_scale = thrust_scale
        # Propellant consumed since ignition: the exact integral of the piecewise-linear
        # mass flow (piecewise quadratic, continuous slope), so the mass can never disagree
        # with the mass-flow table and the integrator sees no artificial kinks.
        t = np.asarray(time_s, dtype=float)
        md = np.asarray(mass_flow_slug_s, dtype=float)
        self._cum = [0.0] + list(np.cumsum(0.5 * (md[1:] + md[:-1]) * np.diff(t)))
        self.total_propellant = float(self._cum[-1])

    def thrust(self, t: float, p0_psf: float) -> float:
        """Delivered thrust (lbf) at time t and ambient pressure p0 (2.42); never negative."""
        if t >= self.burnout_time:
            return 0.0
        return max(0.0, self.thrust_scale * self.t_vac(t) - p0_psf * self.exit_area)

    def propellant_consumed(self, t: float) -> float:
        tab = self.mdot
        x = tab.x
        if t <= x[0]:
            return 0.0
        if t >= x[-1]:
            return self.total_propellant
        tab(t)  # moves the table's cached bracket to t
        i = tab._i
        dt = t - x[i]
        y0 = tab.y[i]
        slope = (tab.y[i + 1] - y0) / (x[i + 1] - x[i])
        return self._cum[i] + y0 * dt + 0.5 * slope * dt * dt


def thrust_force_body(thrust: float, delta_y: float, delta_z: float) -> tuple[float, float, float]:
    """Eq 2.43."""
    return thrust, -thrust * delta_z, thrust * delta_y


def cross(r, f) -> tuple[float, float, float]:
    """r x f for 3-tuples, in scalar arithmetic (hot path)."""
    rx, ry, rz = r
    fx, fy, fz = f
    return ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
