"""A co-simulation system: slaves, their wiring, and a run that records chosen signals.

This is the general Python API: `System.from_ssp("any.ssp")` runs any FMI 2.0
co-simulation FMUs described by an SSP file; the Ares-I scenarios (aresi.py) build a
System from their roles.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .archive import sha256_of
from .interrupts import enter, leave
from .master import Event, Master
from .wiring import Wiring, WiringError
from .errors import InvalidInput, RunFailed


class NonFiniteOutput(RunFailed):
    """A component returned NaN or infinity; the message names the variable, the time and the log."""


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
        rec = record if record is not None else self.all_outputs()
        for inst, names in rec.items():
            if inst not in self.slaves:
                raise WiringError(f"record: unknown instance {inst!r}")
            for n in names:
                if n not in self.slaves[inst].vr:
                    raise WiringError(f"record: {inst} has no variable {n!r}")
        master = Master(self.slaves, self.wiring, algorithm, rates=self.rates, events=events or [],
                        step_timeout=step_timeout)
        keys = [(inst, v) for inst, vs in rec.items() for v in vs]
        getters = [self.slaves[inst].reader(list(vs)) for inst, vs in rec.items() if vs]
        # Recorded points go into a preallocated float array (8 bytes a value; a list of Python
        # floats takes about 4 times that), grown by doubling if the run is longer than planned.
        n_cols = len(keys)
        cap = int(round((t_stop - self.start_time) / h)) + 1 if keep and h > 0 and t_stop > self.start_time else 1
        store = {"data": np.empty((max(1, min(cap, 50_000_000 // max(1, n_cols))), n_cols)), "times": [], "n": 0}
        if sink is not None:
            sink.header([f"{i}.{v}" for i, v in keys])

        isfinite = math.isfinite

        def observe(t, _m):
            row = []
            for read in getters:
                row.extend(read())
            if not all(map(isfinite, row)):
                k = next(i for i, v in enumerate(row) if not isfinite(v))
                inst, var = keys[k]
                msgs = getattr(self.slaves[inst], "messages", [])
                log = "; ".join(f"[{m[0]}] {m[2]}" if isinstance(m, tuple) else str(getattr(m, "msg", m))
                                for m in list(msgs)[-3:])
                raise NonFiniteOutput(f"{inst}.{var} = {row[k]} at t = {t:g} s (read by fmi2GetReal)"
                                      + (f" -- FMU log: {log}" if log else ""))
            enter()  # an interrupt now waits until this point is both stored and streamed
            try:
                record_point(t, row)
            finally:
                leave()
            if progress is not None:
                progress(t, t_stop)

        def record_point(t, row):
            k = store["n"] if keep else 0
            data = store["data"]
            if k >= data.shape[0]:
                data = store["data"] = np.concatenate([data, np.empty_like(data)])
            data[k] = row
            if keep:
                store["times"].append(t)
                store["n"] = k + 1
            else:
                store["times"] = [t]
                store["n"] = 1
            if sink is not None:
                sink.row(t, row)

        t0 = time.perf_counter()
        backend = "fmu" if all(hasattr(s, "md") for s in self.slaves.values()) else (
            "inprocess" if not any(hasattr(s, "md") for s in self.slaves.values()) else "mixed")

        def results(wall):
            n = store["n"]
            res = _results(label or self.name, keys, store["times"][:n], store["data"][:n], wall, h, backend)
            res.units = {f"{i}.{v}": self.slaves[i].units.get(v) or "" for i, v in keys}
            res.events = [{"time_s": t, "target": f"{e.instance}.{e.variable}", "value": e.value}
                          for t, e in master.applied_events]
            res.checksums = {n: getattr(s, "sha256", None) or sha256_of(s.path) for n, s in self.slaves.items()
                             if hasattr(s, "path")}
            res.fmu_log = fmu_log_of(self.slaves)
            return res

        try:
            master.run(self.start_time, t_stop, h, observe)
        except BaseException as exc:
            # An interrupt can land between storing a point and streaming it: stream what is
            # missing, so results.csv and the summary end at the same point.
            n_sink = getattr(sink, "n", None)
            if keep and n_sink is not None:
                for i in range(n_sink, store["n"]):
                    sink.row(store["times"][i], store["data"][i].tolist())
            exc.partial_results = results(time.perf_counter() - t0)
            raise
        return results(time.perf_counter() - t0)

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
