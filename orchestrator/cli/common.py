"""What every command shares: the one-line errors, the parsers' manners, the parsing of --set and
--param, the checks of times, and what a run passes on to the user (warnings, FMU log, summary)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..aresi.errors import USER_ERRORS
from ..cosim.errors import UserError

__all__ = ["Help", "Parser", "USER_ERRORS", "UserError", "check_times", "message", "output_interval", "parse_params",
           "parse_sets", "print_fmu_log", "report_summary"]


class Parser(argparse.ArgumentParser):
    """argparse prints the whole usage before its error; one line that names the option and points
    to --help is what the rest of the tool gives."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


class Help(argparse.HelpFormatter):
    """Help that shows each option's default, where it has one worth showing."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "%(default)" not in text and "(default" not in text and action.default not in (None, False,
                                                                                          argparse.SUPPRESS):
            text += " (default: %(default)s)"
        return text


def parse_sets(items, what: str = "ROLE") -> dict:
    out: dict = {}
    for item in items or []:
        role, sep, path = item.partition("=")
        if not sep or not role or not path:
            raise UserError(f"--set {item!r}: expected {what}=FMU (a built FMU's name or an .fmu file)")
        if role in out:
            raise UserError(f"--set {item!r}: role {role!r} is set twice")
        out[role] = path
    return out


def parse_value(val: str, where: str):
    """A value as the command line writes it: true or false, a number, or a number with its unit
    (270deg, 150 ft/s) as {"value": 270.0, "unit": "deg"}, which the values gate converts."""
    if val.strip().lower() in ("true", "false"):
        return val.strip().lower() == "true"  # for Boolean variables; a Real refuses it
    try:
        value = float(val)
    except ValueError:
        from ..cosim.values import number_with_unit
        q = number_with_unit(val)
        if q is None:
            raise UserError(f"{where}: {val!r} is not a number (or true or false, or a number with its unit, "
                            "e.g. 270deg)") from None
        return q
    if value.is_integer() and abs(value) < 2 ** 53 and "." not in val and "e" not in val.lower():
        value = int(value)  # 3 stays 3 for an Integer; a Real takes it as 3.0
    return value


def parse_params(items) -> dict:
    out: dict = {}
    for item in items or []:
        key, sep, val = item.partition("=")
        inst, dot, var = key.partition(".")
        if not sep or not dot or not var:
            raise UserError(f"--param {item!r}: expected INSTANCE.VARIABLE=VALUE")
        value = parse_value(val, f"--param {item!r}")
        if var in out.get(inst, {}):
            raise UserError(f"--param {item!r}: {inst}.{var} is set twice (keep one --param for it)")
        out.setdefault(inst, {})[var] = value
    return out


def check_times(args) -> None:
    import math
    if args.step is not None and not (math.isfinite(args.step) and args.step > 0):
        raise UserError(f"--step {args.step:g}: the step must be a positive number of seconds")
    if args.stop_time is not None and not (math.isfinite(args.stop_time) and args.stop_time > 0):
        raise UserError(f"--stop-time {args.stop_time:g}: the stop time must be after the start (0 s)")
    timeout = getattr(args, "step_timeout", None)
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise UserError(f"--step-timeout {timeout:g}: the timeout must be a positive number of seconds")


def output_interval(args):
    import math
    v = getattr(args, "output_interval", None)
    if v is not None and not (math.isfinite(v) and v > 0):
        raise UserError(f"--output-interval {v:g}: a positive number of seconds (a whole number of steps)")
    return v


def message(exc) -> str:
    if isinstance(exc, KeyboardInterrupt):
        return str(exc) or "interrupted"
    return str(exc)


def print_fmu_log(res, limit: int = 10) -> None:
    """Pass the master's warnings (an event that cannot act, a loop broken by a delay) and the FMUs'
    warnings and errors on to the user (all of them are in summary.json)."""
    for w in getattr(res, "warnings", []):
        print(f"aresi: warning: {w}", file=sys.stderr)
    ended = getattr(res, "terminated_by", None)
    if ended:
        print(f"aresi: note: the run ends at t = {ended['time_s']:g} s: {ended['message']}", file=sys.stderr)
    log = getattr(res, "fmu_log", [])
    for e in log[:limit]:
        when = "" if e["time_s"] is None else f" at t = {e['time_s']:g} s"
        print(f"FMU {e['instance']}{when} [{e['status']}] {e['message']}", file=sys.stderr)
    if len(log) > limit:
        print(f"... {len(log) - limit} more FMU messages in summary.json", file=sys.stderr)


def report_summary(args, summary: dict, out: Path, files: list, table: bool = True) -> None:
    """The outcome table (for a system that has no outcomes, its final values; with --json the
    summary) on stdout; what was written on stderr."""
    if args.quiet:
        return
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k not in ("units", "files", "final_values")}, indent=2))
    elif not table:  # a system with no outcomes of ours: its signals' final values
        from .terminal import final_value_table
        print(final_value_table(summary, out))
    else:
        from .terminal import outcome_table
        print(outcome_table(summary, out))
    names = ["results.csv", *[Path(f).name for f in files], "summary.json"]
    print(f"wrote {out}/: {', '.join(names)}", file=sys.stderr)

