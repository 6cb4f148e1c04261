"""Every FMI 2.0 type through the engine, with a compiled FMU of our own (typed_fmu.py): an FMU chained
to a copy of itself across Real, Integer, Enumeration, Boolean and String runs through the API and
`aresi run --ssp`, under Jacobi and Gauss-Seidel, each value arriving unchanged and each output the
value the FMU's definition gives, computed here; an FMU that asks to terminate ends the run cleanly
with its last point, as fmpy's simulate_fmu does; connections FMI does not allow are refused."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.io import loadmat

from aresi_cosim.orchestrator.cli import main
from aresi_cosim.orchestrator.cosim.backends.fmu import FmuDiscard
from aresi_cosim.orchestrator.cosim.formats import load_results
from aresi_cosim.orchestrator.cosim.master import Event
from aresi_cosim.orchestrator.cosim.ssp import EnumerationItem, write_ssp
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import Connection, WiringError

from . import c_fmu, typed_fmu
from .typed_fmu import IN_OF, TYPES, expected

pytestmark = pytest.mark.skipif(c_fmu.compiler() is None, reason="needs a C compiler")

OUTS = ["r_out", "t_out", "i_out", "e_out", "b_out", "s_out"]
INS = ["r_in", "i_in", "e_in", "b_in", "s_in"]
# inputs of A held at values unlike the start values; the String with a comma, a quote and non-ASCII
A_IN = {"r_in": 2.5, "i_in": -7, "e_in": 3, "b_in": False, "s_in": 'wörld, "quoted"'}
A_PAR = {"s_prefix": "A:"}
B_PAR = {"gain": 0.5, "i_offset": 10, "b_invert": True, "s_prefix": "B:"}
H, STOP = 0.1, 1.0


@pytest.fixture(scope="module")
def typed(tmp_path_factory):
    return typed_fmu.build(tmp_path_factory.mktemp("typed"))


def chain_ssp(folder, typed, a_extra=None, b_extra=None, connections=None, name="chain.ssp"):
    """A (inputs held by its parameter binding, e_in by the ssv:Enumeration item's name) -> B, every
    output of A into the input of its type; no step in the SSP (the FMU's DefaultExperiment gives it)."""
    a_bind = {**A_IN, "e_in": EnumerationItem("blue"), **A_PAR, **(a_extra or {})}
    conns = connections if connections is not None else [Connection("A", o, "B", IN_OF[o]) for o in IN_OF]
    return write_ssp(folder / name, "Chain", [("A", typed, a_bind), ("B", typed, {**B_PAR, **(b_extra or {})})],
                     conns, 0.0, None, None)


def fmu_time(k: int) -> float:
    """The FMU's own clock after k steps: it adds h to the time the master passes (t0 + (k-1) h)."""
    return 0.0 if k == 0 else (k - 1) * H + H


def check_chain(cols, n_points, digits=None):
    """Every point against the definition: A from its held inputs, B's inputs equal to A's outputs, B
    from them. cols: {"A.r_out": sequence, ...}. digits: the significant digits the Reals were kept to
    (results.csv writes 10), else every bit."""
    for k in range(n_points):
        t = fmu_time(k)
        a = expected(A_IN, A_PAR, k, t)
        b_in = {IN_OF[o]: a[o] for o in IN_OF}
        b = expected(b_in, B_PAR, k, t)
        for o in OUTS:
            got_a, got_b = cols[f"A.{o}"][k], cols[f"B.{o}"][k]
            if TYPES[o] == "String":
                assert (got_a, got_b) == (a[o], b[o]), (k, o)
            elif TYPES[o] == "Real" and digits:
                assert (float(got_a), float(got_b)) == (float(f"{a[o]:.{digits}g}"), float(f"{b[o]:.{digits}g}")), (k, o)
            else:
                assert float(got_a) == float(a[o]) and float(got_b) == float(b[o]), (k, o, got_a, a[o], got_b, b[o])
        for i in INS:  # what arrived at B is what A sent, unchanged
            src = next(o for o, j in IN_OF.items() if j == i)
            assert cols[f"B.{i}"][k] == cols[f"A.{src}"][k], (k, i)


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_chain_across_every_type_through_the_api(tmp_path, typed, algorithm):
    with System.from_ssp(chain_ssp(tmp_path, typed)) as system:
        assert system.step == H and system.stop_time == STOP  # from the FMUs' DefaultExperiment
        res = system.simulate(algorithm=algorithm, record={"A": OUTS, "B": OUTS + INS})
    assert len(res.time) == 11 and res.time[-1] == pytest.approx(STOP)
    check_chain(res.columns, 11)
    assert res.types["A.s_out"] == "String" and res.types["B.e_in"] == "Enumeration"
    assert res.types["A.b_out"] == "Boolean" and res.types["A.i_out"] == "Integer" and "A.r_out" not in res.types
    assert res.columns["B.s_out"][3] == 'B:A:wörld, "quoted"/3/3'
    assert res.columns["A.e_out"][0] == 3 and res.columns["A.e_out"][1] == 1  # blue, then red


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_chain_across_every_type_through_aresi_run_ssp_in_every_format(tmp_path, typed, algorithm, capsys):
    ssp = chain_ssp(tmp_path, typed)
    out = tmp_path / "run"
    assert main(["run", "--ssp", str(ssp), "--algorithm", algorithm, "--format", "csv,parquet,mat", "--record",
                 "A.*_out", "B.*", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["step_size_s"] == H and summary["terminated_by"] is None
    assert summary["types"]["B.s_out"] == "String" and summary["types"]["B.e_out"] == "Enumeration"
    assert summary["final_values"]["B.s_out"] == 'B:A:wörld, "quoted"/10/10'
    a = expected(A_IN, A_PAR, 10, fmu_time(10))
    b = expected({IN_OF[o]: a[o] for o in IN_OF}, B_PAR, 10, fmu_time(10))
    assert summary["final_values"]["B.b_out"] is b["b_out"] is True
    assert summary["final_values"]["B.i_out"] == b["i_out"] == A_IN["i_in"] + 10 + 10 + 10
    for reader in ("parquet", "csv"):
        if reader == "csv":
            (out / "results.parquet").unlink()
        res = load_results(out)
        check_chain(res.columns, 11, digits=10 if reader == "csv" else None)
        assert res.types["B.s_in"] == "String"
    mat = loadmat(out / "results.mat")
    assert [str(c[0]) for c in mat["B_s_out"][:, 0]][:2] == ['B:A:wörld, "quoted"/0/0', 'B:A:wörld, "quoted"/1/1']
    assert np.array_equal(mat["B_i_out"][:, 0], [A_IN["i_in"] + 2 * k + 10 for k in range(11)])


def test_fmpy_gives_the_same_values_for_one_fmu(tmp_path, typed):
    """The second opinion: fmpy's simulate_fmu and our master on one FMU with every input held. The
    Reals agree to an ulp, not the bit: the FMU adds h to the time a master passes, and fmpy passes its
    own sum of steps where ours passes t0 + n h."""
    start = {**A_IN, **A_PAR, "b_invert": True, "i_offset": 4, "gain": -3.0}
    numbers = [o for o in OUTS if TYPES[o] != "String"]  # simulate_fmu records no String
    ref = simulate_fmu(str(typed), start_values=start, output=numbers, stop_time=STOP, output_interval=H)
    with System.from_ssp(write_ssp(tmp_path / "one.ssp", "One", [("A", typed, start)], [], 0.0, STOP, H)) as s:
        res = s.simulate(record={"A": OUTS})
    assert np.array_equal(ref["time"], res.time)
    for o in numbers:
        ours, theirs = list(res.columns[f"A.{o}"]), list(ref[o])
        if TYPES[o] == "Real":
            assert np.allclose(np.array(ours, float), np.array(theirs, float), rtol=4e-16, atol=0), o
            continue
        assert [float(x) for x in ours] == [float(x) for x in theirs], o


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_an_fmu_that_asks_to_terminate_ends_the_run_cleanly_with_its_last_point(tmp_path, typed, algorithm, capsys):
    ssp = chain_ssp(tmp_path, typed, b_extra={"terminate_at": 0.55})
    out = tmp_path / "ended"
    assert main(["run", "--ssp", str(ssp), "--algorithm", algorithm, "--record", "A.*", "B.*", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "aresi: note: the run ends at t = 0.5 s: B (Typed.fmu) asked to end the simulation at t = 0.5 s" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["error"] is None and summary["stop_time_s"] == 0.5
    assert summary["terminated_by"]["instance"] == "B" and summary["terminated_by"]["time_s"] == 0.5
    res = load_results(out)
    assert res.time[-1] == 0.5 and len(res.time) == 6
    check_chain(res.columns, 6, digits=10)
    assert main(["report", str(out), "--quiet"]) == 0  # the page speaks of a system, not of the Ares-I
    page = (out / "report.html").read_text()
    assert "Complete: 0.5 s simulated, ended at B&#x27;s request." in page or \
        "Complete: 0.5 s simulated, ended at B's request." in page, page[:2000]
    assert "The run ends at t = 0.5 s: B (Typed.fmu) asked to end the simulation" in page
    assert "loss of control" not in page and "scenario" not in page
    # fmpy ends the same FMU at the same time, with the same last values
    ref = simulate_fmu(str(typed), start_values={**A_IN, "terminate_at": 0.55}, output=["r_out"], stop_time=STOP,
                       output_interval=H)
    assert ref["time"][-1] == pytest.approx(0.5)
    assert float(ref["r_out"][-1]) == pytest.approx(expected(A_IN, {}, 5, fmu_time(5))["r_out"], rel=1e-15)


def test_a_discard_without_the_request_stays_an_error(tmp_path, typed):
    with System.from_ssp(chain_ssp(tmp_path, typed, a_extra={"discard_at": 0.55})) as s:
        with pytest.raises(FmuDiscard, match=r"A \(Typed.fmu\): fmi2DoStep from t = 0.5 s by 0.1 s returned "
                                             r"fmi2Discard: the FMU could not complete the step") as ei:
            s.simulate()
    assert ei.value.partial_results.time[-1] == 0.5


def test_events_and_start_values_of_every_type(tmp_path, typed):
    events = [Event(0.3, "A", "s_in", "late"), Event(0.3, "A", "e_in", 1), Event(0.3, "A", "b_in", True),
              Event(0.3, "A", "i_in", 100)]
    with System.from_ssp(chain_ssp(tmp_path, typed)) as s:
        res = s.simulate(events=events, record={"A": OUTS})
    for k, t in enumerate(res.time):
        inputs = {**A_IN, "s_in": "late", "e_in": 1, "b_in": True, "i_in": 100} if t >= 0.3 - 1e-9 else A_IN
        want = expected(inputs, A_PAR, k, fmu_time(k))
        assert [res.columns[f"A.{o}"][k] for o in ("s_out", "i_out")] == [want["s_out"], want["i_out"]], k
        assert res.columns["A.e_out"][k] == want["e_out"] and bool(res.columns["A.b_out"][k]) == want["b_out"], k
    assert str(events[0]) == "t = 0.3 s: A.s_in = 'late'"


@pytest.mark.parametrize("src, dst, factor, message", [
    ("r_out", "i_in", 1.0, "a Real output cannot feed an Integer input"),
    ("i_out", "b_in", 1.0, "an Integer output cannot feed a Boolean input"),
    ("b_out", "r_in", 1.0, "a Boolean output cannot feed a Real input"),
    ("r_out", "s_in", 1.0, "a Real output cannot feed a String input"),
    ("s_out", "s_in", 2.0, "a linear transformation (factor 2, offset 0) applies between Reals only, not from a "
                           "String to a String"),
    ("i_out", "r_in", 2.0, "a linear transformation (factor 2, offset 0) applies between Reals only, not from an "
                           "Integer to a Real"),
], ids=["real-integer", "integer-boolean", "boolean-real", "real-string", "string-scaled", "integer-real-scaled"])
def test_a_connection_fmi_does_not_allow_is_refused_at_set_up(tmp_path, typed, src, dst, factor, message):
    conns = [Connection("A", o, "B", IN_OF[o]) for o in IN_OF if IN_OF[o] != dst]
    conns.append(Connection("A", src, "B", dst, factor=factor))
    with System.from_ssp(chain_ssp(tmp_path, typed, connections=conns)) as s:
        with pytest.raises(WiringError) as ei:
            s.simulate()
    assert str(ei.value) == f"connection A.{src} -> B.{dst}: {message}" or \
        str(ei.value).startswith(f"connection A.{src} -> B.{dst}: {message}"), str(ei.value)


def test_an_integer_or_enumeration_feeds_a_real_exactly(tmp_path, typed):
    conns = [Connection("A", "i_out", "B", "r_in")] + [Connection("A", o, "B", IN_OF[o]) for o in
                                                        ("i_out", "e_out", "b_out", "s_out")]
    with System.from_ssp(chain_ssp(tmp_path, typed, connections=conns)) as s:
        res = s.simulate(record={"A": ["i_out"], "B": ["r_in", "r_out"]})
    assert list(res.columns["B.r_in"]) == [float(v) for v in res.columns["A.i_out"]]
    assert res.columns["B.r_in"][4] == -7 + 4


def test_fmus_that_disagree_on_the_step_are_named_when_none_is_given(tmp_path, typed):
    slow = typed_fmu.build(typed.parent, name="TypedSlow", default_step=0.05)
    ssp = write_ssp(tmp_path / "two.ssp", "Two", [("A", typed, A_IN), ("C", slow, A_IN)], [], 0.0, 1.0, None)
    with System.from_ssp(ssp) as s:
        assert s.step is None
        with pytest.raises(Exception, match=r"Two: no step size given and none in the system's DefaultExperiment; "
                                            r"its FMUs' DefaultExperiments do not agree \(A 0.1 s, C 0.05 s\): give one"):
            s.simulate()
        res = s.simulate(step=0.05)
    assert len(res.time) == 21


def test_a_bad_enumeration_item_is_named_with_the_items(tmp_path, typed):
    with pytest.raises(Exception, match=r"'bleu' is not an item of A.e_in's enumeration \(did you mean 'blue'\?\); "
                                        r"its items: red, green, blue"):
        System.from_ssp(chain_ssp(tmp_path, typed, a_extra={"e_in": EnumerationItem("bleu")}))


def test_the_generic_path_needs_no_vehicle(tmp_path, typed, monkeypatch, capsys):
    """A system without the Ares-I vehicle runs whatever ARESI_VEHICLE_STEP says, and nothing of the
    Ares-I roles appears in what it prints."""
    monkeypatch.setenv("ARESI_VEHICLE_STEP", "no-such-step")
    out = tmp_path / "generic"
    assert main(["run", "--ssp", str(chain_ssp(tmp_path, typed)), "--out", str(out), "--quiet"]) == 0
    assert math.isclose(json.loads((out / "summary.json").read_text())["final_values"]["B.t_out"], 1.0)
    assert main(["run", "nominal", "--stop-time", "0.1", "--out", str(tmp_path / "aresi"), "--quiet"]) == 2
    assert "ARESI_VEHICLE_STEP" in capsys.readouterr().err


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_the_same_chain_in_process(algorithm):
    """The in-process backend carries every type of a model of ours the same way (the colour an
    Integer there: pythonfmu has no Enumeration)."""
    from aresi_cosim.orchestrator.cosim.backends.inprocess import InProcessSlave
    from aresi_cosim.orchestrator.cosim.wiring import Wiring

    from .typed_model import TypedSlave
    slaves = {"A": InProcessSlave(TypedSlave, "A"), "B": InProcessSlave(TypedSlave, "B")}
    system = System(slaves, Wiring([Connection("A", o, "B", IN_OF[o]) for o in IN_OF]), name="InProcess",
                    step=H, stop_time=STOP)
    system.set_start_values("A", A_PAR)
    system.set_start_values("B", B_PAR)
    for var, value in A_IN.items():
        system.hold("A", var, value)
    res = system.simulate(algorithm=algorithm, record={"A": OUTS, "B": OUTS + INS})
    assert len(res.time) == 11
    check_chain(res.columns, 11)
    assert res.types["B.s_out"] == "String" and res.columns["B.s_out"][-1] == 'B:A:wörld, "quoted"/10/10'


@pytest.mark.parametrize("mode, output, why", [
    (1, "b_out", r"A\.b_out = 2 .*not a Boolean \(fmi2True 1 or fmi2False 0\)"),
    (2, "b_out", r"A\.b_out = -1 .*not a Boolean"),
    (3, "e_out", r"A\.e_out = 7 .*no item of its Enumeration type Colour \(red 1, green 2, blue 3\)"),
    (4, "s_out", r"A\.s_out .*a NULL pointer for a String"),
    (5, "s_out", r"A\.s_out = b'caf\\xe9 \\xff' .*not UTF-8"),
])
@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_an_output_fmi_does_not_allow_is_refused_naming_its_sender(mode, output, why, algorithm, tmp_path, typed):
    """An FMU that gives a Boolean other than 0 or 1, an Enumeration value that is no item of its type,
    a NULL String or text that is not UTF-8: the run ends at once with the sending FMU named (not the
    FMU it feeds), nothing recorded or passed on as something else."""
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuError
    with System.from_ssp(chain_ssp(tmp_path, typed, a_extra={"misbehave": mode})) as system:
        with pytest.raises(FmuError, match=why) as ei:
            system.simulate(algorithm=algorithm, record={"A": OUTS, "B": OUTS + INS})
    assert "A (" in str(ei.value) and "B (" not in str(ei.value)


def test_two_different_fmus_of_one_file_name_stay_two_in_an_ssp(tmp_path, typed):
    """A system of two FMUs that share a file name (from two folders) packs both, each component its own."""
    import shutil
    import zipfile
    other = tmp_path / "other" / typed.name
    other.parent.mkdir()
    shutil.copy(typed, other)
    with zipfile.ZipFile(other, "a") as zf:  # another FMU: the same file name, other bytes
        zf.writestr("documentation/note.txt", "a different build")
    ssp = write_ssp(tmp_path / "two.ssp", "Two", [("A", typed, {}), ("B", other, {})], [], 0.0, 0.2, 0.1)
    with zipfile.ZipFile(ssp) as zf:
        fmus = [n for n in zf.namelist() if n.endswith(".fmu")]
        assert len(fmus) == 2
        ssd = zf.read("SystemStructure.ssd").decode()
        sources = re.findall(r'<ssd:Component name="(\w)" source="([^"]+)"', ssd)
        assert len({s for _, s in sources}) == 2
        packed = {name: zf.read(src) for name, src in sources}
    assert packed["A"] == typed.read_bytes() and packed["B"] == other.read_bytes()
    same = write_ssp(tmp_path / "same.ssp", "Same", [("A", typed, {}), ("B", typed, {})], [], 0.0, 0.2, 0.1)
    with zipfile.ZipFile(same) as zf:  # one FMU used twice is packed once
        assert len([n for n in zf.namelist() if n.endswith(".fmu")]) == 1


@pytest.mark.parametrize("text, why", [("a\x00b", "control character U\\+0000"), ("caf\udce9", "lone surrogate U\\+DCE9")])
def test_a_string_start_value_an_ssv_cannot_hold_is_refused_by_the_writer(text, why, tmp_path, typed):
    from aresi_cosim.orchestrator.cosim.ssp import SspError
    with pytest.raises(SspError, match=rf"A\.s_prefix = .*: a String start value an \.ssv cannot hold: it holds (a|the) {why}"):
        write_ssp(tmp_path / "s.ssp", "S", [("A", typed, {"s_prefix": text})], [], 0.0, 0.2, 0.1)
    assert not (tmp_path / "s.ssp").exists() and not list(tmp_path.glob("*.part"))
