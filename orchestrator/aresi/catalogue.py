"""The Ares-I component catalogue, declared once: the five roles and the wrapper class and model
class that fill each (the FMUs built from them are in builds.py).

The instance names of the system are the role names."""

from __future__ import annotations

from aresi_cosim.components.controller.baseline import BaselineController
from aresi_cosim.components.flex.sensors import FlexSensors
from aresi_cosim.components.guidance.ascent import AscentGuidance
from aresi_cosim.components.rcs.ideal import IdealRCS
from aresi_cosim.components.vehicle.dynamics import VehicleDynamics
from aresi_cosim.fmus.build import FmuSpec

# The nominal ascent: first-stage flight to 120 s, communicated every 0.01 s. Every default of the
# application (scenarios, the FMUs' DefaultExperiment, the system FMU, the benchmark) is these.
NOMINAL_STEP_S = 0.01
NOMINAL_STOP_S = 120.0

ROLES = ("vehicle", "guidance", "controller", "rcs", "flex")

# role -> (wrapper class, FMU name); the FMU is fmus/<name>.fmu after `python build_fmus.py`
WRAPPERS = {
    "vehicle": ("aresi_cosim.fmus.vehicle:VehicleFMU", "AresiVehicle"),
    "guidance": ("aresi_cosim.fmus.guidance:GuidanceFMU", "AresiGuidance"),
    "controller": ("aresi_cosim.fmus.controller:ControllerFMU", "AresiController"),
    "rcs": ("aresi_cosim.fmus.rcs:RcsFMU", "AresiRCS"),
    "flex": ("aresi_cosim.fmus.flex:FlexFMU", "AresiFlex"),
}


def wrapper_class(role: str):
    return FmuSpec(WRAPPERS[role][0]).wrapper_class()


MODEL_CLASSES = {
    "vehicle": VehicleDynamics,
    "guidance": AscentGuidance,
    "controller": BaselineController,
    "rcs": IdealRCS,
    "flex": FlexSensors,
}
