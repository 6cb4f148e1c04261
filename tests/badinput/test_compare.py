"""The bad-input matrix, `aresi compare`: runs that cannot be compared are refused in one line, and
runs that differ in what they cover are never called identical."""

from __future__ import annotations

import json

import pytest

from aresi_cosim.orchestrator.cli import main

from .conftest import one_line


def folder(root, name, text):
    d = root / name
    d.mkdir()
    (d / "results.csv").write_text(text)
    return d


ONE_S = "time,vehicle.altitude,vehicle.mach\n0,322,0\n0.5,330,0.01\n1,350,0.02\n"
TWO_S = ONE_S + "1.5,380,0.03\n2,420,0.04\n"


def compare(tmp_path, *folders):
    out = tmp_path / "cmp"
    rc = main(["compare", *map(str, folders), "--out", str(out), "--quiet"])
    return rc, (json.loads((out / "comparison.json").read_text()) if rc in (0, 1) else None)


def test_a_longer_run_is_not_identical_to_its_first_second(tmp_path, capsys):
    a, b = folder(tmp_path, "a", TWO_S), folder(tmp_path, "b", ONE_S)
    rc, rep = compare(tmp_path, a, b)
    assert rc == 0
    e = rep["compared"][0]
    assert e["identical"] is False and e["equal_where_compared"] is True and e["same_time_points"] is False
    assert e["reference_time_s"] == [0.0, 2.0] and e["this_time_s"] == [0.0, 1.0]
    main(["compare", str(a), str(b), "--out", str(tmp_path / "c2")])
    err = capsys.readouterr()
    text = err.out + err.err
    assert text.startswith("PASS ") and "(equal where compared)" in text, text
    assert "compared over the time both runs cover, 0 to 1 s (the reference covers 0 to 2 s, this run 0 to 1 s)" in text


def test_runs_with_no_common_time_are_refused(tmp_path, capsys):
    a = folder(tmp_path, "a", ONE_S)
    b = folder(tmp_path, "b", "time,vehicle.altitude\n2,1\n3,2\n")
    one_line(main(["compare", str(a), str(b), "--out", str(tmp_path / "c")]), capsys.readouterr().err,
             r"the runs share no time: one covers 0 to 1 s, the other 2 to 3 s")


def test_runs_with_no_common_signal_are_refused(tmp_path, capsys):
    a = folder(tmp_path, "a", ONE_S)
    b = folder(tmp_path, "b", "time,rcs.T_rcs\n0,1\n1,2\n")
    one_line(main(["compare", str(a), str(b), "--out", str(tmp_path / "c")]), capsys.readouterr().err,
             r"the runs have no signal in common")


def test_a_signal_nan_in_one_run_differs_and_is_not_dropped(tmp_path):
    a = folder(tmp_path, "a", ONE_S)
    b = folder(tmp_path, "b", ONE_S.replace("330,0.01", "nan,0.01"))
    rc, rep = compare(tmp_path, a, b)
    assert rc == 1  # out of tolerance: a point one run lacks
    e = rep["compared"][0]
    alt = e["signals"]["vehicle.altitude"]
    assert e["identical"] is False and alt["points_nan_in_one_run"] == 1 and alt["t_max_abs_diff_s"] == 0.5
    assert alt["pass"] is False and e["failing"] == ["vehicle.altitude"] and rep["pass"] is False
    assert e["most_different"][0] == "vehicle.altitude"


def test_a_signal_nan_in_both_runs_is_equal(tmp_path):
    text = ONE_S.replace("330,0.01", "nan,0.01")
    rc, rep = compare(tmp_path, folder(tmp_path, "a", text), folder(tmp_path, "b", text))
    assert rc == 0 and rep["compared"][0]["identical"] is True
    assert "vehicle.altitude" in rep["compared"][0]["signals"]


def test_a_comparison_replaces_only_files_of_ours(tmp_path, capsys):
    """A comparison.json or differences figure in the --out folder that no comparison of ours wrote is
    refused, untouched; ours are replaced, and a figure the new comparison does not draw goes."""
    a, b = folder(tmp_path, "a", TWO_S), folder(tmp_path, "b", TWO_S.replace("420,0.04", "421,0.04"))
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "comparison.json").write_text('{"mine": 1}')
    one_line(main(["compare", str(a), str(b), "--out", str(out)]), capsys.readouterr().err,
             r"comparison\.json: there already, and not written by aresi")
    assert (out / "comparison.json").read_text() == '{"mine": 1}' and not list(out.glob("differences_*"))
    (out / "comparison.json").unlink()
    assert main(["compare", str(a), str(b), "--out", str(out), "--quiet"]) == 1  # differs: a figure drawn
    assert (out / "differences_1.png").is_file()
    assert main(["compare", str(a), str(a), "--out", str(out), "--quiet"]) == 0  # identical: none drawn
    assert not (out / "differences_1.png").exists() and json.loads((out / "comparison.json").read_text())["pass"]
    assert not [p.name for p in out.iterdir() if p.name.endswith(".part")]
