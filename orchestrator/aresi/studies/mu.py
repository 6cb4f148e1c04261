"""The mixed-mu bounds of the pitch loop (analysis.robust.mu_analysis) on their default grid.

`aresi validate`, `aresi figures` and the test suite ask for the same two analyses, the PD loop and
the loop as flown, each some 4,000 AB13MD calls. With ARESI_RUN_CACHE set they are computed once and
read back (run_cache); the key holds the code's digest, as a run's does.
"""

from __future__ import annotations

from ..runs import run_cache


def mu_bounds(ki: float = 0.0) -> dict:
    """mu_analysis on its default grid with the printed W_I: the PD loop (ki = 0) or the loop with the
    pitch integral ki (1/s)."""
    from aresi_cosim.analysis import robust as rb
    return run_cache.cached("mu", {"ki": float(ki)}, lambda: rb.mu_analysis(ki=ki))


COARSE_GRIDS = (50, 75, 100, 125, 150, 175, 200)


def mu_coarse_peaks() -> dict:
    """The PD loop's upper-bound peak on plain log grids of COARSE_GRIDS points (cached as mu_bounds)."""
    from aresi_cosim.analysis import robust as rb
    got = run_cache.cached("mu-coarse", {"sizes": list(COARSE_GRIDS)}, lambda: rb.coarse_grid_peaks(COARSE_GRIDS))
    return {int(k): tuple(v) for k, v in got.items()}
