"""Ctrl-C and SIGTERM that never split a communication point.

The CLI installs these handlers. While a point is being recorded (stored and streamed), an
interrupt is held and raised as soon as the point is complete, so results.csv and the summary
always end at the same point.
"""

from __future__ import annotations

import signal
import threading


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: what was computed is kept and marked incomplete."""


class _State:
    critical = False
    pending: BaseException | None = None


STATE = _State()


def _handler(signum, frame):
    exc = Terminated("interrupted by SIGTERM") if signum == signal.SIGTERM else KeyboardInterrupt("interrupted")
    if STATE.critical:
        STATE.pending = exc
    else:
        raise exc


def install() -> dict:
    """Install the handlers (main thread only); returns the previous ones for restore()."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}


def restore(old: dict) -> None:
    for s, h in old.items():
        signal.signal(s, h)


def enter() -> None:
    STATE.critical = True


def leave() -> None:
    STATE.critical = False
    if STATE.pending is not None:
        exc, STATE.pending = STATE.pending, None
        raise exc
