"""Building FMUs from our wrapper classes: the sources bundled privately, complete model
descriptions, the loader as the binary. Which FMUs are built is the application's catalogue.

Each FMU is a zip that runs in any FMI 2.0 host:
  binaries/linux64/<modelIdentifier>.so             our loader (fmus/loader): finds and starts
                                                    CPython, guards the FMI state machine, forwards
  binaries/linux64/libpythonfmu-export.so           pythonfmu's FMI-to-Python export library
  binaries/win64/<modelIdentifier>.dll              pythonfmu's library (no loader on Windows yet)
  resources/aresi_loader.cfg                        the loader's record: GUID, build interpreter
  resources/pythonfmu/*.py                          the pythonfmu Python package (its runtime half)
  resources/slavemodule.txt                         the module pythonfmu imports
  resources/<slave module>.py                       a stub binding the wrapper class (pythonfmu_export.STUB)
  resources/<private package>/{components,fmus}/    every line of our code the FMU runs
  modelDescription.xml                              generated from the interface declaration
  documentation/interface.md                        the interface table
All pythonfmu FMUs in a process share one interpreter and one sys.modules, so our code goes
under a package name made of the FMU's name and a digest of the bundled sources: two FMUs, or two
builds from different sources, never import each other's code. The same sources give the same
package name, GUID and model description (but its generation date), and the same zip entries.

Beside each, fmi3/<name>.fmu is the same FMU for FMI 3.0 hosts (build_fmi3): its model description
in FMI 3.0's form, its Linux binaries under binaries/x86_64-linux/, the same resources; the loader
presents both APIs over one core.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib
import os
import re
import secrets
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, tostring
from xml.dom.minidom import parseString

from aresi_cosim.components.common.units import BASE, UNITS
from aresi_cosim.fmus import pythonfmu_export
from aresi_cosim.fmus.fmi3_description import PLATFORMS, fmi3_description
from aresi_cosim.fmus.loader import CONFIG_NAME, HERE as LOADER_DIR, INNER_NAME, compile_loader, config_text, variable_lines

ROOT = Path(__file__).resolve().parents[1]
# modules of the build itself, which no FMU runs
BUILD_ONLY = {Path(__file__).resolve(), Path(pythonfmu_export.__file__).resolve()}
GUID_NAMESPACE = uuid.UUID("5b0f3a52-7c1e-4a8e-9d2e-aa51c0de0001")
ZIP_DATE = (2020, 1, 1, 0, 0, 0)


class FmuBuildError(ValueError):
    """The FMUs cannot be built as asked (a folder that is a file); the message says why."""


# The FMU folder may hold the user's own files (an FMU of theirs, named as one of ours): the build
# replaces a file only when a marker of ours proves it wrote it and its bytes are still those it wrote,
# as a results folder's marker does. One marker a file (OWNED/NAME holds NAME's sha256), so that two
# builds need no lock to record what they wrote.
OWNED = ".aresi-built"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def claim(path: Path) -> None:
    """Refuse (FmuBuildError) to write `path` over a file that is not one this build wrote there, or
    that was changed since; a missing file is free. A folder the build cannot write is said too."""
    path = Path(path)
    folder = path.parent
    if folder.exists() and not folder.is_dir():
        raise FmuBuildError(f"{folder}: not a folder (the FMU folder must be one, or not exist yet)")
    if os.path.lexists(path):
        marker = folder / OWNED / path.name
        try:
            ours = path.is_file() and not path.is_symlink() and marker.read_text().strip() == _sha256(path)
        except OSError:
            ours = False
        if not ours:
            raise FmuBuildError(f"{path}: there already, and not a file the build wrote into this folder (or changed "
                                "since); move it away, or build into another --fmu-dir")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / OWNED).mkdir(exist_ok=True)
        probe = part_name(folder / ".write-test")
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise FmuBuildError(f"{folder}: the FMU folder cannot be written ({exc.strerror or exc}); give --fmu-dir "
                            "a folder you can write, or build there with the rights to") from None


def record(path: Path) -> None:
    """Note that the build wrote `path` (as its bytes are now)."""
    path = Path(path)
    marker = path.parent / OWNED / path.name
    marker.parent.mkdir(exist_ok=True)
    tmp = part_name(marker)
    tmp.write_text(_sha256(path) + "\n")
    os.replace(tmp, marker)


def part_name(path: Path) -> Path:
    """A temporary name beside `path` that no other writer, in this process or another, uses: the
    file is written there and renamed into place whole."""
    return Path(path).with_name(f".{Path(path).name}.{os.getpid()}-{secrets.token_hex(6)}.part")


@dataclass(frozen=True)
class FmuSpec:
    """One FMU to build: a wrapper class, its name, and (for variants) other parameter defaults."""

    wrapper: str  # "aresi_cosim.fmus.vehicle:VehicleFMU"
    name: str = ""  # the model name and identifier; defaults to the wrapper's fmu_name
    description: str = ""
    defaults: dict = field(default_factory=dict)
    default_stop_time: float | None = None  # the DefaultExperiment, as the catalogue asking for the FMU says
    default_step: float | None = None

    def wrapper_class(self):
        mod, cls = self.wrapper.split(":")
        return getattr(importlib.import_module(mod), cls)

    @property
    def fmu_name(self) -> str:
        """The FMU's model name and file stem: the spec's own name, else its wrapper's."""
        return self.name or self.wrapper_class().fmu_name


