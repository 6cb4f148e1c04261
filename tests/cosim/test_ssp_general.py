"""The master on FMUs that are not ours: an oscillator split into two pythonfmu FMUs, run from SSP
files with parameter bindings, a scaled connection and a unit conversion, against the exact solution."""

from __future__ import annotations

import math
import shutil
import zipfile

import numpy as np
import pytest

from aresi_cosim.orchestrator.cosim.errors import InvalidInput

from aresi_cosim.orchestrator.cosim.ssp import SspError, read_ssp, write_ssp
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import Connection, WiringError

from . import foreign_fmus

X0, K, M = 0.5, 8.0, 2.0  # m, N/m, kg: omega = 2 rad/s
OMEGA = math.sqrt(K / M)
T_END = 2.0  # s


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("foreign")
    for name in ("OscPos", "OscVel", "Gain"):
        foreign_fmus.build(name, d)
    return d


@pytest.fixture
def osc_ssd(fmu_dir, tmp_path):
    for f in ("OscPos.fmu", "OscVel.fmu"):
        shutil.copy(fmu_dir / f, tmp_path / f)
    return foreign_fmus.write_oscillator_ssd(tmp_path, X0, K, M)


def _error(ssd, h, algorithm):
    with System.from_ssp(ssd) as s:
        res = s.simulate(step=h, algorithm=algorithm, record={"pos": ["x_mm"]})
    x = res["pos.x_mm"] / 1000.0
    exact = X0 * np.cos(OMEGA * res.time)
    assert res.time[-1] == pytest.approx(T_END)
    return float(np.max(np.abs(x - exact)))


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_oscillator_converges_at_first_order(osc_ssd, algorithm):
    # Both algorithms hold each input constant over a step (zero-order hold), so the coupled
    # system is integrated by explicit (Jacobi) or symplectic (Gauss-Seidel) Euler: order 1.
    steps = [0.01, 0.005, 0.0025]
    errs = [_error(osc_ssd, h, algorithm) for h in steps]
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert errs[-1] < 0.01 * X0
    for p in orders:
        assert 0.85 < p < 1.15, (errs, orders)


def test_bindings_transformation_and_units_are_applied(osc_ssd):
    # Small step: the run follows x0 cos(omega t) only if x0 (inline binding), k and m (.ssv), the
    # 1/m scaling and the mm -> m conversion are all applied.
    with System.from_ssp(osc_ssd) as s:
        res = s.simulate(step=0.0005, record={"pos": ["x_mm"], "vel": ["p"]})
    x = res["pos.x_mm"] / 1000.0
    assert x[0] == pytest.approx(X0)
    assert np.max(np.abs(x - X0 * np.cos(OMEGA * res.time))) < 2e-3
    v_exact = -X0 * OMEGA * np.sin(OMEGA * res.time)
    assert np.max(np.abs(res["vel.p"] / M - v_exact)) < 5e-3
    assert res.units["pos.x_mm"] == "mm"


def test_ssp_archive_roundtrip(fmu_dir, tmp_path):
    conns = [Connection("pos", "x_mm", "vel", "x"), Connection("vel", "p", "pos", "v", 1.0 / M, 0.0)]
    ssp = write_ssp(tmp_path / "osc.ssp", "Osc", [("pos", fmu_dir / "OscPos.fmu", {"x0": X0}),
                                                  ("vel", fmu_dir / "OscVel.fmu", {"k": K, "m": M})],
                    conns, 0.0, T_END, 0.001)
    sys_ = read_ssp(ssp)
    try:
        assert sys_.components["vel"].parameters == {"k": K, "m": M}
        assert sys_.connections == conns
        assert (sys_.stop_time, sys_.step) == (T_END, 0.001)
    finally:
        sys_.close()
    with System.from_ssp(ssp) as s:
        res = s.simulate(record={"pos": ["x_mm"]})
    assert len(res.time) == 2001
    assert abs(res["pos.x_mm"][-1] / 1000 - X0 * math.cos(OMEGA * T_END)) < 5e-3


def _ssd_variant(osc_ssd, old, new):
    text = osc_ssd.read_text()
    assert old in text
    osc_ssd.write_text(text.replace(old, new))
    return osc_ssd


