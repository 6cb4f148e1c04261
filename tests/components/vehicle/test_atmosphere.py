"""The tabulated 1976 standard atmosphere against the ussa1976 package and published 1976 values."""

import numpy as np
import pytest

from aresi_cosim.components.vehicle.atmosphere import StandardAtmosphere

FT = 0.3048
PSF = 47.88025898
SLUGFT3 = 515.3788184

# U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), geometric altitude: (Z m, p Pa, rho kg/m3, a m/s)
PUBLISHED = [
    (0.0, 101325.0, 1.2250, 340.294),
    (10_000.0, 2.6500e4, 4.1351e-1, 299.532),
    (20_000.0, 5.5293e3, 8.8910e-2, 295.069),
    (30_000.0, 1.1970e3, 1.8410e-2, 301.709),
    (50_000.0, 7.9779e1, 1.0269e-3, 329.799),
    (80_000.0, 1.0524, 1.8458e-5, 282.543),
]


@pytest.fixture(scope="module")
def atm():
    return StandardAtmosphere()


@pytest.mark.parametrize("z,p,rho,a", PUBLISHED)
def test_published_1976_values(atm, z, p, rho, a):
    r, pp, aa = atm(z / FT)
    assert pp * PSF == pytest.approx(p, rel=1e-3)
    assert r * SLUGFT3 == pytest.approx(rho, rel=1e-3)
    assert aa * FT == pytest.approx(a, rel=2e-4)


def test_table_against_the_package_between_nodes(atm):
    """Mid-node values (the worst case of interpolation) agree with ussa1976 to 5e-5 relative."""
    ussa1976 = pytest.importorskip("ussa1976")
    h_ft = np.arange(50.0, 300_000.0, 997.0)
    ds = ussa1976.compute(z=h_ft * FT, variables=["p", "rho", "cs"])
    rho, p, a = np.array([atm(h) for h in h_ft]).T
    np.testing.assert_allclose(p * PSF, ds["p"].values, rtol=5e-5)
    np.testing.assert_allclose(rho * SLUGFT3, ds["rho"].values, rtol=5e-5)
    ok = np.isfinite(ds["cs"].values)
    np.testing.assert_allclose(a[ok] * FT, ds["cs"].values[ok], rtol=5e-5)
    assert atm.top_ft >= 300_000.0
