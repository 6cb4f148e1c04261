"""Property-based tests (issue 10, hypothesis): the quaternion utilities, the structural filters,
the RCS hardware and the file parsers, over inputs nobody would pick by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from aresi_cosim.components.common import quaternion as Q
from aresi_cosim.components.controller.filters import NMP_FILTERS, DiscreteFilter
from aresi_cosim.components.rcs.thrusters import PulsedRCS

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@st.composite
def unit_quaternions(draw):
    v = np.array([draw(st.floats(-1, 1, allow_nan=False)) for _ in range(4)])
    n = float(np.linalg.norm(v))
    assume(n > 1e-3)
    return tuple(v / n)


def _close_up_to_sign(a, b, tol=1e-12):
    a, b = np.asarray(a), np.asarray(b)
    return min(np.max(np.abs(a - b)), np.max(np.abs(a + b))) < tol


@settings(max_examples=300, deadline=None)
@given(unit_quaternions(), unit_quaternions())
def test_quaternion_composition_inverse_error_and_dcm(a, b):
    inv = (-a[0], -a[1], -a[2], a[3])
    assert _close_up_to_sign(Q.compose(a, inv), (0, 0, 0, 1))
    assert _close_up_to_sign(Q.error_quaternion(a, a), (0, 0, 0, 1))
    assert math.isclose(float(np.linalg.norm(Q.compose(a, b))), 1.0, abs_tol=1e-12)
    ca, cb = Q.dcm_from_quat(a), Q.dcm_from_quat(b)
    np.testing.assert_allclose(ca @ ca.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(ca) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(Q.dcm_from_quat(Q.compose(a, b)), ca @ cb, atol=1e-12)
    assert _close_up_to_sign(Q.quat_from_dcm(ca), a, tol=1e-9)
    # the error of b relative to a is the rotation that takes a to b: C(q_e) = C(b) C(a)^T (2.46)
    np.testing.assert_allclose(Q.dcm_from_quat(Q.error_quaternion(a, b)), cb @ ca.T, atol=1e-12)
    assert 0.0 <= Q.rotation_angle(a) <= math.pi + 1e-12


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=4, max_size=4))
def test_normalize_gives_a_unit_quaternion(v):
    assume(float(np.linalg.norm(v)) > 1e-6)
    assert math.isclose(float(np.linalg.norm(Q.normalize(v))), 1.0, rel_tol=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-4, 0.1))
def test_the_nmp_filters_are_stable_at_any_sample_time_in_range(dt):
    """Tustin maps the stable continuous sections (a1, a0 > 0) inside the unit circle for every
    dt > 0; checked from the discrete coefficients and by an impulse response that dies out."""
    f = DiscreteFilter(NMP_FILTERS, dt)
    for _, (a1, a2) in f.coef:
        assert max(abs(np.roots([1.0, a1, a2]))) < 1.0
    f.update(1.0 / dt)
    peak, y = 0.0, 0.0
    n = int(round(10.0 / dt))  # 10 s: F1's slowest pole decays by exp(-5.95 * 10)
    for k in range(n):
        y = f.output(0.0)
        f.update(0.0)
        peak = max(peak, abs(y))
    assert abs(y) < 1e-6 * max(peak, 1e-12) + 1e-12


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cmds=st.lists(st.floats(-2e5, 2e5, allow_nan=False), min_size=1, max_size=120),
       authority=st.floats(0.0, 1.0), h=st.sampled_from([0.005, 0.01, 0.02]),
       period=st.sampled_from([0.05, 0.1, 0.2]), fail_time=st.floats(0.0, 3.0))
def test_the_rcs_never_delivers_more_than_its_authority(cmds, authority, h, period, fail_time):
    r = PulsedRCS(authority=authority, pwm_period=period, fail_time=fail_time)
    r.initialize(0.0)
    limit = r.t_max_nominal * authority * (1 + 1e-12) + 1e-9
    used = 0.0
    for k, c in enumerate(cmds):
        r.T_rcs_cmd = c
        r.evaluate()
        assert abs(r.T_rcs) <= limit
        if k * h >= fail_time - 1e-9:
            assert r.T_rcs == 0.0
        r.step(k * h, h)
        assert r.propellant_used >= used  # propellant is never given back
        used = r.propellant_used
