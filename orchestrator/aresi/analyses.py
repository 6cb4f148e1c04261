"""`aresi analyze NAME`: the dissertation's analyses by name, each writing its JSON and figures into a
folder."""

from __future__ import annotations

import json
from pathlib import Path

ANALYSES = {
    "impulse": "Figures 3.11-3.12",
    "loci": "root loci 3.4, 3.9, 3.10, Bode plots and margins (JSON)",
    "linearize": "Appendix C at 60 s, analytic and numerical",
    "hoelkner": "drift- and load-minimum gains and LQR (3.16-3.34)",
    "rolldrift": "the criterion 4.10-4.13 (Figure 4.5), 4.34 and Table 5.2",
    "mu": "robust stability bounds (Figure 3.21) and the weights",
    "axisym": "Tables 4.4 and 5.3 flown on the axisymmetric body (Figures 4.9-4.25, 5.1-5.24)",
}


def analyze(name: str, out: Path, progress=None) -> list:
    """Run the analysis `name` (one of ANALYSES) into `out`; the paths it wrote."""
    say = progress or (lambda m: None)
    if name == "impulse":
        from aresi_cosim.analysis.plots import plot_impulse_responses
        return plot_impulse_responses(out)
    if name in ("loci", "linearize"):
        from aresi_cosim.analysis import linearize, loci

        from .studies.linear import operating_point
        return (loci if name == "loci" else linearize).analyze(out, operating_point(60.0, "rigid"))
    if name == "rolldrift":
        from aresi_cosim.analysis.rolldrift import analyze as run
        return run(out)
    if name == "hoelkner":
        from aresi_cosim.analysis.hoelkner import analyze as run
        return run(out)
    if name == "mu":
        from aresi_cosim.analysis.robust import analyze as run
        return run(out, progress=say)
    if name == "axisym":
        return analyze_axisym(out, progress=say)
    from ..cosim.errors import InvalidInput, did_you_mean
    raise InvalidInput(f"unknown analysis {name!r}{did_you_mean(name, ANALYSES)}; known: {', '.join(ANALYSES)}")


# the figures of Tables 4.4 and 5.3
AXISYM_FIGURES = ["4.9", "4.10", "4.11", *(f"4.{k}" for k in range(12, 26)), *(f"5.{k}" for k in range(1, 25))]


def analyze_axisym(out_dir, progress=lambda m: None) -> list:
    """`aresi analyze axisym`: Tables 4.4 and 5.3 and section 5.4's spin rates flown on the axisymmetric
    body (studies.axisym). axisym.json holds each case (what the run does, against the reference's claim, as `aresi validate`
    checks it); the figures of both tables beside it."""
    from .figures import write_figures
    from .figures.context import Context
    from .studies.validation.axisym import axisym_checks

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ctx = Context(progress)
    checks = axisym_checks(progress, ctx.table44, ctx.table53)
    path = out_dir / "axisym.json"
    path.write_text(json.dumps({c["id"]: c for c in checks}, indent=2, default=float) + "\n")
    entries = write_figures(out_dir, AXISYM_FIGURES, progress, ctx)
    return [path] + [out_dir / e["file"] for e in entries if e.get("made") and e["id"] in AXISYM_FIGURES]
