"""The bad-input matrix, SSP systems: archives, their components' sources, their parameter bindings.
Each case edits the nominal AresI.ssp built by `aresi build` and runs it with `aresi run --ssp`; the
message must name the user's archive and the entry at fault (never a private copy)."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import pytest

from .variants import edited_fmu_bytes

SSV = ('<?xml version="1.0"?>\n<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
       ' version="1.0" name="p"><ssv:Parameters>{}</ssv:Parameters></ssv:ParameterSet>\n')
RCS_SOURCE = 'name="rcs" source="resources/AresiRCS.fmu"'


def _param(name, typ, value):
    return f'<ssv:Parameter name="{name}"><ssv:{typ} value="{value}"/></ssv:Parameter>'


def _rcs_ssv(*params):
    """rcs.ssv with the held T_disturbance and more."""
    return {"resources/rcs.ssv": SSV.format(_param("T_disturbance", "Real", "0.0") + "".join(params))}


def _ssd(old, new, count=1):
    return {"SystemStructure.ssd": lambda text: text.replace(old, new, count)}


def _fmu_md(edit):
    return {"resources/AresiRCS.fmu": ("fmu", edit)}


CASES = [
    # (id, edits {entry: new text | callable(old text) | None to delete | ("fmu", md edit)}, pattern)
    ("source-absolute", _ssd(RCS_SOURCE, 'name="rcs" source="{fmu_dir}/AresiRCS.fmu"'),
     r"AresI\.ssp: component 'rcs': source '/.*AresiRCS\.fmu' lies outside the archive; refused"),
    ("source-climbs-out", _ssd(RCS_SOURCE, 'name="rcs" source="../../AresiRCS.fmu"'),
     r"component 'rcs': source '\.\./\.\./AresiRCS\.fmu' lies outside the archive"),
    ("source-url", _ssd(RCS_SOURCE, 'name="rcs" source="http://example.com/AresiRCS.fmu"'), r"is not a local file"),
    ("source-missing", _ssd(RCS_SOURCE, 'name="rcs" source="resources/Nope.fmu"'), r"FMU 'resources/Nope\.fmu' not found"),
    ("ssv-climbs-out", _ssd('source="resources/rcs.ssv"', 'source="../rcs.ssv"'),
     r"component 'rcs': parameter file '\.\./rcs\.ssv' lies outside the archive"),
    ("ssv-missing", {"resources/rcs.ssv": None}, r"parameter file 'resources/rcs\.ssv' not found"),
    ("ssv-malformed", {"resources/rcs.ssv": "<ssv:ParameterSet"},
     r"AresI\.ssp: resources/rcs\.ssv: malformed parameter values"),
    ("ssv-wrong-root", {"resources/rcs.ssv": "<x/>"}, r"resources/rcs\.ssv: expected an ssv:ParameterSet"),
    ("ssv-no-value", {"resources/rcs.ssv": SSV.format('<ssv:Parameter name="T_max"><ssv:Real/></ssv:Parameter>')},
     r"resources/rcs\.ssv: parameter 'T_max' has no value"),
    ("ssv-no-type", {"resources/rcs.ssv": SSV.format('<ssv:Parameter name="T_max"/>')},
     r"parameter 'T_max' has no Real, Integer, Boolean, String, Enumeration or Binary value"),
    ("ssv-not-a-number", _rcs_ssv(_param("T_max", "Real", "abc")), r"parameter 'T_max': 'abc' is not a valid Real"),
    ("ssv-nan", _rcs_ssv(_param("T_max", "Real", "NaN")), r"parameter 'T_max': 'NaN' is not finite"),
    ("ssv-bad-boolean", _rcs_ssv(_param("T_max", "Boolean", "maybe")), r"'maybe' is not a valid Boolean"),
    ("ssv-boolean-to-a-real", _rcs_ssv(_param("T_max", "Boolean", "true")),
     r"AresI\.ssp: resources/rcs\.ssv: parameter 'T_max': rcs\.T_max = True: a Real does not take a Boolean"),
    ("ssv-string-to-a-real", _rcs_ssv(_param("T_max", "String", "big")), r"rcs\.T_max = 'big': a Real takes a number"),
    ("ssv-below-min", _rcs_ssv(_param("T_max", "Real", "-5000")),
     r"resources/rcs\.ssv: parameter 'T_max': rcs\.T_max = -5000\.0: below its declared minimum 0"),
    ("ssv-an-output", _rcs_ssv(_param("T_rcs", "Real", "1")), r"rcs\.T_rcs cannot be set: it is an output"),
    ("ssv-a-connected-input", _rcs_ssv(_param("T_rcs_cmd", "Real", "1")),
     r"rcs\.T_rcs_cmd cannot be set: it is a connected input"),
    ("ssv-unknown-variable", _rcs_ssv(_param("T_mx", "Real", "1")),
     r"parameter 'T_mx': rcs has no variable 'T_mx' \(did you mean 'T_max'"),
    ("input-left-unbound", {"resources/rcs.ssv": SSV.format("")}, r"input rcs\.T_disturbance is not connected"),
    ("component-fmi3", _fmu_md(lambda x: x.replace(b'fmiVersion="2.0"', b'fmiVersion="3.0"')),
     r"AresI\.ssp: resources/AresiRCS\.fmu: invalid modelDescription\.xml \("),
    ("component-model-exchange", _fmu_md(lambda x: re.sub(rb"<CoSimulation[^>]*>", b'<ModelExchange '
                                                          b'modelIdentifier="AresiRCS"/>', x).replace(b"</CoSimulation>", b"")),
     r"AresI\.ssp: resources/AresiRCS\.fmu: model-exchange-only FMU"),
    ("component-schema-error", _fmu_md(lambda x: x.replace(b'causality="output"', b'causality="outpt"', 1)),
     r"AresI\.ssp: resources/AresiRCS\.fmu: invalid modelDescription\.xml \(ERROR \(line \d+, column \d+\).*'outpt'"),
    ("component-not-a-zip", {"resources/AresiRCS.fmu": "not a zip"},
     r"AresI\.ssp: resources/AresiRCS\.fmu: not a readable FMU archive"),
    ("ssd-missing", {"SystemStructure.ssd": None}, r"AresI\.ssp: no SystemStructure\.ssd at the archive's root"),
    ("ssd-malformed", {"SystemStructure.ssd": "<ssd:SystemStructureDescription"},
     r"AresI\.ssp: SystemStructure\.ssd: malformed system structure description"),
    ("ssd-wrong-root", {"SystemStructure.ssd": "<x/>"}, r"root element is x, not ssd:SystemStructureDescription"),
    ("component-twice", _ssd('<ssd:Component name="flex"', '<ssd:Component name="rcs"'),
     r"component 'rcs' is declared twice"),
    ("component-not-an-fmu", _ssd('name="flex" source="resources/AresiFlex.fmu" type="application/x-fmu-sharedlibrary"',
                                  'name="flex" source="resources/AresiFlex.fmu" type="application/x-ssp-definition"'),
     r"component 'flex' has type 'application/x-ssp-definition'; only FMUs"),
    ("connection-unknown-component", _ssd('startElement="vehicle" startConnector="r_eci_x"',
                                          'startElement="engine" startConnector="r_eci_x"'),
     r"connection engine\.r_eci_x -> guidance\.r_eci_x: unknown component 'engine'"),
    ("connection-unknown-variable", _ssd('startElement="vehicle" startConnector="r_eci_x"',
                                         'startElement="vehicle" startConnector="r_eci_q"'),
     r"connection vehicle\.r_eci_q -> guidance\.r_eci_x: vehicle has no output named 'r_eci_q'"),
    ("connection-no-connector", _ssd('startConnector="r_eci_x" endElement', 'startConnector="" endElement'),
     r"missing connector name"),
    ("stop-time-not-a-number", _ssd('stopTime="120.0"', 'stopTime="soon"'),
     r"DefaultExperiment: stopTime='soon' is not a number"),
    ("step-not-a-number", _ssd('baseStepSize="0.01"', 'baseStepSize="x"'), r"FixedStepAlgorithm: baseStepSize='x'"),
    ("zip-slip-entry", {"../../escaped.txt": "boom"}, r"AresI\.ssp: entry '\.\./\.\./escaped\.txt' points outside"),
    ("absolute-entry", {"/etc/escaped.txt": "boom"}, r"AresI\.ssp: entry '/etc/escaped\.txt' has an absolute path"),
]


def edited_ssp(src: Path, dst: Path, edits: dict, fmu_dir: Path) -> Path:
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        names = a.namelist()
        for name in names:
            data = a.read(name)
            if name in edits:
                e = edits[name]
                if e is None:
                    continue
                if isinstance(e, tuple):
                    data = edited_fmu_bytes(data, e[1])
                elif callable(e):
                    data = e(data.decode()).replace("{fmu_dir}", str(fmu_dir)).encode()
                else:
                    data = e.encode()
            b.writestr(name, data)
        for name, e in edits.items():
            if name not in names and isinstance(e, str):
                info = zipfile.ZipInfo("x")
                info.filename = name  # as written by a hostile tool: ZipInfo would normalise it
                b.writestr(info, e)
    return dst


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_a_bad_ssp_system_is_one_line_naming_the_archive_and_entry(case, refused, fmu_dir, tmp_path):
    _, edits, pattern = case
    ssp = edited_ssp(fmu_dir / "AresI.ssp", tmp_path / "AresI.ssp", edits, fmu_dir)
    line = refused(["run", "--ssp", str(ssp), "--stop-time", "0.1", "--out", "{out}"], pattern, "untouched")
    assert "aresi-ssp-" not in line and "aresi-fmu-" not in line  # never a private copy's path


@pytest.mark.parametrize("case", [
    ("set-unknown-component", ["--set", "engine={fmu_dir}/AresiRCS.fmu"], r"--set engine=\.\.\.: .*AresI\.ssp has no "
     r"component 'engine'"),
    ("set-missing-fmu", ["--set", "rcs=/nonexistent/R.fmu"], r"--set rcs=/nonexistent/R\.fmu: no such FMU file"),
    ("with-param", ["--param", "rcs.T_max=1"], r"--param and --backend apply to scenarios"),
    ("with-backend", ["--backend", "inprocess"], r"--param and --backend apply to scenarios"),
    ("stop-negative", ["--stop-time", "-1"], r"--stop-time -1"),
], ids=lambda c: c[0])
def test_bad_options_of_an_ssp_run(case, refused, fmu_dir):
    _, extra, pattern = case
    refused(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--out", "{out}",
             *[a.replace("{fmu_dir}", str(fmu_dir)) for a in extra]], pattern, "untouched")


def test_a_source_outside_the_archive_runs_when_named_explicitly(fmu_dir, tmp_path, capsys):
    from aresi_cosim.orchestrator.cli import main
    ssp = edited_ssp(fmu_dir / "AresI.ssp", tmp_path / "AresI.ssp",
                     _ssd(RCS_SOURCE, 'name="rcs" source="../AresiRCS.fmu"'), fmu_dir)
    assert main(["run", "--ssp", str(ssp), "--set", f"rcs={fmu_dir / 'AresiRCS.fmu'}", "--stop-time", "0.1",
                 "--out", str(tmp_path / "out"), "--quiet"]) == 0, capsys.readouterr().err


def test_a_signal_name_with_a_comma_and_a_line_break_is_quoted_in_the_csv(tmp_path):
    """A Modelica array element (T[1,2]) or any name with a comma, a quote or a line break: the CSV
    header quotes it as RFC 4180 asks, and the column reads back under its own name."""
    import numpy as np

    from aresi_cosim.orchestrator.cosim.formats import load_results
    from aresi_cosim.orchestrator.cosim.results import CsvSink
    names = ["rcs.T[1,2]", 'a."quoted"', "b.two\nlines", "plain.x"]
    sink = CsvSink(tmp_path / "results.csv")
    sink.header(names)
    sink.row(0.0, [1.0, 2.0, 3.0, 4.0])
    sink.row(0.5, [5.0, 6.0, 7.0, 8.0])
    sink.close()
    res = load_results(tmp_path)
    assert list(res.columns) == names
    np.testing.assert_array_equal(res["rcs.T[1,2]"], [1.0, 5.0])
    np.testing.assert_array_equal(res["b.two\nlines"], [3.0, 7.0])


def test_two_signals_that_would_share_a_column_are_refused_at_set_up():
    from aresi_cosim.orchestrator.cosim.recorder import Recorder
    from aresi_cosim.orchestrator.cosim.wiring import WiringError

    class S:
        def __init__(self, names):
            self.vr = {n: k for k, n in enumerate(names)}
    slaves = {"a": S(["b.c"]), "a.b": S(["c"])}
    with pytest.raises(WiringError, match=r"the signal a\.b\.c \(instance 'a.b', variable 'c'\) and \(instance 'a', "
                                          r"variable 'b\.c'\) would share that column"):
        Recorder.check(slaves, {"a": ["b.c"], "a.b": ["c"]})
    with pytest.raises(WiringError, match=r"the signal a\.b\.c is recorded twice"):
        Recorder.check(slaves, {"a": ["b.c", "b.c"]})
