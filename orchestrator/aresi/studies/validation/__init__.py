"""`aresi validate`: every check against the dissertation, as validation.json and validation.md.

Each check is an object with id, description, source (equation/table/figure), reference, value,
tolerance, unit, status and note. status: "pass" / "fail" against the tolerance ("fail" is a fault of
the software: the command exits 1); "not_reproduced" where a claim of the reference is not met by the
model, flown or analysed (the note says why, and where the claim is false on the reference's own data
it gives both numbers); "reported" where the reference states no number or claim to hold the value to
(both are given); "not_implemented" for an analysis this version does not have yet.
"""

from __future__ import annotations

import json
from pathlib import Path

from .axisym import axisym_checks
from .common import STATUSES, short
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


KIND_ORDER = ("reference", "calibration", "consistency")
KIND_TEXT = {"reference": "against a number the reference states, which the model was not fitted to",
             "calibration": "against a number the reference data were fitted to reproduce (agreement shows the fit "
                            "holds)",
             "consistency": "two computations of our own against each other"}
STATUS_ORDER = STATUSES


def tally(checks: list) -> dict:
    """{status: n} over every status."""
    return {st: sum(c["status"] == st for c in checks) for st in STATUS_ORDER}


def tally_line(checks: list) -> str:
    """"26 pass, 0 fail, 5 not reproduced, 10 reported" (and the checks not implemented, where any are):
    the line that ends `aresi validate` and heads validation.md and the report."""
    n = tally(checks)
    line = f"{n['pass']} pass, {n['fail']} fail, {n['not_reproduced']} not reproduced, {n['reported']} reported"
    return line + (f", {n['not_implemented']} not implemented" if n["not_implemented"] else "")


def counts_by_kind(checks: list) -> dict:
    """{kind: {status: n}} in the order the terminal and validation.md show them."""
    return {k: {st: sum(c["status"] == st for c in checks if c.get("kind") == k) for st in STATUS_ORDER}
            for k in KIND_ORDER}


def ordered(checks: list) -> list:
    """The checks grouped by kind, failures first within each."""
    return sorted(checks, key=lambda c: (KIND_ORDER.index(c.get("kind", "consistency")), STATUS_ORDER.index(c["status"])))


def markdown(checks: list) -> str:
    by_kind = counts_by_kind(checks)
    lines = ["# Validation against the dissertation", "", tally_line(checks) + ".", ""]
    if tally(checks)["not_reproduced"]:
        lines += ["Not reproduced (claims of the reference the model does not meet; the notes say why): "
                  + ", ".join(f"`{c['id']}`" for c in checks if c["status"] == "not_reproduced") + ".", ""]
    lines += [f"- **{k}** ({KIND_TEXT[k]}): " + ", ".join(f"{n} {st.replace('_', ' ')}" for st, n in by_kind[k].items()
                                                          if n) for k in KIND_ORDER]
    lines += ["", "| kind | id | source | reference | value | unit | tolerance | status |",
              "|---|---|---|---|---|---|---|---|"]
    for c in ordered(checks):
        lines.append(f"| {c.get('kind', '')} | `{c['id']}` | {c['source']} | {short(c['reference'])} | "
                     f"{short(c['value'])} | {c['unit']} | {c['tolerance'] or ''} | **{c['status']}** |")
    lines += ["", "![roll drift onset](rolldrift_onset.png)", "",
              "![trajectories with and without roll control, Figure 4.32](fig432_trajectories.png)", "",
              "![mu bounds, Figure 3.21](mu.png)", "",
              "The other analyses draw their own figures: `aresi analyze impulse|loci|linearize|hoelkner|rolldrift|mu`.",
              "", "## Notes", ""]
    lines += [f"- `{c['id']}`: {c['description']}. {c['note']}" for c in checks if c["note"]]
    return "\n".join(lines) + "\n"
