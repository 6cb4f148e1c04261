"""One rule wherever a user names a thing we ship or build: a built FMU by its name (--set, a
scenario's [components], --ssp's --set, describe), a shipped dispersion spec by its name, a path
otherwise; a misspelt name gets a suggestion. And `aresi fmus`, which lists the built FMUs."""

import hashlib
import json
import shutil
import zipfile
from pathlib import Path

import pytest

from aresi_cosim.orchestrator.aresi import fmu_specs
from aresi_cosim.orchestrator.aresi.montecarlo.spec import SPEC_DIR, spec_file
from aresi_cosim.orchestrator.cli import main

BUILT = [s.fmu_name for s in fmu_specs()]


def guid(path):
    with zipfile.ZipFile(path) as z:
        text = z.read("modelDescription.xml").decode()
    return text.split('guid="', 1)[1].split('"', 1)[0]


def test_a_swap_by_name_flies_the_built_fmu_and_records_which(fmu_dir, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # from another folder: the name, not a path, finds the FMU
    out = tmp_path / "by-name"
    assert main(["run", "nominal", "--set", "rcs=AresiRCSDegraded", "--fmu-dir", str(fmu_dir), "--stop-time", "0.5",
                 "--no-plots", "--quiet", "--out", str(out)]) == 0
    by_path = tmp_path / "by-path"
    assert main(["run", "nominal", "--set", f"rcs={fmu_dir / 'AresiRCSDegraded.fmu'}", "--fmu-dir", str(fmu_dir),
                 "--stop-time", "0.5", "--no-plots", "--quiet", "--out", str(by_path)]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, by_path))
    assert a["variant"]["swaps"]["rcs"]["file"] == "AresiRCSDegraded.fmu"
    assert a["variant"]["swaps"] == b["variant"]["swaps"]  # the same file, the same digest
    assert (out / "results.csv").read_bytes() == (by_path / "results.csv").read_bytes()


@pytest.mark.parametrize("argv, expected", [
    (["run", "nominal", "--set", "rcs=AresiRCSDegradd"],
     "--set rcs=AresiRCSDegradd: no built FMU is named 'AresiRCSDegradd' (did you mean 'AresiRCSDegraded'?)"),
    (["run", "nominal", "--set", "rcs=nowhere/AresiRCSDegraded"], "--set rcs=nowhere/AresiRCSDegraded: no such FMU file"),
    (["run", "nominal", "--set", "rcs=Other.fmu"], "--set rcs=Other.fmu: no such FMU file"),
    (["montecarlo", "table43", "--runs", "1", "--out", "mc"],
     "'table43': no shipped dispersion spec of that name (did you mean 'table34'?)"),
    (["montecarlo", "mine.toml", "--runs", "1", "--out", "mc"], "mine.toml: dispersion spec not found"),
    (["describe", "AresiVehicl"], "describe: no built FMU is named 'AresiVehicl' (did you mean 'AresiVehicle'?)"),
], ids=["misspelt-fmu", "path-with-folder", "path-fmu", "misspelt-spec", "spec-path", "describe-misspelt"])
def test_a_name_that_is_not_ours_is_one_line_with_a_suggestion(argv, expected, tmp_path, monkeypatch, capsys, fmu_dir):
    monkeypatch.chdir(tmp_path)
    if argv[0] == "run":
        argv = argv + ["--fmu-dir", str(fmu_dir), "--stop-time", "0.1", "--no-plots", "--quiet"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"aresi: error: {expected}" or err[-1].startswith(f"aresi: error: {expected}"), err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing made


def test_a_shipped_spec_is_found_by_name_from_any_folder_and_a_path_stays_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert spec_file("table34") == SPEC_DIR / "table34.toml"
    (tmp_path / "table34").mkdir()  # a folder of that name here does not hide the shipped spec
    assert spec_file("table34") == SPEC_DIR / "table34.toml"
    assert spec_file("./table34") == Path("table34")  # a folder in it: the user's path, not the shipped spec
    assert spec_file("my.toml") == Path("my.toml")
    assert spec_file(Path("table34")) == Path("table34")  # a Path through the API is always a path


def test_a_component_by_name_in_an_ssp_override(fmu_dir, tmp_path, monkeypatch):
    """--ssp's --set takes a built FMU's name too, found in --fmu-dir: the system flies with it in place."""
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "ssp"
    assert main(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--set", "rcs=AresiRCSDegraded", "--stop-time", "0.05",
                 "--quiet", "--out", str(out), "--fmu-dir", str(fmu_dir)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["components"]["rcs"]["file"] == "AresiRCSDegraded.fmu", s["components"]["rcs"]
    assert s["components"]["rcs"]["sha256"] == hashlib.sha256((fmu_dir / "AresiRCSDegraded.fmu").read_bytes()).hexdigest()


def test_aresi_fmus_says_where_the_fmus_are_and_which_are_current(fmu_dir, tmp_path, capsys):
    folder = tmp_path / "fmus"
    folder.mkdir()
    shutil.copy(fmu_dir / "AresiVehicle.fmu", folder)
    (folder / "fmi3").mkdir()
    shutil.copy(fmu_dir / "fmi3" / "AresiVehicle.fmu", folder / "fmi3")  # current: it and its FMI 3.0 twin
    stale = folder / "AresiGuidance.fmu"
    shutil.copy(fmu_dir / "AresiRCS.fmu", stale)  # an FMU of other sources (another GUID) under the name
    shutil.copy(fmu_dir / "AresiFlex.fmu", folder)  # current, but its FMI 3.0 twin is missing
    assert main(["fmus", "--fmu-dir", str(folder), "--json"]) == 0
    inv = json.loads(capsys.readouterr().out)
    assert inv["folder"] == str(folder) and inv["kind"] == "given"
    rows = {f["name"]: f for f in inv["fmus"]}
    assert list(rows) == BUILT
    assert [rows["AresiVehicle"][k] for k in ("state", "fmi2", "fmi3")] == ["current"] * 3
    assert [rows["AresiGuidance"][k] for k in ("state", "fmi2", "fmi3")] == ["stale", "stale", "missing"]
    assert [rows["AresiFlex"][k] for k in ("state", "fmi2", "fmi3")] == ["stale", "current", "missing"]
    assert {rows[n]["state"] for n in BUILT if n not in ("AresiVehicle", "AresiGuidance", "AresiFlex")} == {"missing"}
    assert guid(folder / "AresiVehicle.fmu") == guid(fmu_dir / "AresiVehicle.fmu")
    assert main(["fmus", "--fmu-dir", str(folder)]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[0] == (f"FMU folder: {folder} (given with --fmu-dir); the FMI 3.0 twins, of the same "
                                   f"names, in {folder / 'fmi3'} (`aresi run --fmi 3` flies them)")
    assert out.splitlines()[1].split() == ["FMI", "2.0", "FMI", "3.0"]
    lines = [line.split()[:4] for line in out.splitlines()]
    assert ["AresiVehicle", "current", "current", "vehicle"] in lines and ["AresiFlex", "current", "missing", "flex"] in lines
    assert "7 FMUs not current" in err and "aresi build" in err
    assert "4 system files missing (AresI.ssp, AresISystem.fmu, fmi3/AresI.ssp, fmi3/AresISystem.fmu)" in err


def test_aresi_fmus_of_a_checkout_names_its_folder(capsys):
    assert main(["fmus"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("FMU folder: ") and "fmus (the checkout's fmus/); the FMI 3.0 twins" in first, first
