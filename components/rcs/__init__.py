"""Roll-control-system role. `ideal` delivers the commanded torque up to a limit; `thrusters` is the
pulsed-thruster hardware model (interface_hw)."""
