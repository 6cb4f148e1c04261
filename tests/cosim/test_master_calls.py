"""The master's calls per communication point: one set per pull of a component's inputs, one read of a
source until it changes; and the values it passes are the ones a fresh read gives at every point."""

from __future__ import annotations

from aresi_cosim.orchestrator.cosim.master import Master
from aresi_cosim.orchestrator.cosim.recorder import Recorder
from aresi_cosim.orchestrator.cosim.wiring import Connection, Wiring


class Slave:
    """y = k * u + x (feedthrough when k != 0), x' = 1 (x = time); counts its get and set calls."""

    def __init__(self, inputs, outputs, k=0.0):
        self.inputs, self.outputs, self.k = list(inputs), list(outputs), k
        self.feedthrough_inputs = set(self.inputs) if k else set()
        self.u = dict.fromkeys(self.inputs, 0.0)
        self.x = 0.0
        self.gets = self.sets = 0

    def set(self, names, values):
        self.sets += 1
        self.u.update(zip(names, values))

    @property
    def vr(self):
        return {n: k for k, n in enumerate(self.inputs + self.outputs)}

    def reader(self, names):
        return lambda: self.get(names)

    def get(self, names):
        self.gets += 1
        s = sum(self.u.values())
        return [self.k * s + self.x + i for i, _ in enumerate(names)]

    def enter_initialization(self, t0):
        self.x = t0

    def exit_initialization(self):
        pass

    def evaluate(self):
        pass

    def step(self, t, h):
        self.x = t + h


def system():
    """a feeds b and c (two outputs each); b and c both feed d, which feeds a back (late); e, which has
    no inputs (so only its steps change it), feeds b too."""
    s = {"a": Slave(["fb"], ["y1", "y2"]), "b": Slave(["u", "w"], ["y"], k=2.0), "c": Slave(["u1", "u2"], ["y"], k=3.0),
         "d": Slave(["p", "q"], ["y"], k=1.0), "e": Slave([], ["y"])}
    conns = [Connection("a", "y1", "b", "u"), Connection("a", "y1", "c", "u1"), Connection("a", "y2", "c", "u2"),
             Connection("b", "y", "d", "p"), Connection("c", "y", "d", "q"), Connection("d", "y", "a", "fb"),
             Connection("e", "y", "b", "w")]
    return s, conns


def test_one_set_per_pull_and_one_read_per_source_until_it_changes():
    s, conns = system()
    m = Master(s, Wiring(conns, {}), "jacobi")
    seen = []
    m.run(0.0, 1.0, 0.1, lambda t, _m: seen.append(t))
    # per point a is pulled twice (early, and late once d is final), b, c and d once; initialisation
    # adds two passes over all and the late pull of a. d's two sources are set in one call, not two
    n = len(seen)
    assert n == 11
    assert [s[k].sets for k in "abcde"] == [2 * n + 3, n + 2, n + 2, n + 2, 0]
    # a is read once per point though b and c both take it (3 connections); d twice: before its own
    # update (a's early pull) and after it (the late pull); e, never set, once after each of its steps
    assert [s[k].gets for k in "abcde"] == [n + 2, n + 2, n + 2, 2 * n + 2, n + 2]


def test_the_values_passed_are_those_of_a_fresh_read():
    """The same system with every cache bypassed (each pull reads its sources afresh) gives the same inputs
    at every point; with the reads kept across steps (the invalidation removed) it does not, as e
    shows."""
    def inputs_over_run(fresh: bool):
        s, conns = system()
        m = Master(s, Wiring(conns, {}), "jacobi")
        if fresh is None:  # the control: values kept across steps
            m._changed = lambda name: None
        elif fresh:
            m._changed = lambda name: m._values.clear()
            original = m._pull_inputs

            def pull(name):
                m._values.clear()
                original(name)
            m._pull_inputs = pull
        rows = []
        m.run(0.0, 1.0, 0.1, lambda t, _m: rows.append((t, *(v for k in "abcd" for v in s[k].u.values()))))
        return rows
    cached, fresh = inputs_over_run(False), inputs_over_run(True)
    assert cached == fresh
    assert inputs_over_run(None) != cached
    assert all(v > 0 for v in cached[-1][1:])  # every input carries a value that moved off its start


