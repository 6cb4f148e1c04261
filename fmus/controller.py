"""The flight-controller FMU (baseline laws with the NMP filters)."""

from aresi_cosim.components.controller.baseline import BaselineController

from aresi_cosim.fmus.base import AresiSlave


class ControllerFMU(AresiSlave):
    model_class = BaselineController
    fmu_name = "AresiController"
    fmu_description = BaselineController.interface.description
