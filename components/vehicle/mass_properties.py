"""Mass, centre of gravity and inertia tensor vs time.

Each property is a table against propellant consumed (slug), which the motor
model integrates from its mass-flow table, so mass, cg and inertia stay
consistent with the thrust history whatever the time step. Stations are in the
structural frame S (positive aft of the vehicle top, eq 2.9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..common.tables import Table1D


@dataclass
class MassState:
    mass: float  # slug
    cg_s: tuple[float, float, float]  # ft, structural frame
    inertia: np.ndarray  # slug-ft^2 about the cg, body axes, 3x3 symmetric


class MassProperties:
    def __init__(self, liftoff_mass: float, consumed, cg_x, cg_y, cg_z, ixx, iyy, izz, ixy, ixz, iyz,
                 inertia_scale: float = 1.0, cg_shift_ft: float = 0.0):
        self.m0 = liftoff_mass
        mk = lambda v, n: Table1D(consumed, v, name=n)  # noqa: E731
        self.cg = [mk(cg_x, "cg_x"), mk(cg_y, "cg_y"), mk(cg_z, "cg_z")]
        self.inertia_tables = [mk(v, n) for v, n in ((ixx, "Ixx"), (iyy, "Iyy"), (izz, "Izz"),
                                                     (ixy, "Ixy"), (ixz, "Ixz"), (iyz, "Iyz"))]
        self.inertia_scale = inertia_scale
        self.cg_shift_ft = cg_shift_ft

    def at(self, consumed: float) -> MassState:
        ixx, iyy, izz, ixy, ixz, iyz = (t(consumed) for t in self.inertia_tables)
        s = self.inertia_scale
        inertia = s * np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        cg = (self.cg[0](consumed) + self.cg_shift_ft, self.cg[1](consumed), self.cg[2](consumed))
        return MassState(self.m0 - consumed, cg, inertia)


def lever_arm_body(point_s, cg_s) -> tuple[float, float, float]:
    """Body-axis vector from the cg to a point, both in S: C^{B/S} (P - c), C^{B/S} = diag(-1, 1, -1)."""
    return -(point_s[0] - cg_s[0]), point_s[1] - cg_s[1], -(point_s[2] - cg_s[2])