def test_the_recorder_shares_the_reads_of_the_point():
    """Recording every output: a component the connections read after its last change is not read
    again (b, c, d, e), one whose inputs the late pull has just set is (a); the rows are those of a
    recorder reading on its own."""
    def recorded(shared: bool):
        s, conns = system()
        record = {k: list(v.outputs) for k, v in s.items()}
        m = Master(s, Wiring(conns, {}), "jacobi", reads=record if shared else None)
        rec = Recorder(s, record, 11, master=m if shared else None)
        m.run(0.0, 1.0, 0.1, rec)
        return rec.rows.tolist(), [s[k].gets for k in "abcde"]
    rows, gets = recorded(True)
    alone_rows, alone_gets = recorded(False)
    n = 11
    assert rows == alone_rows
    assert gets == [2 * n + 2, n + 2, n + 2, 2 * n + 2, n + 2]
    assert alone_gets == [gets[0], *(g + n for g in gets[1:])]  # reading alone: one more get per point each


def test_describe_says_no_step_for_a_default_experiment_without_one(fmu_dir, tmp_path):
    import re
    import zipfile

    from aresi_cosim.orchestrator.cosim.backends.fmu import describe
    src, dst = fmu_dir / "AresiRCS.fmu", tmp_path / "AresiRCS.fmu"
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for item in a.infolist():
            data = a.read(item)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb'\sstepSize="[^"]*"', b"", data)
            b.writestr(item, data)
    line = next(ln for ln in describe(dst).splitlines() if "default experiment" in ln)
    assert line.strip() == "default experiment: start 0.0 s, stop 120.0 s, no step"


def test_an_event_of_any_type_prints():
    from aresi_cosim.orchestrator.cosim.master import Event
    assert str(Event(1.0, "a", "s", "hello")) == "t = 1 s: a.s = 'hello'"
    assert str(Event(2.0, "a", "b", 3.5)) == "t = 2 s: a.b = 3.5"


def test_enumerations_go_through_the_integer_calls_and_strings_arrive_as_text(fmu_dir):
    """FMI 2.0 sets and gets an Enumeration with fmi2SetInteger/fmi2GetInteger; a String comes back
    from fmpy as the bytes of a C string and is text from here on (the calls recorded by a stand-in
    for fmpy's FMU object, on a real FmuSlave)."""
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave

    class Calls:
        def __init__(self):
            self.made = []

        def __getattr__(self, name):
            def call(*args):
                self.made.append((name, *args))
                return {"getInteger": [2], "getString": [b"hello"], "getBoolean": [True], "getReal": [1.5]}.get(name)
            return call

    s = FmuSlave(fmu_dir / "AresiRCS.fmu", "x")
    real = s.fmu
    try:
        s.types = {**s.types, "T_rcs_cmd": "Enumeration", "T_disturbance": "String"}
        s.fmu = Calls()
        s.set(["T_rcs_cmd", "T_disturbance"], [2, b"hello"])
        assert s.fmu.made == [("setInteger", [s.vr["T_rcs_cmd"]], [2]), ("setString", [s.vr["T_disturbance"]], ["hello"])]
        assert s.get(["T_rcs_cmd", "T_disturbance"]) == [2, "hello"]
    finally:
        s.fmu = real
        s.close()


def test_an_algorithm_is_a_class_the_master_takes_by_name_or_as_an_instance():
    """A third algorithm is a class of its own: here Jacobi that counts its points. Given as an
    instance it runs exactly as the named one (the same inputs at every point); an unknown name is
    refused naming both."""
    import pytest

    from aresi_cosim.orchestrator.cosim.algorithms import ALGORITHMS, Jacobi
    from aresi_cosim.orchestrator.cosim.errors import InvalidInput

    class Counting(Jacobi):
        points = 0

        def point(self, master, *args):
            Counting.points += 1
            return super().point(master, *args)

    def run(algorithm):
        s, conns = system()
        m = Master(s, Wiring(conns, {}), algorithm)
        seen = []
        m.run(0.0, 1.0, 0.1, lambda t, _m: seen.append([dict(s[k].u) for k in "abcd"]))
        return seen

    assert sorted(ALGORITHMS) == ["gauss-seidel", "jacobi"]
    assert run(Counting()) == run("jacobi") != run("gauss-seidel")
    assert Counting.points == 10  # the points before the stop time; the last is only observed
    s, conns = system()
    with pytest.raises(InvalidInput, match=r"unknown algorithm 'newton': use 'jacobi' or 'gauss-seidel'"):
        Master(s, Wiring(conns, {}), "newton")
