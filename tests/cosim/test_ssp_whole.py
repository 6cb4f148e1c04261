"""SSP 1.0 read whole, on FMUs that are not ours: a parameter's unit (ssv:Units) converted to the
FMU variable's, ssd:ParameterMapping (inline and .ssm, with transformations), the binding's prefix,
and relativeQuantity on connections and parameters; what is not supported is refused in one line."""

from __future__ import annotations

import shutil

import pytest

from aresi_cosim.orchestrator.cosim.errors import InvalidInput
from aresi_cosim.orchestrator.cosim.ssp import SspError
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import WiringError

from . import foreign_fmus

NS = ('xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
      'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
      'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
      'xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping"')
UNITS = ('<ssv:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>'
         '<ssc:Unit name="g"><ssc:BaseUnit kg="1" factor="0.001"/></ssc:Unit>'
         '<ssc:Unit name="kg"><ssc:BaseUnit kg="1"/></ssc:Unit>'
         '<ssc:Unit name="K"><ssc:BaseUnit K="1"/></ssc:Unit></ssv:Units>')


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("foreign")
    foreign_fmus.build("OscPos", d)
    foreign_fmus.build("OscVel", d)
    # a temperature in degC and one in K, absolute and as differences (relativeQuantity)
    foreign_fmus.build("Gain", d, units={"u": "degC", "y": "degC"}, fmu_name="GainC.fmu")
    foreign_fmus.build("Gain", d, units={"u": "K", "y": "K"}, fmu_name="GainK.fmu")
    foreign_fmus.build("Gain", d, units={"u": "degC", "y": "degC"}, relative=("u", "y"), fmu_name="GainCd.fmu")
    foreign_fmus.build("Gain", d, units={"u": "K", "y": "K"}, relative=("u", "y"), fmu_name="GainKd.fmu")
    return d


def _oscillator(folder, fmus, pos_binding: str, vel_binding: str | None = None, files: dict | None = None):
    for f in ("OscPos.fmu", "OscVel.fmu"):
        shutil.copy(fmus / f, folder / f)
    for name, text in (files or {}).items():
        (folder / name).write_text(text)
    vel = vel_binding or ('<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="v">'
                          '<ssv:Parameters><ssv:Parameter name="k"><ssv:Real value="8"/></ssv:Parameter>'
                          '<ssv:Parameter name="m"><ssv:Real value="2"/></ssv:Parameter></ssv:Parameters>'
                          '</ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>')
    p = folder / "SystemStructure.ssd"
    p.write_text(f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NS} version="1.0" name="Osc">
  <ssd:System name="Osc"><ssd:Elements>
    <ssd:Component name="pos" source="OscPos.fmu"><ssd:ParameterBindings>{pos_binding}</ssd:ParameterBindings></ssd:Component>
    <ssd:Component name="vel" source="OscVel.fmu"><ssd:ParameterBindings>{vel}</ssd:ParameterBindings></ssd:Component>
  </ssd:Elements><ssd:Connections>
    <ssd:Connection startElement="pos" startConnector="x_mm" endElement="vel" endConnector="x"/>
    <ssd:Connection startElement="vel" startConnector="p" endElement="pos" endConnector="v">
      <ssc:LinearTransformation factor="0.5"/></ssd:Connection>
  </ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>''')
    return p


def _set(params: str, units: str = UNITS) -> str:
    return (f'<ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{params}</ssv:Parameters>{units}'
            '</ssv:ParameterSet>')


def _inline(params: str, mapping: str = "", prefix: str = "", units: str = UNITS) -> str:
    pre = f' prefix="{prefix}"' if prefix else ""
    return (f'<ssd:ParameterBinding{pre}><ssd:ParameterValues>{_set(params, units)}</ssd:ParameterValues>'
            f'{mapping}</ssd:ParameterBinding>')


def _real(name, value, unit=None):
    u = f' unit="{unit}"' if unit else ""
    return f'<ssv:Parameter name="{name}"><ssv:Real value="{value}"{u}/></ssv:Parameter>'


def _start(ssd) -> dict:
    """The values the run starts from: x0 (m) as pos.x_mm reads it, and vel's k and m."""
    with System.from_ssp(ssd) as s:
        r = s.simulate(0.1, step=0.1, record={"pos": ["x_mm"]})
        return {"x_mm": float(r["pos.x_mm"][0]), "k": s.slaves["vel"].get(["k"])[0], "m": s.slaves["vel"].get(["m"])[0]}


def test_a_parameter_with_a_unit_is_set_in_the_fmus_unit(tmp_path, fmus):
    """x0 = 500 mm and m = 2000 g (units the file defines) arrive as 0.5 m and 2 kg; before, they were
    set as 500 m and 2000 kg. The same parameter set from an .ssv file holds its own Units."""
    ssv = ('<?xml version="1.0" encoding="UTF-8"?><ssv:ParameterSet ' + NS + ' version="1.0" name="vel">'
           '<ssv:Parameters>' + _real("k", 8) + _real("m", 2000, "g") + '</ssv:Parameters>' + UNITS +
           '</ssv:ParameterSet>')
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x0", 500, "mm")), '<ssd:ParameterBinding source="vel.ssv"/>',
                      files={"vel.ssv": ssv})
    assert _start(ssd) == pytest.approx({"x_mm": 500.0, "k": 8.0, "m": 2.0}, rel=1e-15)


@pytest.mark.parametrize("binding, error, message", [
    (_inline(_real("x0", 500, "cm")), SspError,
     r"component 'pos': parameter 'x0': unit 'cm' is defined in no Units element of the file"),
    (_inline(_real("x0", 500, "kg")), WiringError, r"parameter 'x0': incompatible units 'kg' \(kg\^1\) and 'm' \(m\^1\)"),
    (_inline(_real("x0", 1, "m"), units='<ssv:Units><ssc:Unit name="m"><ssc:BaseUnit m="1" factor="0.001"/>'
                                          '</ssc:Unit></ssv:Units>'), InvalidInput,
     r"unit 'm' is defined one way in the SSP file .* and another in the FMU"),
])
def test_a_unit_that_cannot_be_converted_is_refused_in_one_line(tmp_path, fmus, binding, error, message):
    ssd = _oscillator(tmp_path, fmus, binding)
    with pytest.raises(error, match=message) as ei:
        System.from_ssp(ssd).close()
    assert "\n" not in str(ei.value)


def test_a_unit_on_a_variable_that_declares_none_is_refused(tmp_path, fmus):
    shutil.copy(fmus / "GainC.fmu", tmp_path / "G.fmu")
    (tmp_path / "SystemStructure.ssd").write_text(f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NS} version="1.0" name="G"><ssd:System name="G"><ssd:Elements>
  <ssd:Component name="g" source="G.fmu"><ssd:ParameterBindings>{_inline(_real("k", 2, "mm") + _real("u", 1))}
  </ssd:ParameterBindings></ssd:Component></ssd:Elements></ssd:System></ssd:SystemStructureDescription>''')
    with pytest.raises(InvalidInput, match=r"parameter 'k': the value is in 'mm', and g.k declares no unit to convert "
                                           r"it to"):
        System.from_ssp(tmp_path / "SystemStructure.ssd").close()


