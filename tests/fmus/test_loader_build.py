"""Building the FMU loader: with the system's C compiler, or, where the system has none, with the
ziglang package's toolchain; and the C library versions each binary of an FMU needs, as
docs/fmu_loader.md states them."""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile

import pytest

from aresi_cosim.fmus import loader
from aresi_cosim.fmus.loader import INNER_NAME, LoaderBuildError

from .c_host import compile_host, run_host, unpack


def needed_versions(path) -> dict:
    """The highest version of each versioned symbol family (GLIBC, GLIBCXX, CXXABI) a binary needs."""
    out = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True, check=True).stdout
    best = {}
    for family, version in re.findall(r"\b(GLIBC|GLIBCXX|CXXABI)_([0-9.]+)\b", out):
        v = tuple(int(x) for x in version.split("."))
        best[family] = max(best.get(family, v), v)
    return {k: ".".join(map(str, v)) for k, v in best.items()}


def no_system_compiler(monkeypatch):
    real = shutil.which
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(loader.shutil, "which", lambda name: None if name in ("gcc", "cc", "clang") else real(name))


def test_without_a_system_compiler_the_build_says_what_to_install(monkeypatch):
    no_system_compiler(monkeypatch)
    monkeypatch.setattr(loader.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(LoaderBuildError, match=r"no C compiler for the FMU loader: install gcc .* or the ziglang "
                                               r"package \(`python3 -m pip install ziglang`\)"):
        loader.find_compiler()


def test_a_loader_h_of_another_contract_than_the_python_side_is_not_built(monkeypatch):
    """loader.h and fmus/loader_contract.py number the contract together: a change on one side only is
    refused before anything is compiled."""
    monkeypatch.setattr(loader, "LOADER_CONTRACT", loader.header_contract() + 1)
    monkeypatch.setattr(loader, "find_compiler", lambda: pytest.fail("compiled"))
    with pytest.raises(LoaderBuildError, match=r"loader\.h: LOADER_CONTRACT is 1, and fmus/loader_contract\.py says "
                                               r"2: change both together"):
        loader.compile_loader()


@pytest.mark.skipif(shutil.which("objdump") is None, reason="objdump (binutils) is not installed")
def test_with_only_ziglang_the_loader_is_built_for_glibc_2_17_and_runs(monkeypatch, fmu_dir, tmp_path):
    pytest.importorskip("ziglang")
    no_system_compiler(monkeypatch)
    compiler = loader.find_compiler()
    assert compiler.name == "zig cc (ziglang)"
    so = tmp_path / "loader.so"
    so.write_bytes(loader.compile_loader(compiler))
    assert needed_versions(so) == {"GLIBC": "2.17"}
    u = unpack(fmu_dir / "AresiRCS.fmu", tmp_path / "rcs")
    shutil.copy(so, u.dir / "binaries" / "linux64" / f"{u.id}.so")
    monkeypatch.undo()  # the C host itself is built with whatever compiler there is
    run = run_host(compile_host(tmp_path), [f"load 0 {u.dir} {u.id}", f"inst 0 r {u.guid} 0", "setup 0 0",
                                            "enter 0", "exit 0", "step 0 0 0.01", "free 0"], tmp_path)
    assert run.returncode == 0 and run.calls("step") == ["0"], run.lines


@pytest.mark.skipif(shutil.which("objdump") is None, reason="objdump (binutils) is not installed")
def test_the_c_library_versions_each_binary_needs_are_those_the_docs_state(fmu_dir, tmp_path):
    """pythonfmu's library is the binding constraint of every FMU; the container's runtime needs less."""
    with zipfile.ZipFile(fmu_dir / "AresiRCS.fmu") as zf:
        (tmp_path / INNER_NAME).write_bytes(zf.read(f"binaries/linux64/{INNER_NAME}"))
    with zipfile.ZipFile(fmu_dir / "AresISystem.fmu") as zf:
        (tmp_path / "AresISystem.so").write_bytes(zf.read("binaries/linux64/AresISystem.so"))
    assert needed_versions(tmp_path / INNER_NAME) == {"GLIBC": "2.32", "GLIBCXX": "3.4.30", "CXXABI": "1.3.9"}
    assert needed_versions(tmp_path / "AresISystem.so") == {"GLIBC": "2.34"}
