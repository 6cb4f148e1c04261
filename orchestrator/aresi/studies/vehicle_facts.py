"""The reference vehicle data weighed against the public figures of public-facts.md, and the velocity
budget that shows why no data set can meet both those figures and the dissertation's Table 3.1 point.

The budget rests on one identity: with a constant vacuum specific impulse, the ideal velocity gain
from liftoff to 60 s is Isp g0 ln(m0 / m60), whatever the thrust's shape. Table 3.1 fixes m60 and the
speed at 60 s; the losses (gravity, drag, back-pressure, steering) are those of a trajectory that also
meets Table 3.1's altitude and dynamic pressure. So the liftoff mass is fixed by the losses, and the
public 2.0 Mlb asks for losses (or an Isp) no such trajectory has.
"""

from __future__ import annotations

import math

import numpy as np

from aresi_cosim.components.vehicle.atmosphere import StandardAtmosphere
from aresi_cosim.components.vehicle.reference_data import ReferenceData

G0 = 32.174  # ft/s^2: standard gravity, for weights in lb and for Isp
# public-facts.md ([P] NASA/contractor statement, [S] encyclopedia or press, [D] arithmetic on them)
PUBLIC = {
    "peak_thrust_lbf": (3.6e6, "about 3.6 million lbf at or shortly after ignition [P] (DM-1 static test, sea level)"),
    "gross_liftoff_weight_lb": (2.0e6, "about 2.0 million lb [P]"),
    "propellant_lb": (1.385e6, "about 1,385,000 lb [S]"),
    "booster_gross_lb": (1.6e6, "about 1.6 million lb [P] (Northrop Grumman press)"),
    "burn_time_s": (126.0, "about 126 s [P]"),
    "isp_vacuum_s": (268.0, "about 268 s [P]"),
}
# public-facts.md: the Shuttle 4-segment RSRM's vacuum thrust (Mlbf) against time (s), the shape the
# five-segment curve resembles
RSRM4_VACUUM_TRACE = (
    (0.2, 10, 20, 30, 40, 50, 52, 60, 70, 77, 80, 90, 100, 110, 112, 114, 116, 118, 120, 122, 124, 125),
    (3.060, 3.309, 3.332, 2.937, 2.625, 2.389, 2.372, 2.454, 2.554, 2.583, 2.520, 2.213, 1.988, 1.682, 1.490, 1.082,
     0.671, 0.430, 0.264, 0.137, 0.068, 0.0),
)
TABLE_3_1_SPEED_FTPS = 1347.0
TABLE_3_1_MASS_SLUG = 38_901.0


def public_derived() -> dict:
    """[D] The thrust-to-weight at liftoff and the burnout mass the public figures imply."""
    w0 = PUBLIC["gross_liftoff_weight_lb"][0]
    return {"liftoff_thrust_to_weight": PUBLIC["peak_thrust_lbf"][0] / w0,
            "burnout_mass_lb": w0 - PUBLIC["propellant_lb"][0]}


def ours(res, data: ReferenceData | None = None) -> dict:
    """Our data set's values, from the reference data and a nominal run (in-process Results)."""
    data = data or ReferenceData()
    motor = data.motor()
    mp = data.table("mass_properties")
    m0 = float(mp["liftoff_mass_slug"])
    cg = mp["cg_x_ft"]
    thrust = res["vehicle.thrust"]
    peak_vacuum = float(max(data.table("propulsion")["vacuum_thrust_lbf"]))
    peak_sea_level = peak_vacuum - StandardAtmosphere()(0.0)[1] * data.geometry.nozzle_exit_area_ft2  # eq 2.42
    return {"liftoff_thrust_lbf": float(thrust[0]), "liftoff_weight_lb": m0 * G0,
            "liftoff_thrust_to_weight": float(thrust[0]) / (m0 * G0),
            "peak_thrust_lbf": float(thrust.max()), "t_peak_thrust_s": float(res.time[int(np.argmax(thrust))]),
            "peak_vacuum_thrust_lbf": peak_vacuum,
            "early_scale": peak_sea_level / PUBLIC["peak_thrust_lbf"][0],
            "propellant_lb": motor.total_propellant * G0, "burnout_mass_lb": (m0 - motor.total_propellant) * G0,
            "burn_time_s": motor.burnout_time, "isp_vacuum_s": float(data.table("propulsion")["isp_vacuum_s"]),
            "cg_travel_ft": float(cg[-1] - cg[0]), "cg_points_from_dissertation": 2}


def velocity_budget(res, data: ReferenceData | None = None, t_end: float = 60.0) -> dict:
    """The 0-60 s velocity budget of a run: the ideal gain Isp g0 ln(m0/m60), the speed reached, the
    losses they imply, and the drag loss among them (C_A(M) Q S / m integrated); then what the public
    liftoff mass would need: the loss total, or instead the Isp, that would give Table 3.1's speed."""
    data = data or ReferenceData()
    k = int(np.searchsorted(res.time, t_end))
    t, m = res.time[:k + 1], res["vehicle.mass"][:k + 1]
    isp = float(data.table("propulsion")["isp_vacuum_s"])
    c = isp * G0
    ideal = c * math.log(m[0] / m[-1])
    v60 = float(res["vehicle.v_rel"][k])
    aero = data.aero()
    s_ref = data.geometry.reference_area_ft2
    drag = np.array([aero.at(float(x)).C_A for x in res["vehicle.mach"][:k + 1]]) * res["vehicle.qbar"][:k + 1] * s_ref
    drag_loss = float(np.trapezoid(drag / m, t))
    losses = ideal - v60
    m0_public = PUBLIC["gross_liftoff_weight_lb"][0] / G0
    ideal_public = c * math.log(m0_public / TABLE_3_1_MASS_SLUG)
    needed_losses = ideal_public - TABLE_3_1_SPEED_FTPS
    isp_needed = (TABLE_3_1_SPEED_FTPS + losses) / (G0 * math.log(m0_public / TABLE_3_1_MASS_SLUG))
    return {"t_end_s": t_end, "isp_vacuum_s": isp, "m0_slug": float(m[0]), "m60_slug": float(m[-1]),
            "ideal_gain_ftps": ideal, "speed_60s_ftps": v60, "losses_ftps": losses, "drag_loss_ftps": drag_loss,
            "public_m0_slug": m0_public, "public_ideal_gain_ftps": ideal_public,
            "public_needed_losses_ftps": needed_losses, "extra_losses_ftps": needed_losses - losses,
            "drag_factor_needed": (drag_loss + needed_losses - losses) / drag_loss,
            "public_isp_needed_s": isp_needed}
