"""The vehicle-dynamics role's interface, declared once."""

import math

from ..common.interface import Interface, Var, vec

_ic = (-8.7899e4, -1.8385e7, 9.9605e6)  # Table 2.1
_euler = tuple(math.radians(v) for v in (89.9881, -28.6090, -90.2739))  # section 2.2.7
D10 = math.radians(10.0)

VEHICLE = Interface(
    role="vehicle",
    description="Rigid 6-DOF Ares-I first stage in ECI: J2-J4 gravity, 1976 atmosphere, winds, "
                "Mach-dependent aerodynamics, SRB thrust with ambient correction, time-varying mass "
                "properties, TVC gimbal actuator (eqs 2.1-2.45, Appendix A).",
    variables=tuple(
        # --- parameters: initial state (Table 2.1, section 2.2.7) and options
        vec("r0_eci", "xyz", "parameter", "ft", "Initial position in ECI (Table 2.1)", starts=_ic)
        + [Var(f"euler0_{k}", "parameter", "rad", s, f"Initial Euler angle theta{k}, sequence C1<-C2<-C3 (2.2.7)")
           for k, s in zip((1, 2, 3), _euler)]
        + vec("omega0_extra", "pqr", "parameter", "rad/s",
              "Initial body rate added to the Earth rate (for dispersions)")
        + [
            Var("max_substep", "parameter", "s", 0.01, "Largest internal RK4 step; a communication step is cut "
                "into equal sub-steps no longer than this", min=1e-5, max=1.0),
            Var("tvc_limit", "parameter", "rad", D10, "Gimbal position limit (section 2.3.3)", min=1e-4, max=0.5),
            Var("tvc_rate_limit", "parameter", "rad/s", 0.0, "Gimbal rate limit, 0 = none", min=0.0),
            Var("tvc_order", "parameter", "1", 0, "Gimbal actuator model: 0 ideal, 1 first-order lag, "
                "2 second-order", min=0, max=2, type="Integer"),
            Var("tvc_tau", "parameter", "s", 0.05, "First-order actuator time constant", min=1e-4),
            Var("tvc_wn", "parameter", "rad/s", 50.0, "Second-order actuator natural frequency", min=1e-2),
            Var("tvc_zeta", "parameter", "1", 0.7, "Second-order actuator damping ratio", min=1e-3),
            Var("thrust_scale", "parameter", "1", 1.0, "Vacuum-thrust multiplier (Table 3.4 Tc dispersion)",
                min=0.0, max=2.0),
            Var("inertia_scale", "parameter", "1", 1.0, "Inertia-tensor multiplier (Table 3.4 Iy dispersion)",
                min=0.1, max=10.0),
            Var("cn_alpha_scale", "parameter", "1", 1.0, "Normal-force-slope multiplier (Table 3.4)",
                min=0.0, max=5.0),
            Var("cg_shift", "parameter", "ft", 0.0, "Shift of the cg station, positive aft (x_cg dispersion)",
                min=-100.0, max=100.0),
            Var("wind_peak_speed", "parameter", "ft/s", 0.0, "Design wind: peak speed (0 = no wind)", min=0.0),
            Var("wind_peak_altitude", "parameter", "ft", 40_000.0, "Design wind: altitude of the peak", min=0.0),
            Var("wind_shear_thickness", "parameter", "ft", 20_000.0, "Design wind: shear layer below the peak",
                min=1.0),
            Var("wind_decay_thickness", "parameter", "ft", 30_000.0, "Design wind: decay layer above the peak",
                min=1.0),
            Var("wind_surface_speed", "parameter", "ft/s", 0.0, "Design wind: speed at the ground", min=0.0),
            Var("wind_from_azimuth", "parameter", "rad", 3 * math.pi / 2,
                "Design wind: direction it blows from, clockwise from north", min=0.0, max=2 * math.pi),
            Var("gust_speed", "parameter", "ft/s", 0.0, "1-cosine gust amplitude (0 = none)"),
            Var("gust_center_altitude", "parameter", "ft", 40_000.0, "1-cosine gust centre altitude", min=0.0),
            Var("gust_thickness", "parameter", "ft", 2_000.0, "1-cosine gust full width", min=1.0),
            # --- inputs
            Var("delta_y_cmd", "input", "rad", 0.0, "Pitch gimbal command (rotation about body y)"),
            Var("delta_z_cmd", "input", "rad", 0.0, "Yaw gimbal command (rotation about body z)"),
            Var("T_rcs", "input", "ft*lbf", 0.0, "Roll torque delivered by the RCS about body x (2.45)",
                recorded=True),
        ]
        # --- outputs (all from the state: no direct feedthrough)
        + vec("r_eci", "xyz", "output", "ft", "Position of the cg in ECI")
        + vec("v_eci", "xyz", "output", "ft/s", "Inertial velocity in ECI")
        + [Var(f"q{k}", "output", "1", s, f"Attitude quaternion C^(B/I), q{k} (q4 scalar; eq 2.14)")
           for k, s in zip((1, 2, 3, 4), (0.0, 0.0, 0.0, 1.0))]
        + [Var(n, "output", "rad/s", 0.0, f"Body angular rate {n} about body {a}") for n, a in
           (("p", "x"), ("q", "y"), ("r", "z"))]
        + [
            Var("alpha", "output", "rad", 0.0, "Angle of attack (2.28)"),
            Var("beta", "output", "rad", 0.0, "Sideslip angle (2.29)"),
            Var("mach", "output", "1", 0.0, "Mach number (2.26)", min=0.0),
            Var("qbar", "output", "psf", 0.0, "Dynamic pressure (2.27)", min=0.0),
            Var("v_rel", "output", "ft/s", 0.0, "Air-relative speed V_m", min=0.0),
            Var("altitude", "output", "ft", 0.0, "Geodetic altitude (2.35-2.40)"),
            Var("latitude", "output", "rad", 0.0, "Geodetic latitude", recorded=False),
            Var("thrust", "output", "lbf", 0.0, "Delivered thrust T (2.42)", min=0.0),
        ]
        + vec("F_rkt", "xyz", "output", "lbf", "Gimballed thrust force in body axes (2.43)", recorded=False)
        + [
            Var("delta_y", "output", "rad", 0.0, "Actual pitch gimbal angle"),
            Var("delta_z", "output", "rad", 0.0, "Actual yaw gimbal angle"),
            Var("mass", "output", "slug", 0.0, "Vehicle mass", min=0.0),
            Var("cg_x", "output", "ft", 0.0, "cg station aft of the vehicle top (structural frame)"),
            Var("x_cg", "output", "ft", 0.0, "Gimbal-to-cg distance (thrust arm, Table 3.1)"),
            Var("x_cp", "output", "ft", 0.0, "cg-to-centre-of-pressure distance, positive forward (Table 3.1)"),
            Var("Ixx", "output", "slug*ft2", 0.0, "Roll moment of inertia", min=0.0),
            Var("Iyy", "output", "slug*ft2", 0.0, "Pitch moment of inertia", min=0.0),
            Var("Izz", "output", "slug*ft2", 0.0, "Yaw moment of inertia", min=0.0),
            Var("C_N_alpha", "output", "1/rad", 0.0, "Normal-force slope at the current Mach"),
        ]
        + vec("pos_pad", ("up", "east", "north"), "output", "ft",
              "Position in the Earth-fixed launch-pad frame (origin at liftoff)")
    ),
)
