"""What a run's summary says: loss of control, the envelope, extremes, trajectory distances."""

from __future__ import annotations

import math

import numpy as np

from aresi_cosim.components.common.quaternion import rotation_angle

from ...cosim.system import Results

# Loss of control: the first time any of these is exceeded (documented in docs/decisions.md).
LOC_ATTITUDE_ERROR_DEG = 30.0  # axis pointing error
LOC_BODY_RATE_DEG_S = 15.0
LOC_BENDING_ROTATION_DEG = 0.5


# the signals the outcomes are computed from (a run that records fewer has a summary without them)
OUTCOME_SIGNALS = ("vehicle.qbar", "vehicle.alpha", "vehicle.beta", "vehicle.mach", "vehicle.altitude",
                   "vehicle.delta_y", "vehicle.delta_z", "vehicle.p", "vehicle.q", "vehicle.r",
                   *(f"vehicle.q{k}" for k in (1, 2, 3, 4)), *(f"controller.q{k}e" for k in (1, 2, 3, 4)),
                   "guidance.launch_azimuth", "guidance.roll_maneuver", "guidance.phase",
                   *(f"guidance.q{k}c" for k in (1, 2, 3, 4)),
                   *(f"flex.theta_b_{a}" for a in "xyz"))


def pointing_error_deg(res) -> np.ndarray:
    """The angle between the body x axis and the commanded one (deg), at each point:
    cos = C(q_e)[0, 0] = 1 - 2 (q2e^2 + q3e^2). res: Results, or one point {"instance.variable": value}."""
    q2e, q3e = res["controller.q2e"], res["controller.q3e"]
    return np.degrees(np.arccos(np.clip(1.0 - 2.0 * (q2e**2 + q3e**2), -1.0, 1.0)))


LOC_SIGNALS = ("controller.q2e", "controller.q3e", "vehicle.p", "vehicle.q", "vehicle.r",
               *(f"flex.theta_b_{a}" for a in "xyz"))


def _loc_measures(res):
    """The three loss-of-control measures (deg, deg/s, deg) of a run or of one point, by the same
    operations: the pointing error, the body rate and the bending rotation at the IU."""
    return (pointing_error_deg(res), np.degrees(np.sqrt(sum(res[f"vehicle.{n}"] ** 2 for n in "pqr"))),
            np.degrees(np.sqrt(sum(res[f"flex.theta_b_{a}"] ** 2 for a in "xyz"))))


def loss_of_control(res: Results) -> float | None:
    """Time (s) of the first loss-of-control sign, or None: the body axis more than 30 deg from the
    commanded axis, a body rate above 15 deg/s, or a bending rotation at the IU above 0.5 deg. The
    roll error alone is not a loss of control (it grows by design in the roll-drift scenarios)."""
    err, rate, bend = _loc_measures(res)
    bad = (err > LOC_ATTITUDE_ERROR_DEG) | (rate > LOC_BODY_RATE_DEG_S) | (bend > LOC_BENDING_ROTATION_DEG)
    idx = np.flatnonzero(bad)
    return float(res.time[idx[0]]) if idx.size else None


def loss_of_control_at(t: float, v: dict) -> str | None:
    """loss_of_control for one recorded point ({"instance.variable": value}): why control is lost
    there, or None (a stop_when for System.simulate)."""
    err, rate, bend = _loc_measures(v)
    if err > LOC_ATTITUDE_ERROR_DEG:
        return f"loss of control at t = {t:g} s: the body axis is {err:.1f} deg from the commanded one"
    if rate > LOC_BODY_RATE_DEG_S:
        return f"loss of control at t = {t:g} s: the body rate is {rate:.1f} deg/s"
    if bend > LOC_BENDING_ROTATION_DEG:
        return f"loss of control at t = {t:g} s: the bending rotation at the IU is {bend:.2f} deg"
    return None


# The aerodynamic angles mean something only once the air loads do: on the pad the air speed is the
# wind (about 1 ft/s), and alpha and beta take any value up to 90 deg. A summary's extremes of
# alpha, beta and Q-alpha count the points where the dynamic pressure is at least this; the nominal
# ascent reaches it 6.9 s after liftoff, at about 90 ft/s.
IN_FLIGHT_QBAR_PSF = 10.0


def in_flight(res: Results) -> np.ndarray:
    """The recorded points at which the vehicle flies: dynamic pressure >= IN_FLIGHT_QBAR_PSF."""
    return res["vehicle.qbar"] >= IN_FLIGHT_QBAR_PSF


