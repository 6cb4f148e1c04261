"""Trivial FMUs for the benchmark's floor: each has one Ares-I role's interface (the same variables,
so the same signals are exchanged) and does nothing in do_step. Stepping them by the master
measures what the FMI calls and the master cost without any model (`aresi bench`)."""

from components.common.model import Model
from components.controller.interface import CONTROLLER
from components.flex.interface import FLEX
from components.guidance.interface import GUIDANCE
from components.rcs.interface import RCS
from components.vehicle.interface import VEHICLE

from fmus.base import AresiSlave


def _model(name, itf):
    return type(name, (Model,), {"interface": itf, "_initialize": lambda self, t0: None,
                                 "_step": lambda self, t, h: None, "evaluate": lambda self: None,
                                 "check_inputs": lambda self: None})


class FloorVehicleFMU(AresiSlave):
    model_class = _model("FloorVehicle", VEHICLE)
    fmu_name = "FloorVehicle"
    fmu_description = "Benchmark floor: the vehicle role's interface, no model"


class FloorGuidanceFMU(AresiSlave):
    model_class = _model("FloorGuidance", GUIDANCE)
    fmu_name = "FloorGuidance"
    fmu_description = "Benchmark floor: the guidance role's interface, no model"


class FloorControllerFMU(AresiSlave):
    model_class = _model("FloorController", CONTROLLER)
    fmu_name = "FloorController"
    fmu_description = "Benchmark floor: the controller role's interface, no model"


class FloorRcsFMU(AresiSlave):
    model_class = _model("FloorRcs", RCS)
    fmu_name = "FloorRcs"
    fmu_description = "Benchmark floor: the rcs role's interface, no model"


class FloorFlexFMU(AresiSlave):
    model_class = _model("FloorFlex", FLEX)
    fmu_name = "FloorFlex"
    fmu_description = "Benchmark floor: the flex role's interface, no model"


FLOOR = {"vehicle": FloorVehicleFMU, "guidance": FloorGuidanceFMU, "controller": FloorControllerFMU,
         "rcs": FloorRcsFMU, "flex": FloorFlexFMU}
