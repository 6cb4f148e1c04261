"""The in-process backend: a component object driven directly, no FMI binary.

It speaks the same slave protocol as the FMU backend, so the master and the
wiring are the same for both.
"""

from __future__ import annotations


class InProcessSlave:
    def __init__(self, model):
        self.model = model
        itf = model.interface
        self.inputs = [v.name for v in itf.inputs]
        self.outputs = [v.name for v in itf.outputs]
        self.parameters = [v.name for v in itf.parameters]
        self.feedthrough_inputs = {d for v in itf.outputs for d in v.depends_on}
        self.units = {v.name: v.unit for v in itf.variables}

    def set(self, names, values) -> None:
        m = self.model
        for n, v in zip(names, values):
            setattr(m, n, v)

    def get(self, names) -> list:
        m = self.model
        return [getattr(m, n) for n in names]

    def initialize(self, t0: float) -> None:
        self.model.initialize(t0)

    def evaluate(self) -> None:
        self.model.evaluate()

    def step(self, t: float, h: float) -> None:
        self.model.step(t, h)
