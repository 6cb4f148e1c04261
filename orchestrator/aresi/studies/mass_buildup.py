"""A mass build-up of the stack over the first-stage burn, from the public figures, beside the cg and
inertia the reference data give at lift-off, at 60 s and at burnout.

The stack is three bodies along the structural x axis (stations aft of the vehicle top, ft):

- the first-stage motor's case and nozzle (inert), a thin cylindrical shell over the motor's span;
- its propellant grain, a hollow cylinder over the same span that burns radially outward, so that
  its cg stays at the span's middle while its bore widens;
- everything forward of the motor (interstage, upper stage and its propellant, crew vehicle, abort
  system), a uniform solid cylinder over the span from the top to the motor.

The motor's span ends at the gimbal station X_g of the nomenclature and is the public motor length
long; its inert mass is the public booster gross weight less the public propellant. The masses of
propellant and of the whole stack are the reference data's own (fitted to Table 3.1), so that the
build-up and the data differ only in where the mass sits. What each figure rests on is in BASIS.
"""

from __future__ import annotations

import math

from aresi_cosim.components.vehicle.reference_data import ReferenceData

from .vehicle_facts import G0, PUBLIC

MOTOR_LENGTH_FT = 154.0  # public-facts.md, first stage: "about 154 ft motor" [S]
MOTOR_RADIUS_FT = 6.0  # public-facts.md: 12 ft diameter [S]
GRAIN_OUTER_RADIUS_FT = 5.5  # the case and its insulation take the outer half foot (an assumption)
GRAIN_DENSITY_SLUG_FT3 = 3.44  # PBAN propellant, about 0.064 lb/in^3 (an assumption of the usual figure)
UPPER_RADIUS_FT = 9.0  # the upper stage's 18 ft diameter (an assumption: not in public-facts.md)
BOOSTER_INERT_LB = PUBLIC["booster_gross_lb"][0] - PUBLIC["propellant_lb"][0]  # [D] gross less propellant

BASIS = (f"motor {MOTOR_LENGTH_FT:g} ft long and {2 * MOTOR_RADIUS_FT:g} ft across, its aft end at the gimbal "
         f"station; inert {BOOSTER_INERT_LB:,.0f} lb (public gross 1.6 Mlb less 1.385 Mlb of propellant) as a thin "
         f"shell; the grain a hollow cylinder of {GRAIN_OUTER_RADIUS_FT:g} ft outer radius burning radially; the "
         "upper part (everything forward of the motor) a uniform cylinder from the top to the motor, of the "
         "reference data's lift-off mass less the motor's")


def _grain_bore_radius(mass_slug: float) -> float:
    """The bore of a grain of this mass over the motor's length (ft)."""
    area = mass_slug / GRAIN_DENSITY_SLUG_FT3 / MOTOR_LENGTH_FT
    return math.sqrt(max(GRAIN_OUTER_RADIUS_FT ** 2 - area / math.pi, 0.0))


def stack_of(consumed_slug: float, liftoff_mass_slug: float, propellant_slug: float, gimbal_station_ft: float,
             upper_cg_ft: float | None = None) -> dict:
    """Mass (slug), cg station (ft), Iyy and Ixx about the cg (slug*ft^2) of the build-up of a stack of
    this liftoff mass and propellant once `consumed_slug` of propellant has burned; upper_cg_ft moves
    the upper part's cg from the middle of its span (its own inertia kept)."""
    m0, prop, x_g = liftoff_mass_slug, propellant_slug, gimbal_station_ft
    fwd = x_g - MOTOR_LENGTH_FT
    mid = x_g - MOTOR_LENGTH_FT / 2.0
    inert = BOOSTER_INERT_LB / G0
    upper = m0 - prop - inert
    grain = max(prop - consumed_slug, 0.0)
    bore = _grain_bore_radius(grain)
    x_u = fwd / 2.0 if upper_cg_ft is None else upper_cg_ft
    bodies = [  # (mass, cg, own Iyy, own Ixx)
        (upper, x_u, upper * (fwd ** 2 / 12.0 + UPPER_RADIUS_FT ** 2 / 4.0), upper * UPPER_RADIUS_FT ** 2 / 2.0),
        (inert, mid, inert * (MOTOR_LENGTH_FT ** 2 / 12.0 + MOTOR_RADIUS_FT ** 2 / 2.0), inert * MOTOR_RADIUS_FT ** 2),
        (grain, mid, grain * (MOTOR_LENGTH_FT ** 2 / 12.0 + (GRAIN_OUTER_RADIUS_FT ** 2 + bore ** 2) / 4.0),
         grain * (GRAIN_OUTER_RADIUS_FT ** 2 + bore ** 2) / 2.0),
    ]
    m = sum(b[0] for b in bodies)
    cg = sum(b[0] * b[1] for b in bodies) / m
    iyy = sum(b[2] + b[0] * (b[1] - cg) ** 2 for b in bodies)
    return {"mass_slug": m, "cg_ft": cg, "gimbal_to_cg_ft": x_g - cg, "Iyy": iyy, "Ixx": sum(b[3] for b in bodies),
            "upper_mass_slug": upper, "upper_cg_ft": x_u}


