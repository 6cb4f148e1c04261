"""The report as a person sees it: rendered by headless Chromium (Debian's `chromium`), no table runs
off the page at the width of a laptop screen, and the verdict and the provenance are on it. Skipped
where no Chromium is installed (.ci/run installs it where apt-get can)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import pytest

from aresi_cosim.orchestrator.cli import main

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(CHROMIUM is None, reason="no Chromium here (apt-get install chromium)")]

# Measures, once the page is laid out, every table's right edge and that of the box it may scroll in;
# the result is written into the page, which Chromium then prints.
PROBE = """<script>
window.addEventListener("load", () => {
  const width = document.documentElement.clientWidth;
  const out = [];
  for (const t of document.querySelectorAll("table")) {
    const box = t.closest(".scroll") || t;
    out.push({right: Math.round(box.getBoundingClientRect().right), width: width,
              table_right: Math.round(t.getBoundingClientRect().right)});
  }
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def rendered(page, tmp_path, width: int = 1280) -> tuple[str, list]:
    probe = tmp_path / "probe.html"
    probe.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
    done = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", f"--window-size={width},900",
                           "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-1500:]
    found = re.search(r'<pre id="probe">(.*?)</pre>', done.stdout, re.S)
    assert found, done.stdout[-1500:]
    return done.stdout, json.loads(found.group(1).replace("&quot;", '"'))


def test_no_table_of_a_run_report_overflows_and_the_verdict_is_on_top(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "degraded-rcs", "--backend", "inprocess", "--stop-time", "25", "--out", str(out),
                 "--quiet"]) == 0
    assert main(["report", str(out), "--quiet"]) == 0
    dom, boxes = rendered(out / "report.html", tmp_path, 1024)
    assert len(boxes) >= 4
    assert all(b["right"] <= b["width"] for b in boxes), boxes
    assert 'class="verdict good"' in dom and "no loss of control" in dom
    assert re.search(r"Written by aresi-cosim \S+.* on \d{4}-\d\d-\d\d \d\d:\d\d UTC; Python 3\.\d+", dom)


def test_a_wide_validation_table_scrolls_instead_of_running_off_the_page(tmp_path):
    v = tmp_path / "val"
    v.mkdir()
    long = "x" * 400
    (v / "validation.json").write_text(json.dumps([
        {"id": "a", "kind": "reference", "description": long, "source": "Table 1", "reference": list(range(60)),
         "value": list(range(60)), "tolerance": None, "unit": "s", "status": "pass", "note": ""}]))
    assert main(["report", str(v), "--quiet"]) == 0
    dom, boxes = rendered(v / "report.html", tmp_path, 800)
    assert boxes and all(b["right"] <= b["width"] for b in boxes), boxes


def test_a_monte_carlo_report_fits_a_laptop_screen_with_the_terminals_names(tmp_path):
    """At 1024 px no table of a campaign's report is wider than the page (none needs to scroll), and the
    statistics name each outcome as the terminal's outcome table does, with its unit."""
    import numpy as np

    from aresi_cosim.orchestrator.aresi.montecarlo.spec import load_spec
    from aresi_cosim.orchestrator.aresi.montecarlo.stats import statistics, write_outputs
    from aresi_cosim.orchestrator.aresi.runs.results import SUMMARY_UNITS
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text('[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "uniform"\nlow = 0.9\nhigh = 1.1\n'
                         '[[dispersion]]\nset = "vehicle.wind_from_azimuth"\ndist = "uniform"\nlow = 0.0\n'
                         'high = 6.283185307179586\n')
    spec = load_spec(spec_path)
    rng = np.random.default_rng(0)
    records = []
    for i in range(40):  # outcomes of realistic size: altitudes of 130,000 ft, Q-alpha of thousands
        x = spec.draw(0, i)["vehicle"]
        summ = {k: float(v) for k, v in {
            "max_qbar_psf": 717 * x["thrust_scale"], "t_max_qbar_s": 62.3 + rng.normal(0, 0.5),
            "max_q_alpha_psf_deg": 1500 + rng.normal(0, 100), "max_abs_alpha_deg": 2.1 + rng.normal(0, 0.1),
            "max_abs_beta_deg": 1.1 + rng.normal(0, 0.1), "max_abs_gimbal_deg": 1.3 + rng.normal(0, 0.05),
            "mach_final": 4.5 * x["thrust_scale"], "altitude_final_ft": 130_025.0 * x["thrust_scale"],
            "launch_azimuth_deg": 42.8369, "roll_maneuver_deg": 47.16, "roll_maneuver_command_deg": 47.16,
            "max_bending_rotation_deg": 0.0123 + rng.normal(0, 1e-3), "stop_time_s": 120.0,
            "outcomes_until_s": 120.0}.items()}
        records.append({"index": i, "seed": 0, "parameters": {"vehicle": x}, "status": "ok", "error": None,
                        "summary": {**summ, "loss_of_control": i % 20 == 0,
                                    "t_loss_of_control_s": 80.0 if i % 20 == 0 else None}})
    mc = tmp_path / "mc"
    mc.mkdir()
    (mc / "campaign.json").write_text(json.dumps({"spec_file": str(spec_path), "seed": 0, "spec_digest": "x",
                                                  "spec": spec.text}))
    write_outputs(mc, records, statistics(records, spec), spec)
    assert main(["report", str(mc), "--quiet"]) == 0
    dom, boxes = rendered(mc / "report.html", tmp_path, 1024)
    assert len(boxes) >= 2 and all(b["table_right"] <= b["width"] for b in boxes), boxes
    assert "final altitude" in dom and "max Q-alpha (in flight)" in dom and "psf*deg" in dom
    stats = json.loads((mc / "statistics.json").read_text())
    assert stats["outputs"]["mach_final"]["unit"] == SUMMARY_UNITS["mach_final"] == "-"
