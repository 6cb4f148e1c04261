"""The FMU backend: an FMI 2.0 co-simulation FMU run through fmpy's FMU2Slave.

Set-up reads and validates the model description, refuses what is not FMI 2.0
co-simulation, extracts the archive into a private temporary folder (removed on
close), and instantiates with a logger that keeps the FMU's messages, so that an
error reports them with the FMU, the call and the time.
"""

from __future__ import annotations

from ..archive import ArchiveError, safe_extract
from ..units import unit_defs_from_model_description
from .base import SlaveBase

import shutil
import tempfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2Integer, fmi2Real, fmi2ValueReference, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE
from fmpy.fmi1 import calloc, free

_STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}


class FmuError(RuntimeError):
    """An FMU call failed; the message names the FMU, the call, the time and its log."""


class FmuSlave(SlaveBase):
    def __init__(self, path, instance_name: str):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: FMU file not found")
        try:
            md = read_model_description(str(self.path), validate=True)
        except Exception as exc:
            raise ValueError(f"{self.path}: invalid FMU ({' '.join(str(exc).split())})") from None
        if md.fmiVersion != "2.0":
            raise ValueError(f"{self.path}: FMI {md.fmiVersion} FMU; only FMI 2.0 co-simulation is supported")
        if md.coSimulation is None:
            raise ValueError(f"{self.path}: model-exchange-only FMU; a co-simulation FMU is needed")
        self.md = md
        self.name = instance_name
        self.vars = {v.name: v for v in md.modelVariables}
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        self.parameters = [v.name for v in md.modelVariables if v.causality == "parameter"]
        self.units = {v.name: v.unit or (v.declaredType.unit if v.declaredType else None) for v in md.modelVariables}
        self.unit_defs = unit_defs_from_model_description(md)
        self.variability = {v.name: v.variability for v in md.modelVariables}
        self.causality = {v.name: v.causality for v in md.modelVariables}
        self.feedthrough_inputs = set()
        self.assumed_feedthrough = set()  # from outputs that declare no dependencies (FMI: all inputs)
        all_inputs = {v.name for v in md.modelVariables if v.causality == "input"}
        for u in md.outputs:
            if u.dependencies is None:
                self.assumed_feedthrough |= all_inputs
            else:
                self.feedthrough_inputs |= {d.name for d in u.dependencies if d.causality == "input"}
        self.assumed_feedthrough -= self.feedthrough_inputs
        self.feedthrough_inputs |= self.assumed_feedthrough
        self.messages: list[tuple[str, str, str]] = []
        self._tmp = tempfile.mkdtemp(prefix="aresi-fmu-")
        self._cache: dict = {}
        self.time = 0.0
        try:
            unzip = str(safe_extract(self.path, Path(self._tmp)))  # entries checked before anything is written
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                                 modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
            self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        except ArchiveError:
            shutil.rmtree(self._tmp, ignore_errors=True)
            raise
        except Exception as exc:
            shutil.rmtree(self._tmp, ignore_errors=True)
            log = "; ".join(f"[{st}] {m}" for st, _, m in self.messages[-5:])
            raise FmuError(f"{instance_name} ({self.path.name}): fmi2Instantiate failed: {exc}"
                           + (f" -- FMU log: {log}" if log else "")) from None
        self.instantiated = True
        self.fatal = False

    def _log(self, env, instance, status, category, message):
        self.messages.append((_STATUS.get(status, str(status)), (category or b"").decode(errors="replace"),
                              (message or b"").decode(errors="replace")))

    def _fail(self, call: str, exc: Exception):
        if getattr(exc, "status", None) == 4:
            self.fatal = True
        log = "; ".join(f"[{s}] {m}" for s, _, m in self.messages[-5:])
        raise FmuError(f"{self.name} ({self.path.name}): {call} at t = {self.time:g} s failed: {exc}"
                       + (f" -- FMU log: {log}" if log else "")) from None

    def set(self, names, values) -> None:
        vrs, types = self._refs(names)
        try:
            if all(t == "Real" for t in types):
                self.fmu.setReal(vrs, [float(v) for v in values])
            else:
                for vr, t, v in zip(vrs, types, values):
                    if t == "Real":
                        self.fmu.setReal([vr], [float(v)])
                    elif t == "Integer":
                        self.fmu.setInteger([vr], [int(v)])
                    elif t == "Boolean":
                        self.fmu.setBoolean([vr], [bool(v)])
                    else:
                        self.fmu.setString([vr], [str(v)])
        except Exception as exc:
            self._fail("fmi2Set", exc)

    def get(self, names) -> list:
        vrs, types = self._refs(names)
        try:
            if all(t == "Real" for t in types):
                return self.fmu.getReal(vrs)
            out = []
            for vr, t in zip(vrs, types):
                if t == "Real":
                    out.append(self.fmu.getReal([vr])[0])
                elif t == "Integer":
                    out.append(self.fmu.getInteger([vr])[0])
                elif t == "Boolean":
                    out.append(self.fmu.getBoolean([vr])[0])
                else:
                    out.append(self.fmu.getString([vr])[0])
            return out
        except Exception as exc:
            self._fail("fmi2Get", exc)

    # The hot loop calls fmpy's checked fmi2GetReal/fmi2SetReal wrappers with value-reference and
    # value arrays built once, and hands a source's value array straight to its destination: fmpy's
    # getReal/setReal build both arrays and a list on every call, which `aresi bench` measured at
    # about a third of the time spent in get/set.
    def reader(self, names):
        names = list(names)
        vrs, types = self._refs(names)
        if not all(t == "Real" for t in types):
            return self._mixed_reader(names, types)
        n = len(vrs)
        vr = (fmi2ValueReference * n)(*vrs)
        buf = (fmi2Real * n)()
        fn, comp = self.fmu.fmi2GetReal, self.fmu.component

        def read():
            try:
                fn(comp, vr, n, buf)
            except Exception as exc:
                self._fail("fmi2GetReal", exc)
            return buf
        return read

    def _mixed_reader(self, names, types):
        """Reals in one fmi2GetReal and integers in one fmi2GetInteger (not one call per variable),
        merged back in the order asked."""
        if any(t not in ("Real", "Integer") for t in types):
            return super().reader(names)
        ri = [k for k, t in enumerate(types) if t == "Real"]
        ii = [k for k, t in enumerate(types) if t == "Integer"]
        read_r = self.reader([names[k] for k in ri]) if ri else (lambda: ())
        ivr = (fmi2ValueReference * len(ii))(*[self.vr[names[k]] for k in ii])
        ibuf = (fmi2Integer * len(ii))()
        fn, comp, n = self.fmu.fmi2GetInteger, self.fmu.component, len(names)

        def read():
            out = [0.0] * n
            for k, v in zip(ri, read_r()):
                out[k] = v
            try:
                fn(comp, ivr, len(ii), ibuf)
            except Exception as exc:
                self._fail("fmi2GetInteger", exc)
            for k, v in zip(ii, ibuf):
                out[k] = v
            return out
        return read

    def writer(self, names):
        names = list(names)
        vrs, types = self._refs(names)
        if not all(t == "Real" for t in types):
            return super().writer(names)
        n = len(vrs)
        vr = (fmi2ValueReference * n)(*vrs)
        buf = (fmi2Real * n)()
        fn, comp, arr_type = self.fmu.fmi2SetReal, self.fmu.component, type(buf)

        def write(values):
            if type(values) is not arr_type:
                buf[:] = [float(v) for v in values]
                values = buf
            try:
                fn(comp, vr, n, values)
            except Exception as exc:
                self._fail("fmi2SetReal", exc)
        return write

    def initialize(self, t0: float) -> None:
        self.time = t0
        try:
            self.fmu.setupExperiment(startTime=t0)
            self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
        except Exception as exc:
            self._fail("fmi2ExitInitializationMode", exc)

    def evaluate(self) -> None:
        """Nothing to call: an FMU computes feedthrough outputs when they are read."""

    def step(self, t: float, h: float) -> None:
        self.time = t
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except Exception as exc:
            self._fail("fmi2DoStep", exc)
        self.time = t + h

    def get_state(self) -> bytes:
        s = self.fmu.getFMUstate()
        try:
            return bytes(self.fmu.serializeFMUstate(s))
        finally:
            self.fmu.freeFMUstate(s)

    def set_state(self, data: bytes) -> None:
        s = self.fmu.deSerializeFMUstate(data)
        try:
            self.fmu.setFMUstate(s)
        finally:
            self.fmu.freeFMUstate(s)

    def close(self) -> None:
        # After fmi2Fatal, pythonfmu 0.7.0 has already released the instance's Python objects
        # (handle_py_exception); terminating or freeing it again would release them twice and
        # corrupt the host's memory. A fatal instance is left alone.
        if getattr(self, "fatal", False):
            self.instantiated = False
        if getattr(self, "instantiated", False):
            try:
                self.fmu.terminate()
            except Exception:
                pass
            try:
                # fmi2FreeInstance without fmpy's freeLibrary: unloading pythonfmu's export library
                # runs its destructor, which tears down the embedded interpreter state, and in a
                # Python host process that is this process's interpreter. The library stays mapped.
                self.fmu.fmi2FreeInstance(self.fmu.component)
            except Exception:
                pass
            self.instantiated = False
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def describe(path) -> str:
    """The interface table of an FMU, as text: what an engineer checks before wiring it."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: FMU file not found")
    try:
        md = read_model_description(str(path), validate=True)
    except Exception as exc:
        raise ValueError(f"{path}: invalid FMU ({' '.join(str(exc).split())})") from None
    kinds = [k for k, x in (("co-simulation", md.coSimulation), ("model exchange", md.modelExchange)) if x]
    lines = [f"{md.modelName}  (FMI {md.fmiVersion}, {', '.join(kinds) or 'no interface type'})",
             f"  {md.description or ''}".rstrip(),
             f"  guid {md.guid}, generated by {md.generationTool or '?'}"]
    de = md.defaultExperiment
    if de is not None:
        lines.append(f"  default experiment: start {de.startTime or 0} s, stop {de.stopTime} s, step {de.stepSize} s")
    rows = []
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType else None) or ""
        rows.append((v.name, v.causality, v.variability or "", v.type, unit, "" if v.start is None else str(v.start),
                     (v.description or "")[:70]))
    head = ("name", "causality", "variability", "type", "unit", "start", "description")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(6)]
    fmt = "  ".join(f"{{:{w}s}}" for w in widths) + "  {}"
    lines += ["", fmt.format(*head), fmt.format(*("-" * w for w in widths), "-" * 11)]
    order = {"parameter": 0, "input": 1, "output": 2}
    lines += [fmt.format(*r) for r in sorted(rows, key=lambda r: order.get(r[1], 3))]
    return "\n".join(lines)
