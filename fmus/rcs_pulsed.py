"""The pulsed-thruster RCS FMU (hardware model with failure modes)."""

from aresi_cosim.components.rcs.thrusters import PulsedRCS

from aresi_cosim.fmus.base import AresiSlave


class RcsPulsedFMU(AresiSlave):
    model_class = PulsedRCS
    fmu_name = "AresiRCSPulsed"
    fmu_description = PulsedRCS.interface.description