def test_incompatible_units_refused(fmu_dir, tmp_path):
    shutil.copy(fmu_dir / "OscPos.fmu", tmp_path / "OscPos.fmu")
    foreign_fmus.build("OscVel", tmp_path / "b", units={"k": "N/m", "m": "kg", "x": "s"})
    shutil.copy(tmp_path / "b" / "OscVel.fmu", tmp_path / "OscVel.fmu")
    ssd = foreign_fmus.write_oscillator_ssd(tmp_path, X0, K, M)
    with System.from_ssp(ssd) as s:
        with pytest.raises(WiringError, match=r"pos.x_mm -> vel.x: incompatible units 'mm' \(m\^1\) and 's' \(s\^1\)"):
            s.simulate(step=0.01)


def test_unconnected_input_refused(osc_ssd):
    _ssd_variant(osc_ssd, '<ssd:Connection startElement="pos" startConnector="x_mm" endElement="vel" '
                 'endConnector="x"/>', "")
    with System.from_ssp(osc_ssd) as s:
        with pytest.raises(WiringError, match="input vel.x is not connected"):
            s.simulate(step=0.01)


def test_double_connection_refused(osc_ssd):
    extra = '<ssd:Connection startElement="vel" startConnector="p" endElement="vel" endConnector="x"/>'
    _ssd_variant(osc_ssd, "</ssd:Connections>", extra + "</ssd:Connections>")
    with System.from_ssp(osc_ssd) as s:
        with pytest.raises(WiringError, match="input vel.x is connected twice"):
            s.simulate(step=0.01)


def test_unknown_variable_refused(osc_ssd):
    _ssd_variant(osc_ssd, 'startConnector="x_mm"', 'startConnector="x_cm"')
    with System.from_ssp(osc_ssd) as s:
        with pytest.raises(WiringError, match="pos has no output named 'x_cm'"):
            s.simulate(step=0.01)


def test_unknown_parameter_binding_refused(osc_ssd):
    _ssd_variant(osc_ssd, 'name="x0"', 'name="x00"')
    with pytest.raises(InvalidInput, match=r"SystemStructure.ssd: component 'pos': parameter 'x00': pos has no "
                                           r"variable 'x00' \(did you mean 'x0'\?\)"):
        System.from_ssp(osc_ssd)


