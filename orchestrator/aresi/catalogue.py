"""The Ares-I component catalogue, declared once: the five roles, the wrapper class and model class
that fill each, and the FMUs built from them (the role FMUs and the parts to swap in).

The instance names of the system are the role names."""

from __future__ import annotations

from components.controller.baseline import BaselineController
from components.flex.sensors import FlexSensors
from components.guidance.ascent import AscentGuidance
from components.rcs.ideal import IdealRCS
from components.vehicle.dynamics import VehicleDynamics
from fmus import build as fmu_build
from fmus.build import FmuSpec

# The nominal ascent: first-stage flight to 120 s, communicated every 0.01 s. Every default of the
# application (scenarios, the FMUs' DefaultExperiment, the system FMU, the benchmark) is these.
NOMINAL_STEP_S = 0.01
NOMINAL_STOP_S = 120.0

ROLES = ("vehicle", "guidance", "controller", "rcs", "flex")

# role -> (wrapper class, FMU name); the FMU is fmus/<name>.fmu after `python build_fmus.py`
WRAPPERS = {
    "vehicle": ("fmus.vehicle:VehicleFMU", "AresiVehicle"),
    "guidance": ("fmus.guidance:GuidanceFMU", "AresiGuidance"),
    "controller": ("fmus.controller:ControllerFMU", "AresiController"),
    "rcs": ("fmus.rcs:RcsFMU", "AresiRCS"),
    "flex": ("fmus.flex:FlexFMU", "AresiFlex"),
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


def fmu_specs() -> list[FmuSpec]:
    """Every FMU the build makes: the role FMUs, then the parts to swap in."""
    nominal = {"default_stop_time": NOMINAL_STOP_S, "default_step": NOMINAL_STEP_S}
    return [
        *(FmuSpec(WRAPPERS[role][0], **nominal) for role in ROLES),
        # Parts to swap in. A user sees each as a distinct part, though each is a role FMU with
        # other defaults: the controller that tolerates uncontrolled roll (4.22-4.28, the
        # dissertation's recommendation), the pulsed-thruster RCS hardware, and that hardware at a
        # quarter of its authority.
        FmuSpec("fmus.controller:ControllerFMU", name="AresiRollDriftController", defaults={"mode": 1}, **nominal,
                description="Flight controller for flight without roll control: the commanded quaternion is "
                            "recomputed with the actual roll angle (4.22-4.28); NMP filters on."),
        FmuSpec("fmus.rcs_pulsed:RcsPulsedFMU", **nominal),
        FmuSpec("fmus.rcs_pulsed:RcsPulsedFMU", name="AresiRCSDegraded", defaults={"authority": 0.25}, **nominal,
                description="Pulsed-thruster roll control system degraded to 25 % of its thrust."),
    ]


def fmus_ready(fmu_dir=None, names=None, quiet: bool = False):
    """The folder of the Ares-I FMUs, with those of `names` (all if None) that are missing or were
    built from other sources built now (fmus.build.fmus_ready)."""
    return fmu_build.fmus_ready(fmu_specs(), fmu_dir, names, quiet)
