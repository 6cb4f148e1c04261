"""SSP 1.0 systems: read an .ssp archive or an .ssd with its FMUs, and write one.

What is read: the components (FMUs) with their sources, component-level parameter bindings
(inline ssv:ParameterSet or an .ssv file), connections with an optional
ssc:LinearTransformation, and the DefaultExperiment (start, stop, and the step from the OSP
FixedStepAlgorithm annotation that libcosim reads). Nested systems and signal dictionaries
are refused with a message, not ignored.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from .archive import ArchiveError, PrivateDir, safe_extract
from .wiring import Connection
from .errors import InvalidInput, did_you_mean

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
FMU_TYPE = "application/x-fmu-sharedlibrary"


class SspError(InvalidInput):
    """A malformed or unsupported SSP file; the message names the file and the element."""


@dataclass
class SspComponent:
    name: str
    source: str
    path: Path
    parameters: dict = field(default_factory=dict)  # variable -> value (float, int, bool or str)
    label: str = ""  # how messages name the FMU: the user's file and the entry, not a private copy
    binding_label: str = ""  # how messages name the parameter binding's origin


@dataclass
class SspSystem:
    name: str
    components: dict
    connections: list
    start_time: float = 0.0
    stop_time: float | None = None
    step: float | None = None
    file: Path | None = None
    workdir: PrivateDir | None = None  # extracted archive, removed by close()

    def close(self) -> None:
        if self.workdir is not None:
            self.workdir.cleanup()
            self.workdir = None


def _q(tag: str) -> str:
    pre, local = tag.split(":")
    return f"{{{NS[pre]}}}{local}"


def _float(el, attr, label, default=None):
    raw = el.get(attr)
    if raw is None:
        if default is None:
            raise SspError(f"{label}: missing attribute {attr!r}")
        return default
    try:
        x = float(raw)
    except ValueError:
        raise SspError(f"{label}: {attr}={raw!r} is not a number") from None
    if not math.isfinite(x):
        raise SspError(f"{label}: {attr}={raw!r} is not finite")
    return x


class EnumerationItem(str):
    """An ssv:Enumeration value: the name of an item of the variable's enumeration type, resolved
    against the FMU's declaration when it is bound (System.bind)."""


def _parameter_set(el, label: str) -> dict:
    if el.tag != _q("ssv:ParameterSet"):
        raise SspError(f"{label}: expected an ssv:ParameterSet, found {el.tag}")
    params_el = el.find("ssv:Parameters", NS)
    out: dict[str, object] = {}
    for p in ([] if params_el is None else params_el.findall("ssv:Parameter", NS)):
        name = p.get("name")
        if not name:
            raise SspError(f"{label}: a parameter without a name")
        for typ, conv in (("Real", float), ("Integer", int), ("Boolean", None), ("String", str),
                          ("Enumeration", EnumerationItem)):
            v = p.find(f"ssv:{typ}", NS)
            if v is None:
                continue
            raw = v.get("value")
            if raw is None:
                raise SspError(f"{label}: parameter {name!r} has no value")
            try:
                if conv is None:
                    if raw not in ("true", "false", "1", "0"):
                        raise ValueError
                    out[name] = raw in ("true", "1")
                else:
                    out[name] = conv(raw)
            except ValueError:
                raise SspError(f"{label}: parameter {name!r}: {raw!r} is not a valid {typ}") from None
            number = out[name]
            if isinstance(number, float) and not math.isfinite(number):
                raise SspError(f"{label}: parameter {name!r}: {raw!r} is not finite")
            break
        else:
            raise SspError(f"{label}: parameter {name!r} has no Real, Integer, Boolean, String or Enumeration value")
    return out


def _parse_xml(path: Path, what: str, label: str | None = None):
    """label: how to name the file (an archive's file and entry, not its private copy)."""
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise SspError(f"{label or path}: malformed {what} ({exc})") from None
    except OSError as exc:
        raise SspError(f"{label or path}: cannot read {what} ({exc.strerror})") from None


