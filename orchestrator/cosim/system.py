"""A co-simulation system: slaves, their wiring, and a run that records chosen signals.

This is the general Python API: `System.from_ssp("any.ssp")` runs any FMI 2.0
co-simulation FMUs described by an SSP file; the Ares-I application (orchestrator.aresi)
builds a System from its roles.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from dataclasses import dataclass, field, replace

import numpy as np

from .archive import sha256_of
from .errors import InvalidInput, did_you_mean
from .fmi_types import TEXT_KINDS, needs_ints
from .values import check_value, quantity
from .master import Event, Master
from .simulation import Simulation
from .recorder import NonFiniteOutput, Recorder  # noqa: F401 -- NonFiniteOutput is part of this API
from .ssp import EnumerationItem, SspQuantity
from .units import conversion
from .wiring import Wiring


class UnknownSignal(KeyError):
    """A signal the run did not record; the message names the closest one it did."""

    def __str__(self) -> str:  # KeyError's own str() quotes the message as a repr
        return str(self.args[0])


@dataclass(repr=False)
class Results:
    """What a run recorded: `time` (s) and one array per signal, read as res["vehicle.altitude"]; the
    unit of each in `units`, the events applied, the FMU messages, what flew (`components`, `checksums`)
    and how the run ended (`stopped`, `terminated_by`). `to_pandas()` and `to_structured()` give the
    signals as a DataFrame or as fmpy's structured array; `at(signal, t)` interpolates one; `until(t)`
    cuts the run."""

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
    # column -> FMI type, for the columns that are not Real ("Integer", "Enumeration", "Boolean",
    # "String", "Binary"); a String column holds text and a Binary one its bytes in hexadecimal (object
    # arrays), every other column floats
    types: dict = field(default_factory=dict)
    components: dict = field(default_factory=dict)  # instance -> what flew (model name, file, sha256)
    held: dict = field(default_factory=dict)  # "instance.variable" -> value of an input held, not connected
    warnings: list = field(default_factory=list)
    stopped: tuple | None = None  # (t, reason) when stop_when ended the run
    # {"instance", "time_s", "message", "last_successful_time_s"} when a component asked to end the run
    terminated_by: dict | None = None
    variant: dict = field(default_factory=dict)  # how the run differs from its scenario (the application's)

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return self.columns[key]
        except KeyError:
            raise UnknownSignal(f"{key!r}: not a signal of this run{did_you_mean(key, self.columns)}; "
                                f"it recorded {len(self.columns)} (res.columns lists them)") from None

    def __repr__(self) -> str:
        span = f"{self.time[0]:g}-{self.time[-1]:g} s" if len(self.time) else "no points"
        versions = sorted({str(c["fmi_version"]) for c in self.components.values()
                           if isinstance(c, dict) and c.get("fmi_version")})
        fmi = f" (FMI {' and '.join(versions)})" if versions else ""
        return (f"<Results of {self.scenario!r}: {len(self.time)} points over {span} at a {self.step:g} s step, "
                f"{len(self.columns)} signals, backend {self.backend}{fmi}>")

    def to_pandas(self):
        """A pandas DataFrame indexed by time (s), one column per signal; units in df.attrs["units"]."""
        import pandas as pd
        df = pd.DataFrame({k: np.asarray(v) for k, v in self.columns.items()},
                          index=pd.Index(np.asarray(self.time), name="time"))
        df.attrs["units"] = {"time": "s", **{k: self.units.get(k, "") for k in self.columns}}
        return df

    def to_structured(self) -> np.ndarray:
        """A numpy structured array, as fmpy's simulate_fmu returns: a field 'time' and one per signal."""
        out = np.empty(len(self.time), dtype=[("time", float)] + [(k, object if self.types.get(k) in TEXT_KINDS else float)
                                                                   for k in self.columns])
        out["time"] = self.time
        for k, v in self.columns.items():
            out[k] = v
        return out

    def until(self, t: float) -> "Results":
        """The run up to and including the point at time t (itself when it ends there or before)."""
        n = int(np.searchsorted(self.time, t + 1e-9, side="right"))
        if n >= len(self.time):
            return self
        return replace(self, time=self.time[:n], columns={k: v[:n] for k, v in self.columns.items()})

    def at(self, key: str, t: float) -> float:
        """The signal interpolated at t; NaN outside the run (never a clamped end value)."""
        if len(self.time) == 0 or not (self.time[0] - 1e-9 <= t <= self.time[-1] + 1e-9):
            return float("nan")
        if self.types.get(key) in TEXT_KINDS:
            raise InvalidInput(f"{key} is a {self.types[key]} signal: it has no value between its points to "
                               "interpolate")
        return float(np.interp(t, self.time, self.columns[key]))


