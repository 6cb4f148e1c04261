"""The model descriptions' dependencies: every Outputs and InitialUnknowns entry of every FMU lists
what it depends on, read back with fmpy and checked against the components' own declarations, and
the declarations against the models themselves (an input changed, before or after initialization,
moves only the outputs declared to depend on it)."""

from __future__ import annotations

import math

import pytest

from aresi_cosim.orchestrator.aresi import fmu_specs

SPECS = {spec.fmu_name: spec for spec in fmu_specs()}


@pytest.mark.parametrize("name", SPECS)
def test_every_output_and_initial_unknown_lists_its_dependencies(fmu_dir, name):
    from fmpy import read_model_description
    md = read_model_description(str(fmu_dir / f"{name}.fmu"))
    itf = SPECS[name].wrapper_class().model_class.interface
    params = {p.name for p in itf.parameters}
    assert md.outputs and md.initialUnknowns
    for u in md.outputs:
        declared = itf.by_name[u.variable.name]
        assert u.dependencies is not None, u.variable.name
        assert [d.name for d in u.dependencies] == [n for n in (v.name for v in itf.variables)
                                                   if n in declared.depends_on]
    for u in md.initialUnknowns:
        declared = itf.by_name[u.variable.name]
        assert u.dependencies is not None, u.variable.name
        got = {d.name for d in u.dependencies}
        assert got == params | set(declared.initial_dependencies), u.variable.name


def _nominal_t0():
    """Each role's inputs and parameters as the nominal ascent has them at t = 0."""
    from aresi_cosim.orchestrator.aresi.runs import runner
    from aresi_cosim.orchestrator.cosim.system import System
    kept = {}
    close = System.close
    System.close = lambda self: kept.update(self.slaves)
    try:
        runner.run("nominal", stop_time=0.01, reuse=False, backend="inprocess")
    finally:
        System.close = close
    return {role: ({n: s.slave.model.get(n) for n in s.inputs}, {n: s.slave.model.get(n) for n in s.parameters},
                   type(s.slave)) for role, s in kept.items()}


def _perturbed(inputs: dict, name: str) -> dict:
    """One input changed a little; a quaternion input turned by a small rotation (all four of it
    change, kept unit), since a model refuses a quaternion that is not one."""
    out = dict(inputs)
    quat = [f"q{k}{name[2:]}" for k in (1, 2, 3, 4)]
    if _is_quaternion_part(name) and all(q in inputs for q in quat):
        q = [inputs[n] for n in quat]
        a = 1e-3  # a rotation of 2 mrad about x: q' = q (x) (sin a, 0, 0, cos a)
        q1, q2, q3, q4 = q
        new = (q4 * math.sin(a) + q1 * math.cos(a), q2 * math.cos(a) + q3 * math.sin(a),
               q3 * math.cos(a) - q2 * math.sin(a), q4 * math.cos(a) - q1 * math.sin(a))
        out.update(zip(quat, new))
        return out
    out[name] = inputs[name] * 1.001 + 1e-3
    return out


def _is_quaternion_part(name: str) -> bool:
    """q1..q4, q1m..q4m, q1c..q4c (not the pitch rate q)."""
    return len(name) >= 2 and name[0] == "q" and name[1] in "1234"


def _quat_group(itf, name):
    if _is_quaternion_part(name):
        group = {f"q{k}{name[2:]}" for k in (1, 2, 3, 4)}
        if group <= set(itf.by_name):
            return group
    return {name}


@pytest.fixture(scope="module")
def nominal_t0():
    return _nominal_t0()


@pytest.mark.parametrize("role", ["vehicle", "guidance", "controller", "rcs", "flex"])
def test_the_declared_dependencies_cover_what_the_models_do(role, nominal_t0):
    inputs, params, cls = nominal_t0[role]
    itf = cls.model_class.interface

    def model(values):
        m = cls.model_class(**cls.parameter_defaults)
        m.set(**params)
        m.set(**values)
        m.initialize(0.0)
        return m

    def outputs(m):
        return {v.name: m.get(v.name) for v in itf.outputs}

    base = outputs(model(inputs))
    assert base, role
    for name in inputs:
        group = _quat_group(itf, name)
        moved = outputs(model(_perturbed(inputs, name)))
        for o, x in moved.items():
            if x != base[o]:  # at the end of initialization
                assert group & set(itf.by_name[o].initial_dependencies), (role, name, o)
        # and after initialization, through evaluate() at the same time point
        m = model(inputs)
        before = outputs(m)
        m.set(**{k: v for k, v in _perturbed(inputs, name).items() if k in group})
        m.evaluate()
        for o, x in outputs(m).items():
            if x != before[o]:
                assert group & set(itf.by_name[o].depends_on), (role, name, o)


