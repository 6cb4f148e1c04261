"""The `aresi` command line (also `python -m orchestrator`).

  aresi build                          build the FMUs into fmus/
  aresi scenarios                      list the scenarios
  aresi run SCENARIO [--out DIR] ...   run one, write results.csv, summary.json and plots
  aresi analyze impulse [--out DIR]    Figures 3.11-3.12 from the linear pitch model
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


class UserError(Exception):
    """A mistake in the command line or its files: reported in one line, exit status 2."""


def _cmd_scenarios(args) -> int:
    from .aresi import SCENARIOS
    for name, sc in SCENARIOS.items():
        print(f"{name:12s} {sc.description}")
    return 0


def _parse_params(items) -> dict:
    out: dict = {}
    for item in items or []:
        key, sep, val = item.partition("=")
        inst, dot, var = key.partition(".")
        if not sep or not dot or not var:
            raise UserError(f"--param {item!r}: expected INSTANCE.VARIABLE=VALUE")
        try:
            value = float(val)
        except ValueError:
            raise UserError(f"--param {item!r}: {val!r} is not a number") from None
        out.setdefault(inst, {})[var] = value
    return out


def _cmd_run(args) -> int:
    from components.common.model import ModelError

    from .aresi import SCENARIOS, run
    from .backends.fmu import FmuError
    from .plots import plot_run
    from .results import CsvSink, write_results

    if args.scenario not in SCENARIOS:
        raise UserError(f"unknown scenario {args.scenario!r}; known: {', '.join(SCENARIOS)}")
    overrides = _parse_params(args.param)
    out = Path(args.out or f"results/{args.scenario}")
    if not args.quiet:
        print(f"running {args.scenario} ({args.backend}) ...", file=sys.stderr)
    sink = CsvSink(out)
    progress = _progress_bar() if (sys.stderr.isatty() and not args.quiet) else None
    try:
        res = run(args.scenario, overrides=overrides, stop_time=args.stop_time, step=args.step,
                  algorithm=args.algorithm, backend=args.backend,
                  fmu_dir=Path(args.fmu_dir) if args.fmu_dir else None, sink=sink, progress=progress)
    except (ModelError, ValueError, FileNotFoundError, FmuError, RuntimeError, KeyboardInterrupt) as exc:
        sink.close()
        partial = getattr(exc, "partial_results", None)
        msg = "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc)
        if partial is not None:
            write_results(partial, out, streamed=True, complete=False, error=msg)
            msg += f" (results up to t = {partial.time[-1]:g} s kept in {out})" if len(partial.time) else ""
        raise UserError(msg) from None
    finally:
        sink.close()
        if progress is not None:
            print(file=sys.stderr)
    summary = write_results(res, out, streamed=True)
    figs = [] if args.no_plots else plot_run(res, out)
    if not args.quiet:
        keep = {k: v for k, v in summary.items() if k != "units"}
        print(json.dumps(keep, indent=2))
        print(f"wrote {out}/results.csv, summary.json" + (f" and {len(figs)} plots" if figs else ""),
              file=sys.stderr)
    return 0


def _cmd_build(args) -> int:
    from .aresi import ROOT
    from .fmu_build import build_all, write_interface_docs
    out = Path(args.out) if args.out else ROOT / "fmus"
    build_all(out, quiet=args.quiet)
    write_interface_docs(ROOT / "docs" / "fmus")
    return 0


def _cmd_analyze(args) -> int:
    out = Path(args.out or f"results/analysis-{args.analysis}")
    if args.analysis == "impulse":
        from analysis.plots import plot_impulse_responses
        paths = plot_impulse_responses(out)
    else:  # argparse restricts the choices
        raise UserError(f"unknown analysis {args.analysis!r}")
    for p in paths:
        print(p)
    return 0


def _progress_bar():
    import time as _time
    start = _time.perf_counter()
    last = [0.0]

    def show(t: float, t_stop: float) -> None:
        now = _time.perf_counter()
        if now - last[0] < 0.2 and t < t_stop:
            return
        last[0] = now
        frac = t / t_stop if t_stop > 0 else 1.0
        bar = "#" * int(30 * frac)
        print(f"\r[{bar:<30}] t = {t:6.1f} / {t_stop:g} s  {now - start:5.1f} s wall", end="", file=sys.stderr)
    return show


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="aresi", description="Ares-I ascent co-simulation component set")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build the FMUs (same as python build_fmus.py)")
    b.add_argument("--out", help="output folder (default fmus/)")
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(func=_cmd_build)
    s = sub.add_parser("scenarios", help="list the scenarios")
    s.set_defaults(func=_cmd_scenarios)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario")
    r.add_argument("--out", help="output folder (default results/SCENARIO)")
    r.add_argument("--backend", default="fmu", choices=["fmu", "inprocess"],
                   help="fmu: the built FMUs through fmpy (default); inprocess: the same wrapper classes directly")
    r.add_argument("--fmu-dir", help="folder of the built FMUs (default fmus/ of the checkout)")
    r.add_argument("--param", action="append", metavar="INSTANCE.VAR=VALUE", help="override a parameter")
    r.add_argument("--step", type=float, help="communication step (s)")
    r.add_argument("--stop-time", type=float, help="stop time (s)")
    r.add_argument("--algorithm", default="jacobi", choices=["jacobi", "gauss-seidel"])
    r.add_argument("--no-plots", action="store_true")
    r.add_argument("--quiet", action="store_true")
    r.set_defaults(func=_cmd_run)
    a = sub.add_parser("analyze", help="linear analyses of the dissertation (JSON + PNG)")
    a.add_argument("analysis", choices=["impulse"], help="impulse: Figures 3.11-3.12")
    a.add_argument("--out", help="output folder (default results/analysis-ANALYSIS)")
    a.set_defaults(func=_cmd_analyze)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UserError as exc:
        if args.debug:
            raise
        print(f"aresi: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