MAP = ('<ssd:ParameterMapping><ssm:ParameterMapping version="1.0">{entries}</ssm:ParameterMapping>'
       '</ssd:ParameterMapping>')


def _entry(src, dst, transformation="", suppress=None):
    s = f' suppressUnitConversion="{suppress}"' if suppress is not None else ""
    return f'<ssm:MappingEntry source="{src}" target="{dst}"{s}>{transformation}</ssm:MappingEntry>'


def test_a_parameter_mapping_renames_and_transforms_and_applies_only_what_it_maps(tmp_path, fmus):
    """initial_position -> x0 with factor 0.001 (a value in mm, no unit given): x0 = 0.5 m. The set's own
    x0 = 99 is not named by the mapping, so SSP 1.0 does not apply it."""
    entries = _entry("initial_position", "x0", '<ssc:LinearTransformation factor="0.001" offset="0"/>')
    ssd = _oscillator(tmp_path, fmus, _inline(_real("initial_position", 500) + _real("x0", 99),
                                              MAP.format(entries=entries)))
    assert _start(ssd)["x_mm"] == pytest.approx(500.0, rel=1e-15)


def test_a_mapping_file_with_a_unit_conversion_then_its_transformation(tmp_path, fmus):
    """From an .ssm file: 250 mm converted to 0.25 m, then doubled by the entry's transformation (SSP 1.0:
    the transformation follows the unit conversion); with suppressUnitConversion the factor alone
    (0.001 x 500 mm taken as a number)."""
    ssm = ('<?xml version="1.0" encoding="UTF-8"?><ssm:ParameterMapping ' + NS + ' version="1.0">'
           + _entry("x0_mm", "x0", '<ssc:LinearTransformation factor="2"/>') + '</ssm:ParameterMapping>')
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x0_mm", 250, "mm"), '<ssd:ParameterMapping source="x.ssm"/>'),
                      files={"x.ssm": ssm})
    assert _start(ssd)["x_mm"] == pytest.approx(500.0, rel=1e-15)
    entries = _entry("x0_mm", "x0", '<ssc:LinearTransformation factor="0.001"/>', suppress="true")
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x0_mm", 500, "mm"), MAP.format(entries=entries)))
    assert _start(ssd)["x_mm"] == pytest.approx(500.0, rel=1e-15)


