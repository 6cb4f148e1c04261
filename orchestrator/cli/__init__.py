"""The `aresi` command line (also `python -m aresi_cosim`): a thin layer over the application
(orchestrator.aresi) and the engine (orchestrator.cosim), one module per command group.

  aresi build                          build the FMUs and the Ares-I system (AresI.ssp)
  aresi fmus                           the built FMUs, their folder and whether they are current
  aresi scenarios                      list the scenarios
  aresi run SCENARIO [--out DIR] ...   run one (a name or a .toml file): results.csv, summary.json, plots
  aresi run --ssp FILE [--out DIR]     run any SSP system of FMI 2.0 co-simulation FMUs
  aresi describe FMU                   the FMU's interface table
  aresi analyze impulse|loci|mu|...    the dissertation's analyses (JSON + PNG)
  aresi figures [--out DIR]            every result figure of the dissertation, with figures.json
  aresi validate                       every check against the dissertation
  aresi montecarlo SPEC --runs N ...   a dispersion campaign on Dask
  aresi plot | compare | report        read results folders
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import campaigns, fmus, results, runs, studies
from .common import Help, Parser

# the order `aresi --help` lists the commands in
GROUPS = (fmus, runs, campaigns, studies, results)
ORDER = ("build", "fmus", "scenarios", "run", "bench", "montecarlo", "validate", "figures", "plot", "compare",
         "report", "describe", "analyze")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("aresi-cosim")
    except PackageNotFoundError:
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="aresi", description="Ares-I ascent co-simulation component set", formatter_class=Help)
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.add_argument("--version", action="version", version=f"aresi-cosim {_version()}")
    # --debug is also taken after the command; SUPPRESS keeps a --debug before it from being reset
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    made = {}

    class _Sub:
        """The subparsers as each group sees them: every command takes --debug and shows defaults."""

        @staticmethod
        def add_parser(name, **kw):
            kw.setdefault("formatter_class", Help)
            made[name] = kw
            return sub.add_parser(name, parents=[common], **kw)

    for group in GROUPS:
        group.add_parsers(_Sub)
    # argparse lists commands in the order they were added; the groups add theirs in their own
    order = {n: k for k, n in enumerate(ORDER)}
    sub._choices_actions.sort(key=lambda a: order.get(a.dest, len(order)))
    sub.choices = dict(sorted(sub.choices.items(), key=lambda kv: order.get(kv[0], len(order))))
    sub.metavar = "{" + ",".join(sub.choices) + "}"
    return p


def main(argv=None) -> int:
    from ..aresi.errors import ONE_LINE_ERRORS
    from ..cosim import interrupts
    parser = build_parser()
    args = parser.parse_args(argv)
    old = interrupts.install()
    try:
        if getattr(args, "flies_vehicle", False) and not getattr(args, "ssp", None):
            from ..aresi.errors import check_environment
            check_environment()
        status = args.func(args)
        sys.stdout.flush()  # a reader of stdout that went away (`aresi ... | head`) is met here, not at exit
        return status
    except BrokenPipeError:
        # what the reader took is all it wanted: no error to report. Python would meet the closed pipe
        # again flushing stdout at exit, so stdout now goes nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE: the status of a command the closed pipe's signal ends
    except ONE_LINE_ERRORS as exc:  # the user's mistake, or what cannot be done here: one line, status 2
        if args.debug:
            raise
        print(f"aresi: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM where no command handles it (reading a scenario)
        if args.debug:
            raise
        print(f"aresi: error: {str(exc) or 'interrupted'}", file=sys.stderr)
        return 2
    except Exception as exc:  # a fault of ours, not the user's: say so, and keep the traceback
        if args.debug:
            raise
        where = _keep_traceback()
        print(f"aresi: internal error: {type(exc).__name__}: {' '.join(str(exc).split())[:300]} -- a bug in "
              f"aresi-cosim; the traceback is in {where} (--debug prints it here)", file=sys.stderr)
        return 1
    finally:
        interrupts.restore(old)


def _keep_traceback() -> str:
    """The traceback of the exception being handled, in a file of the user's cache folder."""
    import os
    import time
    import traceback

    import platformdirs

    folder = Path(platformdirs.user_cache_dir("aresi-cosim")) / "logs"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"aresi-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
        path.write_text(traceback.format_exc())
        return str(path)
    except OSError:
        return "(not written: the cache folder is not writable)"


if __name__ == "__main__":
    sys.exit(main())
