"""One request for one run of a System: every choice `System.simulate()` takes, in one frozen record.

`System.simulate(stop_time, **options)` builds it; a caller that flies the same run with a few
choices changed keeps one and changes it (`request.changed(step=0.005)`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable

from .algorithms import Algorithm
from .errors import known_options


@dataclass(frozen=True)
class Simulation:
    """A run from the system's start time to `stop_time` (s) at a fixed `step` (s); either left out
    is the system's DefaultExperiment's."""

    stop_time: float | None = None
    step: float | None = None
    algorithm: str | Algorithm = "jacobi"  # a name of cosim.algorithms, or an Algorithm
    # {instance: [variables]} to record; None records every output
    record: dict | None = None
    events: list | None = None  # [Event], applied at their times
    # sink.write(t, row) receives every recorded point as it is flown (with keep=False, the only copy)
    sink: Any = None
    progress: Callable | None = None  # progress(t, t_stop), now and then
    label: str | None = None  # the Results' name (default: the system's)
    keep: bool = True  # False: hold only the last point in memory
    step_timeout: float | None = None  # s of wall time a step may take before the run is ended
    output_interval: float | None = None  # s between recorded points (a whole number of steps)
    # stop_when(t, values) at every recorded point ({"instance.variable": value}); a text it returns
    # ends the run there, the point kept, and the Results' `stopped` = (t, text)
    stop_when: Callable | None = None

    @classmethod
    def of(cls, stop_time: Simulation | float | None = None, /, **options) -> Simulation:
        """The request for a run to `stop_time` with `options` (Simulation's field names), or a given
        request with `options` changed; a misspelt name is refused naming it."""
        if isinstance(stop_time, Simulation):
            return stop_time.changed(**options)
        if stop_time is None:  # simulate(stop_time=20.0, ...) as well as simulate(20.0, ...)
            return cls(**_checked(options))
        return cls(stop_time, **_checked(options, stop_time=False))

    def changed(self, **options) -> Simulation:
        """The same request with some fields replaced."""
        return dataclasses.replace(self, **_checked(options))


def _checked(options: dict, stop_time: bool = True) -> dict:
    return known_options(options, Simulation, "simulate", () if stop_time else ("stop_time",))
