"""The FMU backend for FMI 3.0 co-simulation FMUs, through fmpy's FMU3Slave.

The engine speaks of five kinds of value (Real, Integer, Boolean, String, Enumeration), as FMI 2.0
has them; an FMI 3.0 variable is one of those kinds with its own FMI type: Float64 and Float32 are
Real, Int8 to UInt64 Integer (each with its own range, which the value gate checks), Enumeration an
Int64 of its type's items. So connections across the two versions follow the FMI 2.0 rules by kind
(a Float64 feeds a Real, an Int32 an Integer), and every value is set and read with the call of its
FMI 3.0 type. Binary is a kind of its own: bytes, connected only to a Binary.

Events: an FMU whose model description says hasEventMode is instantiated with eventModeUsed, and
the engine keeps FMI 3.0's modes: after initialization, and after each step that ends with
eventHandlingNeeded, it enters Event Mode, calls fmi3UpdateDiscreteStates until the FMU needs no
further update (at most MAX_EVENT_ITERATIONS times) and returns to Step Mode, with the inputs as they
were set for the step (the other components are not iterated with it). An FMU without event mode is
instantiated without, as is every FMU without early return; one that asks for event handling all the
same is told nothing and the run goes on, with a warning in the run's FMU log that says its event
was not handled. What the engine does not read is refused in one line when the FMU is opened:
clocks and arrays (Dimension).
"""

from __future__ import annotations

from ctypes import (CFUNCTYPE, POINTER, addressof, byref, c_bool, c_double, c_int, c_size_t, c_uint8, c_uint32,
                    c_void_p, cast)

from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32, fmi3LogMessageCallback, fmi3ValueReference

from ..errors import InvalidInput, TerminateRequest
from ..fmi_types import INT_RANGES, KIND
from ..values import Declared
from .fmu import FmuDiscard, FmuError, FmuSlave


def refuse_unsupported(md, label: str) -> None:
    """One line for the first thing of an FMI 3.0 model description the engine does not read."""
    for v in md.modelVariables:
        if v.type == "Clock" or getattr(v, "clocks", None):
            raise InvalidInput(f"{label}: {v.name} is an FMI 3.0 clock (or clocked); clocks are not supported")
        if getattr(v, "dimensions", None):
            raise InvalidInput(f"{label}: {v.name} is an array (Dimension); FMI 3.0 arrays are not supported")
        if v.type not in KIND and v.causality != "independent":
            raise InvalidInput(f"{label}: {v.name} is of the FMI 3.0 type {v.type}, which is not supported")


def _declared(md) -> dict:
    def num(x):
        return None if x in (None, "") else float(x)
    out = {}
    for v in md.modelVariables:
        kind = KIND.get(v.type, "Real")
        lo, hi = num(v.min), num(v.max)
        if v.type in INT_RANGES:  # the type's own range, inside the declared one
            a, b = INT_RANGES[v.type]
            lo, hi = (a if lo is None else max(lo, a)), (b if hi is None else min(hi, b))
        out[v.name] = Declared(kind, v.causality or "local", v.variability or "continuous", v.initial, lo, hi,
                               fmi_type=v.type)
    return out


MAX_EVENT_ITERATIONS = 100  # fmi3UpdateDiscreteStates calls of one event before the run is ended


