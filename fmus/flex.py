"""The flex-mode and sensor FMU."""

from aresi_cosim.components.flex.sensors import FlexSensors

from aresi_cosim.fmus.base import AresiSlave


class FlexFMU(AresiSlave):
    model_class = FlexSensors
    fmu_name = "AresiFlex"
    fmu_description = FlexSensors.interface.description
