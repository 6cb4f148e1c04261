"""The flex-mode and sensor role's interface, declared once."""

from ..common.interface import Interface, Var

_TRUTH = ("F_rkt_x", "F_rkt_y", "F_rkt_z", "q1", "q2", "q3", "q4", "p", "q", "r")
_ATT = ("q1", "q2", "q3", "q4")
_RATE = ("p", "q", "r")

FLEX = Interface(
    role="flex",
    description="Six bending modes driven by the gimballed thrust force at the gimbal point (2.56) and "
                "the instrument-unit measurements with local bending (2.57-2.58): measured attitude "
                "quaternion and body rates, optional seeded sensor noise.",
    variables=tuple(
        [
            Var("modes_enabled", "parameter", "1", 1, "1: bending modes on; 0: ideal sensors (truth passed "
                "through, the rigid vehicle)", min=0, max=1, type="Integer"),
            Var("zeta", "parameter", "1", 0.005, "Modal damping ratio (2.3.5)", min=0.0, max=1.0),
        ]
        + [Var(f"omega_scale_{i}", "parameter", "1", 1.0, f"Frequency multiplier of mode {i} "
               "(for the +-10 % uncertainty studies)", min=0.1, max=10.0) for i in range(1, 7)]
        + [Var(f"rate_psi_scale_{i}", "parameter", "1", 1.0, f"Rate-sensor mode slope of mode {i} relative to "
               "the instrument unit's (1: rate gyros at the IU, 2.58; another value places them elsewhere)")
           for i in range(1, 7)]
        + [
            Var("noise_seed", "parameter", "1", 0, "Seed of the sensor-noise generator", min=0,
                type="Integer"),
            Var("attitude_noise", "parameter", "rad", 0.0, "Standard deviation of the white attitude noise "
                "per axis (0 = none)", min=0.0),
            Var("rate_noise", "parameter", "rad/s", 0.0, "Standard deviation of the white rate noise per axis "
                "(0 = none)", min=0.0),
        ]
        + [Var(f"F_rkt_{a}", "input", "lbf", 0.0, f"Gimballed thrust force, body {a} (2.43)") for a in "xyz"]
        + [Var(f"q{k}", "input", "1", 1.0 if k == 4 else 0.0, f"True attitude quaternion q{k}")
           for k in (1, 2, 3, 4)]
        + [Var(n, "input", "rad/s", 0.0, f"True body rate {n}") for n in _RATE]
        + [Var(f"q{k}m", "output", "1", 1.0 if k == 4 else 0.0, f"Measured attitude quaternion q{k} at the "
               "instrument unit (2.57)", depends_on=_ATT) for k in (1, 2, 3, 4)]
        + [Var(f"{n}m", "output", "rad/s", 0.0, f"Measured body rate {n} (2.58)", depends_on=(n,))
           for n in _RATE]
        + [Var(f"eta_{i}", "output", "1", 0.0, f"Modal displacement of mode {i}") for i in range(1, 7)]
        + [Var(f"eta_dot_{i}", "output", "1/s", 0.0, f"Modal velocity of mode {i}", recorded=False)
           for i in range(1, 7)]
        + [Var(f"theta_b_{a}", "output", "rad", 0.0, f"Bending rotation at the IU about body {a} (Psi eta)")
           for a in "xyz"]
    ),
)
