"""The nominal Ares-I system at lift-off: what each role's inputs are at t = 0.

The role FMUs declare these as their inputs' start values, so that an FMU run alone with nothing
connected (a host that initializes each FMU on its own) starts from the nominal ascent's lift-off
state, not from zeros: the guidance then takes the launch site and the pad attitude as its lift-off
state. They are computed here from the nominal system's own initialization, never typed in.
"""

from __future__ import annotations

from functools import lru_cache

from aresi_cosim.components.common.units import si_signature

from ...cosim.backends.inprocess import InProcessSlave
from ...cosim.master import Master
from .catalogue import ROLES, wrapper_class
from .roles import aresi_wiring_for
from .scenarios import get_scenario


@lru_cache(maxsize=1)
def liftoff_inputs() -> dict:
    """{role: {input: value}} of the nominal system once it has initialized at t = 0."""
    slaves = {role: InProcessSlave(wrapper_class(role), role, si_signature) for role in ROLES}
    sc = get_scenario("nominal")
    wiring = aresi_wiring_for(lambda i, v: v in slaves[i].vr)
    for (inst, var), value in sc.held.items():
        wiring.held_inputs[(inst, var)] = value
    for role, values in sc.parameters.items():
        slaves[role].set(list(values), list(values.values()))
    Master(slaves, wiring).initialize(0.0)
    out = {}
    for role, s in slaves.items():
        names = list(s.inputs)
        values = s.get(names) if names else []
        out[role] = {n: (int(v) if s.types[n] == "Integer" else float(v)) for n, v in zip(names, values)}
        s.close()
    return out