class System:
    """Slaves (FMUs, or models in this process) and their wiring, run by the master: `System.from_ssp`
    loads any FMI 2.0 co-simulation system an SSP file describes; `set_values` and `bind` set start
    values; `simulate(stop_time, step=..., algorithm=..., events=...)` runs it and returns Results."""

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
    def from_ssp(cls, path, sources: dict | None = None) -> "System":
        """Load an SSP system through fmpy. Inputs left unconnected must be given a value by a
        parameter binding (they are then held at it); otherwise the set-up is refused.
        sources: {component: FMU path} for components whose FMU is not in the archive (an SSP
        source outside the archive is refused unless named here)."""
        from .backends.versions import open_fmu
        from .ssp import read_ssp

        ssp = read_ssp(path, sources)
        slaves: dict = {}
        try:
            for name, comp in ssp.components.items():
                slaves[name] = open_fmu(comp.path, name, label=comp.label)
            step = ssp.step if ssp.step is not None else _agreed(slaves, "stepSize")
            stop = ssp.stop_time if ssp.stop_time is not None else _agreed(slaves, "stopTime")
            system = cls(slaves, Wiring(list(ssp.connections)), name=ssp.name, start_time=ssp.start_time,
                         stop_time=stop, step=step, on_close=ssp.close)
            for name, comp in ssp.components.items():
                system.bind(name, comp.parameters, lambda var, c=comp: f"{c.binding_label}: parameter {var!r}")
        except BaseException:
            for s in slaves.values():
                s.close()
            ssp.close()
            raise
        return system

    def _connected(self, instance: str) -> set:
        return {c.dst_var for c in self.wiring.connections if c.dst == instance}

    def _slave(self, instance: str, where: str):
        if instance not in self.slaves:
            raise InvalidInput(f"{where}: unknown instance {instance!r}{did_you_mean(instance, self.slaves)}; "
                               f"the instances are {', '.join(self.slaves)}")
        return self.slaves[instance]

    def set_values(self, values: dict) -> None:
        """set_start_values in the flat form used everywhere else: {"instance.variable": value}."""
        for instance, vals in nest(values, "set_values").items():
            self.set_start_values(instance, vals)

    def set_start_values(self, instance: str, values: dict, where=None) -> None:
        """Set start values (parameters, or unconnected inputs) before the run, each checked for the
        route 'start' (values.check_value). where(variable) -> the origin the user wrote, for messages."""
        where = where or (lambda var: f"{instance}.{var}")
        connected = self._connected(instance)
        for var, value in values.items():
            slave = self._slave(instance, where(var))
            slave.set([var], [check_value(slave, var, value, "start", where(var), connected=var in connected,
                                          instance=instance)])

    def hold(self, instance: str, variable: str, value, where: str | None = None) -> None:
        """Hold an unconnected input at a value for the whole run; the master checks it for the route
        'held' (values.check_value) before step 0, naming `where`."""
        self.wiring.held_inputs[(instance, variable)] = value
        self.wiring.origins[(instance, variable)] = where or f"held input {instance}.{variable}"

    def bind(self, instance: str, values: dict, where) -> None:
        """An SSP-style parameter binding: values for the component's parameters are start values,
        values for its unconnected inputs hold them for the run."""
        for var, value in values.items():
            slave = self._slave(instance, where(var))
            if isinstance(value, EnumerationItem):
                value = _enumeration_value(slave, var, value, where(var))
            elif isinstance(value, SspQuantity):
                value = _in_declared_unit(slave, var, value, where(var))
            if slave.causality.get(var) == "input":
                self.hold(instance, var, value, where(var))
            else:
                self.set_start_values(instance, {var: value}, where)

    def select(self, patterns, origin: str = "record") -> dict:
        """{instance: [variables]} matching glob patterns over "instance.variable" (fnmatch: * ? [..]),
        in each instance's declaration order; InvalidInput for a pattern that matches nothing."""
        from fnmatch import fnmatchcase
        names = [(i, v) for i, s in self.slaves.items() for v in s.vr]
        chosen: dict = {}
        for pat in patterns:
            hits = [(i, v) for i, v in names if fnmatchcase(f"{i}.{v}", pat)]
            if not hits:
                raise InvalidInput(f"{origin} {pat}: matches no variable{did_you_mean(pat, [f'{i}.{v}' for i, v in names])}"
                                   " (patterns are globs over INSTANCE.VARIABLE, e.g. 'vehicle.*' or '*.q?')")
            for i, v in hits:
                if v not in chosen.setdefault(i, []):
                    chosen[i].append(v)
        return {i: [v for v in self.slaves[i].vr if v in vs] for i, vs in chosen.items()}

    def all_outputs(self) -> dict:
        return {n: list(s.outputs) for n, s in self.slaves.items()}

    def simulate(self, stop_time: Simulation | float | None = None, /, **options) -> Results:
        """Fly the run `Simulation.of(stop_time, **options)` describes: from the start time to its stop
        time at a fixed step, recording {instance: [variables]} (default: every output). If the run
        fails, the exception carries the partial Results as `exc.partial_results`. keep=False holds
        only the last point in memory (give a sink to have the rest): a run of any length then needs
        the memory of one row. The other options are Simulation's."""
        req = Simulation.of(stop_time, **options)
        h = req.step if req.step is not None else self.step
        t_stop = req.stop_time if req.stop_time is not None else self.stop_time
        if h is None:
            raise InvalidInput(f"{self.name}: no step size given and none in the system's DefaultExperiment"
                               + self._disagree("step", "stepSize", "s"))
        if t_stop is None:
            raise InvalidInput(f"{self.name}: no stop time given and none in the system's DefaultExperiment"
                               + self._disagree("stop time", "stopTime", "s"))
        planned = check_steps(self.start_time, t_stop, h) + 1
        record = req.record if req.record is not None else self.all_outputs()
        Recorder.check(self.slaves, record)
        every = output_every(req.output_interval, h)
        # recording every point, the recorder shares the connections' reads; recording fewer, it reads
        # on its own at its points rather than widen every connection read
        master = Master(self.slaves, self.wiring, req.algorithm, rates=self.rates, events=req.events or [],
                        step_timeout=req.step_timeout, reads=record if every == 1 else None)
        recorder = Recorder(self.slaves, record, planned // every + 2 if every > 1 else planned, keep=req.keep,
                            sink=req.sink, progress=req.progress, t_stop=t_stop, every=every, step=h, master=master,
                            stop_when=req.stop_when)
        # an event at or after the stop time would never act: said, and kept in the summary
        late = [f"the event {e.instance}.{e.variable} = {e.value} at t = {e.time:g} s is at or after the "
                             f"stop time {t_stop:g} s and was not applied" + (f" ({e.where})" if e.where else "")
                             for e in master.events if e.time >= t_stop - 1e-9 * h]
        t0 = time.perf_counter()
        try:
            master.run(self.start_time, t_stop, h, recorder)
        except BaseException as exc:
            recorder.stream_the_rest()
            # read by the callers' handlers
            exc.partial_results = self._results(  # type: ignore[attr-defined]
                req.label, recorder, master, time.perf_counter() - t0, h, late)
            raise
        return self._results(req.label, recorder, master, time.perf_counter() - t0, h, late)

    def _results(self, label, recorder: Recorder, master: Master, wall: float, h: float, late: list) -> Results:
        keys = recorder.keys
        res = _results(label or self.name, keys, recorder.times, recorder.rows, wall, h, self._backend(),
                       recorder.types)
        res.units = {f"{i}.{v}": self.slaves[i].units.get(v) or "" for i, v in keys}
        res.events = [{"time_s": t, "target": f"{e.instance}.{e.variable}", "value": e.value}
                      for t, e in master.applied_events]
        res.checksums = {n: getattr(s, "sha256", None) or sha256_of(s.path) for n, s in self.slaves.items()
                         if hasattr(s, "path")}
        res.components = {n: _component_of(s, res.checksums.get(n)) for n, s in self.slaves.items()}
        res.held = {f"{i}.{v}": value for (i, v), value in master.wiring.held_inputs.items()}
        res.fmu_log = fmu_log_of(self.slaves)
        res.warnings = [*master.warnings, *late]
        res.stopped = recorder.stopped  # (t, reason) when stop_when ended the run
        # {"instance", "time_s", "message", "last_successful_time_s"} when a component asked to end it
        res.terminated_by = master.terminated
        return res

    def _disagree(self, what: str, attr: str, unit: str) -> str:
        """What the FMUs' own DefaultExperiments say of a setting the system left out, for the message."""
        found = _experiments(self.slaves, attr)
        if not found:
            return ", nor in its FMUs' (give one)"
        if len(found) == len(self.slaves) and len(set(found.values())) == 1:
            return f"; its FMUs' DefaultExperiments all give {next(iter(found.values())):g} {unit}: give that"
        given = ", ".join(f"{n} {v:g} {unit}" for n, v in found.items())
        missing = [n for n in self.slaves if n not in found]
        return (f"; its FMUs' DefaultExperiments do not agree ({given}" + (f"; none in {', '.join(missing)}" if missing
                else "") + "): give one")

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


