"""typed_fmu's definition as a model of ours, for the in-process backend: Real, Integer, Boolean and
String inputs, outputs and parameters (the colour an Integer: pythonfmu 0.7 has no Enumeration)."""

from __future__ import annotations

from aresi_cosim.components.common.interface import Interface, Var
from aresi_cosim.components.common.model import Model
from aresi_cosim.fmus.base import AresiSlave

TYPED = Interface("typed", "typed_fmu's definition in Python", (
    Var("gain", "parameter", "1", 1.0, "gain"),
    Var("i_offset", "parameter", "1", 0, "Integer offset", type="Integer"),
    Var("b_invert", "parameter", "1", False, "invert b", type="Boolean"),
    Var("s_prefix", "parameter", "1", "", "prefix", type="String"),
    Var("r_in", "input", "1", 1.5, "Real in"),
    Var("i_in", "input", "1", 3, "Integer in", type="Integer"),
    Var("e_in", "input", "1", 2, "colour in (1-3)", type="Integer", min=1, max=3),
    Var("b_in", "input", "1", True, "Boolean in", type="Boolean"),
    Var("s_in", "input", "1", "hello", "String in", type="String"),
    Var("r_out", "output", "1", 0.0, "gain r_in + t", depends_on=("r_in",)),
    Var("t_out", "output", "s", 0.0, "t"),
    Var("i_out", "output", "1", 0, "i_in + i_offset + n", type="Integer", depends_on=("i_in",)),
    Var("e_out", "output", "1", 0, "colour after n steps", type="Integer", depends_on=("e_in",)),
    Var("b_out", "output", "1", False, "b_in xor b_invert xor n odd", type="Boolean", depends_on=("b_in",)),
    Var("s_out", "output", "1", "", "s_prefix s_in/n", type="String", depends_on=("s_in",)),
))


class TypedModel(Model):
    interface = TYPED

    def _initialize(self, t0: float) -> None:
        self.n = 0
        self.t_out = t0

    def evaluate(self) -> None:
        self.r_out = self.gain * self.r_in + self.t_out
        self.i_out = self.i_in + self.i_offset + self.n
        self.e_out = (self.e_in - 1 + self.n) % 3 + 1
        self.b_out = bool(self.b_in) ^ bool(self.b_invert) ^ bool(self.n % 2)
        self.s_out = f"{self.s_prefix}{self.s_in}/{self.n}"

    def _step(self, t: float, h: float) -> None:
        self.n += 1
        self.t_out = t + h


class TypedSlave(AresiSlave):
    model_class = TypedModel
    fmu_name = "TypedPy"
    fmu_description = TYPED.description
