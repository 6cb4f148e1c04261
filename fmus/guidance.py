"""The ascent-guidance FMU."""

from aresi_cosim.components.guidance.ascent import AscentGuidance

from aresi_cosim.fmus.base import AresiSlave


class GuidanceFMU(AresiSlave):
    model_class = AscentGuidance
    fmu_name = "AresiGuidance"
    fmu_description = AscentGuidance.interface.description
