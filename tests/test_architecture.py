"""The layers of docs/architecture.md, as import contracts (pyproject.toml, [tool.importlinter]):
components import no FMI, engine, application or analysis; the FMU wrappers and their build import
no engine or application; the engine (orchestrator.cosim) imports no model, wrapper, analysis or
application code; the analyses import no orchestrator code; no package's modules import each other
in a circle. Each check runs `lint-imports` in a process of its own, on the tree it is given."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = ("import sys\nfrom importlinter.cli import lint_imports\n"
        "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True))\n")

pytest.importorskip("importlinter")


def lint(tree: Path):
    return subprocess.run([sys.executable, "-c", LINT], cwd=tree, capture_output=True, text=True, timeout=300,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tree)})


def test_the_import_contracts_are_kept():
    done = lint(ROOT)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "6 kept, 0 broken" in done.stdout


def test_a_broken_layer_is_caught(tmp_path):
    """The control: the same contracts over a copy of the tree in which the engine imports a model."""
    for top in ("components", "fmus", "analysis", "orchestrator"):
        shutil.copytree(ROOT / top, tmp_path / top, ignore=shutil.ignore_patterns("__pycache__", "*.fmu", "*.ssp"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    master = tmp_path / "orchestrator" / "cosim" / "master.py"
    master.write_text(master.read_text() + "\nfrom components.common import quaternion  # noqa: E402,F401\n")
    done = lint(tmp_path)
    assert done.returncode != 0
    assert "orchestrator.cosim.master -> components.common.quaternion" in done.stdout, done.stdout[-3000:]
