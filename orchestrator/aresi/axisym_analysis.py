"""`aresi analyze axisym`: Tables 4.4 and 5.3 flown on the axisymmetric body (orchestrator.aresi.axisym),
their outcomes as `aresi validate` checks them, and their figures."""

from __future__ import annotations

import json
from pathlib import Path

from .figures import write_figures
from .figures.context import Context
from .validation.axisym import axisym_checks

FIGURES = ["4.9", "4.10", "4.11", *(f"4.{k}" for k in range(12, 26)), *(f"5.{k}" for k in range(1, 25))]


def analyze(out_dir, progress=lambda m: None) -> list:
    """`aresi analyze axisym`: axisym.json (each case of Tables 4.4 and 5.3: what the run does, against
    the reference's claim, as `aresi validate` checks it) and the figures of both tables."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ctx = Context(progress)
    checks = axisym_checks(progress, ctx.table44, ctx.table53)
    path = out_dir / "axisym.json"
    path.write_text(json.dumps({c["id"]: c for c in checks}, indent=2, default=float) + "\n")
    entries = write_figures(out_dir, FIGURES, progress, ctx)
    return [path] + [out_dir / e["file"] for e in entries if e.get("made") and e["id"] in FIGURES]