def read_ssp(path, sources: dict | None = None) -> SspSystem:
    """Read an .ssp archive (extracted into a private temporary folder) or an .ssd file.

    A component's FMU and parameter files must lie inside the archive (or the .ssd's folder): a
    source that is absolute or climbs out with '..' is refused, unless `sources` names the
    component's FMU explicitly ({component: path})."""
    path = Path(path)
    if not path.exists():
        raise SspError(f"{path}: file not found")
    workdir = None
    if path.suffix.lower() == ".ssp" or (path.is_file() and zipfile.is_zipfile(path)):
        workdir = PrivateDir("ssp")
        try:
            safe_extract(path, Path(workdir.name))
        except ArchiveError as exc:
            workdir.cleanup()
            raise SspError(str(exc)) from None
        ssd = Path(workdir.name) / "SystemStructure.ssd"
        if not ssd.is_file():
            workdir.cleanup()
            raise SspError(f"{path}: no SystemStructure.ssd at the archive's root")
    else:
        ssd = path
    try:
        system = _read_ssd(ssd, label=str(path) if workdir else str(ssd), sources=dict(sources or {}))
    except BaseException:
        if workdir is not None:
            workdir.cleanup()
        raise
    system.file = path
    system.workdir = workdir
    return system


def _inside(base: Path, rel: str, where: str, what: str) -> Path:
    """base/rel, refused if it lies outside base (absolute, or '..' out of it)."""
    p = (base / rel).resolve()
    if Path(rel).is_absolute() or not p.is_relative_to(base.resolve()):
        raise SspError(f"{where}: {what} {rel!r} lies outside the archive; refused (name the FMU with "
                       "--set COMPONENT=PATH.fmu to use a file outside it)")
    return p


def _read_ssd(ssd: Path, label: str, sources: dict | None = None) -> SspSystem:
    sources = {} if sources is None else sources
    root = _parse_xml(ssd, "system structure description", f"{label}: SystemStructure.ssd" if label != str(ssd) else None)
    if root.tag != _q("ssd:SystemStructureDescription"):
        raise SspError(f"{label}: root element is {root.tag}, not ssd:SystemStructureDescription")
    sys_el = root.find("ssd:System", NS)
    if sys_el is None:
        raise SspError(f"{label}: no ssd:System element")
    base = ssd.parent
    comps: dict[str, SspComponent] = {}
    elements = sys_el.find("ssd:Elements", NS)
    for el in ([] if elements is None else list(elements)):
        if el.tag == _q("ssd:System"):
            raise SspError(f"{label}: nested system {el.get('name')!r} is not supported")
        if el.tag != _q("ssd:Component"):
            raise SspError(f"{label}: element {el.tag} is not supported (only ssd:Component FMUs)")
        name, source = el.get("name"), el.get("source")
        if not name or not source:
            raise SspError(f"{label}: a component without a name or source")
        if name in comps:
            raise SspError(f"{label}: component {name!r} is declared twice")
        typ = el.get("type", FMU_TYPE)
        if typ != FMU_TYPE:
            raise SspError(f"{label}: component {name!r} has type {typ!r}; only FMUs ({FMU_TYPE}) are supported")
        if name in sources:
            src_path, comp_label = Path(sources.pop(name)), None
            if not src_path.is_file():
                raise SspError(f"--set {name}={src_path}: no such FMU file")
        else:
            if "://" in source and not source.startswith("file:"):
                raise SspError(f"{label}: component {name!r}: source {source!r} is not a local file")
            src_path = _inside(base, source.removeprefix("file:"), f"{label}: component {name!r}", "source")
            if not src_path.is_file():
                raise SspError(f"{label}: component {name!r}: FMU {source!r} not found")
            comp_label = f"{label}: {source.removeprefix('file:')}"
        binding = f"{label}: component {name!r}"
        params: dict = {}
        pb = el.find("ssd:ParameterBindings", NS)
        for b in ([] if pb is None else pb.findall("ssd:ParameterBinding", NS)):
            prefix = b.get("prefix", "")
            if b.get("source"):
                ssv = _inside(base, b.get("source"), f"{label}: component {name!r}", "parameter file")
                if not ssv.is_file():
                    raise SspError(f"{label}: component {name!r}: parameter file {b.get('source')!r} not found")
                binding = f"{label}: {b.get('source')}"
                pset = _parameter_set(_parse_xml(ssv, "parameter values", binding), binding)
            else:
                pv = b.find("ssd:ParameterValues", NS)
                pset_el = None if pv is None else pv.find("ssv:ParameterSet", NS)
                if pset_el is None:
                    raise SspError(f"{label}: component {name!r}: a parameter binding with neither a source "
                                   "nor inline values")
                pset = _parameter_set(pset_el, f"{label}: component {name!r}")
            for k, v in pset.items():
                params[k.removeprefix(prefix) if prefix else k] = v
        comps[name] = SspComponent(name, source, src_path, params, comp_label or str(src_path), binding)
    if sources:
        first = sorted(sources)[0]
        raise SspError(f"--set {first}=...: {label} has no component {first!r}{did_you_mean(first, comps)}; its "
                       f"components are {', '.join(comps)}")
    conns = []
    cel = sys_el.find("ssd:Connections", NS)
    for c in ([] if cel is None else cel.findall("ssd:Connection", NS)):
        a = [c.get(k) for k in ("startElement", "startConnector", "endElement", "endConnector")]
        where = f"{label}: connection {a[0]}.{a[1]} -> {a[2]}.{a[3]}"
        if not a[1] or not a[3]:
            raise SspError(f"{where}: missing connector name")
        if not a[0] or not a[2]:
            raise SspError(f"{where}: connections to the system's own connectors are not supported")
        for inst in (a[0], a[2]):
            if inst not in comps:
                raise SspError(f"{where}: unknown component {inst!r}")
        factor, offset = 1.0, 0.0
        lt = c.find("ssc:LinearTransformation", NS)
        if lt is not None:
            factor = _float(lt, "factor", where, 1.0)
            offset = _float(lt, "offset", where, 0.0)
        elif len(c):
            kinds = {ch.tag for ch in c if ch.tag != _q("ssd:Annotations")}
            if kinds:
                raise SspError(f"{where}: transformation {sorted(kinds)[0]} is not supported (only "
                               "LinearTransformation)")
        suppress = (c.get("suppressUnitConversion") or "false").strip()
        if suppress not in ("true", "false", "1", "0"):
            raise SspError(f"{where}: suppressUnitConversion={suppress!r}: expected true or false")
        conns.append(Connection(a[0], a[1], a[2], a[3], factor, offset, convert_units=suppress in ("false", "0")))
    start, stop, step = 0.0, None, None
    de = root.find("ssd:DefaultExperiment", NS)
    if de is not None:
        start = _float(de, "startTime", f"{label}: DefaultExperiment", 0.0)
        if de.get("stopTime") is not None:
            stop = _float(de, "stopTime", f"{label}: DefaultExperiment")
        fs = de.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
        if fs is not None:
            step = _float(fs, "baseStepSize", f"{label}: FixedStepAlgorithm")
    return SspSystem(root.get("name") or sys_el.get("name") or ssd.stem, comps, conns, start, stop, step)


