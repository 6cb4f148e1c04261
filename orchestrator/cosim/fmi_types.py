"""FMI 3.0's scalar types as the engine sees them: each is one of the five kinds of FMI 2.0 (the value
gate, the connections' rules, the records), with its own range, but Binary, a kind of its own (bytes,
connected only to a Binary, recorded as hexadecimal text)."""

from __future__ import annotations

KIND = {"Float64": "Real", "Float32": "Real", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
        "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer",
        "Boolean": "Boolean", "String": "String", "Enumeration": "Enumeration", "Binary": "Binary"}
# the kinds a record holds as text (an object column): a String's text, a Binary's bytes in hexadecimal
TEXT_KINDS = ("String", "Binary")
# an FMI 3.0 Enumeration is an Int64 of its type's items
INT_RANGES = {"Int8": (-2 ** 7, 2 ** 7 - 1), "UInt8": (0, 2 ** 8 - 1), "Int16": (-2 ** 15, 2 ** 15 - 1),
              "UInt16": (0, 2 ** 16 - 1), "Int32": (-2 ** 31, 2 ** 31 - 1), "UInt32": (0, 2 ** 32 - 1),
              "Int64": (-2 ** 63, 2 ** 63 - 1), "UInt64": (0, 2 ** 64 - 1), "Enumeration": (-2 ** 63, 2 ** 63 - 1)}
FLOAT_BITS = {"Float32": 32, "Float64": 64}
# the integer types whose values a float does not hold exactly (only to 2^53): a record keeps them as
# integers, in a column of Python ints, once a value passes FLOAT_EXACT
WIDE_INTEGERS = ("Int64", "UInt64")
FLOAT_EXACT = 2 ** 53


def needs_ints(column) -> bool:
    """Whether a column of integers holds a value a float would round (beyond 2^53)."""
    return any(isinstance(v, int) and not isinstance(v, bool) and abs(v) > FLOAT_EXACT for v in column)
FLOAT32_MAX = 3.4028234663852886e38
