"""The dissertation's studies on the system: operating points and linear models, mu, the roll-drift
onset, the axisymmetric body's flights, the vehicle's facts, and the validation against the reference."""
