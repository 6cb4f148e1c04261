"""The wrapper machinery every Ares-I FMU shares.

pythonfmu 0.7 maps a Python exception to fmi2Fatal and a False from do_step to
fmi2Discard; it has no way to return fmi2Error. So: a bad parameter at
fmi2ExitInitializationMode is logged (category logStatusError) with the variable and
value, then raised (fmi2Fatal: the instance cannot start); a bad input or step size in
fmi2DoStep is logged the same way and the step is refused (fmi2Discard), the state
left at the start of the step.
"""

from __future__ import annotations

import pickle

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

from components.common.model import ModelError

_CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
              "output": Fmi2Causality.output, "local": Fmi2Causality.local}
_VARIABILITY = {"fixed": Fmi2Variability.fixed, "tunable": Fmi2Variability.tunable,
                "discrete": Fmi2Variability.discrete, "continuous": Fmi2Variability.continuous}


class AresiSlave(Fmi2Slave):
    """Base of the Ares-I wrappers: subclasses set `model_class` and the FMU's identity."""

    model_class = None
    fmu_name = ""
    fmu_description = ""
    parameter_defaults: dict = {}
    author = "aresi-cosim developers"
    license = "BSD-3-Clause"
    version = "0.1.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = self.model_class(**self.parameter_defaults)
        self.start_time = 0.0
        self._dirty = True
        itf = self.model.interface
        model = self.model
        outputs_depend_on_inputs = any(v.depends_on for v in itf.outputs)
        for v in itf.variables:
            cls = Integer if v.type == "Integer" else Real
            getter = self._output_getter(v.name) if (v.causality == "output" and outputs_depend_on_inputs) \
                else (lambda n=v.name: getattr(model, n))
            setter = self._input_setter(v.name) if v.causality == "input" else \
                (lambda x, n=v.name: setattr(model, n, x))
            self.register_variable(cls(v.name, causality=_CAUSALITY[v.causality],
                                       variability=_VARIABILITY[v.variability], description=v.description,
                                       getter=getter, setter=setter))

    # Outputs with direct feedthrough are recomputed from the present inputs when read.
    def _output_getter(self, name):
        model = self.model

        def get():
            if self._dirty and model.initialized:
                model.evaluate()
                self._dirty = False
            return getattr(model, name)
        return get

    def _input_setter(self, name):
        model = self.model

        def set_(x):
            setattr(model, name, x)
            self._dirty = True
        return set_

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)

    def exit_initialization_mode(self):
        try:
            self.model.initialize(self.start_time)
        except ModelError as exc:
            self.log(f"{self.instance_name}: {exc}", Fmi2Status.error)
            raise
        self._dirty = False

    def do_step(self, current_time, step_size):
        try:
            self.model.step(current_time, step_size)
        except ModelError as exc:
            self.log(f"{self.instance_name}: {exc}", Fmi2Status.error)
            return False
        self._dirty = False
        return True

    def _get_fmu_state(self):
        return {"model": self.model.get_state(), "start_time": self.start_time}

    def _set_fmu_state(self, state):
        self.model.set_state(state["model"])
        self.start_time = state["start_time"]
        self._dirty = True

    # pythonfmu's default JSON cannot hold numpy arrays or random generators. The bytes
    # are this FMU's own serialized state, to be given back only to this FMU.
    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        return pickle.loads(data)
