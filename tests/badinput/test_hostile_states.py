"""FMU states whose bytes pass the loader's own checks (a forger who recomputed the CRC) but whose
content is wrong: every value a state restores passes the gate of fmi2Set*, the state is checked whole
before any of it is applied, and a refusal is fmi2Error with one message, the instance going on as it
was. Likewise a model's refusal at fmi2ExitInitializationMode is fmi2Error (the instance may be reset),
not fmi2Fatal. Each case runs in the C host of the tests, which has no Python in it, on the fast path
and on pythonfmu's: the two must answer the same."""

from __future__ import annotations

import re
import struct

import numpy as np
import pytest

from aresi_cosim.fmus import state_codec
from tests.badinput.test_hostile_host import HEADER, with_crc
from tests.fmus.c_host import run_host, unpack

ROLES = ("AresiVehicle", "AresiRCS", "AresiController")


def wrapper(name):
    from aresi_cosim.fmus.controller import ControllerFMU
    from aresi_cosim.fmus.rcs import RcsFMU
    from aresi_cosim.fmus.vehicle import VehicleFMU
    return {"AresiVehicle": VehicleFMU, "AresiRCS": RcsFMU, "AresiController": ControllerFMU}[name]


def start(u):
    return [f"load 0 {u.dir} {u.id}", f"inst 0 a {u.guid} 0", "setup 0 0", "enter 0", "exit 0", "step 0 0 0.01"]


@pytest.fixture(scope="module")
def saved(any_host, any_roles, tmp_path_factory):
    """Each role's state after one step, as the loader serializes it."""
    out = {}
    for name, u in ((n, any_roles[n]) for n in ROLES):
        f = tmp_path_factory.mktemp("saved") / f"{name}.bin"
        run = run_host(any_host, start(u) + ["getstate 0 1", f"save 0 1 {f}", "free 0"], f.parent)
        assert run.returncode == 0 and run.calls("save") == ["0"], (run.lines, run.stderr[-2000:])
        out[name] = f.read_bytes()
    return out


def forged(data: bytes, name: str, edit, word: int | None = None) -> bytes:
    """The state with its model's content edited as `edit` does, the loader's header kept valid."""
    classes = wrapper(name).model_class.state_classes
    payload = state_codec.build(state_codec.loads(data[HEADER:]), classes)
    edit(payload)
    body = state_codec.dumps(payload, classes)
    head = bytearray(data[:HEADER])
    head[16:24] = struct.pack("<Q", HEADER + len(body))
    if word is not None:
        head[24:28] = struct.pack("<I", word)
    return with_crc(bytes(head) + body)


def _set(key, value):
    def edit(p):
        p["model"][key] = value
    return edit


def _drop(key):
    def edit(p):
        del p["model"][key]
    return edit


def _filter_swapped(p):
    """A record of one of the controller's own state classes where the model holds the other."""
    from aresi_cosim.components.controller.filters import DiscreteFilter, SecondOrderSection
    m = p["model"]
    for k, v in m.items():
        if isinstance(v, (DiscreteFilter, SecondOrderSection)):
            other = SecondOrderSection if isinstance(v, DiscreteFilter) else DiscreteFilter
            m[k] = other.__new__(other)
            m[k].__dict__.update(vars(v))
            return
    raise AssertionError("the controller holds no filter record")


CASES = {
    "rcs-T_max-below-min": ("AresiRCS", _set("T_max", -1e300), None, r"rcs: T_max = -1e\+300 .*below its declared minimum 0"),
    "rcs-T_max-nan": ("AresiRCS", _set("T_max", float("nan")), None, r"rcs: T_max = nan .*not a finite number"),
    "rcs-T_max-text": ("AresiRCS", _set("T_max", "60000"), None, r"rcs: T_max = '60000' .*not a number"),
    "vehicle-tvc_order-9": ("AresiVehicle", _set("tvc_order", 9), None, r"vehicle: tvc_order = 9 .*above its declared maximum 2"),
    "vehicle-tvc_order-float": ("AresiVehicle", _set("tvc_order", 1.5), None, r"tvc_order = 1\.5 .*not a whole number"),
    "vehicle-max_substep-0": ("AresiVehicle", _set("max_substep", 0.0), None, r"max_substep = 0\.0 .*below its declared minimum"),
    "vehicle-x-short": ("AresiVehicle", _set("x", np.zeros(5)), None, r"x: an array of float64 \(5,\) where the model holds one of float64 \(\d+,\)"),
    "vehicle-x-text": ("AresiVehicle", _set("x", "state"), None, r"x: str where the model holds an array"),
    "vehicle-x-inf": ("AresiVehicle", lambda p: p["model"].__setitem__("x", np.full_like(p["model"]["x"], np.inf)), None,
                      r"x: an array with a value that is not finite"),
    "vehicle-time-missing": ("AresiVehicle", _drop("time"), None, r"lacks 'time'"),
    "vehicle-attribute-added": ("AresiVehicle", _set("evaluate", 1.0), None, r"holds evaluate, which this model does not have"),
    "rcs-attribute-dropped": ("AresiRCS", _drop("initialized"), None, r"lacks 'initialized'"),
    "controller-record-swapped": ("AresiController", _filter_swapped, None, r"a (SecondOrderSection|DiscreteFilter) where the model holds a"),
    "word-instantiated": ("AresiRCS", lambda p: None, 1, r"taken in 'instantiated' \(the state word\), but its model is initialized"),
    "word-init-mode": ("AresiRCS", lambda p: None, 2, r"taken in 'initialization mode'"),
    "not-initialized-stepped": ("AresiRCS", _set("initialized", False), None, r"taken in 'step complete' .* not initialized"),
}


