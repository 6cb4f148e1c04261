"""The interface of the RCS hardware model: the RCS role's interface plus hardware parameters.

The role's inputs and outputs (T_rcs_cmd, T_disturbance -> T_rcs) are those of
`interface.RCS`, so the hardware model and the ideal one swap freely.
"""

from ..common.interface import Interface, Var
from .interface import RCS

RCS_HW = Interface(
    role="rcs",
    description="Pulsed roll control system: thrusters with pulse-width modulation, deadband, minimum "
                "impulse bit, propellant use, and failure modes (degraded authority, failed from a time, "
                "a thruster stuck on). An external roll disturbance adds to the delivered torque.",
    variables=tuple(
        [
            Var("thrust_per_thruster", "parameter", "lbf", 3300.0, "Thrust of one thruster (assumption)",
                min=0.0),
            Var("moment_arm", "parameter", "ft", 9.0, "Moment arm of a thruster about the roll axis "
                "(assumption: interstage radius)", min=0.0),
            Var("thrusters_per_direction", "parameter", "1", 2, "Thrusters fired together for one roll "
                "direction (4 in all, as on Ares I-X)", min=1, max=8, type="Integer"),
            Var("pwm_period", "parameter", "s", 0.1, "Pulse-width-modulation period (assumption)", min=1e-3),
            Var("min_on_time", "parameter", "s", 0.02, "Minimum on-time, the minimum impulse bit "
                "(assumption)", min=0.0),
            Var("deadband", "parameter", "ft*lbf", 500.0, "Torque commands of smaller magnitude fire "
                "nothing (assumption)", min=0.0),
            Var("isp", "parameter", "s", 280.0, "Thruster specific impulse (assumption, hypergolic)", min=1.0),
            Var("authority", "parameter", "1", 1.0, "Fraction of the nominal thrust available (degraded "
                "RCS < 1)", min=0.0, max=1.0),
            Var("fail_time", "parameter", "s", 1.0e9, "Time from which every thruster has failed (no torque)"),
            Var("stuck_thruster", "parameter", "1", 0, "A thruster stuck on: +1 positive, -1 negative roll "
                "torque, 0 none", min=-1, max=1, type="Integer"),
            Var("stuck_time", "parameter", "s", 0.0, "Time from which the thruster is stuck on"),
        ]
        + [v for v in RCS.variables if v.causality != "parameter"]
        + [
            Var("propellant", "output", "lb", 0.0, "Propellant used so far", min=0.0),
            Var("failed", "output", "1", 0, "1 once the RCS has failed", type="Integer"),
        ]
    ),
)
