"""The nominal closed-loop ascent (rigid vehicle, ideal sensors and RCS, no wind) against the
dissertation's chapter 2 outcomes and its t = 60 s data (Tables 3.1, 4.1)."""

import math

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run():
    res = run_inprocess("nominal")
    return res, nominal_outcomes(res)


def test_envelope_section_13(run):
    """Max Q near 800 psf (700-850); Mach 4.5 +- 0.4 and 130,000 +- 12,000 ft at 120 s (section 1.3)."""
    _, o = run
    assert 700.0 <= o["max_qbar_psf"] <= 850.0
    assert o["mach_120s"] == pytest.approx(4.5, abs=0.4)
    assert o["altitude_120s_ft"] == pytest.approx(130_000.0, abs=12_000.0)


def test_launch_azimuth_and_roll_maneuver_section_24(run):
    """Launch azimuth about 42 deg and the 48 deg roll maneuver (section 2.4), each +- 3 deg, measured
    from the trajectory itself: the horizontal direction of travel in the pad frame, and the roll of
    the body about the liftoff vertical after the transition."""
    res, o = run
    assert o["launch_azimuth_deg"] == pytest.approx(42.0, abs=3.0)
    assert o["roll_maneuver_deg"] == pytest.approx(48.0, abs=3.0)
    i = np.searchsorted(res.time, 100.0)
    east, north = res["vehicle.pos_pad_east"][i], res["vehicle.pos_pad_north"][i]
    assert math.degrees(math.atan2(east, north)) == pytest.approx(42.0, abs=3.0)
    from aresi_cosim.components.common.quaternion import dcm_from_quat
    q = lambda k: np.array([res[f"vehicle.q{j}"][k] for j in (1, 2, 3, 4)])  # noqa: E731
    k_end = np.searchsorted(res.time, 40.0)  # in the gravity turn, the roll settled
    rel = dcm_from_quat(q(k_end)) @ dcm_from_quat(q(0)).T
    # body y after the roll/pitch, seen in the liftoff body frame: the roll is its angle about x from y0
    y_new = rel[1]
    assert math.degrees(math.atan2(y_new[2], y_new[1])) == pytest.approx(48.0, abs=3.0)


def test_vertical_rise_then_pitch_over(run):
    """For the first 6 s the body holds the liftoff attitude; afterwards it tilts downrange."""
    res, _ = run
    t = res.time
    up, east, north = res["vehicle.pos_pad_up"], res["vehicle.pos_pad_east"], res["vehicle.pos_pad_north"]
    k6 = np.searchsorted(t, 6.0)
    assert np.hypot(east[k6], north[k6]) < 0.02 * up[k6]
    assert res["guidance.phase"][k6 - 5] == 0 and res["guidance.phase"][k6 + 5] == 1
    k120 = np.searchsorted(t, 120.0)
    assert np.hypot(east[k120], north[k120]) > up[k120] * 0.5


def test_gravity_turn_flies_at_small_alpha_beta_and_gimbal_inside_limits(run):
    """|alpha|, |beta| < 1 deg once in the gravity turn (from 30 s); gimbal within +-10 deg."""
    _, o = run
    assert o["max_abs_alpha_gt_deg"] < 1.0
    assert o["max_abs_beta_gt_deg"] < 1.0
    assert o["max_abs_gimbal_deg"] < 10.0


def test_quaternion_norm(run):
    _, o = run
    assert o["max_quat_norm_error"] < 1e-9


@pytest.mark.parametrize("key,target,rel", [
    ("mass_60s_slug", 38_901.0, 0.01),
    ("thrust_60s_lbf", 2.361e6, 0.02),
    ("v_rel_60s_ftps", 1347.0, 0.03),
    ("x_cg_60s_ft", 53.19, 0.01),
    ("x_cp_60s_ft", 121.2, 0.02),
])
def test_table31_values_along_the_trajectory(run, key, target, rel):
    """Table 3.1 at t = 60 s along our nominal trajectory."""
    _, o = run
    assert o[key] == pytest.approx(target, rel=rel)


def test_table31_derived_parameters(run):
    """Iyy 2.186e8, Ixx 9.2356e5, CN_alpha 0.1465 /deg, M_alpha 0.3807 and M_delta 0.5726 s^-2 at 60 s
    (3.7-3.8: M_alpha = x_cp Q S CN_alpha / Iy, M_delta = x_cg T / Iy)."""
    res, _ = run
    at = lambda k: res.at(f"vehicle.{k}", 60.0)  # noqa: E731
    assert at("Iyy") == pytest.approx(2.186e8, rel=0.01)
    assert at("Ixx") == pytest.approx(9.2356e5, rel=0.01)
    assert math.radians(at("C_N_alpha")) == pytest.approx(0.1465, rel=0.02)
    m_alpha = at("x_cp") * at("qbar") * 116.2 * at("C_N_alpha") / at("Iyy")
    m_delta = at("x_cg") * at("thrust") / at("Iyy")
    assert m_alpha == pytest.approx(0.3807, rel=0.05)
    assert m_delta == pytest.approx(0.5726, rel=0.03)


def test_initial_state_table_21(run):
    """t = 0: V = omega_e x r = (1340.65, -6.41, 0) ft/s; body rates = Earth rate in body axes
    (p, q, r) = (3.4916e-5, 6.4018e-5, 0) rad/s (Table 2.1); quaternion of 2.2.7."""
    res, _ = run
    v0 = [res[f"vehicle.v_eci_{a}"][0] for a in "xyz"]
    np.testing.assert_allclose(v0, [1340.65, -6.41, 0.0], atol=0.01)
    w0 = [res[f"vehicle.{a}"][0] for a in "pqr"]
    np.testing.assert_allclose(w0, [3.4916e-5, 6.4018e-5, 0.0], atol=2e-8)  # r: 1.3e-8, printed as 0
    q0 = [res[f"vehicle.q{k}"][0] for k in (1, 2, 3, 4)]
    np.testing.assert_allclose(q0, [0.3594, -0.6089, -0.3625, 0.6072], atol=1e-4)
    assert res["vehicle.altitude"][0] == pytest.approx(322.07, abs=0.1)
