"""A generic FMI 2.0 co-simulation engine: it runs anyone's co-simulation FMUs wired by an SSP 1.0
system description or by a Wiring, with fixed-step Jacobi or Gauss-Seidel masters, unit checks,
FMI status handling, result sinks and interrupts. It knows FMUs only through their model
descriptions (and, in the in-process backend, pythonfmu-style wrapper classes)."""

from .errors import UserError
from .master import Event, Master
from .simulation import Simulation
from .system import Results, System
from .wiring import Connection, Wiring, WiringError

__all__ = ["Connection", "Event", "Master", "Results", "Simulation", "System", "UserError", "Wiring", "WiringError"]
