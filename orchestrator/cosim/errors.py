"""The exception types for a user's mistakes and for the failures of the FMUs a user runs: a command
reports them in one line and exits with status 2. Anything else that escapes is a fault of this
program, and is reported as one (with its traceback kept)."""


def did_you_mean(name: str, known) -> str:
    """' (did you mean 'x'?)' for the known name closest to a misspelt one, or ''."""
    import difflib

    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def known_options(options: dict, record, call: str, positional=()) -> dict:
    """`options` when each names a field of the dataclass `record` other than `positional` (those the
    call takes by position); a TypeError naming `call` and the closest field otherwise, as Python's
    own for a misspelt keyword."""
    import dataclasses

    names = [f.name for f in dataclasses.fields(record) if f.name not in positional]
    for k in options:
        if k not in names:
            raise TypeError(f"{call}() got an unexpected option {k!r}{did_you_mean(k, names)}")
    return options


class UserError(Exception):
    """A mistake in what the user gave: the message names the file, option or variable at fault."""


class InvalidInput(UserError, ValueError):
    """A value, option or file content that cannot be used."""


class MissingFile(UserError, FileNotFoundError):
    """A file the user named that is not there."""


class RunFailed(UserError, RuntimeError):
    """A run that an FMU or model ended: it refused a step, hung, or gave a non-finite output."""


class TerminateRequest(Exception):
    """Not an error: a component asks to end the simulation (FMI 2.0: fmi2DoStep returns fmi2Discard
    and fmi2GetBooleanStatus(fmi2Terminated) is true). The master ends the run at the last
    communication point every component completed, that point kept, and says who asked."""

    def __init__(self, instance: str, time_s: float, message: str, last_successful_time_s: float | None = None,
                 completed: bool = False):
        super().__init__(message)
        self.instance, self.time_s, self.message = instance, time_s, message
        self.last_successful_time_s = last_successful_time_s
        # the step completed (its last successful time is the step's end, time_s): the point at time_s
        # is the run's last, once every other component has made the same step
        self.completed = completed