class Fmu3Slave(FmuSlave):
    """An FMI 3.0 co-simulation FMU; what FMI 2.0 and 3.0 share (the log, the folder, the errors) is
    FmuSlave's."""

    VERSION = "3.0"
    STATE_CALLS = ("getFMUState", "serializeFMUState", "deserializeFMUState", "setFMUState", "freeFMUState")
    FREE_INSTANCE = "fmi3FreeInstance"

    def __init__(self, path, instance_name: str, label: str | None = None):
        md = self._describe(path, instance_name, label)
        self.fmi_types = {v.name: v.type for v in self.vars.values()}
        self.event_mode = bool(md.coSimulation.hasEventMode)
        self.events_handled = 0
        self._unhandled_said = False
        self._keep_alive: list = []  # the prototypes and arrays the prepared calls point into

        def instantiate():
            unzip = self._extract()
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=instance_name)
            # FMI 3.0 messages are text, not printf formats: one callback per instance is safe
            self._log_message = fmi3LogMessageCallback(lambda env, status, category, message:
                                                       self._log(status, category, message, plain=True))
            self.fmu.instantiate(loggingOn=True, eventModeUsed=self.event_mode, earlyReturnAllowed=False,
                                 logMessage=self._log_message)
        self._instantiate(instantiate, "fmi3InstantiateCoSimulation")

    def _refuse(self, md, label: str) -> None:
        refuse_unsupported(md, label)

    def _variables(self, md) -> list:
        return [v for v in md.modelVariables if v.causality != "independent"]

    def _kinds(self, md, variables) -> tuple[dict, dict]:
        return {v.name: KIND[v.type] for v in variables}, _declared(md)

    def set(self, names, values) -> None:
        by_type: dict[str, tuple[list, list]] = {}
        for n, v in zip(names, values):
            t = self.fmi_types[n]
            if t == "String":
                v = v.decode("utf-8") if isinstance(v, bytes) else str(v)
            elif t == "Boolean":
                v = bool(v)
            elif t == "Binary":
                v = bytes(v)
            elif t.startswith("Float"):
                v = float(v)
            else:
                v = int(v)
            vrs, vals = by_type.setdefault(t, ([], []))
            vrs.append(self.vr[n])
            vals.append(v)
        for t, (vrs, vals) in by_type.items():
            call = "Int64" if t == "Enumeration" else t
            try:
                getattr(self.fmu, f"set{call}")(vrs, vals)
            except Exception as exc:
                self._fail(f"fmi3Set{call}", exc)

    def get(self, names) -> list:
        names = list(names)
        out: list = [None] * len(names)
        groups: dict[str, list[int]] = {}
        for k, n in enumerate(names):
            groups.setdefault(self.fmi_types[n], []).append(k)
        for t, idx in groups.items():
            call = "Int64" if t == "Enumeration" else t
            try:
                got = getattr(self.fmu, f"get{call}")([self.vr[names[k]] for k in idx])
            except Exception as exc:
                self._fail(f"fmi3Get{call}", exc)
            for k, x in zip(idx, got):
                name = names[k]
                if t == "Enumeration" and name in self.enumeration_items and \
                        x not in self.enumeration_items[name].values():
                    items = ", ".join(f"{a} {b}" for a, b in self.enumeration_items[name].items())
                    self._bad_value(name, x, f"no item of its Enumeration type {self.enumerations[name]} ({items})")
                out[k] = bool(x) if t == "Boolean" else x
        return out

    def _event_iteration(self, t: float, call: str) -> None:
        """fmi3UpdateDiscreteStates until the FMU needs no more, then fmi3EnterStepMode; a request to end
        the simulation in it ends the run at t (the step that led to it completed)."""
        for _ in range(MAX_EVENT_ITERATIONS):
            try:
                again, terminate, *_ = self.fmu.updateDiscreteStates()
            except Exception as exc:
                self._fail("fmi3UpdateDiscreteStates", exc)
            if terminate:
                log = self.log_excerpt()
                raise TerminateRequest(self.name, t, f"{self.name} ({self.path.name}) asked to end the simulation at "
                                       f"t = {t:g} s (fmi3UpdateDiscreteStates after {call} set terminateSimulation)"
                                       + (f" -- FMU log: {log}" if log else ""), t, completed=True)
            if not again:
                break
        else:
            raise FmuError(f"{self.name} ({self.path.name}): at t = {t:g} s the event after {call} did not settle: "
                           f"fmi3UpdateDiscreteStates still asked for another update after {MAX_EVENT_ITERATIONS} calls")
        try:
            self.fmu.enterStepMode()
        except Exception as exc:
            self._fail("fmi3EnterStepMode", exc)
        self.events_handled += 1

    def _handle_event(self, t: float) -> None:
        """The step ended with eventHandlingNeeded: handled in Event Mode where the FMU has one, said where not."""
        if not self.event_mode:
            if not self._unhandled_said:
                self._unhandled_said = True
                self._keep({"time_s": t, "status": "warning", "category": "",
                            "message": "fmi3DoStep set eventHandlingNeeded, but the FMU declares no event mode "
                                       "(hasEventMode is not true) and was instantiated without it: its events are "
                                       "not handled (said once)"})
            return
        try:
            self.fmu.enterEventMode()
        except Exception as exc:
            self._fail("fmi3EnterEventMode", exc)
        self._event_iteration(t, "fmi3DoStep")

    # The hot loop reads and writes Float64 lists through fmpy's ctypes functions with the arrays built
    # once, as FmuSlave does for FMI 2.0's Reals; fmpy's getFloat64/setFloat64 build them at every call.
    # Where fmpy's own function is at hand, it is called through a prototype of plain pointers and
    # sizes, with the arrays' addresses made once: ctypes checks a pointer argument's type at every
    # call, which cost FMI 3.0's calls, with their extra arguments, more than FMI 2.0's.
    def _values_call(self, name: str, vr, buf, n: int):
        """A function of no arguments that makes the call `name`(instance, vr, n, buf, n), a failure an
        FmuError and a status other than OK reported as FmuSlave reports it."""
        fn, comp, status = self.c_function(name), self.fmu.component, self._status
        table = getattr(self.fmu, "_functions", None)
        if isinstance(table, dict) and table.get(name) is fn:
            proto = CFUNCTYPE(c_int, c_void_p, c_void_p, c_size_t, c_void_p, c_size_t)
            raw = proto(cast(table[name], c_void_p).value or 0)
            self._keep_alive.append((raw, vr, buf))
            fn, vr, buf = raw, addressof(vr), addressof(buf)

        def call():
            try:
                st = fn(comp, vr, n, buf, n)
            except Exception as exc:
                self._fail(name, exc)
            if st:
                status(name, st)
        return call

    def reader(self, names):
        names = list(names)
        types = {self.fmi_types[n] for n in names}
        if names and types == {"Float64", "Int32"}:
            return self._mixed_reader3(names)
        if not names or types != {"Float64"}:
            return lambda: self.get(names)
        n = len(names)
        vr = (fmi3ValueReference * n)(*[self.vr[x] for x in names])
        buf = (fmi3Float64 * n)()
        call = self._values_call("fmi3GetFloat64", vr, buf, n)

        def read():
            call()
            return buf[:]
        return read

    def _mixed_reader3(self, names):
        """Float64s in one fmi3GetFloat64 and Int32s in one fmi3GetInt32, merged back in the order asked."""
        fk = [k for k, n in enumerate(names) if self.fmi_types[n] == "Float64"]
        ik = [k for k, n in enumerate(names) if self.fmi_types[n] == "Int32"]
        read_f = self.reader([names[k] for k in fk])
        ivr = (fmi3ValueReference * len(ik))(*[self.vr[names[k]] for k in ik])
        ibuf = (fmi3Int32 * len(ik))()
        call, n = self._values_call("fmi3GetInt32", ivr, ibuf, len(ik)), len(names)

        def read():
            out = [0.0] * n
            for k, v in zip(fk, read_f()):
                out[k] = v
            call()
            for k, v in zip(ik, ibuf):
                out[k] = v
            return out
        return read

    def writer(self, names):
        names = list(names)
        if not names or any(self.fmi_types[n] != "Float64" for n in names):
            return lambda values: self.set(names, values)
        n = len(names)
        vr = (fmi3ValueReference * n)(*[self.vr[x] for x in names])
        buf = (fmi3Float64 * n)()
        call = self._values_call("fmi3SetFloat64", vr, buf, n)

        def write(values):
            buf[:] = values if isinstance(values, (list, tuple)) else list(values)
            call()
        return write

    def enter_initialization(self, t0: float) -> None:
        self.time = t0
        try:
            self.fmu.enterInitializationMode(startTime=t0)
        except Exception as exc:
            self._fail("fmi3EnterInitializationMode", exc)

    def exit_initialization(self) -> None:
        try:
            self.fmu.exitInitializationMode()
        except Exception as exc:
            self._fail("fmi3ExitInitializationMode", exc)
        if self.event_mode:  # FMI 3.0: an FMU with event mode used leaves initialization in Event Mode
            self._event_iteration(self.time, "fmi3ExitInitializationMode")

    def _prepare_step(self) -> None:
        """fmi3DoStep and its out-arguments, made once. Where fmpy's own ctypes function is at hand, it is
        called through a prototype that takes the out-arguments' addresses as plain pointers: converting
        four pointer objects at every call cost a third of a microsecond more than FMI 2.0's whole call.
        The three flags share four bytes, so one read says whether any is set."""
        fn = self.c_function("fmi3DoStep")
        flags = (c_uint8 * 4)()
        last = fmi3Float64()
        self._outs = (flags, last)
        self._any_flag = c_uint32.from_buffer(flags)
        table = getattr(self.fmu, "_functions", None)
        if isinstance(table, dict) and table.get("fmi3DoStep") is fn:
            proto = CFUNCTYPE(c_int, c_void_p, c_double, c_double, c_bool, c_void_p, c_void_p, c_void_p, c_void_p)
            self._do_step = proto(cast(table["fmi3DoStep"], c_void_p).value or 0)
            base = addressof(flags)
            self._out_refs: tuple = (base, base + 1, base + 2, addressof(last))
        else:  # a call logger's method: its own argument types
            self._do_step = fn
            base = addressof(flags)
            self._out_refs = (*(cast(base + k, POINTER(fmi3Boolean)) for k in range(3)), byref(last))

    def step(self, t: float, h: float) -> None:
        self.time = t
        errors = self.errors_logged
        if self._do_step is None:
            self._prepare_step()
        a_event, a_terminate, a_early, a_last = self._out_refs
        try:
            st = self._do_step(self.fmu.component, t, h, True, a_event, a_terminate, a_early, a_last)
        except Exception as exc:
            self._fail("fmi3DoStep", exc)
        end = t + h
        if not st and not self._any_flag.value:  # the step of every step: nothing to say
            self.time = end
            return
        flags, last = self._outs
        event, terminate, early = flags[0], flags[1], flags[2]
        done = abs(last.value - end) <= 1e-9 * max(1.0, abs(end))
        log = self.log_excerpt()
        if st in (0, 1, 2) and terminate and self.errors_logged == errors:
            at = end if done and st != 2 else t
            if at == end:
                self.time = end
            raise TerminateRequest(self.name, at, f"{self.name} ({self.path.name}) asked to end the simulation at "
                                   f"t = {at:g} s (fmi3DoStep from {t:g} s set terminateSimulation; its last "
                                   f"successful time is {last.value:g} s)" + (f" -- FMU log: {log}" if log else ""),
                                   last.value, completed=at == end)
        if st == 2:
            raise FmuDiscard(f"{self.name} ({self.path.name}): fmi3DoStep from t = {t:g} s by {h:g} s returned "
                             f"fmi3Discard: the FMU could not complete the step; its last successful time is "
                             f"{last.value:g} s" + (f" -- FMU log: {log}" if log else ""))
        if st:
            self._status("fmi3DoStep", st)
        if early and not done:
            raise FmuDiscard(f"{self.name} ({self.path.name}): fmi3DoStep from t = {t:g} s returned early at "
                             f"{last.value:g} s, though it was instantiated without early return")
        self.time = end
        if event:
            self._handle_event(end)
