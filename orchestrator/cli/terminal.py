"""What the command line prints: the outcome table of a run, and progress, on a terminal or in a log.

Tables and the terminal's progress bar are rich's. On a terminal the bar redraws in place; in a log
(stderr not a terminal: CI, a batch job, `2> run.log`) a line is printed every `LOG_EVERY_S` seconds
with the simulated time, the share done and an estimate of the time left, since a bar redrawn with
carriage returns is unreadable there.
"""

from __future__ import annotations

import sys
import time

from ..aresi.runs.results import OUTCOMES  # the outcome table's rows, declared with the summary
from ..cosim.values import shown

FINAL_ROWS = 40  # the final values an SSP run prints; summary.json holds them all

LOG_EVERY_S = 5.0



def printable(text) -> str:
    """A name as one line a terminal shows as it is: quoted, its control characters escaped, when it
    holds any (a file named with a newline in it stays on one line)."""
    text = str(text)
    return text if text.isprintable() else repr(text)


def outcome_table(summary: dict, out) -> str:
    """The run's outcomes as a short table (text, no colour)."""
    from rich.console import Console
    from rich.table import Table

    status = "complete" if summary.get("complete") else "incomplete"
    variant = summary.get("variant") or {}
    swaps = ", ".join(f"{r}={v['file']}" for r, v in (variant.get("swaps") or {}).items())
    params = ", ".join(f"{i}.{k}={shown(v, str)}" for i, vs in (variant.get("overrides") or {}).items()
                       for k, v in vs.items())
    title = f"{printable(summary.get('scenario') or summary.get('system'))} ({summary.get('backend', '')}), " \
            f"{status}: {summary.get('stop_time_s') or 0:g} s simulated at {summary.get('step_size_s') or 0:g} s " \
            f"steps in {summary.get('wall_time_s') or 0:.1f} s"
    table = Table(show_edge=False, box=None, pad_edge=False)
    table.add_column("outcome")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, label, unit, fmt in OUTCOMES:
        if key not in summary:
            continue
        v = summary[key]
        if key == "t_loss_of_control_s" and v is None:
            table.add_row("loss of control", "none", "")
            continue
        table.add_row(label, "-" if v is None else fmt.format(v), unit)
    lines = [f"outcomes {summary['outcomes']}"] if isinstance(summary.get("outcomes"), str) else []
    for key in ("stopped", "outcomes_note"):
        if isinstance(summary.get(key), str):
            lines.append(summary[key])
    lines += what_flew(summary)
    if swaps:
        lines.append(f"swapped: {swaps}")
    if params:
        lines.append(f"parameters: {params}")
    import io
    buf = io.StringIO()
    Console(file=buf, width=100, color_system=None, force_terminal=False).print(table)
    rows = [buf.getvalue().rstrip()] if table.row_count else []
    return "\n".join([title, *rows, *lines, f"results in {out} (summary.json has every field; "
                      "--json prints it)"])


