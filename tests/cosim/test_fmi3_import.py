"""The engine imports FMI 3.0 co-simulation FMUs beside FMI 2.0 ones, with a compiled FMU of each
(typed_fmu3.py, typed_fmu.py): every FMI 3.0 scalar type the engine reads carried unchanged, typed
connections across the two versions where no value is cut, terminateSimulation and a discarded step,
the FMU's state, fmpy's simulate_fmu as a second opinion, and one-line refusals of what is not read.
Events and Binary values: test_fmi3_events.py."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from aresi_cosim.orchestrator.cosim.backends.fmu import FmuDiscard
from aresi_cosim.orchestrator.cosim.backends.versions import open_fmu
from aresi_cosim.orchestrator.cosim.errors import InvalidInput
from aresi_cosim.orchestrator.cosim.ssp import EnumerationItem, write_ssp
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import Connection, WiringError

from . import c_fmu, typed_fmu, typed_fmu3
from .typed_fmu3 import TYPES, expected

pytestmark = pytest.mark.skipif(c_fmu.compiler() is None, reason="needs a C compiler")

IN_OF = {"f64_out": "f64_in", "f32_out": "f32_in", "i8_out": "i8_in", "u16_out": "u16_in", "i32_out": "i32_in",
         "i64_out": "i64_in", "u64_out": "u64_in", "b_out": "b_in", "s_out": "s_in", "e_out": "e_in"}
OUTS = [*IN_OF, "t_out"]
# A's inputs held at values unlike the start values, each near the end of its type's range
A_IN = {"f64_in": 2.5, "f32_in": 0.1, "i8_in": 120, "u16_in": 65530, "i32_in": -2_000_000_000,
        "i64_in": 9_000_000_000_000_000_000, "u64_in": 18_446_744_073_709_551_610, "b_in": True, "s_in": "wörld",
        "e_in": 3}
H, STOP = 0.1, 0.5
INPUTS = {v[0]: v[5] for v in typed_fmu3.VARIABLES if v[3] == "input"}


def held(**values):
    """Every input of a Typed3 held (at its start value unless given): an input must be fed or held."""
    conv = {"Float64": float, "Float32": float, "Boolean": lambda x: x == "true", "String": str}
    return {**{k: conv.get(TYPES[k], int)(v) for k, v in INPUTS.items()}, **values}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmi3")
    return {"typed3": typed_fmu3.build(d / "3"), "typed2": typed_fmu.build(d / "2")}


def _run(ssp, record, algorithm="jacobi"):
    with System.from_ssp(ssp) as s:
        res = s.simulate(STOP, step=H, algorithm=algorithm, record=record)
        final = {(i, v): s.slaves[i].get([v])[0] for i, vs in record.items() for v in vs}
    return res, final


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_every_fmi3_type_crosses_between_two_fmi3_fmus_unchanged(tmp_path, fmus, algorithm):
    a_bind = {**A_IN, "e_in": EnumerationItem("blue")}
    ssp = write_ssp(tmp_path / "c.ssp", "C", [("A", fmus["typed3"], a_bind), ("B", fmus["typed3"], {"gain": 0.5})],
                    [Connection("A", o, "B", i) for o, i in IN_OF.items()], 0.0, STOP, H)
    record = {"A": OUTS, "B": [*OUTS, *IN_OF.values()]}
    res, final = _run(ssp, record, algorithm)
    n = len(res.time) - 1
    assert n == 5 and res.time[-1] == pytest.approx(STOP)
    a = expected(A_IN, {}, n, n * H)
    # the values as the FMUs hold them at the end (read with their own calls: 64-bit integers exact)
    for o in OUTS:
        assert final[("A", o)] == pytest.approx(a[o], rel=1e-15) if TYPES[o].startswith("Float") else \
            final[("A", o)] == a[o], o
    for o, i in IN_OF.items():  # what arrived at B is what A sent, to the bit
        assert final[("B", i)] == final[("A", o)] and type(final[("B", i)]) is type(final[("A", o)]), o
    b_in = {i: final[("B", i)] for i in IN_OF.values()}
    b = expected(b_in, {"gain": 0.5}, n, n * H)
    assert final[("B", "u64_out")] == b["u64_out"] and final[("B", "i64_out")] == b["i64_out"]
    assert final[("B", "s_out")] == b["s_out"] and final[("B", "e_out")] == b["e_out"]
    # the records: every point against the definition (floats to their last bits; integers, the 64-bit
    # ones beyond 2^53 too, and text exactly)
    for k in range(n + 1):
        ak = expected(A_IN, {}, k, k * H)
        for o in OUTS:
            got = res[f"A.{o}"][k]
            if TYPES[o].startswith("Float"):
                assert float(got) == pytest.approx(float(ak[o]), rel=1e-15), (k, o)
            else:
                assert got == ak[o], (k, o)
    assert type(res["A.u64_out"][-1]) is int and res["A.u64_out"][-1] == 18_446_744_073_709_551_615


def test_fmi3_and_fmi2_fmus_in_one_system(tmp_path, fmus):
    """An FMI 3.0 FMU feeds an FMI 2.0 one: Float64 into a Real, Int32 into an Integer, a Boolean, a
    String and an Enumeration of the same items; and back, a Real into a Float64."""
    a_in = {**A_IN, "i32_in": 40}
    conns = [Connection("A", "f64_out", "B", "r_in"), Connection("A", "i32_out", "B", "i_in"),
             Connection("A", "b_out", "B", "b_in"), Connection("A", "s_out", "B", "s_in"),
             Connection("A", "e_out", "B", "e_in"), Connection("B", "r_out", "C", "f64_in")]
    c_in = {k: v for k, v in held().items() if k != "f64_in"}
    ssp = write_ssp(tmp_path / "m.ssp", "M", [("A", fmus["typed3"], a_in), ("B", fmus["typed2"], {}),
                                              ("C", fmus["typed3"], c_in)], conns, 0.0, STOP, H)
    res, final = _run(ssp, {"A": ["f64_out", "i32_out", "s_out", "e_out", "b_out"],
                            "B": ["r_in", "i_in", "s_in", "e_in", "b_in", "r_out"], "C": ["f64_in"]},
                      algorithm="gauss-seidel")
    for o, i in (("f64_out", "r_in"), ("i32_out", "i_in"), ("s_out", "s_in"), ("e_out", "e_in"), ("b_out", "b_in")):
        assert final[("B", i)] == final[("A", o)], (o, i)
    assert final[("C", "f64_in")] == final[("B", "r_out")]
    assert final[("A", "i32_out")] == 45 and final[("B", "s_in")] == "wörld/5"


@pytest.mark.parametrize("src, dst, message", [
    ("i64_out", "i_in", r"an Int64 output cannot feed an Int32 input: its values do not all fit"),
    ("u64_out", "r_in", r"an UInt64 output cannot feed a Float64 input: its values do not all convert exactly"),
])
def test_a_connection_that_would_cut_values_is_refused(tmp_path, fmus, src, dst, message):
    ssp = write_ssp(tmp_path / "n.ssp", "N", [("A", fmus["typed3"], held()), ("B", fmus["typed2"], {})],
                    [Connection("A", src, "B", dst)], 0.0, STOP, H)
    with pytest.raises(WiringError, match=message):
        with System.from_ssp(ssp) as s:
            s.simulate(STOP, step=H)


def test_a_value_outside_its_fmi3_type_is_refused_by_the_gate(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "r.ssp", "R", [("A", fmus["typed3"], held(i8_in=128))], [], 0.0, STOP, H)
    with pytest.raises(InvalidInput, match=r"A.i8_in = 128: outside the range of an FMI 3.0 Int8 \(-128 to 127\)"):
        with System.from_ssp(ssp) as s:
            s.simulate(STOP, step=H)


def test_terminate_simulation_ends_the_run_at_the_point_the_step_reached(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "t.ssp", "T", [("A", fmus["typed3"], held(terminate_at=0.25))], [], 0.0, 1.0, H)
    with System.from_ssp(ssp) as s:
        res = s.simulate(1.0, step=H, record={"A": ["t_out"]})
    assert res.time[-1] == pytest.approx(0.3) and res["A.t_out"][-1] == pytest.approx(0.3)
    assert res.terminated_by["instance"] == "A" and res.terminated_by["time_s"] == pytest.approx(0.3)
    assert "set terminateSimulation" in res.terminated_by["message"]


def test_a_discarded_step_ends_the_run_with_the_results_kept(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "d.ssp", "D", [("A", fmus["typed3"], held(discard_at=0.25))], [], 0.0, 1.0, H)
    with System.from_ssp(ssp) as s:
        with pytest.raises(FmuDiscard, match=r"A \(.*\): fmi3DoStep from t = 0.2 s by 0.1 s returned fmi3Discard: the "
                                             r"FMU could not complete the step; its last successful time is 0.2 s -- "
                                             r"FMU log: \[discard\] Typed3: cannot step past discard_at") as ei:
            s.simulate(1.0, step=H, record={"A": ["t_out"]})
    assert ei.value.partial_results.time[-1] == pytest.approx(0.2)


def test_an_fmi3_fmus_state_is_saved_and_restored(fmus):
    s = open_fmu(fmus["typed3"], "a")
    try:
        s.initialize(0.0)
        s.step(0.0, H)
        saved = s.get_state()
        s.step(H, H)
        s.step(2 * H, H)
        assert s.get(["t_out", "i64_out"]) == [pytest.approx(0.3), 5_000_000_003]
        s.set_state(saved)
        assert s.get(["t_out", "i64_out"]) == [pytest.approx(0.1), 5_000_000_001]
    finally:
        s.close()


def test_fmpy_simulate_fmu_gives_the_same_outputs(tmp_path, fmus):
    """The second opinion: fmpy's simulate_fmu and our master on one FMI 3.0 FMU with its inputs held."""
    numbers = [o for o in OUTS if TYPES[o] != "String"]
    ref = simulate_fmu(str(fmus["typed3"]), start_values=A_IN, output=numbers, stop_time=STOP, output_interval=H,
                       step_size=H)
    ssp = write_ssp(tmp_path / "one.ssp", "One", [("A", fmus["typed3"], A_IN)], [], 0.0, STOP, H)
    res, _ = _run(ssp, {"A": numbers})
    assert np.allclose(res.time, ref["time"])
    for o in numbers:
        np.testing.assert_array_equal(np.asarray(res[f"A.{o}"], dtype=float), np.asarray(ref[o], dtype=float),
                                      err_msg=o)


