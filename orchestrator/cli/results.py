"""aresi plot, aresi compare, aresi report: what a user reads from results folders."""

from __future__ import annotations

import sys
from pathlib import Path

from .common import UserError


def _cmd_plot(args) -> int:
    import os
    from ..cosim.compare import plot_signals
    if args.show and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform in ("win32",
                                                                                                         "darwin")):
        raise UserError("plot --show: no display here (DISPLAY is not set); the figure is written with --out")
    notes: list = []
    path = plot_signals(args.dir, args.var, args.out, radians=args.radians, show=args.show, notes=notes)
    for note in notes:
        print(f"aresi: note: {note}", file=sys.stderr)
    if not args.quiet:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _cmd_compare(args) -> int:
    from ..aresi.runs.results import COMPARE_PRIORITY, SUMMARY_UNITS
    from ..cosim.compare import compare, summary_line
    from ..cosim.tolerances import parse_tolerances
    rules = parse_tolerances(args.tol)  # a wrong one is refused before any folder is read
    out = Path(args.out or "results/comparison")
    report = compare(args.dirs, out, signals=args.signals, tolerances=rules, priority=COMPARE_PRIORITY,
                     outcome_units=SUMMARY_UNITS)
    if not args.quiet:
        for line in summary_line(report):
            print(line)
        print(f"wrote {out}/comparison.json" + (f" and {len(report['figures'])} figure(s)" if report["figures"] else ""),
              file=sys.stderr)
    # as diff does: 1 when a signal is out of its tolerance
    return 0 if report["pass"] else 1


def _cmd_report(args) -> int:
    from ..aresi.report import write_report
    path = write_report(Path(args.dir))
    if not args.quiet:
        print(f"wrote {path}", file=sys.stderr)
    return 0



def add_parsers(sub) -> None:
    pl = sub.add_parser("plot", help="plot chosen signals of a results folder against time")
    pl.add_argument("dir", help="a results folder (written by aresi run)")
    pl.add_argument("var", nargs="+", metavar="VAR", help="signals, INSTANCE.VARIABLE, globs allowed ('vehicle.q?')")
    pl.add_argument("--out", help="the figure file; its suffix (.png, .svg, .pdf) sets the format (default "
                                  "DIR/plot_<first signal>.png)")
    pl.add_argument("--radians", action="store_true", help="draw angles as recorded, in radians, not unwrapped")
    pl.add_argument("--show", action="store_true", help="also open the figure in a window (needs a display)")
    pl.add_argument("--quiet", action="store_true", help="print nothing but errors")
    pl.set_defaults(func=_cmd_plot)
    cm = sub.add_parser("compare", help="compare results folders: comparison.json and overlays of the largest differences")
    cm.add_argument("dirs", nargs="+", metavar="DIR", help="two or more results folders; the first is the reference")
    cm.add_argument("--out", help="output folder (default results/comparison)")
    cm.add_argument("--signals", nargs="+", metavar="PATTERN", help="compare only these signals (globs, "
                                                                    "'vehicle.*'); the outcomes are always compared")
    cm.add_argument("--tol", action="append", metavar="GLOB=SPEC",
                    help="the tolerance of the signals a glob matches: abs:X (in the signal's unit), rel:Y (of the "
                         "reference's magnitude), time:Z (s), comma-separated, e.g. 'vehicle.alpha=abs:1e-4,time:0.02'; "
                         "repeatable, a later one wins; a signal none names may differ by 1e-6 of its largest "
                         "magnitude. Exit status 1 when a signal is out of its tolerance")
    cm.add_argument("--quiet", action="store_true", help="print nothing but errors")
    cm.set_defaults(func=_cmd_compare)
    rp = sub.add_parser("report", help="a self-contained report.html of a run, Monte Carlo or validation folder")
    rp.add_argument("dir", help="the folder (of aresi run, aresi montecarlo or aresi validate)")
    rp.add_argument("--quiet", action="store_true", help="print nothing but errors")
    rp.set_defaults(func=_cmd_report)
