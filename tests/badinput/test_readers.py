"""The bad-input matrix, readers and the report: `aresi plot`, `compare` and `report` on folders whose
files are damaged, of the wrong kind, or not files at all. Each is one line naming the file and exit
2; the report reads only regular files inside its folder, of bounded size, and never hangs."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from aresi_cosim.orchestrator.cli import main

from .conftest import one_line

CSV = "time,vehicle.altitude\n0,322\n0.5,330\n1,350\n"


def run_folder(root, files: dict):
    d = root / "run"
    d.mkdir()
    for name, text in files.items():
        if isinstance(text, bytes):
            (d / name).write_bytes(text)
        else:
            (d / name).write_text(text)
    return d


DAMAGED = {
    # (files, commands to try, pattern)
    "summary-a-list": ({"results.csv": CSV, "summary.json": "[1, 2]"}, ("plot", "compare", "report"),
                       r"summary\.json: not a JSON object|damaged or not of this project"),
    "summary-a-string": ({"results.csv": CSV, "summary.json": '"done"'}, ("plot", "compare", "report"),
                         r"summary\.json: not a JSON object|damaged or not of this project"),
    "summary-not-json": ({"results.csv": CSV, "summary.json": "{ nope"}, ("plot", "compare", "report"),
                         r"summary\.json: (not valid JSON|cannot be read as JSON)"),
    "units-a-list": ({"results.csv": CSV, "summary.json": '{"units": [1]}'}, ("plot", "compare", "report"),
                     r"summary\.json: units is not a JSON object|damaged or not of this project"),
    "fmu-log-a-number": ({"results.csv": CSV, "summary.json": '{"fmu_log": 3}'}, ("plot", "compare", "report"),
                         r"fmu_log is not a JSON array|damaged or not of this project"),
    "events-of-strings": ({"results.csv": CSV, "summary.json": '{"events": ["x"]}'}, ("report",),
                          r"damaged or not of this project"),
    "header-only-csv": ({"results.csv": "time,vehicle.altitude\n"}, ("plot", "compare"), r"holds a header and no rows"),
    "csv-two-columns-one-name": ({"results.csv": "time,a.b,a.b\n0,1,2\n"}, ("plot", "compare"),
                                 r"two columns are named 'a\.b'"),
    "bad-parquet": ({"results.parquet": b"PAR1 this is not parquet PAR1"}, ("plot", "compare"),
                    r"results\.parquet: not a readable Parquet table"),
    "statistics-damaged": ({"campaign.json": '{"spec_file": "s.toml", "seed": 0}', "statistics.json": '{"runs": 3}'},
                           ("report",), r"damaged or not of this project: it lacks 'loss_of_control'"),
    "validation-not-a-list": ({"validation.json": '{"checks": 3}'}, ("report",), r"damaged or not of this project"),
    "validation-entries-not-objects": ({"validation.json": "[1, 2]"}, ("report",), r"damaged or not of this project"),
}


def argv_for(cmd, d, tmp_path):
    if cmd == "plot":
        return ["plot", str(d), "vehicle.altitude", "--out", str(tmp_path / "f.png")]
    if cmd == "compare":
        return ["compare", str(d), str(d), "--out", str(tmp_path / "cmp")]
    return ["report", str(d)]


@pytest.mark.parametrize("case,cmd", [(c, m) for c, (_, cmds, _) in DAMAGED.items() for m in cmds],
                         ids=lambda x: x)
def test_a_damaged_input_is_one_line_and_exit_2(case, cmd, tmp_path, capsys):
    files, _, pattern = DAMAGED[case]
    d = run_folder(tmp_path, files)
    line = one_line(main(argv_for(cmd, d, tmp_path)), capsys.readouterr().err, pattern)
    assert "internal error" not in line
    assert not (d / "report.html").exists()


def test_plot_out_under_a_file(tmp_path, capsys):
    d = run_folder(tmp_path, {"results.csv": CSV})
    (tmp_path / "afile").write_text("x")
    one_line(main(["plot", str(d), "vehicle.altitude", "--out", str(tmp_path / "afile" / "f.png")]),
             capsys.readouterr().err, r"--out .*afile/f\.png: cannot write the figure there")


def test_compare_out_under_a_file(tmp_path, capsys):
    d = run_folder(tmp_path, {"results.csv": CSV})
    (tmp_path / "afile").write_text("x")
    one_line(main(["compare", str(d), str(d), "--out", str(tmp_path / "afile" / "cmp")]),
             capsys.readouterr().err, r"--out .*afile/cmp: cannot create the folder")


SUMMARY = json.dumps({"scenario": "nominal", "complete": True, "stop_time_s": 1.0, "step_size_s": 0.5})


def test_the_report_never_reads_a_fifo_a_device_or_a_file_outside(tmp_path):
    """A FIFO named like a figure would hang a reader; a link to /dev/zero would fill memory; a link to
    a file outside would put it into report.html. The report, in a process of its own so that a hang
    fails the test instead of stopping the suite, shows none of them and says why."""
    d = run_folder(tmp_path, {"results.csv": CSV, "summary.json": SUMMARY})
    os.mkfifo(d / "fifo.png")
    (d / "zero.png").symlink_to("/dev/zero")
    os.mkfifo(d / "inner-fifo")
    (d / "link-to-fifo.png").symlink_to(d / "inner-fifo")
    secret = tmp_path / "secret.svg"
    secret.write_text("<svg>the user's private drawing</svg>")
    (d / "outside.svg").symlink_to(secret)
    done = subprocess.run([sys.executable, "-m", "aresi_cosim", "report", str(d)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr[-1500:]
    page = (d / "report.html").read_text()
    assert "private drawing" not in page and "PHN2Zz50aGUgdXNlcidz" not in page
    assert "fifo.png not shown: it is not a regular file" in page
    assert "zero.png not shown: it is a link to a file outside the folder" in page
    assert "link-to-fifo.png not shown: it is not a regular file" in page
    assert "outside.svg not shown: it is a link to a file outside the folder" in page


def test_a_summary_that_is_a_fifo_is_refused_not_waited_for(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    os.mkfifo(d / "summary.json")
    done = subprocess.run([sys.executable, "-m", "aresi_cosim", "report", str(d)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2, done.stderr[-1500:]
    assert "summary.json: is not a regular file" in done.stderr


EVIL = "<b id=evil>x</b><script>alert(1)</script>"


def _campaign_files(**stats_over):
    stats = {"runs": 3, "ok": 2, "failed": 1,
             "loss_of_control": {"count": 1, "rate": 0.5, "ci95": [0.1, 0.9]},
             "outputs": {EVIL: {"unit": EVIL, "n": 2, **{q: 1.0 for q in ("mean", "std", "p1", "p5", "p50", "p95",
                                                                        "p99", "min", "max")}}},
             "sensitivity": [{"input": EVIL, "output": EVIL, "rho": 0.5}],
             "failed_runs": [{"index": 2, "error": EVIL}]}
    stats.update(stats_over)
    return {"campaign.json": json.dumps({"spec_file": EVIL, "seed": EVIL, "spec": "", "spec_digest": ""}),
            "statistics.json": json.dumps(stats)}


def test_a_report_of_a_hostile_campaign_folder_holds_no_markup_from_it(tmp_path, capsys):
    """Every text a campaign's files hold goes into the page escaped."""
    d = run_folder(tmp_path, _campaign_files())
    assert main(["report", str(d)]) == 0, capsys.readouterr().err
    page = (d / "report.html").read_text()
    assert "<b id=evil>" not in page and "<script>" not in page
    assert page.count("&lt;b id=evil&gt;") >= 6  # spec, seed, output, unit, input, error: shown, as text


