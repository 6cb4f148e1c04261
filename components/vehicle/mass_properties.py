"""Mass, centre of gravity and inertia tensor vs time.

Each property is a table against propellant consumed (slug), which the motor
model integrates from its mass-flow table, so mass, cg and inertia stay
consistent with the thrust history whatever the time step. Stations are in the
structural frame S (positive aft of the vehicle top, eq 2.9).
"""

from __future__ import annotations

import numpy as np

from ..common.tables import MultiTable


class MassState:
    """mass (slug), cg_s (ft, structural frame), inertia (slug-ft^2 about the cg, body axes, 3x3
    symmetric; built on first use), inertia_rows and inertia_inv (row-major 9-tuples of I and I^-1:
    the rigid-body equation uses these, which cost no numpy call)."""

    __slots__ = ("mass", "cg_s", "inertia_rows", "inertia_inv", "_inertia")

    def __init__(self, mass, cg_s, inertia_rows, inertia_inv):
        self.mass, self.cg_s, self.inertia_rows, self.inertia_inv = mass, cg_s, inertia_rows, inertia_inv
        self._inertia = None

    @property
    def inertia(self) -> np.ndarray:
        if self._inertia is None:
            self._inertia = np.array(self.inertia_rows).reshape(3, 3)
        return self._inertia


class MassProperties:
    def __init__(self, liftoff_mass: float, consumed, cg_x, cg_y, cg_z, ixx, iyy, izz, ixy, ixz, iyz,
                 inertia_scale: float = 1.0, cg_shift_ft: float = 0.0):
        self.m0 = liftoff_mass
        self.inertia_scale = inertia_scale
        self.cg_shift_ft = cg_shift_ft
        self._all = MultiTable(consumed, [cg_x, cg_y, cg_z, ixx, iyy, izz, ixy, ixz, iyz], name="mass properties")

    def at(self, consumed: float) -> MassState:
        cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz = self._all(consumed)
        s = self.inertia_scale
        ixx, iyy, izz, ixy, ixz, iyz = s * ixx, s * iyy, s * izz, s * ixy, s * ixz, s * iyz
        rows = (ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
        # symmetric 3x3 inverse by cofactors (scalar math: numpy's solve costs ~10 us per call here)
        a, b, c = iyy * izz - iyz * iyz, ixz * iyz - ixy * izz, ixy * iyz - ixz * iyy
        det = ixx * a + ixy * b + ixz * c
        d, e, f = ixx * izz - ixz * ixz, ixy * ixz - ixx * iyz, ixx * iyy - ixy * ixy
        inv = (a / det, b / det, c / det, b / det, d / det, e / det, c / det, e / det, f / det)
        return MassState(self.m0 - consumed, (cx + self.cg_shift_ft, cy, cz), rows, inv)


def lever_arm_body(point_s, cg_s) -> tuple[float, float, float]:
    """Body-axis vector from the cg to a point, both in S: C^{B/S} (P - c), C^{B/S} = diag(-1, 1, -1)."""
    return -(point_s[0] - cg_s[0]), point_s[1] - cg_s[1], -(point_s[2] - cg_s[2])
