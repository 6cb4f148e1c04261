"""The layers of docs/architecture.md, as import contracts (pyproject.toml, [tool.importlinter]):
components import no FMI, engine, application or analysis; the FMU wrappers and their build import
no engine or application; the engine (orchestrator.cosim) imports no model, wrapper, analysis or
application code; the analyses import no orchestrator code; the command line imports the application
and the engine only; no package's modules import each other in a circle. Each check runs `lint-imports` in a process of its own, on the tree it is given."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = ("import sys\nfrom importlinter.cli import lint_imports\n"
        "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True))\n")

pytest.importorskip("importlinter")


FOLDERS = ("components", "fmus", "analysis", "orchestrator")


def package_tree(tmp: Path) -> Path:
    """A copy of the import package to be edited: src/aresi_cosim/ with the repository's folders in it
    (as a wheel lays it out)."""
    pkg = tmp / "aresi_cosim"
    pkg.mkdir()
    shutil.copy(ROOT / "src" / "aresi_cosim" / "__init__.py", pkg / "__init__.py")
    for top in FOLDERS:
        shutil.copytree(ROOT / top, pkg / top, ignore=shutil.ignore_patterns("__pycache__", "*.fmu", "*.ssp"))
    shutil.copy(ROOT / "pyproject.toml", tmp / "pyproject.toml")
    return tmp


def lint(tree: Path, path: Path | None = None):
    """lint-imports with the pyproject.toml of `tree`, the package found on `path` (default: tree)."""
    return subprocess.run([sys.executable, "-c", LINT], cwd=tree, capture_output=True, text=True, timeout=300,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(path or tree), "COLUMNS": "400"})


def test_the_import_contracts_are_kept():
    done = lint(ROOT, ROOT / "src")  # the package as the checkout lays it out: src/aresi_cosim and its links
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "8 kept, 0 broken" in done.stdout


@pytest.mark.parametrize("module, imported", [
    ("orchestrator/cosim/master.py", "aresi_cosim.components.common.quaternion"),
    ("orchestrator/cli/runs.py", "aresi_cosim.analysis.loci"),
], ids=["engine-imports-a-model", "command-line-imports-an-analysis"])
def test_a_broken_layer_is_caught(tmp_path, module, imported):
    """The control: the same contracts over a copy of the tree in which one layer reaches past another."""
    tree = package_tree(tmp_path)
    path = tree / "aresi_cosim" / module
    pkg, _, name = imported.rpartition(".")
    path.write_text(path.read_text() + f"\nfrom {pkg} import {name}  # noqa: E402,F401\n")
    done = lint(tree)
    assert done.returncode != 0
    importer = "aresi_cosim." + module.removesuffix(".py").replace("/", ".")
    assert f"{importer} -> {imported}" in done.stdout, done.stdout[-3000:]


def test_every_import_of_ours_names_the_one_package():
    """A bare `import components` would load our files a second time under another name (the
    checkout's folders are on sys.path when run from it), and would fail from a wheel."""
    # at a line's start, or inside a string of code run by `python -c`
    bare = re.compile(r"(?:^\s*|[\"';]\s*)(from|import) (components|fmus|analysis|orchestrator)[.\s]", re.MULTILINE)
    found = [f"{p.relative_to(ROOT)}: {m.group(0).strip()}"
             for top in (*FOLDERS, "tests", "tools", "examples", "src")
             for p in sorted((ROOT / top).rglob("*.py")) if "__pycache__" not in p.parts
             for m in bare.finditer(p.read_text(encoding="utf-8"))]
    assert not found, found
