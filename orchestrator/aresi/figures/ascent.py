"""Chapter 2 (Figures 2.6-2.23) and Figure 3.1: the rigid ascent of section 2.4, flown in-process."""

from __future__ import annotations

import numpy as np

from aresi_cosim.components.common.quaternion import dcm_from_quat
from aresi_cosim.components.vehicle import earth

from ..runs.outcomes import in_flight, loss_of_control
from ..runs.plots import DEG, euler_unwrapped_deg, panel
from .registry import figure

NMI_FT = 6076.1
RIGID = "the rigid ascent of section 2.4 (scenario rigid: rigid vehicle, ideal sensors, no structural filters; in-process)"


def one(fig, res, series, ylabel, title=""):
    """One axis of time series of a run, with its loss of control marked if it has one."""
    ax = fig.add_subplot(1, 1, 1)
    panel(ax, res.time, series, ylabel, title, loss_of_control(res))
    return ax


def downrange_ft(res) -> np.ndarray:
    """Distance along the launch azimuth (the pitch plane's horizontal axis) from the pad."""
    az = float(res["guidance.launch_azimuth"][-1])
    return res["vehicle.pos_pad_north"] * np.cos(az) + res["vehicle.pos_pad_east"] * np.sin(az)


def pitch_plane_angles_deg(res) -> np.ndarray:
    """(roll, pitch, yaw) of the body relative to the vertical pitch plane, a 3-2-1 sequence from a frame
    with x up, z against the downrange direction (so that pitch is the tilt from the vertical toward
    downrange) and y completing it; the plane turns with the Earth. One row per point, unwrapped."""
    r0 = np.array([res[f"vehicle.r_eci_{a}"][0] for a in "xyz"])
    _, lat = earth.geodetic_altitude(*r0)
    pad0 = earth.launch_pad_axes(lat, float(np.arctan2(r0[1], r0[0])))  # rows: up, east, north in ECI at t0
    az = float(res["guidance.launch_azimuth"][-1])
    down = np.array([0.0, np.sin(az), np.cos(az)])
    x = np.array([1.0, 0.0, 0.0])
    z = -down
    frame_in_pad = np.vstack([x, np.cross(z, x), z])
    out = np.empty((len(res.time), 3))
    for k, t in enumerate(res.time):
        a = earth.OMEGA_EARTH_RAD_S * (t - res.time[0])
        ca, sa = np.cos(a), np.sin(a)
        pad_t = pad0 @ np.array([[ca, sa, 0.0], [-sa, ca, 0.0], [0.0, 0.0, 1.0]])  # ECI -> pad at t
        c = dcm_from_quat([res[f"vehicle.q{i}"][k] for i in (1, 2, 3, 4)]) @ (frame_in_pad @ pad_t).T
        out[k] = (np.arctan2(c[1, 2], c[2, 2]), -np.arcsin(np.clip(c[0, 2], -1, 1)), np.arctan2(c[0, 1], c[0, 0]))
    return np.degrees(np.unwrap(out, axis=0))


@figure("2.6", f"{RIGID}: vehicle.pos_pad_up/east/north", (7.5, 6.0))
def _f2_6(ctx, fig):
    r = ctx.rigid
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    ax.plot(r["vehicle.pos_pad_east"] / NMI_FT, r["vehicle.pos_pad_north"] / NMI_FT, r["vehicle.pos_pad_up"] / 1e3)
    ax.set_xlabel("east (nmi)")
    ax.set_ylabel("north (nmi)")
    ax.set_zlabel("up (kft)")


@figure("2.7", f"{RIGID}: height against the distance along the launch azimuth")
def _f2_7(ctx, fig):
    r = ctx.rigid
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(downrange_ft(r) / NMI_FT, r["vehicle.pos_pad_up"] / 1e3)
    ax.set_xlabel("downrange along the launch azimuth (nmi)")
    ax.set_ylabel("height above the pad (kft)")
    ax.grid(True, alpha=0.3)


