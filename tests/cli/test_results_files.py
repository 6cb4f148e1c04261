"""What comes after a run: its files in CSV, MATLAB and Parquet read back by scipy and pyarrow, the
API's view of a results folder, chosen signals and output intervals, the terminal's table, and the
plot, compare and report commands."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.cli import main
from aresi_cosim.orchestrator.cosim.formats import load_results

RUN = ["run", "nominal", "--backend", "inprocess", "--stop-time", "2"]


@pytest.fixture(scope="module")
def three_formats(tmp_path_factory):
    out = tmp_path_factory.mktemp("formats") / "run"
    assert main(RUN + ["--format", "csv,mat,parquet", "--out", str(out), "--quiet"]) == 0
    return out


def _csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
    return head, np.loadtxt(path, delimiter=",", skiprows=1)


def test_matlab_file_holds_time_each_signal_and_the_units(three_formats):
    from scipy.io import loadmat
    head, data = _csv(three_formats / "results.csv")
    m = loadmat(three_formats / "results.mat", simplify_cells=True)
    np.testing.assert_allclose(m["time"], data[:, 0], rtol=1e-9, atol=1e-12)  # the CSV keeps 10 digits
    alt = head.index("vehicle.altitude")
    np.testing.assert_allclose(m["vehicle_altitude"], data[:, alt], rtol=1e-9)  # the CSV keeps 10 digits
    assert m["units"]["vehicle_altitude"] == "ft" and m["units"]["time"] == "s"
    assert m["units"]["vehicle_q"] == "rad/s" and m["signals"]["vehicle_q"] == "vehicle.q"
    assert len([k for k in m if not k.startswith("__")]) == len(head) + 2  # time, the signals, units, signals


def test_parquet_file_holds_each_signal_with_its_unit(three_formats):
    import pyarrow.parquet as pq
    head, data = _csv(three_formats / "results.csv")
    table = pq.read_table(three_formats / "results.parquet")
    assert table.column_names == head
    units = {f.name: f.metadata[b"unit"].decode() for f in table.schema}
    assert units["time"] == "s" and units["vehicle.mass"] == "slug" and units["vehicle.mach"] == "1"
    np.testing.assert_allclose(table.column("vehicle.mass").to_numpy(), data[:, head.index("vehicle.mass")], rtol=1e-9)
    s = json.loads((three_formats / "summary.json").read_text())
    assert set(s["files"]) >= {"results.csv", "results.mat", "results.parquet"}


def test_a_folder_loads_back_as_results_a_dataframe_and_a_structured_array(three_formats):
    res = load_results(three_formats)
    head, data = _csv(three_formats / "results.csv")
    assert res.scenario == "nominal" and list(res.columns) == head[1:]
    # read from the parquet file (full precision); the CSV keeps 10 digits
    np.testing.assert_allclose(res["vehicle.altitude"], data[:, head.index("vehicle.altitude")], rtol=1e-9)
    assert res.units["vehicle.altitude"] == "ft" and res.step == pytest.approx(0.01)
    df = res.to_pandas()
    assert df.index.name == "time" and len(df) == len(data) and df.attrs["units"]["vehicle.altitude"] == "ft"
    assert df["vehicle.mach"].iloc[-1] == pytest.approx(data[-1, head.index("vehicle.mach")], rel=1e-9)
    arr = res.to_structured()
    assert arr.dtype.names[0] == "time" and arr["vehicle.q1"][-1] == res["vehicle.q1"][-1]


def test_record_patterns_and_an_output_interval(tmp_path):
    out = tmp_path / "chosen"
    assert main(RUN + ["--record", "vehicle.q?", "controller.delta_*_cmd", "--output-interval", "0.05", "--out",
                       str(out), "--quiet"]) == 0
    head, data = _csv(out / "results.csv")
    assert head == ["time", "vehicle.q1", "vehicle.q2", "vehicle.q3", "vehicle.q4", "controller.delta_y_cmd",
                    "controller.delta_z_cmd"]
    np.testing.assert_allclose(data[:, 0], np.arange(41) * 0.05, atol=1e-9)  # 0 to 2 s, every 5 steps
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and s["outcomes"].startswith("not computed: the run did not record vehicle.qbar")
    assert not list(out.glob("*.png"))  # the standard figures need the standard signals


def test_the_outcome_table_by_default_and_the_summary_with_json(tmp_path, capsys):
    assert main(RUN + ["--out", str(tmp_path / "t"), "--no-plots"]) == 0
    table = capsys.readouterr().out
    assert table.startswith("nominal (inprocess), complete: 2 s simulated at 0.01 s steps in ")
    row = next(ln for ln in table.splitlines() if ln.startswith("final altitude"))
    assert row.split()[-1] == "ft" and float(row.split()[-2].replace(",", "")) > 322
    assert main(RUN + ["--out", str(tmp_path / "j"), "--no-plots", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["scenario"] == "nominal" and s["altitude_final_ft"] == pytest.approx(float(row.split()[-2].replace(",", "")),
                                                                                  abs=0.5)


def test_progress_in_a_log_is_a_line_every_few_seconds_with_what_is_left(monkeypatch, capsys):
    from aresi_cosim.orchestrator.cli import terminal
    clock = iter([0.0, 1.0, 5.5, 7.0, 11.0])
    monkeypatch.setattr(terminal.time, "perf_counter", lambda: next(clock))
    show, close = terminal._log_lines("simulating")
    for t in (10.0, 30.0, 40.0, 60.0):
        show(t, 120.0)
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["simulating: t = 30.0 of 120 s (25 %), 6 s so far, about 16 s left",
                     "simulating: t = 60.0 of 120 s (50 %), 11 s so far, about 11 s left"]


def test_plot_writes_the_chosen_signals_in_the_format_of_its_suffix(three_formats, tmp_path):
    png, svg = tmp_path / "a.png", tmp_path / "b.svg"
    assert main(["plot", str(three_formats), "vehicle.altitude", "vehicle.q?", "--out", str(png), "--quiet"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot", str(three_formats), "vehicle.mach", "--out", str(svg), "--quiet"]) == 0
    assert b"<svg" in svg.read_bytes()[:2000]


def test_compare_names_the_signals_that_differ_most_and_when(tmp_path, capsys):
    from aresi_cosim.orchestrator.aresi.runs.results import COMPARE_PRIORITY, SUMMARY_UNITS
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(RUN + ["--out", str(a), "--no-plots", "--quiet"]) == 0
    assert main(RUN + ["--param", "vehicle.thrust_scale=1.05", "--out", str(b), "--no-plots", "--quiet"]) == 0
    # as diff does: 1 when a signal is out of tolerance (5 % more thrust is, by the default of 1e-6)
    assert main(["compare", str(a), str(a), str(b), "--out", str(tmp_path / "cmp"), "--quiet"]) == 1
    rep = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    same, diff = rep["compared"]
    assert same["identical"] is True and same["pass"] is True and "figure" not in same
    assert diff["identical"] is False and diff["pass"] is False and rep["pass"] is False
    assert (tmp_path / "cmp" / diff["figure"]).is_file()
    # 5 % more thrust: the altitude differs most at the end, by an amount the test computes itself
    alt = diff["signals"]["vehicle.altitude"]
    ra, rb = load_results(a), load_results(b)
    assert alt["max_abs_diff"] == pytest.approx(np.max(np.abs(ra["vehicle.altitude"] - rb["vehicle.altitude"])))
    assert alt["t_max_abs_diff_s"] == pytest.approx(2.0) and alt["unit"] == "ft" and alt["max_abs_diff"] > 1.0
    # its default tolerance is 1e-6 of its own largest magnitude; the excess is the difference less it
    tol = 1e-6 * np.max(np.abs(ra["vehicle.altitude"]))
    assert alt["tolerance"] == {"abs": pytest.approx(tol), "rel": 0.0, "time_s": 0.0, "given": False}
    assert alt["max_excess"] == pytest.approx(alt["max_abs_diff"] - tol) and alt["pass"] is False
    # 5 % more vacuum thrust: the delivered thrust (vacuum less the nozzle's back-pressure term) rises a
    # little more than 5 %, so relative to the larger thrust the difference is just above 0.05 / 1.05
    ta, tb = ra["vehicle.thrust"], rb["vehicle.thrust"]
    thrust = diff["signals"]["vehicle.thrust"]
    assert thrust["max_rel_diff"] == pytest.approx(np.max(np.abs(ta - tb)) / max(np.max(ta), np.max(tb)))
    assert 0.05 / 1.05 < thrust["max_rel_diff"] < 0.06
    # in the order an engineer reads them: the envelope, the air angles, the gimbal, the attitude
    assert diff["order"][:8] == COMPARE_PRIORITY[:8]
    # the outcomes come first, side by side with their units, in the outcome table's order
    sa, sb = (json.loads((f / "summary.json").read_text()) for f in (a, b))
    qbar = next(o for o in diff["outcomes"] if o["name"] == "max_qbar_psf")
    assert (qbar["reference"], qbar["this"], qbar["unit"]) == (sa["max_qbar_psf"], sb["max_qbar_psf"], "psf")
    assert qbar["difference"] == pytest.approx(sb["max_qbar_psf"] - sa["max_qbar_psf"])
    assert diff["outcomes"][0]["name"] == next(iter(SUMMARY_UNITS))
    assert not any(o["differs"] for o in same["outcomes"])
    # a tolerance that covers the difference passes the signal: exit 0 when every one compared passes
    capsys.readouterr()
    assert main(["compare", str(a), str(b), "--signals", "vehicle.alt*", "--tol",
                 f"vehicle.altitude=abs:{alt['max_abs_diff'] * 1.01}", "--out", str(tmp_path / "c2")]) == 0
    only = json.loads((tmp_path / "c2" / "comparison.json").read_text())["compared"][0]
    assert list(only["signals"]) == ["vehicle.altitude"] and only["pass"] is True
    assert capsys.readouterr().out.startswith("PASS ")


def _series(tmp_path, name, t, y):
    d = tmp_path / name
    d.mkdir()
    (d / "results.csv").write_text("time,x.y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return d


def test_a_tolerance_is_absolute_relative_or_in_time_as_the_data_inspector_has_it(tmp_path):
    """A step 0.05 s late differs by the whole step at two points: out of any absolute tolerance below
    the step, within a time tolerance of 0.05 s; a 1 % scaling is within rel:0.011, not rel:0.009."""
    from aresi_cosim.orchestrator.cosim.compare import differences
    from aresi_cosim.orchestrator.cosim.formats import load_results as load
    from aresi_cosim.orchestrator.cosim.tolerances import parse_tolerances
    t = np.round(np.arange(0.0, 1.0001, 0.01), 10)
    step = np.where(t >= 0.5, 1.0, 0.0)
    late = np.where(t >= 0.55, 1.0, 0.0)
    ref, other = (load(_series(tmp_path, n, t, y)) for n, y in (("ref", step), ("late", late)))
    assert differences(ref, other, parse_tolerances(["x.y=abs:0.5"]))["x.y"]["pass"] is False
    assert differences(ref, other, parse_tolerances(["x.y=time:0.05"]))["x.y"]["pass"] is True
    assert differences(ref, other, parse_tolerances(["x.y=time:0.04"]))["x.y"]["points_outside"] == 1
    ramp = 1.0 + t
    scaled = load(_series(tmp_path, "scaled", t, 1.01 * ramp))
    ref2 = load(_series(tmp_path, "ramp", t, ramp))
    assert differences(ref2, scaled, parse_tolerances(["x.*=rel:0.011"]))["x.y"]["pass"] is True
    worse = differences(ref2, scaled, parse_tolerances(["x.*=rel:0.009"]))["x.y"]
    assert worse["pass"] is False and worse["t_max_excess_s"] == pytest.approx(1.0)
    assert worse["max_excess"] == pytest.approx(0.01 * 2.0 - 0.009 * 2.0)
    # the last rule that names a signal wins; a CSV rounding of a constant passes by the default
    assert differences(ref2, scaled, parse_tolerances(["x.y=rel:0.009", "x.*=rel:0.02"]))["x.y"]["pass"] is True
    const = load(_series(tmp_path, "c1", t, np.full_like(t, 3.0)))
    rounded = load(_series(tmp_path, "c2", t, np.full_like(t, 3.0 + 4e-11)))
    assert differences(const, rounded)["x.y"]["pass"] is True


@pytest.mark.parametrize("item, message", [
    ("x.y", "expected GLOB=abs:X,rel:Y,time:Z"), ("x.y=abs=1", "is not abs:X, rel:Y or time:Z"),
    ("x.y=abs:-1", "must be a finite number of 0 or more"), ("x.y=rel:a", "rel:a is not a number"),
    ("x.y=abs:1,abs:2", "abs is given twice"),
])
def test_a_wrong_tolerance_is_one_line(tmp_path, capsys, item, message):
    assert main(["compare", str(tmp_path), str(tmp_path), "--tol", item, "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--tol {item!r}" in err and message in err
    assert not (tmp_path / "c").exists()


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.srcs, self.links, self.cells, self._cell = [], [], [], [], None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if "src" in a:
            self.srcs.append(a["src"])
        if "href" in a:
            self.links.append(a["href"])
        if tag == "td":
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag == "td":
            self.cells.append(self._cell.strip())
            self._cell = None


def _parse(path: Path) -> _Page:
    p = _Page()
    p.feed(path.read_text())
    assert p.tags[0] == "html" and not p.links and not any(s.startswith(("http", "//")) for s in p.srcs)
    return p


def test_the_report_of_a_run_is_one_self_contained_page(tmp_path):
    out = tmp_path / "run"
    assert main(RUN + ["--out", str(out), "--quiet"]) == 0
    assert main(["report", str(out), "--quiet"]) == 0
    page = _parse(out / "report.html")
    s = json.loads((out / "summary.json").read_text())
    assert len(page.srcs) == len(list(out.glob("*.png"))) == 7 and all(x.startswith("data:image/png;base64,")
                                                                      for x in page.srcs)
    k = page.cells.index("final altitude")  # the terminal's label and precision, not the code key
    assert float(page.cells[k + 1].replace(",", "")) == pytest.approx(s["altitude_final_ft"], abs=0.5)
    assert page.cells[k + 2] == "ft"


def test_the_report_of_a_monte_carlo_folder_and_of_a_validation_folder(tmp_path):
    from aresi_cosim.orchestrator.aresi.montecarlo.spec import load_spec
    from aresi_cosim.orchestrator.aresi.montecarlo.stats import statistics, write_outputs
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text('[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "uniform"\nlow = 0.9\nhigh = 1.1\n')
    spec = load_spec(spec_path)
    rng = np.random.default_rng(0)
    records = []
    for i in range(30):  # records as runs write them: the output rises with the input, plus noise
        x = spec.draw(0, i)["vehicle"]["thrust_scale"]
        summ = {"max_q_alpha_psf_deg": 1000 * x + rng.normal(0, 5), "max_abs_gimbal_deg": 1.0 + rng.normal(0, 0.1),
                "mach_final": 4.5 * x, "altitude_final_ft": 1.3e5 * x, "loss_of_control": i % 10 == 0}
        records.append({"index": i, "seed": 0, "parameters": {"vehicle": {"thrust_scale": x}}, "status": "ok",
                        "error": None, "summary": summ})
    mc = tmp_path / "mc"
    mc.mkdir()
    (mc / "campaign.json").write_text(json.dumps({"spec_file": str(spec_path), "seed": 0, "spec_digest": "x",
                                                  "spec": spec.text}))
    stats = statistics(records, spec)
    write_outputs(mc, records, stats, spec)
    assert stats["sensitivity"][0]["input"] == "vehicle.thrust_scale" and stats["sensitivity"][0]["rho"] > 0.9
    assert main(["report", str(mc), "--quiet"]) == 0
    page = _parse(mc / "report.html")
    assert len(page.srcs) == 2 and "vehicle.thrust_scale" in page.cells
    v = tmp_path / "val"
    v.mkdir()
    (v / "validation.json").write_text(json.dumps([
        {"id": "a", "kind": "reference", "description": "one", "source": "Table 1", "reference": 1.0, "value": 1.0,
         "tolerance": "absolute 0", "unit": "s", "status": "pass", "note": ""},
        {"id": "b", "kind": "reference", "description": "two", "source": "Fig. 2", "reference": [1, 2], "value": [1, 3],
         "tolerance": None, "unit": "", "status": "fail", "note": ""},
        {"id": "c", "kind": "reference", "description": "three", "source": "sec 3", "reference": "< 1", "value": 1.02,
         "tolerance": None, "unit": "-", "status": "not_reproduced", "note": "the claim is not met"}]))
    assert main(["report", str(v), "--quiet"]) == 0
    page = _parse(v / "report.html")
    # failures first, then the claims not reproduced, named above the table and in the verdict
    assert page.cells[0::8] == ["reference"] * 3 and page.cells[1::8] == ["fail", "not reproduced", "pass"]
    html = (v / "report.html").read_text()
    assert "1 pass, 1 fail, 1 not reproduced, 0 reported" in html and "1 claims of the reference not reproduced" in html
    assert 'class="verdict bad"' in html  # a fault of the software outweighs the rest
    import json as _json
    checks = _json.loads((v / "validation.json").read_text())
    (v / "validation.json").write_text(_json.dumps([c for c in checks if c["status"] != "fail"]))
    assert main(["report", str(v), "--quiet"]) == 0
    # no fault, but a claim not reproduced: neither the green of all well nor the red of a fault
    assert 'class="verdict mixed"' in (v / "report.html").read_text()


def test_a_check_status_is_computed_or_one_of_five():
    from aresi_cosim.orchestrator.aresi.studies.validation import tally_line
    from aresi_cosim.orchestrator.aresi.studies.validation.common import check, claim
    ok = check("rolldrift_B_t60", "d", "s", 0.9595, 0.9596, "-", 2e-3)
    off = check("rolldrift_B_t60", "d", "s", 0.9595, 0.99, "-", 2e-3)
    held = check("mu_peak", "d", "s", 0.8858, 1.0247, "-", status=claim(1.0247 < 1.0))
    assert (ok["status"], off["status"], held["status"]) == ("pass", "fail", "not_reproduced")
    assert claim(True) == "pass" and held["kind"] == "reference"
    with pytest.raises(ValueError, match="status 'maybe' is not one of fail, not_reproduced, reported"):
        check("mu_peak", "d", "s", 1, 1, "-", status="maybe")
    with pytest.raises(KeyError, match="no kind"):
        check("no_such_check", "d", "s", 1, 1, "-", 0.1)
    assert tally_line([ok, off, held]) == "1 pass, 1 fail, 1 not reproduced, 0 reported"
    assert tally_line([{"status": "not_implemented"}]).endswith(", 1 not implemented")


def test_report_refuses_a_folder_that_is_not_a_results_folder(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert re.search(r"not a results folder", capsys.readouterr().err)


def test_euler_angles_are_unwrapped_through_a_full_roll():
    from aresi_cosim.components.common.quaternion import quat_from_euler123
    from aresi_cosim.orchestrator.aresi.runs.plots import euler_unwrapped_deg
    roll = np.radians(np.linspace(0.0, 350.0, 71))
    q = np.array([quat_from_euler123(r, 0.1, 0.2) for r in roll])
    eul = euler_unwrapped_deg(q)
    np.testing.assert_allclose(eul[:, 0], np.degrees(roll), atol=1e-6)  # no jump at 180 deg


def test_plot_draws_angles_in_degrees_as_recorded_into_the_run_folder_by_default(tmp_path, capsys, monkeypatch):
    """An angle recorded in rad that passes +-pi (an angle of attack after a loss of control) is drawn in
    degrees as recorded, within +-180 deg, never unwound to 540; the axis names the signal and the
    unit; with no --out the figure goes into the run folder; --show with no display is one line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aresi_cosim.orchestrator.cosim import compare
    d = tmp_path / "run"
    d.mkdir()
    t = np.linspace(0.0, 1.0, 11)
    angle = np.angle(np.exp(1j * np.linspace(0.0, 3 * np.pi, 11)))  # wraps at +-pi
    rows = "\n".join(f"{a:g},{float(b)!r},{float(c)!r}" for a, b, c in zip(t, angle, 100 * t))
    (d / "results.csv").write_text("time,vehicle.alpha,vehicle.altitude\n" + rows + "\n")
    (d / "summary.json").write_text(json.dumps({"scenario": "x", "units": {"vehicle.alpha": "rad",
                                                                            "vehicle.altitude": "ft"}}))
    drawn = {}
    real_plot = matplotlib.axes.Axes.plot

    def spy(ax, x, y, *a, **kw):
        drawn[kw.get("label")] = np.asarray(y)
        return real_plot(ax, x, y, *a, **kw)
    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    labels = []
    real_ylabel = matplotlib.axes.Axes.set_ylabel
    monkeypatch.setattr(matplotlib.axes.Axes, "set_ylabel", lambda ax, text, *a, **kw: (labels.append(text),
                                                                                        real_ylabel(ax, text, *a, **kw)))
    path = compare.plot_signals(d, ["vehicle.*"])
    assert path == d / "plot_vehicle_alpha.png" and path.is_file()
    np.testing.assert_allclose(drawn["vehicle.alpha"], np.degrees(angle), atol=1e-9)
    assert np.abs(drawn["vehicle.alpha"]).max() <= 180.0
    assert labels == ["alpha (deg)", "altitude (ft)"]
    plt.close("all")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["plot", str(d), "vehicle.alpha", "--show"]) == 2
    assert "no display here" in capsys.readouterr().err


