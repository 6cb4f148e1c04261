"""The framework-free component base: variables as attributes, named by the interface.

A model holds one attribute per declared variable (parameters, inputs,
outputs). The caller sets parameters, calls `initialize(t0)`, then per
communication point sets inputs, calls `evaluate()` (outputs that depend
directly on inputs, at the current time) and `step(t, h)` (advance the
internal state over [t, t+h] with the inputs held). An FMU wrapper or the
in-process master drives exactly this sequence and nothing else.
"""

from __future__ import annotations

import copy
import math

from .interface import Interface


class ModelError(ValueError):
    """A bad parameter or input value; the message names the variable."""


class Model:
    interface: Interface

    def __init__(self, **values):
        for v in self.interface.variables:
            setattr(self, v.name, v.start)
        self.set(**values)
        self.time = 0.0
        self.initialized = False

    def set(self, **values) -> None:
        known = self.interface.by_name
        for name, value in values.items():
            if name not in known:
                raise ModelError(f"{self.interface.role}: unknown variable {name!r}")
            setattr(self, name, value)

    def get(self, name: str):
        return getattr(self, name)

    def check_parameters(self) -> None:
        """Refuse non-finite or out-of-range parameters, naming them."""
        for v in self.interface.parameters:
            val = getattr(self, v.name)
            if v.type == "Real" and not math.isfinite(val):
                raise ModelError(f"{self.interface.role}.{v.name} = {val}: not finite")
            if v.min is not None and val < v.min:
                raise ModelError(f"{self.interface.role}.{v.name} = {val}: below its minimum {v.min}")
            if v.max is not None and val > v.max:
                raise ModelError(f"{self.interface.role}.{v.name} = {val}: above its maximum {v.max}")

    def check_inputs(self) -> None:
        itf = self.interface
        if itf.read_inputs is None:
            return
        got = itf.read_inputs(self)
        if math.isfinite(got) if len(itf.input_names) == 1 else all(map(math.isfinite, got)):
            return
        for n in itf.input_names:
            val = getattr(self, n)
            if not math.isfinite(val):
                raise ModelError(f"{itf.role}.{n} = {val} at t = {self.time:g} s: not finite")

    def initialize(self, t0: float = 0.0) -> None:
        self.check_parameters()
        self.time = t0
        self._initialize(t0)
        self.initialized = True
        self.evaluate()

    # how far a host's communication point may fall short of the model's time, relative to it: the
    # host's t and the model's t + h are sums of the same steps, rounded in another order
    TIME_SLACK = 1e-9

    def step(self, t: float, h: float, evaluate: bool = True) -> None:
        """Advance from t to t + h. evaluate=False leaves the outputs to the caller's next
        evaluate(): an FMU whose outputs feed inputs through recomputes them when read anyway."""
        if not h > 0:
            raise ModelError(f"{self.interface.role}: step size must be > 0 s, got {h}")
        # a step starts where the last one ended (or at a restored state's time): a host's time that is
        # not finite or goes back would otherwise be integrated from as if it were the model's
        if not math.isfinite(t) or t < self.time - self.TIME_SLACK * max(1.0, abs(self.time)):
            raise ModelError(f"{self.interface.role}: a step from t = {t:g} s, but the model is at t = "
                             f"{self.time:g} s (a step starts where the last one ended)")
        self.check_inputs()
        self._step(t, h)
        self.time = t + h
        if evaluate:
            self.evaluate()

    # subclass hooks
    def _initialize(self, t0: float) -> None:
        raise NotImplementedError

    def _step(self, t: float, h: float) -> None:
        raise NotImplementedError

    def evaluate(self) -> None:
        """Update outputs that depend directly on inputs (default: none)."""

    def notes(self) -> list[str]:
        """What a host may want to know of how this instance runs, once initialized (an FMU logs it
        for a host that asked for every message)."""
        return []

    # State save/restore: the whole internal state (integrator states, filter memory, latched
    # flags, random generators), not only the variables. Objects named in `shared_attributes`
    # are read-only data shared between instances: referenced, not copied.
    shared_attributes: tuple[str, ...] = ()

    def get_state(self) -> dict:
        memo = {id(self.__dict__[k]): self.__dict__[k] for k in self.shared_attributes if k in self.__dict__}
        return copy.deepcopy(dict(self.__dict__), memo)

    def set_state(self, state: dict) -> None:
        memo = {id(state[k]): state[k] for k in self.shared_attributes if k in state}
        self.__dict__.clear()
        self.__dict__.update(copy.deepcopy(state, memo))

    # A serialized state (bytes a host may keep and hand back to another instance, fmus/state_codec)
    # holds the attributes that change as the model runs: not the shared data, and not what
    # `_derive()` rebuilds from the parameters (tables, caches, the compiled step). Objects of the
    # classes in `state_classes` are kept as records of their attributes; any other object in the
    # state cannot be serialized.
    state_classes: tuple[type, ...] = ()
    derived_attributes: tuple[str, ...] = ()

    def _derive(self) -> None:
        """Rebuild the derived attributes from the parameters (models that have some override it)."""

    @classmethod
    def serial_state(cls, attrs: dict) -> dict:
        """Of a model's attributes (its __dict__, or a state get_state took), those a serialized state
        holds."""
        skip = set(cls.shared_attributes) | set(cls.derived_attributes)
        return {k: v for k, v in attrs.items() if k not in skip}

    def restore_serial_state(self, attrs: dict) -> None:
        """Take attributes that serial_state gave (from bytes): every declared variable must be a
        number; the shared data stay this instance's own and the derived attributes are rebuilt."""
        role = self.interface.role
        if not isinstance(attrs, dict) or not all(isinstance(k, str) for k in attrs):
            raise ModelError(f"{role}: the serialized state holds no attribute table")
        for v in self.interface.variables:
            val = attrs.get(v.name)
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                raise ModelError(f"{role}: the serialized state has no number for {v.name}")
        for k in ("time", "initialized"):
            if k not in attrs:
                raise ModelError(f"{role}: the serialized state lacks {k!r}")
        shared = {k: self.__dict__[k] for k in self.shared_attributes if k in self.__dict__}
        before = dict(self.__dict__)
        self.__dict__.clear()
        self.__dict__.update(attrs)
        self.__dict__.update(shared)
        if self.initialized:
            try:
                self._derive()
            except Exception as exc:
                self.__dict__.clear()
                self.__dict__.update(before)
                raise ModelError(f"{role}: the serialized state does not fit this model: {exc}") from None
