"""What the Ares-I system is: its roles and the wrapper filling each, their wiring, the scenarios
that configure it, its lift-off state, and the FMUs built of it."""
