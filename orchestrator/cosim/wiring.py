"""System wiring: instances, connections, and the step order derived from output dependencies."""

from __future__ import annotations

from dataclasses import dataclass, field

from .fmi_types import FLOAT_BITS, INT_RANGES
from .errors import InvalidInput


class WiringError(InvalidInput):
    """A set-up error found before step 0; the message names the instance and variable."""


@dataclass(frozen=True)
class Connection:
    src: str
    src_var: str
    dst: str
    dst_var: str
    factor: float = 1.0
    offset: float = 0.0
    convert_units: bool = True  # SSP's suppressUnitConversion="true" is False here

    def __str__(self):
        return f"{self.src}.{self.src_var} -> {self.dst}.{self.dst_var}"


# FMI 2.0 connects a variable to one of a type that holds every value it can take: a Real to a
# Real; an Integer or an Enumeration to an Integer or a Real; an Enumeration to an Enumeration of
# the same declared type; a Boolean to a Boolean; a String to a String; FMI 3.0's Binary to a Binary.
# Anything else would be truncated (2.379 -> 2) or cast (3 -> true) silently.
CONNECTABLE = {"Real": {"Real"}, "Integer": {"Integer", "Real"}, "Enumeration": {"Integer", "Real", "Enumeration"},
               "Boolean": {"Boolean"}, "String": {"String"}, "Binary": {"Binary"}}


def check_types(c: Connection, interfaces: dict) -> None:
    """Refuse a connection between types FMI does not connect, and a linear transformation or a unit
    conversion anywhere but between Reals."""
    types_a = getattr(interfaces[c.src], "types", None)
    types_b = getattr(interfaces[c.dst], "types", None)
    if types_a is None or types_b is None:
        return
    a, b = types_a.get(c.src_var, "Real"), types_b.get(c.dst_var, "Real")
    if b not in CONNECTABLE.get(a, set()):
        raise WiringError(f"connection {c}: {_a(a)} output cannot feed {_a(b)} input (FMI connects a Real to a "
                          "Real, an Integer or Enumeration to an Integer or Real, a Boolean to a Boolean, a String "
                          "to a String, a Binary to a Binary)")
    narrow = _narrowing(interfaces[c.src], c.src_var, a, interfaces[c.dst], c.dst_var, b)
    if narrow:
        raise WiringError(f"connection {c}: {narrow}")
    if a == b == "Enumeration":
        ea = getattr(interfaces[c.src], "enumerations", {}).get(c.src_var)
        eb = getattr(interfaces[c.dst], "enumerations", {}).get(c.dst_var)
        if ea and eb and ea != eb:
            raise WiringError(f"connection {c}: the Enumeration {ea!r} cannot feed the Enumeration {eb!r}")
    if (c.factor != 1.0 or c.offset != 0.0) and not (a == b == "Real"):
        raise WiringError(f"connection {c}: a linear transformation (factor {c.factor:g}, offset {c.offset:g}) "
                          f"applies between Reals only, not from {_a(a)} to {_a(b)}")




def _fmi_type(itf, var: str, kind: str) -> str:
    """A variable's own FMI type: an FMI 3.0 one's, else what its FMI 2.0 kind is (Integer an Int32,
    Enumeration an Int32 too, Real a Float64)."""
    own = (getattr(itf, "fmi_types", None) or {}).get(var)
    if own:
        return "Int64" if own == "Enumeration" else own
    return {"Integer": "Int32", "Enumeration": "Int32", "Real": "Float64"}.get(kind, kind)


def _narrowing(src_itf, src_var, a, dst_itf, dst_var, b) -> str | None:
    """Why a connection would lose values (an Int64 into an Int32, a Float64 into a Float32), or None:
    a value crosses unchanged or is refused, never cut. An Enumeration's values are its items."""
    if a == "Enumeration":
        return None
    ta, tb = _fmi_type(src_itf, src_var, a), _fmi_type(dst_itf, dst_var, b)
    if ta in INT_RANGES and tb in INT_RANGES:
        (la, ha), (lb, hb) = INT_RANGES[ta], INT_RANGES[tb]
        if la < lb or ha > hb:
            return f"an {ta} output cannot feed an {tb} input: its values do not all fit"
    if ta in FLOAT_BITS and tb in FLOAT_BITS and FLOAT_BITS[ta] > FLOAT_BITS[tb]:
        return f"a {ta} output cannot feed a {tb} input: it would be rounded"
    if ta in INT_RANGES and tb in FLOAT_BITS:
        lo, hi = INT_RANGES[ta]
        if max(-lo, hi) > 2 ** (24 if tb == "Float32" else 53):
            return f"an {ta} output cannot feed a {tb} input: its values do not all convert exactly"
    return None


