"""What the master asks of a component: the contract every backend (backends/fmu.py, backends/inprocess.py)
keeps, and what a user's own component must keep to be run beside them.

The master calls, in this order:

1. `set(names, values)` with the start values and held inputs, before initialization;
2. `enter_initialization(t0)` on every component, then the connected inputs are set (`set`, or a
   `writer`) and outputs read (`get`, or a `reader`) in dependency order, `evaluate()` where a
   component's outputs depend on inputs just set, then `exit_initialization()` on every component;
3. at each communication point t0 + n*h (never a running sum): the connected inputs set, outputs
   read, `evaluate()` where needed, then `step(t, h)` (h = the component's rate times the base step);
   events `set` a held input or tunable parameter at the first point at or after their time;
4. nothing more: the owner of a component closes it.

A refusal is an exception of orchestrator.cosim.errors (InvalidInput for a value, RunFailed for a step);
a component that asks to end the run raises TerminateRequest. Variables are named, never numbered:
`vr` maps a name to the component's own reference only so that the engine can tell a name is there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, runtime_checkable


@runtime_checkable
class Component(Protocol):
    """The attributes and calls the master, the wiring check and the recorder use (above)."""

    name: str
    inputs: Sequence[str]
    outputs: Sequence[str]
    feedthrough_inputs: Sequence[str]  # the inputs some output depends on directly
    units: dict  # variable -> unit name ("" or absent: none declared)
    vr: dict  # variable -> reference, for every variable the component declares

    def set(self, names: Sequence[str], values: Sequence) -> None: ...

    def get(self, names: Sequence[str]) -> list: ...

    def enter_initialization(self, t0: float) -> None: ...

    def exit_initialization(self) -> None: ...

    def evaluate(self) -> None: ...

    def step(self, t: float, h: float) -> None: ...


class PreparedAccess(Protocol):
    """Optional: prepared callables the master uses instead of get and set on the hot loop, made once
    per list of names. Without them the master calls get and set."""

    def reader(self, names: Sequence[str]) -> Callable[[], Sequence]: ...

    def writer(self, names: Sequence[str]) -> Callable[[Sequence], None]: ...
