"""The FMI 3.0 twin of every FMU the build makes (fmus/fmi3/): a valid FMI 3.0 co-simulation model
description with the FMI 2.0 one's variables, and, through the loader's FMI 3.0 layer, the FMI 2.0
FMU's answers to the bit, in fmpy alone and in the nominal ascent."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from aresi_cosim.orchestrator.aresi.system.builds import fmu_specs

NAMES = [spec.fmu_name for spec in fmu_specs()]
KIND = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


@pytest.mark.parametrize("name", NAMES)
def test_the_fmi3_description_carries_every_variable(fmu_dir, name):
    two = read_model_description(str(fmu_dir / f"{name}.fmu"), validate=True)
    three = read_model_description(str(fmu_dir / "fmi3" / f"{name}.fmu"), validate=True)
    assert three.fmiVersion == "3.0" and three.guid == two.guid
    assert three.coSimulation.modelIdentifier == two.coSimulation.modelIdentifier
    assert three.coSimulation.canGetAndSetFMUstate and three.coSimulation.canSerializeFMUstate
    by3 = {v.name: v for v in three.modelVariables}
    time = by3.pop("time")
    assert time.causality == "independent" and time.type == "Float64"
    assert time.valueReference == 1 + max(v.valueReference for v in two.modelVariables)
    assert set(by3) == {v.name for v in two.modelVariables}
    for v in two.modelVariables:
        w = by3[v.name]
        assert (w.type, w.valueReference, w.causality, w.variability, w.description) == \
            (KIND[v.type], v.valueReference, v.causality, v.variability, v.description), v.name
        assert (w.unit, w.min, w.max, w.start) == (v.unit, v.min, v.max, v.start), v.name
    assert [u.name for u in three.unitDefinitions] == [u.name for u in two.unitDefinitions]
    out2 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in two.outputs}
    out3 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in three.outputs}
    assert out2 == out3
    with zipfile.ZipFile(fmu_dir / "fmi3" / f"{name}.fmu") as zf:
        names = set(zf.namelist())
    assert f"binaries/x86_64-linux/{name}.so" in names and not any(n.startswith("binaries/linux64/") for n in names)


def test_fmpy_validate_finds_no_problem_in_any_fmi3_fmu(fmu_dir):
    """What `fmpy validate` runs (the FMI 3.0 schema and its structural checks), on each FMU."""
    from fmpy.validation import validate_fmu
    for name in NAMES:
        assert validate_fmu(str(fmu_dir / "fmi3" / f"{name}.fmu")) == [], name


@pytest.mark.slow  # two seconds of every role in fmpy, twice
@pytest.mark.parametrize("name", NAMES)
def test_each_fmi3_fmu_alone_in_fmpy_gives_the_fmi2_fmus_outputs_bit_for_bit(fmu_dir, name):
    kw = dict(stop_time=1.0, step_size=0.01, output_interval=0.01)
    a = simulate_fmu(str(fmu_dir / f"{name}.fmu"), **kw)
    b = simulate_fmu(str(fmu_dir / "fmi3" / f"{name}.fmu"), **kw)
    assert len(a) == len(b) == 101 and set(a.dtype.names) <= set(b.dtype.names)
    for col in a.dtype.names:
        np.testing.assert_array_equal(a[col], b[col], err_msg=col)


@pytest.mark.slow  # the nominal ascent twice through the FMUs
def test_aresi_run_nominal_fmi3_gives_the_same_results_csv(fmu_dir, tmp_path):
    from aresi_cosim.orchestrator.cli import main
    for fmi in ("2", "3"):
        assert main(["run", "nominal", "--fmu-dir", str(fmu_dir), "--fmi", fmi, "--out", str(tmp_path / fmi),
                     "--no-plots", "--quiet"]) == 0
    assert (tmp_path / "2" / "results.csv").read_bytes() == (tmp_path / "3" / "results.csv").read_bytes()
    import json
    flown = json.loads((tmp_path / "3" / "summary.json").read_text())["fmu_sha256"]
    import hashlib
    assert flown["rcs"] == hashlib.sha256((fmu_dir / "fmi3" / "AresiRCS.fmu").read_bytes()).hexdigest()


@pytest.mark.slow  # 20 s of the whole system in fmpy, twice
def test_the_fmi3_system_fmu_flies_as_the_fmi2_one(fmu_dir):
    """AresISystem.fmu's twin: the FMU container behind the same loader, its FMI 3.0 API the layer's."""
    from fmpy.validation import validate_fmu
    three = fmu_dir / "fmi3" / "AresISystem.fmu"
    assert validate_fmu(str(three)) == []
    md = read_model_description(str(three))
    assert md.fmiVersion == "3.0" and [v.name for v in md.modelVariables if v.causality == "independent"] == ["time"]
    kw = dict(stop_time=20.0, step_size=0.01, output_interval=0.01,
              output=["vehicle.altitude", "vehicle.q1", "vehicle.mach", "controller.delta_y_cmd", "guidance.phase"])
    a, b = simulate_fmu(str(fmu_dir / "AresISystem.fmu"), **kw), simulate_fmu(str(three), **kw)
    assert len(a) == len(b) == 2001 and a["vehicle.altitude"][-1] > 3000.0
    for col in a.dtype.names:
        np.testing.assert_array_equal(a[col], b[col], err_msg=col)



@pytest.mark.slow  # 20 s of the SSP system twice
def test_the_ssp_of_the_fmi3_twins_flies_as_the_fmi2_one(fmu_dir, tmp_path):
    """What `aresi build` writes as fmi3/AresI.ssp: the nominal system of the FMI 3.0 twins, in the
    engine, equal to AresI.ssp of the FMI 2.0 FMUs."""
    from aresi_cosim.orchestrator.aresi.runs.runner import export_ssp
    from aresi_cosim.orchestrator.cosim.system import System
    three = export_ssp(tmp_path / "AresI.ssp", fmu_dir=fmu_dir / "fmi3")
    rec = {"vehicle": ["altitude", "q1", "mach", "delta_y"], "guidance": ["phase"]}
    with System.from_ssp(fmu_dir / "AresI.ssp") as s:
        a = s.simulate(20.0, record=rec)
    with System.from_ssp(three) as s:
        b = s.simulate(20.0, record=rec)
    assert {c["fmi_version"] for c in b.components.values()} == {"3.0"}
    assert {c["fmi_version"] for c in a.components.values()} == {"2.0"}
    for k in a.columns:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
