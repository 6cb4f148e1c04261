"""aresi build, aresi fmus, aresi describe: the FMUs, where they are and what they hold."""

from __future__ import annotations

import json
from pathlib import Path
import sys

from .common import UserError


def _cmd_build(args) -> int:
    from ..aresi.exports.products import build_everything
    build_everything(args.out, quiet=args.quiet)
    return 0


def _headline(text: str, width: int = 64) -> str:
    """A description's first clause, cut at a word to fit a terminal line (`describe` shows it all)."""
    head = text.split(": ")[0].split(". ")[0].rstrip(".")
    return head if len(head) <= width else head[:width].rsplit(" ", 1)[0] + " ..."


def _cmd_fmus(args) -> int:
    from ..aresi.system.builds import fmu_inventory
    inv = fmu_inventory(args.fmu_dir)
    if args.json:
        print(json.dumps(inv, indent=2))
        return 0
    whose = {"checkout": "the checkout's fmus/", "per-user cache": "the per-user cache, where an installed "
             "package builds them", "given": "given with --fmu-dir"}[inv["kind"]]
    print(f"FMU folder: {inv['folder']} ({whose}); the FMI 3.0 twins, of the same names, in "
          f"{Path(inv['folder']) / 'fmi3'} (`aresi run --fmi 3` flies them)")
    width = max(len(f["name"]) for f in inv["fmus"])
    print(f"  {'':{width}s}  {'FMI 2.0':7s}  {'FMI 3.0':7s}")
    for f in inv["fmus"]:
        print(f"  {f['name']:{width}s}  {f['fmi2']:7s}  {f['fmi3']:7s}  {f['role']:10s}  "
              f"{_headline(f['description'])}")
    for f in inv["system"]:
        said = ["missing", "present"]
        print(f"  {f['name']:{width}s}  {said[f['present']]:7s}  {said[f['fmi3_present']]:7s}  {'system':10s}  "
              f"{'the nominal system as SSP' if f['name'].endswith('.ssp') else 'the nominal system as one FMU'}")
    todo = [f["name"] for f in inv["fmus"] if f["state"] != "current"]
    absent = [f["name"] for f in inv["system"] if not f["present"]] + \
        [f"fmi3/{f['name']}" for f in inv["system"] if not f["fmi3_present"]]
    if todo or absent:
        parts = ([f"{len(todo)} FMU{'s' if len(todo) > 1 else ''} not current ({', '.join(todo)})"] if todo else []) \
            + ([f"{len(absent)} system file{'s' if len(absent) > 1 else ''} missing ({', '.join(absent)})"]
               if absent else [])
        build = "`aresi build" + (f" --out {inv['folder']}" if inv["kind"] == "given" else "") + "`"
        print(" and ".join(parts) + ": " + ("the FMUs are built on first use; " if todo else "")
              + f"{build} builds {'them all' if todo else 'them'}, the system files with the FMUs", file=sys.stderr)
    return 0


def _cmd_describe(args) -> int:
    from ..aresi.system.builds import fmu_file
    from ..aresi.system.names import is_path
    from ..cosim.backends.fmu import describe
    try:
        print(describe(args.fmu if is_path(args.fmu) else fmu_file(args.fmu, "describe", build_missing=False)))
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    return 0



def add_parsers(sub) -> None:
    b = sub.add_parser("build", help="build the FMUs (same as python build_fmus.py)")
    b.add_argument("--out", help="output folder (default: fmus/ of a checkout, else the user's cache)")
    b.add_argument("--quiet", action="store_true", help="print nothing but errors")
    b.set_defaults(func=_cmd_build)
    f = sub.add_parser("fmus", help="list the built FMUs: their folder (checkout or per-user cache), roles and "
                                    "whether each is current")
    f.add_argument("--fmu-dir", help="the folder to look in (default: fmus/ of a checkout, else the user's cache)")
    f.add_argument("--json", action="store_true", help="print the list as JSON")
    f.set_defaults(func=_cmd_fmus)
    d = sub.add_parser("describe", help="show an FMU's interface: variables, causality, units, start values")
    d.add_argument("fmu", help="the .fmu file, or a built FMU's name (aresi fmus)")
    d.set_defaults(func=_cmd_describe)