@pytest.mark.parametrize("fast", ["1", "0"])
@pytest.mark.parametrize("name", ROLES)
def test_a_forged_state_content_is_refused_whole_and_the_instance_goes_on(name, fast, any_host, any_roles, saved, tmp_path):
    """Every forged case of the role in turn, on one instance of one host process: each is refused with
    its message, nothing of it is applied (the probe reads the same before and after), and the
    instance steps at the end."""
    u = any_roles[name]
    cases = [c for c, (role, *_) in CASES.items() if role == name]
    probe = u.vr[{"AresiRCS": "T_rcs", "AresiVehicle": "r_eci_x", "AresiController": "delta_y_cmd"}[name]]
    script = start(u)
    for k, case in enumerate(cases):
        _, edit, word, _ = CASES[case]
        f = tmp_path / f"forged-{k}.bin"
        f.write_bytes(forged(saved[name], name, edit, word))
        script += [f"getr 0 {probe}", f"restore 0 2 {f}", "setstate 0 2", f"getr 0 {probe}"]
    run = run_host(any_host, script + ["step 0 0.01 0.01", "free 0"], tmp_path, env={"ARESI_LOADER_FAST_PATH": fast})
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("restore") == ["3"] * len(cases), run.lines
    errors = run.logs(r"^LOG a 3 ")
    assert len(errors) == 2 * len(cases), run.lines  # per case the refusal, then the state slot it left empty
    got = [ln.split()[3] for ln in run.lines if ln.startswith("getr")]
    for k, case in enumerate(cases):
        refusal, empty = errors[2 * k], errors[2 * k + 1]
        assert re.search(CASES[case][3], refusal), (case, refusal)
        assert "is not a live FMU state" in empty, (case, empty)
        assert got[2 * k] == got[2 * k + 1], (case, run.lines)  # nothing of the state was applied
    assert run.calls("step") == ["0", "0"], run.lines


def test_the_same_state_unforged_restores(any_host, any_roles, saved, tmp_path):
    """The control case: the re-encoded state with no edit restores and steps."""
    for name, u in ((n, any_roles[n]) for n in ROLES):
        f = tmp_path / f"{name}.bin"
        f.write_bytes(forged(saved[name], name, lambda p: None))
        run = run_host(any_host, start(u) + [f"restore 0 2 {f}", "setstate 0 2", "step 0 0.01 0.01", "free 0"], tmp_path)
        assert run.returncode == 0 and run.calls("restore") == ["0"] and run.calls("setstate") == ["0"], run.lines
        assert run.calls("step") == ["0", "0"], run.lines


@pytest.mark.parametrize("fast", ["1", "0"])
def test_a_model_refusal_at_initialization_is_an_error_and_the_instance_resets(fast, any_host, fmu_dir, tmp_path):
    """The guidance given a lift-off position of zero (a host that writes 0 into every input, as
    syssimx does) refuses to initialize: fmi2Error with the model's message, and after fmi2Reset the
    same instance initializes with a real position and steps."""
    u = unpack(any_host.fmu(fmu_dir, "AresiGuidance"), tmp_path / "g")
    pos = [u.vr[f"r_eci_{k}"] for k in "xyz"]
    real = (-8.7899e4, -1.8385e7, 9.9605e6)
    script = [f"load 0 {u.dir} {u.id}", f"inst 0 g {u.guid} 0", "setup 0 0", "enter 0",
              *[f"setr 0 {vr} 0" for vr in pos], "exit 0", "step 0 0 0.01", "reset 0", "setup 0 0", "enter 0",
              *[f"setr 0 {vr} {x}" for vr, x in zip(pos, real)], "exit 0", "step 0 0 0.01", "free 0"]
    run = run_host(any_host, script, tmp_path, env={"ARESI_LOADER_FAST_PATH": fast})
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("exit") == ["3", "0"], run.lines
    assert run.calls("reset") == ["0"] and run.calls("step") == ["3", "0"], run.lines
    assert any("inside the Earth" in ln for ln in run.logs(r"^LOG g 3 ")), run.lines
    assert not run.logs(r"^LOG g 4 "), run.lines
