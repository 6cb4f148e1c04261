"""The FMU backend: an FMI 2.0 co-simulation FMU run through fmpy's FMU2Slave (an FMI 3.0 one is
fmu3.py's, on the same ground: versions.open_fmu picks by the model description's version).

Set-up reads and validates the model description, refuses what is not FMI 2.0 or 3.0
co-simulation, extracts the archive into a private temporary folder (removed on
close), and instantiates with a logger that keeps the FMU's messages, so that an
error reports them with the FMU, the call and the time.
"""

from __future__ import annotations

import atexit
import itertools
import weakref
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Any, NoReturn

from ctypes import byref

from fmpy import read_model_description
from fmpy.logging import addLoggerProxy
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2Integer, fmi2LastSuccessfulTime, fmi2Real, fmi2Terminated, fmi2True,
                       fmi2ValueReference)

from ..archive import PrivateDir, safe_extract, sha256_of
from ..units import unit_defs_from_model_description
from ..values import declared_from_model_description
from .base import SlaveBase
from ..errors import InvalidInput, MissingFile, RunFailed, TerminateRequest

_STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}


MAX_LOG = 200  # messages kept per instance (the first ones, and a count of the rest)


class FmuError(RunFailed):
    """An FMU call failed; the message names the FMU, the call, the time and its log."""


class FmuDiscard(FmuError):
    """fmi2DoStep returned fmi2Discard: the FMU could not complete the step (or asks to terminate)."""


# One logger for every instance, kept for the life of the process, that hands each message to its
# slave by the componentEnvironment pointer. fmpy's proxy that formats variadic messages keeps the
# Python logger in a single C global: a logger per instance would send every FMU's messages to the
# last instance made, and call freed memory once that instance is gone.
_SLAVES: "weakref.WeakValueDictionary[int, FmuSlave]" = weakref.WeakValueDictionary()
_NEXT_ID = itertools.count(1)


def _dispatch(env, instance, status, category, message):
    slave = _SLAVES.get(env or 0)
    if slave is not None:
        slave._log(status, category, message)


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


@atexit.register
def _close_live_instances() -> None:
    """Free every instance still alive while the interpreter is whole: left to the interpreter's
    teardown, __del__ would call into pythonfmu's binary (which runs Python in this interpreter)
    with half of it gone. Registered after orchestrator.cosim.archive's folder cleanup, so it runs before
    it (atexit is LIFO)."""
    for slave in list(_SLAVES.values()):
        try:
            slave.close()
        except Exception:
            pass


_SHARED_DIRS: dict = {}  # sha256 of a pythonfmu FMU -> its extraction, kept for the process (see _extract)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def _callbacks_for(slave, formats: bool) -> fmi2CallbackFunctions:
    """The callbacks of one instance. formats: pass the message through fmpy's native proxy, which
    formats the FMI logger's printf arguments (ctypes cannot receive varargs). pythonfmu FMUs
    send finished text as the format string, and formatting it again would misread any '%'."""
    key = next(_NEXT_ID)
    _SLAVES[key] = slave
    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = _ALLOCATE
    cb.freeMemory = _FREE
    cb.componentEnvironment = key
    if formats:
        addLoggerProxy(byref(cb))
    return cb


def fmi_version(path: Path, label: str | None = None) -> str:
    """The fmiVersion an FMU's model description declares ("2.0", "3.0", ...), or a one-line
    InvalidInput naming the file."""
    return _root(path, label or str(path)).get("fmiVersion") or ""


def _root(path: Path, label: str):
    if not path.is_file():
        raise MissingFile(f"{label}: FMU file not found")
    try:
        with zipfile.ZipFile(path) as zf:
            return ET.fromstring(zf.read("modelDescription.xml"))
    except KeyError:
        raise InvalidInput(f"{label}: not an FMU (no modelDescription.xml in the archive)") from None
    except (zipfile.BadZipFile, OSError) as exc:
        raise InvalidInput(f"{label}: not a readable FMU archive ({exc})") from None
    except ET.ParseError as exc:
        raise InvalidInput(f"{label}: modelDescription.xml is not well-formed XML ({exc})") from None