@figure("2.8", f"{RIGID}: the attitude quaternion resolved in the vertical pitch plane of the launch azimuth "
               "(3-2-1 angles: roll about the vertical, pitch from it toward downrange, yaw out of the plane)")
def _f2_8(ctx, fig):
    r = ctx.rigid
    a = pitch_plane_angles_deg(r)
    one(fig, r, [(a[:, 0], "roll phi"), (a[:, 1], "pitch theta"), (a[:, 2], "yaw psi")], "angle (deg)")


@figure("2.9", f"{RIGID}: vehicle.r_eci, as the displacement from the liftoff point in ECI axes", (7.5, 6.0))
def _f2_9(ctx, fig):
    r = ctx.rigid
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    d = [(r[f"vehicle.r_eci_{a}"] - r[f"vehicle.r_eci_{a}"][0]) / NMI_FT for a in "xyz"]
    ax.plot(*d)
    ax.set_xlabel("ECI x (nmi)")
    ax.set_ylabel("ECI y (nmi)")
    ax.set_zlabel("ECI z (nmi)")


# the dissertation's mass and aerodynamic tables behind 2.10-2.11 are not in its text: ours are drawn
SURROGATE = ("drawn from our reference data (docs/reference_data.md), which stand in for the dissertation's "
             "tables: {how}")


@figure("2.10", f"{RIGID}: vehicle.cg_x and the cp station cg_x - x_cp (eq 2.62)",
        stand_in=SURROGATE.format(how="the cg through the two points the dissertation gives (lift-off, 60 s), the cp "
                                  "from our C_Mp_alpha / C_N_alpha tables"))
def _f2_10(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r["vehicle.cg_x"], "center of gravity"), (r["vehicle.cg_x"] - r["vehicle.x_cp"], "center of pressure")],
         "station aft of the vehicle top (ft)")


@figure("2.11", f"{RIGID}: the lateral cg of the reference data (mass properties) at each point's propellant "
                "consumed", stand_in=SURROGATE.format(how="the lift-off offset (0.02, 0.01) ft of the dissertation's "
                                                      "nomenclature held constant over the flight: the text gives no "
                                                      "later value"))
def _f2_11(ctx, fig):
    from aresi_cosim.components.vehicle.reference_data import ReferenceData
    r = ctx.rigid
    mp = ReferenceData().mass_properties()
    cg = np.array([mp.at(mp.m0 - m).cg_s for m in r["vehicle.mass"]])
    one(fig, r, [(cg[:, 1], "y offset"), (cg[:, 2], "z offset")], "cg offset from the centreline (ft)")


@figure("2.12", f"{RIGID}: vehicle.v_rel")
def _f2_12(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r["vehicle.v_rel"], "V_rel")], "speed relative to the air (ft/s)")


@figure("2.13", f"{RIGID}: vehicle.altitude (geodetic)")
def _f2_13(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r["vehicle.altitude"] / 1e3, "altitude")], "altitude (kft)")


@figure("2.14", f"{RIGID}: vehicle.mach")
def _f2_14(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r["vehicle.mach"], "Mach")], "Mach number (-)")


@figure("2.16", f"{RIGID}: vehicle.alpha, vehicle.beta where the dynamic pressure is at least 1 psf")
def _f2_16(ctx, fig):
    r = ctx.rigid
    fly = in_flight(r)
    one(fig, r, [(np.where(fly, r["vehicle.alpha"] * DEG, np.nan), "alpha"),
                  (np.where(fly, r["vehicle.beta"] * DEG, np.nan), "beta")], "angle (deg)")


@figure("2.17", f"{RIGID}: vehicle.qbar times the total angle sqrt(alpha^2 + beta^2)")
def _f2_17(ctx, fig):
    r = ctx.rigid
    qa = np.where(in_flight(r), r["vehicle.qbar"] * np.hypot(r["vehicle.alpha"], r["vehicle.beta"]) * DEG, np.nan)
    one(fig, r, [(qa, "Q alpha_total")], "Q alpha (psf deg)")


