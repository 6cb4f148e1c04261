"""A serialized state checked whole against the model it is to be restored into, before any of it is.

A state's bytes come from outside (a host may keep them in a file), so what they restore is checked
as a value set through fmi2Set* is, and more:

- every declared variable is there, of its type (a Real a finite number, an Integer a whole number
  of 32 bits, a Boolean true or false), and a parameter or input inside its declared min and max,
  the gate of fmi2Set* (fmus/loader/values.c);
- the attributes are exactly those an instance of the model holds with the state's parameters
  (nothing missing, nothing added), and each is of the kind and shape it has there: an array of the
  same type and shape, a record of the same class with the same attributes, a number where a number
  is, finite where it is finite. The instance to compare with is made from the state's parameters
  and inputs and initialized, if the state is, at the state's time.

Where the reference holds None, or an empty list or dict, the state may hold any value the state
format carries: these are what a model fills in as it runs (the last step size, a cache by step
size). A 1-D array and a list or tuple of as many numbers stand in for each other.
"""

from __future__ import annotations

import math

import numpy as np

from .model import Model, ModelError

_INT32 = (-2 ** 31, 2 ** 31 - 1)


def _is_number(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def _variable_fault(model_cls: type[Model], attrs: dict) -> str | None:
    """The first declared variable of `attrs` the value gate would refuse, said, or None (the
    caller names the role)."""
    for v in model_cls.interface.variables:
        if v.name not in attrs:
            return f"the state lacks the variable {v.name}"
        val = attrs[v.name]
        where = f"{v.name} = {val!r} in the state"
        if v.type == "Boolean":
            if not isinstance(val, (bool, np.bool_)):
                return f"{where}: not a Boolean"
            continue
        if v.type == "String":
            if not isinstance(val, str):
                return f"{where}: not text"
            continue
        if not _is_number(val):
            return f"{where}: not a number"
        if v.type == "Integer":
            if isinstance(val, (float, np.floating)) or not _INT32[0] <= int(val) <= _INT32[1]:
                return f"{where}: not a whole number of 32 bits"
        elif not math.isfinite(val):
            return f"{where}: not a finite number"
        if v.causality in ("parameter", "input"):
            if v.min is not None and val < v.min:
                return f"{where}: below its declared minimum {v.min:g}"
            if v.max is not None and val > v.max:
                return f"{where}: above its declared maximum {v.max:g}"
    return None


def _finite(x) -> bool:
    return bool(np.all(np.isfinite(x)))


def _shape_fault(value, ref, path: str) -> str | None:
    """Why `value` is not of the kind and shape of `ref` (the reference instance's value), or None."""
    if ref is None:
        return None
    if isinstance(ref, (bool, np.bool_)):
        return None if isinstance(value, (bool, np.bool_)) else f"{path}: not a Boolean"
    if _is_number(ref):
        if not _is_number(value):
            return f"{path}: {type(value).__name__} where the model holds a number"
        if math.isfinite(ref) and not math.isfinite(value):
            return f"{path} = {value!r}: not a finite number"
        return None
    if isinstance(ref, str):
        return None if isinstance(value, str) else f"{path}: not text"
    if isinstance(ref, np.ndarray):
        if isinstance(value, (list, tuple)) and ref.ndim == 1 and all(map(_is_number, value)):
            value = np.asarray(value, dtype=float)
        if not isinstance(value, np.ndarray):
            return f"{path}: {type(value).__name__} where the model holds an array"
        if value.dtype.kind != ref.dtype.kind or value.shape != ref.shape:
            return (f"{path}: an array of {value.dtype} {value.shape} where the model holds one of "
                    f"{ref.dtype} {ref.shape}")
        if ref.dtype.kind == "f" and _finite(ref) and not _finite(value):
            return f"{path}: an array with a value that is not finite"
        return None
    if isinstance(ref, (list, tuple)):
        if isinstance(value, np.ndarray) and value.ndim == 1 and all(map(_is_number, ref)):
            value = list(value)
        if not isinstance(value, (list, tuple)):
            return f"{path}: {type(value).__name__} where the model holds a sequence"
        if not ref:
            return None
        if len(value) != len(ref):
            return f"{path}: {len(value)} items where the model holds {len(ref)}"
        for k, (v, r) in enumerate(zip(value, ref)):
            fault = _shape_fault(v, r, f"{path}[{k}]")
            if fault:
                return fault
        return None
    if isinstance(ref, dict):
        if not isinstance(value, dict):
            return f"{path}: {type(value).__name__} where the model holds a table"
        return _table_fault(value, ref, path) if ref else None
    if isinstance(ref, np.random.Generator):
        return None if isinstance(value, np.random.Generator) else f"{path}: not a random generator"
    if type(value) is not type(ref):
        return f"{path}: a {type(value).__name__} where the model holds a {type(ref).__name__}"
    return _table_fault(vars(value), vars(ref), path + ".")


def _table_fault(value: dict, ref: dict, path: str) -> str | None:
    sep = "" if path.endswith(".") or not path else "."
    missing = [k for k in ref if k not in value]
    if missing:
        return f"the state lacks {path}{sep}{missing[0]}"
    extra = [k for k in value if k not in ref]
    if extra:
        return f"the state holds {path}{sep}{extra[0]!s}, which this model does not have"
    for k, r in ref.items():
        fault = _shape_fault(value[k], r, f"{path}{sep}{k}")
        if fault:
            return fault
    return None


def state_fault(model: Model, attrs) -> str | None:
    """Why the attributes a serialized state gives (Model.serial_state's) cannot be restored into
    `model`, or None. Nothing of `model` changes."""
    cls = type(model)
    if not isinstance(attrs, dict) or not all(isinstance(k, str) for k in attrs):
        return "the state holds no attribute table"
    for k in ("time", "initialized"):
        if k not in attrs:
            return f"the state lacks {k!r}"
    if not isinstance(attrs["initialized"], bool):
        return "the state's 'initialized' is not true or false"
    if not _is_number(attrs["time"]) or not math.isfinite(attrs["time"]):
        return f"the state's time {attrs['time']!r} is not a finite number"
    fault = _variable_fault(cls, attrs)
    if fault:
        return fault
    # the reference: an instance with the state's parameters and inputs, as far as the state has run
    settable = {v.name: attrs[v.name] for v in cls.interface.variables if v.causality in ("parameter", "input")}
    try:
        ref = cls(**settable)
        if attrs["initialized"]:
            ref.initialize(float(attrs["time"]))
    except ModelError as exc:
        return f"its parameters and inputs do not start this model: {exc}"
    fault = _table_fault(attrs, cls.serial_state(ref.__dict__), "")
    if fault:
        return fault
    if attrs["initialized"]:
        trial = cls.__new__(cls)
        trial.__dict__.update(attrs)
        trial.__dict__.update({k: model.__dict__[k] for k in cls.shared_attributes if k in model.__dict__})
        try:
            trial._derive()
        except Exception as exc:  # noqa: BLE001 -- whatever the rebuild trips on, the state does not fit
            return f"the state does not fit this model: {type(exc).__name__}: {exc}"
    return None