def read_checked_description(path: Path, label: str | None = None, versions: tuple = ("2.0", "3.0")):
    """The model description of an FMI 2.0 or 3.0 co-simulation FMU, or a one-line InvalidInput naming the
    file (label: how to name it, e.g. an SSP archive and its entry rather than a private copy).

    The FMI version and interface type are read from the XML root first: fmpy reads FMI 1.0 and
    3.0 too, and its schema errors for them would hide the plain reason the FMU is refused.
    """
    label = label or str(path)
    root = _root(path, label)
    version = root.get("fmiVersion")
    supported = " and ".join(f"FMI {v}" for v in versions)
    if version is None:
        raise InvalidInput(f"{label}: modelDescription.xml has no fmiVersion")
    if version not in versions:
        raise InvalidInput(f"{label}: FMI {version} FMU; only {supported} co-simulation FMUs are supported")
    if root.find("CoSimulation") is None:
        kind = "model-exchange-only FMU" if root.find("ModelExchange") is not None else "FMU with no CoSimulation"
        raise InvalidInput(f"{label}: {kind}; only {supported} co-simulation FMUs are supported")
    try:
        md = read_model_description(str(path), validate=True)
    except Exception as exc:
        raise InvalidInput(f"{label}: invalid modelDescription.xml ({_first_problem(exc)})") from None
    return md


def _relative_quantities(path: Path) -> set:
    """The real variables declared relativeQuantity="true" (on the variable, else on its declared type):
    differences, converted without the units' offsets. Read from the XML: fmpy 0.3 reads the attribute
    on a type but not on a variable. FMI 2.0 writes ScalarVariable/Real and SimpleType/Real, FMI 3.0
    Float64 (or Float32) and Float64Type."""
    with zipfile.ZipFile(path) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    truth = ("true", "1")
    types = {}
    for t in root.iterfind("TypeDefinitions/SimpleType"):
        r = t.find("Real")
        if r is not None:
            types[t.get("name")] = r.get("relativeQuantity") in truth
    for tag in ("Float64Type", "Float32Type"):
        for t in root.iterfind(f"TypeDefinitions/{tag}"):
            types[t.get("name")] = t.get("relativeQuantity") in truth
    out = set()
    reals = [(sv.get("name"), sv.find("Real")) for sv in root.iterfind("ModelVariables/ScalarVariable")]
    reals += [(v.get("name"), v) for tag in ("Float64", "Float32") for v in root.iterfind(f"ModelVariables/{tag}")]
    for name, real in reals:
        if real is None:
            continue
        own = real.get("relativeQuantity")
        if (own in truth) if own is not None else types.get(real.get("declaredType"), False):
            out.add(name)
    return out


def _first_problem(exc: Exception, limit: int = 240) -> str:
    """The first problem of a schema validation (fmpy lists them all, each with the XSD's wording)."""
    problems = getattr(exc, "problems", None) or [str(exc)]
    text = " ".join(str(problems[0]).split()).removeprefix("- ")
    more = f"; {len(problems) - 1} more problem(s)" if len(problems) > 1 else ""
    return (text if len(text) <= limit else text[:limit - 3] + "...") + more


