"""`aresi analyze axisym` writes its outcomes and the figures of Tables 4.4 and 5.3; the onset verdicts
of the roll-drift profiles follow their rule."""

from __future__ import annotations

import json

import pytest

from aresi_cosim.orchestrator.aresi import axisym
from aresi_cosim.orchestrator.aresi.rolldrift_onset import verdict
from aresi_cosim.orchestrator.cli import main


@pytest.mark.slow  # 41 figures drawn
def test_analyze_axisym_writes_the_outcomes_and_41_figures(tmp_path, monkeypatch):
    # shorter runs than the command's (300 s and 1500 s): this checks the command's path; the outcomes
    # themselves are checked at full length by aresi validate (tests/aresi/test_validate_command.py)
    short44, short53 = axisym.table44_runs, axisym.table53_runs
    monkeypatch.setattr(axisym, "table44_runs", lambda: short44(t_end=40.0))
    monkeypatch.setattr(axisym, "table53_runs", lambda: short53(t_end=250.0))
    assert main(["analyze", "axisym", "--out", str(tmp_path)]) == 0
    out = json.loads((tmp_path / "axisym.json").read_text())
    assert set(out) == {"axisym_table44", "axisym_table53"}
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
