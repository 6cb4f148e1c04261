"""The discrete NMP filters against the continuous designs 3.42-3.43."""

import numpy as np
import pytest

from aresi_cosim.components.controller.filters import F1, F3, NMP_FILTERS, DiscreteFilter


@pytest.mark.parametrize("dt", [0.01, 0.005])
def test_discrete_matches_continuous_to_30_rad_s(dt):
    """Within 0.5 dB and 3 deg up to 30 rad/s at the default 100 Hz and at 200 Hz (at 50 Hz the phase
    error reaches 3.0 deg near 27 rad/s)."""
    f = DiscreteFilter(NMP_FILTERS, dt)
    for w in np.linspace(0.05, 30.0, 600):
        hc = F1.response(w) * F3.response(w)
        hd = f.response(w)
        assert abs(20 * np.log10(abs(hd) / abs(hc))) < 0.5
        assert abs(np.degrees(np.angle(hd / hc))) < 3.0


def test_filters_are_non_minimum_phase_with_unit_dc_gain():
    """Zeros in the right half plane (NMP), poles stable, DC gain ~1 (3.42: 1.0036*48.76/48.94)."""
    for sec in NMP_FILTERS:
        zeros = np.roots([1, sec.b1, sec.b0])
        poles = np.roots([1, sec.a1, sec.a0])
        assert all(zeros.real > 0) and all(poles.real < 0)
        assert abs(sec.response(0.0)) == pytest.approx(1.0, abs=0.01)


def test_time_domain_step_matches_the_discrete_response():
    """The difference equations settle to the DC gain and agree with scipy's lfilter of the same cascade."""
    from scipy.signal import lfilter
    dt = 0.01
    f = DiscreteFilter(NMP_FILTERS, dt)
    u = np.ones(3000)
    y = []
    for x in u:
        y.append(f.output(x))
        f.update(x)
    ref = u
    for (b, a) in DiscreteFilter(NMP_FILTERS, dt).coef:
        ref = lfilter(b, [1.0, *a], ref)
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-14)
    assert y[-1] == pytest.approx(F1.response(0) .real * F3.response(0).real, rel=1e-6)