def bundled_sources() -> list[tuple[str, bytes]]:
    """(relative path, content) of every file of ours an FMU carries, in a fixed order."""
    files = []
    # the vehicle's compiled step, where it is built, with the C source it checks itself against
    for top, patterns in (("components", ("*.py", "*.toml", "*.csv", "*.c", "_compiled_step*.so")),
                          ("fmus", ("*.py",))):
        for pat in patterns:
            for p in (ROOT / top).rglob(pat):
                # the build and the loader's sources run in no FMU; the axisymmetric plant serves tests
                if "__pycache__" in p.parts or p.parent.name in ("loader", "axisym") or p in BUILD_ONLY:
                    continue
                files.append((p.relative_to(ROOT).as_posix(), p.read_bytes()))
    return sorted(files)


_IMPORT_RE = re.compile(rb"^(\s*)(from|import) aresi_cosim\.(components|fmus)(\.|\s)", re.MULTILINE)


def privatize(content: bytes, pkg: str) -> bytes:
    """Point our absolute imports at the private package, so that an FMU never imports the installed
    aresi_cosim (nor another FMU's copy): components use relative imports; the wrappers import
    `aresi_cosim.components.*` and `aresi_cosim.fmus.*` absolutely."""
    return _IMPORT_RE.sub(lambda m: m.group(1) + m.group(2) + b" " + pkg.encode() + b"." + m.group(3)
                          + m.group(4), content)


def _sources_hash(files) -> "hashlib._Hash":
    """Our bundled sources, the loader's C sources, the stub and pythonfmu's version: all an FMU is
    built of."""
    why = pythonfmu_export.unsupported()
    if why:
        raise FmuBuildError(why)
    h = hashlib.sha256(pythonfmu_export.STUB.encode())
    for rel, data in files:
        h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
    for src in sorted(LOADER_DIR.glob("*.[ch]")):
        h.update(src.name.encode() + b"\0" + hashlib.sha256(src.read_bytes()).digest())
    h.update(pythonfmu_export.version().encode())
    return h


def digest_of(files, spec: FmuSpec, name: str, sources_hash=None) -> str:
    """The digest an FMU's GUID and private package name come from; sources_hash: _sources_hash(files),
    if already computed (it reads and hashes every source)."""
    h = (sources_hash or _sources_hash(files)).copy()
    h.update(repr((spec.wrapper, name, sorted(spec.defaults.items()))).encode())
    return h.hexdigest()


def guid_of(digest: str) -> str:
    return "{" + str(uuid.uuid5(GUID_NAMESPACE, digest)) + "}"


def default_fmu_dir() -> Path:
    """Where the FMUs live unless told: fmus/ of a source checkout; for an installed package, a
    per-user cache folder named by the sources' digest (site-packages may not be writable, and
    two installed versions must not share FMUs)."""
    if (ROOT / "build_fmus.py").is_file() and (ROOT / "pyproject.toml").is_file():
        return ROOT / "fmus"
    import platformdirs

    digest = _sources_hash(bundled_sources()).hexdigest()
    return Path(platformdirs.user_cache_dir("aresi-cosim")) / "fmus" / digest[:16]


_GUID_RE = re.compile(rb'\s(?:guid|instantiationToken)="([^"]*)"')
FMI3_DIR = "fmi3"  # the FMI 3.0 FMUs, beside the FMI 2.0 ones, under the same file names


def stale_specs(fmu_dir: Path, specs: list[FmuSpec], sources: list | None = None) -> list[FmuSpec]:
    """The specs whose FMU in fmu_dir, or its FMI 3.0 twin, is missing or was built from other sources
    (another GUID)."""
    states = version_states(fmu_dir, specs, sources)
    return [spec for spec in specs if states[spec.fmu_name] != ("current", "current")]


