"""Aerodynamic forces and moments, eqs 2.23-2.31 and 2.62.

Coefficients are Mach tables (data/ares_i_reference.toml, section
[aerodynamics]); the base force is a table in altitude. Angles in rad,
coefficients per rad.

Stations: the structural frame S has its origin at the vehicle top and, by
eq 2.9 (C^{B/S} = diag(-1, 1, -1)), its x-axis pointing aft, so stations are
positive distances aft of the top (X_a = 275.6 ft, cg 220.31 ft at liftoff).
The lever arm of a point P about the cg in body axes is r_B = C^{B/S}(P_S - c_S).
With this, eq 2.62 gives the centre of pressure and the destabilising
moment x_cp N of Table 3.1 with C_Mp_alpha > 0. The printed matrices of 2.31
and 2.44 are the same cross products written with the nomenclature's negative
stations (S axes taken parallel to B); they differ from ours only in the sign
of the c_z term, a 0.01 ft offset (docs/conventions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..common.tables import MultiTable, Table1D

COEFFICIENTS = ("C_A", "C_Y_beta", "C_N0", "C_N_alpha", "C_Mr_beta", "C_Mp0", "C_Mp_alpha", "C_My_beta")


@dataclass
class AeroCoefficients:
    """The eight Mach-dependent coefficients of 2.25 and 2.31, evaluated at one Mach."""

    C_A: float
    C_Y_beta: float
    C_N0: float
    C_N_alpha: float
    C_Mr_beta: float
    C_Mp0: float
    C_Mp_alpha: float
    C_My_beta: float


class AeroTables:
    def __init__(self, mach, columns: dict, base_altitude_ft, base_force_lbf, scale_cn_alpha: float = 1.0):
        missing = [c for c in COEFFICIENTS if c not in columns]
        if missing:
            raise ValueError(f"aerodynamics: missing coefficient tables {missing}")
        self._all = MultiTable(mach, [columns[c] for c in COEFFICIENTS], name="aerodynamic coefficients")
        self._scaled = tuple(k for k, c in enumerate(COEFFICIENTS)
                             if c in ("C_N_alpha", "C_Y_beta", "C_Mp_alpha", "C_My_beta"))
        self.base_force = Table1D(base_altitude_ft, base_force_lbf, name="base_force")
        self.scale_cn_alpha = scale_cn_alpha

    def at(self, mach: float) -> AeroCoefficients:
        v = self._all(mach)
        # A dispersion of C_N_alpha moves the normal force and, at a fixed centre of
        # pressure, the pitching moment with it (Table 3.4 disperses CN_alpha alone).
        s = self.scale_cn_alpha
        if s != 1.0:
            for k in self._scaled:
                v[k] *= s
        return AeroCoefficients(*v)


def air_data(vm_b, rho: float, a: float) -> tuple[float, float, float, float, float]:
    """(V_m ft/s, Mach, Q psf, alpha rad, beta rad) from the body-axis airspeed vector (2.26-2.29).

    alpha = atan(V_mz / V_mx) is written with atan2 so that it stays defined
    for any direction of the relative wind.
    """
    vx, vy, vz = vm_b
    vm = math.sqrt(vx * vx + vy * vy + vz * vz)
    if vm < 1e-9:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    alpha = math.atan2(vz, vx)
    beta = math.asin(max(-1.0, min(1.0, vy / vm)))
    return vm, vm / a, 0.5 * rho * vm * vm, alpha, beta


def aero_force_moment(coef: AeroCoefficients, q_bar: float, alpha: float, beta: float, base_force: float,
                      s_ref: float, b_ref: float, lever_b) -> tuple[tuple, tuple]:
    """Body-axis aerodynamic force (lbf) and moment about the cg (ft-lbf), eqs 2.25, 2.30, 2.31.

    lever_b: body-axis vector from the cg to the aerodynamic reference point.
    """
    qs = q_bar * s_ref
    drag = coef.C_A * qs - base_force
    side = coef.C_Y_beta * beta * qs
    normal = (coef.C_N0 + coef.C_N_alpha * alpha) * qs
    fx, fy, fz = -drag, side, -normal
    rx, ry, rz = lever_b
    qsb = qs * b_ref
    mx = ry * fz - rz * fy + coef.C_Mr_beta * beta * qsb
    my = rz * fx - rx * fz + (coef.C_Mp0 + coef.C_Mp_alpha * alpha) * qsb
    mz = rx * fy - ry * fx + coef.C_My_beta * beta * qsb
    return (fx, fy, fz), (mx, my, mz)


def center_of_pressure_station(coef: AeroCoefficients, alpha: float, x_a: float, b_ref: float) -> float:
    """X_cp (ft aft of the top) of eq 2.62; at alpha = 0 with C_N0 = 0 the slope ratio is used."""
    cn = coef.C_N0 + coef.C_N_alpha * alpha
    cm = coef.C_Mp0 + coef.C_Mp_alpha * alpha
    if abs(cn) < 1e-9:
        cn, cm = coef.C_N_alpha, coef.C_Mp_alpha
    return x_a - cm * b_ref / cn
