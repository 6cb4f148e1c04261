"""The FMU backend for FMI 3.0 co-simulation FMUs, through fmpy's FMU3Slave.

The engine speaks of five kinds of value (Real, Integer, Boolean, String, Enumeration), as FMI 2.0
has them; an FMI 3.0 variable is one of those kinds with its own FMI type: Float64 and Float32 are
Real, Int8 to UInt64 Integer (each with its own range, which the value gate checks), Enumeration an
Int64 of its type's items. So connections across the two versions follow the FMI 2.0 rules by kind
(a Float64 feeds a Real, an Int32 an Integer), and every value is set and read with the call of its
FMI 3.0 type. The FMU is instantiated without event mode and without early return: a co-simulation
FMU may then neither ask for event handling nor return early, and one that does ends the run with a
message. What the engine does not read is refused in one line when the FMU is opened: clocks,
arrays (Dimension) and Binary variables.
"""

from __future__ import annotations

from ctypes import byref
from pathlib import Path

from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32, fmi3LogMessageCallback, fmi3ValueReference

from ..errors import InvalidInput, TerminateRequest
from ..units import unit_defs_from_model_description
from ..values import Declared
from .fmu import FmuDiscard, FmuError, FmuSlave, _STATUS, _relative_quantities, read_checked_description

KIND = {"Float64": "Real", "Float32": "Real", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
        "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer",
        "Boolean": "Boolean", "String": "String", "Enumeration": "Enumeration"}
INT_RANGES = {"Int8": (-2 ** 7, 2 ** 7 - 1), "UInt8": (0, 2 ** 8 - 1), "Int16": (-2 ** 15, 2 ** 15 - 1),
              "UInt16": (0, 2 ** 16 - 1), "Int32": (-2 ** 31, 2 ** 31 - 1), "UInt32": (0, 2 ** 32 - 1),
              "Int64": (-2 ** 63, 2 ** 63 - 1), "UInt64": (0, 2 ** 64 - 1), "Enumeration": (-2 ** 63, 2 ** 63 - 1)}
FLOAT32_MAX = 3.4028234663852886e38


def refuse_unsupported(md, label: str) -> None:
    """One line for the first thing of an FMI 3.0 model description the engine does not read."""
    for v in md.modelVariables:
        if v.type == "Clock" or getattr(v, "clocks", None):
            raise InvalidInput(f"{label}: {v.name} is an FMI 3.0 clock (or clocked); clocks are not supported")
        if getattr(v, "dimensions", None):
            raise InvalidInput(f"{label}: {v.name} is an array (Dimension); FMI 3.0 arrays are not supported")
        if v.type == "Binary":
            raise InvalidInput(f"{label}: {v.name} is a Binary variable; FMI 3.0 Binary is not supported")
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


