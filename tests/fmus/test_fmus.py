"""FMU-boundary tests: validation, equality with the in-process wrappers, state round trip,
independence of instances and builds, error statuses, and another importer (libcosim)."""

import math
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from aresi_cosim.orchestrator.aresi import ROLES, WRAPPERS, run, wrapper_class
from aresi_cosim.orchestrator.cosim.backends.fmu import FmuError, FmuSlave
from aresi_cosim.fmus.build import FmuSpec, build, bundled_sources

from aresi_cosim.orchestrator.aresi import fmu_specs  # noqa: E402

NAMES = [spec.fmu_name for spec in fmu_specs()]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_reports_no_problem(fmu_dir, name):
    assert validate_fmu(str(fmu_dir / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", NAMES)
def test_model_description_is_complete(fmu_dir, name):
    """Every variable has a description; every Real a unit defined in UnitDefinitions; outputs list
    their dependencies; InitialUnknowns and DefaultExperiment are present; state handling declared."""
    from fmpy import read_model_description
    md = read_model_description(str(fmu_dir / f"{name}.fmu"))
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description
        if v.type == "Real":
            assert v.unit in units, v.name
    for u in md.unitDefinitions:
        if u.name == "ft":
            assert math.isclose(u.baseUnit.factor, 0.3048) and u.baseUnit.m == 1
        if u.name == "lbf":
            assert math.isclose(u.baseUnit.factor, 4.4482216152605) and (u.baseUnit.kg, u.baseUnit.m,
                                                                         u.baseUnit.s) == (1, 1, -2)
    assert md.outputs and all(o.dependencies is not None for o in md.outputs)
    assert md.initialUnknowns
    assert float(md.defaultExperiment.stepSize) == 0.01
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.author and md.version


def test_feedthrough_is_declared_where_it_is(fmu_dir):
    """The vehicle's outputs depend on its state only; the controller's gimbal command on its inputs."""
    v = FmuSlave(fmu_dir / "AresiVehicle.fmu", "v")
    c = FmuSlave(fmu_dir / "AresiController.fmu", "c")
    try:
        assert v.feedthrough_inputs == set()
        assert {"q2m", "qm", "q2c"} <= c.feedthrough_inputs
    finally:
        v.close()
        c.close()


@pytest.fixture(scope="module")
def recorded():
    """All inputs and outputs of every role over 3 s of the nominal closed loop, in-process."""
    rec = {}
    for role in ROLES:
        itf = wrapper_class(role).model_class.interface
        rec[role] = [v.name for v in itf.inputs] + [v.name for v in itf.outputs]
    return run("nominal", stop_time=3.0, record=rec, backend="inprocess")


@pytest.mark.parametrize("role", ROLES)
def test_each_fmu_alone_equals_the_in_process_component(fmu_dir, recorded, role):
    """Each FMU alone, driven through fmpy with the recorded input signals, gives bit-identical outputs."""
    itf = wrapper_class(role).model_class.interface
    inputs = [v.name for v in itf.inputs]
    outputs = [v.name for v in itf.outputs]
    s = FmuSlave(fmu_dir / f"{WRAPPERS[role][1]}.fmu", role)
    try:
        t = recorded.time
        u = np.column_stack([recorded[f"{role}.{n}"] for n in inputs])
        y = np.column_stack([recorded[f"{role}.{n}"] for n in outputs])
        s.set(inputs, list(u[0]))
        s.initialize(0.0)
        for k in range(len(t)):
            s.set(inputs, list(u[k]))
            np.testing.assert_array_equal(np.array(s.get(outputs), dtype=float), y[k], err_msg=f"t = {t[k]}")
            if k + 1 < len(t):
                s.step(k * recorded.step, recorded.step)  # the master's t0 + n h and h, not differences
    finally:
        s.close()


def vehicle_run(slave, t0, t1, h=0.01):
    n0, n1 = round(t0 / h), round(t1 / h)
    for n in range(n0, n1):
        slave.step(n * h, h)
    return np.array(slave.get(slave.outputs), dtype=float)


def test_state_round_trip_20_to_50_s(fmu_dir):
    """Vehicle FMU with a held gimbal command: run to 20 s, get and serialize the state, run to 50 s;
    restore the state (in a new instance) and run again to 50 s: the two results are identical.
    (Open loop, this vehicle tumbles and comes down at 59.2 s, where the FMU refuses to go on.)"""
    a = FmuSlave(fmu_dir / "AresiVehicle.fmu", "a")
    b = FmuSlave(fmu_dir / "AresiVehicle.fmu", "b")
    try:
        a.set(["delta_y_cmd", "delta_z_cmd", "T_rcs"], [0.002, -0.001, 500.0])
        a.initialize(0.0)
        vehicle_run(a, 0.0, 20.0)
        state = a.get_state()
        first = vehicle_run(a, 20.0, 50.0)
        b.set(["delta_y_cmd", "delta_z_cmd", "T_rcs"], [0.002, -0.001, 500.0])
        b.initialize(0.0)
        b.set_state(state)
        second = vehicle_run(b, 20.0, 50.0)
        np.testing.assert_array_equal(first, second)
        assert not np.allclose(first[:3], np.array(a.get(["r_eci_x", "r_eci_y", "r_eci_z"])) * 0)
    finally:
        a.close()
        b.close()


def test_controller_state_covers_filter_memory_and_integral(fmu_dir):
    """Controller FMU: a state taken mid-run and restored reproduces the next outputs exactly, which
    needs the NMP filter memory and the pitch integral in the state."""
    c = FmuSlave(fmu_dir / "AresiController.fmu", "c")
    try:
        c.set(["q2m", "q4m"], [0.01, math.sqrt(1 - 1e-4)])
        c.initialize(0.0)
        for k in range(50):
            c.set(["qm"], [0.01 * math.sin(0.3 * k)])
            c.step(0.01 * k, 0.01)
        st = c.get_state()
        seq1 = []
        for k in range(50, 80):
            c.set(["qm"], [0.01 * math.sin(0.3 * k)])
            seq1.append(c.get(["delta_y_cmd", "delta_z_cmd"]))
            c.step(0.01 * k, 0.01)
        c.set_state(st)
        seq2 = []
        for k in range(50, 80):
            c.set(["qm"], [0.01 * math.sin(0.3 * k)])
            seq2.append(c.get(["delta_y_cmd", "delta_z_cmd"]))
            c.step(0.01 * k, 0.01)
        assert seq1 == seq2
    finally:
        c.close()


def test_two_instances_are_independent(fmu_dir):
    """Two RCS instances in one process with different limits, stepped interleaved."""
    a = FmuSlave(fmu_dir / "AresiRCS.fmu", "a")
    b = FmuSlave(fmu_dir / "AresiRCS.fmu", "b")
    try:
        a.set_parameters({"T_max": 1000.0})
        b.set_parameters({"T_max": 5000.0})
        for s in (a, b):
            s.initialize(0.0)
        a.set(["T_rcs_cmd"], [1e4])
        b.set(["T_rcs_cmd"], [-1e4])
        assert a.get(["T_rcs"]) == [1000.0] and b.get(["T_rcs"]) == [-5000.0]
    finally:
        a.close()
        b.close()


def test_a_build_from_modified_sources_runs_its_own_code(fmu_dir, tmp_path):
    """An RCS FMU built from a copy of the sources whose ideal RCS doubles the torque, loaded next to
    the normal one in this process: each behaves per its own code, under its own package name."""
    files = []
    for rel, data in bundled_sources():
        if rel == "components/rcs/ideal.py":
            data = data.replace(b"+ self.T_disturbance", b"* 2.0 + self.T_disturbance")
            assert b"* 2.0" in data
        files.append((rel, data))
    info = build(FmuSpec("aresi_cosim.fmus.rcs:RcsFMU", name="AresiRCS"), tmp_path, sources=files)
    normal = FmuSlave(fmu_dir / "AresiRCS.fmu", "normal")
    modified = FmuSlave(info["path"], "modified")
    try:
        for s in (normal, modified):
            s.initialize(0.0)
            s.set(["T_rcs_cmd"], [100.0])
        assert normal.get(["T_rcs"]) == [100.0]
        assert modified.get(["T_rcs"]) == [200.0]
        with zipfile.ZipFile(fmu_dir / "AresiRCS.fmu") as z1, zipfile.ZipFile(info["path"]) as z2:
            pk1 = z1.read("resources/slavemodule.txt")
            pk2 = z2.read("resources/slavemodule.txt")
        assert pk1 != pk2
    finally:
        normal.close()
        modified.close()


def test_rebuild_gives_the_same_model_description_but_the_date(fmu_dir, tmp_path):
    import re
    spec = next(s for s in fmu_specs() if s.wrapper == "aresi_cosim.fmus.guidance:GuidanceFMU" and not s.name)
    info = build(spec, tmp_path)
    strip = lambda b: re.sub(rb'generationDateAndTime="[^"]*"', b"", b)  # noqa: E731
    with zipfile.ZipFile(fmu_dir / "AresiGuidance.fmu") as z1, zipfile.ZipFile(info["path"]) as z2:
        assert strip(z1.read("modelDescription.xml")) == strip(z2.read("modelDescription.xml"))
        assert z1.namelist() == z2.namelist()


def test_invalid_parameter_is_refused_with_its_name(fmu_dir):
    """A parameter below its declared minimum: the master's gate refuses it before it is set, and
    set directly (as any host may) the FMU's loader refuses it with fmi2Error and its name. Values
    each within their declaration whose whole the model refuses end fmi2ExitInitializationMode."""
    from aresi_cosim.orchestrator.cosim.values import RefusedValue
    s = FmuSlave(fmu_dir / "AresiVehicle.fmu", "v")
    try:
        with pytest.raises(RefusedValue, match=r"v.inertia_scale = -1.0: below its declared minimum 0"):
            s.set_parameters({"inertia_scale": -1.0})
        with pytest.raises(FmuError, match=r"fmi2SetReal: v.inertia_scale = -1: below its declared minimum 0"):
            s.set(["inertia_scale"], [-1.0])
    finally:
        s.close()
    s = FmuSlave(fmu_dir / "AresiVehicle.fmu", "v")
    try:
        s.set(["r0_eci_x", "r0_eci_y", "r0_eci_z"], [0.0, 0.0, 0.0])
        with pytest.raises(FmuError, match=r"fmi2ExitInitializationMode .*initial position \|r0\| = 0 ft is inside"):
            s.initialize(0.0)
    finally:
        s.close()


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_input_is_refused_with_its_name(fmu_dir, bad):
    s = FmuSlave(fmu_dir / "AresiVehicle.fmu", "v")
    try:
        s.initialize(0.0)
        with pytest.raises(FmuError, match=r"v.delta_y_cmd = (nan|inf): not a finite number"):
            s.set(["delta_y_cmd"], [bad])
        s.step(0.0, 0.01)  # refused, the value changed nothing: the instance goes on
    finally:
        s.close()


def test_negative_step_is_refused(fmu_dir):
    s = FmuSlave(fmu_dir / "AresiGuidance.fmu", "g")
    try:
        s.set(["q1", "q2", "q3", "q4"], [0.0, 0.0, 0.0, 1.0])
        s.set(["r_eci_x", "r_eci_y", "r_eci_z"], [-8.7899e4, -1.8385e7, 9.9605e6])
        s.initialize(0.0)
        with pytest.raises(FmuError, match=r"communicationStepSize -0.01 s: both must be finite and the step not negative"):
            s.step(0.0, -0.01)
    finally:
        s.close()


def test_in_process_and_fmu_backends_agree_on_the_closed_loop(fmu_dir):
    """The whole system for 5 s: the FMU backend equals the in-process backend bit for bit."""
    a = run("nominal", stop_time=5.0, backend="inprocess")
    b = run("nominal", stop_time=5.0, backend="fmu", fmu_dir=fmu_dir)
    for k in a.columns:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.mark.parametrize("role", ROLES)
def test_each_fmu_steps_in_libcosim_like_in_fmpy(fmu_dir, role):
    """Another importer: libcosim (libcosimpy) loads and steps each FMU; with the same held inputs its
    outputs after 20 steps equal fmpy's to 1e-9 relative (1e-12 absolute): libcosim counts time in
    integer nanoseconds, so its communication points differ from n * h in the last bits."""
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    path = fmu_dir / f"{WRAPPERS[role][1]}.fmu"
    inputs = {"vehicle": {"delta_y_cmd": 0.003, "T_rcs": 100.0},
              "guidance": {"r_eci_x": -8.7899e4, "r_eci_y": -1.8385e7, "r_eci_z": 9.9605e6, "q1": 0.0, "q2": 0.0,
                           "q3": 0.0, "q4": 1.0},
              "controller": {"q2m": 0.01, "q4m": math.sqrt(1 - 1e-4), "qm": 0.002},
              "rcs": {"T_rcs_cmd": 1e5},
              "flex": {"F_rkt_z": 3e4, "q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 1.0, "q": 0.01}}[role]
    f = FmuSlave(path, role)
    try:
        f.set(list(inputs), list(inputs.values()))
        f.initialize(0.0)
        for n in range(20):
            f.step(n * 0.01, 0.01)
        ref = f.get(f.outputs)
        vr = [f.vr[n] for n in f.outputs if f.types[n] == "Real"]
        ref = [x for n, x in zip(f.outputs, ref) if f.types[n] == "Real"]
    finally:
        f.close()
    ex = CosimExecution.from_step_size(step_size=int(0.01e9))
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(path), instance_name=role))
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    vrs = {v.name.decode() if isinstance(v.name, bytes) else v.name: v.reference for v in ex.slave_variables(idx)}
    for n, val in inputs.items():
        ex.real_initial_value(idx, vrs[n], float(val))
    ex.step(step_count=20)
    got = obs.last_real_values(idx, vr)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


def test_the_host_process_survives_refused_fmus(fmu_dir):
    """Refused instances (fatal at initialisation, discarded steps) closed and garbage-collected, then
    new instances of the same FMUs: the host process keeps working (pythonfmu 0.7.0's double release
    after fmi2Fatal and its borrowed-reference bug in findClass are worked around)."""
    import gc
    for _ in range(3):
        bad = FmuSlave(fmu_dir / "AresiVehicle.fmu", "bad")
        bad.set(["r0_eci_x", "r0_eci_y", "r0_eci_z"], [0.0, 0.0, 0.0])  # the model refuses it at initialisation
        with pytest.raises(FmuError):
            bad.initialize(0.0)
        bad.close()
        nan = FmuSlave(fmu_dir / "AresiRCS.fmu", "nan")
        nan.initialize(0.0)
        with pytest.raises(FmuError):
            nan.set(["T_rcs_cmd"], [float("nan")])
        with pytest.raises(FmuError):
            nan.step(0.0, -0.01)
        nan.close()
        del bad, nan
        gc.collect()
    ok = FmuSlave(fmu_dir / "AresiVehicle.fmu", "ok")
    try:
        ok.initialize(0.0)
        ok.step(0.0, 0.01)
        assert ok.get(["altitude"])[0] > 300.0
    finally:
        ok.close()
    import ussa1976  # noqa: F401  (a large import that exercises the allocator and the GC)
    gc.collect()


def test_swapping_in_the_degraded_rcs_and_the_roll_drift_controller(fmu_dir):
    """The variant FMUs run in place of the role FMUs: a quarter of the RCS authority limits the roll
    torque of the transition; the roll-drift controller flies the vehicle without roll control."""
    base = run("nominal", stop_time=12.0, backend="fmu", fmu_dir=fmu_dir)
    deg = run("nominal", stop_time=12.0, backend="fmu", fmu_dir=fmu_dir,
              swaps={"rcs": fmu_dir / "AresiRCSDegraded.fmu"})
    assert np.abs(deg["rcs.T_rcs"]).max() <= 0.25 * 3300 * 9 * 2 * (1 + 1e-12)
    assert np.abs(base["rcs.T_rcs"]).max() > np.abs(deg["rcs.T_rcs"]).max()
    alt = run("roll-drift", stop_time=12.0, backend="fmu", fmu_dir=fmu_dir,
              swaps={"controller": fmu_dir / "AresiRollDriftController.fmu"})
    assert np.all(np.isfinite(alt["vehicle.altitude"]))


@pytest.mark.parametrize("choice, says", [("auto", "the vehicle steps in C (_compiled_step"),
                                          ("python", "the vehicle steps in Python (ARESI_VEHICLE_STEP=python)")])
def test_the_vehicle_fmu_carries_its_compiled_step_and_says_which_it_uses(fmu_dir, monkeypatch, choice, says):
    with zipfile.ZipFile(fmu_dir / "AresiVehicle.fmu") as z:
        names = z.namelist()
    assert any(n.endswith("/components/vehicle/compiled_step.c") for n in names)
    assert any("/components/vehicle/_compiled_step" in n and n.endswith(".so") for n in names)
    monkeypatch.setenv("ARESI_VEHICLE_STEP", choice)
    # our master instantiates with logging on and keeps the FMU's messages (fmpy's simulate_fmu with a
    # logger of the caller's would leave fmpy's process-wide logger pointing at it once it is freed)
    s = FmuSlave(fmu_dir / "AresiVehicle.fmu", "v")
    try:
        s.initialize(0.0)
        assert any(says in m for _, _, m in s.messages), s.messages
    finally:
        s.close()
