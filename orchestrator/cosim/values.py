"""The one gate for every value a user sends to an FMU, whichever way it comes.

A value reaches a variable by one of three routes, each allowed by FMI 2.0 for some variables only:

  start   set before initialisation (--param, a scenario's [parameters], an SSP parameter binding,
          a Monte Carlo draw): a parameter (fixed or tunable), or an input no connection feeds;
  held    an unconnected input held at a value for the whole run (a scenario's [held], an SSP
          binding on an input);
  event   set during the run (a scenario's [[events]]): an unconnected input or a tunable parameter.

Outputs, locals, calculated parameters, constants and connected inputs are refused on every route:
setting them either breaks the FMI state machine or has no effect, and a run that ignores a
user's value silently is worse than one that does not start. The value must then suit the
variable's declared type (an Integer an integral number in the 32-bit range, a Boolean true or
false, a Real a finite number) and its declared min and max. A number may come with a unit
({"value": 270, "unit": "deg"}, or the text "270deg" for a number): it is converted to the variable's declared unit
by the FMU's UnitDefinitions (or, for a unit the FMU does not define, units.COMMON_UNITS), and
refused when the two are not units of one quantity. A refusal names where the value came from (the
caller's `where`: a file and key, or an option), the variable, the value and the rule it breaks.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from .errors import InvalidInput, did_you_mean
from .fmi_types import FLOAT32_MAX, INT_RANGES
from .units import COMMON_UNITS

ROUTES = ("start", "held", "event")
_INT32 = (-(2 ** 31), 2 ** 31 - 1)



class RefusedValue(InvalidInput):
    """A value that its route may not set, or that its variable's declaration refuses."""


@dataclass(frozen=True)
class Declared:
    """What a model description (or a component interface) declares of one variable."""

    type: str  # Real, Integer, Boolean, String, Enumeration
    causality: str
    variability: str
    initial: str | None = None
    min: float | None = None
    max: float | None = None
    fmi_type: str | None = None  # an FMI 3.0 variable's own type (Float32, Int8, ...); None for FMI 2.0


def declared_from_model_description(md) -> dict:
    """{name: Declared} of an FMI 2.0 model description read by fmpy (which keeps min and max as text)."""
    def num(x):
        return None if x in (None, "") else float(x)
    return {v.name: Declared(v.type, v.causality or "local", v.variability or "continuous", v.initial,
                             num(v.min), num(v.max)) for v in md.modelVariables}


def declared_from_interface(itf) -> dict:
    """{name: Declared} of a component interface (components.common.interface)."""
    initial = {"parameter": "exact", "input": None, "output": "calculated", "local": "calculated"}
    return {v.name: Declared(v.type, v.causality, v.variability, initial[v.causality], v.min, v.max)
            for v in itf.variables}


_WITH_UNIT = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z][A-Za-z0-9*/^_]*)\s*")


def number_with_unit(text: str) -> dict | None:
    """{"value": 270.0, "unit": "deg"} of a text such as "270deg" or "150 ft/s", or None."""
    m = _WITH_UNIT.fullmatch(text)
    if m is None or m.group(2).lower() in ("inf", "infinity", "nan") or not math.isfinite(float(m.group(1))):
        return None  # 1e400deg overflows: refused as the text it is, not as the inf it became
    return {"value": float(m.group(1)), "unit": m.group(2)}


def quantity(value) -> tuple | None:
    """(number, unit) of a value given with its unit ({"value": x, "unit": "deg"}), or None."""
    if isinstance(value, dict) and set(value) == {"value", "unit"}:
        return value["value"], value["unit"]
    return None


def shown(value, plain=repr) -> str:
    """A value as a user writes it: 270deg for a value with its unit, plain(value) otherwise (repr in a
    message, str or a shorter form in a table or a title)."""
    q = quantity(value)
    if q is not None and isinstance(q[0], (int, float)) and not isinstance(q[0], bool):
        return f"{q[0]:g}{q[1]}"
    return plain(value)


def in_declared_unit(slave, variable: str, number, unit, where: str, label: str) -> float:
    """`number` in `unit` as a number in the variable's declared unit; RefusedValue otherwise."""
    if isinstance(number, bool) or not isinstance(number, (int, float)) or not math.isfinite(number):
        raise RefusedValue(f"{where}: {label}: the value with a unit must be a finite number, not {number!r}")
    if not isinstance(unit, str) or not unit.strip():
        raise RefusedValue(f"{where}: {label}: the unit must be a unit's name, not {unit!r}")
    declared = (getattr(slave, "units", None) or {}).get(variable)
    if not declared:
        raise RefusedValue(f"{where}: {label} declares no unit to convert {unit!r} to: give the number alone")
    if unit == declared:
        return float(number)
    defs = getattr(slave, "unit_defs", None) or {}
    src, dst = defs.get(unit) or COMMON_UNITS.get(unit), defs.get(declared) or COMMON_UNITS.get(declared)
    if src is None:
        raise RefusedValue(f"{where}: {label}: unknown unit {unit!r}{did_you_mean(unit, [*defs, *COMMON_UNITS])} "
                           f"(the variable is in {declared!r})")
    if dst is None or dst.exponents is None or src.exponents is None:
        raise RefusedValue(f"{where}: {label} is in {declared!r}, which its FMU defines by no base units: "
                           f"{unit!r} cannot be converted to it")
    if src.exponents != dst.exponents:
        raise RefusedValue(f"{where}: {label} is in {dst.describe()}; {src.describe()} is not a unit of the "
                           "same quantity")
    return (src.factor * float(number) + src.offset - dst.offset) / dst.factor


