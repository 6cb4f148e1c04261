"""The wrapper machinery every Ares-I FMU shares.

pythonfmu 0.7 maps a Python exception to fmi2Fatal and a False from do_step to
fmi2Discard; it has no way to return fmi2Error. So: a bad parameter or input at
fmi2ExitInitializationMode is logged (category logStatusError) with the variable and
value, and the loader in front, which calls the model for it, answers fmi2Error (the
instance may be reset); a bad input or step size in fmi2DoStep is logged the same way
and the step is refused (fmi2Discard), the state left at the start of the step.
"""

from __future__ import annotations

import math
import operator
import re
from pathlib import Path

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from aresi_cosim.components.common.model import ModelError
from aresi_cosim.components.common.state_check import state_fault
from aresi_cosim.fmus import state_codec
from aresi_cosim.fmus.loader_contract import LOADER_CONTRACT

_CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
              "output": Fmi2Causality.output, "local": Fmi2Causality.local}
_VARIABILITY = {"fixed": Fmi2Variability.fixed, "tunable": Fmi2Variability.tunable,
                "discrete": Fmi2Variability.discrete, "continuous": Fmi2Variability.continuous}


def _check_guid(resources, build_guid: str) -> None:
    """Refuse to run beside a model description that is not the one this code was built with.

    pythonfmu's binary does not pass the GUID of fmi2Instantiate on to Python, so the check FMI 2.0
    asks of an FMU (its GUID against the model description's) is made here against the archive's
    own modelDescription.xml: an edited description no longer describes this code.
    """
    if not resources or not build_guid:
        return
    md = Path(resources).parent / "modelDescription.xml"
    try:
        # FMI 2.0 names it guid, FMI 3.0 instantiationToken (the FMI 3.0 twin carries the same one)
        found = re.search(r'\s(?:guid|instantiationToken)="([^"]*)"', md.read_text(encoding="utf-8", errors="replace"))
    except OSError:
        return  # unpacked without its description (a host's own layout): nothing to compare with
    if found is None or found.group(1) != build_guid:
        raise ModelError(f"modelDescription.xml: GUID {found.group(1) if found else '(none)'} does not match the GUID "
                         f"{build_guid} this FMU was built with; the model description was edited or "
                         "belongs to another build")