def version_states(fmu_dir: Path, specs: list[FmuSpec], sources: list | None = None) -> dict:
    """{FMU name: (FMI 2.0 state, FMI 3.0 state)}, each "current" (built from the present sources),
    "stale" (from others: another GUID, or no FMU we built) or "missing"."""
    files = bundled_sources() if sources is None else sources
    base = _sources_hash(files)
    out = {}
    for spec in specs:
        name = spec.fmu_name
        want = guid_of(digest_of(files, spec, name, base))
        out[name] = tuple("current" if _built_as(p, want) else "stale" if p.is_file() else "missing"
                          for p in (Path(fmu_dir) / f"{name}.fmu", Path(fmu_dir) / FMI3_DIR / f"{name}.fmu"))
    return out


def _built_as(path: Path, guid: str) -> bool:
    """Whether the FMU at path carries this GUID (FMI 2.0's guid, FMI 3.0's instantiationToken)."""
    try:
        with zipfile.ZipFile(path) as zf:
            found = _GUID_RE.search(zf.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile):
        found = None
    return found is not None and found.group(1).decode() == guid


def fmus_ready(specs: list[FmuSpec], fmu_dir: Path | None = None, names=None, quiet: bool = False) -> Path:
    """The folder of the FMUs of `specs` (fmu_dir, else default_fmu_dir()), with those of `names`
    (all if None) that are missing or were built from other sources built now, saying so in one
    line on stderr."""
    import sys

    fmu_dir = Path(fmu_dir) if fmu_dir else default_fmu_dir()
    if fmu_dir.exists() and not fmu_dir.is_dir():
        raise FmuBuildError(f"{fmu_dir}: not a folder (the FMU folder must be one, or not exist yet)")
    sources = bundled_sources()
    specs = [s for s in specs if names is None or s.fmu_name in names]
    states = version_states(fmu_dir, specs, sources)
    stale = [spec for spec in specs if states[spec.fmu_name] != ("current", "current")]
    if not stale:
        return fmu_dir
    # an FMU that is current but lacks its FMI 3.0 twin gets the twin alone, made from it
    for spec in list(stale):
        if states[spec.fmu_name][0] == "current":
            two = fmu_dir / f"{spec.fmu_name}.fmu"
            build_fmi3(two, fmu_dir / FMI3_DIR / two.name)
            stale.remove(spec)
    if not stale:
        return fmu_dir
    # Two processes starting on a fresh folder (two runs at once, parallel tests) build it once: the
    # second waits for the first, then finds the FMUs current.
    import fcntl
    for spec in stale:  # what would be replaced, proven ours first
        claim(fmu_dir / f"{spec.fmu_name}.fmu")
    with open(fmu_dir / ".build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        todo = stale_specs(fmu_dir, specs, sources=sources)
        if todo:
            if not quiet:
                names = ", ".join(s.fmu_name for s in todo)
                print(f"building {len(todo)} FMU(s) into {fmu_dir} (missing or from other sources): {names}",
                      file=sys.stderr, flush=True)
            build_all(fmu_dir, todo, quiet=True, sources=sources)
    return fmu_dir


def _start(kind: str, value) -> str:
    """A start value as the model description writes it for the variable's type."""
    if kind == "Boolean":
        return "true" if value else "false"
    if kind == "String":
        return str(value)
    return _fmt(int(value) if kind == "Integer" else float(value))


def _fmt(x) -> str:
    return repr(float(x)) if isinstance(x, float) else str(x)


def model_description(cls, spec: FmuSpec, name: str, guid: str, date: str) -> bytes:
    """modelDescription.xml from the role's interface declaration."""
    itf = cls.model_class.interface
    variables = list(itf.variables)
    defaults = {**getattr(cls, "parameter_defaults", {}), **spec.defaults}
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": name, "guid": guid,
        "description": spec.description or cls.fmu_description,
        "author": cls.author, "version": cls.version, "license": cls.license,
        "copyright": "Copyright (c) 2026, the aresi-cosim developers",
        "generationTool": f"aresi-cosim build_fmus.py (pythonfmu {pythonfmu_export.version()} runtime)",
        "generationDateAndTime": date, "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0",
    })
    SubElement(root, "CoSimulation", {
        "modelIdentifier": name, "needsExecutionTool": "true",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
    })
    used = sorted({v.unit for v in variables if v.type == "Real"})
    units = SubElement(root, "UnitDefinitions")
    for u in used:
        exps, factor = UNITS[u]
        el = SubElement(units, "Unit", {"name": u})
        attrs = {b: str(exps[b]) for b in BASE if exps.get(b)}
        if attrs or factor != 1.0:
            if factor != 1.0:
                attrs["factor"] = repr(factor)
            SubElement(el, "BaseUnit", attrs)
    cats = SubElement(root, "LogCategories")
    for c, d in cls.log_categories.items():
        SubElement(cats, "Category", {"name": c, "description": d})
    experiment = {"startTime": "0.0"}
    if spec.default_stop_time is not None:
        experiment["stopTime"] = _fmt(spec.default_stop_time)
    if spec.default_step is not None:
        experiment["stepSize"] = _fmt(spec.default_step)
    SubElement(root, "DefaultExperiment", experiment)
    mv = SubElement(root, "ModelVariables")
    index = {v.name: k + 1 for k, v in enumerate(variables)}
    for k, v in enumerate(variables):
        attrs = {"name": v.name, "valueReference": str(k), "description": f"{v.description} [{v.unit}]",
                 "causality": v.causality, "variability": v.variability}
        start = defaults.get(v.name, v.start)
        if v.causality == "parameter":
            attrs["initial"] = "exact"
        elif v.causality == "output":
            attrs["initial"] = "calculated"
        sv = SubElement(mv, "ScalarVariable", attrs)
        t = {}
        if v.causality in ("parameter", "input"):
            t["start"] = _start(v.type, start)
        if v.type == "Real":
            t["unit"] = v.unit
        if v.min is not None:
            t["min"] = _fmt(int(v.min) if v.type == "Integer" else float(v.min))
        if v.max is not None:
            t["max"] = _fmt(int(v.max) if v.type == "Integer" else float(v.max))
        SubElement(sv, v.type, t)
    ms = SubElement(root, "ModelStructure")
    outs = SubElement(ms, "Outputs")
    for v in itf.outputs:
        deps = " ".join(str(index[d]) for d in v.depends_on)
        SubElement(outs, "Unknown", {"index": str(index[v.name]), "dependencies": deps})
    # At the end of initialization an output depends on the inputs it feeds through or latches
    # (Var.initial_dependencies) and on the parameters (all of them initial="exact"): declared, so that
    # a host ordering the initialization sees no loop the model does not have.
    inits = SubElement(ms, "InitialUnknowns")
    params = [index[p.name] for p in itf.parameters]
    for v in itf.outputs:
        deps = sorted({*params, *(index[d] for d in v.initial_dependencies)})
        SubElement(inits, "Unknown", {"index": str(index[v.name]), "dependencies": " ".join(map(str, deps))})
    return parseString(tostring(root, "UTF-8")).toprettyxml(indent="  ", encoding="UTF-8")


