"""The loader's fast path (fmus/loader/fast_path.c) against pythonfmu's own path, through fmpy in
this process: each test runs on both (ARESI_LOADER_FAST_PATH=1 and =0, read at each
fmi2Instantiate), with the statuses, messages and values pythonfmu gives as the reference."""

from __future__ import annotations

import gc
import itertools
import math
import random
import threading
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2LastSuccessfulTime, fmi2Terminated)
from pythonfmu.enums import Fmi2Status

PATHS = {"fast": "1", "pythonfmu": "0"}
_names = itertools.count()


@pytest.fixture(scope="module")
def unpacked(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("fast-path")
    return {name: Path(extract(str(fmu_dir / f"{name}.fmu"), unzipdir=str(out / name)))
            for name in ("AresiRCS", "AresiGuidance")}


@pytest.fixture(params=list(PATHS))
def path(request, monkeypatch):
    monkeypatch.setenv("ARESI_LOADER_FAST_PATH", PATHS[request.param])
    return request.param


class Host:
    """One instance of an unpacked FMU through fmpy, every message it logs kept as (status, category,
    text)."""

    def __init__(self, folder: Path, name: str = "", logging: bool = True):
        from fmpy import calloc, free

        # a name no other instance of the session has: model_object() finds the object by it
        self.folder, self.name = folder, name or f"x{next(_names)}"
        md = read_model_description(str(folder))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(folder), modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=self.name)
        self.messages: list = []
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = cb
        self.fmu.instantiate(loggingOn=logging, callbacks=cb)

    def _log(self, env, instance, status, category, message):
        self.messages.append((status, (category or b"").decode(), message.decode().replace("%%", "%")))

    def start(self, t0: float = 0.0):
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    @property
    def stub(self):
        import sys
        return sys.modules[(self.folder / "resources" / "slavemodule.txt").read_text().strip()]

    def model_object(self):
        """The model's pythonfmu object behind this instance (the one both paths call)."""
        return next(o for o in gc.get_objects()
                    if type(o).__module__ == self.stub.__name__ and getattr(o, "instance_name", None) == self.name)

    def texts(self, status=None):
        return [m for s, _, m in self.messages if status is None or s == status]


def test_the_path_an_instance_takes_is_said_to_a_host_with_debug_logging(unpacked, path):
    h = Host(unpacked["AresiRCS"])
    said = [m for m in h.texts(Fmi2Status.ok) if m.startswith("fmi2Instantiate:")]
    if path == "fast":
        assert said == [f"fmi2Instantiate: fmi2GetReal, fmi2SetReal, fmi2GetInteger and fmi2DoStep of '{h.name}' take "
                        "the loader's fast path (ARESI_LOADER_FAST_PATH=1)"]
    else:
        assert said == [f"fmi2Instantiate: every call of '{h.name}' goes through pythonfmu (ARESI_LOADER_FAST_PATH=0)"]
    quiet = Host(unpacked["AresiRCS"], logging=False)
    assert quiet.messages == []
    h.fmu.freeInstance()
    quiet.fmu.freeInstance()


def test_the_stub_keeps_no_instance_once_the_loader_has_taken_it(unpacked, path):
    h = Host(unpacked["AresiRCS"]).start()
    assert h.stub._new_instances == {}
    h.fmu.doStep(0.0, 0.01)
    h.fmu.reset()
    assert h.stub._new_instances == {}
    h.fmu.freeInstance()


def _fly(h: Host, commands):
    out = []
    for k, (cmd, dist) in enumerate(commands):
        h.fmu.setReal([h.vr["T_rcs_cmd"], h.vr["T_disturbance"]], [cmd, dist])
        out.append(h.fmu.getReal([h.vr["T_rcs"], h.vr["T_rcs_cmd"]]))
        h.fmu.doStep(0.01 * k, 0.01)
        out.append(h.fmu.getReal([h.vr["T_rcs"]]))
    return out


