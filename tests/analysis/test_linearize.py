"""Appendix C linearisation at 60 s of the rigid reference ascent: the analytic model (C.18-C.29)
against central differences of the vehicle component itself, the pitch transfer function both give
against 3.35, Table 3.1 extracted through the reduced model C.30, and the flexible extension C.31-C.35."""

from __future__ import annotations

import control as ct
import pytest

from aresi_cosim.analysis import linearize as L
from aresi_cosim.analysis import pitch_plane as pp
from aresi_cosim.orchestrator.aresi.studies.linear import operating_point


@pytest.fixture(scope="module")
def op():
    return operating_point(60.0)


@pytest.fixture(scope="module")
def cmp(op):
    return L.compare(op)


def test_analytic_and_numerical_linearisations_agree(cmp, op):
    """Relative Frobenius norm of the difference below 1e-3 for A and B. The largest entry difference
    is du/dt by u, the drag's change with speed that Appendix C leaves out (C.4 has no du term)."""
    assert cmp["A_relative_frobenius"] < 1e-3 and cmp["B_relative_frobenius"] < 1e-3
    assert cmp["A_worst_entry"] == ("u", "u")
    a_num = cmp["A_numerical"]
    info = op.info
    rho = 2 * info["qbar"] / info["vm"] ** 2
    drag_slope = -rho * info["vm"] * info["coef"].C_A * op.model.s_ref / info["mass"]  # d(-C_A Q S / m)/du at fixed C_A
    assert a_num[0, 0] == pytest.approx(drag_slope, rel=0.35)  # the rest is C_A's Mach dependence and the base force
    an, nu = cmp["A_analytic_mapped"], cmp["A_numerical"]
    for i, j in ((4, 2), (5, 1), (2, 2), (1, 1), (2, 7)):  # M_alpha/V, yaw, Z_w, Y_v, gravity
        assert an[i, j] == pytest.approx(nu[i, j], rel=1e-2, abs=1e-9), (L.STATE_NAMES[i], j)
    # The gyroscopic dq/dt by p is about the yaw rate, -1.2e-6 rad/s here with the launch plane held
    # (decision 30); terms Appendix C leaves out add 1.3e-7 1/s to it, so it is compared absolutely.
    assert an[4, 3] == pytest.approx(nu[4, 3], abs=2e-7)
    assert abs(an[4, 3]) > 5e-7


def test_both_linearisations_give_the_rigid_pitch_poles_of_3_35(cmp, op):
    ga = L.pitch_tf(cmp["A_analytic"], cmp["B_analytic"], cmp["C"])
    an_full, _ = L.numerical_full(op)
    gn = L.pitch_tf(an_full, cmp["B_numerical"], cmp["C"])
    for g in (ga, gn):
        p = ct.poles(g)
        for ref in (-0.6330, 0.6005):  # the short-period pair of 3.35; the slow pole and zero come with
            assert min(abs(p - ref)) < 0.01 * abs(ref)  # the trajectory terms 3.11 leaves out


def test_table_31_through_the_reduced_model_c30(op):
    t = L.table31(op)
    ref = {"Iy_slugft2": 2.186e8, "m_slug": 38_901.0, "Tc_lbf": 2.361e6, "V_ftps": 1347.0, "N_alpha_lbf_per_rad": 686_819.0,
           "M_alpha_per_s2": 0.3807, "M_delta_per_s2": 0.5726, "x_cg_ft": 53.19, "x_cp_ft": 121.2}
    for k, v in ref.items():
        assert t[k] == pytest.approx(v, rel=0.01), k
    # and 3.8 holds inside our own numbers: M_delta = x_cg Tc / Iy
    assert t["M_delta_per_s2"] == pytest.approx(t["x_cg_ft"] * t["Tc_lbf"] / t["Iy_slugft2"], rel=1e-6)


def test_the_flexible_extension_adds_the_bending_transfer_function(cmp, op):
    """C.31-C.35: the measured pitch error of the 22-state model minus the rigid one is the sum over
    the six modes of Psi(y, i) Phi(z, i) T / (s^2 + 2 zeta w_i s + w_i^2), from the flex data file; the
    three pitch modes alone (3.39, analysis/pitch_plane) leave out the small cross terms of 2.60-2.61."""
    from aresi_cosim.components.flex.modes import load_modes
    d = load_modes()
    ah, bh, ch = L.flexible(cmp["A_analytic"], cmp["B_analytic"], cmp["C"], op)
    g22 = ct.ss(ah, bh[:, [1]], ch[[1], :], 0.0)
    g10 = ct.ss(cmp["A_analytic"], cmp["B_analytic"][:, [1]], cmp["C"][[1], :], 0.0)
    pitch_only = pp.flex_tf(op.info["thrust"], "pitch")
    for w in (1.0, 5.0, 10.0, 20.0, 40.0):
        s = 1j * w
        expected = sum(d.psi[1, i] * d.phi[2, i] * op.info["thrust"] / (s**2 + 2 * d.zeta * wi * s + wi**2)
                       for i, wi in enumerate(d.frequency))
        diff = complex(g22(s)) - complex(g10(s))
        assert diff == pytest.approx(expected, rel=1e-9)
        assert diff == pytest.approx(complex(pitch_only(s)), rel=0.01)  # the cross terms are small