MAX_STEPS = 10 ** 9  # far beyond any run here (120 s at 0.01 s is 12,000), far below an overflow


def check_steps(t0: float, t_stop: float, h: float) -> int:
    """The number of steps from t0 to t_stop at h; InvalidInput for a step, stop time or count that
    cannot be run."""
    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise InvalidInput(f"step {h} s: the step must be a positive finite number of seconds")
    if not (isinstance(t_stop, (int, float)) and math.isfinite(t_stop) and t_stop > t0):
        raise InvalidInput(f"stop time {t_stop} s: it must be a finite time after the start ({t0:g} s)")
    n = (t_stop - t0) / h
    if not n <= MAX_STEPS:
        raise InvalidInput(f"stop time {t_stop:g} s at a step of {h:g} s is {n:.3g} steps, more than the "
                           f"{MAX_STEPS:,} a run may take; use a larger step or an earlier stop time")
    return int(round(n))


def output_every(interval: float | None, h: float) -> int:
    """How many steps an output interval spans; InvalidInput unless it is a whole number of steps."""
    if interval is None:
        return 1
    k = interval / h if isinstance(interval, (int, float)) and math.isfinite(interval) and interval > 0 else 0
    if k < 1 - 1e-9 or abs(k - round(k)) > 1e-6 * max(1.0, k):
        raise InvalidInput(f"output interval {interval:g} s: a whole number of {h:g} s steps (at least one)")
    return int(round(k))