def test_both_paths_give_the_same_values_to_the_bit(unpacked, monkeypatch):
    """The same commands through an instance on each path, in one process: every value read equal, and
    equal to the command clipped at T_max plus the disturbance (the ideal RCS, computed here)."""
    rng = random.Random(3)
    commands = [(rng.uniform(-9e4, 9e4), rng.uniform(-2e4, 2e4)) for _ in range(60)]
    runs = {}
    for p, value in PATHS.items():
        monkeypatch.setenv("ARESI_LOADER_FAST_PATH", value)
        h = Host(unpacked["AresiRCS"]).start()
        runs[p] = _fly(h, commands)
        h.fmu.freeInstance()
    assert runs["fast"] == runs["pythonfmu"]
    t_max = 60000.0
    for k, (cmd, dist) in enumerate(commands):
        assert runs["fast"][2 * k] == [max(-t_max, min(t_max, cmd)) + dist, cmd]


def test_a_python_exception_is_fatal_after_the_messages_logged_before_it(unpacked, path):
    h = Host(unpacked["AresiRCS"]).start()
    slave = h.model_object()
    model = slave.model

    class Broken(type(model)):
        @property
        def T_rcs(self):
            slave.log("about to fail", Fmi2Status.warning)
            raise ValueError("the torque cannot be computed")

        @T_rcs.setter
        def T_rcs(self, value):
            pass

    model.__class__ = Broken
    with pytest.raises(FMICallException) as e:
        h.fmu.getReal([h.vr["T_rcs"]])
    assert e.value.status == 4  # fmi2Fatal, as pythonfmu maps any exception
    statuses = [s for s, _, _ in h.messages if s != Fmi2Status.ok]
    assert statuses == [Fmi2Status.warning, Fmi2Status.fatal]  # the model's message first
    assert h.texts(Fmi2Status.warning) == ["about to fail"]
    if path == "fast":
        assert h.texts(Fmi2Status.fatal) == [f"fmi2GetReal: Python exception in the model of '{h.name}': "
                                             "ValueError('the torque cannot be computed')"]
    with pytest.raises(FMICallException) as e:
        h.fmu.doStep(0.0, 0.01)
    assert e.value.status == 3  # a fatal instance takes no more calls
    assert "not allowed in the state 'fatal'" in h.texts(Fmi2Status.error)[-1]
    h.fmu.freeInstance()


def test_a_refused_step_is_a_discard_with_terminated_and_the_last_successful_time(unpacked, path):
    h = Host(unpacked["AresiRCS"]).start()
    assert math.isnan(h.fmu.getRealStatus(fmi2LastSuccessfulTime))
    assert not h.fmu.getBooleanStatus(fmi2Terminated)
    h.fmu.doStep(0.0, 0.25)
    assert h.fmu.getRealStatus(fmi2LastSuccessfulTime) == 0.25
    assert not h.fmu.getBooleanStatus(fmi2Terminated)
    slave = h.model_object()

    def refuse(current_time, step_size):
        slave.log(f"refused the step from {current_time:g} s", Fmi2Status.warning)
        return False

    slave.do_step = refuse
    with pytest.raises(FMICallException) as e:
        h.fmu.doStep(0.25, 0.25)
    assert e.value.status == 2  # fmi2Discard
    assert h.texts(Fmi2Status.warning) == ["refused the step from 0.25 s"]
    assert h.fmu.getRealStatus(fmi2LastSuccessfulTime) == 0.25
    assert h.fmu.getBooleanStatus(fmi2Terminated)
    h.fmu.freeInstance()


