"""The FMI 3.0 model description of an FMU the build made for FMI 2.0: the same variables, under the
same names and value references, with their units, ranges, start values and descriptions, the
independent `time`, and the same dependencies. The FMI 3.0 FMU is the FMI 2.0 one with this
description and its binaries under FMI 3.0's platform names: the loader presents both APIs over one
core (fmus/loader/fmi3_layer.c), so the model, its state and its answers are the same.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
         "Enumeration": "Enumeration"}
PLATFORMS = {"linux64": "x86_64-linux", "win64": "x86_64-windows", "darwin64": "x86_64-darwin"}
ROOT_KEEP = ("modelName", "description", "author", "version", "copyright", "license", "generationTool",
             "generationDateAndTime", "variableNamingConvention")
COSIM_KEEP = {"modelIdentifier": "modelIdentifier", "needsExecutionTool": "needsExecutionTool",
              "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess",
              "canGetAndSetFMUstate": "canGetAndSetFMUState", "canSerializeFMUstate": "canSerializeFMUState",
              "providesDirectionalDerivative": "providesDirectionalDerivatives",
              "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize"}
VAR_KEEP = ("name", "valueReference", "description", "causality", "variability", "initial")
TYPE_KEEP = ("declaredType", "quantity", "unit", "displayUnit", "relativeQuantity", "min", "max", "nominal",
             "unbounded", "start")


class DescriptionError(ValueError):
    """An FMI 2.0 description this conversion cannot carry over to FMI 3.0 as it is."""


def time_value_reference(fmi2: ET.Element) -> int:
    """The value reference FMI 3.0's independent `time` takes: the first after every variable's."""
    return 1 + max((int(sv.get("valueReference")) for sv in fmi2.iter("ScalarVariable")), default=-1)


def fmi3_description(fmi2_xml: bytes) -> bytes:
    src = ET.fromstring(fmi2_xml)
    if src.get("fmiVersion") != "2.0":
        raise DescriptionError(f"not an FMI 2.0 model description (fmiVersion {src.get('fmiVersion')!r})")
    cs = src.find("CoSimulation")
    if cs is None:
        raise DescriptionError("no CoSimulation element")
    root = ET.Element("fmiModelDescription", {"fmiVersion": "3.0"})
    for k in ROOT_KEEP:
        if src.get(k) is not None:
            root.set(k, src.get(k))
    root.set("instantiationToken", src.get("guid"))
    cs3 = ET.SubElement(root, "CoSimulation")
    for k2, k3 in COSIM_KEEP.items():
        if cs.get(k2) is not None:
            cs3.set(k3, cs.get(k2))
    cs3.set("hasEventMode", "false")  # the loader offers no event mode: a host instantiates without it
    units = src.find("UnitDefinitions")
    if units is not None:
        ud = ET.SubElement(root, "UnitDefinitions")
        for u in units.findall("Unit"):
            u3 = ET.SubElement(ud, "Unit", {"name": u.get("name")})
            b = u.find("BaseUnit")
            if b is not None:
                ET.SubElement(u3, "BaseUnit", dict(b.attrib))
    if src.find("TypeDefinitions") is not None:
        raise DescriptionError("type definitions are not carried over (the build declares none)")
    cats = src.find("LogCategories")
    if cats is not None:
        lc = ET.SubElement(root, "LogCategories")
        for c in cats.findall("Category"):
            attrs = {"name": c.get("name")}
            if c.get("description"):
                attrs["description"] = c.get("description").replace("fmi2", "fmi3")
            ET.SubElement(lc, "Category", attrs)
    de = src.find("DefaultExperiment")
    if de is not None:
        ET.SubElement(root, "DefaultExperiment", dict(de.attrib))
    mv = ET.SubElement(root, "ModelVariables")
    # FMI 3.0 asks for the independent variable; an FMI 2.0 description may have one already (the FMU
    # container's), which then stays what it is
    if not any(sv.get("causality") == "independent" for sv in src.iter("ScalarVariable")):
        ET.SubElement(mv, "Float64", {"name": "time", "valueReference": str(time_value_reference(src)),
                                      "causality": "independent", "variability": "continuous",
                                      "description": "Simulation time"})
    vrs: list[int] = []  # by FMI 2.0 index (1-based), for the dependencies
    seen: set[int] = set()
    for sv in src.find("ModelVariables").findall("ScalarVariable"):
        child = next(iter(sv))
        kind = TYPES.get(child.tag)
        if kind is None:
            raise DescriptionError(f"{sv.get('name')}: type {child.tag} has no FMI 3.0 counterpart here")
        vr = int(sv.get("valueReference"))
        if vr in seen:  # FMI 2.0 numbers each type on its own; FMI 3.0 needs one number per variable
            raise DescriptionError(f"{sv.get('name')}: value reference {vr} is used twice")
        seen.add(vr)
        vrs.append(vr)
        attrs = {k: sv.get(k) for k in VAR_KEEP if sv.get(k) is not None}
        attrs.update({k: child.get(k) for k in TYPE_KEEP if child.get(k) is not None and k != "start"})
        el = ET.SubElement(mv, kind, attrs)
        start = child.get("start")
        if start is not None:
            if kind == "String":
                ET.SubElement(el, "Start", {"value": start})
            else:
                el.set("start", start)
    ms = ET.SubElement(root, "ModelStructure")
    structure = src.find("ModelStructure")
    for group, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        g = None if structure is None else structure.find(group)
        for u in ([] if g is None else g.findall("Unknown")):
            attrs = {"valueReference": str(vrs[int(u.get("index")) - 1])}
            deps = u.get("dependencies")
            if deps is not None:
                attrs["dependencies"] = " ".join(str(vrs[int(i) - 1]) for i in deps.split())
            if u.get("dependenciesKind") is not None:
                attrs["dependenciesKind"] = u.get("dependenciesKind")
            ET.SubElement(ms, tag, attrs)
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")
