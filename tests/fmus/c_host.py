"""The C hosts of tests/fmus/hosts (fmi2_host.c, fmi3_host.c): compiled once per test session, run on
unpacked FMUs.

Each is a plain C program with no Python in it; run with an empty environment it is what a C/C++
tool sees of our FMUs. Both read one script language, so that a case written for one runs on the
other's FMUs (the FMI 3.0 host keeps `setup`'s times for its `enter`, FMI 3.0 having no
fmi2SetupExperiment); Host says which version a compiled host speaks.
"""

from __future__ import annotations

import os
import re
import subprocess
import zipfile
from dataclasses import dataclass
from pathlib import Path

from aresi_cosim.fmus.loader import find_compiler, fmi_headers

SOURCE = Path(__file__).parent / "hosts" / "fmi2_host.c"


def find_python(version: str) -> str | None:
    """A real CPython X.Y executable (not a pyenv shim, which needs pyenv's environment)."""
    import glob
    import shutil

    exe = shutil.which(f"python{version}")
    if exe and "/shims/" not in exe:
        return exe
    root = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv"))
    found = sorted(glob.glob(str(root / "versions" / f"{version}.*" / "bin" / f"python{version}")))
    return found[-1] if found else None


def compile_host(out: Path, fmi: int = 2) -> Path:
    """The host of FMI 2.0 (hosts/fmi2_host.c) or FMI 3.0 (hosts/fmi3_host.c), compiled into out/."""
    compiler = find_compiler()
    exe = out / f"fmi{fmi}_host"
    source = SOURCE.with_name(f"fmi{fmi}_host.c")
    subprocess.run([*compiler.command, *compiler.flags, "-O1", "-Wall", "-Wextra", "-Wno-unused-parameter", "-I",
                    str(fmi_headers()), str(source), "-o", str(exe), "-ldl", "-lm"], check=True, capture_output=True)
    return exe


# The call an FMI 3.0 host makes where the FMI 2.0 host makes the first, and the other words the two
# versions say differently: a case's expected message, written in FMI 2.0's terms, in the FMI 3.0 host's.
FMI3_TERMS = [
    ("fmi2Instantiate", "fmi3InstantiateCoSimulation"), ("fmi2FreeInstance", "fmi3FreeInstance"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"), ("fmi2Terminate", "fmi3Terminate"),
    ("fmi2Reset", "fmi3Reset"), ("fmi2GetReal", "fmi3GetFloat64"), ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"), ("fmi2SetInteger", "fmi3SetInt32"), ("fmi2SetString", "fmi3SetString"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"), ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"), ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"), ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2SetDebugLogging", "fmi3SetDebugLogging"), ("FMI 2.0", "FMI 3.0"), ("GUID", "instantiation token"),
    ("no Real variable", "no Float64 variable"), ("no Integer variable", "no Int32 variable"),
]


@dataclass(frozen=True)
class Host:
    """A compiled C host and the FMI version it speaks."""
    exe: Path
    fmi: int

    def fmu(self, fmu_dir: Path, name: str) -> Path:
        """The FMU of that name of this host's version: the FMI 3.0 twins are in fmu_dir/fmi3."""
        return fmu_dir / f"{name}.fmu" if self.fmi == 2 else fmu_dir / "fmi3" / f"{name}.fmu"

    def says(self, text: str) -> str:
        """A message (or pattern) written in FMI 2.0's terms, in this host's."""
        if self.fmi == 2:
            return text
        for old, new in FMI3_TERMS:
            text = re.sub(rf"{old}(?![A-Za-z0-9])", new, text)
        return text

    def __str__(self) -> str:
        return str(self.exe)


@dataclass
class Unpacked:
    dir: Path
    id: str
    guid: str
    vr: dict  # name -> value reference
    outputs: list  # names of the outputs, in value-reference order


def unpack(fmu: Path, dest: Path) -> Unpacked:
    from fmpy import read_model_description

    dest.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    for platform in ("linux64", "x86_64-linux"):  # FMI 2.0's folder, FMI 3.0's
        for p in (dest / "binaries" / platform).glob("*"):
            p.chmod(0o755)
    md = read_model_description(str(dest / "modelDescription.xml"))
    return Unpacked(dest, md.coSimulation.modelIdentifier, md.guid,
                    {v.name: v.valueReference for v in md.modelVariables},
                    [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")])


@dataclass
class HostRun:
    returncode: int
    lines: list
    stderr: str

    def calls(self, command: str) -> list:
        """The statuses (or ok/null) printed for each `command` line, in order."""
        return [ln.split()[2] for ln in self.lines if ln.split()[:1] == [command]]

    def logs(self, pattern: str = "") -> list:
        return [ln for ln in self.lines if ln.startswith("LOG ") and re.search(pattern, ln)]

    def case(self, name: str) -> HostRun:
        """The lines of one case of a batch (run_cases): from its mark to the next case's or the end;
        none if the host never reached it."""
        start = f"MARK {name}"
        if start not in self.lines:
            return HostRun(self.returncode, [], self.stderr)
        rest = self.lines[self.lines.index(start) + 1:]
        end = next((k for k, ln in enumerate(rest) if ln.startswith("MARK ") or ln == "END"), len(rest))
        return HostRun(self.returncode, rest[:end], self.stderr)


def run_cases(exe: Path | Host, head: list[str], cases: dict, tmp: Path, env: dict | None = None) -> dict:
    """Several cases in one host process, one after the other: the `head` lines (loading the FMUs),
    then each case's lines after a mark. {name: its HostRun}, each with the process's exit status:
    a crash in one case is the failure of that case and of every case after it."""
    script = list(head)
    for name, lines in cases.items():
        script += [f"mark {name}", *lines]
    run = run_host(exe, script, tmp, env)
    return {name: run.case(name) for name in cases}


def blas_env() -> dict:
    """The variables of this process's environment that choose the BLAS kernel and its threads
    (OPENBLAS_CORETYPE and the like). A run of the C host compared bit for bit with a run in this
    process needs the same: another kernel sums in another order and rounds differently (a machine
    that sets OPENBLAS_CORETYPE=Haswell on an AVX-512 CPU differs in the last bit after some
    thousand steps)."""
    prefixes = ("OPENBLAS_", "GOTO", "OMP_", "MKL_", "BLIS_")
    return {k: v for k, v in os.environ.items() if k.startswith(prefixes)}


def run_host(exe: Path | Host, script: list[str], tmp: Path, env: dict | None = None, timeout: float = 300) -> HostRun:
    path = tmp / f"script-{abs(hash(tuple(script)))}.txt"
    # a line may carry bytes that are not UTF-8, as surrogate escapes ("caf\udce9" is b"caf\xe9")
    path.write_bytes(("\n".join(script) + "\n").encode("utf-8", "surrogateescape"))
    env = {} if env is None else dict(env)
    # the loader's path, when the test run chooses one (tests/fmus/test_loader_paths.py runs the
    # adversarial tests again with every call through pythonfmu)
    if "ARESI_LOADER_FAST_PATH" in os.environ:
        env.setdefault("ARESI_LOADER_FAST_PATH", os.environ["ARESI_LOADER_FAST_PATH"])
    done = subprocess.run([str(exe), str(path)], capture_output=True, timeout=timeout, env=env)
    out, err = (b.decode("utf-8", "surrogateescape") for b in (done.stdout, done.stderr))
    return HostRun(done.returncode, out.splitlines(), err)
