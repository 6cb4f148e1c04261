"""Earth: J2-J4 gravity (eqs 2.32-2.34), geodetic altitude (2.35-2.40) and rotation (2.5, 2.23).

Constants are the dissertation's nomenclature values.
"""

from __future__ import annotations

import math

import numpy as np

MU_FT3_S2 = 1.407644176e16
R_EQUATOR_FT = 20_925_646.0
R_POLAR_FT = 20_855_486.0
J2 = 1.082631e-3
J3 = -2.55e-6
J4 = -1.61e-6
OMEGA_EARTH_RAD_S = 7.2921e-5  # 360 deg per sidereal day (section 2.2.1)
FLATTENING = 1.0 / 298.257  # eq 2.35
FLATTENING_FACTOR = (1.0 - FLATTENING) ** 2  # (1 - f)^2 of eq 2.36


def gravity_eci(x: float, y: float, z: float) -> tuple[float, float, float]:
    """Gravitational acceleration (ft/s^2, ECI) of the J2-J4 zonal field, eqs 2.32-2.34.

    Eq 2.33 as printed lacks the factor (Re/r)^2 in front of C2; without it the
    field is not the gradient of the zonal potential (tests/components/vehicle/test_earth.py
    checks against that gradient). We use C2 with the factor.
    """
    r2 = x * x + y * y + z * z
    r = math.sqrt(r2)
    s = z / r  # sin(geocentric latitude)
    rho = R_EQUATOR_FT / r
    rho2 = rho * rho
    s2 = s * s
    c1 = -1.0 + rho2 * (
        3.0 * J2 * (1.5 * s2 - 0.5)
        + 4.0 * J3 * rho * (2.5 * s2 * s - 1.5 * s)
        + 5.0 * J4 * rho2 * (35.0 / 8.0 * s2 * s2 - 3.75 * s2 + 0.375)
    )
    c2 = rho2 * (J2 * 3.0 * s + rho * J3 * (7.5 * s2 - 1.5) + rho2 * J4 * (17.5 * s2 * s - 7.5 * s))
    # Eq 2.34: g = mu/r^2 [C1 r_hat - C2 r_hat x (K x r_hat)], and r_hat x (K x r_hat) = K - s r_hat.
    k = MU_FT3_S2 / r2
    a_r = k * (c1 + c2 * s) / r
    return a_r * x, a_r * y, a_r * z - k * c2


def geodetic_altitude(x: float, y: float, z: float) -> tuple[float, float]:
    """(geodetic altitude ft, geodetic latitude rad) by the SAVANT formulas 2.35-2.40.

    Eq 2.39 as printed divides x^2 + y^2 by Rp^2; that puts the launch pad of
    Table 2.1 at 54,784 ft. With Re^2 (the ellipse equation x^2/Re^2 + z^2/Rp^2 = 1)
    the formula is the distance to the ellipsoid along the geodetic normal
    through the geodetic-latitude estimate 2.36, and agrees with an exact
    geodetic conversion to well under a foot below 300,000 ft.
    """
    # sqrt(x^2 + y^2), not math.hypot: CPython's hypot is its own algorithm, which a compiled twin of
    # this function (compiled_step.c) could not repeat to the last bit; well inside the Earth's
    # size the two differ by an ulp at most
    rxy = math.sqrt(x * x + y * y)
    phi = math.atan2(z, rxy)  # geocentric latitude
    big_phi = math.atan(math.tan(phi) / FLATTENING_FACTOR)  # eq 2.36
    cp, sp = math.cos(big_phi), math.sin(big_phi)
    a = (cp / R_EQUATOR_FT) ** 2 + (sp / R_POLAR_FT) ** 2  # 2.37
    b = -rxy * cp / R_EQUATOR_FT**2 - z * sp / R_POLAR_FT**2  # 2.38
    c = (z / R_POLAR_FT) ** 2 + rxy * rxy / R_EQUATOR_FT**2 - 1.0  # 2.39, corrected
    ba = b / a
    h = -ba - math.sqrt(ba * ba - c / a)  # 2.40
    return h, big_phi


def earth_relative_velocity(r, v) -> np.ndarray:
    """V_rel = V - omega_e x r (ECI components), eq 2.23 without wind."""
    return np.array([v[0] + OMEGA_EARTH_RAD_S * r[1], v[1] - OMEGA_EARTH_RAD_S * r[0], v[2]])


def launch_pad_axes(lat_geodetic: float, lon_inertial: float) -> np.ndarray:
    """Rows: the (up, east, north) unit vectors in ECI at a point with the given
    geodetic latitude and inertial longitude. This is C^{P/I} at that instant."""
    cl, sl = math.cos(lat_geodetic), math.sin(lat_geodetic)
    co, so = math.cos(lon_inertial), math.sin(lon_inertial)
    up = np.array([cl * co, cl * so, sl])
    east = np.array([-so, co, 0.0])
    north = np.array([-sl * co, -sl * so, cl])
    return np.vstack([up, east, north])
