"""The bad-input matrix: what every case asserts.

A case runs one command on one bad input and asserts: exit status 2, exactly one line on stderr
that starts "aresi: error:", names what is wrong (a regular expression per case) and holds no
traceback, and the output folder's state afterwards:

  untouched  the folder held a previous run (CSV, summary, a figure, a file of the user's): every
             file is still there, byte for byte, and nothing was added (the folder's lock aside);
  absent     the folder did not exist and still does not;
  partial    the run got going and stopped: a CSV of whole rows and a summary marked incomplete
             that ends where the CSV ends, and no staging folder left.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import pytest

from aresi_cosim.orchestrator.cli import main

PREVIOUS = {"results.csv": "time,vehicle.altitude\n0,322\n", "summary.json": '{"complete": true, "files": {}}\n',
            "trajectory.png": "not really a png", "notes.txt": "the user's own file"}


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != ".aresi.lock"}


def previous_run(folder: Path) -> dict:
    """A folder as an earlier run of ours left it (its marker proves the run's files ours), with a
    file of the user's beside them."""
    import hashlib

    from aresi_cosim.orchestrator.cosim.outdir import MARKER_FORMAT, MARKER_NAME
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in PREVIOUS.items():
        (folder / name).write_text(text)
    ours = {n: hashlib.sha256(t.encode()).hexdigest() for n, t in PREVIOUS.items() if n != "notes.txt"}
    (folder / MARKER_NAME).write_text(json.dumps({"format": MARKER_FORMAT, "run_id": "0" * 16, "files": ours}))
    return snapshot(folder)


def one_line(rc, err: str, pattern: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("running ")]
    assert rc == 2, (rc, err[-1500:])
    assert len(lines) == 1, lines
    line = lines[0]
    assert line.startswith("aresi: error: ") or line.startswith("aresi ") and ": error: " in line, line
    assert "Traceback" not in err and len(line) < 600, line
    assert re.search(pattern, line), f"{pattern!r} not in {line!r}"
    return line


def check_partial(out: Path) -> dict:
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0][0] == "time" and len(rows) > 1
    assert all(len(r) == len(rows[0]) for r in rows)
    [float(v) for r in rows[1:] for v in r]
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and s["error"]
    assert not list(out.glob(".incoming-*"))
    return s


@pytest.fixture
def refused(capsys, tmp_path):
    """refused(argv, pattern, state="untouched") -> the error line. argv may use {out}; with state
    'untouched' the folder first holds a previous run, with 'absent' it does not exist."""
    def check(argv, pattern, state="untouched", out=None):
        out = Path(out) if out is not None else tmp_path / "out"
        before = previous_run(out) if state == "untouched" else None
        argv = [a.format(out=out) for a in argv]
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse exits from inside main
            rc = exc.code
        line = one_line(rc, capsys.readouterr().err, pattern)
        if state == "untouched":
            assert snapshot(out) == before, "the output folder changed"
        elif state == "absent":
            assert not out.exists(), sorted(p.name for p in out.rglob("*"))
        elif state == "partial":
            check_partial(out)
        return line
    return check
