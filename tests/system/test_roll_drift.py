"""Roll drift (chapter 4): the RCS delivers nothing and the vehicle rolls slowly. The baseline
pitch/yaw loop keeps control early and loses it slightly after 60 s, within 5 s of where the
linear criterion 4.11 says it should; the recomputed commanded quaternion (4.22-4.28) keeps it through the ascent."""

import math

import numpy as np
import pytest

from orchestrator.aresi import nominal_outcomes, run

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    return {n: run(n, backend="inprocess") for n in ("nominal", "roll-drift", "roll-drift-modified-command")}


def linear_onset(r, kp=1.3484, kd=1.5023):
    """First time after 30 s that q4e falls below the 4.11 bound with B(t) = K Kd^2 / Kp and
    K = T x_cg / Iyy taken from the model along the run."""
    k = r["vehicle.thrust"] * r["vehicle.x_cg"] / r["vehicle.Iyy"]
    b = k * kd**2 / kp
    crit = (-b + np.sqrt(b * b + 4.0)) / 2.0
    bad = (np.abs(r["controller.q4e"]) < crit) & (r.time > 30.0)
    return float(r.time[np.flatnonzero(bad)[0]])


def test_onset_agrees_with_the_linear_criterion_411(runs):
    """Issue 4: q4e(t) first falls below the 4.11 bound (B from the model along the run) slightly before
    60 s, and the nonlinear baseline diverges (pointing error past 5 deg) within 5 s of it, then loses
    control slightly after 60 s as in Figures 4.1-4.3. Measured: 56.6 s and 59.2 s; control lost at
    60.8 s."""
    r = runs["roll-drift"]
    t_lin = linear_onset(r)
    q2e, q3e = r["controller.q2e"], r["controller.q3e"]
    pointing = np.degrees(np.arccos(np.clip(1 - 2 * (q2e**2 + q3e**2), -1, 1)))
    t_div = float(r.time[np.flatnonzero((pointing > 5.0) & (r.time > 30.0))[0]])
    print(f"linear onset {t_lin:.2f} s, nonlinear divergence {t_div:.2f} s")
    assert 50.0 < t_lin < 62.0
    assert abs(t_div - t_lin) < 5.0
    t_loc = nominal_outcomes(r)["t_loss_of_control_s"]
    assert t_loc is not None and 60.0 < t_loc < 66.0
    assert np.all(r["rcs.T_rcs"] == -300.0)  # the RCS delivers nothing; the disturbance passes


def test_modified_command_keeps_control_and_the_trajectory(runs):
    r, nom = runs["roll-drift-modified-command"], runs["nominal"]
    assert nominal_outcomes(r)["t_loss_of_control_s"] is None
    d = np.sqrt(sum((r[f"vehicle.r_eci_{a}"] - nom[f"vehicle.r_eci_{a}"]) ** 2 for a in "xyz"))
    print(f"modified command: largest distance from the nominal trajectory {d.max():.0f} ft")
    assert d.max() < 5000.0
    # and it does fly rolled: the roll error of the original command exceeds 102 deg
    assert math.degrees(r["vehicle.p"][-1]) < -1.0


def gamma_required(r, kp=1.3484, kd=1.5023):
    """The bound 4.34 along a run: gamma > sqrt((1 - q4e^2) Kp / (q4e K)) / Kd, K = T x_cg / Iyy."""
    k = r["vehicle.thrust"] * r["vehicle.x_cg"] / r["vehicle.Iyy"]
    q4 = np.clip(np.abs(r["controller.q4e"]), 1e-6, 1.0)
    return np.sqrt((1 - q4**2) * kp / (q4 * np.maximum(k, 1e-9))) / kd


@pytest.mark.parametrize("gamma,holds", [(4.0, True), (1.5, False)])
def test_gain_adjustment_against_the_bound_434(gamma, holds):
    """Rigid vehicle (4.5.1), roll drift, laws 4.30-4.31. With gamma = 4 the ascent is stable (and
    dispersed, Figure 4.37) and gamma stays above the 4.34 bound; with gamma = 1.5 the bound rises above
    gamma (at 70 s, q4e = 0.35) and control is lost (93 s). The bound is singular at q4e = 0 (a roll error
    of 180 deg, where sgn(q4e) switches): the gamma = 4 run passes through it near 110 s for a few
    seconds and holds, so the bound is checked where the roll error is below 160 deg (q4e > 0.17)."""
    r = run("roll-drift-gain-adjust", backend="inprocess", overrides={"controller": {"gamma": gamma}})
    t_loc = nominal_outcomes(r)["t_loss_of_control_s"]
    req = gamma_required(r)
    burning = (r["vehicle.thrust"] > 1e5) & (np.abs(r["controller.q4e"]) > math.cos(math.radians(80.0)))
    if holds:
        assert t_loc is None
        assert np.all(req[burning] < gamma)
    else:
        assert t_loc is not None
        before = (r.time < t_loc) & burning
        assert np.any(req[before] > gamma)


def _distance(a, b):
    return np.sqrt(sum((a[f"vehicle.r_eci_{x}"] - b[f"vehicle.r_eci_{x}"]) ** 2 for x in "xyz"))


def test_where_the_modified_command_trajectory_differs_from_the_nominal_one(tmp_path):
    """Issue 4 asks for "within a few hundred feet of the nominal run with RCS"; it is 1,817 ft. This
    test pins down why, by changing one thing at a time (the numbers are in the issue 4 note):
    - the reference mass data put the cg 0.02 ft and 0.01 ft off the axis. The yaw law 2.47c has no
      integral, so it holds the trim of that offset with an attitude error fixed in the body; a vehicle
      that holds its roll keeps it in one direction, a rolling one averages it out, and the gravity
      turn grows the 0.02 deg trim difference into about 0.5 deg of flight path by 120 s;
    - with the offset at zero, the recomputed command with the RCS failed flies within 50 ft of the same
      law with the RCS working: the roll drift itself is made harmless, "identical" in Figure 4.32's
      sense. What remains against the baseline nominal (about 900 ft) is the nominal's own 47 deg roll
      maneuver during the pitch-over, which a vehicle without roll control never flies."""
    import re

    from components.vehicle.reference_data import DATA_PATH, ReferenceData
    text = DATA_PATH.read_text()
    text = re.sub(r"cg_y_ft = \[.*\]", "cg_y_ft = [0.0, 0.0, 0.0]", text)
    text = re.sub(r"cg_z_ft = \[.*\]", "cg_z_ft = [0.0, 0.0, 0.0]", text)
    (tmp_path / "centred.toml").write_text(text)
    centred = ReferenceData(tmp_path / "centred.toml")
    mc = run("roll-drift-modified-command", data=centred)
    same_law = run("nominal", overrides={"controller": {"mode": 1}}, data=centred)
    nom = run("nominal", data=centred)
    assert _distance(mc, same_law).max() < 50.0
    assert 500.0 < _distance(mc, nom).max() < 1500.0
    # the offset alone moves the nominal path by more than a kilometre (reference data against centred)
    assert _distance(run("nominal"), nom).max() > 1000.0