def _fmt(v) -> tuple[str, str]:
    if isinstance(v, bool):
        return "Boolean", "true" if v else "false"
    if isinstance(v, int):
        return "Integer", str(v)
    if isinstance(v, EnumerationItem):
        return "Enumeration", str(v)
    if isinstance(v, str):
        return "String", v
    return "Real", repr(float(v))


def xml_text_fault(text: str) -> str | None:
    """Why `text` cannot be written into an XML 1.0 file and read back as it is, or None: XML has no
    way to write NUL and most control characters, and UTF-8 none to write a lone surrogate."""
    for k, ch in enumerate(text):
        o = ord(ch)
        if o < 0x20 and ch not in "\t\n\r" or o in (0xFFFE, 0xFFFF):
            return f"it holds the control character U+{o:04X} at {k}, which XML cannot carry"
        if 0xD800 <= o <= 0xDFFF:
            return f"it holds a lone surrogate U+{o:04X} at {k}, which is no character"
    return None


def parameter_set_xml(name: str, params: dict) -> ET.Element:
    ps = ET.Element(_q("ssv:ParameterSet"), {"version": "1.0", "name": name})
    pe = ET.SubElement(ps, _q("ssv:Parameters"))
    for k, v in params.items():
        typ, txt = _fmt(v)
        why = xml_text_fault(txt) if typ == "String" else None
        if why:
            raise SspError(f"{name}.{k} = {v!r}: a String start value an .ssv cannot hold: {why}")
        p = ET.SubElement(pe, _q("ssv:Parameter"), {"name": k})
        ET.SubElement(p, _q(f"ssv:{typ}"), {"value": txt})
    return ps


