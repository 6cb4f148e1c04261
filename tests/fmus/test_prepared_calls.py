"""The prepared reads and writes a host in this process takes (value_reader, real_writer) against
pythonfmu's own fmi2GetReal/fmi2GetInteger/fmi2SetReal, variable by variable, on two instances of
every wrapper driven alike."""

from __future__ import annotations

import random

import pytest
from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality
from pythonfmu.variables import Integer, Real

from aresi_cosim.orchestrator.aresi import fmu_specs

WRAPPERS = list(dict.fromkeys(spec.wrapper_class() for spec in fmu_specs()))


def started(cls):
    """An instance initialized at the nominal lift-off state (the start values its FMU declares)."""
    from aresi_cosim.orchestrator.aresi.system.liftoff import liftoff_inputs
    s = cls(instance_name="i")
    s.model.set(**{k: v for k, v in liftoff_inputs()[s.model.interface.role].items() if k in s.model.interface.by_name})
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    return s


def reference_read(s, vrs):
    """pythonfmu's get_real / get_integer, one variable at a time."""
    return [(Fmi2Slave.get_integer if isinstance(s.vars[vr], Integer) else Fmi2Slave.get_real)(s, [vr])[0]
            for vr in vrs]


@pytest.mark.parametrize("cls", WRAPPERS, ids=lambda c: c.__name__)
def test_prepared_writes_and_reads_give_what_pythonfmu_gives(cls):
    ours, ref = started(cls), started(cls)
    inputs = [v.value_reference for v in ours.vars.values()
              if isinstance(v, Real) and v.causality == Fmi2Causality.input]
    every = [v.value_reference for v in ours.vars.values() if isinstance(v, (Real, Integer))]
    assert inputs
    write, read = ours.real_writer(inputs), ours.value_reader(every)
    start = Fmi2Slave.get_real(ref, inputs)
    rng = random.Random(7)
    t = 0.0
    for _ in range(5):
        values = [x * (1.0 + 0.01 * rng.uniform(-1, 1)) + 1e-3 * rng.uniform(-1, 1) for x in start]
        Fmi2Slave.set_real(ref, inputs, values)
        write(iter(values))  # any iterable, as the in-process backend hands it a map
        got, want = read(), reference_read(ref, every)
        assert got == want
        assert all(type(x) is int for x, vr in zip(got, every) if isinstance(ours.vars[vr], Integer))
        assert ours.do_step(t, 0.01) and ref.do_step(t, 0.01)
        t += 0.01
    assert read() == reference_read(ref, every)  # outputs after the last step, from the same state


def test_the_mixed_read_is_what_a_master_takes_from_guidance():
    """Guidance's flight phase is an Integer output: the in-process backend's reader takes it with
    Reals before and after it in one prepared call, in the order asked, the phase as int, each value
    what pythonfmu's get_real or get_integer gives for it alone."""
    from aresi_cosim.orchestrator.cosim.backends.inprocess import InProcessSlave
    (cls,) = [c for c in WRAPPERS if c.__name__ == "GuidanceFMU"]
    s = InProcessSlave(cls, "guidance")
    ints = [n for n in s.outputs if s.types[n] == "Integer"]
    reals = [n for n in s.outputs if s.types[n] == "Real"]
    assert ints and len(reals) > 1
    names = [reals[0], *ints, *reals[1:]]
    from aresi_cosim.orchestrator.aresi.system.liftoff import liftoff_inputs
    lift = liftoff_inputs()["guidance"]
    s.set(list(lift), list(lift.values()))
    s.enter_initialization(0.0)
    s.exit_initialization()
    read = s.reader(names)
    for k in range(3):
        got = list(read())
        assert got == reference_read(s.slave, [s.vr[n] for n in names])
        assert all(type(got[names.index(n)]) is int for n in ints)
        s.step(0.01 * k, 0.01)


def test_a_prepared_write_of_an_output_goes_through_its_setter():
    """Only inputs and parameters are set in one update; anything else keeps its own setter."""
    s = started(WRAPPERS[0])
    out = [v.value_reference for v in s.vars.values() if isinstance(v, Real) and v.causality == Fmi2Causality.output]
    s._dirty = False
    s.real_writer(out[:1])([1.5])
    assert s._dirty is False  # an output's setter does not mark the outputs stale
    assert s.model.__dict__[s.vars[out[0]].name] == 1.5


def test_a_prepared_call_refuses_an_unknown_reference():
    s = started(WRAPPERS[0])
    with pytest.raises(KeyError):
        s.value_reader([10 ** 6])
    with pytest.raises(KeyError):
        s.real_writer([10 ** 6])


@pytest.mark.parametrize("cls", WRAPPERS, ids=lambda c: c.__name__)
def test_a_prepared_write_still_lands_after_a_state_is_restored(cls):
    s = started(cls)
    inputs = [v.value_reference for v in s.vars.values() if isinstance(v, Real) and v.causality == Fmi2Causality.input]
    write = s.real_writer(inputs)
    saved = s._fmu_state_from_bytes(s._fmu_state_to_bytes(s._get_fmu_state()))
    s._set_fmu_state(saved)
    values = [x + 1e-3 for x in Fmi2Slave.get_real(s, inputs)]
    write(values)
    assert Fmi2Slave.get_real(s, inputs) == values


def test_the_integer_reader_is_pythonfmus_get_integer_and_refuses_a_real():
    """The FMU loader's fast path reads Integers through integer_reader: guidance's phase as int, the
    value pythonfmu's get_integer gives, and a Real's reference refused when the list is prepared."""
    (cls,) = [c for c in WRAPPERS if c.__name__ == "GuidanceFMU"]
    s = started(cls)
    ints = [v.value_reference for v in s.vars.values() if isinstance(v, Integer)]
    reals = [v.value_reference for v in s.vars.values() if isinstance(v, Real)]
    assert ints and reals
    read = s.integer_reader(ints)
    got = read()
    assert got == Fmi2Slave.get_integer(s, ints) and all(type(x) is int for x in got)
    with pytest.raises(KeyError):
        s.integer_reader([ints[0], reals[0]])