def _number(v, fmi_kind) -> str:
    """A value as a table shows it: an integer whole (an Integer's or Enumeration's recorded float too,
    up to 2^53, where floats stop holding every integer); a Boolean as true or false; a float to 6
    digits; text as it is."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int) or (isinstance(v, float) and fmi_kind in ("Integer", "Enumeration") and v.is_integer()
                              and abs(v) <= 2 ** 53):  # beyond, a recorded float holds the integer only roughly
        return str(int(v))
    if isinstance(v, float):
        if fmi_kind == "Boolean" and v in (0.0, 1.0):
            return "true" if v else "false"
        return f"{v:.6g}"
    return str(v)


def final_value_table(summary: dict, out) -> str:
    """An SSP system's run: what ran, and each recorded signal's final value with its unit (the first
    FINAL_ROWS; summary.json holds every one)."""
    from rich.console import Console
    from rich.table import Table

    status = "complete" if summary.get("complete") else f"incomplete: {summary.get('error')}"
    title = f"{printable(summary.get('system'))} ({summary.get('backend', '')}), {status}: " \
            f"{summary.get('stop_time_s') or 0:g} s simulated at {summary.get('step_size_s') or 0:g} s steps in " \
            f"{summary.get('wall_time_s') or 0:.1f} s"
    finals = summary.get("final_values") or {}
    units = summary.get("units") or {}
    table = Table(show_edge=False, box=None, pad_edge=False)
    for name, justify in (("signal", "left"), ("final value", "right"), ("unit", "left")):
        table.add_column(name, justify=justify)
    types = summary.get("types") or {}
    for name, v in list(finals.items())[:FINAL_ROWS]:
        table.add_row(name, "-" if v is None else _number(v, types.get(name)), units.get(name) or "")
    lines = what_flew(summary)
    if len(finals) > FINAL_ROWS:
        lines.append(f"... and {len(finals) - FINAL_ROWS} more signals in summary.json")
    term = summary.get("terminated_by")
    if isinstance(term, dict):
        lines.append(f"ended by {term.get('instance')} at {term.get('time_s')} s: {term.get('message')}")
    import io
    buf = io.StringIO()
    Console(file=buf, width=100, color_system=None, force_terminal=False).print(table)
    rows = [buf.getvalue().rstrip()] if table.row_count else []
    return "\n".join([title, *rows, *lines, f"results in {out} (summary.json has every field; --json prints it)"])


def what_flew(summary: dict) -> list[str]:
    """Lines naming what the run flew: each instance's FMU (file and the start of its digest) or
    in-process model, the held inputs, the events applied with their times."""
    lines = []
    comps = summary.get("components") or {}
    if isinstance(comps, dict) and comps:
        parts = []
        for role, c in comps.items():
            if not isinstance(c, dict):
                continue
            if c.get("file"):
                v = f", FMI {c['fmi_version']}" if c.get("fmi_version") == "3.0" else ""
                parts.append(f"{role} {c['file']} ({str(c.get('sha256') or '')[:12]}{v})")
            else:
                parts.append(f"{role} {c.get('model', '?')} (in process)")
        lines.append("flew: " + ", ".join(parts))
    held = summary.get("held_inputs") or {}
    if isinstance(held, dict) and held:
        lines.append("held: " + ", ".join(f"{k} = {_number(v, None)}" for k, v in held.items()))
    events = summary.get("events") or []
    if isinstance(events, list) and events:
        lines.append("events: " + "; ".join(f"t = {e.get('time_s', 0):g} s {e.get('target')} = {e.get('value')}"
                                            for e in events if isinstance(e, dict)))
    return lines


def progress(quiet: bool, label: str = "simulating"):
    """A progress(t, t_stop) callback for a run, and a close() to call at its end; (None, noop) if quiet."""
    if quiet:
        return None, lambda: None
    if sys.stderr.isatty():
        return _bar(label)
    return _log_lines(label)


def _bar(label):
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
    bar = Progress(TextColumn(label), BarColumn(), TextColumn("t = {task.completed:6.1f} / {task.total:g} s"),
                   TimeElapsedColumn(), TimeRemainingColumn(), transient=True)
    state = {"task": None}

    def show(t: float, t_stop: float) -> None:
        if state["task"] is None:
            bar.start()
            state["task"] = bar.add_task(label, total=t_stop)
        bar.update(state["task"], completed=t)

    return show, bar.stop


def _log_lines(label):
    start = time.perf_counter()
    last = [start]

    def show(t: float, t_stop: float) -> None:
        now = time.perf_counter()
        if now - last[0] < LOG_EVERY_S:
            return
        last[0] = now
        frac = t / t_stop if t_stop > 0 else 1.0
        eta = (now - start) * (1 - frac) / frac if frac > 0 else float("nan")
        print(f"{label}: t = {t:.1f} of {t_stop:g} s ({100 * frac:.0f} %), {now - start:.0f} s so far, about "
              f"{eta:.0f} s left", file=sys.stderr, flush=True)

    return show, lambda: None


def campaign_progress(quiet: bool, total_label: str = "runs"):
    """A progress(done, failed, total, rate) callback for a Monte Carlo campaign, and its close()."""
    if quiet:
        return None, lambda: None
    last = [0.0]
    tty = sys.stderr.isatty()

    def show(done: int, failed: int, total: int, rate: float) -> None:
        now = time.perf_counter()
        if not tty and now - last[0] < LOG_EVERY_S and done < total:
            return
        last[0] = now
        left = (total - done) / rate if rate > 0 else float("nan")
        text = f"{done}/{total} {total_label} done, {failed} failed, {rate * 60:.1f} runs/min, about {left:.0f} s left"
        print(("\r" + text + "   ") if tty else text, end="" if tty else "\n", file=sys.stderr, flush=True)

    def close():
        if tty:
            print(file=sys.stderr)

    return show, close
