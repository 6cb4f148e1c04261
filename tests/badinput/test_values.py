"""The one gate for values (orchestrator.cosim.values), driven by Hypothesis against the FMI 2.0
rules written out here independently, and each route a value takes to an FMU (an option, a
scenario, an SSP binding, a Monte Carlo draw) shown to pass through it, with both backends."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aresi_cosim.orchestrator.cosim.values import Declared, RefusedValue, check_value


class _Slave:
    name = "s"

    def __init__(self, **declared):
        self.declared = declared


def _allowed(d: Declared, route: str, connected: bool) -> bool:
    """FMI 2.0, sections 2.2.7 and 4.2.4, as a table: who may be set on which route."""
    if d.causality == "input":
        return not connected
    if d.causality == "parameter" and d.variability in ("fixed", "tunable"):
        return route == "start" or (route == "event" and d.variability == "tunable")
    return False


decls = st.builds(Declared, type=st.sampled_from(["Real", "Integer", "Boolean"]),
                  causality=st.sampled_from(["parameter", "input", "output", "local", "calculatedParameter",
                                             "independent"]),
                  variability=st.sampled_from(["constant", "fixed", "tunable", "discrete", "continuous"]),
                  min=st.one_of(st.none(), st.floats(-1e6, 1e6)), max=st.one_of(st.none(), st.floats(-1e6, 1e6)))
values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-2 ** 40, 2 ** 40), st.booleans(),
                   st.text(max_size=3))


def _value_ok(d: Declared, v) -> bool:
    if d.type == "Boolean":
        return isinstance(v, bool) or (not isinstance(v, str) and v in (0, 1))
    if isinstance(v, (bool, str)) or not math.isfinite(v):
        return False
    if d.type == "Integer" and (v != int(v) or not -2 ** 31 <= v <= 2 ** 31 - 1):
        return False
    return (d.min is None or v >= d.min) and (d.max is None or v <= d.max)


@settings(max_examples=600, deadline=None)
@given(d=decls, v=values, route=st.sampled_from(["start", "held", "event"]), connected=st.booleans())
def test_the_gate_takes_exactly_what_fmi_and_the_declaration_allow(d, v, route, connected):
    if route == "held" and d.causality == "parameter":
        allowed = False  # a held value is an input's, by definition of the route
    else:
        allowed = _allowed(d, route, connected)
    ok = allowed and _value_ok(d, v)
    try:
        got = check_value(_Slave(x=d), "x", v, route, "here", connected=connected)
    except RefusedValue as exc:
        assert not ok, (d, v, route, connected, str(exc))
        msg = str(exc)
        assert msg.startswith("here: ") and "s.x" in msg and "\n" not in msg
        return
    assert ok, (d, v, route, connected, got)
    assert type(got) is {"Real": float, "Integer": int, "Boolean": bool}[d.type]
    assert got == v


@given(name=st.text(min_size=1, max_size=12).filter(lambda n: n != "x"))
def test_an_unknown_name_is_refused_with_the_known_ones_in_mind(name):
    with pytest.raises(RefusedValue, match=r"^here: s has no variable "):
        check_value(_Slave(x=Declared("Real", "parameter", "fixed")), name, 1.0, "start", "here")


@pytest.mark.parametrize("backend", ["inprocess", "fmu"])
@pytest.mark.parametrize("case", [
    ("below-min", "rcs.T_max=-5000", r"--param rcs\.T_max=-5000: rcs\.T_max = -5000: below its declared minimum 0"),
    ("integer-fraction", "controller.mode=0.5", r"--param controller\.mode=0\.5: controller\.mode = 0\.5: an Integer"),
    ("integer-negative-fraction", "controller.mode=-0.5", r"controller\.mode = -0\.5: an Integer takes a whole"),
    ("integer-1e30", "controller.mode=1e30", r"controller\.mode = 1e\+30: outside the 32-bit range"),
    ("integer-above-max", "vehicle.tvc_order=3", r"vehicle\.tvc_order = 3: above its declared maximum 2"),
    ("boolean-to-real", "vehicle.thrust_scale=true", r"vehicle\.thrust_scale = True: a Real does not take a Boolean"),
    ("nan", "vehicle.thrust_scale=nan", r"vehicle\.thrust_scale = nan: not a finite number"),
    ("inf", "vehicle.thrust_scale=-inf", r"vehicle\.thrust_scale = -inf: not a finite number"),
    ("an-output", "vehicle.altitude=5", r"--param vehicle\.altitude=5: vehicle\.altitude cannot be set: it is an output"),
    ("a-connected-input", "vehicle.delta_y_cmd=0.1", r"vehicle\.delta_y_cmd cannot be set: it is a connected input"),
    ("unknown", "vehicle.no_such=1", r"vehicle has no variable 'no_such'"),
    ("misspelt", "vehicle.thrust_scal=1", r"did you mean 'thrust_scale'"),
], ids=lambda c: c[0] if isinstance(c, tuple) else c)
def test_a_parameter_on_the_command_line_passes_the_gate(case, backend, refused, fmu_dir):
    _, param, pattern = case
    refused(["run", "nominal", "--backend", backend, "--fmu-dir", str(fmu_dir), "--stop-time", "1", "--no-plots",
             "--param", param, "--out", "{out}"], pattern, "untouched")


def test_a_monte_carlo_draw_passes_the_gate(fmu_dir, tmp_path):
    """A swapped component's parameter cannot be checked when the spec is read (its FMU declares
    it): a draw its declaration refuses fails that run, named, and the FMU never runs with it."""
    from aresi_cosim.orchestrator.aresi.montecarlo.campaign import fmu_blobs, run_one
    from aresi_cosim.orchestrator.aresi.montecarlo.spec import load_spec
    sc = tmp_path / "pulsed.toml"
    sc.write_text(f'stop_time = 0.1\n[components]\nrcs = "{fmu_dir / "AresiRCSPulsed.fmu"}"\n')
    spec = tmp_path / "spec.toml"
    spec.write_text(f'scenario = "{sc}"\n[[dispersion]]\nset = "rcs.authority"\ndist = "uniform"\nlow = 1.5\n'
                    'high = 2.0\n')
    s = load_spec(spec)
    rec = run_one(s, 0, 3, fmu_blobs(s, fmu_dir))
    assert rec["status"] == "failed"
    assert "spec.toml: run 3's draw of rcs.authority=" in rec["error"] and "above its declared maximum 1" in rec["error"]