def nest(values: dict, origin: str = "overrides") -> dict:
    """{"instance.variable": value} (and {instance: {variable: value}}, as older code writes it) as
    {instance: {variable: value}}; InvalidInput for a key that names no instance."""
    out: dict = {}
    for key, value in (values or {}).items():
        if isinstance(value, dict) and not ("." in str(key) and quantity(value) is not None):
            out.setdefault(key, {}).update(value)  # the nested form (a value with a unit is not one)
            continue
        instance, _, variable = str(key).partition(".")
        if not instance or not variable:
            raise InvalidInput(f"{origin}: {key!r}: expected \"INSTANCE.VARIABLE\" (e.g. \"vehicle.thrust_scale\")")
        out.setdefault(instance, {})[variable] = value
    return out


def _component_of(slave, sha256) -> dict:
    """What flew in an instance: the FMU's model name, file and digest, or the in-process model."""
    md = getattr(slave, "md", None)
    if md is not None:
        return {"fmu": md.modelName, "file": Path(slave.path).name, "sha256": sha256, "fmi_version": md.fmiVersion}
    wrapper = getattr(slave, "slave", None)
    return {"model": type(wrapper).__name__ if wrapper is not None else type(slave).__name__, "in_process": True}


def _experiments(slaves: dict, attr: str) -> dict:
    """{instance: the value of `attr` in its FMU's DefaultExperiment} for the FMUs that give one."""
    out = {}
    for name, s in slaves.items():
        de = getattr(getattr(s, "md", None), "defaultExperiment", None)
        v = getattr(de, attr, None) if de is not None else None
        if v not in (None, ""):
            out[name] = float(v)
    return out