def test_reset_gives_a_fresh_model_on_the_same_path(unpacked, path):
    """fmi2Reset makes pythonfmu build a new model object: the fast path takes it, and the instance
    then reads what a new instance reads. After a reset the fast path's record of steps starts over
    (pythonfmu's own keeps fmi2Terminated and says 0 s, which FMI's reset to the instantiated state
    does not allow)."""
    h = Host(unpacked["AresiRCS"]).start()
    h.fmu.setReal([h.vr["T_rcs_cmd"]], [1234.5])
    h.fmu.doStep(0.0, 0.01)
    h.fmu.reset()
    said = [m for m in h.texts(Fmi2Status.ok) if m.startswith("fmi2Reset:")]
    assert len(said) == 1 and ("fast path" in said[0]) == (path == "fast")
    h.start()
    fresh = Host(unpacked["AresiRCS"]).start()
    names = [h.vr["T_rcs"], h.vr["T_rcs_cmd"], h.vr["T_max"]]
    assert h.fmu.getReal(names) == fresh.fmu.getReal(names)
    if path == "fast":
        assert math.isnan(h.fmu.getRealStatus(fmi2LastSuccessfulTime))
        assert not h.fmu.getBooleanStatus(fmi2Terminated)
    h.fmu.freeInstance()
    fresh.fmu.freeInstance()


def test_every_list_of_references_reads_right_past_the_prepared_lists_kept(unpacked, path):
    """Seventy different lists of guidance's Real outputs (more than the 64 the fast path keeps per
    instance), each read equal to its variables read one at a time."""
    h = Host(unpacked["AresiGuidance"], logging=False).start()
    md = read_model_description(str(unpacked["AresiGuidance"]))
    reals = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    one = {vr: h.fmu.getReal([vr])[0] for vr in reals}
    rng = random.Random(11)
    for _ in range(70):
        vrs = rng.sample(reals, rng.randint(1, len(reals)))
        assert h.fmu.getReal(vrs) == [one[vr] for vr in vrs]
    h.fmu.freeInstance()


def test_an_integer_output_reads_as_pythonfmu_reads_it(unpacked, monkeypatch):
    phases = {}
    for p, value in PATHS.items():
        monkeypatch.setenv("ARESI_LOADER_FAST_PATH", value)
        h = Host(unpacked["AresiGuidance"], logging=False).start()
        vr = h.vr["phase"]
        got = []
        for k in range(3):
            got.append(h.fmu.getInteger([vr, vr]))
            h.fmu.doStep(0.01 * k, 0.01)
        phases[p] = got
        h.fmu.freeInstance()
    assert phases["fast"] == phases["pythonfmu"]
    assert all(a == b and isinstance(a, int) for a, b in phases["fast"])


def test_an_integer_that_fmi2Integer_cannot_hold_is_refused_not_cut(unpacked, monkeypatch):
    """pythonfmu casts a Python int to a C int (2**40 would read as 0); the fast path refuses it."""
    monkeypatch.setenv("ARESI_LOADER_FAST_PATH", "1")
    h = Host(unpacked["AresiGuidance"]).start()
    h.model_object().model.phase = 2 ** 40
    with pytest.raises(FMICallException) as e:
        h.fmu.getInteger([h.vr["phase"]])
    assert e.value.status == 4
    assert h.texts(Fmi2Status.fatal) == [f"fmi2GetInteger: the model of '{h.name}' gave an Integer outside the "
                                         "range of fmi2Integer"]
    h.fmu.freeInstance()


def test_an_instance_made_on_another_thread_takes_its_own_object(unpacked, path):
    made = {}

    def make():
        made["h"] = Host(unpacked["AresiRCS"]).start()
    t = threading.Thread(target=make)
    t.start()
    t.join()
    h, here = made["h"], Host(unpacked["AresiRCS"]).start()
    h.fmu.setReal([h.vr["T_rcs_cmd"]], [100.0])
    here.fmu.setReal([here.vr["T_rcs_cmd"]], [-200.0])
    assert h.fmu.getReal([h.vr["T_rcs"]]) == [100.0] and here.fmu.getReal([here.vr["T_rcs"]]) == [-200.0]
    assert (h.model_object() is not here.model_object())
    said = [m for m in h.texts(Fmi2Status.ok) if m.startswith("fmi2Instantiate:")]
    assert ("fast path" in said[0]) == (path == "fast")
    h.fmu.freeInstance()
    here.fmu.freeInstance()


