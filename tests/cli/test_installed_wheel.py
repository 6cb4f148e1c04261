"""The wheel as a user installs it: built from the checkout's files, it holds one top-level
package, and from a new venv and another folder the swap by name, the shipped spec by name and
`aresi fmus` work (the FMUs built into the per-user cache)."""

import json
import os
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs the git checkout, to copy the files it holds")
    tmp = tmp_path_factory.mktemp("wheel")
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split("\n")
    src = tmp / "src"
    for rel in filter(None, files):
        p = ROOT / rel
        if p.is_symlink():  # src/aresi_cosim's links to the folders, as git holds them
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            (src / rel).symlink_to(os.readlink(p))
        elif p.is_file() and not rel.endswith((".fmu", ".ssp")):
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(p, src / rel)
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", ".", "-w", str(tmp / "dist")],
                          cwd=src, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    wheel = next((tmp / "dist").glob("aresi_cosim-*.whl"))
    venv = tmp / "venv"
    # the venv sees the packages of the environment the suite runs in (numpy, fmpy, Dask ...: a venv's,
    # a conda env's or the system's) and installs only the wheel. `--system-site-packages` would not do:
    # from a venv it shows the base interpreter's packages, not the venv's.
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    _see_our_packages(venv)
    done = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp / "cache")}
    env.pop("PYTHONPATH", None)
    return {"wheel": wheel, "venv": venv, "cwd": elsewhere, "env": env, "cache": tmp / "cache"}


def _see_our_packages(venv: Path) -> None:
    """List this environment's package folders in a .pth file of the venv, after its own: the wheel
    installed there wins over anything of the same name here. Plain path lines only: this
    environment's own .pth files (an editable install of the checkout among them) are not run."""
    ours = [*site.getsitepackages(), *([site.getusersitepackages()] if site.ENABLE_USER_SITE else [])]
    target = subprocess.run([str(venv / "bin" / "python"), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                            capture_output=True, text=True, check=True).stdout.strip()
    lines = [p for p in ours if Path(p).is_dir() and Path(p).resolve() != Path(target).resolve()]
    (Path(target) / "_suite_environment.pth").write_text("".join(f"{p}\n" for p in lines))


def aresi(inst, *argv, timeout=600):
    return subprocess.run([str(inst["venv"] / "bin" / "aresi"), *argv], cwd=inst["cwd"], env=inst["env"],
                          capture_output=True, text=True, timeout=timeout)


def test_the_wheel_installs_exactly_one_top_level_package(installed):
    with zipfile.ZipFile(installed["wheel"]) as z:
        names = z.namelist()
        top = {n.split("/")[0] for n in names if ".dist-info/" not in n}
        level = next(n for n in names if n.endswith(".dist-info/top_level.txt"))
        assert z.read(level).decode().split() == ["aresi_cosim"]
    assert top == {"aresi_cosim"}
    where = subprocess.run([str(installed["venv"] / "bin" / "python"), "-c",
                            "import aresi_cosim.components.vehicle as v, aresi_cosim.orchestrator.cli as c;"
                            "print(v.__file__); print(c.__file__)"],
                           cwd=installed["cwd"], env=installed["env"], capture_output=True, text=True, check=True)
    for line in where.stdout.split():
        assert line.startswith(str(installed["venv"])), line  # the wheel's files, not the checkout's


def test_from_another_folder_the_fmus_are_listed_swapped_by_name_and_a_spec_found_by_name(installed):
    listed = aresi(installed, "fmus")
    assert listed.returncode == 0, listed.stderr
    first = listed.stdout.splitlines()[0]
    assert first.startswith(f"FMU folder: {installed['cache']}/aresi-cosim/fmus/") and "per-user cache" in first, first
    # nothing built yet: the hint counts the FMUs and the system files, and names the command for all
    assert listed.stderr.strip().splitlines()[-1] == (
        "8 FMUs not current (AresiVehicle, AresiGuidance, AresiController, AresiRCS, AresiFlex, "
        "AresiRollDriftController, AresiRCSPulsed, AresiRCSDegraded) and 4 system files missing (AresI.ssp, "
        "AresISystem.fmu, fmi3/AresI.ssp, fmi3/AresISystem.fmu): the FMUs are built on first use; `aresi build` "
        "builds them all, the system files with the FMUs"), listed.stderr
    ran = aresi(installed, "run", "nominal", "--set", "rcs=AresiRCSDegraded", "--stop-time", "0.5", "--no-plots",
                "--out", "swapped")
    assert ran.returncode == 0, ran.stderr[-2000:]
    summary = json.loads((installed["cwd"] / "swapped" / "summary.json").read_text())
    assert summary["variant"]["swaps"]["rcs"]["file"] == "AresiRCSDegraded.fmu"
    assert summary["components"]["rcs"]["file"] == "AresiRCSDegraded.fmu"
    listed = aresi(installed, "fmus", "--json")
    states = {f["name"]: f["state"] for f in json.loads(listed.stdout)["fmus"]}
    assert {states[n] for n in ("AresiVehicle", "AresiGuidance", "AresiController", "AresiFlex",
                                "AresiRCSDegraded")} == {"current"}
    campaign = aresi(installed, "montecarlo", "table34", "--runs", "2", "--workers", "1", "--out", "mc", "--quiet")
    assert campaign.returncode == 0, campaign.stderr[-2000:]
    stats = json.loads((installed["cwd"] / "mc" / "statistics.json").read_text())
    assert stats["runs"] == 2 and stats["failed"] == 0
    misspelt = aresi(installed, "montecarlo", "table43", "--runs", "2", "--out", "mc2")
    assert misspelt.returncode == 2
    assert misspelt.stderr.strip().splitlines()[-1].startswith(
        "aresi: error: 'table43': no shipped dispersion spec of that name (did you mean 'table34'?)")
    assert not (installed["cwd"] / "mc2").exists()


def test_static_tools_find_every_module_in_the_installed_wheel(installed, tmp_path):
    """mypy and jedi, given the venv's interpreter, find each module of ours in the wheel's files."""
    from tests.test_static_tools import mypy_resolves, our_modules, probe
    jedi = pytest.importorskip("jedi")
    pytest.importorskip("mypy")
    python = str(installed["venv"] / "bin" / "python")
    script = probe(tmp_path)
    done = mypy_resolves(script, python, installed["cwd"])
    assert done.returncode == 0 and "Success" in done.stdout, done.stdout[-3000:]
    code = jedi.Script(path=str(script), environment=jedi.create_environment(python, safe=False))
    elsewhere = []
    for line, name in enumerate(our_modules(), start=1):
        found = code.goto(line, len("import ") + len(name) - 1, follow_imports=True)
        where = [str(d.module_path) for d in found if d.module_path]
        if not where or not where[0].startswith(str(installed["venv"])):
            elsewhere.append((name, where))
    assert not elsewhere, elsewhere[:5]
