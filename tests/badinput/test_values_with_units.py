"""A value typed with its unit (270deg, {"value": 270, "unit": "deg"}) is converted to its variable's
declared unit by the FMU's unit definitions, or refused in one line; the wind's azimuth declares its
range, so a number in degrees given for it in radians is refused with the way to write it."""

from __future__ import annotations

import math

import pytest

from aresi_cosim.orchestrator.cli import main
from aresi_cosim.orchestrator.cli.common import parse_value
from aresi_cosim.orchestrator.cosim.errors import UserError
from aresi_cosim.orchestrator.cosim.units import UnitDef
from aresi_cosim.orchestrator.cosim.values import Declared, RefusedValue, check_value


class _Slave:
    """A slave declaring x in rad, t in K (as an FMU's UnitDefinitions give them) and n with no unit."""
    name = "s"
    declared = {"x": Declared("Real", "parameter", "fixed", min=0.0, max=2 * math.pi),
                "t": Declared("Real", "parameter", "fixed"), "n": Declared("Real", "parameter", "fixed")}
    units = {"x": "rad", "t": "K", "n": None}
    # the FMU defines a unit of its own: 'grad' (a gon), which the common table does not hold
    unit_defs = {"rad": UnitDef("rad", (0, 0, 0, 0, 0, 0, 0, 1)), "K": UnitDef("K", (0, 0, 0, 0, 1, 0, 0, 0)),
                 "grad": UnitDef("grad", (0, 0, 0, 0, 0, 0, 0, 1), math.pi / 200)}


def _set(var, value):
    return check_value(_Slave(), var, value, "start", "here")


def test_a_value_with_a_unit_is_converted_to_the_declared_one():
    assert _set("x", {"value": 270, "unit": "deg"}) == 270 * math.pi / 180
    assert _set("x", {"value": 300, "unit": "grad"}) == pytest.approx(300 * math.pi / 200, rel=1e-15)  # the FMU's own
    assert _set("x", {"value": 1.5, "unit": "rad"}) == 1.5
    assert _set("t", {"value": 10.0, "unit": "degC"}) == pytest.approx(283.15, abs=1e-12)  # offsets convert too


@pytest.mark.parametrize("var, value, message", [
    ("x", {"value": 270, "unit": "ft"}, r"^here: s\.x is in 'rad' \(rad\^1\); 'ft' \(m\^1\) is not a unit of the same"),
    ("x", {"value": 270, "unit": "degs"}, r"^here: s\.x: unknown unit 'degs' \(did you mean 'deg/s'\?\)"),
    ("n", {"value": 1, "unit": "m"}, r"^here: s\.n declares no unit to convert 'm' to: give the number alone"),
    ("x", {"value": "a", "unit": "deg"}, r"the value with a unit must be a finite number"),
    ("x", {"value": 400, "unit": "deg"}, r"^here: s\.x = 400 deg \(6\.98132 rad\): above its declared maximum 6\.28319$"),
    ("x", 270, r"^here: s\.x = 270: above its declared maximum 6\.28319 \(it is in rad: write a value with its unit, "
               r"e\.g\. 270deg\)$"),
])
def test_a_value_that_cannot_be_converted_or_held_is_one_line(var, value, message):
    with pytest.raises(RefusedValue, match=message):
        _set(var, value)


@pytest.mark.parametrize("text, value", [
    ("270deg", {"value": 270.0, "unit": "deg"}), ("270 deg", {"value": 270.0, "unit": "deg"}),
    ("-32.174ft/s2", {"value": -32.174, "unit": "ft/s2"}), ("1.5e3 ft", {"value": 1500.0, "unit": "ft"}),
    ("3", 3), ("3.0", 3.0), ("true", True),
])
def test_the_command_line_reads_a_number_with_its_unit(text, value):
    got = parse_value(text, "--param x")
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text", ["deg", "infdeg", "270 d e g", "1..2deg", "1e400deg", "270°", "270%n", "270 deg,3"])
def test_the_command_line_refuses_what_is_no_number_with_a_unit(text):
    with pytest.raises(UserError, match="is not a number"):
        parse_value(text, "--param x")


def test_degrees_fly_the_same_run_as_radians_and_a_bare_270_is_refused(tmp_path, capsys):
    from aresi_cosim.orchestrator.aresi import run
    base = run("wind", stop_time=2.0, backend="inprocess")
    typed = run("wind", stop_time=2.0, backend="inprocess",
                overrides={"vehicle.wind_from_azimuth": {"value": 270, "unit": "deg"}})
    assert (typed["vehicle.alpha"] == base["vehicle.alpha"]).all()  # 270 deg is 3 pi / 2 to the last bit
    scenario = tmp_path / "west.toml"
    scenario.write_text('stop_time = 1.0\n[parameters.vehicle]\nwind_peak_speed = 150.0\n'
                        'wind_from_azimuth = {value = 270, unit = "deg"}\n')
    assert main(["run", str(scenario), "--backend", "inprocess", "--no-plots", "--out", str(tmp_path / "a")]) == 0
    code = main(["run", "wind", "--backend", "inprocess", "--stop-time", "1", "--no-plots", "--out",
                 str(tmp_path / "b"), "--param", "vehicle.wind_from_azimuth=270"])
    err = capsys.readouterr().err
    assert code == 2 and not (tmp_path / "b").exists()
    assert err.strip().splitlines()[-1] == (
        "aresi: error: --param vehicle.wind_from_azimuth=270: vehicle.wind_from_azimuth = 270: above its declared "
        "maximum 6.28319 (it is in rad: write a value with its unit, e.g. 270deg)")


def test_a_campaign_refuses_a_stop_time_it_would_not_apply(tmp_path, capsys):
    assert main(["montecarlo", "table34", "--runs", "2", "--out", str(tmp_path / "mc"), "--stop-time", "60"]) == 2
    assert "only `montecarlo scaling` takes it" in capsys.readouterr().err and not (tmp_path / "mc").exists()


def test_the_fmus_declare_the_ranges_of_their_angles(fmu_dir):
    from fmpy import read_model_description
    md = read_model_description(str(fmu_dir / "AresiVehicle.fmu"))
    v = {x.name: x for x in md.modelVariables}
    assert (float(v["wind_from_azimuth"].min), float(v["wind_from_azimuth"].max)) == (0.0, 2 * math.pi)
    # the initial Euler angles keep no range: the dispersion specs draw them from a normal about the pad's
    assert v["euler0_2"].min is None and v["euler0_2"].max is None


def test_the_api_takes_the_text_270deg_for_a_number_and_a_string_variable_keeps_its_text():
    assert _set("x", "270deg") == 270 * math.pi / 180 == _set("x", " 270 deg ")
    with pytest.raises(RefusedValue, match=r"a Real takes a number"):
        _set("x", "270 degrees of arc")
    text = check_value(type("S", (), {"name": "s", "declared": {"s": Declared("String", "parameter", "fixed")},
                                      "units": {}})(), "s", "270deg", "start", "here")
    assert text == "270deg"
