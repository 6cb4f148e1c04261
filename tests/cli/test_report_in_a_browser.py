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
    out.push({right: Math.round(box.getBoundingClientRect().right), width: width});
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
