"""The units that interface variables may declare, as SI base-unit exponents and a factor.

value_SI = factor * value. Exponents over (kg, m, s, A, K, mol, cd, rad), as FMI 2.0's
BaseUnit has them. The FMU model descriptions and the master's unit conversion read this table.
"""

from __future__ import annotations

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

FT = 0.3048
LBF = 4.4482216152605
SLUG = 14.593902937206364

UNITS: dict[str, tuple[dict[str, int], float]] = {
    "1": ({}, 1.0),
    "s": ({"s": 1}, 1.0),
    "1/s": ({"s": -1}, 1.0),
    "1/s2": ({"s": -2}, 1.0),
    "ft": ({"m": 1}, FT),
    "ft/s": ({"m": 1, "s": -1}, FT),
    "ft/s2": ({"m": 1, "s": -2}, FT),
    "rad": ({"rad": 1}, 1.0),
    "rad/s": ({"rad": 1, "s": -1}, 1.0),
    "rad*s": ({"rad": 1, "s": 1}, 1.0),
    "1/rad": ({"rad": -1}, 1.0),
    "lbf": ({"kg": 1, "m": 1, "s": -2}, LBF),
    "ft*lbf": ({"kg": 1, "m": 2, "s": -2}, LBF * FT),
    "ft*lbf/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, LBF * FT),
    "ft*lbf*s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, LBF * FT),
    "slug": ({"kg": 1}, SLUG),
    "lb": ({"kg": 1}, 0.45359237),
    "slug/s": ({"kg": 1, "s": -1}, SLUG),
    "slug*ft2": ({"kg": 1, "m": 2}, SLUG * FT * FT),
    "psf": ({"kg": 1, "m": -1, "s": -2}, LBF / (FT * FT)),
    "lbf*s": ({"kg": 1, "m": 1, "s": -1}, LBF),
}


def si_signature(unit: str) -> tuple[tuple[int, ...], float]:
    """(exponent vector over BASE, factor) of a unit; KeyError names the unknown unit."""
    try:
        exps, factor = UNITS[unit]
    except KeyError:
        raise KeyError(f"unknown unit {unit!r}; known: {', '.join(UNITS)}") from None
    return tuple(exps.get(b, 0) for b in BASE), factor
