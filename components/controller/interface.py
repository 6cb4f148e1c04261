"""The flight-controller role's interface, declared once."""

import math

from ..common.interface import Interface, Var
from .filters import F1 as _F1, F3 as _F3

_MEAS = ("q1m", "q2m", "q3m", "q4m", "pm", "qm", "rm")
_CMD = ("q1c", "q2c", "q3c", "q4c")
_ALL = _MEAS + _CMD
_AIR = ("alpha_m", "beta_m", "v_rel_m")  # air data for the angle-of-attack feedback option (3.16)

CONTROLLER = Interface(
    role="controller",
    description="Baseline ascent flight controller: attitude-error quaternion (2.46) and the PD laws "
                "2.47a-c with an integral in pitch, the NMP bending filters 3.42-3.43 in pitch and yaw, "
                "gimbal limits and anti-windup.",
    variables=tuple(
        [
            Var("Kpx", "parameter", "ft*lbf/rad", 2.5e6, "Roll proportional gain (2.47a)", min=0.0),
            Var("Kdx", "parameter", "ft*lbf*s/rad", 3.0e6, "Roll derivative gain (2.47a)", min=0.0),
            Var("Kpy", "parameter", "1", 1.3484, "Pitch proportional gain, rad of gimbal per rad (Table 4.1)",
                min=0.0),
            Var("Kiy", "parameter", "1/s", 0.1, "Pitch integral gain (2.47b)", min=0.0),
            Var("Kdy", "parameter", "s", 1.5023, "Pitch derivative gain (Table 4.1)", min=0.0),
            Var("Kpz", "parameter", "1", 1.3484, "Yaw proportional gain (Table 4.1)", min=0.0),
            Var("Kdz", "parameter", "s", 1.5023, "Yaw derivative gain (Table 4.1)", min=0.0),
            Var("gimbal_limit", "parameter", "rad", math.radians(10.0), "Gimbal command limit", min=0.0,
                max=0.5),
            Var("integral_limit", "parameter", "rad*s", 0.5, "Limit of the pitch integral state", min=0.0),
            Var("mode", "parameter", "1", 0, "Pitch/yaw law: 0 baseline (2.47); 1 modified commanded quaternion "
                "(4.22-4.28); 2 gain adjustment with sgn(q4e) (4.30-4.31); 3 modified quaternion feedback "
                "(5.15, lambda_dot = p)", min=0, max=3, type="Integer"),
            Var("gamma", "parameter", "1", 4.0, "Derivative-gain factor of mode 2 (4.30)", min=0.0),
            Var("K_alpha", "parameter", "1", 0.0, "Angle-of-attack feedback K3 of 3.16: rad of gimbal per rad of "
                "alpha (pitch) and of beta (yaw); 0 = none, the baseline", min=0.0),
            Var("alpha_feedback_speed", "parameter", "ft/s", 400.0, "Air speed V0 from which the angle-of-attack "
                "feedback fades in, fully on at 2 V0: near the pad alpha is not defined (about 13 s and 25 s of "
                "the nominal ascent)", min=1.0),
            Var("nmp_filters", "parameter", "1", 1, "1: the NMP bending filters F1 (3.42) and F3 (3.43) in the "
                "pitch and yaw channels; 0: none", min=0, max=1, type="Integer"),
        ]
        # each section k (s^2 + b1 s + b0) / (s^2 + a1 s + a0), 3.42 and 3.43 by default: a redesign (a
        # changed gain needs one, section 4.5.1) sets them; the poles must be stable (a1, a0 > 0)
        + [Var(f"nmp{n}_{c}", "parameter", "1/s" if c in ("b1", "a1") else ("1/s2" if c in ("b0", "a0") else "1"),
               getattr(sec, c), f"{('F1', 'F3')[i]} ({('3.42', '3.43')[i]}): {what}",
               min=1e-9 if c in ("a1", "a0") else None)
           for i, (n, sec) in enumerate(((1, _F1), (3, _F3)))
           for c, what in (("k", "gain k"), ("b1", "numerator s coefficient b1"), ("b0", "numerator constant b0"),
                           ("a1", "denominator s coefficient a1"), ("a0", "denominator constant a0"))]
        + [Var(n, "input", "rad/s" if n.endswith("m") and len(n) == 2 else "1",
               1.0 if n in ("q4m", "q4c") else 0.0,
               ("Measured " if n in _MEAS else "Commanded ") + {
                   "q1m": "attitude quaternion q1", "q2m": "attitude quaternion q2", "q3m": "attitude quaternion q3",
                   "q4m": "attitude quaternion q4 (scalar)", "pm": "roll rate", "qm": "pitch rate", "rm": "yaw rate",
                   "q1c": "attitude quaternion q1c", "q2c": "attitude quaternion q2c",
                   "q3c": "attitude quaternion q3c", "q4c": "attitude quaternion q4c (scalar)"}[n])
           for n in _ALL]
        + [Var("alpha_m", "input", "rad", 0.0, "Measured angle of attack (air data; used only when K_alpha > 0)"),
           Var("beta_m", "input", "rad", 0.0, "Measured sideslip angle (air data; used only when K_alpha > 0)"),
           Var("v_rel_m", "input", "ft/s", 0.0, "Measured air speed (air data; used only when K_alpha > 0)")]
        + [
            Var("delta_y_cmd", "output", "rad", 0.0, "Pitch gimbal command (2.47b, and 3.16 with K_alpha)",
                depends_on=_ALL + _AIR),
            Var("delta_z_cmd", "output", "rad", 0.0, "Yaw gimbal command (2.47c, and 3.16 with K_alpha)",
                depends_on=_ALL + _AIR),
            Var("T_rcs_cmd", "output", "ft*lbf", 0.0, "Roll torque command to the RCS (2.47a)", depends_on=_ALL),
        ]
        + [Var(f"q{k}e", "output", "1", 1.0 if k == 4 else 0.0, f"Attitude-error quaternion q{k}e (2.46)",
               depends_on=_ALL) for k in (1, 2, 3, 4)]
    ),
)
