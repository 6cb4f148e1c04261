"""Mass properties at the dissertation's data points (eq 2.59, nomenclature, Tables 3.1 and 4.1)."""

import numpy as np
import pytest

from aresi_cosim.components.vehicle.reference_data import ReferenceData


@pytest.fixture(scope="module")
def data():
    return ReferenceData()


def test_liftoff_inertia_tensor_and_cg(data):
    """Eq 2.59 and the nomenclature's cg (220.31, 0.02, 0.01) ft, each element to 0.5 %."""
    ms = data.mass_properties().at(0.0)
    eq259 = np.array([[1.2634e6, -1.5925e3, 5.5250e4], [-1.5925e3, 2.8797e8, -1.5263e3],
                      [5.5250e4, -1.5263e3, 2.8798e8]])
    np.testing.assert_allclose(ms.inertia, eq259, rtol=5e-3)
    np.testing.assert_allclose(ms.cg_s, [220.31, 0.02, 0.01], rtol=5e-3)


def test_mass_properties_at_60s_of_burn(data):
    """At the propellant the motor has burned by t = 60 s: m = 38,901 slug, Iyy 2.186e8, Ixx 9.2356e5
    (Tables 3.1, 4.1), gimbal-to-cg 53.19 ft."""
    motor = data.motor()
    ms = data.mass_properties().at(motor.propellant_consumed(60.0))
    assert ms.mass == pytest.approx(38_901.0, rel=1e-3)
    assert ms.inertia[1, 1] == pytest.approx(2.186e8, rel=1e-3)
    assert ms.inertia[0, 0] == pytest.approx(9.2356e5, rel=1e-3)
    assert 296.0 - ms.cg_s[0] == pytest.approx(53.19, rel=1e-3)


def test_inertia_stays_physical_to_burnout(data):
    """Positive definite, and the triangle inequality of principal moments, at every point of the burn."""
    mp = data.mass_properties()
    motor = data.motor()
    for c in np.linspace(0.0, motor.total_propellant, 50):
        i = mp.at(c).inertia
        ev = np.linalg.eigvalsh(i)
        assert ev.min() > 0
        assert ev[0] + ev[1] >= ev[2] * (1 - 1e-9)
        assert mp.at(c).mass > 0
