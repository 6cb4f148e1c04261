"""The vehicle's compiled step (compiled_step.c) against the Python model it repeats: the same state
and outputs to the last bit at every step, for every actuator model, with winds and dispersions,
through burnout and the refusal at the ground; the same error where the state becomes non-finite;
and a clear error for a bad ARESI_VEHICLE_STEP."""

import copy
import math
import pickle
import sys

import numpy as np
import pytest

from aresi_cosim.components.common.model import ModelError
from aresi_cosim.components.vehicle import compiled_step
from aresi_cosim.components.vehicle.dynamics import VX, VehicleDynamics
from aresi_cosim.components.vehicle.interface import VEHICLE

OUTPUTS = [v.name for v in VEHICLE.outputs]


def built_or_explain():
    kind, why = compiled_step.status()
    if kind != "compiled":
        pytest.fail(f"the compiled vehicle step is not in use: {why}")


def pair(monkeypatch, t0=0.0, **params):
    models = []
    for choice in ("python", "compiled"):
        monkeypatch.setenv(compiled_step.ENV_VAR, choice)
        m = VehicleDynamics(**params)
        m.initialize(t0)
        models.append(m)
    py, c = models
    assert py._compiled is None and c._compiled is not None
    return py, c


def same(py, c, where):
    assert np.array_equal(py.x, c.x), f"state differs {where}: {py.x - c.x}"
    for name in OUTPUTS:
        a, b = getattr(py, name), getattr(c, name)
        assert a == b or (math.isnan(a) and math.isnan(b)), f"{name} differs {where}: {a!r} against {b!r}"


def fly(py, c, t0, steps, h, rng, u_scale):
    t = t0
    for k in range(steps):
        u = (float(rng.normal(0.0, u_scale)), float(rng.normal(0.0, u_scale)), float(rng.normal(0.0, 2e4)))
        for m in (py, c):
            m.delta_y_cmd, m.delta_z_cmd, m.T_rcs = u
        errors = []
        for m in (py, c):
            try:
                m.step(t, h)
                errors.append(None)
            except ModelError as exc:
                errors.append(str(exc))
        assert errors[0] == errors[1], f"at t = {t} s"
        same(py, c, f"after the step from t = {t} s")
        if errors[0]:
            return errors[0]
        t = t0 + (k + 1) * h
    return None


CASES = {
    "nominal": {},
    "lagged actuator, rate-limited": {"tvc_order": 1, "tvc_tau": 0.08, "tvc_rate_limit": 0.1},
    "second-order actuator": {"tvc_order": 2, "tvc_wn": 30.0, "tvc_zeta": 0.5},
    "ideal actuator, rate-limited, three sub-steps": {"tvc_rate_limit": 0.05, "max_substep": 0.004},
    "wind shear and gust": {"wind_peak_speed": 150.0, "wind_peak_altitude": 6000.0, "wind_shear_thickness": 4000.0,
                            "wind_surface_speed": 10.0, "gust_speed": 30.0, "gust_center_altitude": 3000.0},
    "dispersed": {"thrust_scale": 1.03, "inertia_scale": 0.9, "cn_alpha_scale": 1.2, "cg_shift": 0.7,
                  "omega0_extra_q": 0.002, "tvc_limit": 0.12},
}


@pytest.mark.parametrize("case", CASES)
def test_the_compiled_step_is_the_python_step_to_the_last_bit(monkeypatch, case):
    built_or_explain()
    py, c = pair(monkeypatch, **CASES[case])
    same(py, c, "at the start")
    # 25 s of open-loop flight with commands beyond the gimbal limit at times: liftoff, the rise
    # through the low atmosphere, the wind layer; communication steps of 0.02 s
    fly(py, c, 0.0, 1250, 0.02, np.random.default_rng(len(case)), 0.08)


