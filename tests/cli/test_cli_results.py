"""The CLI's run: results streamed to results.csv, summary.json, and what a failed run leaves."""

import csv
import json

import pytest

from aresi_cosim.components.common.model import ModelError
from aresi_cosim.components.vehicle.dynamics import VehicleDynamics
from aresi_cosim.orchestrator.cli import main


def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def test_run_writes_streamed_csv_and_a_complete_summary(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "nominal", "--backend", "inprocess", "--stop-time", "1", "--out", str(out),
                 "--no-plots", "--quiet"]) == 0
    r = rows(out / "results.csv")
    assert r[0][0] == "time" and "vehicle.altitude" in r[0]
    assert len(r) == 1 + 101 and float(r[-1][0]) == pytest.approx(1.0)
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and s["stop_time_s"] == pytest.approx(1.0)
    assert s["mach_final"] > 0 and s["loss_of_control"] is False
    assert s["units"]["vehicle.altitude"] == "ft"


def test_a_run_that_fails_keeps_its_results_and_says_so(tmp_path, monkeypatch, capsys):
    """An FMU refusing a step at 0.5 s: a one-line error, exit 2, the CSV valid up to the last point
    reached, and a summary marked incomplete with the error."""
    original = VehicleDynamics._step

    def failing(self, t, h):
        if t >= 0.5 - 1e-9:
            raise ModelError("vehicle: injected failure")
        original(self, t, h)

    monkeypatch.setattr(VehicleDynamics, "_step", failing)
    out = tmp_path / "run"
    assert main(["run", "nominal", "--backend", "inprocess", "--stop-time", "2", "--out", str(out),
                 "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "injected failure" in err[0] and "Traceback" not in err[0]
    r = rows(out / "results.csv")
    assert float(r[-1][0]) == pytest.approx(0.5)
    assert all(len(x) == len(r[0]) for x in r)
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and "injected failure" in s["error"]


def test_a_swap_or_an_override_gets_its_own_folder_and_says_so(fmu_dir, tmp_path, monkeypatch):
    """`aresi run nominal --set rcs=...` must not write over results/nominal: the default folder names
    the swapped role and FMU, and a digest of the overrides; summary.json records the swap by role,
    file name and sha256, and the overrides."""
    import hashlib
    import json as js

    from aresi_cosim.orchestrator.cli import main as cli_main

    monkeypatch.chdir(tmp_path)
    degraded = fmu_dir / "AresiRCSDegraded.fmu"
    common = ["--stop-time", "1", "--no-plots", "--quiet", "--fmu-dir", str(fmu_dir)]
    assert cli_main(["run", "nominal", *common]) == 0
    assert cli_main(["run", "nominal", "--set", f"rcs={degraded}", *common]) == 0
    assert cli_main(["run", "nominal", "--param", "vehicle.thrust_scale=1.01", *common]) == 0
    assert cli_main(["run", "nominal", *common, "--step", "0.02", "--algorithm", "gauss-seidel"]) == 0
    folders = sorted(p.name for p in (tmp_path / "results").iterdir())
    digest = hashlib.sha256(js.dumps({"vehicle": {"thrust_scale": 1.01}}, sort_keys=True).encode()).hexdigest()[:8]
    # a stop time, a step or an algorithm other than the scenario's is a variant too
    assert folders == [f"nominal+params-{digest}+stop-1s", "nominal+rcs-AresiRCSDegraded+stop-1s",
                       "nominal+stop-1s", "nominal+stop-1s+step-0.02s+gauss-seidel"]
    swapped = js.loads((tmp_path / "results" / "nominal+rcs-AresiRCSDegraded+stop-1s" / "summary.json").read_text())
    assert swapped["variant"]["swaps"] == {"rcs": {"file": "AresiRCSDegraded.fmu",
                                                   "sha256": hashlib.sha256(degraded.read_bytes()).hexdigest()}}
    plain = js.loads((tmp_path / "results" / "nominal+stop-1s" / "summary.json").read_text())
    assert plain["variant"] == {"swaps": {}, "overrides": {}, "stop_time_s": 1.0}
    other = js.loads((tmp_path / "results" / "nominal+stop-1s+step-0.02s+gauss-seidel" / "summary.json").read_text())
    assert other["variant"] == {"swaps": {}, "overrides": {}, "stop_time_s": 1.0, "step_s": 0.02,
                                "algorithm": "gauss-seidel"}
