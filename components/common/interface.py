"""Interface declarations: each role's variables declared once, as data.

The FMU wrappers' registration, the model descriptions (units, ModelStructure),
the SSP connectors, the role check for swapped FMUs and the interface tables in
the docs are generated from these declarations; nothing else lists variables.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field

CAUSALITIES = ("parameter", "input", "output", "local")
VARIABILITIES = ("fixed", "tunable", "discrete", "continuous")
# the FMI 2.0 types a model of ours can declare (pythonfmu 0.7 has no Enumeration; an Integer stands in)
TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass(frozen=True)
class Var:
    """One variable of a component interface.

    unit: a unit name known to `units.UNITS` (e.g. 'ft', 'rad/s', '1').
    depends_on: for outputs, the inputs it depends on directly (feedthrough);
    an empty tuple means the output depends on state only.
    init_depends_on: for outputs, the inputs its value at the end of initialization depends on
    besides depends_on (what the model latches from its inputs when it initializes, such as the
    guidance's liftoff state); the model description's InitialUnknowns are made of both.
    recorded: whether a run of the application records it by default (results.csv): None is
    every output and nothing else; True records an input too (what a role was given), False
    leaves out an output a reader of the flight has no use for.
    """

    name: str
    causality: str
    unit: str
    start: float
    description: str
    min: float | None = None
    max: float | None = None
    variability: str = ""
    depends_on: tuple[str, ...] = ()
    type: str = "Real"
    init_depends_on: tuple[str, ...] = ()
    recorded: bool | None = None

    @property
    def initial_dependencies(self) -> tuple[str, ...]:
        """The inputs this output depends on at the end of initialization, in declaration order of
        the two lists."""
        return tuple(dict.fromkeys((*self.depends_on, *self.init_depends_on)))

    def __post_init__(self):
        if self.type not in TYPES:
            raise ValueError(f"{self.name}: type {self.type!r} not in {TYPES}")
        if self.causality not in CAUSALITIES:
            raise ValueError(f"{self.name}: causality {self.causality!r} not in {CAUSALITIES}")
        if not self.variability:
            v = {"parameter": "fixed", "input": "continuous", "output": "continuous", "local": "continuous"}
            var = v[self.causality]
            if self.type != "Real" and var == "continuous":
                var = "discrete"  # only Reals can be continuous
            object.__setattr__(self, "variability", var)
        if self.variability not in VARIABILITIES:
            raise ValueError(f"{self.name}: variability {self.variability!r} not in {VARIABILITIES}")
        if self.recorded is None:
            object.__setattr__(self, "recorded", self.causality == "output")


@dataclass(frozen=True)
class Interface:
    role: str
    description: str
    variables: tuple[Var, ...]
    by_name: dict = field(init=False, repr=False, compare=False)
    _of: dict = field(init=False, repr=False, compare=False)
    input_names: tuple = field(init=False, repr=False, compare=False)
    read_inputs: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        names = [v.name for v in self.variables]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"{self.role}: variables declared twice: {sorted(dup)}")
        object.__setattr__(self, "by_name", {v.name: v for v in self.variables})
        inputs = {v.name for v in self.variables if v.causality == "input"}
        for v in self.variables:
            bad = (set(v.depends_on) | set(v.init_depends_on)) - inputs
            if bad:
                raise ValueError(f"{self.role}.{v.name}: depends_on names non-inputs {sorted(bad)}")

        # computed once: models check their inputs at every step
        object.__setattr__(self, "_of", {c: tuple(v for v in self.variables if v.causality == c) for c in CAUSALITIES})
        object.__setattr__(self, "input_names", tuple(v.name for v in self._of["input"]))
        # every numeric input read in one C call (a model checks them for finiteness at every step):
        # a tuple of them for two or more, the value itself for one, None for none; text is not checked
        n = tuple(v.name for v in self._of["input"] if v.type != "String")
        object.__setattr__(self, "input_names", n)
        object.__setattr__(self, "read_inputs", operator.attrgetter(*n) if n else None)

    def of(self, causality: str) -> tuple[Var, ...]:
        return self._of[causality]

    @property
    def parameters(self):
        return self.of("parameter")

    @property
    def inputs(self):
        return self.of("input")

    @property
    def outputs(self):
        return self.of("output")

    @property
    def recorded(self) -> tuple[str, ...]:
        """What a run records of this role by default: its recorded outputs, then its recorded inputs,
        each in declaration order."""
        return tuple(v.name for c in ("output", "input") for v in self.of(c) if v.recorded)


def vec(prefix: str, axes: str, causality: str, unit: str, description: str, starts=None, **kw) -> list[Var]:
    """Variables prefix_x, prefix_y, ... for the components of one vector."""
    starts = starts or [0.0] * len(axes)
    return [Var(f"{prefix}_{a}", causality, unit, s, f"{description}, {a} component", **kw) for a, s in zip(axes, starts)]
