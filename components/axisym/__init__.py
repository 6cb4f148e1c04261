"""The axisymmetric rigid body with two control torques (chapters 4.3.3 and 5): a plant that the
flight-controller component can be driven against in place of the vehicle."""
