"""The in-process backend: the FMU wrapper classes of fmus/ instantiated directly, no binary.

It drives the wrapper through the same calls an FMI importer makes (set/get by value
reference, setup/exit initialisation, do_step, state get/set), so the numbers are those of
the FMU backend.
"""

from __future__ import annotations

from ..units import UnitDef
from ..values import declared_from_interface
from .base import SlaveBase
from ..errors import RunFailed


class InProcessSlave(SlaveBase):
    def __init__(self, wrapper_class, instance_name: str, unit_signature=None):
        """unit_signature(unit name) -> (SI base-unit exponents, factor), for the unit conversions a
        model description's unit definitions give an FMU; without it, units are compared by name."""
        self.name = instance_name
        self.slave = wrapper_class(instance_name=instance_name)
        self.model = self.slave.model
        itf = self.model.interface
        self.inputs = [v.name for v in itf.inputs]
        self.outputs = [v.name for v in itf.outputs]
        self.parameters = [v.name for v in itf.parameters]
        self.feedthrough_inputs = {d for v in itf.outputs for d in v.depends_on}
        self.units = {v.name: v.unit for v in itf.variables}
        self.unit_defs = {u: UnitDef(u, *unit_signature(u)) if unit_signature else UnitDef(u, None)
                          for u in set(self.units.values())}
        self.variability = {v.name: v.variability for v in itf.variables}
        self.causality = {v.name: v.causality for v in itf.variables}
        self.vr = {v.name: v.value_reference for v in self.slave.vars.values()}
        self.types = {v.name: v.type for v in itf.variables}
        self.declared = declared_from_interface(itf)
        self._cache: dict = {}
        self.time = 0.0
        self.messages = self.slave.log_queue

    # the wrapper's call and the Python type for each FMI type (an Enumeration through the Integer
    # calls, as FMI 2.0 has it)
    _SET = {"Real": ("set_real", float), "Integer": ("set_integer", int), "Enumeration": ("set_integer", int),
            "Boolean": ("set_boolean", bool), "String": ("set_string", str)}
    _GET = {"Real": "get_real", "Integer": "get_integer", "Enumeration": "get_integer", "Boolean": "get_boolean",
            "String": "get_string"}

    def set(self, names, values) -> None:
        vrs, types = self._refs(names)
        if all(t == "Real" for t in types):
            self.slave.set_real(vrs, [float(v) for v in values])
        else:
            for vr, t, v in zip(vrs, types, values):
                call, kind = self._SET[t]
                getattr(self.slave, call)([vr], [kind(v)])

    def get(self, names) -> list:
        groups = self._groups(names)
        if len(groups) == 1 and groups[0][0] == "Real":
            return self.slave.get_real(groups[0][2])
        out = [None] * len(names)
        for t, positions, vrs in groups:
            for i, v in zip(positions, getattr(self.slave, self._GET[t])(vrs)):
                out[i] = v
        return out

    def reader(self, names):
        """get(names) prepared once: one call into the wrapper's prepared read of Reals and Integers."""
        vrs, types = self._refs(list(names))
        if all(t == "Real" for t in types):
            return self.slave.real_reader(vrs)
        if all(t in ("Real", "Integer") for t in types):
            return self.slave.value_reader(vrs)
        return super().reader(names)

    def writer(self, names):
        """set(names, values) prepared once: one call into the wrapper's prepared set_real for Reals."""
        vrs, types = self._refs(list(names))
        if not all(t == "Real" for t in types):
            return super().writer(names)
        write = self.slave.real_writer(vrs)
        return lambda values: write(map(float, values))

    def enter_initialization(self, t0: float) -> None:
        self.time = t0
        self.slave.setup_experiment(t0)
        self.slave.enter_initialization_mode()

    def exit_initialization(self) -> None:
        self.slave.exit_initialization_mode()

    def evaluate(self) -> None:
        """Feedthrough outputs are computed when read, as in the FMU."""

    def step(self, t: float, h: float) -> None:
        self.time = t
        if not self.slave.do_step(t, h):
            msgs = "; ".join(m.msg for m in self.slave.log_queue[-3:])
            raise RunFailed(f"{self.name}: do_step at t = {t:g} s refused: {msgs}")
        self.time = t + h

    def get_state(self) -> bytes:
        return self.slave._fmu_state_to_bytes(self.slave._get_fmu_state())

    def set_state(self, data: bytes) -> None:
        self.slave._set_fmu_state(self.slave._fmu_state_from_bytes(data))

    def close(self) -> None:
        pass
