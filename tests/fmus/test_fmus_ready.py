"""FMUs built where a user can write, on first use: fmus/ of a checkout, else a per-user cache folder
named by the sources' digest, or the folder given; what is missing or was built from other sources
is built, with one line saying so, and nothing else is touched."""

from __future__ import annotations

import re
import zipfile

import pytest

from aresi_cosim.fmus import build as fmu_build
from aresi_cosim.fmus.build import default_fmu_dir
from aresi_cosim.orchestrator.aresi import fmu_specs, fmus_ready

NAMES = [spec.fmu_name for spec in fmu_specs()]


def test_missing_fmus_are_built_once_and_then_left_alone(tmp_path, capsys):
    d = tmp_path / "fmus"
    assert fmus_ready(d) == d
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"building {len(NAMES)} FMU(s) into {d}"), err
    assert sorted(p.stem for p in d.glob("*.fmu")) == sorted(NAMES)
    stamps = {p.name: p.stat().st_mtime_ns for p in d.glob("*.fmu")}
    fmus_ready(d)
    assert capsys.readouterr().err == ""
    assert {p.name: p.stat().st_mtime_ns for p in d.glob("*.fmu")} == stamps


def _other_sources(src_fmu, dest):
    """An FMU as a build from other sources made it: another GUID."""
    with zipfile.ZipFile(src_fmu) as src, zipfile.ZipFile(dest, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb'guid="[^"]*"', b'guid="{00000000-0000-0000-0000-000000000001}"', data)
            dst.writestr(item, data)


def _as_built_here(d, fmu_dir):
    """The FMUs in d as a build into d wrote them: each file and the marker that proves it."""
    (d / "fmi3").mkdir(parents=True)
    for n in NAMES:
        for rel in (f"{n}.fmu", f"fmi3/{n}.fmu"):  # each FMU and its FMI 3.0 twin
            (d / rel).write_bytes((fmu_dir / rel).read_bytes())
            fmu_build.record(d / rel)


def test_an_fmu_from_other_sources_is_rebuilt_alone(fmu_dir, tmp_path, capsys):
    d = tmp_path / "fmus"
    _as_built_here(d, fmu_dir)
    other = d / "AresiRCS.fmu"
    _other_sources(fmu_dir / "AresiRCS.fmu", other)
    fmu_build.record(other)  # built here by an earlier version
    before = {n: (d / f"{n}.fmu").stat().st_mtime_ns for n in NAMES if n != "AresiRCS"}
    fmus_ready(d)
    err = capsys.readouterr().err
    assert "building 1 FMU(s)" in err and err.strip().endswith(": AresiRCS"), err
    assert fmu_build.stale_specs(d, fmu_specs()) == []
    assert {n: (d / f"{n}.fmu").stat().st_mtime_ns for n in before} == before


def test_an_installed_package_keeps_its_fmus_in_the_user_cache(monkeypatch, tmp_path):
    """Outside a checkout (no build_fmus.py beside the package) site-packages is not the place: the
    FMUs go to the user's cache, in a folder named by the sources' digest."""
    monkeypatch.setattr(fmu_build, "ROOT", tmp_path / "site-packages")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    d = default_fmu_dir()
    assert d.parent == tmp_path / "cache" / "aresi-cosim" / "fmus"
    assert re.fullmatch(r"[0-9a-f]{16}", d.name)


def test_in_a_checkout_the_fmus_go_to_its_fmus_folder():
    assert default_fmu_dir() == fmu_build.ROOT / "fmus"


def test_a_file_given_as_the_fmu_folder_is_refused(tmp_path):
    f = tmp_path / "f.txt"
    f.write_text("x")
    with pytest.raises(ValueError, match=r"f\.txt: not a folder"):
        fmus_ready(f)


def test_two_processes_starting_on_a_fresh_folder_build_it_once(tmp_path):
    """Two runs started at once on a fresh folder: one builds while the other waits for it, then finds
    the FMU current; both go on, and the FMU is a whole archive."""
    import subprocess
    import sys
    d = tmp_path / "fmus"
    code = f"from aresi_cosim.orchestrator.aresi import fmus_ready; fmus_ready({str(d)!r}, {{'AresiRCS'}})"
    procs = [subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errs = [p.communicate(timeout=300)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert sum("building 1 FMU(s)" in e for e in errs) == 1, errs
    with zipfile.ZipFile(d / "AresiRCS.fmu") as z:
        assert z.testzip() is None and "modelDescription.xml" in z.namelist()
    assert fmu_build.stale_specs(d, [s for s in fmu_specs() if s.fmu_name == "AresiRCS"]) == []
    assert not list(d.glob("*.part")) and not list(d.glob(".*.part"))


def test_the_users_own_file_of_an_fmus_name_is_never_replaced(fmu_dir, tmp_path):
    """A file named as one of the FMUs that the build did not write into the folder (the user's own
    FMU, or ours copied in and then edited) is refused by name, and nothing in the folder changes."""
    d = tmp_path / "fmus"
    _as_built_here(d, fmu_dir)
    mine = d / "AresiRCS.fmu"
    _other_sources(fmu_dir / "AresiRCS.fmu", mine)  # stale, so the build would replace it: not proven ours
    before = {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()}
    with pytest.raises(fmu_build.FmuBuildError, match=r"AresiRCS\.fmu: there already, and not a file the build "
                                                      r"wrote into this folder \(or changed since\); move it away"):
        fmus_ready(d)
    assert {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()} == before


def test_a_read_only_fmu_folder_is_said_in_one_line(tmp_path, capsys, monkeypatch):
    """`aresi build` into a folder it cannot write: one line naming the folder, exit 2, before any
    work. (Run as root, which writes anywhere, the folder's refusal is made by the file system's
    call itself.)"""
    import os
    from pathlib import Path

    from aresi_cosim.orchestrator.cli import main
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    if os.access(d, os.W_OK):
        real = Path.write_bytes

        def refused(self, data):
            if self.parent == d:
                raise PermissionError(13, "Permission denied", str(self))
            return real(self, data)
        monkeypatch.setattr(Path, "write_bytes", refused)
    try:
        assert main(["build", "--out", str(d), "--quiet"]) == 2
    finally:
        d.chmod(0o755)
    err = capsys.readouterr().err
    assert re.fullmatch(r"aresi: error: .*ro: the FMU folder cannot be written \(Permission denied\).*\n", err), err
    assert not list(d.iterdir()) or [p.name for p in d.iterdir()] == [fmu_build.OWNED]


def test_another_pythonfmu_than_the_build_was_written_against_is_refused_in_one_line(monkeypatch, tmp_path, capsys):
    """What the loader and the stub assume of pythonfmu was read off 0.7.0 (fmus/pythonfmu_export.py):
    another version is refused before anything is built."""
    import pythonfmu

    from aresi_cosim.orchestrator.cli import main
    monkeypatch.setattr(pythonfmu, "__version__", "0.8.1")
    assert main(["build", "--out", str(tmp_path / "f"), "--quiet"]) == 2
    line = capsys.readouterr().err.strip()
    assert line == ("aresi: error: pythonfmu 0.8.1 is installed; the FMUs are built against pythonfmu 0.7.x "
                    "(python3 -m pip install -e . installs it)"), line
    assert not list((tmp_path / "f").glob("*.fmu"))
