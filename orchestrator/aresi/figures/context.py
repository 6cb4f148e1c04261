"""What the figures are drawn from: each run or analysis made once, when a figure first asks for it."""

from __future__ import annotations

from functools import cached_property

from ...cosim.errors import RunFailed
from ..studies import axisym as ax


class Context:
    """Runs are in-process (the numbers of the FMU backend, without building FMUs); progress(message)
    is told before each one."""

    def __init__(self, progress=lambda m: None):
        self.progress = progress
        self._runs: dict = {}

    def run(self, scenario: str, **overrides):
        """A shipped scenario's run, with controller overrides (e.g. mode=1), cached."""
        key = (scenario, tuple(sorted(overrides.items())))
        if key not in self._runs:
            from ..runs.runner import run
            self.progress(f"running {scenario}{' ' + str(overrides) if overrides else ''} (in-process) ...")
            try:
                self._runs[key] = run(scenario, overrides={"controller": overrides} if overrides else None, backend="inprocess")
            except RunFailed as exc:  # a vehicle out of control may come down before the stop time
                self.progress(f"{scenario}: {exc}; drawn up to there")
                self._runs[key] = exc.partial_results
        return self._runs[key]

    @cached_property
    def nominal(self):
        return self.run("nominal")

    @cached_property
    def rigid(self):
        """Chapter 2's figures: section 2.4 shows the rigid vehicle."""
        return self.run("rigid")

    @cached_property
    def operating_point(self):
        from ..studies.linear import operating_point
        self.progress("the rigid ascent to 60 s, for the operating point ...")
        return operating_point(60.0, "rigid")

    @cached_property
    def table44(self) -> dict:
        self.progress("Table 4.4 on the axisymmetric body (3 runs of 300 s) ...")
        return ax.table44_runs()

    @cached_property
    def table53(self) -> dict:
        self.progress("Table 5.3 on the axisymmetric body (2 runs of 1500 s) ...")
        return ax.table53_runs()

    @cached_property
    def m2_run(self):
        """Figures 5.3-5.9: the axisymmetric body started on the steady oscillation M2 (5.13)."""
        self.progress(f"the axisymmetric body started on M2 ({ax.M2_RUN_S:g} s) ...")
        q0, rates = ax.m2_start()
        return ax.run_case(q0, ax.SPIN_5_3, 0, ax.M2_RUN_S, h=ax.M2_STEP_S, label="on M2", rates=rates)

    @cached_property
    def q1_family(self) -> dict:
        """Figure 4.25: p = 0 runs from q1 = 0, 0.2, 0.4, 0.6 (q2 = q3 = 0.01, as Table 4.4)."""
        self.progress("the axisymmetric body from q1 = 0, 0.2, 0.4, 0.6 ...")
        out = {}
        for q1 in (0.0, 0.2, 0.4, 0.6):
            q4 = (1.0 - q1 * q1 - 2e-4) ** 0.5
            out[q1] = ax.run_case((q1, 0.01, 0.01, q4), 0.0, 0, 100.0, label=f"q1 = {q1:g}")
        return out

    @cached_property
    def mu(self) -> dict:
        from ..studies.mu import mu_bounds
        self.progress("mu bounds (under a minute) ...")
        return mu_bounds()