def _route_rule(d: Declared, route: str, connected: bool) -> str | None:
    """Why `route` may not set a variable declared `d`, or None when it may."""
    if d.causality == "input":
        if connected:
            return "a connected input (its source overwrites the value at every step)"
        return None
    if d.causality == "parameter":
        if d.variability == "constant":
            return "a constant"
        if d.variability not in ("fixed", "tunable"):  # FMI 2.0 allows no other for a parameter
            return f"a parameter declared {d.variability!r} (FMI 2.0 parameters are fixed or tunable)"
        if route == "held":
            return "a parameter, not an input (set it as a parameter)"
        if route == "event" and d.variability != "tunable":
            return (f"a {d.variability} parameter: FMI forbids setting it after initialisation (only tunable "
                    "parameters and inputs can change during a run)")
        return None
    if d.causality == "calculatedParameter":
        return "a calculated parameter (the FMU computes it; it cannot be set)"
    what = {"output": "an output", "local": "a local variable", "independent": "the independent variable"}
    if d.causality in what:
        return what[d.causality] + " (the FMU computes it)"
    return f"of causality {d.causality!r}"


def coerce(d: Declared, value):
    """The value as the Python type its variable's set call takes, or (None, rule) when the
    declared type refuses it."""
    if d.type == "Boolean":
        if isinstance(value, bool):
            return value, None
        if isinstance(value, (int, float)) and value in (0, 1):
            return bool(value), None
        return None, "a Boolean takes true or false (or 1 or 0)"
    if isinstance(value, bool):
        return None, f"{_a(d.type)} does not take a Boolean"
    if d.type == "String":
        return (value, None) if isinstance(value, str) else (None, "a String takes text")
    if d.type == "Binary":
        return (bytes(value), None) if isinstance(value, (bytes, bytearray)) else (None, "a Binary takes bytes")
    if isinstance(value, str) or not isinstance(value, (int, float)):
        return None, f"{_a(d.type)} takes a number"
    if not math.isfinite(value):
        return None, "not a finite number"
    if d.type in ("Integer", "Enumeration"):
        if not isinstance(value, int) and float(value) != int(value):  # a Python int is whole at any size
            return None, f"an {d.type} takes a whole number"
        v = int(value)
        lo, hi = INT_RANGES.get(d.fmi_type or "", _INT32)
        if not lo <= v <= hi:
            if d.fmi_type in INT_RANGES:
                return None, f"outside the range of an FMI 3.0 {d.fmi_type} ({lo} to {hi})"
            return None, f"outside the 32-bit range of an FMI {d.type}"
        return v, None
    if d.fmi_type == "Float32" and abs(float(value)) > FLOAT32_MAX:
        return None, "outside the range of an FMI 3.0 Float32"
    return float(value), None


def _a(word: str) -> str:
    return f"{'an' if word[0] in 'AEIOU' else 'a'} {word}"


def check_value(slave, variable: str, value, route: str, where: str, connected: bool = False,
                instance: str | None = None):
    """The value to set `slave.variable` to by `route`, checked; RefusedValue otherwise.

    where: the origin of the value as the user wrote it, e.g. "--param rcs.T_max=-5" or
    "run.toml: parameters.rcs.T_max".
    """
    if route not in ROUTES:
        raise ValueError(f"unknown route {route!r}")
    name = instance or getattr(slave, "name", "?")
    label = f"{name}.{variable}"
    declared = getattr(slave, "declared", None)
    if declared is None:  # a component of the slave protocol that declares nothing: only finiteness
        if isinstance(value, float) and not math.isfinite(value):
            raise RefusedValue(f"{where}: {label} = {value!r}: not a finite number")
        return value
    if variable not in declared:
        raise RefusedValue(f"{where}: {name} has no variable {variable!r}{did_you_mean(variable, declared)}")
    d = declared[variable]
    rule = _route_rule(d, route, connected)
    if rule is not None:
        raise RefusedValue(f"{where}: {label} cannot be set: it is {rule}" + _hint(route, d))
    said = repr(value)
    if isinstance(value, str) and d.type in ("Real", "Integer"):  # "270deg" for a number: a value with its unit
        value = number_with_unit(value) or value
    q = quantity(value)
    if q is not None:
        value = in_declared_unit(slave, variable, q[0], q[1], where, label)
        said = f"{q[0]:g} {q[1]} ({value:g} {(getattr(slave, 'units', None) or {}).get(variable)})"
    v, rule = coerce(d, value)
    if rule is not None:
        raise RefusedValue(f"{where}: {label} = {said}: {rule}")
    if d.type in ("Real", "Integer"):
        unit = (getattr(slave, "units", None) or {}).get(variable)
        # a number typed in degrees for a variable in radians is the likeliest slip: say how to write it
        tip = f" (it is in {unit}: write a value with its unit, e.g. {value:g}deg)" if unit == "rad" and q is None else ""
        if d.min is not None and v < d.min:
            raise RefusedValue(f"{where}: {label} = {said}: below its declared minimum {d.min:g}{tip}")
        if d.max is not None and v > d.max:
            raise RefusedValue(f"{where}: {label} = {said}: above its declared maximum {d.max:g}{tip}")
    return v


def _hint(route: str, d: Declared) -> str:
    if d.causality in ("output", "local", "calculatedParameter"):
        return " (`aresi describe FMU` lists the parameters and inputs)"
    return ""


__all__ = ["ROUTES", "Declared", "RefusedValue", "check_value", "coerce", "declared_from_interface",
           "declared_from_model_description"]
