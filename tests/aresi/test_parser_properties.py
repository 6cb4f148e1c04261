"""The parsers (issue 10): no input makes them fail with anything but their own error type.

Random bytes rarely get past a TOML or XML parser, so the inputs are built from the formats' own
pieces: known and unknown keys with values of every TOML type (NaN and infinities among them),
and SSDs made by mutating a valid one (elements removed, attributes replaced by random text).
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aresi_cosim.orchestrator.aresi import ScenarioError, load_scenario
from aresi_cosim.orchestrator.aresi.montecarlo.spec import SpecError, load_spec
from aresi_cosim.orchestrator.cosim.ssp import SspError, read_ssp
from aresi_cosim.orchestrator.cosim.wiring import WiringError

from ..cosim import foreign_fmus

VALUES = ["1", "0", "-1", "0.01", "1e400", "-1e400", "nan", "inf", "-inf", '"x"', '"nominal"', '"vehicle.thrust_scale"',
          "true", "[]", "[1, 2]", '["a"]', "{}", "{ a = 1 }", "{ time = 1.0, set = \"rcs.T_max\", value = 0.0 }",
          '"AresiRCS.fmu"', '"../nowhere.fmu"', "1979-05-27"]
SCENARIO_KEYS = ["description", "stop_time", "step", "bogus"]
SCENARIO_TABLES = ["parameters.vehicle", "parameters.nosuch", "held", "components", "rates", "record", "parameters"]
TABLE_KEYS = ["thrust_scale", "vehicle", "rcs", "rcs.T_disturbance", "zeta", "x", "controller"]

toml_line = st.tuples(st.sampled_from(SCENARIO_KEYS + TABLE_KEYS), st.sampled_from(VALUES)).map(lambda kv: f"{kv[0]} = {kv[1]}")


@st.composite
def toml_documents(draw, top_keys, tables, arrays):
    lines = draw(st.lists(st.tuples(st.sampled_from(top_keys), st.sampled_from(VALUES)), max_size=4))
    out = [f"{k} = {v}" for k, v in dict(lines).items()]
    for name in draw(st.lists(st.sampled_from(tables), max_size=3, unique=True)):
        out.append(f"[{name}]")
        out += [f"{k} = {v}" for k, v in dict(draw(st.lists(st.tuples(st.sampled_from(TABLE_KEYS + top_keys),
                                                                        st.sampled_from(VALUES)), max_size=3))).items()]
    for name in draw(st.lists(st.sampled_from(arrays), max_size=2)):
        out.append(f"[[{name}]]")
        out += [f"{k} = {v}" for k, v in dict(draw(st.lists(st.tuples(
            st.sampled_from(["time", "set", "value", "dist", "low", "high", "mean", "sigma", "bogus"]),
            st.sampled_from(VALUES)), max_size=5))).items()]
    if draw(st.booleans()):
        out.insert(draw(st.integers(0, len(out))), draw(st.text(max_size=20)))
    return "\n".join(out) + "\n"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(toml_documents(SCENARIO_KEYS, SCENARIO_TABLES, ["events"]))
def test_scenario_files_fail_only_with_scenario_error(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    try:
        load_scenario(p)
    except ScenarioError as exc:
        assert str(p) in str(exc)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(toml_documents(["scenario", "stop_time", "keep", "timeseries", "bogus"], ["dispersion", "parameters"],
                      ["dispersion"]))
def test_dispersion_specs_fail_only_with_spec_error(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    try:
        load_spec(p)
    except SpecError as exc:
        assert str(p) in str(exc)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_arbitrary_bytes_fail_only_with_our_errors(tmp_path, data):
    for name, load, err in (("s.toml", load_scenario, ScenarioError), ("spec.toml", load_spec, SpecError),
                            ("x.ssd", read_ssp, SspError), ("x.ssp", read_ssp, SspError)):
        p = tmp_path / name
        p.write_bytes(data)
        try:
            load(p)
        except err:
            pass


_BASE_SSD = ET.fromstring(foreign_fmus.SSD.format(x0=1.0, inv_m=1.0).encode())
_ATTR_TEXT = st.one_of(st.sampled_from(["", "nan", "inf", "-1", "1e400", "pos", "vel", "x_mm", "p", "v", "x",
                                        "../../evil.fmu", "OscPos.fmu", "input", "output", "parameter"]),
                       st.text(max_size=12))


@st.composite
def mutated_ssds(draw):
    root = copy.deepcopy(_BASE_SSD)
    elements = list(root.iter())
    for _ in range(draw(st.integers(1, 4))):
        el = draw(st.sampled_from(elements))
        if draw(st.booleans()) and el.attrib:
            el.set(draw(st.sampled_from(sorted(el.attrib))), draw(_ATTR_TEXT))
        else:
            parent = next((p for p in root.iter() if el in list(p)), None)
            if parent is not None:
                parent.remove(el)
    return ET.tostring(root, encoding="unicode")


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutated_ssds())
def test_mutated_ssds_fail_only_with_ssp_error(tmp_path, xml):
    """The FMUs are absent, so a description that survives parsing fails on the first FMU path with a
    named error; what must never happen is any other exception type."""
    p = tmp_path / "SystemStructure.ssd"
    p.write_text(xml)
    (tmp_path / "vel.ssv").write_text(foreign_fmus.SSV.format(k=1.0, m=1.0))
    try:
        read_ssp(p).close()
    except (SspError, WiringError):
        pass
