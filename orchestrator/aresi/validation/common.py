"""What every check is: an id, what it compares, the reference and our value, and a status."""

from __future__ import annotations

import numpy as np


def check(id, description, source, reference, value, unit, tol=None, rel=True, status=None, note=""):
    if status is None:
        ref = np.atleast_1d(np.asarray(reference, dtype=float))
        val = np.atleast_1d(np.asarray(value, dtype=float))
        err = np.abs(val - ref) / (np.abs(ref) if rel else 1.0)
        status = "pass" if val.shape == ref.shape and np.all(err <= tol) else "fail"
    return {"id": id, "description": description, "source": source, "reference": reference, "value": value,
            "tolerance": None if tol is None else (f"relative {tol:g}" if rel else f"absolute {tol:g}"),
            "unit": unit, "status": status, "note": note}



def matched(found, expected):
    """The found roots nearest each expected one, in the expected order."""
    found = list(found)
    out = []
    for e in expected:
        k = int(np.argmin([abs(f - e) for f in found]))
        out.append(found.pop(k))
    return out


def zpk(tf):
    num = np.trim_zeros(np.asarray(tf.num[0][0], dtype=float), "f")
    den = np.asarray(tf.den[0][0], dtype=float)
    return np.roots(num), np.roots(den), num[0] / den[0]


def cplx(xs):
    return [float(x.real) if abs(x.imag) < 1e-12 else [float(x.real), float(x.imag)] for x in xs]


def short(x) -> str:
    """A check's reference or value in one line: floats to 6 digits, dicts as key: value (without the
    bulky "all"), lists in brackets."""
    if x is None:
        return ""
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, dict):
        return ", ".join(f"{k}: {short(v)}" for k, v in x.items() if k != "all")
    if isinstance(x, list):
        return "[" + ", ".join("{" + short(v) + "}" if isinstance(v, dict) else short(v) for v in x) + "]"
    return str(x)
