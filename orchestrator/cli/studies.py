"""aresi validate, aresi figures, aresi analyze: the dissertation's checks, figures and analyses."""

from __future__ import annotations

import sys

from ..cosim.outdir import make_folder


def _cmd_validate(args) -> int:
    from ..aresi.studies.validation import validate
    out = make_folder(args.out or "results/validation")
    checks = validate(out, progress=(lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr)))
    from ..aresi.studies.validation import KIND_ORDER, counts_by_kind, ordered, tally, tally_line
    by_kind = counts_by_kind(checks)
    if not args.quiet:
        for kind in KIND_ORDER:
            print(f"{kind}: " + ", ".join(f"{k} {st.replace('_', ' ')}" for st, k in by_kind[kind].items() if k))
            for c in ordered(checks):
                if c.get("kind") == kind:
                    print(f"  {c['status'].replace('_', ' '):16s} {c['id']}")
    print(f"{tally_line(checks)}; wrote {out}/validation.json and validation.md")
    # a claim of the reference the model does not meet is a finding, not a fault: only "fail" exits 1
    return 1 if tally(checks)["fail"] else 0


def _cmd_figures(args) -> int:
    from ..aresi.figures import write_figures
    from ..aresi.figures import select
    only = [x for item in args.only or [] for x in item.split(",") if x]
    select(only or None)  # a wrong id is refused before any folder is made
    out = make_folder(args.out or "results/figures")
    say = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    entries = write_figures(out, only or None, say)
    made = [e for e in entries if e.get("made")]
    stand_ins = sum(e.get("kind") == "stand-in" for e in made)
    disagree = [e["id"] for e in made if e.get("agrees") is False]
    print(f"{len(made)} of {len(entries)} figures of the dissertation in {out} ({len(made) - stand_ins} reproduced, "
          f"{stand_ins} stand-ins drawn from our reference data; {sum('why' in e for e in entries)} cannot be made: "
          "diagrams, drawings, photographs); "
          + (f"{len(disagree)} disagree with the dissertation ({', '.join(disagree)}); " if disagree else "")
          + "figures.json lists them all and says why")
    return 0



def _cmd_analyze(args) -> int:
    from ..aresi.analyses import analyze
    out = make_folder(args.out or f"results/analysis-{args.analysis}")
    for p in analyze(args.analysis, out, progress=lambda m: print(m, file=sys.stderr)):
        print(p)
    return 0


def add_parsers(sub) -> None:
    from ..aresi.analyses import ANALYSES
    v = sub.add_parser("validate", help="every check against the dissertation: validation.json and .md")
    v.add_argument("--out", help="output folder (default results/validation)")
    v.add_argument("--quiet", action="store_true", help="print no progress")
    v.set_defaults(func=_cmd_validate, flies_vehicle=True)
    fg = sub.add_parser("figures", help="every result figure of the dissertation the model can make, with figures.json")
    fg.add_argument("--out", help="output folder (default results/figures)")
    fg.add_argument("--only", nargs="+", metavar="ID", help="figure ids (2.12, B.7) or chapters (2, 3, 4, 5, B), "
                    "space- or comma-separated; default: all (several minutes: it flies the ascents it draws)")
    fg.add_argument("--quiet", action="store_true", help="print no progress")
    fg.set_defaults(func=_cmd_figures, flies_vehicle=True)
    a = sub.add_parser("analyze", help="linear analyses of the dissertation (JSON + PNG)")
    a.add_argument("analysis", choices=list(ANALYSES), help="; ".join(f"{k}: {v}" for k, v in ANALYSES.items()))
    a.add_argument("--out", help="output folder (default results/analysis-ANALYSIS)")
    a.set_defaults(func=_cmd_analyze, flies_vehicle=True)
