"""What flew is said wherever a run is described: the terminal, summary.json and the report name each
instance's FMU (file and digest), the held inputs and the events applied with their times."""

from __future__ import annotations

import hashlib
import json

from aresi_cosim.orchestrator.cli import main


def test_the_degraded_rcs_run_names_its_parts_its_held_inputs_and_its_events(fmu_dir, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "degraded-rcs", "--stop-time", "21", "--no-plots", "--fmu-dir", str(fmu_dir),
                 "--out", str(out)]) == 0
    text = capsys.readouterr()
    s = json.loads((out / "summary.json").read_text())
    rcs = s["components"]["rcs"]
    assert rcs["fmu"] == "AresiRCSDegraded" and rcs["file"] == "AresiRCSDegraded.fmu"
    assert rcs["sha256"] == hashlib.sha256((fmu_dir / "AresiRCSDegraded.fmu").read_bytes()).hexdigest()
    assert set(s["components"]) == {"vehicle", "guidance", "controller", "rcs", "flex"}
    assert s["held_inputs"] == {"rcs.T_disturbance": 0.0}
    assert s["events"] == [{"time_s": 20.0, "target": "rcs.T_disturbance", "value": 20000.0}]
    assert "rcs AresiRCSDegraded.fmu (" + rcs["sha256"][:12] + ")" in text.out
    assert "events: t = 20 s rcs.T_disturbance = 20000.0" in text.out and "held: rcs.T_disturbance = 0" in text.out
    assert any("the event rcs.T_disturbance = 0.0 at t = 40 s is at or after the stop time" in ln
               for ln in text.err.splitlines()), text.err
    assert main(["report", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert "AresiRCSDegraded.fmu" in page and rcs["sha256"] in page and "rcs.T_disturbance" in page
    assert "No part swapped on the command line" in page


def test_an_in_process_run_names_its_models(tmp_path):
    from aresi_cosim.orchestrator.aresi import run
    res = run("nominal", backend="inprocess", stop_time=0.1, reuse=False)
    assert res.components["vehicle"] == {"model": "AresiVehicle", "in_process": True}
