"""The ascent-guidance FMU."""

from components.guidance.ascent import AscentGuidance

from fmus.base import AresiSlave


class GuidanceFMU(AresiSlave):
    model_class = AscentGuidance
    fmu_name = "AresiGuidance"
    fmu_description = AscentGuidance.interface.description