@pytest.mark.parametrize("where", ["runs", "ok", "failed", "count", "rate", "ci95"])
def test_a_count_or_rate_that_is_not_a_number_is_a_damaged_file(where, tmp_path, capsys):
    """Counts and rates go into the page as numbers: markup (or any text) in their place is a damaged
    statistics.json, said in one line, and no page is written."""
    over = {where: EVIL} if where in ("runs", "ok", "failed") else \
        {"loss_of_control": {"count": 1, "rate": 0.5, "ci95": [0.1, 0.9], where: EVIL if where != "ci95" else [EVIL, 1]}}
    d = run_folder(tmp_path, _campaign_files(**over))
    one_line(main(["report", str(d)]), capsys.readouterr().err, r"damaged or not of this project: it holds a value of "
                                                                 r"the wrong kind \('<b id=evil>.*where a (count|number)")
    assert not (d / "report.html").exists()


def test_a_report_of_hostile_run_and_validation_folders_holds_no_markup_from_them(tmp_path, capsys):
    run = run_folder(tmp_path, {"results.csv": CSV, "summary.json": json.dumps(
        {"scenario": EVIL, "complete": False, "error": EVIL, "stop_time_s": 1.0, "step_size_s": 0.5, "backend": EVIL,
         "run_id": EVIL, "outcomes_note": EVIL, "final_values": {EVIL: 1.0}, "units": {EVIL: EVIL},
         "components": {EVIL: {"fmu": EVIL, "file": EVIL, "sha256": EVIL}},
         "fmu_log": [{"instance": EVIL, "time_s": 0.0, "status": EVIL, "message": EVIL}]})})
    assert main(["report", str(run)]) == 0, capsys.readouterr().err
    v = tmp_path / "val"
    v.mkdir()
    (v / "validation.json").write_text(json.dumps([{"id": EVIL, "status": "pass", "description": EVIL,
                                                    "source": EVIL, "reference": EVIL, "value": EVIL,
                                                    "tolerance": EVIL, "unit": EVIL}]))
    assert main(["report", str(v)]) == 0, capsys.readouterr().err
    for page in ((run / "report.html").read_text(), (v / "report.html").read_text()):
        assert "<b id=evil>" not in page and "<script>" not in page
        assert "&lt;b id=evil&gt;" in page