@pytest.mark.parametrize("extra, message", [
    ('<Clock name="tick" valueReference="41" causality="input" variability="discrete" intervalVariability="triggered"/>',
     r"tick is an FMI 3.0 clock \(or clocked\); clocks are not supported"),
    ('<Float64 name="vec" valueReference="42" causality="parameter" variability="fixed" start="0 0"><Dimension start="2"/>'
     '</Float64>', r"vec is an array \(Dimension\); FMI 3.0 arrays are not supported"),
])
def test_what_the_engine_does_not_read_is_refused_in_one_line(tmp_path, fmus, extra, message):
    src = fmus["typed3"]
    with zipfile.ZipFile(src) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    md = entries["modelDescription.xml"].decode()
    entries["modelDescription.xml"] = md.replace("  </ModelVariables>", f"    {extra}\n  </ModelVariables>").encode()
    bad = tmp_path / "Bad3.fmu"
    with zipfile.ZipFile(bad, "w") as zf:
        for n, data in entries.items():
            zf.writestr(n, data)
    with pytest.raises(InvalidInput, match=message) as ei:
        open_fmu(bad, "x")
    assert "\n" not in str(ei.value)


@pytest.mark.parametrize("fmt", ["csv", "parquet", "mat"])
def test_aresi_run_ssp_flies_a_mixed_system_and_keeps_64_bit_integers_whole(tmp_path, fmus, capsys, fmt):
    """The command line on an FMI 3.0 FMU beside an FMI 2.0 one: complete, and a 64-bit integer past
    2^53 is recorded, summed up and read back as the integer it is, in every results format."""
    import json

    from aresi_cosim.orchestrator.cli import main
    ssp = write_ssp(tmp_path / "mixed.ssp", "Mixed", [("A", fmus["typed3"], held()), ("B", fmus["typed2"], {})],
                    [Connection("A", "f64_out", "B", "r_in"), Connection("A", "i32_out", "B", "i_in"),
                     Connection("A", "b_out", "B", "b_in"), Connection("A", "s_out", "B", "s_in"),
                     Connection("A", "e_out", "B", "e_in")], 0.0, STOP, H)
    from aresi_cosim.orchestrator.cosim.formats import load_results
    extra = [] if fmt == "csv" else ["--format", f"csv,{fmt}"]
    assert main(["run", "--ssp", str(ssp), "--out", str(tmp_path / "out"), "--no-plots", *extra]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    fin = s["final_values"]
    assert s["complete"] is True and fin["A.i64_out"] == 5_000_000_005 and fin["B.s_out"] == "x/5/5"
    assert fin["A.u64_out"] == 18_000_000_000_000_000_005  # past 2^53: a float would say ...0000
    out = capsys.readouterr().out
    rows = {ln.split()[0]: ln.split()[1] for ln in out.splitlines() if ln.startswith(("A.", "B."))}
    assert rows["A.i64_out"] == "5000000005" and rows["A.u64_out"] == "18000000000000000005"
    assert rows["A.b_out"] == "true"
    csv = (tmp_path / "out" / "results.csv").read_text().splitlines()
    col = csv[0].split(",").index("A.u64_out")
    assert [r.split(",")[col] for r in csv[1:]] == [str(18_000_000_000_000_000_000 + k) for k in range(6)]
    back = load_results(tmp_path / "out")
    assert list(back["A.u64_out"]) == [18_000_000_000_000_000_000 + k for k in range(6)]
    if fmt == "mat":
        from scipy.io import loadmat
        mat = loadmat(tmp_path / "out" / "results.mat")
        names = {str(mat["signals"][0, 0][k][0]): k for k in mat["signals"].dtype.names}
        got = mat[names["A.u64_out"]].ravel()
        assert got.dtype == np.uint64 and int(got[-1]) == 18_000_000_000_000_000_005


def test_aresi_compare_tells_64_bit_integers_apart_that_one_float_holds(tmp_path, fmus):
    """18000000000000000000 and 17999999999999999999 are one float: the comparison of the two runs
    finds the difference of 1 all the same, and does not call them identical."""
    import json

    from aresi_cosim.orchestrator.cli import main
    for name, u64 in (("a", 18_000_000_000_000_000_000), ("b", 17_999_999_999_999_999_999)):
        ssp = write_ssp(tmp_path / f"{name}.ssp", "U", [("A", fmus["typed3"], held(u64_in=u64))], [], 0.0, STOP, H)
        assert main(["run", "--ssp", str(ssp), "--out", str(tmp_path / name), "--no-plots"]) == 0
    assert float(18_000_000_000_000_000_000) == float(17_999_999_999_999_999_999)
    main(["compare", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "cmp")])
    got = json.loads((tmp_path / "cmp" / "comparison.json").read_text())["compared"][0]
    assert got["identical"] is False
    u64 = got["signals"]["A.u64_out"]
    assert u64["max_abs_diff"] == 1.0 and (u64["a_at_max"], u64["b_at_max"]) == (18_000_000_000_000_000_000,
                                                                               17_999_999_999_999_999_999)
    # over both runs the output spans 17999999999999999999 to 18000000000000000005
    assert u64["max_diff_of_range"] == pytest.approx(1 / 6)
    assert got["signals"]["A.i64_out"]["max_abs_diff"] == 0.0
