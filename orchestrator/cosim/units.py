"""Unit conversion on connections, from the units the FMUs themselves declare.

An FMU's UnitDefinitions give each unit as SI base-unit exponents with a factor and
offset (value_SI = factor * value + offset). A connection between two declared units
with the same exponents is converted; different exponents are refused. A unit declared
without base units is compared by name only. A side with no unit is passed through
unchanged (the FMU makes no claim to check).
"""

from __future__ import annotations

from dataclasses import dataclass

from .wiring import WiringError

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class UnitDef:
    name: str
    exponents: tuple[int, ...] | None  # None: declared without base units
    factor: float = 1.0
    offset: float = 0.0

    def describe(self) -> str:
        if self.exponents is None:
            return repr(self.name)
        dims = " ".join(f"{b}^{e}" for b, e in zip(BASE, self.exponents) if e) or "dimensionless"
        return f"{self.name!r} ({dims})"


def unit_defs_from_model_description(md) -> dict[str, UnitDef]:
    out = {}
    for u in md.unitDefinitions or []:
        b = u.baseUnit
        if b is None:
            out[u.name] = UnitDef(u.name, None)
        else:
            out[u.name] = UnitDef(u.name, tuple(int(getattr(b, k)) for k in BASE), float(b.factor), float(b.offset))
    return out


def conversion(src: UnitDef | None, dst: UnitDef | None, where: str) -> tuple[float, float]:
    """(k, b) with value_dst = k * value_src + b; WiringError naming `where` if incompatible."""
    if src is None or dst is None or src.name == dst.name:
        return 1.0, 0.0
    if src.exponents is None or dst.exponents is None:
        raise WiringError(f"{where}: units {src.name!r} and {dst.name!r} differ and one has no base-unit "
                          "definition to convert by")
    if src.exponents != dst.exponents:
        raise WiringError(f"{where}: incompatible units {src.describe()} and {dst.describe()}")
    k = src.factor / dst.factor
    return k, (src.offset - dst.offset) / dst.factor
