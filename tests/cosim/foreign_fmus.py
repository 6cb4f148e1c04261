"""FMUs that are not ours, built in the tests with pythonfmu's own builder.

A harmonic oscillator split in two: `OscPos` integrates x' = v and reports x in millimetres;
`OscVel` integrates v' = -(k/m) x and reports the momentum p = m v. pythonfmu writes no units and
no output dependencies, so `_decorate` adds what another exporting tool would have written: unit
definitions, units on variables, and `dependencies=""` (outputs that depend on state only).
"""

from __future__ import annotations

import io
import textwrap
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

_HEADER = '''
import ctypes
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real


class _Base(Fmi2Slave):
    def __init__(self, **kw):
        # pythonfmu 0.7.0 releases a borrowed reference to this module's dict on each instantiation
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))
        super().__init__(**kw)

    def par(self, name, value):
        setattr(self, name, value)
        self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))

    def var(self, name, causality, value=0.0):
        setattr(self, name, value)
        self.register_variable(Real(name, causality=causality))
'''

SOURCES = {
    "OscPos": '''
class OscPos(_Base):
    def __init__(self, **kw):
        super().__init__(**kw)
        self.par("x0", 1.0)
        self.var("v", Fmi2Causality.input)
        self.var("x_mm", Fmi2Causality.output, 1000.0)
        self._x = 1.0

    def exit_initialization_mode(self):
        self._x = self.x0
        self.x_mm = 1000.0 * self._x

    def do_step(self, t, h):
        self._x += self.v * h
        self.x_mm = 1000.0 * self._x
        return True
''',
    "OscVel": '''
class OscVel(_Base):
    def __init__(self, **kw):
        super().__init__(**kw)
        self.par("k", 1.0)
        self.par("m", 1.0)
        self.var("x", Fmi2Causality.input)
        self.var("p", Fmi2Causality.output)
        self._v = 0.0

    def exit_initialization_mode(self):
        self.p = self.m * self._v

    def do_step(self, t, h):
        self._v -= self.k / self.m * self.x * h
        self.p = self.m * self._v
        return True
''',
    "Gain": '''
class Gain(_Base):
    def __init__(self, **kw):
        super().__init__(**kw)
        self.par("k", 1.0)
        self.var("u", Fmi2Causality.input)
        self.var("y", Fmi2Causality.output)

    def get_real(self, vrs):
        self.y = self.k * self.u
        return super().get_real(vrs)

    def do_step(self, t, h):
        return True
''',
}

UNITS = {"m": {"m": "1"}, "mm": {"m": "1", "factor": "0.001"}, "m/s": {"m": "1", "s": "-1"},
         "N/m": {"kg": "1", "s": "-2"}, "kg": {"kg": "1"}, "s": {"s": "1"},
         "K": {"K": "1"}, "degC": {"K": "1", "offset": "273.15"}}
VAR_UNITS = {"OscPos": {"x0": "m", "v": "m/s", "x_mm": "mm"},
             "OscVel": {"k": "N/m", "m": "kg", "x": "m"},  # p: deliberately no unit
             "Gain": {}}


def build(name: str, out: Path, units: dict | None = None, declare_dependencies: bool = True,
          relative: tuple = (), fmu_name: str | None = None) -> Path:
    """Build FMU `name` into out/ with pythonfmu, then add units, relativeQuantity on the variables
    `relative` names and (optionally) dependencies; fmu_name renames the file (two unit variants of
    one model)."""
    from pythonfmu.builder import FmuBuilder

    out.mkdir(parents=True, exist_ok=True)
    src = out / f"{name.lower()}_src" / f"{name.lower()}.py"
    src.parent.mkdir(parents=True, exist_ok=True)
    src.write_text(textwrap.dedent(_HEADER) + textwrap.dedent(SOURCES[name]))
    fmu = Path(FmuBuilder.build_FMU(str(src), dest=str(out)))
    _decorate(fmu, VAR_UNITS[name] if units is None else units, declare_dependencies, relative)
    if fmu_name:
        fmu = fmu.rename(fmu.with_name(fmu_name))
    return fmu