def interface_markdown(cls, name: str, defaults: dict | None = None) -> str:
    """The interface table of one FMU, from the same declaration."""
    itf = cls.model_class.interface
    defaults = {**getattr(cls, "parameter_defaults", {}), **(defaults or {})}
    lines = [f"# {name}", "", itf.description, "",
             "| variable | causality | unit | start | min | max | depends on | description |",
             "|---|---|---|---|---|---|---|---|"]
    for v in itf.variables:
        start = "" if v.causality == "output" else _fmt(defaults.get(v.name, v.start))
        dep = ", ".join(v.depends_on) if v.causality == "output" else ""
        if v.causality == "output" and not v.depends_on:
            dep = "(state only)"
        lines.append(f"| `{v.name}` | {v.causality} | {v.unit} | {start} | "
                     f"{'' if v.min is None else _fmt(v.min)} | {'' if v.max is None else _fmt(v.max)} | "
                     f"{dep} | {v.description} |")
    return "\n".join(lines) + "\n"


def _zip_write(zf: zipfile.ZipFile, arcname: str, data: bytes, executable: bool = False) -> None:
    info = zipfile.ZipInfo(arcname, date_time=ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o755 if executable else 0o644) << 16
    zf.writestr(info, data)


def build(spec: FmuSpec, out_dir: Path, sources: list | None = None, loader: bytes | None = None) -> dict:
    """Build one FMU into out_dir; return what was made. `loader`: the compiled loader, if at hand."""
    cls = spec.wrapper_class()
    name = spec.fmu_name
    files = bundled_sources() if sources is None else sources
    loader = compile_loader() if loader is None else loader
    digest = digest_of(files, spec, name)
    pkg = f"aresi_{name.lower()}_{digest[:12]}"
    guid = guid_of(digest)
    date = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    module, wrapper = spec.wrapper.split(":")
    module = module.removeprefix("aresi_cosim.fmus.")
    stub_name = f"{pkg}_slave"
    stub = pythonfmu_export.STUB.format(fmu_name=name, pkg=pkg, module=module, wrapper=wrapper,
                                        defaults=dict(spec.defaults), guid=guid)
    path = out_dir / f"{name}.fmu"
    claim(path)
    tmp = part_name(path)
    with zipfile.ZipFile(tmp, "w") as zf:
        md = model_description(cls, spec, name, guid, date)
        _zip_write(zf, "modelDescription.xml", md)
        _zip_write(zf, f"binaries/linux64/{name}.so", loader, executable=True)
        _zip_write(zf, f"binaries/linux64/{INNER_NAME}", pythonfmu_export.linux64_library(), executable=True)
        for lib in pythonfmu_export.win64_libraries():
            _zip_write(zf, f"binaries/win64/{name}.dll", lib.read_bytes())
        _zip_write(zf, f"resources/{CONFIG_NAME}", config_text(guid, cls.log_categories, variables=variable_lines(md),
                                                                 slave_module=stub_name).encode())
        for p in pythonfmu_export.runtime_files():
            _zip_write(zf, f"resources/pythonfmu/{p.name}", p.read_bytes())
        _zip_write(zf, "resources/slavemodule.txt", stub_name.encode())
        _zip_write(zf, f"resources/{stub_name}.py", stub.encode())
        _zip_write(zf, f"resources/{pkg}/__init__.py", b'"""Private copy of aresi-cosim for one FMU build."""\n')
        for rel, data in files:
            content = privatize(data, pkg) if rel.endswith(".py") else data
            _zip_write(zf, f"resources/{pkg}/{rel}", content)
        _zip_write(zf, "documentation/interface.md", interface_markdown(cls, name, spec.defaults).encode())
    tmp.replace(path)
    record(path)
    build_fmi3(path, out_dir / FMI3_DIR / path.name)
    itf = cls.model_class.interface
    return {"name": name, "path": path, "guid": guid, "package": pkg, "size": path.stat().st_size,
            "variables": len(itf.variables), "inputs": len(itf.inputs), "outputs": len(itf.outputs),
            "parameters": len(itf.parameters)}


