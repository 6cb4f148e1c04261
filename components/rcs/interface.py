"""The RCS role's interface, declared once."""

from ..common.interface import Interface, Var

RCS = Interface(
    role="rcs",
    description="Roll control system: delivers a roll torque about body x from the controller's command.",
    variables=(
        Var("T_max", "parameter", "ft*lbf", 60_000.0, "Largest roll torque the RCS delivers (assumption: "
            "two thrusters of ~3,300 lbf at a 9 ft arm; the reference gives no value); tunable, so an event "
            "can fail the RCS mid-flight", min=0.0, variability="tunable"),
        Var("T_rcs_cmd", "input", "ft*lbf", 0.0, "Roll torque command"),
        Var("T_disturbance", "input", "ft*lbf", 0.0, "External roll disturbance torque, added to the output",
            recorded=True),
        Var("T_rcs", "output", "ft*lbf", 0.0, "Roll torque on the vehicle (RCS plus disturbance)",
            depends_on=("T_rcs_cmd", "T_disturbance")),
    ),
)