def _decorate(fmu: Path, var_units: dict, declare_dependencies: bool, relative: tuple = ()) -> None:
    with zipfile.ZipFile(fmu) as zf:
        entries = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    if var_units:
        ud = ET.Element("UnitDefinitions")
        for u in sorted(set(var_units.values())):
            ET.SubElement(ET.SubElement(ud, "Unit", {"name": u}), "BaseUnit", UNITS[u])
        pos = [c.tag for c in root].index("CoSimulation") + 1
        root.insert(pos, ud)
    for sv in root.iter("ScalarVariable"):
        u = var_units.get(sv.get("name"))
        if u:
            sv.find("Real").set("unit", u)
        if sv.get("name") in relative:
            sv.find("Real").set("relativeQuantity", "true")
    if declare_dependencies:
        feed = {"Gain": {"y"}}.get(root.get("modelName"), set())
        names = [sv.get("name") for sv in root.iter("ScalarVariable")]
        for unk in root.find("ModelStructure/Outputs"):
            var = names[int(unk.get("index")) - 1]
            deps = [str(k + 1) for k, n in enumerate(names) if n == "u"] if var in feed else []
            unk.set("dependencies", " ".join(deps))
    buf = io.BytesIO()
    ET.ElementTree(root).write(buf, encoding="UTF-8", xml_declaration=True)
    entries["modelDescription.xml"] = buf.getvalue()
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        for n, data in entries.items():
            zf.writestr(n, data)


SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="Oscillator">
  <ssd:System name="Oscillator">
    <ssd:Elements>
      <ssd:Component name="pos" source="OscPos.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="v" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x_mm" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="pos">
                <ssv:Parameters>
                  <ssv:Parameter name="x0"><ssv:Real value="{x0}"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="vel" source="OscVel.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="x" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="p" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="vel.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="pos" startConnector="x_mm" endElement="vel" endConnector="x"/>
      <ssd:Connection startElement="vel" startConnector="p" endElement="pos" endConnector="v">
        <ssc:LinearTransformation factor="{inv_m}" offset="0"/>
      </ssd:Connection>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
'''

SSV = '''<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="vel">
  <ssv:Parameters>
    <ssv:Parameter name="k"><ssv:Real value="{k}"/></ssv:Parameter>
    <ssv:Parameter name="m"><ssv:Real value="{m}"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
'''


def write_oscillator_ssd(folder: Path, x0: float, k: float, m: float) -> Path:
    """The oscillator as an .ssd beside its FMUs: x0 inline, k and m from an .ssv file, and the
    momentum scaled back to a velocity by a LinearTransformation of 1/m."""
    (folder / "vel.ssv").write_text(SSV.format(k=k, m=m))
    p = folder / "SystemStructure.ssd"
    p.write_text(SSD.format(x0=x0, inv_m=1.0 / m))
    return p


SOURCES["Sleeper"] = '''
import time


class Sleeper(_Base):
    """Steps normally until t_hang, then hangs in do_step (a faulty FMU for the timeout test); outputs
    NaN from t_nan on (for the non-finite output test); raises in do_step from t_raise on."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.par("t_hang", 1e9)
        self.par("t_nan", 1e9)
        self.par("t_raise", 1e9)
        self.var("y", Fmi2Causality.output, 1.0)

    def do_step(self, t, h):
        if t >= self.t_hang:
            time.sleep(30.0)
        if t >= self.t_raise - 1e-9:
            raise RuntimeError("Sleeper: lookup table exhausted")
        self.y = float("nan") if t + h >= self.t_nan - 1e-9 else 1.0 + t
        return True
'''
VAR_UNITS["Sleeper"] = {}
