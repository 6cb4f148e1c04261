"""A co-simulation system: slaves, their wiring, and a run that records chosen signals.

This is the general Python API: `System.from_ssp("any.ssp")` runs any FMI 2.0
co-simulation FMUs described by an SSP file; the Ares-I application (orchestrator.aresi)
builds a System from its roles.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .archive import sha256_of
from .errors import InvalidInput
from .master import Event, Master
from .recorder import NonFiniteOutput, Recorder  # noqa: F401 -- NonFiniteOutput is part of this API
from .wiring import Wiring, WiringError


@dataclass
class Results:
    scenario: str
    time: np.ndarray
    columns: dict  # "instance.variable" -> array
    wall_time_s: float
    step: float
    backend: str = "inprocess"
    units: dict = field(default_factory=dict)  # column -> unit name ("" when the FMU declares none)
    events: list = field(default_factory=list)  # [{"time_s", "target", "value"}] as applied
    checksums: dict = field(default_factory=dict)  # instance -> sha256 of its FMU file
    # FMU messages above ok and fmi2Warning returns: [{"instance", "time_s", "status", "category", "message"}]
    fmu_log: list = field(default_factory=list)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def at(self, key: str, t: float) -> float:
        """The signal interpolated at t; NaN outside the run (never a clamped end value)."""
        if len(self.time) == 0 or not (self.time[0] - 1e-9 <= t <= self.time[-1] + 1e-9):
            return float("nan")
        return float(np.interp(t, self.time, self.columns[key]))


class System:
    def __init__(self, slaves: dict, wiring: Wiring, name: str = "system", rates: dict | None = None,
                 start_time: float = 0.0, stop_time: float | None = None, step: float | None = None,
                 on_close=None):
        self.slaves = slaves
        self.wiring = wiring
        self.name = name
        self.rates = rates or {}
        self.start_time, self.stop_time, self.step = start_time, stop_time, step
        self._on_close = on_close

    @classmethod
    def from_ssp(cls, path) -> "System":
        """Load an SSP system through fmpy. Inputs left unconnected must be given a value by a
        parameter binding (they are then held at it); otherwise the set-up is refused."""
        from .backends.fmu import FmuSlave
        from .ssp import read_ssp

        ssp = read_ssp(path)
        slaves: dict = {}
        try:
            for name, comp in ssp.components.items():
                slaves[name] = FmuSlave(comp.path, name)
            connected = {(c.dst, c.dst_var) for c in ssp.connections}
            held = {}
            for name, comp in ssp.components.items():
                s = slaves[name]
                for var, value in comp.parameters.items():
                    if var not in s.vr:
                        raise WiringError(f"{ssp.file}: component {name!r} has no variable {var!r} "
                                          "(from its parameter binding)")
                    if var in s.inputs and (name, var) not in connected:
                        held[(name, var)] = value
            for name, comp in ssp.components.items():
                vals = {k: v for k, v in comp.parameters.items() if (name, k) not in held}
                slaves[name].set_parameters(vals)
            system = cls(slaves, Wiring(list(ssp.connections), held), name=ssp.name, start_time=ssp.start_time,
                         stop_time=ssp.stop_time, step=ssp.step, on_close=ssp.close)
        except BaseException:
            for s in slaves.values():
                s.close()
            ssp.close()
            raise
        return system

    def all_outputs(self) -> dict:
        return {n: list(s.outputs) for n, s in self.slaves.items()}

    def simulate(self, stop_time: float | None = None, step: float | None = None, algorithm: str = "jacobi",
                 record: dict | None = None, events: list | None = None, sink=None, progress=None,
                 label: str | None = None, keep: bool = True, step_timeout: float | None = None) -> Results:
        """Run from the start time to stop_time at a fixed step; record {instance: [variables]}
        (default: every output). If the run fails, the exception carries the partial Results as
        `exc.partial_results`. keep=False holds only the last point in memory (give a sink to
        have the rest): a run of any length then needs the memory of one row."""
        h = step if step is not None else self.step
        t_stop = stop_time if stop_time is not None else self.stop_time
        if h is None:
            raise InvalidInput(f"{self.name}: no step size given and none in the system's DefaultExperiment")
        if t_stop is None:
            raise InvalidInput(f"{self.name}: no stop time given and none in the system's DefaultExperiment")
        record = record if record is not None else self.all_outputs()
        Recorder.check(self.slaves, record)
        master = Master(self.slaves, self.wiring, algorithm, rates=self.rates, events=events or [],
                        step_timeout=step_timeout)
        planned = int(round((t_stop - self.start_time) / h)) + 1 if h > 0 and t_stop > self.start_time else 1
        recorder = Recorder(self.slaves, record, planned, keep=keep, sink=sink, progress=progress, t_stop=t_stop)
        t0 = time.perf_counter()
        try:
            master.run(self.start_time, t_stop, h, recorder)
        except BaseException as exc:
            recorder.stream_the_rest()
            exc.partial_results = self._results(label, recorder, master, time.perf_counter() - t0, h)
            raise
        return self._results(label, recorder, master, time.perf_counter() - t0, h)

    def _results(self, label, recorder: Recorder, master: Master, wall: float, h: float) -> Results:
        keys = recorder.keys
        res = _results(label or self.name, keys, recorder.times, recorder.rows, wall, h, self._backend())
        res.units = {f"{i}.{v}": self.slaves[i].units.get(v) or "" for i, v in keys}
        res.events = [{"time_s": t, "target": f"{e.instance}.{e.variable}", "value": e.value}
                      for t, e in master.applied_events]
        res.checksums = {n: getattr(s, "sha256", None) or sha256_of(s.path) for n, s in self.slaves.items()
                         if hasattr(s, "path")}
        res.fmu_log = fmu_log_of(self.slaves)
        return res

    def _backend(self) -> str:
        fmu = [hasattr(s, "md") for s in self.slaves.values()]
        return "fmu" if all(fmu) else "inprocess" if not any(fmu) else "mixed"

    def close(self) -> None:
        for s in self.slaves.values():
            s.close()
        if self._on_close is not None:
            self._on_close()
            self._on_close = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def fmu_log_of(slaves: dict) -> list:
    out = []
    for n, s in slaves.items():
        out += [{"instance": n, **e} for e in getattr(s, "log", [])]
        if getattr(s, "log_dropped", 0):
            out.append({"instance": n, "time_s": None, "status": "warning", "category": "",
                        "message": f"{s.log_dropped} more messages not kept"})
    return out


def _results(name, keys, times, rows, wall, h, backend) -> Results:
    arr = np.asarray(rows, dtype=float).reshape(len(rows), len(keys))
    cols = {f"{i}.{v}": arr[:, k] for k, (i, v) in enumerate(keys)}
    return Results(name, np.array(times), cols, wall, h, backend)


__all__ = ["System", "Results", "Event", "sha256_of"]
