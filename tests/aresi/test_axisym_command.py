"""`aresi analyze axisym` writes its outcomes and the figures of Tables 4.4 and 5.3; the onset verdicts
of the roll-drift profiles follow their rule."""

from __future__ import annotations

import json

import pytest

from aresi_cosim.orchestrator.aresi.studies import axisym
from aresi_cosim.orchestrator.aresi.studies.rolldrift_onset import verdict
from aresi_cosim.orchestrator.cli import main


@pytest.mark.slow  # 41 figures drawn
def test_analyze_axisym_writes_the_outcomes_and_41_figures(tmp_path, monkeypatch):
    # shorter runs than the command's (300 s and 1500 s): this checks the command's path; the outcomes
    # themselves are checked at full length by aresi validate (tests/aresi/test_validate_command.py)
    short44, short53, short_spins = axisym.table44_runs, axisym.table53_runs, axisym.spin_rate_runs
    monkeypatch.setattr(axisym, "table44_runs", lambda: short44(t_end=40.0))
    monkeypatch.setattr(axisym, "table53_runs", lambda: short53(t_end=250.0))
    monkeypatch.setattr(axisym, "spin_rate_runs", lambda: short_spins(t_end=100.0))
    assert main(["analyze", "axisym", "--out", str(tmp_path)]) == 0
    out = json.loads((tmp_path / "axisym.json").read_text())
    assert set(out) == {"axisym_table44", "axisym_table53", "modified_law_spin_rates_5_4"}
    assert len(out["modified_law_spin_rates_5_4"]["value"]) == len(axisym.SPIN_RATES_5_4)
    assert out["axisym_table44"]["value"]["case3"]["q2_growth"] > 5  # the oscillation grows within 40 s
    pngs = sorted(p.name for p in tmp_path.glob("fig_*.png"))
    assert len(pngs) == 41 and "fig_4_25.png" in pngs and "fig_5_24.png" in pngs
    manifest = {e["id"]: e for e in json.loads((tmp_path / "figures.json").read_text())}
    assert manifest["5.8"]["made"] and not manifest["2.12"]["made"]


@pytest.mark.parametrize("t_lin, t_nl, expected", [
    (60.0, 60.5, "holds"), (60.0, 64.9, "holds"), (60.0, 65.5, "fails"), (60.0, 59.0, "fails"),
    (None, None, "holds"), (None, 70.0, "fails"), (97.0, None, "open"), (80.0, None, "fails")])
def test_the_onset_verdict(t_lin, t_nl, expected):
    row = {"t_linear_s": t_lin, "t_nonlinear_s": t_nl, "stop_time_s": 100.0}
    assert verdict(row, 5.0) == expected


def test_a_run_started_on_m2_stays_on_it():
    """Figures 5.3-5.9 are drawn from a run started on M2 as 5.12-5.13 give it: over its 200 s at the
    figures' 2 ms step the quaternion's q1 and q4 stay at c1 and +0.6268 (within 0.002), |(q2, q3)|
    within 1 % of R, and (q, r) keeps 5.12's ratio |tau| and angle pi - theta to (q2, q3) (within 0.1 %
    and 0.2 deg). At the tables' 20 ms the controller's hold moves it further (|tau| within 0.5 %, not
    0.1 %). Started with q4 = -0.6268, 5.13b's sign as printed, it leaves M2: 5.13b's sign is the
    misprint."""
    import numpy as np

    m = axisym.m2()
    q0, rates = axisym.m2_start()
    assert np.hypot(*rates) == pytest.approx(abs(m["tau"]) * m["R"], rel=1e-12)
    assert axisym.M2_RUN_S == 200.0 and axisym.M2_STEP_S == 0.002  # the figures' run
    assert m["c4"] < 0 < q0[3] == -m["c4"]
    spread = {}
    for h in (axisym.M2_STEP_S, 0.02):
        run = axisym.run_case(q0, axisym.SPIN_5_3, 0, axisym.M2_RUN_S, h=h, rates=rates)
        assert run["time"][-1] == pytest.approx(200.0)
        z = run["q2"] + 1j * run["q3"]
        w = run["q"] + 1j * run["r"]
        expected = np.angle(-np.exp(-1j * np.radians(m["theta_deg"])))  # tau < 0: (q, r) = -|tau| e^(-i theta) (q2, q3)
        spread[h] = {"q1": np.abs(run["q1"] - m["c1"]).max(), "q4": np.abs(run["q4"] + m["c4"]).max(),
                     "R": np.abs(np.abs(z) / m["R"] - 1).max(), "tau": np.abs(np.abs(w / z) / abs(m["tau"]) - 1).max(),
                     "angle_deg": np.degrees(np.abs(np.angle(w / z / np.exp(1j * expected)))).max()}
    fine, coarse = spread[axisym.M2_STEP_S], spread[0.02]
    assert fine["q1"] < 0.002 and fine["q4"] < 0.002 and fine["R"] < 0.01 and fine["tau"] < 1e-3
    assert fine["angle_deg"] < 0.2
    assert 1e-3 < coarse["tau"] < 5e-3 and coarse["R"] < 0.05  # the step's hold, three times the fine run's
    assert coarse["tau"] > 3 * fine["tau"]
    misprint = axisym.run_case((*q0[:3], m["c4"]), axisym.SPIN_5_3, 0, 50.0, h=axisym.M2_STEP_S, rates=rates)
    assert np.abs(misprint["q4"] - m["c4"]).max() > 0.5
