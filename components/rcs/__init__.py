"""Roll-control-system role. `ideal` delivers the commanded torque up to a limit; the thruster
hardware model comes in its own issue."""