def _max_abs_deg(x) -> float:
    return math.degrees(float(np.max(np.abs(x)))) if len(x) else float("nan")


def roll_maneuver_deg(res: Results, attitude: str = "vehicle") -> float:
    """The roll of the transition turn (deg), from lift-off to the end of the transition (guidance
    phase 2): the first angle of the 1-2-3 rotation from the attitude at the end to the lift-off one,
    C(0) C(t)^T, sign taken so that a roll toward the launch azimuth is positive. The guidance builds
    its command as exactly such a roll and then a pitch, so attitude="guidance" (the commanded
    quaternion) gives its roll_maneuver (90 deg - azimuth); "vehicle" gives the roll flown. NaN for a
    run that ends before the transition does."""
    from aresi_cosim.components.common.quaternion import dcm_from_quat
    ended = np.flatnonzero(res["guidance.phase"] >= 2)
    if not ended.size:
        return float("nan")
    k = int(ended[0])
    names = [f"vehicle.q{i}" for i in (1, 2, 3, 4)] if attitude == "vehicle" else \
        [f"guidance.q{i}c" for i in (1, 2, 3, 4)]
    c = dcm_from_quat([res[n][0] for n in names]) @ dcm_from_quat([res[n][k] for n in names]).T
    return -math.degrees(math.atan2(c[1, 2], c[2, 2]))


def trajectory_distance(a: Results, b: Results) -> np.ndarray:
    """Distance between the vehicle positions of two runs at each recorded point (ft)."""
    return np.sqrt(sum((a[f"vehicle.r_eci_{x}"] - b[f"vehicle.r_eci_{x}"]) ** 2 for x in "xyz"))


def nominal_outcomes(res: Results) -> dict:
    """The envelope numbers of the nominal ascent that chapter 2 quotes."""
    t = res.time
    qbar = res["vehicle.qbar"]
    i_max = int(np.argmax(qbar))
    gt = t >= 30.0
    qe = np.column_stack([res[f"controller.q{k}e"] for k in (1, 2, 3, 4)])
    err = np.array([rotation_angle(x) for x in qe])
    norms = np.sqrt(sum(res[f"vehicle.q{k}"] ** 2 for k in (1, 2, 3, 4)))
    return {
        "max_qbar_psf": float(qbar[i_max]),
        "t_max_qbar_s": float(t[i_max]),
        "mach_120s": res.at("vehicle.mach", 120.0) if t[-1] >= 120.0 else float("nan"),
        "altitude_120s_ft": res.at("vehicle.altitude", 120.0) if t[-1] >= 120.0 else float("nan"),
        "v_rel_60s_ftps": res.at("vehicle.v_rel", 60.0),
        "altitude_60s_ft": res.at("vehicle.altitude", 60.0),
        "mach_60s": res.at("vehicle.mach", 60.0),
        "qbar_60s_psf": res.at("vehicle.qbar", 60.0),
        "mass_60s_slug": res.at("vehicle.mass", 60.0),
        "thrust_60s_lbf": res.at("vehicle.thrust", 60.0),
        "x_cg_60s_ft": res.at("vehicle.x_cg", 60.0),
        "x_cp_60s_ft": res.at("vehicle.x_cp", 60.0),
        "launch_azimuth_deg": math.degrees(res["guidance.launch_azimuth"][-1]),
        "roll_maneuver_deg": math.degrees(res["guidance.roll_maneuver"][-1]),
        "max_abs_alpha_gt_deg": _max_abs_deg(res["vehicle.alpha"][gt]),
        "max_abs_beta_gt_deg": _max_abs_deg(res["vehicle.beta"][gt]),
        "max_abs_gimbal_deg": math.degrees(float(max(np.max(np.abs(res["vehicle.delta_y"])),
                                                     np.max(np.abs(res["vehicle.delta_z"]))))),
        "max_attitude_error_deg": math.degrees(float(err.max())),
        "max_quat_norm_error": float(np.max(np.abs(norms - 1.0))),
        "t_loss_of_control_s": loss_of_control(res),
        "max_bending_rotation_deg": float(np.degrees(np.max(np.sqrt(sum(res[f"flex.theta_b_{a}"] ** 2
                                                                         for a in "xyz"))))),
        "wall_time_s": res.wall_time_s,
    }
