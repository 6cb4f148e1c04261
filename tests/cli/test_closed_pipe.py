"""A command whose reader goes away (`aresi describe X | head -1`): no error said, no traceback, and the
status a command the closed pipe's signal ends would have."""

from __future__ import annotations

import subprocess
import sys


def test_a_closed_stdout_ends_the_command_quietly(fmu_dir):
    p = subprocess.Popen([sys.executable, "-m", "aresi_cosim", "describe", str(fmu_dir / "AresiVehicle.fmu")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # the reader is gone before the command writes its table
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(timeout=120) == 141, err
    assert err == "", err
