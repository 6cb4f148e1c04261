"""The vehicle-dynamics FMU."""

from aresi_cosim.components.vehicle.dynamics import VehicleDynamics

from aresi_cosim.fmus.base import AresiSlave


class VehicleFMU(AresiSlave):
    model_class = VehicleDynamics
    fmu_name = "AresiVehicle"
    fmu_description = VehicleDynamics.interface.description
