"""The bytes of a serialized FMU state: numbers and arrays only, read without pickle.

A host may keep the bytes of fmi2SerializeFMUstate in a file and hand them back later, from anywhere,
so they are data and never code. What a state may hold (anything else is refused when it is written,
with the path of the offending value, and cannot be expressed in the bytes at all):

  None, bool, int, float, str; numpy arrays of float64, int64 or bool (any shape);
  list, tuple and dict (keys None, bool, int, float or str) of these;
  the state of a numpy PCG64 random generator;
  a record of one of the model's own plain-data classes, named by the model's `state_classes`.

Reading builds only those values. A record names its class by a string that must be one of the
classes the model declares; the object is made with that class's __new__ and its attributes are
set from the record (no __init__, __setstate__ or __reduce__ of anything runs). Every length is
checked against the bytes that remain before anything is allocated, so a lying length fails
cleanly instead of exhausting memory.

Layout: MAGIC, a u16 format version, then one value. A value is a one-byte tag and its body; all
numbers little-endian.
"""

from __future__ import annotations

import math
import struct

import numpy as np

MAGIC = b"aresi-state\n"
VERSION = 1
MAX_DEPTH = 64

_DTYPES = {b"d": np.dtype("<f8"), b"q": np.dtype("<i8"), b"?": np.dtype("?")}
_DTYPE_CODES = {np.dtype("float64"): b"d", np.dtype("int64"): b"q", np.dtype("bool"): b"?"}


class StateFormatError(ValueError):
    """The bytes are not a state this FMU wrote, or a state holds what the format cannot carry."""


class Record:
    """A model object as the bytes give it: its class name and attributes, not yet an object."""

    __slots__ = ("name", "fields")

    def __init__(self, name: str, fields: dict):
        self.name, self.fields = name, fields


class RngRecord:
    """The state of a PCG64 generator, as numpy's bit_generator.state gives it."""

    __slots__ = ("state",)

    def __init__(self, state: dict):
        self.state = state


# ---- writing ---------------------------------------------------------------------------------

def dumps(value, classes=()) -> bytes:
    """The bytes of `value`; objects of `classes` become records, any other object is refused."""
    out = bytearray(MAGIC + struct.pack("<H", VERSION))
    _put(out, value, {c.__name__: c for c in classes}, "state", 0)
    return bytes(out)


def _put(out: bytearray, x, classes: dict, path: str, depth: int) -> None:
    if depth > MAX_DEPTH:
        raise StateFormatError(f"{path}: nested deeper than {MAX_DEPTH}")
    if x is None:
        out += b"N"
    elif isinstance(x, (bool, np.bool_)):
        out += b"T" if x else b"F"
    elif isinstance(x, (int, np.integer)):
        x = int(x)
        if -2 ** 63 <= x < 2 ** 63:
            out += b"i" + struct.pack("<q", x)
        else:
            _text(out, b"I", str(x))
    elif isinstance(x, (float, np.floating)):
        out += b"f" + struct.pack("<d", float(x))
    elif isinstance(x, str):
        _text(out, b"s", x)
    elif isinstance(x, np.ndarray):
        code = _DTYPE_CODES.get(x.dtype)
        if code is None:
            raise StateFormatError(f"{path}: an array of {x.dtype}, which a state cannot hold")
        out += b"a" + code + struct.pack("<B", x.ndim) + struct.pack(f"<{x.ndim}Q", *x.shape)
        out += np.ascontiguousarray(x, dtype=_DTYPES[code]).tobytes()
    elif isinstance(x, (list, tuple)):
        out += (b"l" if isinstance(x, list) else b"t") + struct.pack("<I", len(x))
        for k, item in enumerate(x):
            _put(out, item, classes, f"{path}[{k}]", depth + 1)
    elif isinstance(x, dict):
        out += b"m" + struct.pack("<I", len(x))
        for key, item in x.items():
            if not isinstance(key, (type(None), bool, int, float, str)):
                raise StateFormatError(f"{path}: a dict key of type {type(key).__name__}")
            _put(out, key, classes, f"{path} key", depth + 1)
            _put(out, item, classes, f"{path}[{key!r}]", depth + 1)
    elif isinstance(x, np.random.Generator):
        if type(x.bit_generator).__name__ != "PCG64":
            raise StateFormatError(f"{path}: a {type(x.bit_generator).__name__} generator (only PCG64)")
        out += b"g"
        _put(out, x.bit_generator.state, classes, f"{path}.state", depth + 1)
    elif type(x).__name__ in classes and classes[type(x).__name__] is type(x) and hasattr(x, "__dict__"):
        _text(out, b"o", type(x).__name__)
        _put(out, dict(vars(x)), classes, f"{path}.", depth + 1)
    else:
        raise StateFormatError(f"{path}: a {type(x).__module__}.{type(x).__qualname__}, which a state "
                               "cannot hold (not among the model's state_classes)")


def _text(out: bytearray, tag: bytes, s: str) -> None:
    data = s.encode("utf-8")
    out += tag + struct.pack("<I", len(data)) + data


# ---- reading ---------------------------------------------------------------------------------

