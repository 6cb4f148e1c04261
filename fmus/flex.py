"""The flex-mode and sensor FMU."""

from components.flex.sensors import FlexSensors

from fmus.base import AresiSlave


class FlexFMU(AresiSlave):
    model_class = FlexSensors
    fmu_name = "AresiFlex"
    fmu_description = FlexSensors.interface.description
