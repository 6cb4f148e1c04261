"""The adversarial and bad-input tests once more, with every call through pythonfmu: the rest of the
suite runs the FMUs on the loader's fast path (what an FMU takes unless ARESI_LOADER_FAST_PATH=0),
this run shows the fallback holds the same guards."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
GUARDS = ["tests/badinput", "tests/fmus/test_c_host.py", "tests/fmus/test_exit.py", "tests/fmus/test_fast_path.py",
          "tests/cosim/test_fmu_statuses.py"]


@pytest.mark.slow
def test_the_adversarial_and_bad_input_tests_pass_with_every_call_through_pythonfmu(tmp_path):
    env = {**os.environ, "ARESI_LOADER_FAST_PATH": "0"}
    env.pop("PYTEST_XDIST_WORKER", None)
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          "-m", "not slow", "--basetemp", str(tmp_path / "inner"), *GUARDS],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=1200)
    tail = "\n".join(run.stdout.strip().splitlines()[-15:])
    assert run.returncode == 0, tail
    assert " passed" in tail and "failed" not in tail and "error" not in tail, tail
