"""Trivial FMUs for the benchmark's floor: each has one Ares-I role's interface (the same variables,
so the same signals are exchanged) and does nothing in do_step. Stepping them by the master
measures what the FMI calls and the master cost without any model (`aresi bench`)."""

from aresi_cosim.components.common.model import Model
from aresi_cosim.components.controller.interface import CONTROLLER
from aresi_cosim.components.flex.interface import FLEX
from aresi_cosim.components.guidance.interface import GUIDANCE
from aresi_cosim.components.rcs.interface import RCS
from aresi_cosim.components.vehicle.interface import VEHICLE

from aresi_cosim.fmus.base import AresiSlave


def _floor(role: str, itf):
    name = f"Floor{role[0].upper()}{role[1:]}"
    model = type(name, (Model,), {"interface": itf, "_initialize": lambda self, t0: None,
                                  "_step": lambda self, t, h: None, "evaluate": lambda self: None,
                                  "check_inputs": lambda self: None})
    return type(f"{name}FMU", (AresiSlave,), {
        "model_class": model, "fmu_name": name, "__module__": __name__,
        "fmu_description": f"Benchmark floor: the {role} role's interface, no model"})


FloorVehicleFMU = _floor("vehicle", VEHICLE)
FloorGuidanceFMU = _floor("guidance", GUIDANCE)
FloorControllerFMU = _floor("controller", CONTROLLER)
FloorRcsFMU = _floor("rcs", RCS)
FloorFlexFMU = _floor("flex", FLEX)

FLOOR = {"vehicle": FloorVehicleFMU, "guidance": FloorGuidanceFMU, "controller": FloorControllerFMU,
         "rcs": FloorRcsFMU, "flex": FloorFlexFMU}