def build_fmi3(fmi2_path: Path, path: Path) -> Path:
    """The FMI 3.0 FMU of an FMI 2.0 one of ours: its model description in FMI 3.0's form
    (fmi3_description.py) and its Linux binaries under FMI 3.0's platform name; the loader in them
    presents both APIs over one core. pythonfmu's Windows library speaks FMI 2.0 only: not included."""
    path.parent.mkdir(parents=True, exist_ok=True)
    claim(path)
    tmp = part_name(path)
    with zipfile.ZipFile(fmi2_path) as src, zipfile.ZipFile(tmp, "w") as dst:
        for info in src.infolist():
            name, data = info.filename, src.read(info)
            if name == "modelDescription.xml":
                data = fmi3_description(data)
            elif name.startswith("binaries/"):
                platform = name.split("/")[1]
                if platform != "linux64":
                    continue
                name = f"binaries/{PLATFORMS[platform]}/" + name.split("/", 2)[2]
            _zip_write(dst, name, data, executable=bool((info.external_attr >> 16) & 0o111))
    tmp.replace(path)
    record(path)
    return path


def build_all(out_dir: Path, specs: list[FmuSpec], quiet: bool = False, sources: list | None = None) -> list[dict]:
    made = []
    for spec in specs:  # every file the build would replace proven ours before any is written
        claim(Path(out_dir) / f"{spec.fmu_name}.fmu")
        claim(Path(out_dir) / FMI3_DIR / f"{spec.fmu_name}.fmu")
    sources = bundled_sources() if sources is None else sources
    loader = compile_loader()
    for spec in specs:
        info = build(spec, Path(out_dir), sources, loader)
        made.append(info)
        if not quiet:
            print(f"built {info['path']}  ({info['size'] / 1e3:.0f} kB, {info['parameters']} parameters, "
                  f"{info['inputs']} inputs, {info['outputs']} outputs, guid {info['guid']})")
    return made


def write_interface_docs(doc_dir: Path, specs: list[FmuSpec]) -> list[Path]:
    doc_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for spec in specs:
        cls = spec.wrapper_class()
        name = spec.fmu_name
        p = doc_dir / f"{name}.md"
        p.write_text(interface_markdown(cls, name, spec.defaults))
        paths.append(p)
    return paths
