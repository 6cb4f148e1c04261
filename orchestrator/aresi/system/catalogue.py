"""The Ares-I component catalogue, declared once: the five roles and the wrapper class that fills each;
the model class and the FMU's name are the wrapper's own (the FMUs built from them are in builds.py).

The instance names of the system are the role names."""

from __future__ import annotations

from aresi_cosim.fmus.build import FmuSpec

# The nominal ascent: first-stage flight to 120 s, communicated every 0.01 s. Every default of the
# application (scenarios, the FMUs' DefaultExperiment, the system FMU, the benchmark) is these.
NOMINAL_STEP_S = 0.01
NOMINAL_STOP_S = 120.0

ROLES = ("vehicle", "guidance", "controller", "rcs", "flex")

# role -> the wrapper class that fills it; each wrapper declares its model class and FMU name
_WRAPPER_OF = {
    "vehicle": "aresi_cosim.fmus.vehicle:VehicleFMU",
    "guidance": "aresi_cosim.fmus.guidance:GuidanceFMU",
    "controller": "aresi_cosim.fmus.controller:ControllerFMU",
    "rcs": "aresi_cosim.fmus.rcs:RcsFMU",
    "flex": "aresi_cosim.fmus.flex:FlexFMU",
}


def wrapper_class(role: str):
    return FmuSpec(_WRAPPER_OF[role]).wrapper_class()


# role -> (wrapper class, FMU name); the FMU is fmus/<name>.fmu after `python build_fmus.py`
WRAPPERS = {role: (path, wrapper_class(role).fmu_name) for role, path in _WRAPPER_OF.items()}

# role -> the model class of its wrapper
MODEL_CLASSES = {role: wrapper_class(role).model_class for role in ROLES}