def test_a_loss_of_control_is_marked_on_every_panel_against_time_and_captions_say_what_each_shows(tmp_path,
                                                                                                 monkeypatch):
    """The roll-drift run loses control: every panel drawn against time carries the marker, in black
    dash-dot (the disturbance is red dotted), and the report captions each figure by what it shows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.axes

    from aresi_cosim.orchestrator.aresi.runs import plots
    from aresi_cosim.orchestrator.aresi.runs.outcomes import loss_of_control
    from aresi_cosim.orchestrator.aresi.runs.results import write_results
    from aresi_cosim.orchestrator.aresi.runs.runner import run
    res = run("roll-drift", backend="inprocess")
    t_loc = loss_of_control(res)
    assert t_loc is not None
    marked, time_panels = [], []
    real_vline, real_xlabel = matplotlib.axes.Axes.axvline, matplotlib.axes.Axes.set_xlabel

    def vline(ax, x, *a, **kw):
        if str(kw.get("label", "")).startswith("loss of control"):
            marked.append((id(ax), kw.get("color"), kw.get("linestyle")))
        return real_vline(ax, x, *a, **kw)

    def xlabel(ax, text, *a, **kw):
        if text == "time (s)":
            time_panels.append(id(ax))
        return real_xlabel(ax, text, *a, **kw)
    monkeypatch.setattr(matplotlib.axes.Axes, "axvline", vline)
    monkeypatch.setattr(matplotlib.axes.Axes, "set_xlabel", xlabel)
    paths = plots.plot_run(res, tmp_path / "figs")
    assert len(time_panels) == 15 and {m[0] for m in marked} == set(time_panels)
    assert {(c, ls) for _, c, ls in marked} == {("black", "-.")}
    out = tmp_path / "run"
    write_results(res, out)
    for p in paths:
        (out / p.name).write_bytes(p.read_bytes())
    assert main(["report", str(out), "--quiet"]) == 0
    html = (out / "report.html").read_text()
    caps = re.findall(r"<figcaption>(.*?)</figcaption>", html)
    assert caps and all(c in {v.replace("<", "&lt;") for v in plots.CAPTIONS.values()} for c in caps), caps


def test_a_scenario_named_with_a_newline_is_printed_on_one_line(tmp_path, capsys):
    """A file's name is data: a newline in it is shown escaped, never as a second line."""
    sc = tmp_path / "a\nb.toml"
    sc.write_text("stop_time = 0.5\n")
    assert main(["run", str(sc), "--backend", "inprocess", "--no-plots", "--out", str(tmp_path / "o")]) == 0
    out, err = capsys.readouterr()
    assert "running 'a\\nb' (inprocess) ..." in err.splitlines()
    assert out.splitlines()[0].startswith("'a\\nb' (inprocess), complete: 0.5 s simulated")


def test_a_tolerance_that_names_no_signal_is_refused(tmp_path, capsys):
    t = np.round(np.arange(0.0, 1.0001, 0.5), 10)
    a, b = _series(tmp_path, "a", t, t), _series(tmp_path, "b", t, t)
    assert main(["compare", str(a), str(b), "--tol", "x.z=abs:1", "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--tol x.z=...: matches no signal of the reference (did you mean 'x.y'?)" in err
    assert not (tmp_path / "c").exists()  # refused before the output folder is made