def test_the_prefix_is_prepended_before_names_are_mapped(tmp_path, fmus):
    entries = _entry("pos.x0", "x0")
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x0", 0.25), MAP.format(entries=entries), prefix="pos."))
    assert _start(ssd)["x_mm"] == pytest.approx(250.0, rel=1e-15)
    # without a mapping the prefixed name must be the variable's: pos.x0 is not OscPos's x0
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x0", 0.25), prefix="pos."))
    with pytest.raises(InvalidInput, match=r"parameter 'pos.x0'.*has no variable 'pos.x0'"):
        System.from_ssp(ssd).close()


@pytest.mark.parametrize("entries, message", [
    (_entry("x_int", "x0"), r"maps 'x_int', which the parameter set does not hold \(did you mean 'x_init'\?\)"),
    (_entry("x_init", "x0") + _entry("x_init", "x0"), r"'x0' is the target of two entries"),
    (_entry("x_init", "x0", '<ssc:BooleanMappingTransformation><ssc:MapEntry source="true" target="false"/>'
                            '</ssc:BooleanMappingTransformation>'), r"a Boolean mapping of the value 0.5"),
    (_entry("x_init", "x0", '<ssc:FancyTransformation/>'), r"transformation .*FancyTransformation is not supported"),
])
def test_a_mapping_that_cannot_be_applied_is_refused_in_one_line(tmp_path, fmus, entries, message):
    ssd = _oscillator(tmp_path, fmus, _inline(_real("x_init", 0.5), MAP.format(entries=entries)))
    with pytest.raises(SspError, match=message) as ei:
        System.from_ssp(ssd).close()
    assert "\n" not in str(ei.value)


def _gains(folder, fmus, a: str, b: str, u_a: str = "10"):
    """a.y -> b.u; a.u held at u_a (in a's unit), both gains 1: b.y is what arrives."""
    shutil.copy(fmus / a, folder / "A.fmu")
    shutil.copy(fmus / b, folder / "B.fmu")
    p = folder / "SystemStructure.ssd"
    p.write_text(f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NS} version="1.0" name="T"><ssd:System name="T"><ssd:Elements>
  <ssd:Component name="a" source="A.fmu"><ssd:ParameterBindings>{_inline(f'<ssv:Parameter name="u">{u_a}</ssv:Parameter>')}
  </ssd:ParameterBindings></ssd:Component>
  <ssd:Component name="b" source="B.fmu"/></ssd:Elements>
  <ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/></ssd:Connections>
</ssd:System><ssd:DefaultExperiment startTime="0" stopTime="0.1"/></ssd:SystemStructureDescription>''')
    return p


def _arrives(ssd) -> float:
    with System.from_ssp(ssd) as s:
        return float(s.simulate(0.1, step=0.1, record={"b": ["y"]})["b.y"][-1])


def test_a_relative_quantity_crosses_a_connection_without_the_units_offset(tmp_path, fmus):
    """10 degC as a temperature is 283.15 K; 10 degC as a difference (relativeQuantity) is 10 K."""
    assert _arrives(_gains(tmp_path, fmus, "GainC.fmu", "GainK.fmu", '<ssv:Real value="10"/>')) == \
        pytest.approx(283.15, rel=1e-15)
    assert _arrives(_gains(tmp_path, fmus, "GainCd.fmu", "GainKd.fmu", '<ssv:Real value="10"/>')) == \
        pytest.approx(10.0, rel=1e-15)
    # a parameter's unit the same way: 10 K set on a difference in degC is 10 degC, on a temperature -263.15
    assert _arrives(_gains(tmp_path, fmus, "GainCd.fmu", "GainKd.fmu", '<ssv:Real value="10" unit="K"/>')) == \
        pytest.approx(10.0, rel=1e-15)
    assert _arrives(_gains(tmp_path, fmus, "GainC.fmu", "GainK.fmu", '<ssv:Real value="10" unit="K"/>')) == \
        pytest.approx(10.0, rel=1e-12)


def test_a_difference_connected_to_an_absolute_value_is_refused(tmp_path, fmus):
    with pytest.raises(WiringError, match=r"a.y is a relative quantity .* and b.u is not") as ei:
        System.from_ssp(_gains(tmp_path, fmus, "GainCd.fmu", "GainK.fmu", '<ssv:Real value="10"/>')).simulate(0.1, step=0.1)
    assert "\n" not in str(ei.value)


@pytest.mark.parametrize("binding, message", [
    ('<ssd:ParameterBinding type="application/x-other" source="p.txt"/>', r"a parameter binding of type "
                                                                          r"'application/x-other'"),
    ('<ssd:ParameterBinding source="p.ssv" sourceBase="component"/>', r"inside the component \(sourceBase='component'\)"),
    (_inline(_real("x0", 1), '<ssd:ParameterMapping type="text/csv" source="m.csv"/>'), r"a parameter mapping of "
                                                                                         r"type 'text/csv'"),
])
def test_what_ssp_allows_and_we_do_not_read_is_refused(tmp_path, fmus, binding, message):
    ssd = _oscillator(tmp_path, fmus, binding)
    with pytest.raises(SspError, match=message):
        System.from_ssp(ssd).close()
