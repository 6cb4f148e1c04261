"""The Ares-I wiring between the roles, and what a replacement FMU must offer to fill a role.

The controller reads the flex/sensor role's measurements, never the vehicle's truth; with
`flex.modes_enabled = 0` those are the truth (ideal sensors, the rigid vehicle)."""

from __future__ import annotations

from aresi_cosim.components.common.units import si_signature

from ...cosim.units import UnitDef, conversion
from ...cosim.wiring import Connection, Wiring, WiringError
from .catalogue import MODEL_CLASSES

def _c(src, sv, dst, dv):
    return Connection(src, sv, dst, dv)


def aresi_wiring() -> Wiring:
    conns = []
    for n in ("r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y", "v_eci_z", "q1", "q2", "q3", "q4"):
        conns.append(_c("vehicle", n, "guidance", n))
    for n in ("F_rkt_x", "F_rkt_y", "F_rkt_z", "q1", "q2", "q3", "q4", "p", "q", "r"):
        conns.append(_c("vehicle", n, "flex", n))
    for k in (1, 2, 3, 4):
        conns.append(_c("flex", f"q{k}m", "controller", f"q{k}m"))
        conns.append(_c("guidance", f"q{k}c", "controller", f"q{k}c"))
    for v in ("pm", "qm", "rm"):
        conns.append(_c("flex", v, "controller", v))
    conns += [
        _c("controller", "delta_y_cmd", "vehicle", "delta_y_cmd"),
        _c("controller", "delta_z_cmd", "vehicle", "delta_z_cmd"),
        _c("controller", "T_rcs_cmd", "rcs", "T_rcs_cmd"),
        _c("rcs", "T_rcs", "vehicle", "T_rcs"),
    ]
    return Wiring(conns, held_inputs={("rcs", "T_disturbance"): 0.0})


# Connections made only when both ends have the variables: a replacement controller without air
# data still fills the role (role_requirements does not ask for them).
OPTIONAL_CONNECTIONS = (("vehicle", "alpha", "controller", "alpha_m"), ("vehicle", "beta", "controller", "beta_m"),
                        ("vehicle", "v_rel", "controller", "v_rel_m"))


def aresi_wiring_for(has) -> Wiring:
    """The wiring with the optional connections whose ends exist; has(instance, variable) -> bool."""
    w = aresi_wiring()
    w.connections += [_c(*c) for c in OPTIONAL_CONNECTIONS if has(c[0], c[1]) and has(c[2], c[3])]
    return w


def role_requirements(role: str) -> dict:
    """The variables the Ares-I system needs of a role: {name: (causality, unit)}, from the
    connections and held inputs of the wiring and the role's declared interface."""
    itf = MODEL_CLASSES[role].interface
    w = aresi_wiring()
    names = {c.src_var for c in w.connections if c.src == role} | {c.dst_var for c in w.connections if c.dst == role}
    names |= {v for (i, v) in w.held_inputs if i == role}
    return {n: (itf.by_name[n].causality, itf.by_name[n].unit) for n in sorted(names)}


def check_role(slave, role: str) -> None:
    """Refuse a replacement FMU that cannot fill the role; one message names every mismatch."""
    problems = []
    for name, (caus, unit) in role_requirements(role).items():
        if name not in slave.vr:
            problems.append(f"no variable {name!r} ({caus}, {unit})")
            continue
        have = slave.causality.get(name)
        if have != caus:
            problems.append(f"{name!r} is {have}, the role needs {caus}")
            continue
        u = slave.units.get(name)
        want = UnitDef(unit, *si_signature(unit))
        got = (slave.unit_defs or {}).get(u) if u else None
        if u and got is None:
            got = UnitDef(u, None)
        try:
            conversion(got, want, name)
        except WiringError:
            problems.append(f"{name!r} has unit {u!r}, the role needs {unit!r}")
    if problems:
        raise WiringError(f"{getattr(slave, 'path', slave.name)} cannot be the {role}: " + "; ".join(problems))
