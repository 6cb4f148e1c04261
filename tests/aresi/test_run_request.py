"""One request for one run: every option of run() is a field of RunRequest, and each field is in the
run cache's key or says why not, so that no option can be left out of the key and serve a wrong
cached run."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import RunRequest, run
from aresi_cosim.orchestrator.aresi.runs import run_cache
from aresi_cosim.orchestrator.aresi.runs.run_request import CACHED_ONLY_UNSET, NOT_IN_KEY


def test_every_field_is_in_the_key_or_says_why_not():
    reasons = {}
    for f in dataclasses.fields(RunRequest):
        kinds = [k for k in (NOT_IN_KEY, CACHED_ONLY_UNSET) if k in f.metadata]
        assert len(kinds) <= 1, f.name
        if kinds:
            reasons[f.name] = f.metadata[kinds[0]]
            assert isinstance(reasons[f.name], str) and len(reasons[f.name]) > 20, f.name
        else:
            assert f.name in RunRequest().key_parts(), f.name
    assert set(reasons) == {"fmu_dir", "swaps", "data", "sink", "progress", "keep", "step_timeout", "build_missing",
                            "reuse", "fmi"}


# a value other than the default for every field the key holds
OTHER = {"scenario": "wind", "overrides": {"vehicle.thrust_scale": 1.01}, "stop_time": 30.0, "step": 0.02,
         "algorithm": "gauss-seidel", "backend": "inprocess", "record": {"vehicle": ["altitude"]},
         "rates": {"guidance": 2}, "overrides_from": "--param", "record_patterns": ["vehicle.*"],
         "output_interval": 0.1, "stop_on_loss_of_control": True, "events": [{"time": 1.0, "set": "rcs.T_max", "value": 0}]}


def test_a_change_of_any_field_in_the_key_changes_the_key():
    base = RunRequest().key_parts()
    assert set(OTHER) == set(base)
    for name, value in OTHER.items():
        assert RunRequest().changed(**{name: value}).key_parts() != base, name


def test_a_request_that_sets_a_field_kept_out_of_the_cache_is_flown():
    req = RunRequest("nominal", backend="inprocess")
    assert req.cacheable()
    for name, value in {"swaps": {"rcs": "AresiRCSDegraded"}, "data": object(), "sink": object(),
                        "progress": print, "keep": False, "step_timeout": 5.0, "reuse": False}.items():
        assert not req.changed(**{name: value}).cacheable(), name
    assert not RunRequest("nominal", backend="fmu").cacheable()


def test_a_misspelt_option_is_refused_naming_it():
    with pytest.raises(TypeError, match=r"unexpected option 'stop_tme' \(did you mean 'stop_time'\?\)"):
        run("nominal", stop_tme=1.0)
    with pytest.raises(TypeError, match=r"unexpected option 'scenario'"):
        RunRequest.of("nominal", scenario="wind")


def test_a_request_runs_as_its_keywords_do_and_is_read_back_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(run_cache.ENV, str(tmp_path / "cache"))
    a = run("nominal", stop_time=0.5, backend="inprocess")
    kept = sorted(p.name for p in (tmp_path / "cache").glob("run-*.npz"))
    b = run(RunRequest("nominal", stop_time=0.5, backend="inprocess"))
    assert sorted(p.name for p in (tmp_path / "cache").glob("run-*.npz")) == kept and len(kept) == 1
    c = run("nominal", stop_time=0.6, backend="inprocess")
    assert len(list((tmp_path / "cache").glob("run-*.npz"))) == 2
    for k in a.columns:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert len(c.time) == len(a.time) + 10


def test_a_run_records_what_the_interfaces_mark_recorded():
    """The default record is each role's recorded outputs, then its recorded inputs: every output of
    the role interfaces but the four the vehicle and the six the flex model mark unrecorded, plus
    the two inputs marked recorded, whose values are those their sources delivered."""
    from aresi_cosim.orchestrator.aresi import MODEL_CLASSES, ROLES

    res = run("nominal", stop_time=0.2, backend="inprocess", reuse=False)
    expected = []
    for role in ROLES:
        itf = MODEL_CLASSES[role].interface
        outs = [v.name for v in itf.outputs]
        left_out = {"vehicle": ["latitude", "F_rkt_x", "F_rkt_y", "F_rkt_z"],
                    "flex": [f"eta_dot_{i}" for i in range(1, 7)]}.get(role, [])
        given = {"vehicle": ["T_rcs"], "rcs": ["T_disturbance"]}.get(role, [])
        expected += [f"{role}.{n}" for n in outs if n not in left_out] + [f"{role}.{n}" for n in given]
    assert list(res.columns) == expected
    # the input as recorded is what the connection delivered at the same point
    np.testing.assert_array_equal(res["vehicle.T_rcs"], res["rcs.T_rcs"])
    assert np.ptp(res["rcs.T_rcs"]) > 1.0  # ft*lbf: a signal that moves, not two zeros
