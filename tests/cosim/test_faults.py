"""Faulty FMUs and interrupted runs (issue 10): a hanging step, a NaN output, SIGTERM, a zip-slip FMU."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
import zipfile

import pytest

from aresi_cosim.orchestrator.cosim.master import StepTimeout
from aresi_cosim.orchestrator.cosim.ssp import write_ssp
from aresi_cosim.orchestrator.cosim.system import NonFiniteOutput, System

from . import foreign_fmus


@pytest.fixture(scope="module")
def sleeper(tmp_path_factory):
    return foreign_fmus.build("Sleeper", tmp_path_factory.mktemp("sleeper"))


def _system(tmp_path, sleeper, **params):
    return System.from_ssp(write_ssp(tmp_path / "s.ssp", "S", [("s", sleeper, params)], [], 0.0, 1.0, 0.01))


def test_a_hanging_step_ends_the_run_at_the_timeout(tmp_path, sleeper):
    with _system(tmp_path, sleeper, t_hang=0.05) as s:
        t0 = time.perf_counter()
        with pytest.raises(StepTimeout, match=r"s: fmi2DoStep at t = 0.05 s did not return within the step timeout "
                                              r"of 0.5 s") as ei:
            s.simulate(step_timeout=0.5, record={"s": ["y"]})
        assert time.perf_counter() - t0 < 5.0
    part = ei.value.partial_results
    assert part.time[-1] == pytest.approx(0.05) and part["s.y"][-1] == pytest.approx(1.04)


def test_without_a_timeout_the_same_fmu_runs_when_it_does_not_hang(tmp_path, sleeper):
    with _system(tmp_path, sleeper) as s:
        res = s.simulate(step_timeout=0.5, record={"s": ["y"]})
    assert res["s.y"][-1] == pytest.approx(1.99)


def test_a_nan_output_is_reported_with_variable_and_time_and_results_kept(tmp_path, sleeper):
    with _system(tmp_path, sleeper, t_nan=0.1) as s:
        with pytest.raises(NonFiniteOutput, match=r"s.y = nan at t = 0.1 s") as ei:
            s.simulate(record={"s": ["y"]})
    assert ei.value.partial_results.time[-1] == pytest.approx(0.09)


@pytest.mark.parametrize("backend", ["inprocess", "fmu"])
@pytest.mark.parametrize("sig, name", [(signal.SIGTERM, "interrupted by SIGTERM at t = "),
                                       (signal.SIGINT, "interrupted at t = ")])
def test_a_signal_is_reported_as_an_interrupt_and_keeps_a_valid_csv(tmp_path, sig, name, backend, fmu_dir):
    """Sent while the run steps, a signal lands (with the FMU backend, nearly always) inside an FMU's
    call; it must end the run as an interrupt at a communication point, never as a component's
    failure, with a CSV of whole rows and a summary that ends where the CSV ends."""
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "aresi_cosim", "run", "nominal", "--backend", backend,
                             "--fmu-dir", str(fmu_dir), "--stop-time", "100", "--out", str(out), "--no-plots",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        staged = list(out.glob(".incoming-*/results.csv"))  # streamed there, moved in at the end
        if staged and staged[0].stat().st_size > 200_000:
            break
        time.sleep(0.1)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    lines = err.strip().splitlines()
    assert proc.returncode == 2 and "Traceback" not in err and len(lines) == 1, err[-800:]
    assert name in lines[0] and "fatal" not in lines[0] and "fmi2" not in lines[0], lines[0]
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0][0] == "time" and len(rows) > 10
    assert all(len(r) == len(rows[0]) for r in rows)
    [float(v) for r in rows[1:] for v in r]  # every value parses
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and name in s["error"]
    assert s["stop_time_s"] == pytest.approx(float(rows[-1][0]))
    assert not list(out.glob(".incoming-*"))


def test_an_fmu_with_a_zip_slip_entry_is_refused_before_extraction(fmu_dir, tmp_path):
    from aresi_cosim.orchestrator.cosim.archive import ArchiveError
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave
    bad = tmp_path / "Evil.fmu"
    with zipfile.ZipFile(fmu_dir / "AresiRCS.fmu") as src, zipfile.ZipFile(bad, "w") as dst:
        for i in src.infolist():
            dst.writestr(i, src.read(i.filename))
        dst.writestr("../../escaped.txt", "boom")
    with pytest.raises(ArchiveError, match=r"entry '../../escaped.txt' points outside the archive"):
        FmuSlave(bad, "rcs")
    assert not (tmp_path.parent / "escaped.txt").exists()


def _aresi_dirs(tmp):
    return sorted(p.name for p in tmp.glob("aresi-*"))


def test_private_folders_are_removed_after_a_crash_and_after_a_kill(tmp_path, sleeper):
    """An exception that ends the process removes its folders (atexit); SIGKILL cannot be caught, so
    the next process to open an FMU removes the folders of processes that are gone."""
    import os
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    ssp = write_ssp(tmp_path / "s.ssp", "S", [("s", sleeper, {})], [], 0.0, 1.0, 0.01)
    env = {**os.environ, "TMPDIR": str(tmp)}
    opened = ("import sys; from aresi_cosim.orchestrator.cosim.system import System; s = System.from_ssp(sys.argv[1]); "
              "import tempfile, pathlib; print(len(list(pathlib.Path(tempfile.gettempdir()).glob('aresi-*'))), "
              "flush=True); ")
    crash = subprocess.run([sys.executable, "-c", opened + "raise RuntimeError('crash')", str(ssp)], env=env,
                           capture_output=True, text=True, timeout=60)
    assert crash.returncode == 1 and "RuntimeError: crash" in crash.stderr
    assert crash.stdout.split() == ["2"]  # the SSP's folder and the FMU's existed while it ran
    assert _aresi_dirs(tmp) == []

    proc = subprocess.Popen([sys.executable, "-c", opened + "import time; time.sleep(60)", str(ssp)], env=env,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().split() == ["2"]
    proc.kill()
    proc.wait(timeout=30)
    left = _aresi_dirs(tmp)
    assert len(left) == 2 and all(f"-{proc.pid}-" in n for n in left)
    after = subprocess.run([sys.executable, "-c", opened + "s.close()", str(ssp)], env=env, capture_output=True,
                           text=True, timeout=60)
    assert after.returncode == 0, after.stderr
    assert _aresi_dirs(tmp) == []


def _copy_with(src, dst, extra):
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for i in a.infolist():
            b.writestr(i, a.read(i.filename))
        for info, data in extra:
            b.writestr(info, data)
    return dst


@pytest.mark.parametrize("entry, message", [
    ("/etc/evil.txt", "has an absolute path"),
    ("symlink", "is a symbolic link"),
])
def test_absolute_and_symlink_entries_are_refused_before_extraction(fmu_dir, tmp_path, entry, message):
    from aresi_cosim.orchestrator.cosim.archive import ArchiveError
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave
    if entry == "symlink":
        info = zipfile.ZipInfo("resources/link")
        info.external_attr = (0o120777 << 16)  # a symbolic link, pointing outside
        extra = [(info, "/etc/passwd")]
    else:
        extra = [(zipfile.ZipInfo(entry), "boom")]
    bad = _copy_with(fmu_dir / "AresiRCS.fmu", tmp_path / "Evil.fmu", extra)
    with pytest.raises(ArchiveError, match=rf"Evil.fmu: entry .* {message}; refused"):
        FmuSlave(bad, "rcs")


def test_an_oversized_archive_is_refused_before_anything_is_written(tmp_path):
    """A zip bomb in miniature: 20 MB of zeros compress to 20 kB. With a 10 MB limit it is refused
    from the sizes the archive declares, and the destination stays empty."""
    from aresi_cosim.orchestrator.cosim.archive import ArchiveError, safe_extract
    bomb = tmp_path / "bomb.zip"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", b"<x/>")
        z.writestr("resources/zeros.bin", b"\0" * 20_000_000)
    assert bomb.stat().st_size < 100_000
    dest = tmp_path / "dest"
    dest.mkdir()
    with pytest.raises(ArchiveError, match=r"bomb.zip: more than 0.00931323 GiB uncompressed; refused"):
        safe_extract(bomb, dest, max_bytes=10_000_000)
    assert list(dest.iterdir()) == []


KINDS = ("fmu", "ssp", "mcfmus", "bench", "system", "scaling", "spec")


def test_every_kind_of_private_folder_is_swept_after_a_kill(tmp_path):
    """Each kind of temporary folder the package makes (FMU and SSP extractions, Monte Carlo worker
    FMUs, the bench, the system FMU build, the scaling benchmark, a rerun's spec, the loader's
    compile) is named aresi-KIND-PID-...: a process killed with all of them open leaves them, and the
    next process's sweep removes every one."""
    import os
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    make = ("import os, signal, tempfile; from aresi_cosim.orchestrator.cosim.archive import PrivateDir; "
            f"dirs = [PrivateDir(k) for k in {KINDS!r}]; "
            "tempfile.mkdtemp(prefix=f'aresi-loader-{os.getpid()}-'); os.kill(os.getpid(), signal.SIGKILL)")
    killed = subprocess.run([sys.executable, "-c", make], env=env, capture_output=True, text=True, timeout=60)
    assert killed.returncode == -9
    left = sorted(p.name.split("-")[1] for p in tmp.glob("aresi-*"))
    assert left == sorted([*KINDS, "loader"])
    sweep = subprocess.run([sys.executable, "-c", "from aresi_cosim.orchestrator.cosim.archive import sweep_stale; "
                            "print(len(sweep_stale()))"], env=env, capture_output=True, text=True, timeout=60)
    assert sweep.stdout.strip() == str(len(KINDS) + 1) and not list(tmp.glob("aresi-*"))


def test_the_package_makes_temporary_folders_only_by_the_swept_convention():
    """A new tempfile call elsewhere would make folders that no sweep knows."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    allowed = {"orchestrator/cosim/archive.py", "fmus/loader/__init__.py"}
    found = []
    for p in [*root.glob("orchestrator/**/*.py"), *root.glob("fmus/**/*.py"), *root.glob("analysis/**/*.py"),
              *root.glob("components/**/*.py")]:
        rel = str(p.relative_to(root))
        if rel not in allowed and re.search(r"\btempfile\.(mkdtemp|TemporaryDirectory|NamedTemporaryFile|mkstemp)",
                                            p.read_text()):
            found.append(rel)
    assert found == []
    assert 'prefix=f"aresi-loader-{os.getpid()}-"' in (root / "fmus/loader/__init__.py").read_text()