class AresiSlave(Fmi2Slave):
    """Base of the Ares-I wrappers: subclasses set `model_class` and the FMU's identity."""

    model_class = None
    fmu_name = ""
    fmu_description = ""
    parameter_defaults: dict = {}
    author = "aresi-cosim developers"
    license = "BSD-3-Clause"
    _aresi_contract = LOADER_CONTRACT  # what the loader may call on this object (fmus/loader_contract.py)
    version = "0.1.0"

    build_guid = ""  # set by the stub build_fmus.py writes into each FMU

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _check_guid(self.resources, self.build_guid)
        self.model = self.model_class(**self.parameter_defaults)
        self.start_time = 0.0
        self._dirty = True
        itf = self.model.interface
        model = self.model
        self._in_init = False
        self._init_dirty = True
        feedthrough = any(v.depends_on for v in itf.outputs)
        self._feedthrough = feedthrough
        for v in itf.variables:
            cls = {"Integer": Integer, "Boolean": Boolean, "String": String}.get(v.type, Real)
            getter = self._output_getter(v.name) if v.causality == "output" else \
                (lambda n=v.name: getattr(model, n))
            setter = self._input_setter(v.name) if v.causality in ("input", "parameter") else \
                (lambda x, n=v.name: setattr(model, n, x))
            self.register_variable(cls(v.name, causality=_CAUSALITY[v.causality],
                                       variability=_VARIABILITY[v.variability], description=v.description,
                                       getter=getter, setter=setter))

        reals = [v for v in self.vars.values() if isinstance(v, Real)]
        self._real_names = {v.value_reference: v.name for v in reals}
        self._output_refs = frozenset(v.value_reference for v in self.vars.values()
                                      if v.causality == Fmi2Causality.output)
        self._real_setters = {v.value_reference: v.setter for v in reals}
        # Inputs and parameters that are plain attributes of the model (no property in between): a
        # prepared write may set them all at once, as their setters would one by one.
        cls = type(model)
        self._plain_inputs = frozenset(
            v.value_reference for v in reals
            if v.causality in (Fmi2Causality.input, Fmi2Causality.parameter)
            and not hasattr(getattr(cls, v.name, None), "__set__"))
        self._get_plans: dict = {}

    # pythonfmu's get_real/set_real check each variable's type and convert each value on every call;
    # `aresi bench` showed that loop as a large part of the time inside get/set. A master asks for the
    # same list of references at every step, so each list's read is planned once (real_reader) and
    # kept by the list.
    def get_real(self, vrs):
        key = tuple(vrs)
        read = self._get_plans.get(key)
        if read is None:
            if len(self._get_plans) > 256:  # a host that never asks for the same list twice
                self._get_plans.clear()
            read = self._get_plans[key] = self.real_reader(key)
        return read()

    def set_real(self, vrs, values):
        s = self._real_setters
        for vr, value in zip(vrs, values):
            s[vr](value)

    # A host in this process (the in-process backend) takes the planned read and write of a list
    # itself, instead of handing the list over at every call; so does the FMU's loader (its fast path,
    # fmus/loader/fast_path.c), for each list a host asks for. A reader returns a new list; a writer
    # is handed a list it must not keep (the loader fills the same one at every call).
    def real_reader(self, vrs):
        """get_real(vrs) as a callable of no arguments (a KeyError for a non-Real reference): value_reader
        of a list of Reals."""
        vrs = list(vrs)
        not_real = [vr for vr in vrs if vr not in self._real_names]
        if not_real:
            raise KeyError(not_real[0])
        return self.value_reader(vrs)

    def integer_reader(self, vrs):
        """get_integer(vrs) as a callable of no arguments (a KeyError for a non-Integer reference)."""
        vrs = list(vrs)
        not_integer = [vr for vr in vrs if not isinstance(self.vars[vr], Integer)]
        if not_integer:
            raise KeyError(not_integer[0])
        return self.value_reader(vrs)

    def value_reader(self, vrs):
        """get_real and get_integer of a list of Reals and Integers as one callable of no arguments: one
        attrgetter over the model, the values in the list's order, Integers as int, the outputs brought
        up to date first if the list holds any."""
        vrs = list(vrs)
        if not vrs:
            return list
        kinds = [self.vars[vr] for vr in vrs]  # a KeyError for an unknown reference
        if not all(isinstance(v, (Real, Integer)) for v in kinds):
            raise TypeError("value_reader takes Real and Integer variables only")
        ints = [k for k, v in enumerate(kinds) if isinstance(v, Integer)]
        getter, model = operator.attrgetter(*(v.name for v in kinds)), self.model
        refresh = self._refresh_outputs if not self._output_refs.isdisjoint(vrs) else None
        one = len(vrs) == 1

        def read():
            if refresh is not None:
                refresh()
            got = [getter(model)] if one else list(getter(model))
            for k in ints:
                got[k] = int(got[k])
            return got
        return read

    def real_writer(self, vrs):
        """set_real(vrs, values) as a callable of the values (any iterable). Inputs and parameters that
        are plain attributes are set in one update of the model's attributes, with the flags their
        setters raise; other variables through their setters, looked up once."""
        vrs = list(vrs)
        setters = [self._real_setters[vr] for vr in vrs]  # a KeyError for a non-Real reference
        if not vrs:
            return lambda values: None
        if self._plain_inputs.issuperset(vrs):
            names, model = [self._real_names[vr] for vr in vrs], self.model

            def write(values):
                # the model's __dict__ looked up at each call: a restored state may have replaced it
                model.__dict__.update(zip(names, values))
                self._dirty = True
                self._init_dirty = True
            return write

        def write(values):
            for setter, value in zip(setters, values):
                setter(value)
        return write

    # Outputs with direct feedthrough are recomputed from the present inputs when read. In
    # initialization mode every output is computed by a provisional initialisation from the inputs
    # and parameters set so far, so that a master that propagates values between FMUs before
    # fmi2ExitInitializationMode (libcosim iterates so) sees consistent outputs.
    def _refresh_outputs(self):
        if self._in_init:
            if self._init_dirty:
                self._provisional_init()
        elif self._feedthrough and self._dirty and self.model.initialized:
            self.model.evaluate()
            self._dirty = False

    def _output_getter(self, name):
        model = self.model

        def get():
            self._refresh_outputs()
            return getattr(model, name)
        return get

    def _input_setter(self, name):
        model = self.model

        def set_(x):
            setattr(model, name, x)
            self._dirty = True
            self._init_dirty = True
        return set_

    def _provisional_init(self):
        self._init_dirty = False
        try:
            self.model.initialize(self.start_time)
        except Exception:  # noqa: BLE001 -- inputs not yet consistent; exit_initialization_mode reports
            self.model.initialized = False

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)

    def enter_initialization_mode(self):
        self._in_init = True
        self._init_dirty = True

    def exit_initialization_mode(self):
        self._in_init = False
        try:
            self.model.initialize(self.start_time)
        except ModelError as exc:
            self.log(f"{self.instance_name}: {exc}", Fmi2Status.error)
            raise
        self._dirty = False
        # shown only to a host that turned debug logging on (for logAll)
        self.log(f"{self.instance_name}: initialized at t = {self.start_time:g} s", Fmi2Status.ok, "logAll")
        for note in self.model.notes():
            self.log(f"{self.instance_name}: {note}", Fmi2Status.ok, "logAll")

    def _aresi_exit_init(self):
        """exit_initialization_mode for the loader (fmus/loader/model_refusals.c): the model's refusal,
        logged, is returned as its message instead of raised, so that the host gets fmi2Error (the
        instance may be reset) rather than the fmi2Fatal pythonfmu makes of any exception."""
        try:
            self.exit_initialization_mode()
        except ModelError as exc:
            return str(exc)
        return None

    def do_step(self, current_time, step_size):
        # A step of zero length changes nothing: some hosts (syssimx) make one after initialization to
        # settle the outputs, which are brought up to date when read anyway.
        if step_size == 0.0:
            return True
        # Outputs that feed inputs through are computed when read, from the inputs then set: a step
        # that ended with them would compute them once more per step for nothing (the master sets
        # new inputs before it reads).
        try:
            if self._feedthrough and self._dirty:
                self.model.evaluate()  # internal values the step uses follow the present inputs
            self.model.step(current_time, step_size, evaluate=not self._feedthrough)
        except ModelError as exc:
            self.log(f"{self.instance_name}: {exc}", Fmi2Status.error)
            return False
        self._dirty = self._feedthrough
        return True

    def _get_fmu_state(self):
        return {"model": self.model.get_state(), "start_time": self.start_time, "in_init": self._in_init}

    def _set_fmu_state(self, state):
        if isinstance(state, _FromBytes):
            self.model.restore_serial_state(state.model)
        else:
            self.model.set_state(state["model"])
        self.start_time = state["start_time"]
        self._in_init = bool(state.get("in_init", False))
        self._dirty = True
        self._init_dirty = True

    # Serialized states travel (a host may keep them in files), so their bytes are data, never code:
    # fmus/state_codec holds only numbers, text, arrays and records of the model's own state
    # classes, and reading them runs nothing. The loader in front adds the FMU's GUID, the instance
    # and a checksum; the bytes here name the model class, so another model's state is refused too.
    # What they restore is checked whole before any of it is (components/common/state_check.py).
    @classmethod
    def _fmu_state_to_bytes(cls, state) -> bytes:
        model = cls.model_class
        payload = {"model_class": model.__name__, "start_time": state["start_time"],
                   "in_init": bool(state.get("in_init", False)), "model": model.serial_state(state["model"])}
        try:
            return state_codec.dumps(payload, model.state_classes)
        except state_codec.StateFormatError as exc:
            raise ModelError(f"{model.interface.role}: the FMU state cannot be serialized: {exc}") from None

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        model = cls.model_class
        role = model.interface.role
        payload = state_codec.loads(data)
        if not isinstance(payload, dict) or payload.get("model_class") != model.__name__:
            found = payload.get("model_class") if isinstance(payload, dict) else None
            raise ModelError(f"{role}: the serialized state is of {found!r}, not of this FMU's model {model.__name__}")
        start = payload.get("start_time")
        if isinstance(start, bool) or not isinstance(start, (int, float)) or not math.isfinite(start):
            raise ModelError(f"{role}: the serialized state has no start time")
        in_init = payload.get("in_init", False)
        if not isinstance(in_init, bool):
            raise ModelError(f"{role}: the serialized state's initialization flag is not true or false")
        attrs = state_codec.build(payload.get("model"), model.state_classes)
        fault = state_fault(model(**cls.parameter_defaults), attrs)
        if fault:
            raise ModelError(f"{role}: {fault}")
        return _FromBytes(attrs, float(start), in_init)

    # The FMI state a state was taken in (the loader's state word: fmus/loader/guard.h) against what
    # the model's bytes say of it: a state word patched to another valid state is refused too.
    _WORD_NAMES = {1: "instantiated", 2: "initialization mode", 4: "step complete", 16: "step failed",
                   32: "step canceled", 64: "terminated", 128: "error"}

    def _aresi_state_refusal(self, data: bytes, word: int):
        """Why the model's bytes of a serialized state, taken in the FMI state `word`, cannot be
        restored into this instance, or None; the loader asks before pythonfmu reads them, so that a
        refusal is fmi2Error and the instance goes on unchanged."""
        try:
            state = self._fmu_state_from_bytes(data)
        except (ModelError, state_codec.StateFormatError) as exc:
            return str(exc)
        initialized, in_init = state.model["initialized"], state["in_init"]
        name = self._WORD_NAMES.get(word, f"the state {word}")
        if word == 1:
            ok = not initialized and not in_init
        elif word == 2:
            ok = in_init
        elif word == 128:
            ok = not in_init
        else:
            ok = initialized and not in_init
        if not ok:
            return (f"{self.model.interface.role}: the state was taken in '{name}' (the state word), but its model "
                    f"is {'in initialization' if in_init else 'initialized' if initialized else 'not initialized'}")
        return None


class _FromBytes(dict):
    """A state read from bytes and checked whole: the model's serialized attributes, applied by
    restore_serial_state."""

    def __init__(self, model: dict, start_time: float, in_init: bool):
        super().__init__(start_time=start_time, in_init=in_init)
        self.model = model
