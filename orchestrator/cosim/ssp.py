"""SSP 1.0 systems: read an .ssp archive or an .ssd with its FMUs, and write one.

What is read: the components (FMUs) with their sources, component-level parameter bindings
(inline ssv:ParameterSet or an .ssv file; values with their units, the binding's prefix and its
ssd:ParameterMapping, inline or an .ssm file), connections with an optional
ssc:LinearTransformation, and the DefaultExperiment (start, stop, and the step from the OSP
FixedStepAlgorithm annotation that libcosim reads). Nested systems and signal dictionaries
are refused with a message, not ignored.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from .archive import ArchiveError, PrivateDir, safe_extract
from .errors import InvalidInput, did_you_mean
from .units import BASE, UnitDef
from .wiring import Connection

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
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


@dataclass(frozen=True)
class SspQuantity:
    """An ssv:Real value with its unit (defined in the file's Units), converted to the FMU variable's
    declared unit when it is bound (System.bind); then a mapping's linear transformation, if any."""
    value: float
    unit: UnitDef
    factor: float = 1.0
    offset: float = 0.0
    convert: bool = True  # False: a mapping's suppressUnitConversion="true"


def _units(el, label: str) -> dict:
    """{name: UnitDef} of an ssv:Units or ssd:Units element (ssc:Unit with its ssc:BaseUnit)."""
    out: dict[str, UnitDef] = {}
    for u in ([] if el is None else el.findall("ssc:Unit", NS)):
        name = u.get("name")
        b = u.find("ssc:BaseUnit", NS)
        if not name or b is None:
            raise SspError(f"{label}: a ssc:Unit without a name or a ssc:BaseUnit")
        if name in out:
            raise SspError(f"{label}: unit {name!r} is defined twice")
        try:
            exps = tuple(int(b.get(k, "0")) for k in BASE)
        except ValueError:
            raise SspError(f"{label}: unit {name!r}: a base-unit exponent is not a whole number") from None
        factor, offset = _float(b, "factor", f"{label}: unit {name!r}", 1.0), _float(b, "offset", f"{label}: unit {name!r}", 0.0)
        if factor == 0.0:
            raise SspError(f"{label}: unit {name!r}: factor 0")
        out[name] = UnitDef(name, exps, factor, offset)
    return out


def _parameter_set(el, label: str, outer_units: dict | None = None) -> dict:
    """{name: value} of an ssv:ParameterSet; outer_units: the enclosing SSD's ssd:Units, for a set
    written inline in it."""
    if el.tag != _q("ssv:ParameterSet"):
        raise SspError(f"{label}: expected an ssv:ParameterSet, found {el.tag}")
    units = {**(outer_units or {}), **_units(el.find("ssv:Units", NS), label)}
    params_el = el.find("ssv:Parameters", NS)
    out: dict[str, object] = {}
    for p in ([] if params_el is None else params_el.findall("ssv:Parameter", NS)):
        name = p.get("name")
        if not name:
            raise SspError(f"{label}: a parameter without a name")
        for typ, conv in (("Real", float), ("Integer", int), ("Boolean", None), ("String", str),
                          ("Enumeration", EnumerationItem), ("Binary", bytes.fromhex)):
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
            unit = v.get("unit") if typ == "Real" else None
            if unit is not None:
                if unit not in units:
                    raise SspError(f"{label}: parameter {name!r}: unit {unit!r} is defined in no Units element of "
                                   f"the file{did_you_mean(unit, units)} (SSP 1.0 asks each file to define its units)")
                out[name] = SspQuantity(float(number), units[unit])  # type: ignore[arg-type]  # a Real: float
            break
        else:
            raise SspError(f"{label}: parameter {name!r} has no Real, Integer, Boolean, String, Enumeration or "
                           "Binary value")
    return out


_MAPPINGS: dict[str, tuple[str, Callable[[str], object]]] = {
    "BooleanMappingTransformation": ("Boolean", lambda raw: raw in ("true", "1")),
    "IntegerMappingTransformation": ("Integer", int),
    "EnumerationMappingTransformation": ("Enumeration", str)}


def _transformation(entry, where: str):
    """("linear", factor, offset), (kind, {source: target}) of a mapping table, or None."""
    kids = [ch for ch in entry if ch.tag != _q("ssd:Annotations") and ch.tag != _q("ssc:Annotations")]
    if not kids:
        return None
    if len(kids) > 1:
        raise SspError(f"{where}: more than one transformation")
    t = kids[0]
    if t.tag == _q("ssc:LinearTransformation"):
        return ("linear", _float(t, "factor", where, 1.0), _float(t, "offset", where, 0.0))
    local = t.tag.rpartition("}")[2]
    if t.tag == _q(f"ssc:{local}") and local in _MAPPINGS:
        kind, conv = _MAPPINGS[local]
        table = {}
        for me in t.findall("ssc:MapEntry", NS):
            try:
                a, b = conv(me.get("source", "")), conv(me.get("target", ""))
            except ValueError:
                raise SspError(f"{where}: {local}: a MapEntry that is not a pair of {kind} values") from None
            table[a] = b
        return (kind, table)
    raise SspError(f"{where}: transformation {t.tag} is not supported (LinearTransformation, "
                   "BooleanMappingTransformation, IntegerMappingTransformation, EnumerationMappingTransformation)")


def _parameter_mapping(el, label: str) -> dict:
    """{source name: [(target name, transformation, convert units)]} of an ssm:ParameterMapping."""
    if el.tag != _q("ssm:ParameterMapping"):
        raise SspError(f"{label}: expected an ssm:ParameterMapping, found {el.tag}")
    out: dict[str, list] = {}
    targets: set[str] = set()
    for me in el.findall("ssm:MappingEntry", NS):
        src, dst = me.get("source"), me.get("target")
        if not src or not dst:
            raise SspError(f"{label}: a MappingEntry without a source or a target")
        where = f"{label}: mapping {src!r} -> {dst!r}"
        if dst in targets:
            raise SspError(f"{where}: {dst!r} is the target of two entries (SSP 1.0 forbids it)")
        targets.add(dst)
        suppress = (me.get("suppressUnitConversion") or "false").strip()
        if suppress not in ("true", "false", "1", "0"):
            raise SspError(f"{where}: suppressUnitConversion={suppress!r}: expected true or false")
        out.setdefault(src, []).append((dst, _transformation(me, where), suppress in ("false", "0")))
    return out


def _mapped(value, transformation, convert: bool, where: str):
    """A parameter's value after its mapping entry's transformation (a value with a unit keeps its
    unit: the transformation follows the unit conversion, made when it is bound)."""
    if transformation is None:
        return value if convert or not isinstance(value, SspQuantity) else SspQuantity(value.value, value.unit,
                                                                                         convert=False)
    kind = transformation[0]
    if kind == "linear":
        _, k, b = transformation
        if isinstance(value, SspQuantity):
            return SspQuantity(value.value, value.unit, k, b, convert)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SspError(f"{where}: a LinearTransformation of the non-Real value {value!r}")
        return k * float(value) + b
    table = transformation[1]
    want = {"Boolean": bool, "Integer": int, "Enumeration": str}[kind]
    if not isinstance(value, want) or (want is int and isinstance(value, bool)):
        raise SspError(f"{where}: a {kind} mapping of the value {value!r}")
    key = str(value) if kind == "Enumeration" else value
    if key not in table:
        raise SspError(f"{where}: {value!r} has no entry in the {kind} mapping")
    out = table[key]
    return EnumerationItem(out) if kind == "Enumeration" else out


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
    ssd_units = _units(root.find("ssd:Units", NS), f"{label}: ssd:Units")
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
            where_b = f"{label}: component {name!r}"
            file = _source_file(b, base, label, where_b, "parameter binding", "parameter file",
                                "application/x-ssp-parameter-set", "parameter values")
            if file is not None:
                binding = file[1]
                pset = _parameter_set(*file)
            else:
                pv = b.find("ssd:ParameterValues", NS)
                pset_el = None if pv is None else pv.find("ssv:ParameterSet", NS)
                if pset_el is None:
                    raise SspError(f"{where_b}: a parameter binding with neither a source nor inline values")
                pset = _parameter_set(pset_el, where_b, ssd_units)
            # SSP 1.0: the prefix is prepended to every name of the set before names are matched or mapped
            named = {prefix + k: v for k, v in pset.items()}
            pm = b.find("ssd:ParameterMapping", NS)
            if pm is not None:
                named = _apply_mapping(named, pm, base, label, where_b)
            params.update(named)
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


def _source_file(el, base: Path, label: str, where: str, what: str, file_what: str, mime: str, contents: str):
    """(the root element, its label) of the file an ssd:ParameterBinding or ssd:ParameterMapping names,
    or None when its content is inline; SspError for another MIME type, a file inside the component,
    outside the archive or missing."""
    kind = el.get("type", mime)
    if kind != mime:
        raise SspError(f"{where}: a {what} of type {kind!r} (only {mime})")
    source = el.get("source")
    if not source:
        return None
    if el.get("sourceBase", "SSD") != "SSD":
        raise SspError(f"{where}: a {file_what} inside the component (sourceBase={el.get('sourceBase')!r}) "
                       "is not supported")
    path = _inside(base, source, where, file_what)
    if not path.is_file():
        raise SspError(f"{where}: {file_what} {source!r} not found")
    file_label = f"{label}: {source}"
    return _parse_xml(path, contents, file_label), file_label


def _apply_mapping(named: dict, pm, base: Path, label: str, where: str) -> dict:
    """The parameters a binding's ssd:ParameterMapping applies, under their target names: SSP 1.0
    applies none that no entry names."""
    file = _source_file(pm, base, label, where, "parameter mapping", "parameter mapping",
                        "application/x-ssp-parameter-mapping", "parameter mapping")
    if file is not None:
        mlabel = file[1]
        mapping = _parameter_mapping(*file)
    else:
        inline = pm.find("ssm:ParameterMapping", NS)
        if inline is None:
            raise SspError(f"{where}: an ssd:ParameterMapping with neither a source nor an inline ssm:ParameterMapping")
        mlabel = f"{where}: parameter mapping"
        mapping = _parameter_mapping(inline, mlabel)
    out: dict = {}
    for src, entries in mapping.items():
        if src not in named:
            raise SspError(f"{mlabel}: maps {src!r}, which the parameter set does not hold"
                           f"{did_you_mean(src, named)}")
        for dst, transformation, convert in entries:
            out[dst] = _mapped(named[src], transformation, convert, f"{mlabel}: {src!r} -> {dst!r}")
    return out


def _fmt(v) -> tuple[str, str]:
    if isinstance(v, bool):
        return "Boolean", "true" if v else "false"
    if isinstance(v, int):
        return "Integer", str(v)
    if isinstance(v, EnumerationItem):
        return "Enumeration", str(v)
    if isinstance(v, str):
        return "String", v
    if isinstance(v, (bytes, bytearray)):
        return "Binary", bytes(v).hex()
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
            # SSP 1.0 types a connector as FMI 2.0 does: an FMI 3.0 Float64 is a Real, an Int8 an Integer
            kind = "Real" if v.type.startswith("Float") else "Integer" if v.type.startswith(("Int", "UInt")) else v.type
            attrs = {"unit": v.unit} if kind == "Real" and v.unit else {}
            ET.SubElement(ce, _q(f"ssc:{kind}"), attrs)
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