def stack(consumed_slug: float, data: ReferenceData | None = None, upper_cg_ft: float | None = None) -> dict:
    """stack_of with the reference data's liftoff mass, propellant and gimbal station."""
    data = data or ReferenceData()
    mp = data.table("mass_properties")
    return stack_of(consumed_slug, float(mp["liftoff_mass_slug"]), float(mp["propellant_consumed_slug"][-1]),
                    data.geometry.gimbal_station_ft, upper_cg_ft)


def upper_cg_for(cg_ft: float, consumed_slug: float = 0.0, data: ReferenceData | None = None) -> float:
    """The upper part's cg (ft) that would put the stack's cg at cg_ft: where the reference data's cg
    asks the mass forward of the motor to sit."""
    s = stack(consumed_slug, data)
    rest = s["mass_slug"] - s["upper_mass_slug"]
    mid = s["cg_ft"] * s["mass_slug"] - s["upper_mass_slug"] * s["upper_cg_ft"]  # the motor's moment
    return (cg_ft * (rest + s["upper_mass_slug"]) - mid) / s["upper_mass_slug"]


def compare(data: ReferenceData | None = None) -> dict:
    """The reference data's mass, cg and inertia against the build-up's at lift-off, 60 s (the
    propellant Table 3.1's mass leaves burned) and burnout; and where the data's cg would need the
    upper part."""
    data = data or ReferenceData()
    mp = data.table("mass_properties")
    props = data.mass_properties()
    x_g = data.geometry.gimbal_station_ft
    out = {}
    points = mp["propellant_consumed_slug"]
    for label, consumed in zip(("liftoff", "t60", "burnout"), (points[0], points[1], points[-1])):
        st = props.at(float(consumed))
        ours = {"mass_slug": st.mass, "cg_ft": st.cg_s[0], "gimbal_to_cg_ft": x_g - st.cg_s[0],
                "Iyy": st.inertia[1, 1], "Ixx": st.inertia[0, 0]}
        built = stack(float(consumed), data)
        out[label] = {"data": ours, "buildup": built,
                      "Iyy_rel": ours["Iyy"] / built["Iyy"] - 1.0,
                      "cg_difference_ft": ours["cg_ft"] - built["cg_ft"],
                      "upper_cg_needed_ft": upper_cg_for(ours["cg_ft"], float(consumed), data)}
    fwd = x_g - MOTOR_LENGTH_FT
    out["upper_span_ft"] = [0.0, fwd]
    out["motor_span_ft"] = [fwd, x_g]
    out["cg_travel_to_60s_ft"] = {"data": out["t60"]["data"]["cg_ft"] - out["liftoff"]["data"]["cg_ft"],
                                  "buildup": out["t60"]["buildup"]["cg_ft"] - out["liftoff"]["buildup"]["cg_ft"]}
    return out


def total_impulse(data: ReferenceData | None = None) -> dict:
    """Total vacuum impulse of the motor (lbf*s, Isp g0 times the propellant) and its propellant (lb),
    ours and the public motor's at the same Isp."""
    data = data or ReferenceData()
    isp = float(data.table("propulsion")["isp_vacuum_s"])
    motor = data.motor()
    ours = motor.total_propellant * G0
    public = PUBLIC["propellant_lb"][0]
    return {"isp_vacuum_s": isp, "propellant_lb": ours, "public_propellant_lb": public,
            "total_impulse_lbf_s": isp * ours, "public_total_impulse_lbf_s": isp * public,
            "ratio": ours / public, "burn_time_s": motor.burnout_time}
