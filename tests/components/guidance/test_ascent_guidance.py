"""Ascent guidance: launch azimuth for 51.6 deg, the roll/pitch transition geometry, the gravity turn."""

import math

import numpy as np
import pytest

from aresi_cosim.components.common.model import ModelError
from aresi_cosim.components.common.quaternion import dcm_from_quat, quat_from_euler123
from aresi_cosim.components.guidance.ascent import AscentGuidance, launch_azimuth
from aresi_cosim.components.vehicle import earth

R0 = np.array([-8.7899e4, -1.8385e7, 9.9605e6])
Q0 = quat_from_euler123(*np.radians([89.9881, -28.6090, -90.2739]))


def make(**kw):
    g = AscentGuidance(**kw)
    g.set(r_eci_x=R0[0], r_eci_y=R0[1], r_eci_z=R0[2], q1=Q0[0], q2=Q0[1], q3=Q0[2], q4=Q0[3])
    v0 = np.cross([0, 0, earth.OMEGA_EARTH_RAD_S], R0)
    g.set(v_eci_x=v0[0], v_eci_y=v0[1], v_eci_z=v0[2])
    g.initialize(0.0)
    return g


def gravity_turn_command(g, t=100.0):
    """The command's DCM at t in the gravity turn, with the position (above the pad) and the velocity
    (in no particular plane) it was given."""
    g.time = t
    r = R0 * 1.002
    v = np.array([2000.0, -1500.0, 2500.0])
    g.set(r_eci_x=r[0], r_eci_y=r[1], r_eci_z=r[2], v_eci_x=v[0], v_eci_y=v[1], v_eci_z=v[2])
    g.evaluate()
    assert g.phase == 3
    return dcm_from_quat([g.q1c, g.q2c, g.q3c, g.q4c]), r, v


def test_launch_azimuth_for_the_iss():
    """sin A = cos i / cos L (non-rotating: 45.0 deg at L = 28.61 deg), less the Earth-rotation
    correction: about 42.8 deg, the dissertation's 'about 42 deg' (section 2.4)."""
    lat = math.radians(28.6089)
    assert math.degrees(launch_azimuth(math.radians(51.6), lat, 1e12, 2.09e7)) == pytest.approx(45.0, abs=0.1)
    az = math.degrees(launch_azimuth(math.radians(51.6), lat, 25_600.0, 2.09e7))
    assert az == pytest.approx(42.0, abs=1.5)


def test_transition_ends_with_body_minus_z_toward_the_azimuth():
    """After the transition, the nose is tilted by pitch_over toward the launch azimuth (in the pad's
    up/east/north axes) and body y is normal to the pitch plane."""
    g = make()
    t_end = g.t_vertical + g.t_transition
    g.time = t_end - 1e-9
    g.evaluate()
    c = dcm_from_quat([g.q1c, g.q2c, g.q3c, g.q4c])
    _, lat = earth.geodetic_altitude(*R0)
    pad = earth.launch_pad_axes(lat, math.atan2(R0[1], R0[0]))
    x_b = pad @ c[0]
    z_b = pad @ c[2]
    az = g.launch_azimuth
    d = np.array([0.0, math.sin(az), math.cos(az)])  # downrange in (up, east, north)
    # The liftoff attitude carries a 0.012 deg roll offset (theta1 = 89.9881 deg), hence the tolerance.
    assert math.degrees(math.acos(x_b[0])) == pytest.approx(math.degrees(g.pitch_over), abs=0.02)
    horiz = x_b[1:] / np.linalg.norm(x_b[1:])
    assert math.degrees(math.atan2(horiz[0], horiz[1])) == pytest.approx(math.degrees(az), abs=0.05)
    assert float(-z_b @ d) > math.cos(g.pitch_over) - 1e-3
    assert math.degrees(g.roll_maneuver) == pytest.approx(90 - math.degrees(az), abs=1e-9)


def test_gravity_turn_in_the_velocity_plane_points_the_body_along_the_relative_velocity():
    """plane_hold = 0: body x along V_rel, body y along r x V_rel (zero alpha and beta)."""
    g = make(plane_hold=0)
    c, r, v = gravity_turn_command(g)
    vr = earth.earth_relative_velocity(r, v)
    np.testing.assert_allclose(c[0], vr / np.linalg.norm(vr), atol=1e-12)
    assert abs(c[1] @ r) < 1e-9 * np.linalg.norm(r)


def test_gravity_turn_holds_the_launch_azimuth_plane():
    """plane_hold = 1 (the default): body y is the normal of the great circle through the pad at the
    launch azimuth, turned with the Earth to the time of the call; body x is V_rel's part in that
    plane, so a velocity out of the plane shows as sideslip and is not followed."""
    g = make()
    assert g.plane_hold == 1
    c, r, v = gravity_turn_command(g)
    # the plane's normal, built here from the pad axes: r0 x (cos A north + sin A east) at t = 0
    _, lat = earth.geodetic_altitude(*R0)
    _, east, north = earth.launch_pad_axes(lat, math.atan2(R0[1], R0[0]))
    az = g.launch_azimuth
    n0 = np.cross(R0, math.cos(az) * north + math.sin(az) * east)
    n0 /= np.linalg.norm(n0)
    a = earth.OMEGA_EARTH_RAD_S * 100.0
    n = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]]) @ n0
    np.testing.assert_allclose(c[1], n, atol=1e-12)
    vr = earth.earth_relative_velocity(r, v)
    vp = vr - (vr @ n) * n
    np.testing.assert_allclose(c[0], vp / np.linalg.norm(vp), atol=1e-12)
    # the plane contains the Earth's centre: it is a great circle, not the pad's tangent plane
    assert abs(n0 @ R0) < 1e-9 * np.linalg.norm(R0)


@pytest.mark.parametrize("inputs, pattern", [
    ({}, r"lift-off position input \(r_eci_x, r_eci_y, r_eci_z\) has \|r\| = 0 ft, inside the Earth"),
    ({"r_eci_x": 6.0e6}, r"\|r\| = 6e\+06 ft, inside the Earth"),
    ({"r_eci_x": 2.09e7}, r"the lift-off velocity input \(v_eci_x, v_eci_y, v_eci_z\) is zero"),
    ({"r_eci_x": 2.09e7, "v_eci_y": 1340.0, "q4": 0.0}, r"initial attitude quaternion input has norm 0, not 1"),
])
def test_a_lift_off_state_no_vehicle_can_have_is_refused(inputs, pattern):
    """The guidance's inputs at initialization are the vehicle's lift-off state: left at zero (never
    connected), inside the Earth, at rest in ECI or with a quaternion that is not one, they are refused
    in one message naming the inputs, never flown."""
    g = AscentGuidance()
    g.set(**inputs)
    with pytest.raises(ModelError, match=pattern):
        g.initialize(0.0)
