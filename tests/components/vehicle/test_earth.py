"""Earth model: J2-J4 gravity (2.32-2.34) against the gradient of the zonal potential,
geodetic altitude (2.35-2.40) against an exact conversion, and the liftoff state of Table 2.1."""

import math

import numpy as np
import pytest

from aresi_cosim.components.vehicle import earth

MU, RE = 1.407644176e16, 20_925_646.0
JN = {2: 1.082631e-3, 3: -2.55e-6, 4: -1.61e-6}


def potential(r):
    """U = mu/r [1 - sum_n Jn (Re/r)^n Pn(sin phi)], written here with numpy's Legendre series."""
    rn = np.linalg.norm(r)
    s = r[2] / rn
    total = 1.0
    for n, j in JN.items():
        coeffs = np.zeros(n + 1)
        coeffs[n] = 1.0
        total -= j * (RE / rn) ** n * np.polynomial.legendre.legval(s, coeffs)
    return MU / rn * total


@pytest.mark.parametrize("r", [
    (-8.7899e4, -1.8385e7, 9.9605e6),  # the pad (Table 2.1)
    (1.2e7, -1.5e7, 5.0e6),
    (3.0e6, 2.0e6, -2.05e7),  # near the south pole
    (2.2e7, 0.0, 0.0),  # equator
])
def test_gravity_is_the_gradient_of_the_j2_j4_potential(r):
    r = np.array(r, dtype=float)
    eps = 50.0
    grad = np.array([(potential(r + eps * e) - potential(r - eps * e)) / (2 * eps) for e in np.eye(3)])
    g = np.array(earth.gravity_eci(*r))
    np.testing.assert_allclose(g, grad, rtol=0, atol=2e-7 * np.linalg.norm(g))
    # and the J2-J4 terms are really there: point-mass gravity differs by ~1e-3
    g_point = -MU * r / np.linalg.norm(r) ** 3
    assert np.linalg.norm(g - g_point) > 1e-4 * np.linalg.norm(g)


def exact_geodetic(r, a=RE, b=20_855_486.0):
    """Bowring-style fixed-point iteration to convergence: independent of 2.35-2.40."""
    e2 = 1 - (b / a) ** 2
    p = math.hypot(r[0], r[1])
    lat = math.atan2(r[2], p * (1 - e2))
    for _ in range(50):
        n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(r[2], p * (1 - e2 * n / (n + h)))
    return h, lat


@pytest.mark.parametrize("lat_deg,h_ft", [(28.6, 0.0), (28.6, 35_000.0), (29.0, 130_000.0), (0.0, 3e5),
                                          (-45.0, 1e4), (70.0, 2e5)])
def test_geodetic_altitude_matches_exact_conversion(lat_deg, h_ft):
    a, b = RE, 20_855_486.0
    e2 = 1 - (b / a) ** 2
    lat = math.radians(lat_deg)
    n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    lon = 0.7
    r = ((n + h_ft) * math.cos(lat) * math.cos(lon), (n + h_ft) * math.cos(lat) * math.sin(lon),
         (n * (1 - e2) + h_ft) * math.sin(lat))
    h, phi = earth.geodetic_altitude(*r)
    assert h == pytest.approx(h_ft, abs=1.0)
    # 2.36 maps the geocentric latitude of the point, exact on the surface; above it
    # the estimate lags by about f sin(2 lat) h / R (0.0015 deg at 300,000 ft).
    assert math.degrees(phi) == pytest.approx(lat_deg, abs=1e-6 + 1e-8 * h_ft)


def test_liftoff_velocity_is_earth_rotation_eq_25():
    """V(0) = omega_e x r(0) = (1340.65, -6.41, 0) ft/s (eq 2.5, Table 2.1)."""
    r0 = np.array([-8.7899e4, -1.8385e7, 9.9605e6])
    v0 = np.cross([0, 0, earth.OMEGA_EARTH_RAD_S], r0)
    np.testing.assert_allclose(v0, [1340.65, -6.41, 0.0], atol=0.01)


def test_liftoff_geodetic_altitude_and_latitude():
    """Table 2.1's position lies 322 ft above the ellipsoid at geodetic latitude 28.6089 deg.

    The latitude equals -theta2 of section 2.2.7 (the body x-axis is along the local
    geodetic vertical); the printed 5-digit y (+-500 ft) leaves the altitude uncertain
    by about +-450 ft, so 322 ft is consistent with a pad near sea level.
    """
    h, lat = earth.geodetic_altitude(-8.7899e4, -1.8385e7, 9.9605e6)
    h_ex, lat_ex = exact_geodetic((-8.7899e4, -1.8385e7, 9.9605e6))
    assert h == pytest.approx(h_ex, abs=0.5)
    assert h == pytest.approx(322.07, abs=0.1)
    assert math.degrees(lat) == pytest.approx(28.6090, abs=1e-3)