def _a(word: str) -> str:
    return f"{'an' if word[0] in 'AEIOU' else 'a'} {word}"


@dataclass
class Wiring:
    connections: list[Connection]
    # inputs deliberately left unconnected, held at these values
    held_inputs: dict[tuple[str, str], float] = field(default_factory=dict)
    # (instance, input) -> where its held value came from, as the user wrote it (for messages)
    origins: dict[tuple[str, str], str] = field(default_factory=dict)


def check_wiring(wiring: Wiring, interfaces: dict) -> None:
    """Refuse unknown instances/variables, wrong causalities, double and missing connections.

    interfaces: instance -> object with .inputs and .outputs (lists of names).
    """
    seen: dict[tuple[str, str], Connection] = {}
    for c in wiring.connections:
        for inst, var, caus in ((c.src, c.src_var, "outputs"), (c.dst, c.dst_var, "inputs")):
            if inst not in interfaces:
                raise WiringError(f"connection {c}: unknown instance {inst!r}")
            if var not in getattr(interfaces[inst], caus):
                raise WiringError(f"connection {c}: {inst} has no {caus[:-1]} named {var!r}")
        check_types(c, interfaces)
        key = (c.dst, c.dst_var)
        if key in seen:
            raise WiringError(f"input {c.dst}.{c.dst_var} is connected twice: from {seen[key]} and {c}")
        if key in wiring.held_inputs:
            raise WiringError(f"input {c.dst}.{c.dst_var} is both connected and held")
        seen[key] = c
    for inst, itf in interfaces.items():
        for var in itf.inputs:
            if (inst, var) not in seen and (inst, var) not in wiring.held_inputs:
                raise WiringError(f"input {inst}.{var} is not connected")


def step_order(wiring: Wiring, interfaces: dict, warnings: list | None = None) -> list[str]:
    """Instances ordered so that every direct-feedthrough consumer follows its source.

    An edge src -> dst counts when some output of dst depends directly on the
    connected input. A cycle of declared dependencies is an algebraic loop: refused.
    An FMU that declares no dependencies for an output is, by FMI 2.0, assumed to feed all
    inputs through; a cycle that exists only through such assumed edges is broken by
    dropping them (a one-step delay, as most masters do) and reported in `warnings`.
    """
    try:
        return _order(wiring, interfaces, assumed=True)
    except WiringError as exc:
        if not any(getattr(i, "assumed_feedthrough", None) for i in interfaces.values()):
            raise
        order = _order(wiring, interfaces, assumed=False)  # raises if declared edges alone form a loop
        if warnings is not None:
            warnings.append(f"{exc}; the loop runs through outputs without declared dependencies, so those "
                            "are treated as not feeding through (a one-step delay)")
        return order


def _order(wiring: Wiring, interfaces: dict, assumed: bool) -> list[str]:
    names = list(interfaces)
    deps: dict[str, set[str]] = {n: set() for n in names}
    for c in wiring.connections:
        itf = interfaces[c.dst]
        ft = itf.feedthrough_inputs if assumed else \
            set(itf.feedthrough_inputs) - set(getattr(itf, "assumed_feedthrough", ()) or ())
        if c.dst_var in ft:
            deps[c.dst].add(c.src)
    order: list[str] = []
    state = {n: 0 for n in names}  # 0 new, 1 on stack, 2 done

    def visit(n, path):
        if state[n] == 2:
            return
        if state[n] == 1:
            cyc = path[path.index(n):] + [n]
            raise WiringError("algebraic loop through direct feedthrough: " + " -> ".join(cyc))
        state[n] = 1
        for m in sorted(deps[n]):
            visit(m, path + [n])
        state[n] = 2
        order.append(n)

    for n in names:
        visit(n, [])
    return order
