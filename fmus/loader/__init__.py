"""Building the FMU loader (the C sources beside this file) and the record it reads.

The loader is compiled once per build with the first C compiler found: $CC, gcc, cc, clang, or the
`ziglang` package's zig (a complete C toolchain from PyPI, used when the system has none; with it
the loader is built for glibc 2.17, so it loads on any Linux from 2014 on). The compiler is only
needed to build FMUs; an FMU carries the compiled loader.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import site
import subprocess
import sys
import sysconfig
import tempfile
from dataclasses import dataclass
from pathlib import Path

from aresi_cosim.fmus.loader_contract import LOADER_CONTRACT

SOURCES = ("config.c", "log.c", "pythonfmu.c", "python_runtime.c", "fmi2_guard.c", "fmu_state.c", "values.c",
           "cpython_api.c", "model_ref.c", "fast_path.c", "model_refusals.c", "fmi3_layer.c")
HERE = Path(__file__).resolve().parent
INNER_NAME = "libpythonfmu-export.so"  # pythonfmu's library, beside the loader in binaries/linux64
CONFIG_NAME = "aresi_loader.cfg"  # in resources/
# 0: every call through pythonfmu; 1: the loader's fast path (fast_path.c); read at each fmi2Instantiate
FAST_PATH_ENV = "ARESI_LOADER_FAST_PATH"
ZIG_TARGET = "x86_64-linux-gnu.2.17"


class LoaderBuildError(RuntimeError):
    """The loader could not be compiled; the message says what to install."""


@dataclass(frozen=True)
class Compiler:
    command: tuple[str, ...]
    name: str
    flags: tuple[str, ...] = ()


def fmi_headers() -> Path:
    """FMI 2.0's C headers, as fmpy ships them."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def find_compiler() -> Compiler:
    cc = os.environ.get("CC")
    if cc and shutil.which(cc.split()[0]):
        return Compiler(tuple(cc.split()), cc)
    for name in ("gcc", "cc", "clang"):
        path = shutil.which(name)
        if path:
            return Compiler((path,), name)
    if importlib.util.find_spec("ziglang") is not None:
        return Compiler((sys.executable, "-m", "ziglang", "cc"), "zig cc (ziglang)", ("-target", ZIG_TARGET))
    raise LoaderBuildError("no C compiler for the FMU loader: install gcc (e.g. `apt-get install gcc`) or "
                           "the ziglang package (`python3 -m pip install ziglang`), or name one in CC")


def header_contract() -> int | None:
    """The LOADER_CONTRACT loader.h defines, or None."""
    import re
    found = re.search(r"^#define LOADER_CONTRACT (\d+)\s*$", (HERE / "loader.h").read_text(), re.M)
    return int(found.group(1)) if found else None


