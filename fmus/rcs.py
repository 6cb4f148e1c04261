"""The roll-control-system FMU."""

from components.rcs.ideal import IdealRCS

from fmus.base import AresiSlave


class RcsFMU(AresiSlave):
    model_class = IdealRCS
    fmu_name = "AresiRCS"
    fmu_description = IdealRCS.interface.description
