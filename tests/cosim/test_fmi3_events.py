"""FMI 3.0 events and Binary values in the engine, on a compiled FMU of the tests (events_fmu3.py) that
refuses every call its mode does not allow: the engine enters Event Mode only where the FMU has one
and asks, iterates its discrete states until they settle and returns to Step Mode before the next
step; an FMU that asks without having event mode gets its run and a warning that says the event was
not handled. Binary values go from the parameters to the FMU and from one FMU to another unchanged,
and the records hold them as hexadecimal text."""

from __future__ import annotations

import json
import zipfile

import pytest

from aresi_cosim.orchestrator.cosim.backends.versions import open_fmu
from aresi_cosim.orchestrator.cosim.errors import InvalidInput
from aresi_cosim.orchestrator.cosim.ssp import write_ssp
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import Connection, WiringError

from . import c_fmu, events_fmu3, typed_fmu3

pytestmark = pytest.mark.skipif(c_fmu.compiler() is None, reason="needs a C compiler")
H, STOP = 0.1, 0.6
COUNTS = ["n_events", "n_updates", "level", "steps"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("events3")
    return {"events": events_fmu3.build(d / "with"), "no_events": events_fmu3.build(d / "without", has_event_mode=False),
            "typed3": typed_fmu3.build(d / "typed")}


def fly(path, params, record=COUNTS, stop=STOP):
    s = open_fmu(path, "e")
    try:
        s.set_parameters(params)
        s.initialize(0.0)
        rows = [s.get(record)]
        t = 0.0
        for k in range(round(stop / H)):
            s.step(t, H)
            t = (k + 1) * H
            rows.append(s.get(record))
        return rows, s
    finally:
        s.close()


def test_an_event_is_handled_in_event_mode_and_the_fmu_steps_on(fmus):
    """Initialization ends in Event Mode (one iteration: two updates), the step across 0.35 s asks for
    an event (a second iteration), and every step runs in Step Mode: the FMU refused none of it."""
    rows, s = fly(fmus["events"], {"event_at": 0.35, "blob_in": b"\x0a\x0b"})
    counts = [dict(zip(COUNTS, r)) for r in rows]
    assert counts[0] == {"n_events": 0, "n_updates": 2, "level": 1, "steps": 0}
    # the event comes with the step from 0.3 to 0.4 s: handled before that step's outputs are read
    assert [c["n_events"] for c in counts] == [0, 0, 0, 0, 1, 1, 1]
    assert counts[-1] == {"n_events": 1, "n_updates": 4, "level": 2, "steps": 6}
    assert s.events_handled == 2 and s.errors_logged == 0 and not s.log


def test_an_fmu_without_event_mode_that_asks_for_one_runs_on_with_a_warning(fmus):
    rows, s = fly(fmus["no_events"], {"event_at": 0.15})
    assert rows[-1] == [0, 0, 0, 6]  # instantiated without event mode: no event call was made
    warnings = [e for e in s.log if e["status"] == "warning"]
    assert len(warnings) == 1 and warnings[0]["time_s"] == pytest.approx(0.2)
    assert "set eventHandlingNeeded, but the FMU declares no event mode" in warnings[0]["message"]
    assert "its events are not handled" in warnings[0]["message"]


def test_the_warning_reaches_the_runs_fmu_log_and_the_run_completes(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "w.ssp", "W", [("A", fmus["no_events"], {"event_at": 0.15, "blob_in": b"\x01"})], [],
                    0.0, STOP, H)
    with System.from_ssp(ssp) as s:
        res = s.simulate(STOP, step=H, record={"A": ["steps"]})
    assert res.time[-1] == pytest.approx(STOP) and res["A.steps"][-1] == 6
    said = [e for e in res.fmu_log if "not handled" in e["message"]]
    assert len(said) == 1 and said[0]["instance"] == "A"


def test_binary_values_cross_from_a_parameter_through_two_fmus_unchanged(tmp_path, fmus):
    """A's blob_in from the SSP (ssv:Binary), A's blob_out into B's blob_in: A's output is its input
    with its step count appended, B's the same of what arrived; the records hold them as hexadecimal
    text."""
    blob = bytes(range(250, 256)) + b"\x00ab"
    ssp = write_ssp(tmp_path / "b.ssp", "B", [("A", fmus["events"], {"blob_in": blob}),
                                              ("B", fmus["events"], {})],
                    [Connection("A", "blob_out", "B", "blob_in")], 0.0, STOP, H)
    with zipfile.ZipFile(ssp) as zf:
        written = "".join(zf.read(n).decode() for n in zf.namelist() if n.endswith((".ssd", ".ssv")))
    assert '<ssv:Binary value="fafbfcfdfeff006162"' in written
    with System.from_ssp(ssp) as s:
        res = s.simulate(STOP, step=H, record={"A": ["blob_out"], "B": ["blob_in", "blob_out"]})
        final = s.slaves["B"].get(["blob_out"])[0]
    n = round(STOP / H)
    assert res.types["A.blob_out"] == "Binary"
    assert [bytes.fromhex(x) for x in res["A.blob_out"]] == [blob + bytes([k]) for k in range(n + 1)]
    # at every point what arrived at B is what A gave, and B's output is it with B's own count appended
    assert list(res["B.blob_in"]) == list(res["A.blob_out"])
    assert [bytes.fromhex(x) for x in res["B.blob_out"]] == [blob + bytes([k, k]) for k in range(n + 1)]
    assert final == blob + bytes([n, n]) and isinstance(final, bytes)


def test_aresi_run_ssp_writes_binary_signals_as_hexadecimal_text(tmp_path, fmus):
    from aresi_cosim.orchestrator.cli import main
    ssp = write_ssp(tmp_path / "c.ssp", "C", [("A", fmus["events"], {"blob_in": b"\xde\xad"})], [], 0.0, 0.2, H)
    assert main(["run", "--ssp", str(ssp), "--out", str(tmp_path / "out"), "--no-plots"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["types"]["A.blob_out"] == "Binary" and summary["final_values"]["A.blob_out"] == "dead02"
    rows = (tmp_path / "out" / "results.csv").read_text().splitlines()
    col = rows[0].split(",").index("A.blob_out")
    assert [r.split(",")[col] for r in rows[1:]] == ['"dead00"', '"dead01"', '"dead02"']


@pytest.mark.parametrize("value, message", [("dead", r"A.blob_in = 'dead'.*a Binary takes bytes"),
                                            (3, r"A.blob_in = 3.*a Binary takes bytes")])
def test_a_binary_input_takes_bytes_only(fmus, value, message):
    s = open_fmu(fmus["events"], "A")
    try:
        with pytest.raises(InvalidInput, match=message):
            s.set_parameters({"blob_in": value})
    finally:
        s.close()


def test_a_binary_connects_to_a_binary_only(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "x.ssp", "X", [("A", fmus["events"], {}), ("B", fmus["typed3"], {})],
                    [Connection("A", "blob_out", "B", "s_in")], 0.0, STOP, H)
    with pytest.raises(WiringError, match=r"a Binary output cannot feed a String input .*a Binary to a Binary\)"):
        with System.from_ssp(ssp) as s:
            s.simulate(STOP, step=H)


def test_describe_says_which_fmu_has_event_mode(fmus):
    from aresi_cosim.orchestrator.cosim.backends.fmu import describe
    assert describe(fmus["events"]).splitlines()[0] == "Events3  (FMI 3.0, co-simulation with event mode)"
    assert describe(fmus["no_events"]).splitlines()[0] == "Events3  (FMI 3.0, co-simulation)"


def test_a_request_to_end_in_event_mode_ends_the_run_at_the_events_point(tmp_path, fmus):
    ssp = write_ssp(tmp_path / "s.ssp", "S", [("A", fmus["events"], {"event_at": 0.35, "stop_at_event": True,
                                                                       "blob_in": b"\x01"})], [], 0.0, 1.0, H)
    with System.from_ssp(ssp) as s:
        res = s.simulate(1.0, step=H, record={"A": ["steps", "n_events"]})
    assert res.time[-1] == pytest.approx(0.4) and res["A.steps"][-1] == 4 and res["A.n_events"][-1] == 1
    assert res.terminated_by["instance"] == "A" and res.terminated_by["time_s"] == pytest.approx(0.4)
    assert "fmi3UpdateDiscreteStates after fmi3DoStep set terminateSimulation" in res.terminated_by["message"]
