"""Operating points of the Ares-I runs for the linear analyses of analysis/ (which run nothing)."""

from __future__ import annotations

import functools

from aresi_cosim.analysis.linearize import OperatingPoint, operating_point_from

from ..runs.runner import run


@functools.lru_cache(maxsize=8)
def operating_point(t: float = 60.0, scenario: str = "rigid") -> OperatingPoint:
    """The vehicle's state at time t of a scenario's run (in-process). Cached: `aresi validate` and
    the loci ask for the same point several times, and each asks for a run; the analyses only read
    it (the component's derivatives do not change its state)."""
    return operating_point_from(run(scenario, stop_time=t, backend="inprocess"), t)
