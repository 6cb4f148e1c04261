"""Each shipped scenario, run by the CLI, reproduces its issue's outcome as summary.json reports it."""

from __future__ import annotations

import json

from pathlib import Path

import pytest

from aresi_cosim.orchestrator.aresi import shipped
from aresi_cosim.orchestrator.cli import main

pytestmark = pytest.mark.slow  # full ascents of the shipped scenarios


def summary(tmp_path, name, stop=None):
    out = tmp_path / name
    args = ["run", name, "--backend", "inprocess", "--out", str(out), "--no-plots", "--quiet"]
    if stop is not None:
        args += ["--stop-time", str(stop)]
    assert main(args) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and s["error"] is None
    return s


def test_every_required_scenario_ships():
    for name in ("nominal", "rigid", "no-nmp-filters", "roll-drift", "roll-drift-modified-command",
                 "roll-drift-gain-adjust", "wind"):
        assert name in shipped() and shipped()[name].file.suffix == ".toml"


def test_nominal_envelope(tmp_path):
    s = summary(tmp_path, "nominal")
    keys = ("scenario", "backend", "step_size_s", "stop_time_s", "wall_time_s", "max_qbar_psf", "t_max_qbar_s",
            "max_q_alpha_psf_deg", "mach_final", "altitude_final_ft", "launch_azimuth_deg", "roll_maneuver_deg",
            "max_abs_gimbal_deg", "max_abs_alpha_deg", "max_abs_beta_deg", "loss_of_control",
            "t_loss_of_control_s", "events", "fmu_sha256")
    assert not set(keys) - set(s)
    # section 1.3 / chapter 2: max Q about 700-800 psf near 60 s, Mach 4.5 and 130,000 ft at 120 s
    assert 650 < s["max_qbar_psf"] < 800 and 55 < s["t_max_qbar_s"] < 70
    assert s["mach_final"] == pytest.approx(4.5, abs=0.1)
    assert s["altitude_final_ft"] == pytest.approx(130_000, rel=0.03)
    assert s["launch_azimuth_deg"] == pytest.approx(42.84, abs=0.05)
    # guidance commands a roll of 90 deg - azimuth; the vehicle, a little behind its command at the
    # end of the transition (20 s), has flown 46.0 deg of it
    assert s["roll_maneuver_command_deg"] == pytest.approx(90 - 42.84, abs=0.05)
    assert 45.0 < s["roll_maneuver_deg"] < s["roll_maneuver_command_deg"]
    assert s["max_abs_gimbal_deg"] < 10.0 and s["loss_of_control"] is False and s["t_loss_of_control_s"] is None


def test_without_filters_control_is_lost_early(tmp_path):
    s = summary(tmp_path, "no-nmp-filters", stop=10)
    assert s["loss_of_control"] is True and s["t_loss_of_control_s"] < 8.0


def test_roll_drift_loses_control_slightly_after_60_s(tmp_path):
    s = summary(tmp_path, "roll-drift", stop=75)
    assert s["loss_of_control"] is True and 60.0 < s["t_loss_of_control_s"] < 70.0
    # without roll control the transition's roll is commanded but never flown: the summary says so
    assert s["roll_maneuver_command_deg"] == pytest.approx(47.16, abs=0.05)
    assert abs(s["roll_maneuver_deg"]) < 10.0


@pytest.mark.parametrize("name", ["roll-drift-modified-command", "roll-drift-gain-adjust"])
def test_recovery_laws_keep_control_to_120_s(tmp_path, name):
    s = summary(tmp_path, name)
    assert s["stop_time_s"] == pytest.approx(120.0)
    assert s["loss_of_control"] is False and s["mach_final"] > 3.5


