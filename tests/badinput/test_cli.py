"""The bad-input matrix, command line: options, output folders, the FMUs named on it."""

from __future__ import annotations

import fcntl
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from .conftest import check_partial, one_line, previous_run, snapshot
from aresi_cosim.orchestrator.cli import main
from .variants import fmu_variant

RUN = ["run", "nominal", "--backend", "inprocess", "--stop-time", "1", "--no-plots", "--out", "{out}"]


@pytest.fixture(scope="module")
def bad_fmus(fmu_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("badfmus")
    rcs = fmu_dir / "AresiRCS.fmu"
    f = {"rcs": rcs, "fmu_dir": fmu_dir, "guidance": fmu_dir / "AresiGuidance.fmu"}
    f["fmi1"] = fmu_variant(rcs, d / "Fmi1.fmu", lambda x: x.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"'))
    f["fmi3"] = fmu_variant(rcs, d / "Fmi3.fmu", lambda x: x.replace(b'fmiVersion="2.0"', b'fmiVersion="3.0"'))
    f["me"] = fmu_variant(rcs, d / "ModelExchange.fmu",
                       lambda x: re.sub(rb"<CoSimulation[^>]*>", b'<ModelExchange modelIdentifier="AresiRCS"/>', x)
                       .replace(b"</CoSimulation>", b""))
    f["schema"] = fmu_variant(rcs, d / "Schema.fmu", lambda x: x.replace(b'causality="output"', b'causality="outpt"', 1))
    f["noversion"] = fmu_variant(rcs, d / "NoVersion.fmu", lambda x: x.replace(b'fmiVersion="2.0"', b""))
    f["badxml"] = fmu_variant(rcs, d / "BadXml.fmu", lambda x: x[: len(x) // 2])
    (d / "NotZip.fmu").write_text("this is not an FMU")
    f["notzip"] = d / "NotZip.fmu"
    with zipfile.ZipFile(d / "NoDescription.fmu", "w") as z:
        z.writestr("binaries/linux64/x.so", b"")
    f["nomd"] = d / "NoDescription.fmu"
    f["dir"] = d
    (d / "afile").write_text("x")
    return f


OPTION_CASES = [
    # (id, extra argv, pattern)
    ("unknown-scenario", ["run", "no-such-scenario", "--out", "{out}"], r"unknown scenario 'no-such-scenario'"),
    ("misspelt-scenario", ["run", "nominl", "--out", "{out}"], r"did you mean 'nominal'"),
    ("missing-toml", ["run", "/nonexistent/x.toml", "--out", "{out}"], r"x\.toml: scenario file not found"),
    ("no-scenario", ["run", "--out", "{out}"], r"give a scenario name"),
    ("scenario-and-ssp", ["run", "nominal", "--ssp", "x.ssp", "--out", "{out}"], r"not both"),
    ("unknown-option", RUN + ["--bogus"], r"unrecognized arguments: --bogus"),
    ("bad-algorithm", RUN + ["--algorithm", "euler"], r"--algorithm.*euler"),
    ("bad-backend", RUN + ["--backend", "gpu"], r"--backend.*gpu"),
    ("step-not-a-number", RUN + ["--step", "fast"], r"--step.*fast"),
    ("step-zero", RUN + ["--step", "0"], r"--step 0: the step must be a positive"),
    ("step-negative", RUN + ["--step", "-0.01"], r"--step -0.01"),
    ("step-nan", RUN + ["--step", "nan"], r"--step nan"),
    ("step-inf", RUN + ["--step", "inf"], r"--step inf"),
    ("stop-negative", RUN + ["--stop-time", "-5"], r"--stop-time -5"),
    ("stop-zero", RUN + ["--stop-time", "0"], r"--stop-time 0"),
    ("stop-nan", RUN + ["--stop-time", "nan"], r"--stop-time nan"),
    ("stop-inf", RUN + ["--stop-time", "inf"], r"--stop-time inf"),
    ("step-count-overflows", RUN + ["--stop-time", "1e300", "--step", "1e-300"], r"steps.*more than"),
    ("step-count-huge", RUN + ["--stop-time", "1e12", "--step", "0.01"], r"steps.*more than"),
    ("stop-not-whole-steps", RUN + ["--stop-time", "1.005", "--step", "0.01"], r"not a whole number of 0.01 s steps"),
    ("timeout-negative", RUN + ["--step-timeout", "-1"], r"--step-timeout -1"),
    ("timeout-nan", RUN + ["--step-timeout", "nan"], r"--step-timeout nan"),
    ("set-no-equals", RUN + ["--set", "rcs"], r"--set 'rcs': expected ROLE=FMU \(a built FMU's name or an \.fmu file\)"),
    ("set-twice", RUN + ["--set", "rcs=a.fmu", "--set", "rcs=b.fmu"], r"role 'rcs' is set twice"),
    ("set-unknown-role", RUN + ["--set", "engine=x.fmu"], r"--set engine=\.\.\.: unknown role"),
    ("set-misspelt-role", RUN + ["--set", "rsc=x.fmu"], r"did you mean 'rcs'"),
    ("set-missing-fmu", RUN + ["--set", "rcs=/nonexistent/R.fmu"], r"R\.fmu: no such FMU file"),
    ("param-no-equals", RUN + ["--param", "vehicle.thrust_scale"], r"expected INSTANCE\.VARIABLE=VALUE"),
    ("param-no-dot", RUN + ["--param", "thrust_scale=1"], r"expected INSTANCE\.VARIABLE=VALUE"),
    ("param-not-a-number", RUN + ["--param", "vehicle.thrust_scale=abc"], r"'abc' is not a number"),
    ("param-unknown-instance", RUN + ["--param", "engine.x=1"], r"unknown instance 'engine'"),
    ("analyze-unknown", ["analyze", "nosuch"], r"invalid choice: 'nosuch'"),
    ("unknown-command", ["frobnicate"], r"invalid choice: 'frobnicate'"),
    ("bench-zero-repeats", ["bench", "--repeats", "0"], r"--repeats 0"),
    ("bench-stop-negative", ["bench", "--stop-time", "-1"], r"--stop-time -1"),
    ("bench-one-mc-run", ["bench", "--mc-runs", "1"], r"--mc-runs 1: 0 \(skip\), or at least 2"),
    ("describe-missing", ["describe", "/nonexistent/x.fmu"], r"x\.fmu: FMU file not found"),
]


@pytest.mark.parametrize("case", OPTION_CASES, ids=lambda c: c[0])
def test_a_bad_option_is_one_line_and_leaves_the_folder_as_it_was(case, refused):
    _, argv, pattern = case
    refused(argv, pattern, "untouched")


FMU_CASES = [
    # (id, role swapped or the describe command, file key, pattern)
    ("swap-fmi1", "{fmi1}", r"Fmi1\.fmu: FMI 1\.0 FMU; only FMI 2\.0 and FMI 3\.0 co-simulation FMUs are supported"),
    ("swap-fmi3", "{fmi3}", r"Fmi3\.fmu: invalid modelDescription\.xml \("),
    ("swap-model-exchange", "{me}", r"ModelExchange\.fmu: model-exchange-only FMU; only FMI 2\.0 and FMI 3\.0 co-simulation"),
    ("swap-schema-error", "{schema}", r"Schema\.fmu: invalid modelDescription\.xml \(.*'outpt'"),
    ("swap-no-version", "{noversion}", r"NoVersion\.fmu: modelDescription\.xml has no fmiVersion"),
    ("swap-bad-xml", "{badxml}", r"BadXml\.fmu: modelDescription\.xml is not well-formed XML"),
    ("swap-not-a-zip", "{notzip}", r"NotZip\.fmu: not a readable FMU archive"),
    ("swap-no-description", "{nomd}", r"NoDescription\.fmu: not an FMU \(no modelDescription\.xml"),
    ("swap-wrong-role", "{guidance}", r"AresiGuidance\.fmu cannot be the rcs: no variable"),
]


@pytest.mark.parametrize("case", FMU_CASES, ids=lambda c: c[0])
def test_a_bad_fmu_named_on_the_command_line_is_one_line(case, refused, bad_fmus):
    _, key, pattern = case
    fmu = key.format(**{k: str(v) for k, v in bad_fmus.items()})
    refused(["run", "nominal", "--set", f"rcs={fmu}", "--fmu-dir", str(bad_fmus["fmu_dir"]), "--stop-time", "1",
             "--no-plots", "--out", "{out}"], pattern, "untouched")


@pytest.mark.parametrize("case", [c for c in FMU_CASES if c[0] != "swap-wrong-role"], ids=lambda c: c[0])
def test_describe_refuses_what_run_refuses(case, refused, bad_fmus):
    _, key, pattern = case
    refused(["describe", key.format(**{k: str(v) for k, v in bad_fmus.items()})], pattern, "absent")


@pytest.mark.parametrize("value", ["fortran", "Compiled-C"])
def test_a_bad_vehicle_step_choice_is_one_line_before_anything_runs(refused, monkeypatch, value):
    monkeypatch.setenv("ARESI_VEHICLE_STEP", value)
    refused(RUN, rf"ARESI_VEHICLE_STEP='{value}': must be one of auto, python, compiled", "untouched")


# ---- the output folder -------------------------------------------------------------------------

def test_out_naming_a_file(refused, bad_fmus):
    f = bad_fmus["dir"] / "afile"
    refused(RUN[:-1] + [str(f)], r"--out .*afile: is a file, not a folder", "absent", out=f.parent / "unused")
    assert f.read_text() == "x"


@pytest.mark.parametrize("argv", [["figures", "--only", "4.5"], ["validate", "--quiet"], ["analyze", "rolldrift"]],
                         ids=["figures", "validate", "analyze"])
def test_the_other_commands_refuse_an_out_naming_a_file(refused, bad_fmus, argv):
    f = bad_fmus["dir"] / "afile"
    refused([*argv, "--out", str(f)], r"--out .*afile: is a file, not a folder", "absent", out=f.parent / "unused")
    assert f.read_text() == "x"


def test_out_under_a_file(refused, bad_fmus):
    f = bad_fmus["dir"] / "afile"
    refused(RUN[:-1] + [str(f / "sub")], r"--out .*afile/sub: lies under .*afile, which is a file", "absent",
            out=f.parent / "unused")


def test_out_where_nothing_may_be_written(refused, tmp_path):
    target = Path("/sys/aresi-test-out")
    try:
        target.mkdir()
    except OSError:
        pass
    else:
        target.rmdir()
        pytest.skip("/sys is writable here")
    refused(RUN[:-1] + [str(target)], r"--out /sys/aresi-test-out: cannot write there \(", "absent",
            out=tmp_path / "unused")


def test_a_second_writer_is_refused_and_the_first_runs_keep_theirs(refused, tmp_path):
    out = tmp_path / "out"
    before = previous_run(out)
    fd = os.open(out / ".aresi.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a run in another process holds it
        refused(RUN, r"another run is writing to this folder", "untouched", out=out)
    finally:
        os.close(fd)
    assert snapshot(out) == before


def test_a_run_into_an_old_folder_leaves_no_stale_files(tmp_path, capsys):
    """A run replaces the files its folder's marker proves the previous run wrote and leaves the
    user's own; the new summary's run id and digests describe the files beside it."""
    import hashlib
    import json

    from aresi_cosim.orchestrator.cli import main
    out = tmp_path / "out"
    previous_run(out)
    assert main(RUN[:-1] + [str(out), "--quiet"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".aresi-run.json", ".aresi.lock", "notes.txt", "results.csv", "summary.json"], names
    s = json.loads((out / "summary.json").read_text())
    assert len(s["run_id"]) == 16 and s["complete"] is True
    assert s["files"]["results.csv"]["sha256"] == hashlib.sha256((out / "results.csv").read_bytes()).hexdigest()
    marker = json.loads((out / ".aresi-run.json").read_text())
    assert marker["run_id"] == s["run_id"] and sorted(marker["files"]) == ["results.csv", "summary.json"]


FOREIGN = {
    # a summary.json of unknown origin that lists the user's files: its names prove nothing
    "summary-lists-the-users-file": {"summary.json": '{"complete": true, "files": {"thesis.tex": {}}}',
                                     "thesis.tex": "chapter 1"},
    "users-own-results-csv": {"results.csv": "t,x\n0,1\n"},
    "a-link-named-like-a-result": {"thesis.tex": "chapter 1", "results.csv": "->thesis.tex"},
}


@pytest.mark.parametrize("case", FOREIGN, ids=list(FOREIGN))
def test_files_no_marker_proves_ours_are_never_removed_or_replaced(case, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    for name, text in FOREIGN[case].items():
        if text.startswith("->"):
            (out / name).symlink_to(out / text[2:])
        else:
            (out / name).write_text(text)
    before = snapshot(out)
    rc = main(RUN[:-1] + [str(out)])
    one_line(rc, capsys.readouterr().err, r"there was not written by an aresi run .*move it away or choose another")
    assert snapshot(out) == before


def test_a_file_edited_since_the_run_is_the_users(tmp_path, capsys):
    out = tmp_path / "out"
    previous_run(out)
    (out / "results.csv").write_text("time,vehicle.altitude\n0,322\n# my note\n")
    before = snapshot(out)
    one_line(main(RUN[:-1] + [str(out)]), capsys.readouterr().err, r"results\.csv there was not written by an aresi")
    assert snapshot(out) == before


def test_a_killed_runs_rows_are_kept_where_the_user_sees_them(tmp_path, capsys):
    """A run killed with SIGKILL leaves its staging folder; the next run into the folder, even one
    refused at set-up, never deletes it; the next run that starts moves it to incomplete-RUNID and
    says so."""
    from aresi_cosim.orchestrator.cosim.outdir import STAGING_MARKER
    out = tmp_path / "out"
    previous_run(out)
    killed = out / ".incoming-0123456789abcdef"
    killed.mkdir()
    (killed / STAGING_MARKER).write_text("0123456789abcdef\n")
    (killed / "results.csv").write_text("time,vehicle.altitude\n0,322\n0.01,322.5\n")
    rc = main(["run", "nominl", "--out", str(out)])  # a typo: refused at set-up
    one_line(rc, capsys.readouterr().err, r"nominl")
    assert (killed / "results.csv").is_file()
    assert main(RUN[:-1] + [str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    kept = out / "incomplete-0123456789abcdef" / "results.csv"
    assert kept.read_text().endswith("0.01,322.5\n") and not killed.exists()
    assert f"left its results in {kept.parent}" in err, err


FULL_DISK = """
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit then fails with EFBIG, as on a full disk
resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
from aresi_cosim.orchestrator.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_full_disk_ends_the_csv_on_a_whole_row_and_marks_the_summary(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", FULL_DISK, *[a.format(out=out) for a in RUN[:-3]], "--stop-time",
                           "5", "--no-plots", "--out", str(out)], capture_output=True, text=True, timeout=300)
    line = one_line(proc.returncode, proc.stderr, r"results\.csv: cannot write \(File too large\); it ends at its "
                    r"last whole row \(results up to t = [\d.]+ s kept in ")
    s = check_partial(out)
    assert "cannot write" in s["error"]
    assert (out / "results.csv").stat().st_size <= 200_000
    # the time the message gives is the CSV's last row, not a later point held in memory
    last = (out / "results.csv").read_text().splitlines()[-1].split(",")[0]
    said = re.search(r"results up to t = ([\d.e+-]+) s kept", line).group(1)
    assert float(said) == pytest.approx(float(last), abs=1e-9), (said, last)


def test_a_set_up_error_in_a_new_folder_leaves_no_folder(refused, tmp_path):
    refused(RUN[:-1] + [str(tmp_path / "new" / "deeper")] + ["--param", "vehicle.thrust_scale=-1"],
            r"--param vehicle\.thrust_scale=-1: vehicle\.thrust_scale = -1: below its declared minimum 0", "absent",
            out=tmp_path / "new")


def test_events_after_the_stop_time_are_said_and_kept_in_the_summary(tmp_path, capsys):
    """degraded-rcs sets the roll disturbance at 20 s and 40 s; stopped at 20 s, neither acts (the one
    at 20 s falls on the last point, after which nothing steps)."""
    import json
    out = tmp_path / "out"
    rc = main(["run", "degraded-rcs", "--backend", "inprocess", "--stop-time", "20", "--no-plots", "--out", str(out),
               "--quiet"])
    assert rc == 0
    err = capsys.readouterr().err
    said = [ln for ln in err.splitlines() if ln.startswith("aresi: warning: the event rcs.T_disturbance")]
    assert len(said) == 2 and "at t = 20 s is at or after the stop time 20 s" in said[0], err
    s = json.loads((out / "summary.json").read_text())
    assert s["events"] == [] and len(s["warnings"]) == 2 and "at t = 40 s" in s["warnings"][1]


@pytest.mark.parametrize("stop", ["sigterm", "ctrl-c", "full-disk", "our-bug"])
def test_a_stop_while_the_other_files_are_written_leaves_an_honest_summary(stop, tmp_path, capsys, monkeypatch):
    """The simulation has finished; the MAT file is being written (its .part half done) when SIGTERM,
    Ctrl-C, a full disk or a fault of ours stops it. The folder then holds the whole CSV, a summary
    that says complete: false and why, and no .part; the command exits 2 (1 for our own fault)."""
    import errno
    import json

    from aresi_cosim.orchestrator.cosim import formats, interrupts
    raised = {"sigterm": interrupts.Terminated("interrupted by SIGTERM"), "ctrl-c": KeyboardInterrupt("interrupted"),
              "full-disk": OSError(errno.ENOSPC, "No space left on device"), "our-bug": ZeroDivisionError("oops")}[stop]

    def write_formats(res, folder, fmts):
        (folder / "results.mat.part").write_bytes(b"MATLAB 5.0 half")
        raise raised
    monkeypatch.setattr(formats, "write_formats", write_formats)
    out = tmp_path / "out"
    argv = RUN[:-1] + [str(out), "--format", "mat"]
    if stop == "our-bug":  # reported as the fault of ours it is, after the summary is made honest
        assert main(argv) == 1
        assert "ZeroDivisionError" in capsys.readouterr().err
    else:
        line = one_line(main(argv), capsys.readouterr().err, r"writing the results' other files stopped: ")
        assert "results.csv and summary.json are in" in line
    assert not list(out.glob("*.part")) and not list(out.glob(".incoming-*"))
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and "writing the results' other files stopped" in s["error"]
    assert sorted(s["files"]) == ["results.csv"]
    assert (out / "results.csv").read_text().count("\n") == 102  # the header and t = 0, 0.01, ..., 1 s


def test_a_step_of_1e299_s_is_refused_by_the_vehicle_not_overflowed(tmp_path, capsys):
    rc = main(["run", "nominal", "--backend", "inprocess", "--stop-time", "1e300", "--step", "1e299", "--no-plots",
               "--out", str(tmp_path / "out")])
    one_line(rc, capsys.readouterr().err, r"a step of 1e\+299 s from t = 0 s would take more than 10,000,000 internal "
             r"steps of 0\.01 s")