def _agreed(slaves: dict, attr: str) -> float | None:
    """The DefaultExperiment value every FMU of the system gives alike, or None: a system whose SSP
    gives no step runs at the step its FMUs all ask for."""
    found = _experiments(slaves, attr)
    values = set(found.values())
    return values.pop() if len(found) == len(slaves) and len(values) == 1 else None


def _in_declared_unit(slave, var: str, q: SspQuantity, where: str) -> float:
    """An SSP value with its unit, converted to the unit the FMU declares for the variable (a relative
    quantity without offsets), then its mapping's linear transformation; InvalidInput where the two
    units cannot be converted."""
    v = q.value
    if q.convert:
        declared = (getattr(slave, "units", None) or {}).get(var)
        if not declared:
            raise InvalidInput(f"{where}: the value is in {q.unit.name!r}, and {slave.name}.{var} declares no unit "
                               "to convert it to")
        dst = (getattr(slave, "unit_defs", None) or {}).get(declared)
        if dst is None or dst.exponents is None:
            if declared != q.unit.name:
                raise InvalidInput(f"{where}: the value is in {q.unit.name!r}; {slave.name}.{var} is in {declared!r}, "
                                   "which its FMU defines by no base units to convert by")
        elif dst.name == q.unit.name and (dst.exponents, dst.factor, dst.offset) != \
                (q.unit.exponents, q.unit.factor, q.unit.offset):
            raise InvalidInput(f"{where}: unit {q.unit.name!r} is defined one way in the SSP file ({q.unit.describe()}, "
                               f"factor {q.unit.factor:g}, offset {q.unit.offset:g}) and another in the FMU "
                               f"({dst.describe()}, factor {dst.factor:g}, offset {dst.offset:g})")
        else:
            k, b = conversion(q.unit, dst, where, var in (getattr(slave, "relative", None) or ()))
            v = k * v + b
    return q.factor * v + q.offset


def _enumeration_value(slave, var: str, item: str, where: str) -> int:
    """The integer of an ssv:Enumeration item's name in the variable's declared enumeration type
    (an integer written as the value is taken as it is)."""
    if slave.types.get(var) != "Enumeration":
        raise InvalidInput(f"{where}: an ssv:Enumeration value for {slave.name}.{var}, which is "
                           f"{'an' if slave.types.get(var, 'x')[0] in 'AEIOU' else 'a'} {slave.types.get(var)}")
    items = getattr(slave, "enumeration_items", {}).get(var, {})
    if item in items:
        return items[item]
    try:
        return int(item)
    except ValueError:
        raise InvalidInput(f"{where}: {item!r} is not an item of {slave.name}.{var}'s enumeration"
                           f"{did_you_mean(item, items)}; its items: {', '.join(items) or '(none declared)'}") from None


def fmu_log_of(slaves: dict) -> list:
    out = []
    for n, s in slaves.items():
        out += [{"instance": n, **e} for e in getattr(s, "log", [])]
        if getattr(s, "log_dropped", 0):
            out.append({"instance": n, "time_s": None, "status": "warning", "category": "",
                        "message": f"{s.log_dropped} more messages not kept"})
    return out


def _results(name, keys, times, rows, wall, h, backend, types: dict | None = None) -> Results:
    types = {k: t for k, t in (types or {}).items() if t != "Real"}
    names = [f"{i}.{v}" for i, v in keys]
    if any(t in TEXT_KINDS for t in types.values()) or getattr(rows, "dtype", None) == object:
        arr = np.asarray(rows, dtype=object).reshape(len(rows), len(keys))
        # text as it is, and a 64-bit integer column as Python ints once a value passes what a float holds
        cols = {n: arr[:, k].astype(object if types.get(n) in TEXT_KINDS or needs_ints(arr[:, k]) else float)
                for k, n in enumerate(names)}
    else:
        arr = np.asarray(rows, dtype=float).reshape(len(rows), len(keys))
        cols = {n: arr[:, k] for k, n in enumerate(names)}
    return Results(name, np.array(times), cols, wall, h, backend, types=types)


__all__ = ["System", "Results", "Event", "sha256_of"]
