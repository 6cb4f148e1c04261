"""Vehicle dynamics role: rigid 6-DOF of the Ares-I first stage and its environment.

One module per physical effect (earth, atmosphere, wind, aerodynamics,
propulsion, mass_properties, tvc), composed by `dynamics.VehicleDynamics`.
"""