def write_ssp(path, name: str, components: list, connections: list, start_time: float = 0.0,
              stop_time: float | None = None, step: float | None = None) -> Path:
    """Write an .ssp archive. components: (instance, FMU path, {parameter: value}) in order; the
    FMUs go into resources/, each component's parameters into resources/<instance>.ssv."""
    from fmpy import read_model_description

    for pre, uri in NS.items():
        ET.register_namespace(pre, uri)
    path = Path(path)
    root = ET.Element(_q("ssd:SystemStructureDescription"), {"version": "1.0", "name": name})
    sys_el = ET.SubElement(root, _q("ssd:System"), {"name": name})
    elements = ET.SubElement(sys_el, _q("ssd:Elements"))
    files: list[tuple[str, bytes]] = []
    units: dict = {}
    packed: dict = {}  # the FMU's bytes -> its name in the archive: one copy of each FMU
    for inst, fmu, params in components:
        fmu = Path(fmu)
        md = read_model_description(str(fmu))
        data = fmu.read_bytes()
        src = packed.get(data)
        if src is None:
            # two different FMUs of one file name (from two folders) are two files, never one
            src = f"resources/{fmu.name}"
            if src in packed.values():
                import hashlib
                src = f"resources/{fmu.stem}-{hashlib.sha256(data).hexdigest()[:16]}{fmu.suffix}"
            packed[data] = src
            files.append((src, data))
        comp = ET.SubElement(elements, _q("ssd:Component"), {"name": inst, "source": src, "type": FMU_TYPE})
        cons = ET.SubElement(comp, _q("ssd:Connectors"))
        for v in md.modelVariables:
            if v.causality not in ("input", "output", "parameter"):
                continue
            ce = ET.SubElement(cons, _q("ssd:Connector"), {"name": v.name, "kind": v.causality})
            attrs = {"unit": v.unit} if v.type == "Real" and v.unit else {}
            ET.SubElement(ce, _q(f"ssc:{v.type}"), attrs)
        for u in md.unitDefinitions or []:
            units.setdefault(u.name, u)
        if params:
            pb = ET.SubElement(comp, _q("ssd:ParameterBindings"))
            ET.SubElement(pb, _q("ssd:ParameterBinding"), {"source": f"resources/{inst}.ssv"})
            ssv = ET.ElementTree(parameter_set_xml(inst, params))
            ET.indent(ssv)
            files.append((f"resources/{inst}.ssv", _xml_bytes(ssv)))
    cel = ET.SubElement(sys_el, _q("ssd:Connections"))
    for c in connections:
        attrs = {"startElement": c.src, "startConnector": c.src_var, "endElement": c.dst, "endConnector": c.dst_var}
        if not c.convert_units:
            attrs["suppressUnitConversion"] = "true"
        ce = ET.SubElement(cel, _q("ssd:Connection"), attrs)
        if c.factor != 1.0 or c.offset != 0.0:
            ET.SubElement(ce, _q("ssc:LinearTransformation"), {"factor": repr(float(c.factor)),
                                                               "offset": repr(float(c.offset))})
    if units:
        ue = ET.SubElement(root, _q("ssd:Units"))
        for uname, u in units.items():
            el = ET.SubElement(ue, _q("ssc:Unit"), {"name": uname})
            b = u.baseUnit
            attrs = {}
            if b is not None:
                attrs = {k: str(getattr(b, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                         if getattr(b, k)}
                if b.factor != 1.0:
                    attrs["factor"] = repr(float(b.factor))
                if b.offset != 0.0:
                    attrs["offset"] = repr(float(b.offset))
            ET.SubElement(el, _q("ssc:BaseUnit"), attrs)
    de_attrs = {"startTime": repr(float(start_time))}
    if stop_time is not None:
        de_attrs["stopTime"] = repr(float(stop_time))
    de = ET.SubElement(root, _q("ssd:DefaultExperiment"), de_attrs)
    if step is not None:
        an = ET.SubElement(ET.SubElement(de, _q("ssd:Annotations")), _q("ssc:Annotation"),
                           {"type": "com.opensimulationplatform"})
        alg = ET.SubElement(an, _q("osp:Algorithm"))
        ET.SubElement(alg, _q("osp:FixedStepAlgorithm"), {"baseStepSize": repr(float(step))})
    tree = ET.ElementTree(root)
    ET.indent(tree)
    path.parent.mkdir(parents=True, exist_ok=True)
    import secrets
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(6)}.part")  # its own, beside another writer's
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for arc, data in [("SystemStructure.ssd", _xml_bytes(tree))] + files:
            info = zipfile.ZipInfo(arc, date_time=(2020, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data)
    tmp.replace(path)
    return path


def _xml_bytes(tree: ET.ElementTree) -> bytes:
    import io
    buf = io.BytesIO()
    tree.write(buf, encoding="UTF-8", xml_declaration=True)
    return buf.getvalue()
