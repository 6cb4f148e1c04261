"""The vehicle-dynamics FMU."""

from components.vehicle.dynamics import VehicleDynamics

from fmus.base import AresiSlave


class VehicleFMU(AresiSlave):
    model_class = VehicleDynamics
    fmu_name = "AresiVehicle"
    fmu_description = VehicleDynamics.interface.description