def test_algebraic_loop_refused(fmu_dir, tmp_path):
    conns = [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u")]
    ssp = write_ssp(tmp_path / "loop.ssp", "Loop", [("a", fmu_dir / "Gain.fmu", {}), ("b", fmu_dir / "Gain.fmu", {})],
                    conns, 0.0, 1.0, 0.1)
    with System.from_ssp(ssp) as s:
        with pytest.raises(WiringError, match="algebraic loop through direct feedthrough: a -> b -> a|b -> a -> b"):
            s.simulate()


def test_undeclared_dependencies_break_the_loop_with_a_warning(tmp_path):
    # pythonfmu's own model description declares no output dependencies, which FMI 2.0 reads as
    # "depends on every input": the oscillator is then a loop only by assumption.
    for n in ("OscPos", "OscVel"):
        foreign_fmus.build(n, tmp_path, declare_dependencies=False)
    ssd = foreign_fmus.write_oscillator_ssd(tmp_path, X0, K, M)
    with System.from_ssp(ssd) as s:
        from aresi_cosim.orchestrator.cosim.master import Master
        m = Master(s.slaves, s.wiring)
        assert m.warnings and "without declared dependencies" in m.warnings[0]
        res = s.simulate(step=0.001, record={"pos": ["x_mm"]})
    assert abs(res["pos.x_mm"][-1] / 1000 - X0 * math.cos(OMEGA * T_END)) < 5e-3
    # the run says so, and its summary keeps it (the CLI prints each as "aresi: warning: ...")
    assert res.warnings == m.warnings


@pytest.mark.parametrize("mutate, message", [
    (lambda t: t.replace("<ssd:System ", "<ssd:Sys "), "malformed system structure description"),
    (lambda t: t.replace('source="OscPos.fmu"', 'source="Missing.fmu"'), "FMU 'Missing.fmu' not found"),
    (lambda t: t.replace('factor="0.5"', 'factor="half"'), "factor='half' is not a number"),
    (lambda t: t.replace('<ssv:Real value="0.5"/>', '<ssv:Real value="nan"/>'), "is not finite"),
])
def test_malformed_ssd_named(osc_ssd, mutate, message):
    osc_ssd.write_text(mutate(osc_ssd.read_text()))
    with pytest.raises(SspError, match=message) as ei:
        read_ssp(osc_ssd)
    assert str(osc_ssd) in str(ei.value)


def test_zip_slip_archive_refused(tmp_path):
    bad = tmp_path / "evil.ssp"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("SystemStructure.ssd", "<x/>")
        zf.writestr("../outside.txt", "boom")
    with pytest.raises(SspError, match=r"entry '../outside.txt' points outside the archive"):
        read_ssp(bad)
    assert not (tmp_path.parent / "outside.txt").exists()


def test_an_event_on_a_held_input_does_not_carry_into_the_next_run(fmu_dir, tmp_path):
    """The input v of a lone OscPos is held at 0 by its binding; an event sets it to 2 m/s at 0.5 s.
    Run twice on the same System, both runs start from the held value (the event is not written
    back into the system's wiring)."""
    from aresi_cosim.orchestrator.cosim.master import Event
    ssp = write_ssp(tmp_path / "pos.ssp", "Pos", [("pos", fmu_dir / "OscPos.fmu", {"x0": X0, "v": 0.0})], [],
                    0.0, 1.0, 0.01)
    with System.from_ssp(ssp) as s:
        runs = [s.simulate(record={"pos": ["x_mm"]}, events=[Event(0.5, "pos", "v", 2.0)]) for _ in range(2)]
    for r in runs:
        x = r["pos.x_mm"] / 1000.0
        assert x[r.time <= 0.5 + 1e-9] == pytest.approx(X0)
        assert x[-1] == pytest.approx(X0 + 2.0 * 0.5, rel=1e-9)
        assert r.events == [{"time_s": pytest.approx(0.5), "target": "pos.v", "value": 2.0}]


def test_suppress_unit_conversion_passes_the_value_as_it_is(osc_ssd):
    """suppressUnitConversion="true" on pos.x_mm (mm) -> vel.x (m): the spring force then sees x in
    millimetres read as metres, a 1000 times stiffer spring: omega becomes sqrt(1000) times as high. The
    connection is read, written back and run; the frequency is measured from the zero crossings."""
    text = osc_ssd.read_text().replace('endElement="vel" endConnector="x"/>',
                                       'endElement="vel" endConnector="x" suppressUnitConversion="true"/>')
    osc_ssd.write_text(text)
    with System.from_ssp(osc_ssd) as s:
        assert [c.convert_units for c in s.wiring.connections if c.dst_var == "x"] == [False]
        res = s.simulate(step=0.0001, stop_time=0.5, algorithm="gauss-seidel", record={"pos": ["x_mm"]})
    x = res["pos.x_mm"]
    crossings = np.flatnonzero(np.diff(np.sign(x)) != 0)
    period = 2 * float(np.mean(np.diff(res.time[crossings])))
    assert period == pytest.approx(2 * math.pi / (OMEGA * math.sqrt(1000.0)), rel=0.02)



def test_one_simulation_request_whichever_way_it_is_given(osc_ssd):
    """simulate(2.0, ...), simulate(stop_time=2.0, ...) and simulate(Simulation(...)) fly the same run;
    a request changed flies the change; a misspelt option is refused naming it."""
    from aresi_cosim.orchestrator.cosim import Simulation

    req = Simulation(1.0, step=0.01, algorithm="gauss-seidel", record={"pos": ["x_mm"]}, output_interval=0.05)
    with System.from_ssp(osc_ssd) as s:
        a = s.simulate(1.0, step=0.01, algorithm="gauss-seidel", record={"pos": ["x_mm"]}, output_interval=0.05)
    with System.from_ssp(osc_ssd) as s:
        b = s.simulate(stop_time=1.0, step=0.01, algorithm="gauss-seidel", record={"pos": ["x_mm"]},
                       output_interval=0.05)
    with System.from_ssp(osc_ssd) as s:
        c = s.simulate(req)
    with System.from_ssp(osc_ssd) as s:
        d = s.simulate(req.changed(algorithm="jacobi"))
    assert len(a.time) == 21 and a.time[-1] == pytest.approx(1.0)
    for other in (b, c):
        np.testing.assert_array_equal(other.time, a.time)
        np.testing.assert_array_equal(other["pos.x_mm"], a["pos.x_mm"])
    # the algorithm reached the master: Jacobi and Gauss-Seidel differ at first order in h
    assert np.max(np.abs(d["pos.x_mm"] - a["pos.x_mm"])) > 1e-3
    with System.from_ssp(osc_ssd) as s:
        with pytest.raises(TypeError, match="'stpe'.*did you mean 'step'"):
            s.simulate(1.0, stpe=0.01)
    with pytest.raises(TypeError, match="'algoritm'"):
        req.changed(algoritm="jacobi")
