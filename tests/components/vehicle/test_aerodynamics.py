"""Aerodynamic force and moment (2.25-2.31, 2.62) for hand-computed states, and the Table 3.1 point."""

import math

import numpy as np
import pytest

from aresi_cosim.components.vehicle.aerodynamics import aero_force_moment, air_data, center_of_pressure_station
from aresi_cosim.components.vehicle.mass_properties import lever_arm_body
from aresi_cosim.components.vehicle.reference_data import ReferenceData

S, B, XA = 116.2, 12.16, 275.6


@pytest.fixture(scope="module")
def aero():
    return ReferenceData().aero()


def test_air_data_angles():
    """alpha = atan(Vz/Vx), beta = asin(Vy/V) (2.28-2.29), Q = rho V^2 / 2 (2.27), M = V/a (2.26)."""
    v = (1300.0, -40.0, 25.0)
    vm, mach, q, a, b = air_data(v, 7.76e-4, 979.0)
    n = math.sqrt(1300**2 + 40**2 + 25**2)
    assert vm == pytest.approx(n)
    assert mach == pytest.approx(n / 979.0)
    assert q == pytest.approx(0.5 * 7.76e-4 * n * n)
    assert a == pytest.approx(math.atan(25 / 1300))
    assert b == pytest.approx(math.asin(-40 / n))


def test_force_and_moment_by_hand(aero):
    """At Mach 1.37, Q = 704.2 psf, alpha = 1 deg, beta = -0.5 deg, cg on the axis at 242.81 ft:
    forces from 2.25/2.30 and moments as r x F plus the coefficient moments, computed here with numpy."""
    c = aero.at(1.37)
    q, al, be = 704.2, math.radians(1.0), math.radians(-0.5)
    cg = (242.81, 0.0, 0.0)
    lever = lever_arm_body((XA, 0, 0), cg)
    f, m = aero_force_moment(c, q, al, be, 5000.0, S, B, lever)
    qs = q * S
    f_exp = np.array([-(c.C_A * qs - 5000.0), c.C_Y_beta * be * qs, -(c.C_N0 + c.C_N_alpha * al) * qs])
    r = np.array([cg[0] - XA, 0.0, 0.0])  # body x points forward; the reference point is aft of the cg
    m_exp = np.cross(r, f_exp) + qs * B * np.array([c.C_Mr_beta * be, c.C_Mp0 + c.C_Mp_alpha * al,
                                                    c.C_My_beta * be])
    np.testing.assert_allclose(f, f_exp, rtol=1e-12)
    np.testing.assert_allclose(m, m_exp, rtol=1e-12)


def test_table31_aerodynamics_at_60s(aero):
    """CN_alpha = 0.1465 /deg, N_alpha = 686,819 lbf/rad at Q = 704.2 psf, and the pitching moment of a
    positive alpha about the 60 s cg is +x_cp N with x_cp = 121.2 ft (unstable, Table 3.1)."""
    c = aero.at(1.37)
    assert math.radians(1) * c.C_N_alpha == pytest.approx(0.1465, rel=1e-3)
    q = 686_819.0 / (S * c.C_N_alpha)
    assert q == pytest.approx(704.2, rel=1e-3)
    cg = (296.0 - 53.19, 0.0, 0.0)
    x_cp_station = center_of_pressure_station(c, 0.0, XA, B)
    assert cg[0] - x_cp_station == pytest.approx(121.2, abs=0.5)
    al = math.radians(0.5)
    f, m = aero_force_moment(c, q, al, 0.0, 0.0, S, B, lever_arm_body((XA, 0, 0), cg))
    normal = -f[2]
    assert m[1] == pytest.approx(121.2 * normal, rel=5e-3)
    # M_alpha = x_cp N_alpha / Iy = 0.3807 s^-2 (3.7)
    assert 121.2 * q * S * c.C_N_alpha / 2.186e8 == pytest.approx(0.3807, rel=2e-3)


def test_yaw_plane_mirrors_pitch_plane(aero):
    """Axisymmetry: a sideslip beta gives the same destabilising moment in yaw as alpha does in pitch,
    with the signs of the body axes (positive beta -> side force -y, yaw moment -z)."""
    c = aero.at(2.0)
    cg = (250.0, 0.0, 0.0)
    lever = lever_arm_body((XA, 0, 0), cg)
    ang = math.radians(0.7)
    fa, ma = aero_force_moment(c, 500.0, ang, 0.0, 0.0, S, B, lever)
    fb, mb = aero_force_moment(c, 500.0, 0.0, ang, 0.0, S, B, lever)
    assert fb[1] == pytest.approx(fa[2])
    assert mb[2] == pytest.approx(-ma[1])