def test_the_guidance_latches_its_liftoff_state_at_initialization(nominal_t0):
    """The declared initialization dependencies are real: the launch azimuth follows the liftoff
    position, the commanded attitude at t = 0 the liftoff attitude."""
    inputs, params, cls = nominal_t0["guidance"]
    m0 = cls.model_class(**cls.parameter_defaults)
    m0.set(**params, **inputs)
    m0.initialize(0.0)
    m1 = cls.model_class(**cls.parameter_defaults)
    m1.set(**params, **_perturbed(inputs, "r_eci_z"))
    m1.initialize(0.0)
    assert m1.launch_azimuth != m0.launch_azimuth
    m2 = cls.model_class(**cls.parameter_defaults)
    m2.set(**params, **_perturbed(inputs, "q1"))
    m2.initialize(0.0)
    assert (m2.q1c, m2.q4c) != (m0.q1c, m0.q4c)


@pytest.mark.parametrize("kind", ["initialUnknowns", "outputs"])
def test_the_ares_i_system_has_no_loop_in_the_declared_dependencies(fmu_dir, kind):
    """The graph a host builds from the five role FMUs' model descriptions and the Ares-I connections
    (an output -> the input it feeds; an input -> each output that declares it) has no cycle, at
    initialization or while stepping: a host that orders the calls from it finds an order."""
    from graphlib import CycleError, TopologicalSorter

    from fmpy import read_model_description

    from aresi_cosim.orchestrator.aresi.system.catalogue import WRAPPERS
    from aresi_cosim.orchestrator.aresi.system.roles import aresi_wiring_for
    graph = TopologicalSorter()
    for role, (_, name) in WRAPPERS.items():
        md = read_model_description(str(fmu_dir / f"{name}.fmu"))
        for u in getattr(md, kind):
            for d in u.dependencies:
                if d.causality == "input":
                    graph.add((role, u.variable.name), (role, d.name))
    for c in aresi_wiring_for(lambda i, v: True).connections:
        graph.add((c.dst, c.dst_var), (c.src, c.src_var))
    try:
        order = list(graph.static_order())
    except CycleError as exc:
        pytest.fail(f"a loop in the declared {kind}: {exc.args[1]}")
    assert ("vehicle", "r_eci_x") in order


def test_the_system_fmu_declares_what_its_outputs_depend_on_and_does_it(fmu_dir):
    """AresISystem.fmu: every Outputs and InitialUnknowns entry lists its dependencies; while stepping
    only rcs.T_rcs depends on the system's input rcs.T_disturbance, and a changed disturbance, set
    between two steps, moves rcs.T_rcs and no other output before the next step."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = fmu_dir / "AresISystem.fmu"
    md = read_model_description(str(path))
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    direct = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert all(u.dependencies is not None for u in (*md.outputs, *md.initialUnknowns))
    assert direct.pop("rcs.T_rcs") == ["rcs.T_disturbance"] and not any(direct.values())
    for u in md.initialUnknowns:
        assert params <= {d.name for d in u.dependencies}, u.variable.name
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="s")
    f.instantiate(loggingOn=False)
    try:
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        f.doStep(0.0, 0.01)
        before = dict(zip(outs, f.getReal([vr[n] for n in outs])))
        f.setReal([vr["rcs.T_disturbance"]], [5000.0])
        after = dict(zip(outs, f.getReal([vr[n] for n in outs])))
        assert [n for n in outs if after[n] != before[n]] == ["rcs.T_rcs"]
        assert after["rcs.T_rcs"] - before["rcs.T_rcs"] == pytest.approx(5000.0)
        f.terminate()
    finally:
        f.freeInstance()


@pytest.mark.parametrize("role", ["vehicle", "guidance", "controller", "rcs", "flex"])
def test_a_role_fmu_alone_starts_where_the_nominal_ascent_starts(role, fmu_dir):
    """Nothing connected, nothing set: the FMU's inputs take their start values, which are the nominal
    system's at lift-off, so its outputs at t = 0 are those of the nominal ascent at t = 0 (a host that
    initializes each FMU on its own gets the lift-off state, not zeros)."""
    from aresi_cosim.orchestrator.aresi import run
    from aresi_cosim.orchestrator.aresi.system.catalogue import WRAPPERS
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave
    nominal = run("nominal", stop_time=0.01, backend="inprocess")
    s = FmuSlave(fmu_dir / f"{WRAPPERS[role][1]}.fmu", role)
    try:
        s.initialize(0.0)
        got = dict(zip(s.outputs, s.get(s.outputs)))
    finally:
        s.close()
    compared = [o for o in got if f"{role}.{o}" in nominal.columns]
    assert compared
    for o in compared:
        assert got[o] == nominal[f"{role}.{o}"][0], (o, got[o], nominal[f"{role}.{o}"][0])
