"""Nonlinear closed loop of the full ascent with the bending modes (section 3.5): with the NMP
filters the modes stay bounded and the trajectory matches the rigid run; without them the bending
modes diverge and the run reports a loss of control with its time, without crashing."""

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    return {name: run_inprocess(name) for name in ("nominal", "rigid", "no-nmp-filters")}


def test_filtered_flexible_run_matches_the_rigid_run(runs):
    """Within 300 ft in position and 10 ft/s in velocity over the 120 s (measured: 139 ft, 4.0 ft/s),
    and no loss of control."""
    a, b = runs["nominal"], runs["rigid"]
    dr = np.sqrt(sum((a[f"vehicle.r_eci_{x}"] - b[f"vehicle.r_eci_{x}"]) ** 2 for x in "xyz"))
    dv = np.sqrt(sum((a[f"vehicle.v_eci_{x}"] - b[f"vehicle.v_eci_{x}"]) ** 2 for x in "xyz"))
    assert dr.max() < 300.0
    assert dv.max() < 10.0
    assert nominal_outcomes(a)["t_loss_of_control_s"] is None


def test_filtered_bending_stays_bounded(runs):
    """Bending rotation at the IU below 0.1 deg throughout, and the modes decay: the last 20 s peak of
    each modal displacement is below the whole-run peak."""
    a = runs["nominal"]
    assert nominal_outcomes(a)["max_bending_rotation_deg"] < 0.1
    n = int(round(20.0 / a.step))
    for i in range(1, 7):
        eta = np.abs(a[f"flex.eta_{i}"])
        assert eta[-n:].max() < eta.max()
        assert np.all(np.isfinite(eta))


def test_without_filters_the_bending_modes_diverge_and_control_is_lost(runs):
    """The bending rotation grows past the loss-of-control threshold early in flight; the run ends
    normally with the event's time reported."""
    r = runs["no-nmp-filters"]
    o = nominal_outcomes(r)
    assert o["t_loss_of_control_s"] is not None and o["t_loss_of_control_s"] < 30.0
    bend = np.abs(r["flex.theta_b_y"])
    k = np.searchsorted(r.time, o["t_loss_of_control_s"])
    assert bend[k] > 20 * bend[: max(k // 4, 2)].max()  # grew, not a step
    assert r.time[-1] == pytest.approx(60.0)  # the scenario ends before the vehicle comes down (89 s)
