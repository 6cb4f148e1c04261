"""Hoelkner's principles (3.16-3.34) on the Table 3.1 pitch plane: the printed transfer-function
coefficients against the state-space model 3.11 closed by 3.16, and the steady-state claims
against simulated step and ramp winds."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from aresi_cosim.analysis import hoelkner as H
from aresi_cosim.analysis.pitch_plane import TABLE_3_1 as P

KP, KD = 1.3484, 1.5023  # Table 4.1
GAINS = [(KP, KD, 0.0), (KP, KD, 0.3), (2.0, 1.0, 1.0), (0.8, 2.5, 0.5)]


@pytest.mark.parametrize("k", GAINS)
def test_printed_coefficients_3_18_to_3_23_equal_the_closed_loop_of_3_11(k):
    g = ct.ss2tf(H.closed_loop(k)[0, 0])
    num, den = np.asarray(g.num[0][0]), np.asarray(g.den[0][0])
    d = H.drift_tf(k)
    np.testing.assert_allclose(den / den[0], [1.0, d.B2, d.B1, d.B0], rtol=1e-9)
    np.testing.assert_allclose(num / den[0], [-d.A2, -d.A1, -d.A0], rtol=1e-9)


@pytest.mark.parametrize("k", GAINS)
def test_a_step_wind_gives_the_drift_ratio_minus_one_for_stable_gains_3_24(k):
    sys = H.closed_loop(k)
    assert np.all(np.linalg.eigvals(sys.A).real < 0)
    t = np.linspace(0.0, 600.0, 60001)
    _, y = ct.step_response(sys[0, 0], t)
    assert y[-1] == pytest.approx(-1.0, abs=1e-3)
    assert H.steady_drift_ratio(k) == pytest.approx(-1.0, rel=1e-12)


def test_drift_minimum_gains_hold_the_drift_below_the_wind_3_25_to_3_28():
    k3 = H.drift_minimum_k3(KP)
    k = (KP, KD, k3)
    lhs, rhs = H.drift_minimum_ratio_328(KP, k3)
    assert lhs == pytest.approx(rhs, rel=1e-12)
    poles = np.linalg.eigvals(H.closed_loop(k).A)
    assert min(abs(poles)) < 1e-9 and sorted(poles.real)[1] < 0  # one root at s = 0 (B0 = 0), two stable
    t = np.linspace(0.0, 300.0, 30001)
    _, y = ct.step_response(H.closed_loop(k)[0, 0], t)
    ratio = H.steady_drift_ratio(k)
    assert y[-1] == pytest.approx(ratio, rel=1e-6)
    assert -1.0 < ratio < 0.0  # |Z_dot_ss| < V_w (3.27)
    # -A1/B1 = -1/(1 + C) holds with C = mV (M_delta (K1 + K3) - M_alpha) / (K2 (Tc M_alpha + M_delta N_alpha));
    # 3.26 as printed divides by M_alpha K2 Tc + M_delta N_alpha / Tc, which does not give it
    c = P.m * P.V * (P.M_delta * (KP + k3) - P.M_alpha) / (KD * (P.Tc * P.M_alpha + P.M_delta * P.N_alpha))
    assert ratio == pytest.approx(-1.0 / (1.0 + c), rel=1e-12)
    assert -1.0 / (1.0 + H.c_326(k)) != pytest.approx(ratio, rel=0.1)


@pytest.mark.parametrize("k3", [0.3, 1.0, 2.0, 5.0])
def test_load_minimum_is_unstable_3_33(k3):
    """K1 = 0 with Table 4.1's K2: unstable at these K3; where M_delta K3 > M_alpha, through B0 < 0 as
    3.33 says, and at K3 = 0.3 through B1 < 0 (between 0.605 and 0.664 the loop is stable, which
    3.33's premise leaves aside: aresi validate's load_minimum_unstable_3_33)."""
    d = H.drift_tf((0.0, KD, k3))
    assert max(np.linalg.eigvals(H.closed_loop((0.0, KD, k3)).A).real) > 0
    if P.M_delta * k3 > P.M_alpha:
        assert d.B0 < 0
    else:
        assert d.B1 < 0


def test_alpha_and_delta_responses_3_29_3_30_and_the_ramp_limits_3_31_3_32():
    """The numerators of 3.29-3.30 are those of the closed loop, but alpha/alpha_w has the opposite
    sign of the printed one (alpha contains alpha_w itself), and the ramp limits of 3.31-3.32 lack
    the division by B0 that the final-value theorem gives: alpha -> M_delta K1 / B0, delta -> -M_alpha
    K1 / B0 for alpha_w = t."""
    k = (KP, KD, 0.3)
    sys = H.closed_loop(k)
    d = H.drift_tf(k)
    for row, expected in ((1, [1.0, P.M_delta * KD, P.M_delta * KP, 0.0]),
                          (2, [-0.3, -P.M_alpha * KD, -P.M_alpha * KP, 0.0])):
        g = ct.ss2tf(sys[row, 0])
        np.testing.assert_allclose(np.asarray(g.num[0][0]) / g.den[0][0][0], expected, rtol=1e-9, atol=1e-9)
    t = np.linspace(0.0, 800.0, 80001)
    _, a = ct.forced_response(sys[1, 0], t, t)  # alpha_w(t) = t: a unit ramp
    _, dl = ct.forced_response(sys[2, 0], t, t)
    assert a[-1] == pytest.approx(P.M_delta * KP / d.B0, rel=1e-3)
    assert dl[-1] == pytest.approx(-P.M_alpha * KP / d.B0, rel=1e-3)


def test_lqr_gains_solve_the_riccati_equation_and_stabilise_3_34():
    k, az, bz = H.lqr_gains((1.0, 1.0, 1.0))
    x = solve_continuous_are(az, bz[:, None], np.eye(3), np.array([[1.0]]))
    np.testing.assert_allclose(k, bz @ x, rtol=1e-8)
    assert np.all(np.linalg.eigvals(az - np.outer(bz, k)).real < 0)
