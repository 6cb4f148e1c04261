"""The guidance role's interface, declared once."""

import math

from ..common.interface import Interface, Var

_STATE_INPUTS = ("r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y", "v_eci_z")
_POSITION_INPUTS = _STATE_INPUTS[:3]
_ATTITUDE_INPUTS = ("q1", "q2", "q3", "q4")  # latched at initialization as the liftoff attitude

GUIDANCE = Interface(
    role="guidance",
    description="Commanded attitude for the ISS mission (inclination 51.6 deg): hold the liftoff attitude "
                "for the vertical rise, a combined roll/pitch transition to the launch azimuth, then a "
                "gravity turn along the Earth-relative velocity, in the launch-azimuth plane, to "
                "first-stage burnout.",
    variables=tuple(
        [
            Var("inclination", "parameter", "rad", math.radians(51.6), "Target orbit inclination (ISS)",
                min=0.0, max=math.pi),
            Var("orbit_speed", "parameter", "ft/s", 25_600.0, "Inertial speed at insertion, for the "
                "rotating-Earth launch-azimuth correction", min=1.0),
            Var("launch_azimuth_override", "parameter", "rad", -1.0, "Launch azimuth from north; < 0 computes "
                "it from the inclination", max=2 * math.pi),
            Var("t_vertical", "parameter", "s", 6.0, "End of the vertical rise (tower clear)", min=0.0),
            Var("t_transition", "parameter", "s", 14.0, "Duration of the roll/pitch transition", min=0.1),
            Var("pitch_over", "parameter", "rad", math.radians(7.7065), "Pitch angle from vertical reached at the "
                "end of the transition (the gravity-turn kick)", min=0.0, max=math.radians(60.0)),
            Var("t_blend", "parameter", "s", 6.0, "Blend from the transition attitude into the "
                "velocity-following gravity turn", min=0.01),
            Var("plane_hold", "parameter", "1", 1, "Gravity turn: 1 keeps the pitch plane at the launch azimuth "
                "(fixed in the Earth) with body x along the Earth-relative velocity's part in it; 0 follows the "
                "velocity's own plane (zero sideslip, neutral in heading)", min=0, max=1, type="Integer"),
            Var("min_speed_gravity_turn", "parameter", "ft/s", 50.0, "Below this relative speed the gravity "
                "turn holds the last command", min=0.0),
        ]
        + [Var(n, "input", "ft" if n.startswith("r") else "ft/s", 0.0, f"Vehicle {n} (ECI)") for n in _STATE_INPUTS]
        + [Var(f"q{k}", "input", "1", 1.0 if k == 4 else 0.0, f"Vehicle attitude quaternion q{k} "
               "(latched at initialisation as the liftoff attitude)") for k in (1, 2, 3, 4)]
        + [Var(f"q{k}c", "output", "1", 1.0 if k == 4 else 0.0, f"Commanded attitude quaternion q{k}c",
               depends_on=_STATE_INPUTS, init_depends_on=_ATTITUDE_INPUTS) for k in (1, 2, 3, 4)]
        + [
            Var("phase", "output", "1", 0, "Guidance phase: 0 vertical rise, 1 transition, 2 blend, "
                "3 gravity turn", type="Integer", depends_on=()),
            # the launch site (the liftoff position) fixes the azimuth and the roll of the transition
            Var("launch_azimuth", "output", "rad", 0.0, "Launch azimuth in use, from north toward east",
                depends_on=(), init_depends_on=_POSITION_INPUTS),
            Var("roll_maneuver", "output", "rad", 0.0, "Roll angle of the transition (90 deg - azimuth)",
                depends_on=(), init_depends_on=_POSITION_INPUTS),
        ]
    ),
)
