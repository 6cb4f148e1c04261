"""The code as static tools see it: every module of aresi_cosim resolves for mypy and jedi through
the install (src/ on sys.path, no import hook), and the engine type-checks. The wheel's install is
checked by tests/cli/test_installed_wheel.py."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("components", "fmus", "analysis", "orchestrator")


def our_modules() -> list[str]:
    """Every module and package of the four folders, by its name in aresi_cosim."""
    names = []
    for top in FOLDERS:
        for p in sorted((ROOT / top).rglob("*.py")):
            if "__pycache__" in p.parts:
                continue
            parts = p.relative_to(ROOT).with_suffix("").parts
            names.append(".".join(("aresi_cosim", *(parts[:-1] if parts[-1] == "__init__" else parts))))
    return names


def probe(tmp_path: Path) -> Path:
    """A user's script importing every module of ours, one line each."""
    path = tmp_path / "uses_everything.py"
    path.write_text("".join(f"import {m}\n" for m in our_modules()))
    return path


def mypy_resolves(script: Path, python: str, cwd: Path) -> subprocess.CompletedProcess:
    """mypy as a user runs it on a script of their own, with the interpreter the package is installed in:
    follow-imports=skip, so that only finding each module is asked."""
    return subprocess.run([sys.executable, "-m", "mypy", "--python-executable", python, "--follow-imports=skip",
                           "--no-incremental", "--config-file", "/dev/null", str(script)],
                          cwd=cwd, capture_output=True, text=True, timeout=300)


def test_every_module_of_ours_is_found_by_mypy(tmp_path):
    pytest.importorskip("mypy")
    assert len(our_modules()) > 100
    done = mypy_resolves(probe(tmp_path), sys.executable, tmp_path)
    assert done.returncode == 0 and "Success" in done.stdout, done.stdout[-3000:]


def test_every_module_of_ours_is_found_by_jedi_in_the_checkout(tmp_path):
    """Go-to-definition, as an editor asks it, lands in the checkout's own file of each module."""
    jedi = pytest.importorskip("jedi")
    script = probe(tmp_path)
    env = jedi.create_environment(sys.executable, safe=False)
    code = jedi.Script(path=str(script), environment=env)
    missing = []
    for line, name in enumerate(our_modules(), start=1):
        found = code.goto(line, len("import ") + len(name) - 1, follow_imports=True)
        where = [Path(d.module_path).resolve() for d in found if d.module_path]
        if not where or not str(where[0]).startswith(str(ROOT)):
            missing.append(name)
    assert not missing, missing


@pytest.mark.slow
def test_the_engine_type_checks():
    """mypy over orchestrator/cosim, as pyproject.toml's [tool.mypy] sets it (what `python3 -m mypy`
    runs from the root)."""
    pytest.importorskip("mypy")
    done = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-4000:]
    assert "Success: no issues found" in done.stdout
