"""Where the test suite's CPU goes: a pytest plugin that reads the CPU time of every test.

Usage, from the repository root:

    PYTHONPATH=tools python3 -m pytest -q -n auto --dist worksteal -p suite_cpu

Each test's CPU is read around its setup, call and teardown (resource.getrusage): the worker's own
and that of the processes it started and waited for (C hosts, valgrind, Dask workers, a second
Python). Inside the workers it also adds up the CPU spent in flights (Master._steps), in the mu
analyses (analysis.robust.mu_analysis) and their AB13MD calls, and in matplotlib's savefig. At the
end it prints the totals and the tests that cost most, and writes them to suite_cpu.json (or the
file SUITE_CPU_OUT names). Wall time is pytest's; on a machine shared with other work the CPU
figures are the steadier ones.
"""

from __future__ import annotations

import functools
import json
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

import pytest

_DIR_ENV = "SUITE_CPU_DIR"
_PARTS: dict[str, float] = {}
_busy: set[str] = set()


def _cpu() -> tuple[float, float]:
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


def _count(owner, attr: str, label: str) -> None:
    """Add the CPU of owner.attr's calls to _PARTS[label] (an outer call only, not nested ones)."""
    inner = getattr(owner, attr)

    @functools.wraps(inner)
    def counted(*args, **kwargs):
        if label in _busy:
            return inner(*args, **kwargs)
        _busy.add(label)
        start = time.process_time()
        try:
            return inner(*args, **kwargs)
        finally:
            _busy.discard(label)
            _PARTS[label] = _PARTS.get(label, 0.0) + time.process_time() - start
    setattr(owner, attr, counted)


def pytest_configure(config):
    if not hasattr(config, "workerinput"):  # the controller (or a run without xdist)
        config._suite_cpu_dir = tempfile.mkdtemp(prefix="suite-cpu-")
        os.environ[_DIR_ENV] = config._suite_cpu_dir
    import matplotlib.figure
    import slycot

    from aresi_cosim.analysis import robust
    from aresi_cosim.orchestrator.cosim import master
    _count(master.Master, "_steps", "flights")
    _count(robust, "mu_analysis", "mu_analyses")
    _count(slycot, "ab13md", "ab13md")  # imported inside mu_upper, so the counted one is taken
    _count(matplotlib.figure.Figure, "savefig", "savefig")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    own0, kids0 = _cpu()
    wall0 = time.perf_counter()
    _PARTS.clear()
    yield
    own1, kids1 = _cpu()
    row = {"test": item.nodeid, "own_s": own1 - own0, "children_s": kids1 - kids0,
           "wall_s": time.perf_counter() - wall0, **_PARTS}
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    with open(Path(os.environ[_DIR_ENV]) / f"{worker}.jsonl", "a") as f:
        f.write(json.dumps(row) + "\n")


def pytest_unconfigure(config):
    folder = getattr(config, "_suite_cpu_dir", None)
    if not folder:
        return
    files = sorted(Path(folder).glob("*.jsonl"))
    rows = [json.loads(line) for p in files for line in p.read_text().splitlines()]
    workers = max(1, len(files))
    shutil.rmtree(folder, ignore_errors=True)
    if not rows:
        return
    for r in rows:
        r["cpu_s"] = r["own_s"] + r["children_s"]
    rows.sort(key=lambda r: -r["cpu_s"])
    labels = ("flights", "mu_analyses", "ab13md", "savefig")
    totals = {"tests": len(rows), "cpu_s": sum(r["cpu_s"] for r in rows), "own_s": sum(r["own_s"] for r in rows),
              "children_s": sum(r["children_s"] for r in rows),
              **{f"{k}_s": sum(r.get(k, 0.0) for r in rows) for k in labels}, "workers": workers}
    # What the suite costs even if every flight and mu analysis cost nothing: the workers can at best
    # share that CPU evenly, so it bounds the wall time from below.
    totals["outside_flights_and_mu_s"] = totals["cpu_s"] - totals["flights_s"] - totals["mu_analyses_s"]
    out = Path(os.environ.get("SUITE_CPU_OUT", "suite_cpu.json"))
    out.write_text(json.dumps({"totals": totals, "tests": rows}, indent=1) + "\n")
    lines = [f"suite CPU: {totals['cpu_s']:.0f} s over {len(rows)} tests ({totals['own_s']:.0f} s in the test "
             f"processes, {totals['children_s']:.0f} s in processes they started); in the test processes: "
             f"flights {totals['flights_s']:.0f} s, mu analyses {totals['mu_analyses_s']:.0f} s (AB13MD "
             f"{totals['ab13md_s']:.0f} s), savefig {totals['savefig_s']:.0f} s",
             f"outside the flights and the mu analyses: {totals['outside_flights_and_mu_s']:.0f} s of CPU, so at "
             f"least {totals['outside_flights_and_mu_s'] / workers:.0f} s of wall time on {workers} worker"
             f"{'s' if workers != 1 else ''} if every flight and mu analysis cost nothing",
             "the 15 costliest tests (CPU s):"]
    lines += [f"  {r['cpu_s']:6.1f}  {r['test']}" for r in rows[:15]]
    lines.append(f"written to {out}")
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    for line in lines:
        if reporter is not None:
            reporter.write_line(line)
        else:
            print(line)
