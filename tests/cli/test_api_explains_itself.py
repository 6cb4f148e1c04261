"""The Python API explains itself: a version, the workflow's names at the top, docstrings on the
classes a user meets first, a short repr, and a misspelt signal answered with the right one."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

import aresi_cosim


def test_the_version_is_the_distributions():
    from importlib import metadata
    assert aresi_cosim.__version__ == metadata.version("aresi-cosim")
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", aresi_cosim.__version__)


def test_the_workflows_names_are_at_the_top_and_import_nothing_until_used():
    from aresi_cosim import Results, Scenario, System, get_scenario, load_results, run  # noqa: F401
    from aresi_cosim.orchestrator.aresi.runs.runner import run as deep_run
    assert run is deep_run and set(aresi_cosim.__all__) >= {"run", "get_scenario", "System", "load_results", "Results"}
    for cls in (Results, System, Scenario):
        assert cls.__doc__ and len(cls.__doc__) > 100, cls
    with pytest.raises(AttributeError, match="no attribute 'rnu'"):
        aresi_cosim.rnu  # noqa: B018
    # a bare import loads no part of the engine (the FMUs and the CLI start fast)
    code = "import sys, aresi_cosim; print(sorted(m for m in sys.modules if m.startswith('aresi_cosim.')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_runs_repr_is_one_line_and_a_misspelt_signal_names_the_right_one():
    res = aresi_cosim.run("nominal", stop_time=1.0, backend="inprocess")
    text = repr(res)
    assert "\n" not in text and len(text) < 200
    assert text == (f"<Results of 'nominal': {len(res.time)} points over 0-1 s at a 0.01 s step, "
                    f"{len(res.columns)} signals, backend inprocess>")
    with pytest.raises(KeyError) as err:
        res["vehicle.altitud"]
    assert str(err.value).startswith("'vehicle.altitud': not a signal of this run (did you mean 'vehicle.altitude'?)")
    assert res["vehicle.altitude"][0] == res.columns["vehicle.altitude"][0]


def test_an_api_runs_summary_records_what_the_clis_does(tmp_path):
    """The same run from the API and from `aresi run`: the summaries record the same variant (overrides,
    another stop time and algorithm) and the same events."""
    from aresi_cosim.orchestrator.aresi.runs.results import write_results
    from aresi_cosim.orchestrator.cli import main
    import json
    res = aresi_cosim.run("nominal", stop_time=1.0, backend="inprocess", algorithm="gauss-seidel",
                          overrides={"vehicle.thrust_scale": 1.01})
    api = write_results(res, tmp_path / "api")
    assert main(["run", "nominal", "--stop-time", "1", "--backend", "inprocess", "--algorithm", "gauss-seidel",
                 "--param", "vehicle.thrust_scale=1.01", "--no-plots", "--quiet", "--out", str(tmp_path / "cli")]) == 0
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert api["variant"] == cli["variant"] == {"swaps": {}, "overrides": {"vehicle": {"thrust_scale": 1.01}},
                                                "stop_time_s": 1.0, "algorithm": "gauss-seidel"}
    assert api["events"] == cli["events"]