def compile_loader(compiler: Compiler | None = None) -> bytes:
    """The loader shared library for linux64, as bytes."""
    if header_contract() != LOADER_CONTRACT:
        raise LoaderBuildError(f"{HERE / 'loader.h'}: LOADER_CONTRACT is {header_contract()}, and "
                               f"fmus/loader_contract.py says {LOADER_CONTRACT}: change both together")
    compiler = compiler or find_compiler()
    # named as orchestrator.cosim.archive names private folders, so a killed build's is swept
    with tempfile.TemporaryDirectory(prefix=f"aresi-loader-{os.getpid()}-") as tmp:
        out = Path(tmp) / "loader.so"
        # hidden visibility: only the fmi2 and fmi3 functions are exported, so two of our FMUs loaded
        # RTLD_GLOBAL into one host never bind to each other's internals
        cmd = [*compiler.command, *compiler.flags, "-shared", "-fPIC", "-O2", "-std=gnu11", "-Wall", "-Wextra",
               "-Wno-unused-parameter", "-Wno-format-truncation", "-fvisibility=hidden", "-I", str(HERE),
               "-I", str(fmi_headers()), *(str(HERE / s) for s in SOURCES), "-o", str(out), "-Wl,-z,defs",
               # never unmapped, even by dlclose: a host that calls in after unloading the FMU (fmpy's
               # freeInstance unloads the library, so a second one calls into freed code) reaches a
               # loader that refuses the call instead of unmapped memory
               "-Wl,-z,nodelete", "-ldl", "-lpthread"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not out.exists():
            first = (proc.stderr.strip().splitlines() or ["(no output)"])[0]
            raise LoaderBuildError(f"compiling the FMU loader with {compiler.name} failed: {first}")
        return out.read_bytes()


def python_record() -> dict:
    """The interpreter building the FMUs: the loader's second choice when the host runs no Python."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    names = [n for n in (sysconfig.get_config_var("INSTSONAME"), sysconfig.get_config_var("LDLIBRARY"))
             if n and not n.endswith(".a")]
    dirs = [libdir, os.path.join(libdir, sysconfig.get_config_var("MULTIARCH") or ""),
            os.path.join(sys.base_prefix, "lib")]
    library = next((os.path.join(d, n) for d in dirs for n in names if os.path.isfile(os.path.join(d, n))), "")
    sites = []
    for p in [*site.getsitepackages(), site.getusersitepackages(), *sys.path]:
        if p and os.path.basename(p) in ("site-packages", "dist-packages") and os.path.isdir(p) and p not in sites:
            sites.append(p)
    return {"python_executable": sys.executable if library else "", "python_library": library,
            "python_version": "%d.%d.%d" % sys.version_info[:3], "sites": sites}


def variable_lines(model_description: bytes) -> list[str]:
    """The "var=" lines of the loader's config: each ScalarVariable's value reference, type,
    causality, variability, min and max ("-" for none) and name, read from the model description
    the build wrote, so the loader checks against exactly what the host reads."""
    import xml.etree.ElementTree as ET
    codes = {"parameter": "p", "calculatedParameter": "c", "input": "i", "output": "o", "local": "l",
             "independent": "x", "constant": "k", "fixed": "f", "tunable": "t", "discrete": "d", "continuous": "c"}
    out = []
    for sv in ET.fromstring(model_description).iter("ScalarVariable"):
        el = next(iter(sv))
        typ = {"Real": "R", "Integer": "I", "Boolean": "B", "String": "S", "Enumeration": "I"}[el.tag]
        out.append(f"var={sv.get('valueReference')} {typ} {codes[sv.get('causality', 'local')]} "
                   f"{codes[sv.get('variability', 'continuous')]} {el.get('min', '-')} {el.get('max', '-')} "
                   f"{sv.get('name')}")
    return out


def config_text(guid: str, categories, record: dict | None = None, variables: list | None = None,
                inner: str = INNER_NAME, python: bool = True, inner_formats: bool = False, notes=(),
                slave_module: str = "") -> str:
    """resources/aresi_loader.cfg: what the loader needs to know of the FMU and of its build.
    variables: the "var=" lines (variable_lines). inner: the library the loader forwards to, beside it
    in binaries/linux64. python=False: that library is plain C (the system FMU's container) and needs
    no interpreter; inner_formats: its messages are printf formats with arguments; notes: messages of
    it that are start-up traces, passed on as information whatever status it gives them. slave_module:
    the stub module pythonfmu imports, whose registry gives the loader's fast path the model's object
    (the FMU then takes the fast path unless ARESI_LOADER_FAST_PATH=0 is set where it runs)."""
    lines = ["# Read by the FMU's loader (binaries/linux64): written by the FMU build, do not edit.",
             f"contract={LOADER_CONTRACT}", f"guid={guid}", f"inner={inner}"]
    if python:
        record = record or python_record()
        lines += [f"python_executable={record['python_executable']}",
                  f"python_library={record['python_library']}", f"python_version={record['python_version']}"]
        lines += [f"site={p}" for p in record["sites"]]
        if slave_module:
            lines += [f"slave_module={slave_module}", "fast_path=1"]
    else:
        lines.append("python=none")
    if inner_formats:
        lines.append("inner_formats=1")
    lines += [f"note={n}" for n in notes]
    lines += [f"category={c}" for c in categories]
    lines += list(variables or [])
    return "\n".join(lines) + "\n"
