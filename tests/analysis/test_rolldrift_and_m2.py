"""Chapter 4's linear roll-drift criterion and chapter 5's steady oscillation, from the formulas."""

import math

import numpy as np
import pytest

from aresi_cosim.analysis import rolldrift as rd


def test_B_and_critical_q4e_table_41():
    t = rd.TABLE_4_1
    b = rd.criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"])
    assert b == pytest.approx(0.9595, rel=2e-3)  # 0.9580 as printed (l = 53 ft)
    assert rd.q4e_critical(0.9595) == pytest.approx(0.6294, abs=1e-4)
    assert 2 * math.degrees(math.acos(rd.q4e_critical(0.9595))) == pytest.approx(102.0, abs=0.5)


@pytest.mark.parametrize("dq", [-0.02, 0.02])
def test_criterion_411_is_where_a_root_of_47_crosses_the_imaginary_axis(dq):
    """Independent of the Routh algebra: the roots of the characteristic equation 4.7 move into the right
    half-plane as q4e falls through the 4.11 bound."""
    t = rd.TABLE_4_1
    k = t["T"] * t["l"] / t["I"]
    qc = rd.q4e_critical(rd.criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"]))
    roots = rd.char_poly_roots(qc + dq, k, t["Kp"], t["Kd"])
    assert (max(roots.real) < 0) == (dq > 0)


def test_table_52_from_the_quartic_514():
    m = rd.oscillation_m2(**rd.TABLE_5_1)
    assert m["c1"] == pytest.approx(0.7768, abs=1e-4)
    assert m["omega"] == pytest.approx(0.6994, abs=1e-4)
    assert m["tau"] == pytest.approx(-1.3963, abs=1e-4)
    assert m["R"] == pytest.approx(0.05979, abs=1e-5)
    assert m["R_hat"] == pytest.approx(0.08348, abs=1e-5)
    # the self-consistent c4 and theta, not the printed 0.6242 and -36.90 deg (DESIGN.md)
    assert abs(m["c4"]) == pytest.approx(math.sqrt(1 - m["c1"] ** 2 - m["R"] ** 2), rel=1e-9)
    assert abs(m["c4"]) == pytest.approx(0.6268, abs=1e-4)
    assert m["theta_deg"] == pytest.approx(-38.90, abs=0.01)
    a, p, kp, kd = (rd.TABLE_5_1[k] for k in ("a", "p", "Kp_hat", "Kd_hat"))
    x = m["quartic_root_x"]
    f = x**4 + (3 - 4 * a) * p**2 * x**3 + ((2 * a - 1) * (2 * a - 3) * p**2 + 4 * kd**2) * p**2 * x**2 \
        + ((2 * a - 1) ** 2 * p**2 + 4 * kd**2) * p**4 * x - 4 * p**4 * kp**2
    assert abs(f) < 1e-18 and np.isclose(m["R_hat"], abs(m["tau"]) * m["R"])


def test_table_43_loci_and_the_gamma_bound_on_e7():
    """Cases 1 and 2 stable at the nominal gain, case 3 (aerodynamics of Appendix E) unstable, and
    gamma = 4 (Figure 4.33) restores it; without aerodynamics the smallest stabilising gamma found by
    bisection on the eigenvalues equals the closed form 4.34."""
    import math

    import numpy as np

    from aresi_cosim.analysis import rolldrift as rd
    from aresi_cosim.orchestrator.aresi.studies.linear import operating_point
    par = rd.table43_params_from(operating_point(60.0, "rigid"))
    res = rd.table43_loci(par, gains=np.array([1.0]))
    assert res[1]["max_real_k1"] < res[2]["max_real_k1"] < 0 < res[3]["max_real_k1"]
    assert rd.table43_loci(par, gains=np.array([1.0]), gamma=4.0)[3]["max_real_k1"] < 0
    # Figure 4.33's case: gamma = 4 in the pitch channel only; the closed loop E.7 built here by hand
    th1, aero = rd.TABLE_4_3[3]
    a, b = rd.e7_matrices(math.sin(math.radians(th1) / 2), math.cos(math.radians(th1) / 2), aero, **par)
    k = np.zeros((2, 6))
    k[0, 2], k[0, 4], k[1, 3], k[1, 5] = 4 * 1.5023, 2 * 1.3484, 1.5023, 2 * 1.3484
    pitch_only = rd.table43_loci(par, gains=np.array([1.0]), gamma=4.0, gamma_yaw=1.0)[3]["max_real_k1"]
    assert pitch_only == pytest.approx(float(np.linalg.eigvals(a - b @ k).real.max()), abs=1e-12) and pitch_only < 0
    q4e = math.cos(math.radians(40.0))
    assert rd.smallest_stabilising_gamma(par, 2) == pytest.approx(rd.gamma_bound(q4e, par["m_delta"], 1.3484, 1.5023),
                                                                  rel=1e-5)
    assert 1.0 < rd.smallest_stabilising_gamma(par, 3) < 4.0
    # without aerodynamics the attitude part of E.7 is 4.6: its poles are the roots of 4.7
    a, b = rd.e7_matrices(math.sin(math.radians(40)), q4e, False, **par)
    kmat = np.zeros((2, 6))
    kmat[0, 2] = kmat[1, 3] = 1.5023
    kmat[0, 4] = kmat[1, 5] = 2 * 1.3484
    att = np.sort_complex(np.linalg.eigvals((a - b @ kmat)[2:, 2:]))
    ref = np.sort_complex(rd.char_poly_roots(q4e, par["m_delta"], 1.3484, 1.5023))
    np.testing.assert_allclose(att, ref, rtol=1e-8)


def test_the_critical_roll_error_without_aerodynamics_is_the_4_11_bound():
    """E.7 without its aerodynamic terms is 4.6, whose stability bound is 4.11: the bisection on E.7's
    eigenvalues must land on 2 acos(q4e_critical(B)), B = K Kd^2/Kp with K = M_delta."""
    t = rd.TABLE_4_1
    k = t["T"] * t["l"] / t["I"]
    par = {"u0": 1347.0, "g_x": -20.0, "z_w": 0.0131, "y_v": -0.0131, "m_alpha": 0.38, "m_beta": -0.38,
           "m_delta": k, "t_over_m": 60.7}
    bound = 2 * math.degrees(math.acos(rd.q4e_critical(rd.criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"]))))
    assert rd.critical_roll_error_deg(par, aero=False) == pytest.approx(bound, abs=1e-3)
    # the aerodynamic moment (M_alpha > 0: unstable) lowers the critical roll error
    assert rd.critical_roll_error_deg(par, aero=True) < bound


def test_figure_4_11_arc_is_stable_only_above_the_bound():
    """Around M in the q1-q4 plane, 4.7's largest real part is negative exactly where q4 is above the
    closed-form bound 4.11, and positive below it, the whole half with q4 < 0 included (where |q4| is
    large but the linearisation is unstable)."""
    from aresi_cosim.analysis.rolldrift import TABLE_4_1, arc_stability, criterion_B, q4e_critical
    t = TABLE_4_1
    bound = q4e_critical(criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"]))
    q1, q4, worst = arc_stability(721)
    away = np.abs(q4 - bound) > 2e-3  # the sign is decided off the bound itself
    assert np.all((worst[away] < 0) == (q4[away] > bound))
    assert np.all(worst[q4 < -bound] > 0.4)
