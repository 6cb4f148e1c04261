"""Every example runs as a user runs it, from another folder, and prints what it says it does."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

pytestmark = pytest.mark.slow  # each flies ascents


def run_example(name: str, *args, cwd) -> str:
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, timeout=900,
                          cwd=cwd)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_every_example_has_a_test():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == ["run_nominal_and_wind.py", "ssp_swap_and_events.py"]


def test_nominal_and_wind_prints_the_in_flight_alpha(tmp_path, fmu_dir):
    out = run_example("run_nominal_and_wind.py", "--fmu-dir", str(fmu_dir), cwd=tmp_path)  # through the FMUs
    rows = {m.group(1): float(m.group(2)) for m in re.finditer(r"^(\w+)\s.*max \|alpha\|\s+([\d.]+) deg", out, re.M)}
    assert set(rows) == {"nominal", "wind"}, out
    assert rows["nominal"] < 5.0 and rows["wind"] < 15.0, out  # not the 90 deg of the pad
    assert out.count("loss of control: none") == 2, out


def test_ssp_swap_and_events_runs_the_three_parts(tmp_path, fmu_dir):
    """It builds the FMUs first if they are missing or stale, as it says, and writes its SSP here."""
    fresh = tmp_path / "fmus"
    fresh.mkdir()
    for f in fmu_dir.glob("*.fmu"):
        (fresh / f.name).write_bytes(f.read_bytes())
    (fresh / "AresiRCS.fmu").unlink()
    out = run_example("ssp_swap_and_events.py", "--fmu-dir", str(fresh), cwd=tmp_path)
    assert (fresh / "AresiRCS.fmu").is_file() and (tmp_path / "example.ssp").is_file()
    assert re.search(r"SSP run: altitude \d+ ft at 20 s", out), out
    assert "degraded RCS: largest roll torque" in out and "events applied:" in out, out
