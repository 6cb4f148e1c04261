"""The roll-control-system FMU."""

from aresi_cosim.components.rcs.ideal import IdealRCS

from aresi_cosim.fmus.base import AresiSlave


class RcsFMU(AresiSlave):
    model_class = IdealRCS
    fmu_name = "AresiRCS"
    fmu_description = IdealRCS.interface.description
