"""The bad-input matrix, names and folders: a scenario file or a swapped FMU whose name is '.', '..',
250 characters long or holds a newline writes its results into one folder under results/ and
nowhere else; a folder that cannot be written is one line before any work; two writers of one file
never share a temporary name; a --param given twice is refused; an interrupt while a scenario is read
is one line, not a traceback."""

from __future__ import annotations

import os
import shutil
import signal
import threading
import zipfile
from pathlib import Path

import pytest

from aresi_cosim.orchestrator.cli import main

from .conftest import one_line

SCENARIO = 'description = "a short flight"\nstop_time = 0.05\n'


@pytest.mark.parametrize("stem, folder", [
    ("..", "_.."), (".", "_."), (".hidden", "_.hidden"), ("new\nline", "new_line"), ("cr\rname", "cr_name"),
    ("x" * 250, "x" * 100 + "-"),
])
def test_a_scenario_files_name_makes_one_folder_under_results(stem, folder, tmp_path, fmu_dir, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    f = work / f"{stem}.toml"
    f.write_text(SCENARIO)
    assert main(["run", str(f), "--fmu-dir", str(fmu_dir), "--no-plots", "--quiet"]) == 0, capsys.readouterr().err
    made = [p for p in (work / "results").iterdir()]
    assert len(made) == 1 and made[0].parent == work / "results" and made[0].is_dir()
    assert made[0].name.startswith(folder) and len(made[0].name.encode()) <= 150
    assert (made[0] / "results.csv").is_file() and (made[0] / "summary.json").is_file()
    assert sorted(p.name for p in work.iterdir()) == sorted(["results", f.name])


def test_two_long_names_that_share_their_start_stay_two_folders(tmp_path, fmu_dir, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for end in "12":
        f = tmp_path / f"{'y' * 240}{end}.toml"
        f.write_text(SCENARIO)
        assert main(["run", str(f), "--fmu-dir", str(fmu_dir), "--no-plots", "--quiet"]) == 0, capsys.readouterr().err
    assert len(list((tmp_path / "results").iterdir())) == 2


def test_a_swapped_fmu_of_a_long_name_runs_into_a_folder_of_a_name_that_fits(tmp_path, fmu_dir, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    long = tmp_path / ("r" * 245 + ".fmu")
    shutil.copy(fmu_dir / "AresiRCS.fmu", long)
    assert main(["run", "nominal", "--set", f"rcs={long}", "--stop-time", "0.05", "--fmu-dir", str(fmu_dir),
                 "--no-plots", "--quiet"]) == 0, capsys.readouterr().err
    (made,) = (tmp_path / "results").iterdir()
    assert made.name.startswith("nominal+rcs-rrr") and len(made.name) <= 150


@pytest.mark.parametrize("command", [["validate"], ["figures"], ["analyze", "impulse"]])
def test_an_out_folder_that_cannot_be_written_is_one_line_before_any_work(command, tmp_path, capsys):
    """/proc/self is a folder no one can create a file in, root included."""
    if not Path("/proc/self").is_dir():
        pytest.skip("no /proc here")
    one_line(main([*command, "--out", "/proc/self", "--quiet"] if command != ["analyze", "impulse"] else
                  [*command, "--out", "/proc/self"]), capsys.readouterr().err,
             r"--out /proc/self: cannot write there \(")


def test_a_param_given_twice_is_refused(tmp_path, fmu_dir, capsys):
    out = tmp_path / "o"
    one_line(main(["run", "nominal", "--param", "rcs.T_max=1000", "--param", "rcs.T_max=2000", "--out", str(out),
                   "--fmu-dir", str(fmu_dir)]), capsys.readouterr().err,
             r"--param 'rcs\.T_max=2000': rcs\.T_max is set twice")
    assert not out.exists()


def test_writers_of_one_ssp_at_once_never_share_a_temporary_file(tmp_path, fmu_dir):
    from aresi_cosim.orchestrator.aresi import export_ssp
    target = tmp_path / "AresI.ssp"
    errors = []

    def write():
        try:
            export_ssp(target, fmu_dir=fmu_dir)
        except Exception as exc:  # noqa: BLE001 -- collected for the assertion
            errors.append(exc)
    threads = [threading.Thread(target=write) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    with zipfile.ZipFile(target) as zf:
        assert zf.testzip() is None and "SystemStructure.ssd" in zf.namelist()
    assert [p.name for p in tmp_path.iterdir()] == ["AresI.ssp"]


def test_an_interrupt_while_a_scenario_is_read_is_one_line(tmp_path, fmu_dir, monkeypatch, capsys):
    """SIGTERM landing inside the parse of a scenario file: one line and exit 2, no traceback, nothing
    written."""
    import tomllib

    from aresi_cosim.orchestrator.aresi.system import scenarios
    real = tomllib.load

    def load(f):
        os.kill(os.getpid(), signal.SIGTERM)
        return real(f)
    monkeypatch.setattr(scenarios.tomllib, "load", load)
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO)
    out = tmp_path / "o"
    one_line(main(["run", str(f), "--out", str(out), "--fmu-dir", str(fmu_dir)]), capsys.readouterr().err,
             r"interrupted by SIGTERM")
    assert not out.exists()


@pytest.mark.parametrize("json", [[], ["--json"]])
def test_a_file_named_as_the_fmu_folder_of_the_listing_is_not_a_folder(json, tmp_path, capsys):
    """Listed as folder of nine missing FMUs before: the listing names the file and says what it is."""
    file = tmp_path / "fmus"
    file.write_text("not a folder")
    one_line(main(["fmus", "--fmu-dir", str(file), *json]), capsys.readouterr().err,
             rf"{file}: not a folder \(the FMU folder must be one, or not exist yet\)")
    assert file.read_text() == "not a folder"