@pytest.mark.parametrize("value", ["yes", "2", " 1"])
def test_a_value_of_the_switch_that_is_no_choice_is_refused_at_instantiation(unpacked, monkeypatch, value):
    monkeypatch.setenv("ARESI_LOADER_FAST_PATH", value)
    with pytest.raises(Exception):
        Host(unpacked["AresiRCS"])
    monkeypatch.setenv("ARESI_LOADER_FAST_PATH", "1")
    ok = Host(unpacked["AresiRCS"])  # the refusal changed nothing
    ok.fmu.freeInstance()


def test_the_refusal_names_the_variable_and_its_choices(unpacked, monkeypatch):
    monkeypatch.setenv("ARESI_LOADER_FAST_PATH", "on")
    got = []
    try:
        Host.__init__(h := Host.__new__(Host), unpacked["AresiRCS"])
    except Exception:
        got = h.messages
    assert [(s, m) for s, _, m in got] == [(Fmi2Status.error, "fmi2Instantiate: ARESI_LOADER_FAST_PATH='on' is not a "
                                            "choice: set it to 1 (the loader's fast path) or 0 (every call through "
                                            "pythonfmu), or leave it unset")]


SCENARIOS = ["nominal", "degraded-rcs", "degraded-rcs-roll-drift-controller", "no-nmp-filters", "wind"]


@pytest.mark.slow
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_recorded_signal_is_the_same_on_both_paths_and_in_process(fmu_dir, monkeypatch, scenario):
    """The whole scenario through the FMUs on each loader path and through the in-process backend:
    every recorded signal at every point equal to the bit (the same Python code behind each)."""
    from aresi_cosim.orchestrator.aresi import run

    runs = {}
    for p, value in PATHS.items():
        monkeypatch.setenv("ARESI_LOADER_FAST_PATH", value)
        runs[p] = run(scenario, backend="fmu", fmu_dir=fmu_dir)
    runs["inprocess"] = run(scenario, backend="inprocess", reuse=False)
    ref = runs["inprocess"]
    assert len(ref.time) > 1000 and len(ref.columns) > 60
    for name, res in runs.items():
        assert list(res.columns) == list(ref.columns), name
        assert np.array_equal(res.time, ref.time), name
        for k, v in ref.columns.items():
            assert np.array_equal(np.asarray(res.columns[k]), np.asarray(v)), (name, k)


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    from .c_host import compile_host
    return compile_host(tmp_path_factory.mktemp("host"))


def test_a_c_host_with_no_python_takes_the_fast_path_and_gets_the_same_numbers(c_host, fmu_dir, tmp_path):
    """In a C host the loader starts CPython itself: the fast path works there as in fmpy's process,
    and 100 steps of the vehicle record the same numbers on both paths."""
    from .c_host import run_host, unpack

    u = unpack(fmu_dir / "AresiVehicle.fmu", tmp_path / "vehicle")
    vrs = " ".join(str(u.vr[n]) for n in u.outputs)
    said, data = {}, {}
    for p, value in PATHS.items():
        csv = tmp_path / f"{p}.csv"
        run = run_host(c_host, [f"load 0 {u.dir} {u.id}", f"inst 0 v {u.guid} 1", "setup 0 0", "enter 0", "exit 0",
                                f"run 0 0 0.01 100 {csv} {vrs}", "term 0", "free 0"], tmp_path,
                       env={"ARESI_LOADER_FAST_PATH": value})
        assert run.returncode == 0 and run.calls("run") == ["0"], (run.lines[-5:], run.stderr[-2000:])
        said[p] = run.logs("fmi2Instantiate: ")
        data[p] = csv.read_bytes()
    assert len(said["fast"]) == 1 and "take the loader's fast path (ARESI_LOADER_FAST_PATH=1)" in said["fast"][0]
    assert len(said["pythonfmu"]) == 1 and "goes through pythonfmu (ARESI_LOADER_FAST_PATH=0)" in said["pythonfmu"][0]
    assert data["fast"] == data["pythonfmu"] and data["fast"].count(b"\n") == 100