class Fmu3Slave(FmuSlave):
    """An FMI 3.0 co-simulation FMU; what FMI 2.0 and 3.0 share (the log, the folder, the errors) is
    FmuSlave's."""

    def __init__(self, path, instance_name: str, label: str | None = None):
        self.path = Path(path)
        md = read_checked_description(self.path, label, versions=("3.0",))
        refuse_unsupported(md, label or str(self.path))
        self.md = md
        self.name = instance_name
        variables = [v for v in md.modelVariables if v.causality != "independent"]
        self.vars = {v.name: v for v in variables}
        self.vr = {v.name: v.valueReference for v in variables}
        self.fmi_types = {v.name: v.type for v in variables}
        self.types = {v.name: KIND[v.type] for v in variables}
        self.enumerations = {v.name: v.declaredType.name for v in variables
                             if v.type == "Enumeration" and v.declaredType is not None}
        self.enumeration_items = {v.name: {it.name: int(it.value) for it in v.declaredType.items}
                                  for v in variables if v.type == "Enumeration" and v.declaredType is not None}
        self.declared = {k: d for k, d in _declared(md).items() if k in self.vr}
        self.inputs = [v.name for v in variables if v.causality == "input"]
        self.outputs = [v.name for v in variables if v.causality == "output"]
        self.parameters = [v.name for v in variables if v.causality == "parameter"]
        self.units = {v.name: v.unit or (getattr(v.declaredType, "unit", None) if v.declaredType else None)
                      for v in variables}
        self.unit_defs = unit_defs_from_model_description(md)
        self.relative = _relative_quantities(self.path)
        self.variability = {v.name: v.variability for v in variables}
        self.causality = {v.name: v.causality for v in variables}
        self.feedthrough_inputs, self.assumed_feedthrough = set(), set()
        all_inputs = set(self.inputs)
        for u in md.outputs:
            if u.dependencies is None:
                self.assumed_feedthrough |= all_inputs
            else:
                self.feedthrough_inputs |= {d.name for d in u.dependencies if d.causality == "input"}
        self.assumed_feedthrough -= self.feedthrough_inputs
        self.feedthrough_inputs |= self.assumed_feedthrough
        self.messages, self.log, self.log_dropped = [], [], 0
        self.errored, self.errors_logged = False, 0
        self._do_step = None
        self._cache: dict = {}
        self.time = 0.0
        self._dir = None
        from ..archive import sha256_of
        self.sha256 = sha256_of(self.path)
        try:
            unzip = self._extract()
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=instance_name)
            # FMI 3.0 messages are text, not printf formats: one callback per instance is safe
            self._log_message = fmi3LogMessageCallback(lambda env, status, category, message:
                                                       self._log(status, category, message, text=True))
            self.fmu.instantiate(loggingOn=True, eventModeUsed=False, earlyReturnAllowed=False,
                                 logMessage=self._log_message)
        except Exception as exc:
            self._release()
            if isinstance(exc, InvalidInput):
                raise
            log = self.log_excerpt()
            raise FmuError(f"{instance_name} ({self.path.name}): fmi3InstantiateCoSimulation failed: {exc}"
                           + (f" -- FMU log: {log}" if log else "")) from None
        self.instantiated = True
        self.fatal = False

    def _log(self, status, category, message, text: bool = False):
        if text:  # FMI 3.0: the message is the text itself; a '%' in it is a '%'
            msg = (message or b"").decode(errors="replace")
            entry = (_STATUS.get(status, str(status)), (category or b"").decode(errors="replace"), " ".join(msg.split()))
            self.messages.append(entry)
            if status >= 3:
                self.errors_logged += 1
            if len(self.messages) > 400:
                del self.messages[:200]
            if status != 0:
                self._keep({"time_s": self.time, "status": entry[0], "category": entry[1], "message": entry[2]})
            return
        super()._log(status, category, message)

    def set(self, names, values) -> None:
        by_type: dict[str, tuple[list, list]] = {}
        for n, v in zip(names, values):
            t = self.fmi_types[n]
            if t == "String":
                v = v.decode("utf-8") if isinstance(v, bytes) else str(v)
            elif t == "Boolean":
                v = bool(v)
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

    # The hot loop reads and writes Float64 lists through fmpy's ctypes functions with the arrays built
    # once, as FmuSlave does for FMI 2.0's Reals; fmpy's getFloat64/setFloat64 build them at every call.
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
        fn, comp, status = self.c_function("fmi3GetFloat64"), self.fmu.component, self._status

        def read():
            try:
                st = fn(comp, vr, n, buf, n)
            except Exception as exc:
                self._fail("fmi3GetFloat64", exc)
            if st:
                status("fmi3GetFloat64", st)
            return buf[:]
        return read

    def _mixed_reader3(self, names):
        """Float64s in one fmi3GetFloat64 and Int32s in one fmi3GetInt32, merged back in the order asked."""
        fk = [k for k, n in enumerate(names) if self.fmi_types[n] == "Float64"]
        ik = [k for k, n in enumerate(names) if self.fmi_types[n] == "Int32"]
        read_f = self.reader([names[k] for k in fk])
        ivr = (fmi3ValueReference * len(ik))(*[self.vr[names[k]] for k in ik])
        ibuf = (fmi3Int32 * len(ik))()
        fn, comp, n, status = self.c_function("fmi3GetInt32"), self.fmu.component, len(names), self._status

        def read():
            out = [0.0] * n
            for k, v in zip(fk, read_f()):
                out[k] = v
            try:
                st = fn(comp, ivr, len(ik), ibuf, len(ik))
            except Exception as exc:
                self._fail("fmi3GetInt32", exc)
            if st:
                status("fmi3GetInt32", st)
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
        fn, comp, status = self.c_function("fmi3SetFloat64"), self.fmu.component, self._status

        def write(values):
            buf[:] = values if isinstance(values, (list, tuple)) else list(values)
            try:
                st = fn(comp, vr, n, buf, n)
            except Exception as exc:
                self._fail("fmi3SetFloat64", exc)
            if st:
                status("fmi3SetFloat64", st)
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

    def step(self, t: float, h: float) -> None:
        self.time = t
        errors = self.errors_logged
        fn = self._do_step
        if fn is None:  # the function and its out-arguments, made once
            fn = self._do_step = self.c_function("fmi3DoStep")
            self._outs = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
            self._out_refs = tuple(byref(x) for x in self._outs)
        event, terminate, early, last = self._outs
        try:
            st = fn(self.fmu.component, t, h, True, *self._out_refs)
        except Exception as exc:
            self._fail("fmi3DoStep", exc)
        end = t + h
        if not st and not terminate.value and not early.value:  # the step of every step: nothing to say
            self.time = end
            return
        done = abs(last.value - end) <= 1e-9 * max(1.0, abs(end))
        log = self.log_excerpt()
        if st in (0, 1, 2) and terminate.value and self.errors_logged == errors:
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
        if early.value and not done:
            raise FmuDiscard(f"{self.name} ({self.path.name}): fmi3DoStep from t = {t:g} s returned early at "
                             f"{last.value:g} s, though it was instantiated without early return")
        self.time = end

    def get_state(self) -> bytes:
        s = self.fmu.getFMUState()
        try:
            return bytes(self.fmu.serializeFMUState(s))
        finally:
            self.fmu.freeFMUState(s)

    def set_state(self, data: bytes) -> None:
        s = self.fmu.deserializeFMUState(data)
        try:
            self.fmu.setFMUState(s)
        finally:
            self.fmu.freeFMUState(s)

    def close(self) -> None:
        if getattr(self, "fatal", False):
            self.instantiated = False
        if getattr(self, "instantiated", False):
            try:
                if not self.errored:
                    self.fmu.terminate()
            except Exception:
                pass
            try:
                self.fmu.fmi3FreeInstance(self.fmu.component)
            except Exception:
                pass
            self.instantiated = False
        self._release()
