"""The recorder of a run: an observer in the manner of libcosim's observers and fmpy's recorder.

At every communication point the master calls it; it reads the chosen variables of each slave,
refuses a non-finite number (naming the instance, the variable and the time), stores the row and
streams it to a sink. Rows go into a preallocated float array (8 bytes a value; a list of Python
floats takes about 4 times that), grown by doubling if the run is longer than planned; with
keep=False only the last row is held, so a run of any length needs the memory of one row.
Integers, Enumerations and Booleans are numbers there (a Boolean 1 or 0); a run that records a
String keeps its rows as Python objects instead, the text as the FMU gave it, never checked for
finiteness.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import RunFailed, did_you_mean
from .fmi_types import TEXT_KINDS, WIDE_INTEGERS
from .interrupts import enter, leave
from .master import picker
from .wiring import WiringError


class NonFiniteOutput(RunFailed):
    """A recorded output that is NaN or infinite; the message names the instance, variable and time."""


MAX_VALUES = 50_000_000  # the largest array preallocated for a run (400 MB)


class Recorder:
    @staticmethod
    def check(slaves: dict, record: dict, origin: str = "record") -> None:
        """Refuse, before anything runs, a recorded name that no slave has; origin: where the names
        came from, for the message (e.g. "run.toml: record")."""
        for inst, names in record.items():
            if inst not in slaves:
                raise WiringError(f"{origin}.{inst}: unknown instance{did_you_mean(inst, slaves)}; the instances "
                                  f"are {', '.join(slaves)}")
            for n in names:
                if n not in slaves[inst].vr:
                    raise WiringError(f"{origin}.{inst}: {inst} has no variable {n!r}"
                                      f"{did_you_mean(n, slaves[inst].vr)}")
        # every column of the results is named INSTANCE.VARIABLE: two signals that would share a name
        # would be one column when read back
        seen: dict = {}
        for inst, names in record.items():
            for n in names:
                col = f"{inst}.{n}"
                if col in seen:
                    other = seen[col]
                    what = "is recorded twice" if other == (inst, n) else \
                        f"(instance {inst!r}, variable {n!r}) and (instance {other[0]!r}, variable {other[1]!r}) " \
                        "would share that column; rename an instance"
                    raise WiringError(f"{origin}: the signal {col} {what}")
                seen[col] = (inst, n)

    def __init__(self, slaves: dict, record: dict, planned_points: int, keep: bool = True, sink=None,
                 progress=None, t_stop: float | None = None, every: int = 1, step: float | None = None,
                 master=None, stop_when=None):
        """every: record one communication point in `every` (the first and the last always); step:
        the communication step, to know the last point (t_stop - step/2 or later). master: the
        Master built with reads=record, whose values of the point it shares (a component the
        connections have just read is not read again). stop_when(t, values): called with each
        recorded point ({"instance.variable": value}); a reason (text) ends the run at that point,
        kept, with `stopped` = (t, reason)."""
        self.check(slaves, record)
        self.stop_when = stop_when
        self.stopped: tuple | None = None
        self.slaves = slaves
        self.keys = [(inst, v) for inst, vs in record.items() for v in vs]
        types = [getattr(slaves[inst], "types", {}).get(v, "Real") for inst, v in self.keys]
        self.types = {f"{i}.{v}": t for (i, v), t in zip(self.keys, types)}
        self._text = [k for k, t in enumerate(types) if t in TEXT_KINDS]
        self._binary = [k for k, t in enumerate(types) if t == "Binary"]  # recorded as hexadecimal text
        # FMI 3.0's 64-bit integers, kept as the ints they are (a float holds them only to 2^53)
        self._exact = [k for k, (inst, v) in enumerate(self.keys)
                       if getattr(slaves[inst], "fmi_types", {}).get(v) in WIDE_INTEGERS]
        self._numbers = [k for k, t in enumerate(types) if t not in TEXT_KINDS]
        self._names = [f"{i}.{v}" for i, v in self.keys]
        self._getters = [self._getter(slaves[inst], inst, list(vs), master) for inst, vs in record.items() if vs]
        self.keep = keep
        self.sink = sink
        self.progress = progress
        self.t_stop = t_stop
        self.every = max(1, int(every))
        self._last_from = (t_stop - 0.5 * step) if (t_stop is not None and step) else float("inf")
        self._seen = 0
        n_cols = len(self.keys)
        rows = planned_points if keep else 1
        self._data = np.empty((max(1, min(rows, MAX_VALUES // max(1, n_cols))), n_cols),
                              dtype=object if self._text or self._exact else float)
        self._times: list = []
        self.n = 0
        if sink is not None:
            sink.header([f"{i}.{v}" for i, v in self.keys], text=self._text, exact=self._exact)

    @staticmethod
    def _getter(slave, inst: str, names: list, master):
        pos = master.positions(inst, names) if master is not None else None
        if pos is None:
            return slave.reader(names)
        read, pick = master.read, picker(pos)
        return lambda: pick(read(inst))

    def __call__(self, t: float, _master) -> None:
        k, self._seen = self._seen, self._seen + 1
        if self.every > 1 and k % self.every and t < self._last_from:
            if self.progress is not None:
                self.progress(t, self.t_stop)
            return
        row = []
        for read in self._getters:
            row.extend(read())
        for k in self._binary:
            row[k] = bytes(row[k]).hex()
        if self._text or self._exact:
            if not all(math.isfinite(row[k]) for k in self._numbers):
                self._refuse(t, row)
        elif not all(map(math.isfinite, row)):
            self._refuse(t, row)
        enter()  # an interrupt now waits until this point is both stored and streamed
        try:
            self._store(t, row)
        finally:
            leave()
        if self.progress is not None:
            self.progress(t, self.t_stop)
        if self.stop_when is not None:
            reason = self.stop_when(t, dict(zip(self._names, row)))
            if reason:
                self.stopped = (t, reason)
                raise StopIteration

    def _refuse(self, t: float, row: list) -> None:
        k = next(i for i in self._numbers if not math.isfinite(row[i]))
        inst, var = self.keys[k]
        msgs = getattr(self.slaves[inst], "messages", [])
        log = "; ".join(f"[{m[0]}] {m[2]}" if isinstance(m, tuple) else str(getattr(m, "msg", m))
                        for m in list(msgs)[-3:])
        raise NonFiniteOutput(f"{inst}.{var} = {row[k]} at t = {t:g} s (read by fmi2GetReal)"
                              + (f" -- FMU log: {log}" if log else ""))

    def _store(self, t: float, row: list) -> None:
        k = self.n if self.keep else 0
        if k >= self._data.shape[0]:
            self._data = np.concatenate([self._data, np.empty_like(self._data)])
        self._data[k] = row
        if self.keep:
            self._times.append(t)
            self.n = k + 1
        else:
            self._times = [t]
            self.n = 1
        if self.sink is not None:
            self.sink.row(t, row)

    def stream_the_rest(self) -> None:
        """After an interrupt that landed between storing a point and streaming it: stream what is
        missing, so that the sink and the stored rows end at the same point."""
        n_sink = getattr(self.sink, "n", None)
        if self.keep and n_sink is not None:
            for i in range(n_sink, self.n):
                self.sink.row(self._times[i], list(self._data[i]))

    @property
    def times(self) -> list:
        return self._times[:self.n]

    @property
    def rows(self) -> np.ndarray:
        return self._data[:self.n]