def loads(data: bytes):
    """The value the bytes hold, with records and generator states as Record and RngRecord."""
    data = memoryview(bytes(data))
    head = len(MAGIC) + 2
    if len(data) < head or bytes(data[:len(MAGIC)]) != MAGIC:
        raise StateFormatError("the bytes are not a serialized Ares-I FMU state")
    (version,) = struct.unpack_from("<H", data, len(MAGIC))
    if version != VERSION:
        raise StateFormatError(f"the state's format version is {version}; this FMU reads version {VERSION}")
    value, end = _get(data, head, 0)
    if end != len(data):
        raise StateFormatError(f"{len(data) - end} bytes after the end of the state")
    return value


def _need(data, pos: int, n: int) -> None:
    if n < 0 or pos + n > len(data):
        raise StateFormatError(f"the state ends early (at byte {pos}, {n} more needed)")


def _get(data, pos: int, depth: int):
    if depth > MAX_DEPTH:
        raise StateFormatError(f"the state is nested deeper than {MAX_DEPTH}")
    _need(data, pos, 1)
    tag, pos = bytes(data[pos:pos + 1]), pos + 1
    if tag == b"N":
        return None, pos
    if tag in (b"T", b"F"):
        return tag == b"T", pos
    if tag == b"i":
        _need(data, pos, 8)
        return struct.unpack_from("<q", data, pos)[0], pos + 8
    if tag == b"f":
        _need(data, pos, 8)
        return struct.unpack_from("<d", data, pos)[0], pos + 8
    if tag in (b"s", b"I", b"o"):
        text, pos = _get_text(data, pos)
        if tag == b"s":
            return text, pos
        if tag == b"I":
            if len(text) > 80 or not text.lstrip("-").isdigit():
                raise StateFormatError("a malformed large integer in the state")
            return int(text), pos
        fields, pos = _get(data, pos, depth + 1)
        if not isinstance(fields, dict) or not all(isinstance(k, str) for k in fields):
            raise StateFormatError(f"the record of {text!r} has no attribute table")
        return Record(text, fields), pos
    if tag == b"a":
        _need(data, pos, 2)
        dtype = _DTYPES.get(bytes(data[pos:pos + 1]))
        ndim = data[pos + 1]
        pos += 2
        if dtype is None or ndim > 8:
            raise StateFormatError("an array of an unknown type in the state")
        _need(data, pos, 8 * ndim)
        shape = struct.unpack_from(f"<{ndim}Q", data, pos)
        pos += 8 * ndim
        count = math.prod(shape)
        _need(data, pos, count * dtype.itemsize)
        arr = np.frombuffer(data, dtype=dtype, count=count, offset=pos).reshape(shape).copy()
        return arr.astype(dtype.newbyteorder("="), copy=False), pos + count * dtype.itemsize
    if tag in (b"l", b"t", b"m"):
        _need(data, pos, 4)
        (n,) = struct.unpack_from("<I", data, pos)
        pos += 4
        _need(data, pos, n * (2 if tag == b"m" else 1))  # every value takes a byte at least
        if tag == b"m":
            out = {}
            for _ in range(n):
                key, pos = _get(data, pos, depth + 1)
                if not isinstance(key, (type(None), bool, int, float, str)):
                    raise StateFormatError("a dict key in the state that is not a number or text")
                out[key], pos = _get(data, pos, depth + 1)
            return out, pos
        items = []
        for _ in range(n):
            item, pos = _get(data, pos, depth + 1)
            items.append(item)
        return (items if tag == b"l" else tuple(items)), pos
    if tag == b"g":
        state, pos = _get(data, pos, depth + 1)
        if not isinstance(state, dict) or state.get("bit_generator") != "PCG64":
            raise StateFormatError("a random generator state in the state that is not PCG64's")
        return RngRecord(state), pos
    raise StateFormatError(f"an unknown value tag {tag!r} at byte {pos - 1} of the state")


def _get_text(data, pos: int):
    _need(data, pos, 4)
    (n,) = struct.unpack_from("<I", data, pos)
    pos += 4
    _need(data, pos, n)
    try:
        return bytes(data[pos:pos + n]).decode("utf-8"), pos + n
    except UnicodeDecodeError:
        raise StateFormatError("text in the state that is not UTF-8") from None


# ---- applying ------------------------------------------------------------------------------

def build(value, classes=()):
    """Objects from what loads gave: a Record becomes an object of the named class, which must be one
    of `classes`; an RngRecord a PCG64 generator in that state."""
    return _build(value, {c.__name__: c for c in classes})


def _build(x, classes: dict):
    if isinstance(x, Record):
        cls = classes.get(x.name)
        if cls is None:
            raise StateFormatError(f"the state holds a {x.name!r}, which this model does not keep in its state")
        obj = cls.__new__(cls)
        obj.__dict__.update({k: _build(v, classes) for k, v in x.fields.items()})
        return obj
    if isinstance(x, RngRecord):
        rng = np.random.Generator(np.random.PCG64())
        try:
            rng.bit_generator.state = x.state
        except (TypeError, ValueError, KeyError) as exc:
            raise StateFormatError(f"a random generator state that numpy refuses: {exc}") from None
        return rng
    if isinstance(x, list):
        return [_build(v, classes) for v in x]
    if isinstance(x, tuple):
        return tuple(_build(v, classes) for v in x)
    if isinstance(x, dict):
        return {k: _build(v, classes) for k, v in x.items()}
    return x