class FmuSlave(SlaveBase):
    VERSION = "2.0"
    # fmpy's names of the FMU-state calls, and the C function that frees an instance
    STATE_CALLS = ("getFMUstate", "serializeFMUstate", "deSerializeFMUstate", "setFMUstate", "freeFMUstate")
    FREE_INSTANCE = "fmi2FreeInstance"

    def __init__(self, path, instance_name: str, label: str | None = None):
        """label: how messages name the FMU file (default: its path)."""
        md = self._describe(path, instance_name, label)

        def instantiate():
            unzip = self._extract()
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                                 modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
            self._callbacks = _callbacks_for(self, formats=not (Path(unzip) / "resources" / "slavemodule.txt").is_file())
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self._instantiate(instantiate, "fmi2Instantiate")

    def _instantiate(self, instantiate, call: str) -> None:
        """instantiate() unpacks and instantiates the FMU; if it fails, the folder goes and the error
        says why (a refusal of the archive or the description as it is, anything else as `call`'s)."""
        try:
            instantiate()
        except InvalidInput:
            self._release()
            raise
        except Exception as exc:
            self._release()
            log = self.log_excerpt()
            raise FmuError(f"{self.name} ({self.path.name}): {call} failed: {exc}"
                           + (f" -- FMU log: {log}" if log else "")) from None
        self.instantiated = True
        self.fatal = False

    def _refuse(self, md, label: str) -> None:
        """InvalidInput, in one line, for what of the description the engine does not read."""

    def _variables(self, md) -> list:
        """The variables the engine addresses (FMI 2.0: every one of the description)."""
        return list(md.modelVariables)

    def _kinds(self, md, variables) -> tuple[dict, dict]:
        """(types, declared): each variable's kind (values.Declared's type) and declaration."""
        return {v.name: v.type for v in variables}, declared_from_model_description(md)

    def _describe(self, path, instance_name: str, label: str | None):
        """Read and check the model description, and keep what the engine reads of it; the description."""
        self.path = Path(path)
        md = read_checked_description(self.path, label)
        if md.fmiVersion != self.VERSION:  # versions.open_fmu gives each version its slave
            raise InvalidInput(f"{label or self.path}: an FMI {md.fmiVersion} FMU: open it with open_fmu")
        self._refuse(md, label or str(self.path))
        self.md = md
        self.name = instance_name
        variables = self._variables(md)
        self.vars = {v.name: v for v in variables}
        self.vr = {v.name: v.valueReference for v in variables}
        self.types, declared = self._kinds(md, variables)
        self.declared = {k: d for k, d in declared.items() if k in self.vr}
        # an Enumeration's declared type, for the connections' check
        self.enumerations = {v.name: v.declaredType.name for v in variables
                             if v.type == "Enumeration" and v.declaredType is not None}
        self.enumeration_items = {v.name: {it.name: int(it.value) for it in v.declaredType.items}
                                  for v in variables if v.type == "Enumeration" and v.declaredType is not None}
        self.inputs = [v.name for v in variables if v.causality == "input"]
        self.outputs = [v.name for v in variables if v.causality == "output"]
        self.parameters = [v.name for v in variables if v.causality == "parameter"]
        self.units = {v.name: v.unit or (getattr(v.declaredType, "unit", None) if v.declaredType else None)
                      for v in variables}
        self.unit_defs = unit_defs_from_model_description(md)
        self.relative = _relative_quantities(self.path)
        self.variability = {v.name: v.variability for v in variables}
        self.causality = {v.name: v.causality for v in variables}
        self.feedthrough_inputs = set()
        self.assumed_feedthrough = set()  # from outputs that declare no dependencies (FMI: all inputs)
        all_inputs = set(self.inputs)
        for u in md.outputs:
            if u.dependencies is None:
                self.assumed_feedthrough |= all_inputs
            else:
                self.feedthrough_inputs |= {d.name for d in u.dependencies if d.causality == "input"}
        self.assumed_feedthrough -= self.feedthrough_inputs
        self.feedthrough_inputs |= self.assumed_feedthrough
        self.messages: list[tuple[str, str, str]] = []  # (status, category, message), the last MAX_LOG
        self.log: list[dict] = []  # every message above ok and every fmi2Warning return, the first MAX_LOG
        self.log_dropped = 0
        self.errored = False
        self.errors_logged = 0  # messages of status error or fatal, to tell a failed step from a request to end
        self._do_step: Any = None  # the C function, looked up at the first step (the bench may wrap it before)
        self._cache: dict = {}
        self.time = 0.0
        self._dir: PrivateDir | None = None
        self.sha256 = sha256_of(self.path)  # of the file loaded: the run's checksum and the shared folder's key
        return md

    def _extract(self) -> str:
        """The FMU's files in a private folder, its entries checked before anything is written.

        A pythonfmu FMU's Python modules stay imported in the process's one embedded interpreter
        after the instance is freed, and may read their files later (data tables loaded on first
        use): its folder is shared by every instance of the same archive (by sha256) and kept until
        the process exits. Removing it with the first instance made every later instance of that FMU
        fail at fmi2ExitInitializationMode with FileNotFoundError once an instance had been refused
        before its data were loaded. Other FMUs get a folder per instance, removed at close.
        """
        with zipfile.ZipFile(self.path) as zf:
            python_fmu = "resources/slavemodule.txt" in zf.namelist()
        if not python_fmu:
            self._dir = PrivateDir("fmu")
            self._tmp = self._dir.name
            return str(safe_extract(self.path, Path(self._tmp)))
        key = self.sha256
        shared = _SHARED_DIRS.get(key)
        if shared is None or not Path(shared.name, "modelDescription.xml").is_file():
            shared = PrivateDir("fmu")
            try:
                safe_extract(self.path, Path(shared.name))
            except BaseException:
                shared.cleanup()
                raise
            _SHARED_DIRS[key] = shared
        self._tmp = shared.name
        return shared.name

    def _release(self) -> None:
        if self._dir is not None:  # a per-instance folder; shared ones stay until exit
            self._dir.cleanup()
            self._dir = None

    def _log(self, status, category, message, plain: bool = False):
        # FMI 2.0's message is a printf format with no arguments, where %% stands for %; FMI 3.0's
        # (plain) is the text itself. One line, whatever the FMU sent.
        text = (message or b"").decode(errors="replace")
        if not plain:
            text = text.replace("%%", "%")
        entry = (_STATUS.get(status, str(status)), (category or b"").decode(errors="replace"), " ".join(text.split()))
        self.messages.append(entry)
        if status >= 3:
            self.errors_logged += 1
        if len(self.messages) > 2 * MAX_LOG:
            del self.messages[:MAX_LOG]
        if status != 0:
            self._keep({"time_s": self.time, "status": entry[0], "category": entry[1], "message": entry[2]})

    def log_excerpt(self, n: int = 5) -> str:
        """The FMU's last messages for a report of what went wrong: its last n warnings and errors,
        or, when it gave none, its last n messages (the information a host with debug logging on
        receives, such as which path the loader's calls take, says nothing of why a call failed)."""
        bad = [e for e in self.messages if e[0] != "ok"]
        return "; ".join(f"[{s}] {m}" for s, _, m in (bad or self.messages)[-n:])

    def _keep(self, entry: dict) -> None:
        if len(self.log) < MAX_LOG:
            self.log.append(entry)
        else:
            self.log_dropped += 1

    def _warned(self, call: str) -> None:
        """A call returned fmi2Warning: FMI says go on; the user is told (Results.fmu_log)."""
        self._keep({"time_s": self.time, "status": "warning", "category": "", "message": f"{call} returned fmi2Warning"})

    def _fail(self, call: str, exc: Exception) -> NoReturn:
        status = getattr(exc, "status", None)
        if status == 4:
            self.fatal = True
        elif status == 3:
            self.errored = True
        log = self.log_excerpt()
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
                    elif t in ("Integer", "Enumeration"):  # FMI 2.0 sets an Enumeration with fmi2SetInteger
                        self.fmu.setInteger([vr], [int(v)])
                    elif t == "Boolean":
                        self.fmu.setBoolean([vr], [bool(v)])
                    else:
                        self.fmu.setString([vr], [v.decode("utf-8") if isinstance(v, bytes) else str(v)])
        except Exception as exc:
            self._fail("fmi2Set", exc)

    def get(self, names) -> list:
        vrs, types = self._refs(names)
        try:
            if all(t == "Real" for t in types):
                return self.fmu.getReal(vrs)
            out = []
            for name, vr, t in zip(names, vrs, types):
                if t == "Real":
                    out.append(self.fmu.getReal([vr])[0])
                elif t in ("Integer", "Enumeration"):
                    x = self.fmu.getInteger([vr])[0]
                    if t == "Enumeration" and name in self.enumeration_items and \
                            x not in self.enumeration_items[name].values():
                        items = ", ".join(f"{k} {v}" for k, v in self.enumeration_items[name].items())
                        self._bad_value(name, x, f"no item of its Enumeration type {self.enumerations[name]} ({items})")
                    out.append(x)
                elif t == "Boolean":
                    x = self.fmu.getBoolean([vr])[0]
                    if x not in (0, 1):  # fmi2Boolean is an int: FMI 2.0 allows fmi2True (1) and fmi2False (0)
                        self._bad_value(name, x, "not a Boolean (fmi2True 1 or fmi2False 0)")
                    out.append(x)
                else:  # fmpy gives the bytes of the FMU's C string: text is decoded once, here
                    got = self.fmu.getString([vr])[0]
                    if got is None:
                        self._bad_value(name, None, "a NULL pointer for a String")
                    try:
                        out.append(got.decode("utf-8") if isinstance(got, bytes) else str(got))
                    except UnicodeDecodeError:
                        self._bad_value(name, got, "not UTF-8, so not text FMI 2.0 can carry")
            return out
        except FmuError:
            raise
        except Exception as exc:
            self._fail("fmi2Get", exc)

    def _bad_value(self, name: str, value, why: str):
        """A value FMI 2.0 does not allow, from this FMU: the run ends, the sender named, the value not
        passed on as something else."""
        shown = "" if value is None else f" = {value!r}"
        raise FmuError(f"{self.name} ({self.path.name}): {self.name}.{name}{shown} at t = {self.time:g} s: {why}")

    # The hot loop calls the FMU's fmi2GetReal/fmi2SetReal/fmi2GetInteger/fmi2DoStep through ctypes
    # with value-reference and value arrays built once, and hands a source's value array straight to
    # its destination: fmpy's getReal/setReal build both arrays and a list on every call, which
    # `aresi bench` measured at about a third of the time spent in get/set. The status is checked
    # here (_status), as fmpy's method around each C function would check it in Python.
    def c_function(self, name: str):
        """fmpy's ctypes function for `name` itself, or fmpy's method where it keeps no table of them
        (another version) or logs every call (an fmiCallLogger set)."""
        table = getattr(self.fmu, "_functions", None)
        if isinstance(table, dict) and name in table and getattr(self.fmu, "fmiCallLogger", None) is None:
            return table[name]
        return getattr(self.fmu, name)

    def _status(self, call: str, status: int) -> None:
        """A status other than fmi2OK, as fmpy's method would have raised it: a warning kept, an
        error or fatal reported (FmuError)."""
        if status == 1:
            self._warned(call)
        elif status:
            from fmpy.fmi1 import FMICallException
            self._fail(call, FMICallException(function=call, status=int(status)))

    def reader(self, names):
        names = list(names)
        vrs, types = self._refs(names)
        if not all(t == "Real" for t in types):
            return self._mixed_reader(names, types)
        n = len(vrs)
        vr = (fmi2ValueReference * n)(*vrs)
        buf = (fmi2Real * n)()
        fn, comp, status = self.c_function("fmi2GetReal"), self.fmu.component, self._status

        def read():
            try:
                st = fn(comp, vr, n, buf)
            except Exception as exc:
                self._fail("fmi2GetReal", exc)
            if st:
                status("fmi2GetReal", st)
            return buf[:]  # a list, made in C: iterating the ctypes array costs more than the call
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
        fn, comp, n, status = self.c_function("fmi2GetInteger"), self.fmu.component, len(names), self._status

        def read():
            out = [0.0] * n
            for k, v in zip(ri, read_r()):
                out[k] = v
            try:
                st = fn(comp, ivr, len(ii), ibuf)
            except Exception as exc:
                self._fail("fmi2GetInteger", exc)
            if st:
                status("fmi2GetInteger", st)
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
        fn, comp, arr_type, status = self.c_function("fmi2SetReal"), self.fmu.component, type(buf), self._status

        def write(values):
            if type(values) is not arr_type:
                # ctypes converts each value as c_double(v) would; it takes sequences, not any iterable
                buf[:] = values if isinstance(values, (list, tuple)) else list(values)
                values = buf
            try:
                st = fn(comp, vr, n, values)
            except Exception as exc:
                self._fail("fmi2SetReal", exc)
            if st:
                status("fmi2SetReal", st)
        return write

    def _calls(self, calls) -> None:
        for call, args in calls:
            try:
                if getattr(self.fmu, call)(*args):
                    self._warned(call)
            except Exception as exc:
                self._fail(call, exc)

    def enter_initialization(self, t0: float) -> None:
        self.time = t0
        comp = self.fmu.component
        self._calls((("fmi2SetupExperiment", (comp, 0, 0.0, t0, 0, 0.0)), ("fmi2EnterInitializationMode", (comp,))))

    def exit_initialization(self) -> None:
        self._calls((("fmi2ExitInitializationMode", (self.fmu.component,)),))

    def evaluate(self) -> None:
        """Nothing to call: an FMU computes feedthrough outputs when they are read."""

    def step(self, t: float, h: float) -> None:
        self.time = t
        errors = self.errors_logged
        do_step = self._do_step
        if do_step is None:
            do_step = self._do_step = self.c_function("fmi2DoStep")
        try:
            st = do_step(self.fmu.component, t, h, fmi2True)
        except Exception as exc:
            st = getattr(exc, "status", None)
            if st != 2:
                self._fail("fmi2DoStep", exc)
        if st == 2:
            self._discarded(t, h, failed=self.errors_logged > errors)
        if st:
            self._status("fmi2DoStep", st)
        self.time = t + h

    def _discarded(self, t: float, h: float, failed: bool = False) -> None:
        """FMI 2.0 (4.2.3): after fmi2Discard the master asks fmi2Terminated and fmi2LastSuccessfulTime.
        An FMU that asks to terminate ends the run cleanly (TerminateRequest) at the step's start, the
        last communication point every FMU completed. A step it could not complete ends the run as a
        failure: this master does not redo steps (that would need every FMU's state rolled back), and
        the results up to that point are kept. So does a request to terminate that comes with an error
        logged in the same step (`failed`): pythonfmu's FMUs say fmi2Terminated after every refused
        step, and a run that ended on an error must not read as complete."""
        try:
            terminated = bool(self.fmu.getBooleanStatus(fmi2Terminated))
        except Exception:
            terminated = False
        try:
            last_time = float(self.fmu.getRealStatus(fmi2LastSuccessfulTime))
            last = f"; its last successful time is {last_time:g} s"
        except Exception:
            last_time, last = None, ""
        log = self.log_excerpt()
        if terminated and not failed:
            end = t + h
            done = last_time is not None and abs(last_time - end) <= 1e-9 * max(1.0, abs(end))
            at, how = (end, f"after its step from {t:g} s completed (fmi2DoStep returned fmi2Discard with "
                            "fmi2Terminated") if done else (t, "(fmi2DoStep returned fmi2Discard with fmi2Terminated")
            if done:
                self.time = end
            raise TerminateRequest(self.name, at, f"{self.name} ({self.path.name}) asked to end the simulation at "
                                   f"t = {at:g} s {how}){last}" + (f" -- FMU log: {log}" if log else ""), last_time,
                                   completed=done) from None
        why = ("asks to terminate the simulation (fmi2Terminated) after logging an error" if terminated
               else "could not complete the step")
        raise FmuDiscard(f"{self.name} ({self.path.name}): fmi2DoStep from t = {t:g} s by {h:g} s returned "
                         f"fmi2Discard: the FMU {why}{last}" + (f" -- FMU log: {log}" if log else "")) from None

    def get_state(self) -> bytes:
        get, serialize, _, _, free = (getattr(self.fmu, n) for n in self.STATE_CALLS)
        s = get()
        try:
            return bytes(serialize(s))
        finally:
            free(s)

    def set_state(self, data: bytes) -> None:
        _, _, deserialize, put, free = (getattr(self.fmu, n) for n in self.STATE_CALLS)
        s = deserialize(data)
        try:
            put(s)
        finally:
            free(s)

    def close(self) -> None:
        # After fmi2Fatal, pythonfmu 0.7.0 has already released the instance's Python objects
        # (handle_py_exception); terminating or freeing it again would release them twice and
        # corrupt the host's memory. A fatal instance is left alone.
        if getattr(self, "fatal", False):
            self.instantiated = False
        if getattr(self, "instantiated", False):
            try:
                if not self.errored:  # FMI 2.0: after fmi2Error only fmi2Reset or fmi2FreeInstance
                    self.fmu.terminate()
            except Exception:
                pass
            try:
                # fmi2FreeInstance without fmpy's freeLibrary: unloading pythonfmu's export library
                # runs its destructor, which tears down the embedded interpreter state, and in a
                # Python host process that is this process's interpreter. The library stays mapped.
                getattr(self.fmu, self.FREE_INSTANCE)(self.fmu.component)
            except Exception:
                pass
            self.instantiated = False
        self._release()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def describe(path) -> str:
    """The interface table of an FMU, as text: what an engineer checks before wiring it."""
    md = read_checked_description(Path(path))
    kinds = [k for k, x in (("co-simulation", md.coSimulation), ("model exchange", md.modelExchange)) if x]
    if md.coSimulation is not None and getattr(md.coSimulation, "hasEventMode", False):
        kinds[0] = "co-simulation with event mode"
    lines = [f"{md.modelName}  (FMI {md.fmiVersion}, {', '.join(kinds) or 'no interface type'})",
             f"  {md.description or ''}".rstrip(),
             f"  guid {md.guid}, generated by {md.generationTool or '?'}"]
    de = md.defaultExperiment
    if de is not None:
        parts = [f"start {de.startTime or 0} s"]
        parts += [f"stop {de.stopTime} s"] if de.stopTime is not None else ["no stop time"]
        parts += [f"step {de.stepSize} s"] if de.stepSize is not None else ["no step"]
        lines.append(f"  default experiment: {', '.join(parts)}")
    rows = []
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType else None) or ""
        start = "" if v.start is None else str(v.start)
        kind = v.type
        if v.type == "Enumeration" and v.declaredType is not None:
            items = {str(it.value): it.name for it in v.declaredType.items}
            kind = f"Enumeration {v.declaredType.name}"
            start = f"{start} ({items[start]})" if start in items else start
        elif v.type == "String" and v.start is not None:
            start = repr(str(v.start))
        rows.append((v.name, v.causality, v.variability or "", kind, unit, start, (v.description or "")[:70]))
    head = ("name", "causality", "variability", "type", "unit", "start", "description")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(6)]
    fmt = "  ".join(f"{{:{w}s}}" for w in widths) + "  {}"
    lines += ["", fmt.format(*head), fmt.format(*("-" * w for w in widths), "-" * 11)]
    order = {"parameter": 0, "input": 1, "output": 2}
    lines += [fmt.format(*r) for r in sorted(rows, key=lambda r: order.get(r[1], 3))]
    return "\n".join(lines)