@figure("2.18", f"{RIGID}: vehicle.T_rcs (delivered) and controller.T_rcs_cmd")
def _f2_18(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r["vehicle.T_rcs"] / 1e3, "delivered", "-", "tab:blue"),
                  (r["controller.T_rcs_cmd"] / 1e3, "command", "--", "tab:blue")], "roll torque (1000 ft lbf)")


def rates(fig, r):
    one(fig, r, [(r[f"vehicle.{n}"] * DEG, n) for n in ("p", "q", "r")], "body rate (deg/s)")


def euler(fig, r):
    q = np.column_stack([r[f"vehicle.q{k}"] for k in (1, 2, 3, 4)])
    e = euler_unwrapped_deg(q)
    one(fig, r, [(e[:, k], f"theta{k + 1}") for k in range(3)], "Euler angle 1-2-3, unwrapped (deg)")


def quaternion(fig, r, command: bool = True):
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    s = [(r[f"vehicle.q{k}"], f"q{k}", "-", colors[k - 1]) for k in (1, 2, 3, 4)]
    if command:
        s += [(r[f"guidance.q{k}c"], f"q{k}c (command)", "--", colors[k - 1]) for k in (1, 2, 3, 4)]
    one(fig, r, s, "quaternion (-)")


def gimbal(fig, r):
    one(fig, r, [(r["vehicle.delta_y"] * DEG, "delta_y (pitch)", "-", "tab:blue"),
                  (r["vehicle.delta_z"] * DEG, "delta_z (yaw)", "-", "tab:orange"),
                  (r["controller.delta_y_cmd"] * DEG, "delta_y command", "--", "tab:blue"),
                  (r["controller.delta_z_cmd"] * DEG, "delta_z command", "--", "tab:orange")], "gimbal angle (deg)")


@figure("2.19", f"{RIGID}: vehicle.p, q, r")
def _f2_19(ctx, fig):
    rates(fig, ctx.rigid)


@figure("2.20", f"{RIGID}: Euler angles 1-2-3 of vehicle.q1-q4 (ECI)")
def _f2_20(ctx, fig):
    euler(fig, ctx.rigid)


@figure("2.21", f"{RIGID}: vehicle.q1-q4 and guidance.q1c-q4c")
def _f2_21(ctx, fig):
    quaternion(fig, ctx.rigid)


@figure("2.22", f"{RIGID}: controller.q1e-q4e")
def _f2_22(ctx, fig):
    r = ctx.rigid
    one(fig, r, [(r[f"controller.q{k}e"], f"q{k}e") for k in (1, 2, 3, 4)], "error quaternion (-)")


@figure("2.23", f"{RIGID}: vehicle.delta_y, delta_z and the controller's commands")
def _f2_23(ctx, fig):
    gimbal(fig, ctx.rigid)


@figure("3.1", "the rigid ascent (scenario rigid, in-process) in the pitch plane, with its state at 60 s, the "
               "operating point of Table 3.1 and of every chapter-3 analysis")
def _f3_1(ctx, fig):
    r = ctx.run("rigid")
    ax = fig.add_subplot(1, 1, 1)
    d, h = downrange_ft(r) / NMI_FT, r["vehicle.pos_pad_up"] / 1e3
    ax.plot(d, h, label="reference trajectory")
    k = int(np.searchsorted(r.time, 60.0))
    ax.plot(d[k], h[k], "o", color="tab:red",
            label=f"operating point t = 60 s: {h[k]:.1f} kft, {r['vehicle.v_rel'][k]:.0f} ft/s, Mach {r['vehicle.mach'][k]:.2f}")
    ax.set_xlabel("downrange along the launch azimuth (nmi)")
    ax.set_ylabel("height above the pad (kft)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
