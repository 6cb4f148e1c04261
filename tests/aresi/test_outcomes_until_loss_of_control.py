"""A run that loses control: its outcomes are those of the flight up to the loss of control (the
tumble afterwards is no outcome), the summary says so, and --stop-on-loss-of-control ends the run
there with the same points as the full run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import run
from aresi_cosim.orchestrator.aresi.runs.outcomes import IN_FLIGHT_QBAR_PSF, loss_of_control
from aresi_cosim.orchestrator.aresi.runs.results import summary_of

pytestmark = pytest.mark.slow  # two ascents of degraded-rcs


@pytest.fixture(scope="module")
def full():
    return run("degraded-rcs", backend="inprocess")


def test_the_outcomes_end_at_the_loss_of_control(full):
    t_loc = loss_of_control(full)
    assert t_loc is not None and 40.0 < t_loc < 60.0 and full.time[-1] == pytest.approx(120.0)
    s = summary_of(full)
    assert s["t_loss_of_control_s"] == t_loc and s["outcomes_until_s"] == t_loc
    assert f"up to the loss of control at {t_loc:g} s" in s["outcomes_note"]
    doc = " ".join((Path(__file__).resolve().parents[2] / "docs" / "orchestration.md").read_text().split())
    assert f'`outcomes_note` reads "{s["outcomes_note"]}"' in doc  # as docs/orchestration.md quotes it
    upto = full.time <= t_loc + 1e-9
    flying = upto & (full["vehicle.qbar"] >= IN_FLIGHT_QBAR_PSF)
    assert s["max_abs_alpha_deg"] == pytest.approx(math.degrees(np.max(np.abs(full["vehicle.alpha"][flying]))))
    assert s["max_abs_alpha_deg"] < 30.0  # not the 180 deg of the tumble afterwards
    assert np.degrees(np.max(np.abs(full["vehicle.alpha"][full["vehicle.qbar"] >= IN_FLIGHT_QBAR_PSF]))) > 90.0
    assert s["mach_final"] == pytest.approx(float(full["vehicle.mach"][upto][-1]))
    assert s["max_qbar_psf"] == pytest.approx(float(np.max(full["vehicle.qbar"][upto])))


def test_stop_on_loss_of_control_ends_the_run_there_with_the_same_points(full):
    t_loc = loss_of_control(full)
    short = run("degraded-rcs", backend="inprocess", stop_on_loss_of_control=True)
    assert short.time[-1] == pytest.approx(t_loc)
    assert short.stopped[0] == pytest.approx(t_loc) and "loss of control" in short.stopped[1]
    n = len(short.time)
    for k, v in short.columns.items():
        np.testing.assert_array_equal(v, full[k][:n], err_msg=k)
    s = summary_of(short)
    assert s["complete"] is True and "the run was ended at t =" in s["stopped"]
    assert "outcomes_note" not in s  # it did not go on


def test_the_option_is_refused_for_an_ssp_system(fmu_dir, tmp_path, capsys):
    from aresi_cosim.orchestrator.cli import main
    rc = main(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--stop-on-loss-of-control", "--out", str(tmp_path / "o")])
    assert rc == 2 and "applies to the Ares-I scenarios" in capsys.readouterr().err


def test_the_roll_maneuver_flown_is_read_from_the_vehicles_attitude():
    """The same decomposition applied to the commanded quaternion gives guidance's own roll_maneuver
    (90 deg - azimuth) to 1e-9 deg; applied to the vehicle's attitude it gives the roll flown, which on
    the nominal ascent is within 1.5 deg of the command at the end of the transition."""
    from aresi_cosim.orchestrator.aresi.runs.outcomes import roll_maneuver_deg
    r = run("nominal", backend="inprocess", stop_time=25.0)
    assert roll_maneuver_deg(r, "guidance") == pytest.approx(math.degrees(r["guidance.roll_maneuver"][-1]), abs=1e-9)
    flown = roll_maneuver_deg(r)
    assert 0 < roll_maneuver_deg(r, "guidance") - flown < 1.5
    assert math.isnan(roll_maneuver_deg(run("nominal", backend="inprocess", stop_time=10.0)))
