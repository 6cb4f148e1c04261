"""Roll drift (chapter 4, Figures 4.1-4.3): with the RCS delivering nothing and a small roll
disturbance, the baseline pitch/yaw loop keeps control early in the ascent and loses it slightly
after 60 s."""

import numpy as np
import pytest

from orchestrator.aresi import nominal_outcomes, run

pytestmark = pytest.mark.slow


def test_baseline_loses_pitch_yaw_control_slightly_after_60_s():
    r = run("roll-drift", backend="inprocess")
    t_loc = nominal_outcomes(r)["t_loss_of_control_s"]
    assert t_loc is not None and 60.0 < t_loc < 70.0
    # the roll error grew past the 102 deg of the linear criterion at 60 s (q4e < 0.6294) by then
    k = np.searchsorted(r.time, 60.0)
    assert abs(r["controller.q4e"][k]) < 0.6294
    assert np.all(np.abs(r["rcs.T_rcs"] + 1000.0) < 1e-9)
