"""Thrust with the ambient correction (2.42) and the gimballed force and torque (2.43-2.44)."""

import math

import numpy as np
import pytest

from aresi_cosim.components.vehicle.mass_properties import lever_arm_body
from aresi_cosim.components.vehicle.propulsion import cross, thrust_force_body
from aresi_cosim.components.vehicle.reference_data import ReferenceData


@pytest.fixture(scope="module")
def motor():
    return ReferenceData().motor()


def test_delivered_thrust_is_vacuum_minus_p0_ae(motor):
    for t, p0 in ((0.0, 2116.2), (30.0, 900.0), (60.0, 512.0), (110.0, 10.0)):
        assert motor.thrust(t, p0) == pytest.approx(motor.t_vac(t) - p0 * 122.137)
    assert motor.thrust(motor.burnout_time + 1.0, 0.0) == 0.0


def test_mass_flow_integrates_to_the_propellant(motor):
    """The propellant consumed is the integral of the mass-flow table (checked on a finer grid)."""
    t = np.linspace(0.0, motor.burnout_time, 20001)
    md = np.array([motor.mdot(x) for x in t])
    total = float(np.sum(0.5 * (md[1:] + md[:-1]) * np.diff(t)))
    assert motor.total_propellant == pytest.approx(total, rel=1e-4)


def test_gimbal_force_and_torque_by_hand():
    """Eq 2.43 force and the torque of the gimbal point about the cg: for the liftoff cg (220.31, 0.02, 0.01)
    the pitch torque of delta_y is (X_g - c_x) T delta_y plus the offsets' terms, computed with numpy."""
    thrust, dy, dz = 3.0e6, math.radians(1.0), math.radians(-0.5)
    f = thrust_force_body(thrust, dy, dz)
    np.testing.assert_allclose(f, [thrust, -thrust * dz, thrust * dy])
    cg = (220.31, 0.02, 0.01)
    r = lever_arm_body((296.0, 0.0, 0.0), cg)
    np.testing.assert_allclose(r, [-(296.0 - 220.31), -0.02, 0.01])
    np.testing.assert_allclose(cross(r, f), np.cross(r, f), rtol=1e-12)
    # a positive pitch gimbal pitches the nose up (+y torque): M_delta > 0 in 3.8
    assert cross(r, f)[1] == pytest.approx(75.69 * thrust * dy + 0.01 * thrust, rel=1e-9)
