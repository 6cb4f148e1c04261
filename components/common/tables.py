"""1-D lookup tables with a cached bracket index.

Along a trajectory successive lookups fall in the same or the next interval,
so the table remembers the last interval and walks from there: O(1) per call
instead of a bisection, and no numpy call overhead for a scalar lookup
(np.interp costs ~1 us per scalar call; this costs ~0.3 us).
"""

from __future__ import annotations

import bisect
import csv
import math
from pathlib import Path

import numpy as np


def _bracket(x: list, i: int, n: int, xq: float) -> int:
    """Index i with x[i] <= xq < x[i+1], for x[0] < xq < x[-1]: the cached i, the next one, or a
    bisection (successive lookups along a trajectory fall in the same or the next interval)."""
    if x[i] <= xq < x[i + 1]:
        return i
    if i + 2 <= n and x[i + 1] <= xq < x[i + 2]:
        return i + 1
    return bisect.bisect_right(x, xq) - 1


class Table1D:
    """Piecewise-linear y(x), clamped at both ends (no extrapolation)."""

    __slots__ = ("x", "y", "_i", "_n", "name")

    def __init__(self, x, y, name: str = "table"):
        x = [float(v) for v in x]
        y = [float(v) for v in y]
        if len(x) != len(y) or len(x) < 2:
            raise ValueError(f"{name}: need at least two (x, y) points of equal count")
        if any(b <= a for a, b in zip(x, x[1:])):
            raise ValueError(f"{name}: x must increase strictly")
        if not all(np.isfinite(x)) or not all(np.isfinite(y)):
            raise ValueError(f"{name}: non-finite table value")
        self.x, self.y, self.name = x, y, name
        self._i = 0
        self._n = len(x) - 1

    def __call__(self, xq: float) -> float:
        x = self.x
        if xq <= x[0]:
            return self.y[0]
        if xq != xq:  # NaN: passed on, for the caller's check of its state to name
            return xq
        if xq >= x[-1]:
            return self.y[-1]
        i = self._i = _bracket(x, self._i, self._n, xq)
        x0 = x[i]
        y0 = self.y[i]
        return y0 + (self.y[i + 1] - y0) * (xq - x0) / (x[i + 1] - x0)


class MultiTable:
    """Several y columns on one x grid, looked up together: one bracket search for all of them.
    The vehicle reads nine mass-property and eight aerodynamic columns per derivative evaluation;
    one shared index instead of one per column halved the time of those lookups (`aresi bench`)."""

    __slots__ = ("x", "cols", "_i", "_n", "name")

    def __init__(self, x, cols, name: str = "table"):
        self.x = Table1D(x, x, name=name).x  # validates x
        self.cols = []
        for k, y in enumerate(cols):
            y = [float(v) for v in y]
            if len(y) != len(self.x) or not all(np.isfinite(y)):
                raise ValueError(f"{name}: column {k} has {len(y)} values for {len(self.x)} points or is not finite")
            self.cols.append(y)
        self.name = name
        self._i = 0
        self._n = len(self.x) - 1

    def __call__(self, xq: float) -> list[float]:
        x = self.x
        if xq <= x[0]:
            return [c[0] for c in self.cols]
        if xq != xq:
            return [xq] * len(self.cols)
        if xq >= x[-1]:
            return [c[-1] for c in self.cols]
        i = self._i = _bracket(x, self._i, self._n, xq)
        w = (xq - x[i]) / (x[i + 1] - x[i])
        return [c[i] + (c[i + 1] - c[i]) * w for c in self.cols]


class UniformTable:
    """Several columns tabulated on a uniform grid x0 + k*dx: the index is computed,
    not searched. Used for the atmosphere (3,001 rows)."""

    __slots__ = ("x0", "dx", "n", "cols", "log_cols")

    def __init__(self, x0: float, dx: float, cols: dict[str, np.ndarray], log_cols=()):
        self.x0, self.dx = float(x0), float(dx)
        self.n = len(next(iter(cols.values())))
        # Pressure and density fall exponentially: interpolate their logarithm.
        self.cols = {k: [float(v) for v in (np.log(c) if k in log_cols else c)] for k, c in cols.items()}
        self.log_cols = frozenset(log_cols)

    def index(self, xq: float) -> tuple[int, float]:
        u = (xq - self.x0) / self.dx
        if u <= 0.0:
            return 0, 0.0
        if u != u:
            return 0, u
        i = int(u)
        if i >= self.n - 1:
            return self.n - 2, 1.0
        return i, u - i

    def value(self, col: str, i: int, w: float) -> float:
        c = self.cols[col]
        v = c[i] + (c[i + 1] - c[i]) * w
        return math.exp(v) if col in self.log_cols else v


def read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    """Columns of a CSV file with '#' comment lines and one header row."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    try:
        data = np.array([[float(v) for v in r] for r in body if r])
    except ValueError as exc:
        raise ValueError(f"{path}: non-numeric value ({exc})") from None
    return {name: data[:, k] for k, name in enumerate(header)}
