"""Tolerances of a comparison, as Simulink's Simulation Data Inspector has them: per signal an
absolute, a relative and a time tolerance, given by glob patterns over "instance.variable".

At a time point t the run compared may differ from the reference by
    tol(t) = max(abs, rel * |reference(t)|),
and with a time tolerance tt the reference's band is widened over [t - tt, t + tt]: the run passes
at t where it lies between the lowest reference(s) - tol(s) and the highest reference(s) + tol(s)
for s in that window. A signal passes when it does so at every compared point.

A signal no pattern names keeps a default from its own scale: an absolute tolerance of DEFAULT_REL
times its largest magnitude in the reference (and DEFAULT_FLOOR for a signal that is zero
throughout), so that the rounding of a file does not fail a constant and a bit-identical run passes
every signal.
"""

from __future__ import annotations

from dataclasses import dataclass
from fnmatch import fnmatchcase

import numpy as np

from .errors import InvalidInput

DEFAULT_REL = 1e-6
DEFAULT_FLOOR = 1e-12
_KEYS = ("abs", "rel", "time")


@dataclass(frozen=True)
class Tolerance:
    abs: float = 0.0  # in the signal's unit
    rel: float = 0.0  # a fraction of the reference's magnitude at each point
    time: float = 0.0  # s
    given: bool = True  # False: the default from the signal's own scale

    def as_dict(self) -> dict:
        return {"abs": self.abs, "rel": self.rel, "time_s": self.time, "given": self.given}

    @classmethod
    def of(cls, d: dict) -> "Tolerance":
        """The tolerance as_dict wrote (a verdict's, in comparison.json)."""
        return cls(d["abs"], d["rel"], d["time_s"], d["given"])


def parse_tolerances(items, origin: str = "--tol") -> list[tuple[str, Tolerance]]:
    """[(glob, Tolerance)] of items "GLOB=abs:1e-3,rel:0.01,time:0.05" (any of the three, in any order);
    a later item that names a signal wins over an earlier one. InvalidInput names the item at fault."""
    out = []
    for item in items or []:
        pattern, sep, spec = str(item).partition("=")
        if not sep or not pattern.strip() or not spec.strip():
            raise InvalidInput(f"{origin} {item!r}: expected GLOB=abs:X,rel:Y,time:Z (e.g. 'vehicle.alpha=abs:1e-4')")
        values: dict = {}
        for part in spec.split(","):
            key, colon, num = part.strip().partition(":")
            if not colon or key not in _KEYS:
                raise InvalidInput(f"{origin} {item!r}: {part.strip()!r} is not abs:X, rel:Y or time:Z")
            if key in values:
                raise InvalidInput(f"{origin} {item!r}: {key} is given twice")
            try:
                x = float(num)
            except ValueError:
                raise InvalidInput(f"{origin} {item!r}: {key}:{num} is not a number") from None
            if not np.isfinite(x) or x < 0:
                raise InvalidInput(f"{origin} {item!r}: {key}:{num} must be a finite number of 0 or more")
            values[key] = x
        out.append((pattern.strip(), Tolerance(**values)))
    return out


def tolerance_for(name: str, reference: np.ndarray, rules: list) -> Tolerance:
    """The tolerance of one signal: the last rule whose glob matches it, else the default of its scale."""
    for pattern, tol in reversed(rules or []):
        if fnmatchcase(name, pattern):
            return tol
    finite = reference[np.isfinite(reference)]
    scale = float(np.max(np.abs(finite))) if finite.size else 0.0
    return Tolerance(abs=max(DEFAULT_REL * scale, DEFAULT_FLOOR), given=False)


def band(t: np.ndarray, reference: np.ndarray, tol: Tolerance) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper edges of the reference's tolerance band at the points t."""
    width = np.maximum(tol.abs, tol.rel * np.abs(reference))
    lo, hi = reference - width, reference + width
    if tol.time > 0 and len(t) > 1:
        # the extremes over [t - tt, t + tt]: a window of points around each (the grid need not be even)
        left = np.searchsorted(t, t - tol.time - 1e-12, side="left")
        right = np.searchsorted(t, t + tol.time + 1e-12, side="right")
        lo = np.array([lo[i:j].min() for i, j in zip(left, right)])
        hi = np.array([hi[i:j].max() for i, j in zip(left, right)])
    return lo, hi


def verdict(t: np.ndarray, reference: np.ndarray, other: np.ndarray, tol: Tolerance) -> dict:
    """pass, and where the run is furthest outside the band: the excess (in the signal's unit, 0 inside)
    and its ratio to the band's half-width there."""
    lo, hi = band(t, reference, tol)
    with np.errstate(invalid="ignore"):
        below, above = lo - other, other - hi
    excess = np.maximum(np.maximum(below, above), 0.0)
    nan = np.isnan(reference) ^ np.isnan(other)
    excess[nan] = np.inf
    excess[np.isnan(excess)] = 0.0  # NaN in both: equal
    k = int(np.argmax(excess)) if len(excess) else 0
    half = 0.5 * (hi - lo)
    worst = float(excess[k]) if len(excess) else 0.0
    return {"pass": bool(worst == 0.0), "tolerance": tol.as_dict(), "max_excess": worst,
            "t_max_excess_s": float(t[k]) if len(t) else None,
            "points_outside": int(np.count_nonzero(excess > 0)),
            "excess_of_tolerance": (worst / float(half[k]) if worst and np.isfinite(worst) and half[k] > 0
                                    else (float("inf") if worst else 0.0))}