def test_through_burnout_to_the_refusal_at_the_ground(monkeypatch):
    built_or_explain()
    # started on the pad two seconds before burnout: a tail-off thrust below the ambient-pressure
    # loss (no thrust), the end of the propellant table, then the fall, about 4.5 s, and both refuse
    # the same step at the ground
    burnout = VehicleDynamics().data.motor().burnout_time
    py, c = pair(monkeypatch, t0=burnout - 2.0)
    error = fly(py, c, burnout - 2.0, 700, 0.01, np.random.default_rng(5), 0.01)
    assert error and "below the ground" in error


def test_a_state_that_becomes_non_finite_is_the_same_error(monkeypatch):
    built_or_explain()
    py, c = pair(monkeypatch)
    for m in (py, c):
        m.x[VX] = np.inf
    messages = []
    for m in (py, c):
        with pytest.raises(ModelError, match="non-finite at t = 0 s") as exc:
            m.step(0.0, 0.01)
        messages.append(str(exc.value))
    assert messages[0] == messages[1]


def test_a_saved_state_pickles_and_goes_on_identically(monkeypatch):
    built_or_explain()
    py, c = pair(monkeypatch)
    rng = np.random.default_rng(11)
    fly(py, c, 0.0, 200, 0.01, rng, 0.01)
    restored = VehicleDynamics()
    restored.set_state(pickle.loads(pickle.dumps(c.get_state())))
    assert restored._compiled is not None
    copied = copy.deepcopy(c.get_state())["_compiled"]
    assert copied is c._compiled  # immutable tables: shared, not copied
    fly(py, restored, 2.0, 100, 0.01, rng, 0.01)


def test_a_bad_choice_is_one_error_naming_the_variable(monkeypatch):
    monkeypatch.setenv(compiled_step.ENV_VAR, "fortran")
    with pytest.raises(ModelError, match=r"ARESI_VEHICLE_STEP='fortran': must be one of auto, python, compiled"):
        VehicleDynamics().initialize(0.0)


def test_python_on_request(monkeypatch):
    monkeypatch.setenv(compiled_step.ENV_VAR, "python")
    assert compiled_step.status() == ("python", "ARESI_VEHICLE_STEP=python")
    m = VehicleDynamics()
    m.initialize(0.0)
    assert m._compiled is None


@pytest.fixture
def fresh_lookup(monkeypatch):
    """compiled_step as in a new process, its binary looked up again."""
    monkeypatch.setattr(compiled_step, "_module", None)
    monkeypatch.setattr(compiled_step, "_why_not", None)
    monkeypatch.delenv(compiled_step.ENV_VAR, raising=False)
    return monkeypatch


def test_without_the_binary_the_vehicle_steps_in_python_and_says_why(fresh_lookup, tmp_path):
    import aresi_cosim.components.vehicle as vehicle_package
    fresh_lookup.delattr(vehicle_package, "_compiled_step", raising=False)
    fresh_lookup.setitem(sys.modules, "aresi_cosim.components.vehicle._compiled_step", None)  # cannot be imported
    fresh_lookup.setattr(compiled_step, "SOURCE", tmp_path / "compiled_step.c")  # and no binary beside it
    why = "the compiled step is not built: `pip install .` builds it where a C compiler is at hand"
    assert compiled_step.status() == ("python", why)
    m = VehicleDynamics()
    m.initialize(0.0)
    assert m._compiled is None and m.notes() == [f"the vehicle steps in Python ({why})"]
    fresh_lookup.setenv(compiled_step.ENV_VAR, "compiled")
    with pytest.raises(ModelError, match=r"ARESI_VEHICLE_STEP=compiled: the compiled vehicle step is not built"):
        VehicleDynamics().initialize(0.0)


def test_a_binary_of_another_version_of_the_source_is_not_used(fresh_lookup, tmp_path):
    other = tmp_path / "compiled_step.c"
    other.write_text(compiled_step.SOURCE.read_text() + "/* changed */\n")
    fresh_lookup.setattr(compiled_step, "SOURCE", other)
    kind, why = compiled_step.status()
    assert kind == "python" and "was built from another version of compiled_step.c" in why
