"""Ctrl-C and SIGTERM that never split a communication point, nor land inside an FMU's call.

The CLI installs these handlers. While a run steps (`deferred`), the first interrupt is only
noted: the master ends the run at the next communication point, after the point is recorded, and
the run reports "interrupted by SIGTERM at t = ... s". Raised where it lands, an interrupt would
often come inside an FMU's call (pythonfmu runs the model's Python in this process), and the FMU
would report it as its own fatal error, blaming the guidance or the vehicle. A second interrupt
is raised at once (for a step that does not return); if it lands inside an FMU's call the master
still reports it as the interrupt it is (`raised_during`).
"""

from __future__ import annotations

import signal
import threading


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: what was computed is kept and marked incomplete."""


class _State:
    deferred = 0  # > 0: inside a run or a point being recorded; an interrupt waits for check()
    pending: BaseException | None = None
    raised: BaseException | None = None  # the last interrupt raised at once, wherever it landed


STATE = _State()


def _interrupt(signum) -> BaseException:
    return Terminated("interrupted by SIGTERM") if signum == signal.SIGTERM else KeyboardInterrupt("interrupted")


def _handler(signum, frame):
    exc = _interrupt(signum)
    if STATE.deferred and STATE.pending is None:
        STATE.pending = exc
        return
    STATE.raised = exc
    raise exc


def install() -> dict:
    """Install the handlers (main thread only); returns the previous ones for restore()."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    STATE.deferred, STATE.pending, STATE.raised = 0, None, None
    return {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}


def restore(old: dict) -> None:
    for s, h in old.items():
        signal.signal(s, h)


def enter() -> None:
    STATE.deferred += 1


def leave() -> None:
    STATE.deferred = max(0, STATE.deferred - 1)
    if STATE.deferred == 0 and STATE.pending is not None:
        exc, STATE.pending = STATE.pending, None
        raise exc


def end_run() -> None:
    """A run is over: leave the deferred section; an interrupt noted after its last point is dropped
    (the run finished; nothing is left to stop)."""
    STATE.deferred = max(0, STATE.deferred - 1)
    STATE.pending = None


def check(t: float) -> None:
    """At a communication point: raise the interrupt that arrived since the last one, with the time."""
    if STATE.pending is not None:
        exc, STATE.pending = STATE.pending, None
        raise type(exc)(f"{exc} at t = {t:g} s")


def raised_during() -> BaseException | None:
    """The interrupt raised at once since the last call (a second Ctrl-C), or None; clears it."""
    exc, STATE.raised = STATE.raised, None
    return exc
