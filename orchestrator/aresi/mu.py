"""The mixed-mu bounds of the pitch loop (analysis.robust.mu_analysis) on their default grid.

`aresi validate`, `aresi figures` and the test suite ask for the same two analyses, the PD loop and
the loop as flown, each some 4,000 AB13MD calls. With ARESI_RUN_CACHE set they are computed once and
read back (run_cache); the key holds the code's digest, as a run's does.
"""

from __future__ import annotations

from . import run_cache


def mu_bounds(ki: float = 0.0) -> dict:
    """mu_analysis on its default grid with the printed W_I: the PD loop (ki = 0) or the loop with the
    pitch integral ki (1/s)."""
    from aresi_cosim.analysis import robust as rb
    return run_cache.cached("mu", {"ki": float(ki)}, lambda: rb.mu_analysis(ki=ki))
