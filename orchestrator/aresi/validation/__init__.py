"""`aresi validate`: every check against the dissertation, as validation.json and validation.md.

Each check is an object with id, description, source (equation/table/figure), reference, value,
tolerance, unit, status and note. status: "pass" / "fail" against the tolerance; "reported" where the
reference states no number to meet or is itself inconsistent (both values are given, with which one is
self-consistent); "not_implemented" for an analysis this version does not have yet.
"""

from __future__ import annotations

import json
from pathlib import Path

from .axisym import axisym_checks
from .common import short
from .flights import nonlinear_checks
from .linear import linear_checks


def validate(out_dir: Path, progress=print) -> list:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    checks = linear_checks(progress, out_dir) + nonlinear_checks(progress, out_dir) + axisym_checks(progress)
    tmp = out_dir / "validation.json.part"
    tmp.write_text(json.dumps(checks, indent=2, default=float) + "\n")
    tmp.replace(out_dir / "validation.json")
    (out_dir / "validation.md").write_text(markdown(checks))
    return checks


def markdown(checks: list) -> str:
    count = {s: sum(c["status"] == s for c in checks) for s in ("pass", "fail", "reported", "not_implemented")}
    lines = ["# Validation against the dissertation", "",
             f"{count['pass']} pass, {count['fail']} fail, {count['reported']} reported, "
             f"{count['not_implemented']} not implemented.", "",
             "| id | source | reference | value | unit | tolerance | status |", "|---|---|---|---|---|---|---|"]
    for c in checks:
        lines.append(f"| `{c['id']}` | {c['source']} | {short(c['reference'])} | {short(c['value'])} | {c['unit']} | "
                     f"{c['tolerance'] or ''} | **{c['status']}** |")
    lines += ["", "![roll drift onset](rolldrift_onset.png)", "",
              "![trajectories with and without roll control, Figure 4.32](fig432_trajectories.png)", "",
              "![mu bounds, Figure 3.21](mu.png)", "",
              "The other analyses draw their own figures: `aresi analyze impulse|loci|linearize|hoelkner|rolldrift|mu`.",
              "", "## Notes", ""]
    lines += [f"- `{c['id']}`: {c['description']}. {c['note']}" for c in checks if c["note"]]
    return "\n".join(lines) + "\n"
