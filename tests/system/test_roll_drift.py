"""Roll drift (chapter 4): the RCS delivers nothing and the vehicle rolls slowly. The baseline
pitch/yaw loop keeps control early and loses it slightly after 60 s, within 5 s of where the
linear criterion 4.11 says it should; the recomputed commanded quaternion (4.22-4.28) keeps it through the ascent."""

import math

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import nominal_outcomes, run, trajectory_distance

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
    """Issue 4: q4e(t) first falls below the 4.11 bound (B from the model along the run) near
    60 s, and the nonlinear baseline diverges (pointing error past 5 deg) within 5 s of it, then loses
    control slightly after 60 s as in Figures 4.1-4.3. Measured: 60.95 s and 61.24 s; control lost at
    64.0 s."""
    r = runs["roll-drift"]
    t_lin = linear_onset(r)
    q2e, q3e = r["controller.q2e"], r["controller.q3e"]
    pointing = np.degrees(np.arccos(np.clip(1 - 2 * (q2e**2 + q3e**2), -1, 1)))
    t_div = float(r.time[np.flatnonzero((pointing > 5.0) & (r.time > 30.0))[0]])
    print(f"linear onset {t_lin:.2f} s, nonlinear divergence {t_div:.2f} s")
    assert 50.0 < t_lin < 65.0
    assert abs(t_div - t_lin) < 5.0
    t_loc = nominal_outcomes(r)["t_loss_of_control_s"]
    assert t_loc is not None and 60.0 < t_loc < 66.0
    assert np.all(r["rcs.T_rcs"] == -600.0)  # the RCS delivers nothing; the disturbance passes


def test_modified_command_keeps_control_and_the_trajectory(runs):
    """Figure 4.32: the recomputed command with the RCS failed against the nominal run with the RCS.
    Measured: 865 ft at most (at 120 s), 74 ft at 60 s, 0.42 % of the 207,600 ft flown from the pad;
    docs/decisions.md 29 says where the rest comes from."""
    r, nom = runs["roll-drift-modified-command"], runs["nominal"]
    assert nominal_outcomes(r)["t_loss_of_control_s"] is None
    d = trajectory_distance(r, nom)
    print(f"modified command: largest distance from the nominal trajectory {d.max():.0f} ft")
    assert d.max() < 1000.0
    assert d[np.searchsorted(r.time, 60.0 - 1e-9)] < 100.0
    # and it does fly rolled: the roll error of the original command exceeds 102 deg
    assert math.degrees(r["vehicle.p"][-1]) < -1.0


def gamma_required(r, kp=1.3484, kd=1.5023):
    """The bound 4.34 along a run: gamma > sqrt((1 - q4e^2) Kp / (q4e K)) / Kd, K = T x_cg / Iyy."""
    k = r["vehicle.thrust"] * r["vehicle.x_cg"] / r["vehicle.Iyy"]
    q4 = np.clip(np.abs(r["controller.q4e"]), 1e-6, 1.0)
    return np.sqrt((1 - q4**2) * kp / (q4 * np.maximum(k, 1e-9))) / kd


@pytest.mark.parametrize("gamma,holds", [(4.0, True), (1.2, False)])
def test_gain_adjustment_against_the_bound_434(gamma, holds):
    """Rigid vehicle (4.5.1), roll drift, laws 4.30-4.31. With gamma = 4 the ascent is stable (and
    dispersed, Figure 4.37) and gamma stays above the 4.34 bound; with gamma = 1.2 the bound rises above
    gamma (from 73.1 s) and control is lost (90.9 s). The bound is sufficient, not necessary: with
    gamma = 1.5 it rises above gamma from 80.5 s and control holds. The bound is singular at q4e = 0 (a roll
    error of 180 deg, where sgn(q4e) switches): the gamma = 4 run passes through it near 93 s for a few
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


def _cross_range(a, b, azimuth):
    """Horizontal distance of a from b across the launch azimuth, in the pad's axes (ft)."""
    de = a["vehicle.pos_pad_east"] - b["vehicle.pos_pad_east"]
    dn = a["vehicle.pos_pad_north"] - b["vehicle.pos_pad_north"]
    return de * math.cos(azimuth) - dn * math.sin(azimuth)


def test_where_the_modified_command_trajectory_differs_from_the_nominal_one(tmp_path, runs):
    """Issue 4 asks for "within a few hundred feet of the nominal run with RCS". Changing one thing at a
    time pins down what the 865 ft are made of (docs/decisions.md 29-30, the numbers in the issue 4 note):
    - a gravity turn that follows the velocity's own plane (plane_hold = 0, the guidance before
      decision 30) is neutral in heading: the nominal's roll maneuver, flown at a few hundred ft/s,
      gives its velocity a heading apart from the rolling vehicle's, which it keeps: 1,299 ft, 968 ft
      of it across the track (151 ft with the plane held). Holding the launch-azimuth plane removes that part;
    - what the roll drift itself does: the same law with the RCS working flies within 120 ft;
    - with the cg on the axis the recomputed command with the RCS failed flies within 4 ft of the same
      law with the RCS working, and 428 ft from the baseline nominal. Without the pitch integral that
      428 ft falls to 34 ft: the baseline integrates the pitch error in body axes, and the nominal's roll
      lags its command by up to 6 deg in the roll maneuver;
    - the reference mass data put the cg 0.02 ft and 0.01 ft off the axis, which alone moves the nominal
      path by 951 ft (its trim is held with an attitude error fixed in the body, and the two vehicles
      roll differently while they are slow)."""
    import re

    from aresi_cosim.components.vehicle.reference_data import DATA_PATH, ReferenceData
    mc, nom = runs["roll-drift-modified-command"], runs["nominal"]
    az = float(nom["guidance.launch_azimuth"][-1])
    velocity_plane = {"guidance": {"plane_hold": 0}}
    mc0, nom0 = run("roll-drift-modified-command", overrides=velocity_plane, backend="inprocess"), run("nominal", overrides=velocity_plane, backend="inprocess")
    assert trajectory_distance(mc0, nom0).max() > 1200.0
    assert abs(_cross_range(mc0, nom0, az)[-1]) > 900.0
    assert abs(_cross_range(mc, nom, az)[-1]) < 300.0
    assert trajectory_distance(mc, run("nominal", overrides={"controller": {"mode": 1}}, backend="inprocess")).max() < 300.0

    text = DATA_PATH.read_text()
    text = re.sub(r"(cg_[yz]_ft) = \[(.*)\]", lambda m: f"{m[1]} = [{', '.join(['0.0'] * len(m[2].split(',')))}]", text)
    (tmp_path / "centred.toml").write_text(text)
    centred = ReferenceData(tmp_path / "centred.toml")
    mc_c = run("roll-drift-modified-command", data=centred, backend="inprocess")
    nom_c = run("nominal", data=centred, backend="inprocess")
    assert trajectory_distance(mc_c, run("nominal", overrides={"controller": {"mode": 1}}, data=centred, backend="inprocess")).max() < 50.0
    assert 300.0 < trajectory_distance(mc_c, nom_c).max() < 600.0
    no_integral = {"controller": {"Kiy": 0.0}}
    assert trajectory_distance(run("roll-drift-modified-command", overrides=no_integral, data=centred, backend="inprocess"),
                     run("nominal", overrides=no_integral, data=centred, backend="inprocess")).max() < 100.0
    assert trajectory_distance(nom, nom_c).max() > 600.0
