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


_FT, _LBF = 0.3048, 4.4482216152605
_E = {b: k for k, b in enumerate(BASE)}


def _u(name: str, factor: float = 1.0, offset: float = 0.0, **exps: int) -> UnitDef:
    v = [0] * len(BASE)
    for b, e in exps.items():
        v[_E[b]] = e
    return UnitDef(name, tuple(v), factor, offset)


# Units a user may write beside a value (270deg, {"value": 270, "unit": "deg"}) when the FMU's own
# UnitDefinitions do not define them; an FMU's definition of a name comes first.
COMMON_UNITS: dict[str, UnitDef] = {u.name: u for u in (
    _u("rad", rad=1), _u("deg", 3.141592653589793 / 180.0, rad=1),
    _u("rad/s", rad=1, s=-1), _u("deg/s", 3.141592653589793 / 180.0, rad=1, s=-1),
    _u("s", s=1), _u("min", 60.0, s=1), _u("h", 3600.0, s=1),
    _u("m", m=1), _u("km", 1000.0, m=1), _u("ft", _FT, m=1), _u("kft", 1000.0 * _FT, m=1),
    _u("m/s", m=1, s=-1), _u("ft/s", _FT, m=1, s=-1), _u("m/s2", m=1, s=-2), _u("ft/s2", _FT, m=1, s=-2),
    _u("kg", kg=1), _u("lb", 0.45359237, kg=1), _u("slug", 14.593902937206364, kg=1),
    _u("N", kg=1, m=1, s=-2), _u("kN", 1000.0, kg=1, m=1, s=-2), _u("lbf", _LBF, kg=1, m=1, s=-2),
    _u("N*m", kg=1, m=2, s=-2), _u("ft*lbf", _LBF * _FT, kg=1, m=2, s=-2),
    _u("Pa", kg=1, m=-1, s=-2), _u("psf", _LBF / _FT ** 2, kg=1, m=-1, s=-2),
    _u("K", K=1), _u("degC", 1.0, 273.15, K=1),
)}


def unit_defs_from_model_description(md) -> dict[str, UnitDef]:
    out = {}
    for u in md.unitDefinitions or []:
        b = u.baseUnit
        if b is None:
            out[u.name] = UnitDef(u.name, None)
        else:
            out[u.name] = UnitDef(u.name, tuple(int(getattr(b, k)) for k in BASE), float(b.factor), float(b.offset))
    return out


def conversion(src: UnitDef | None, dst: UnitDef | None, where: str, relative: bool = False) -> tuple[float, float]:
    """(k, b) with value_dst = k * value_src + b; WiringError naming `where` if incompatible. A relative
    quantity (a difference: FMI's relativeQuantity) converts by the factors alone, without offsets."""
    if src is None or dst is None or src.name == dst.name:
        return 1.0, 0.0
    if src.exponents is None or dst.exponents is None:
        raise WiringError(f"{where}: units {src.name!r} and {dst.name!r} differ and one has no base-unit "
                          "definition to convert by")
    if src.exponents != dst.exponents:
        raise WiringError(f"{where}: incompatible units {src.describe()} and {dst.describe()}")
    k = src.factor / dst.factor
    return k, 0.0 if relative else (src.offset - dst.offset) / dst.factor