def test_a_degraded_rcs_defeats_the_baseline_but_not_the_roll_drift_controller(tmp_path):
    """Swapping parts by scenario: the pulsed RCS at 25 % authority cannot hold a 20,000 ft*lbf roll
    disturbance (20-40 s); the baseline then loses pitch/yaw control, the roll-drift controller flies on."""
    base = summary(tmp_path, "degraded-rcs", stop=70)
    assert base["loss_of_control"] is True and 40.0 < base["t_loss_of_control_s"] < 70.0
    assert [e["time_s"] for e in base["events"]] == [20.0, 40.0]
    alt = summary(tmp_path, "degraded-rcs-roll-drift-controller")
    assert alt["loss_of_control"] is False and alt["mach_final"] > 4.0
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert f"the baseline loses control\n  at {base['t_loss_of_control_s']:.1f} s" in readme  # as the README says


def test_angle_of_attack_feedback_in_the_design_wind(tmp_path):
    """3.16 with K3 = K_alpha = 0.5 in the design wind, with the plane-holding gravity turn (decision
    30). Measured: the feedback ends 28,560 ft from the windless nominal at 120 s against 35,240 ft, and
    the peak Q-alpha is 2,818 psf*deg against 2,589. That peak is the gust's, at 66 s, on top of what
    the shear left: without the gust the peak (54-60 s) falls, slightly, from 2,488 to 2,431 with the
    feedback.
    Both as Hoelkner's 3.11 says: K3 lowers the first alpha peak of a wind, but below the drift minimum
    it keeps more of the later alpha that a K3 = 0 vehicle sheds by drifting with the wind (step wind
    at the Table 3.1 point: 0.24 against 0.07 of alpha_w after 30 s). The velocity-plane gravity turn
    (plane_hold = 0) lets the wind turn the whole trajectory: 4,109 psf*deg and 70,740 ft."""
    import numpy as np

    from aresi_cosim.orchestrator.aresi import run, trajectory_distance

    base = summary(tmp_path, "wind")
    fb = summary(tmp_path, "wind-alpha-feedback")
    assert base["loss_of_control"] is False and fb["loss_of_control"] is False
    assert base["max_q_alpha_psf_deg"] == pytest.approx(2589, rel=0.02)
    assert fb["max_q_alpha_psf_deg"] == pytest.approx(2818, rel=0.02)

    def drift(r, ref):
        return float(trajectory_distance(r, ref)[-1])
    calm = run("nominal", backend="inprocess")
    d_base, d_fb = drift(run("wind", backend="inprocess"), calm), drift(run("wind-alpha-feedback", backend="inprocess"), calm)
    assert d_fb < 0.9 * d_base
    assert d_base == pytest.approx(35_240, rel=0.03)
    # docs/analysis.md states what this measures
    doc = " ".join((Path(__file__).resolve().parents[2] / "docs" / "analysis.md").read_text().split())
    assert (f"ends {round(d_fb, -1):,.0f} ft from the windless nominal at 120 s, against {round(d_base, -1):,.0f} ft "
            f"for the baseline. Max Q-alpha is {fb['max_q_alpha_psf_deg']:,.0f} against "
            f"{base['max_q_alpha_psf_deg']:,.0f} psf*deg") in doc
    vp = {"guidance": {"plane_hold": 0}}
    wind_vp = run("wind", overrides=vp, backend="inprocess")
    assert drift(wind_vp, run("nominal", overrides=vp, backend="inprocess")) > 1.5 * d_base

    def peak_q_alpha(r):
        a, b = np.degrees(r["vehicle.alpha"]), np.degrees(r["vehicle.beta"])
        return float(np.max(r["vehicle.qbar"] * np.sqrt(a * a + b * b)))
    no_gust = {"vehicle": {"gust_speed": 0.0}}
    shear_only = peak_q_alpha(run("wind", overrides=no_gust, stop_time=90.0, backend="inprocess"))
    shear_only_fb = peak_q_alpha(run("wind-alpha-feedback", overrides=no_gust, stop_time=90.0, backend="inprocess"))
    assert shear_only_fb < shear_only
    assert shear_only == pytest.approx(2488, rel=0.02)
